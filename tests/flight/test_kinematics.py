"""Wing kinematics of flight-model §4: values, continuity at breakpoints, frames."""

import math

import casadi as ca
import numpy as np
import pytest

from periodic_flight.flight import flip_angle, stroke_angle, wing_rotation

AD, AU, DTR = math.radians(31.8), math.radians(32.4), 0.3
PHI_BAR, AMP = math.radians(3.0), math.radians(107.1)

_t = ca.SX.sym("t")
_alpha = flip_angle(_t, AD, AU, DTR)
_d1 = ca.jacobian(_alpha, _t)
_d2 = ca.jacobian(_d1, _t)
_d3 = ca.jacobian(_d2, _t)
ALPHA = ca.Function("alpha", [_t], [_alpha, _d1, _d2, _d3])


def _eval(t):
    return [float(v) for v in ALPHA(t)]


def test_stroke_angle():
    t = ca.SX.sym("t")
    phi = ca.Function("phi", [t], [stroke_angle(t, PHI_BAR, AMP)])
    ts = np.linspace(0, 1, 401)
    vals = np.array([float(phi(tt)) for tt in ts])
    assert vals[0] == pytest.approx(PHI_BAR + AMP / 2) and vals.max() == vals[0]
    assert vals[200] == pytest.approx(PHI_BAR - AMP / 2)
    assert np.all(np.diff(vals[:201]) < 0)  # downstroke: phi decreasing (moving forward)


def test_flip_angle_plateaus_and_midpoints():
    assert _eval(0.25)[0] == pytest.approx(AD, abs=1e-14)
    assert _eval(0.75)[0] == pytest.approx(math.pi - AU, abs=1e-14)
    mid = 0.5 * (AD + math.pi - AU)
    assert _eval(0.5)[0] == pytest.approx(mid, abs=1e-14)  # supination centred on t = 1/2
    assert _eval(0.0)[0] == pytest.approx(mid, abs=1e-14)  # pronation centred on t = 0
    assert _eval(1.25)[0] == pytest.approx(AD, abs=1e-14)  # periodic
    # Supination formula of eq. 2.4 at a point inside the flip.
    t1, t = 0.5 - DTR / 2, 0.43
    a = (math.pi - AU - AD) / DTR
    want = AD + a * (t - t1) - a * DTR / (2 * math.pi) * math.sin(2 * math.pi * (t - t1) / DTR)
    assert _eval(t)[0] == pytest.approx(want, abs=1e-13)


@pytest.mark.parametrize("tb", [-DTR / 2, DTR / 2, 0.5 - DTR / 2, 0.5 + DTR / 2, 1 - DTR / 2,
                                1 + DTR / 2])
def test_continuity_at_breakpoints(tb):
    h = 1e-9
    left, right = np.array(_eval(tb - h)), np.array(_eval(tb + h))
    scale = np.array([1.0, 2 * math.pi / DTR, (2 * math.pi / DTR) ** 2])
    # alpha, alpha', alpha'' continuous (jumps O(h) only) ...
    assert np.all(np.abs(right[:3] - left[:3]) < 1e-6 * scale * 10)
    # ... while alpha''' jumps: the check can see a discontinuity.
    a = (math.pi - AU - AD) / DTR
    assert abs(right[3] - left[3]) == pytest.approx(a * (2 * math.pi / DTR) ** 2, rel=1e-6)


def test_derivative_matches_finite_differences():
    h = 1e-6
    for t in (0.1, 0.33, 0.47, 0.61, 0.9):
        fd = (_eval(t + h)[0] - _eval(t - h)[0]) / (2 * h)
        assert _eval(t)[1] == pytest.approx(fd, rel=1e-7, abs=1e-7)


@pytest.mark.parametrize("beta", [0.0, math.radians(15.0)])
def test_wing_frame(beta):
    t = ca.SX.sym("t")
    phi = stroke_angle(t, PHI_BAR, AMP)
    alpha = flip_angle(t, AD, AU, DTR)
    R = wing_rotation(phi, alpha, beta)
    rdot = ca.reshape(ca.jacobian(ca.vec(R), t), 3, 3)
    f = ca.Function("f", [t], [R, rdot, ca.jacobian(phi, t), ca.jacobian(alpha, t)])
    n = np.array([-math.sin(beta), 0, math.cos(beta)])
    for tt in (0.05, 0.25, 0.52, 0.8):
        Rv, Rd, phid, alphad = (np.array(v) for v in f(tt))
        assert Rv.T @ Rv == pytest.approx(np.eye(3), abs=1e-14)
        assert np.linalg.det(Rv) == pytest.approx(1.0)
        W = Rd @ Rv.T
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
        assert omega == pytest.approx(phid.item() * n + alphad.item() * Rv[:, 0], abs=1e-12)
    # Mid-downstroke: wing moving forward, leading edge ahead of and above the trailing edge.
    Rv, _, phid, _ = (np.array(v) for v in f(0.25))
    velocity_dir = phid.item() * np.cross(n, Rv[:, 0])
    assert velocity_dir @ np.array([math.cos(beta), 0, math.sin(beta)]) > 0
    chord = Rv[:, 2]  # leading -> trailing edge
    assert chord @ velocity_dir < 0 and chord @ n > 0
    assert math.degrees(math.acos(-chord @ velocity_dir / np.linalg.norm(velocity_dir))) \
        == pytest.approx(31.8, abs=1e-9)
