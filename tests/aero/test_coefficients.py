"""Force-coefficient fits and their extension beyond 90 degrees."""

import math

import casadi as ca
import numpy as np
import pytest

from periodic_flight.aero import DICKINSON_1999, WANG_2004

DEG = math.pi / 180


def _cl_cd(coeffs, alpha, width=0.05):
    a = ca.SX.sym("a")
    f = ca.Function("f", [a], list(coeffs.extended(a, width)))
    return [float(v) for v in f(alpha)]


def test_dickinson_reference_values():
    # aerodynamics §1: C_L ~ 1.80, C_D ~ 1.70 at 45 deg; C_L(0) ~ 0.03 and
    # C_L(90) ~ 0.10. Direct evaluation of the published formula, alpha in degrees:
    for a_deg in (10.0, 30.0, 45.0, 70.0):
        cl = 0.225 + 1.58 * math.sin(math.radians(2.13 * a_deg - 7.20))
        cd = 1.92 - 1.55 * math.cos(math.radians(2.04 * a_deg - 9.82))
        assert float(DICKINSON_1999.lift_fit(a_deg * DEG)) == pytest.approx(cl, rel=1e-12)
        assert float(DICKINSON_1999.drag_fit(a_deg * DEG)) == pytest.approx(cd, rel=1e-12)
    assert float(DICKINSON_1999.lift_fit(45 * DEG)) == pytest.approx(1.80, abs=0.01)
    assert float(DICKINSON_1999.drag_fit(45 * DEG)) == pytest.approx(1.70, abs=0.01)
    assert float(DICKINSON_1999.lift_fit(0.0)) == pytest.approx(0.03, abs=0.005)
    assert float(DICKINSON_1999.lift_fit(90 * DEG)) == pytest.approx(0.10, abs=0.005)


@pytest.mark.parametrize("coeffs", [DICKINSON_1999, WANG_2004])
def test_odd_even_extension(coeffs):
    for a in np.radians([5.0, 20.0, 45.0, 75.0]):
        cl, cd = _cl_cd(coeffs, a)
        cl2, cd2 = _cl_cd(coeffs, math.pi - a)
        assert cl2 == pytest.approx(-cl, rel=1e-6) and cd2 == pytest.approx(cd, rel=1e-6)
    # Smooth through 90 deg with the blend, a jump without it.
    eps = 1e-7
    lo, hi = _cl_cd(coeffs, math.pi / 2 - eps), _cl_cd(coeffs, math.pi / 2 + eps)
    assert abs(hi[0] - lo[0]) < 1e-4
    lo0, hi0 = _cl_cd(coeffs, math.pi / 2 - eps, 0.0), _cl_cd(coeffs, math.pi / 2 + eps, 0.0)
    fit90 = float(coeffs.lift_fit(math.pi / 2))
    assert hi0[0] - lo0[0] == pytest.approx(-2 * fit90, abs=1e-5)
    assert _cl_cd(WANG_2004, 30 * DEG)[0] == pytest.approx(1.2 * math.sin(60 * DEG), rel=1e-6)
