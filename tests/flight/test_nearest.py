"""Max weight fraction and nearest hover (flight-model §8), and the fold search behind them.

The mechanism is checked on a cheap periodic problem with a closed-form answer; the hawkmoth
(minutes of CVODES with sensitivities) is marked slow.
"""

import math

import casadi as ca
import numpy as np
import pytest

from periodic_flight.shooting import max_load_fraction, min_relative_change

# x' = -x + A sin(a) + cos(2 pi t) - lam L. A periodic orbit has mean x = A sin(a) - lam L, so
# the mean condition mean(x) = 0 holds for some a iff lam L <= A: lam* = A / L (a = pi/2), and
# with lam = 1 the smallest A is L.
A, L = 0.9, 1.0


def _rhs(load):
    return lambda t, x, p: -x[0] + p["A"] * ca.sin(p["a"]) + ca.cos(2 * ca.pi * t) - load * L


def _mean(t, x, p):
    return x[0]


def test_max_load_fraction_closed_form():
    lam, info = max_load_fraction(_rhs(0.0), _rhs(1.0), _mean, [0.0], {"a": 0.5},
                                  bounds={"a": (0.0, 3.0)}, fixed={"A": A}, integrator="rk")
    assert lam == pytest.approx(A / L, rel=1e-6)
    assert info["params"]["a"] == pytest.approx(math.pi / 2, abs=1e-3)
    assert info["residual"] < 1e-8


def test_min_relative_change_closed_form():
    value, info = min_relative_change(_rhs(1.0), _mean, [0.0], {"a": 0.5, "A": A}, "A", A,
                                      bounds={"a": (0.0, 3.0), "A": (0.1, 5.0)},
                                      integrator="rk")
    assert value == pytest.approx(L, rel=1e-5)          # +11.1 % of A
    assert value / A - 1 == pytest.approx(L / A - 1, rel=1e-4)
    assert info["residual"] < 1e-8


def test_min_relative_change_zero_when_feasible():
    value, _ = min_relative_change(_rhs(1.0), _mean, [0.0], {"a": 1.2, "A": 1.5}, "A", 1.5,
                                   bounds={"a": (0.0, 3.0), "A": (0.1, 5.0)}, integrator="rk")
    assert value == pytest.approx(1.5, rel=1e-6)


def test_family_tangent_is_analytic():
    """With a held, A(a) = L / sin a; the tangent from the Newton Jacobian is dA/da."""
    from periodic_flight.shooting import PeriodicOrbitProblem
    from periodic_flight.shooting._fold import _family

    prob = PeriodicOrbitProblem(_rhs(1.0), [0.0], 1.0, params={"a": 1.0, "A": 1.0},
                                fixed={"_sweep": 1.0}, mean_conditions=[_mean],
                                point_conditions=[lambda x, p: p["a"] - p["_sweep"]],
                                integrator="rk", tol=1e-11)
    solve = _family(prob, 2, lambda v, dv: (v, dv), 1e-10)
    pt = solve(1.0, z0=np.array([0.0, 1.0, 1.0]))
    assert pt.value == pytest.approx(L / math.sin(1.0), rel=1e-9)
    assert pt.dvalue == pytest.approx(-L * math.cos(1.0) / math.sin(1.0) ** 2, rel=1e-7)
    # the tangent predictor lands within O(ds^2) of the next member
    nxt = solve(1.05, pt)
    assert nxt.value == pytest.approx(L / math.sin(1.05), rel=1e-9)


def test_fold_brackets_the_trim():
    """Just below the fold A* = L the square trim (a free, A fixed) fails, just above it exists."""
    from periodic_flight.shooting import PeriodicOrbitProblem, ShootingError

    value, info = min_relative_change(_rhs(1.0), _mean, [0.0], {"a": 0.5, "A": A}, "A", A,
                                      bounds={"a": (0.0, 3.0), "A": (0.1, 5.0)},
                                      integrator="rk")
    assert info["status"] == "fold" and info["sweep"] == "a"
    prob = PeriodicOrbitProblem(_rhs(1.0), [0.0], 1.0, params={"a": info["params"]["a"]},
                                fixed={"A": value}, mean_conditions=[_mean], integrator="rk")
    with pytest.raises(ShootingError):
        prob.solve(params={"a": math.pi / 2 - 0.1}, fixed={"A": value * (1 - 1e-3)},
                   fallback=False)
    orbit = prob.solve(params={"a": math.pi / 2 - 0.1}, fixed={"A": value * (1 + 1e-3)},
                       fallback=False)
    assert orbit.residual < 1e-10
    assert math.sin(orbit.params["a"]) == pytest.approx(L / (value * (1 + 1e-3)), rel=1e-8)


def test_trim_error_carries_fraction():
    from periodic_flight.flight import TrimError

    err = TrimError("no hover", [1e-3], "use the nearest hover", max_weight_fraction=0.98)
    assert err.max_weight_fraction == 0.98 and "nearest hover" in str(err)


@pytest.mark.slow
def test_hawkmoth_nearest_hover():
    from periodic_flight.aero import QuasiSteady
    from periodic_flight.flight import FlightModel, TrimError, load_insect, nearest_hover, trim

    model = FlightModel(load_insect("hawkmoth"), QuasiSteady())
    with pytest.raises(TrimError) as info:
        trim(model)
    lam = info.value.max_weight_fraction
    assert 0.9 < lam < 1.0 and "% of its weight" in str(info.value)
    # lambda* by the fold search (98.573 % before the Munk moment of the added mass, #16)
    assert lam == pytest.approx(0.996533, abs=2e-6)
    r = nearest_hover(model)
    n = r.nearest
    assert n.vary == "stroke_amplitude" and 0 < n.change < 0.05
    assert r.residual <= 1e-10 and "stroke_amplitude" in repr(r)
    # measured +0.1667 % at the fold (+0.7013 % before the Munk moment, #16), the trim at 1.001
    # times the fold change: alpha_d 45.27, alpha_u 47.52, phi_bar 10.08 deg (before: 44.07,
    # 46.02, 10.26)
    assert n.fold_change == pytest.approx(0.001667, abs=2e-6)
    assert n.change == pytest.approx(n.fold_change * 1.001, rel=1e-9)
    assert r.params_deg["alpha_d"] == pytest.approx(45.27, abs=0.05)
    assert r.params_deg["alpha_u"] == pytest.approx(47.52, abs=0.05)
    assert r.params_deg["phi_bar"] == pytest.approx(10.08, abs=0.05)
    assert n.max_weight_fraction == pytest.approx(lam, abs=1e-8)
    # the fold brackets the trim: just below it the standard trim fails
    from periodic_flight.flight._hover import orbit_problem
    from periodic_flight.shooting import ShootingError

    below = n.original * (1 + 0.999 * n.fold_change)
    with pytest.raises(ShootingError):
        orbit_problem(model).solve(r.x0, params={k: r.params[k] for k in r.free},
                                   fixed={"stroke_amplitude": below}, fallback=False)
