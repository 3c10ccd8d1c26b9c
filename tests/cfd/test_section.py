"""SectionCFD: the r₂ section kinematics, strip similarity, symmetry and the derivative runs.

Flow runs use a tiny grid (thickness 0.3, 17 x 32 nodes, far field 4 chords, Re 50, the
boundary-layer check off) and exactly two cycles (``cycle_tol`` huge): they test the adapter's
plumbing and conventions, not the flow's accuracy (docs/cfd.rst validates the solver).
"""

import math
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import casadi as ca
import numpy as np
import pytest

import periodic_flight.cfd as cfd
from periodic_flight.aero import BetaPlanform, QuasiSteady, Tabulated, WingMotion
from periodic_flight.cfd._adapter import _periodic_run, _section
from periodic_flight.cfd._adapter._section_motion import (
    reference_speed,
    section_kinematics,
    strip_geometry,
)

PERIOD = 0.01
NU = 1.32e-4  # Re = U c / nu = 50 for the wing below


def hover_wing(*, amplitude=2.0, alpha=math.radians(40), sharpness=3.0, density=1.25,
               mirror=False, flap=True, nu=NU):
    """Horizontal stroke φ = Φ/2 cos 2πt/T, smooth flip α = π/2 ∓ (π/2 - α₀)."""

    def rotation(t):
        s = 2 * math.pi * t / PERIOD
        if flap:
            phi = 0.5 * amplitude * ca.cos(s)
            a = math.pi / 2 - (math.pi / 2 - alpha) * ca.tanh(sharpness * ca.sin(s)) / math.tanh(
                sharpness)
        else:
            phi, a = 0.3 + 0 * t, alpha + 0 * t
        y, e_s, n = ca.DM([0, 1, 0]), ca.DM([1, 0, 0]), ca.DM([0, 0, 1])
        xw = ca.cos(phi) * y - ca.sin(phi) * e_s
        ephi = -ca.sin(phi) * y - ca.cos(phi) * e_s
        zw = ca.cos(a) * ephi + ca.sin(a) * n
        R = ca.horzcat(xw, ca.cross(zw, xw), zw)
        if mirror:  # reflection z -> -z of the body: R' = P R diag(1, -1, 1)
            R = ca.diag(ca.DM([1, 1, -1])) @ R @ ca.diag(ca.DM([1, -1, 1]))
        return R

    hinge = (1e-3, 0.5e-3, -0.5e-3 if mirror else 0.5e-3)
    return WingMotion(planform=BetaPlanform(0.01, 0.003, 0.55), hinge=hinge, pitch_axis=0.25,
                      rotation=rotation, period=PERIOD, density=density, kinematic_viscosity=nu)


def tiny_model(cache, **kw):
    grid = cfd.ellipse_grid(thickness=0.3, n_mu=16, n_theta=32, far_field=4)
    opts = cfd.SolverOptions(min_boundary_layer_points=0, record_every=2)
    kw = {"grid": grid, "options": opts, "cache": cache, "max_cycles": 2, "cycle_tol": 1e9,
          "samples": 64, **kw}
    return _section.SectionCFD(**kw)


T = np.arange(32) * PERIOD / 32
REST = np.zeros((32, 4))


@pytest.fixture(scope="module")
def shared_cache(tmp_path_factory):
    return tmp_path_factory.mktemp("section-cache")


# -- kinematics and strip geometry (no flow) ---------------------------------------------------
def test_strip_geometry_matches_quadrature():
    wing = hover_wing()
    g = strip_geometry(wing)
    r, dr, c = wing.planform.quadrature(400)
    assert g.center_of_force == pytest.approx(np.sum(r**3 * c * dr) / np.sum(r**2 * c * dr),
                                              rel=1e-6)
    assert g.force_factor == pytest.approx(0.01 * 0.003 / 0.003)
    assert g.couple_factor == pytest.approx(np.sum(r**2 * c**2 * dr) / (g.radius**2 * 0.003**2),
                                            rel=1e-4)
    local = strip_geometry(wing, "local")
    assert local.chord == pytest.approx(float(wing.planform.chord(0.55)))
    with pytest.raises(ValueError, match="chord"):
        strip_geometry(wing, "tip")


def test_section_velocity_by_hand():
    """Stroke about body z at constant α = 40°, body u, w, q constant: hand formula."""
    amp, alpha = 2.0, math.radians(40)
    base = hover_wing()

    def rotation(t):
        phi = 0.5 * amp * ca.cos(2 * math.pi * t / PERIOD)
        return ca.horzcat(ca.vertcat(-ca.sin(phi), ca.cos(phi), 0),
                          ca.vertcat(-math.sin(alpha) * ca.cos(phi),
                                     -math.sin(alpha) * ca.sin(phi), -math.cos(alpha)),
                          ca.vertcat(-math.cos(alpha) * ca.cos(phi),
                                     -math.cos(alpha) * ca.sin(phi), math.sin(alpha)))

    wing = WingMotion(planform=base.planform, hinge=base.hinge, pitch_axis=0.25,
                      rotation=rotation, period=PERIOD)
    geom = strip_geometry(wing)
    r2, c = geom.radius, geom.chord
    speed = reference_speed(wing, geom)
    assert speed == pytest.approx(2 * amp * r2 / PERIOD, rel=1e-4)  # mean |r₂ φ̇|
    u, w, q = 0.3, -0.2, 40.0
    n = 64
    kin = section_kinematics(wing, np.tile([u, w, q], (n, 1)), geom, speed)
    t = np.arange(n) * PERIOD / n
    phi = 0.5 * amp * np.cos(2 * np.pi * t / PERIOD)
    phid = -np.pi * amp / PERIOD * np.sin(2 * np.pi * t / PERIOD)
    xw = np.column_stack([-np.sin(phi), np.cos(phi), 0 * phi])
    ephi = np.column_stack([-np.cos(phi), -np.sin(phi), 0 * phi])
    zw = math.cos(alpha) * ephi + math.sin(alpha) * np.array([0, 0, 1.0])
    yw = np.column_stack([-math.sin(alpha) * np.cos(phi), -math.sin(alpha) * np.sin(phi),
                          -math.cos(alpha) + 0 * phi])
    p = np.asarray(wing.hinge) + r2 * xw  # q ŷ × p = q (p_z, 0, -p_x)
    v = np.array([u, 0, w]) + q * np.column_stack([p[:, 2], 0 * phi, -p[:, 0]])
    v += r2 * phid[:, None] * ephi
    vs = (np.sum(v * zw, 1) - 1j * np.sum(v * yw, 1)) / speed
    np.testing.assert_allclose(kin.velocity, vs, atol=1e-12)
    np.testing.assert_allclose(kin.omega, q * np.cos(phi) * c / speed, atol=1e-12)
    assert kin.period == pytest.approx(PERIOD * speed / c)
    assert kin.pivot == pytest.approx(-0.25)
    # Between samples, Fourier interpolation; acceleration of the rigid 2D motion V̇ + iΩV.
    motion = kin.motion()
    ts = 0.37 * kin.period
    phase = 2 * np.pi * 0.37
    ph, phd = 0.5 * amp * math.cos(phase), -np.pi * amp / PERIOD * math.sin(phase)
    st = motion.state(ts)
    vel = np.array([u, 0, w]) + r2 * phd * np.array([-math.cos(ph), -math.sin(ph), 0])
    pz = wing.hinge[2]
    px = wing.hinge[0] - r2 * math.sin(ph)
    vel += q * np.array([pz, 0, -px])
    z_w = np.array([-math.cos(alpha) * math.cos(ph), -math.cos(alpha) * math.sin(ph),
                    math.sin(alpha)])
    y_w = np.array([-math.sin(alpha) * math.cos(ph), -math.sin(alpha) * math.sin(ph),
                    -math.cos(alpha)])
    assert st.velocity == pytest.approx((vel @ z_w - 1j * vel @ y_w) / speed, abs=1e-6)
    h = 1e-4
    vd = (motion.state(ts + h).velocity - motion.state(ts - h).velocity) / (2 * h)
    assert st.acceleration == pytest.approx(vd + 1j * st.omega * st.velocity, abs=1e-5)
    beta = (motion.state(ts + h).angle - motion.state(ts - h).angle) / (2 * h)
    assert beta == pytest.approx(st.omega, abs=1e-6)


def test_body_history_is_interpolated_periodically():
    m = tiny_model(None, samples=64)
    t = np.arange(16) * PERIOD / 16 + 0.25 * PERIOD  # shifted, one period
    x = np.column_stack([np.sin(2 * np.pi * t / PERIOD), np.cos(2 * np.pi * t / PERIOD),
                         0 * t, 0 * t])
    body = m._body_samples(PERIOD, t, x)
    s = np.arange(64) / 64
    np.testing.assert_allclose(body[:, 0], np.sin(2 * np.pi * s), atol=2e-3)
    np.testing.assert_allclose(body[:, 1], np.cos(2 * np.pi * s), atol=2e-3)
    with pytest.raises(ValueError, match="4 distinct phases"):
        m._body_samples(PERIOD, t[:3], x[:3])


def test_symbolic_path_refused():
    with pytest.raises(TypeError, match="tabulate"):
        tiny_model(None).loads(hover_wing(), ca.SX.sym("t"), ca.SX.sym("x", 4))
    with pytest.raises(ValueError, match="chord=1"):
        _section.SectionCFD(grid=cfd.ellipse_grid(chord=2.0))


# -- flow runs ----------------------------------------------------------------------------------
def test_zero_flow_gives_zero_loads(tmp_path):
    loads = tiny_model(tmp_path).loads_numeric(hover_wing(flap=False), T, REST)
    assert np.all(np.isfinite(loads))
    assert np.max(np.abs(loads)) < 1e-14


def test_mirror_kinematics_mirror_loads(shared_cache):
    """Reflecting the wing motion in the body x-y plane: X_A stays, Z_A and M_A change sign."""
    m = tiny_model(shared_cache)
    a = m.loads_numeric(hover_wing(), T, REST)
    b = m.loads_numeric(hover_wing(mirror=True), T, REST)
    scale = np.abs(a).max(axis=0)
    assert np.all(scale > 0)
    np.testing.assert_allclose(b / scale, a * np.array([1, -1, -1]) / scale, atol=1e-8)


def test_density_scales_loads(shared_cache, monkeypatch):
    m = tiny_model(shared_cache)
    a = m.loads_numeric(hover_wing(), T, REST)
    calls = []
    monkeypatch.setattr(_periodic_run, "simulate", lambda *a, **k: calls.append(1))
    b = m.loads_numeric(hover_wing(density=2.5), T, REST)  # same 2D run: from the cache
    assert not calls
    np.testing.assert_allclose(b, 2.0 * a, rtol=1e-12)


def test_mean_lift_convention_against_quasi_steady(shared_cache):
    """Z_A negative (upward) and within a factor 2 of the quasi-steady model; nothing tuned."""
    wing = hover_wing()
    res = tiny_model(shared_cache).section_loads(wing, T, REST)
    qs = QuasiSteady().loads_numeric(wing, T, REST).mean(axis=0)
    assert res.mean[1] < 0 and qs[1] < 0
    assert 0.5 < res.mean[1] / qs[1] < 2.0
    assert res.cycles == 2 and res.changes.shape == (1,)
    assert 40 < res.reynolds < 60
    ax = res.plot()
    assert len(ax) == 2


def test_not_periodic_raises_with_change(shared_cache):
    m = tiny_model(shared_cache, cycle_tol=1e-3)
    with pytest.raises(cfd.CFDError, match=r"change .* > cycle_tol"):
        m.loads_numeric(hover_wing(), T, REST)


# -- derivative runs ----------------------------------------------------------------------------
def _linear_solver(grid, motion, nu, t_end, *, t0=0.0, moment_point=0j, options=None,
                   initial=None, callback=None, step=None):
    """Fake solver: section force = V_s, moment = Ω_s (linear in the body motion)."""
    t = np.linspace(t0, t_end, 801)
    states = [motion.state(s) for s in t]
    return cfd.FlowResult(t=t, force=np.array([s.velocity for s in states]),
                          moment=np.array([s.omega for s in states]),
                          angle=np.array([s.angle for s in states]), grid=grid, nu=nu,
                          moment_point=moment_point, final=None, steps=0)


def test_tabulate_derivatives_of_a_linear_section(monkeypatch):
    """With F' ∝ V_s the ±Δ differences are exact: ∂X_A/∂u = 2ρU_s S(z_wx² + y_wx²).

    (Up to the linear interpolation of the fake's 801 samples onto the phases: rtol 1e-5.)
    """
    monkeypatch.setattr(_periodic_run, "simulate", _linear_solver)
    wing = hover_wing()
    m = tiny_model(None)
    phase = np.arange(16) / 16
    s = 2 * np.pi * phase
    orbit = 0.1 * np.column_stack([np.sin(s), np.cos(s), 0 * phase])
    with ThreadPoolExecutor(2) as pool:
        tab = m.tabulate(wing, phase, orbit, {"u": 0.05, "w": 0.05, "q": 1.0}, executor=pool)
    assert isinstance(tab, Tabulated)
    geom = strip_geometry(wing)
    speed = reference_speed(wing, geom)
    R, _ = _section.wing_frames(wing, phase * PERIOD)
    yw, zw = R[:, :, 1], R[:, :, 2]
    x_u = 2 * wing.density * speed * geom.chord * geom.force_factor * (zw[:, 0]**2 + yw[:, 0]**2)
    np.testing.assert_allclose(tab.derivatives[:, 0, 0], x_u, rtol=1e-5)
    z_w = 2 * wing.density * speed * geom.chord * geom.force_factor * (zw[:, 2]**2 + yw[:, 2]**2)
    np.testing.assert_allclose(tab.derivatives[:, 1, 1], z_w, rtol=1e-5)
    direct = m.loads_numeric(wing, phase * PERIOD, np.column_stack([orbit, 0 * phase]))
    np.testing.assert_allclose(tab.orbit_loads, direct, rtol=1e-12)
    with pytest.raises(ValueError, match="delta"):
        m.tabulate(wing, phase, orbit, -1.0)


def test_tabulate_in_worker_processes_matches_serial(shared_cache, tmp_path):
    """Tasks pickle; the seven runs in a process pool equal the in-process runs."""
    wing = hover_wing()
    phase = np.arange(32) / 32
    delta = {"u": 0.05, "w": 0.05, "q": 1.0}
    with ProcessPoolExecutor(2) as pool:
        tab = tiny_model(tmp_path).tabulate(wing, phase, np.zeros((32, 3)), delta,
                                            executor=pool)
    serial = tiny_model(shared_cache).loads_numeric(wing, phase * PERIOD, REST)
    np.testing.assert_allclose(tab.orbit_loads, serial, rtol=1e-10, atol=1e-16)
    with pytest.warns(DeprecationWarning, match="averaged_derivatives"):
        mean = tiny_model(tmp_path).mean_derivatives(wing, delta, n_phase=32,
                                                     executor=ThreadPoolExecutor(1))
    # all seven runs from the cache
    np.testing.assert_allclose(mean.derivatives, tab.derivatives.mean(axis=0), rtol=1e-10)
    np.testing.assert_array_equal(mean.cycles, 2)
    # Damping derivatives have the quasi-steady sign (heave and surge damping).
    h = 1e-3
    qs = QuasiSteady()
    for j in (0, 1):
        dx = np.zeros((32, 4))
        dx[:, j] = h
        d_qs = (qs.loads_numeric(wing, phase * PERIOD, dx)
                - qs.loads_numeric(wing, phase * PERIOD, -dx)).mean(axis=0)[j] / (2 * h)
        assert np.sign(mean.derivatives[j, j]) == np.sign(d_qs) == -1


def test_loads_many_equals_loads_numeric_case_by_case(tmp_path):
    # several cases with different kinematics (the wing motions are closures: not picklable)
    # in worker processes equal the in-process calls
    wings = [hover_wing(), hover_wing(alpha=math.radians(30))]
    body = np.zeros((32, 4))
    body[:, 0] = 0.1
    calls = [(wings[0], T, REST), (wings[1], T, body)]
    model = tiny_model(tmp_path)
    with ProcessPoolExecutor(2) as pool:
        many = model.loads_many(calls, executor=pool)
    one = [tiny_model(None).loads_numeric(*c) for c in calls]
    for a, b in zip(many, one):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-16)
    assert not np.allclose(many[0], many[1])


def test_dask_executor(tmp_path):
    distributed = pytest.importorskip("distributed")
    wing = hover_wing()
    phase = np.arange(16) / 16
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2) as client:
        tab = tiny_model(tmp_path).tabulate(wing, phase, np.zeros((16, 3)), 0.05,
                                            executor=client.get_executor())
    serial = tiny_model(tmp_path).loads_numeric(wing, phase * PERIOD, np.zeros((16, 4)))
    np.testing.assert_allclose(tab.orbit_loads, serial, rtol=1e-12)


@pytest.mark.parametrize("stroke", [1, -1])
def test_revolving_wing_lift_is_the_translating_section_lift(stroke):
    """Constant φ̇ and α, horizontal stroke: −Z_A / (½ρU²·2S) equals C_L of cfd.translation.

    Checks the whole map (section velocity, 2D axes, ρU²c_s scale, S/c_s) on both strokes
    against a run built independently by ``cfd.translation``; the section flow is the mirror
    image of that run, which the symmetric solver reproduces to round-off.
    """
    alpha, rate = math.radians(40), 300.0

    def rotation(t):
        phi = 0.2 - stroke * rate * t
        a = alpha if stroke > 0 else math.pi - alpha
        y, e_s, n = ca.DM([0, 1, 0]), ca.DM([1, 0, 0]), ca.DM([0, 0, 1])
        xw = ca.cos(phi) * y - ca.sin(phi) * e_s
        zw = ca.cos(a) * (-ca.sin(phi) * y - ca.cos(phi) * e_s) + ca.sin(a) * n
        return ca.horzcat(xw, ca.cross(zw, xw), zw)

    wing = WingMotion(planform=BetaPlanform(0.01, 0.003, 0.55), hinge=(1e-3, 0, 1e-3),
                      pitch_axis=0.25, rotation=rotation, period=PERIOD, density=1.2,
                      kinematic_viscosity=1.0)
    geom = strip_geometry(wing)
    speed = rate * geom.radius
    kin = section_kinematics(wing, np.zeros((32, 3)), geom, speed)
    grid = cfd.ellipse_grid(thickness=0.2, n_mu=32, n_theta=64, far_field=8)
    opts = cfd.SolverOptions(min_boundary_layer_points=0)
    motion = kin.motion()
    res = cfd.simulate(grid, motion, 0.01, 3.0, moment_point=motion.pivot, options=opts)
    ref = cfd.simulate(grid, cfd.translation(speed=1.0, alpha=alpha), 0.01, 3.0, options=opts)
    keep = res.t >= 1.0
    loads = tiny_model(None)._body_loads(wing, geom, speed, res.t[keep] * geom.chord / speed
                                         / PERIOD, res.force[keep], res.moment[keep])
    c_v = -loads[:, 1] / (0.5 * wing.density * speed**2 * 2 * wing.planform.area)
    c_l = ref.coefficients(speed=1.0)["cy"][ref.t >= 1.0]
    assert c_l.mean() > 0.5
    np.testing.assert_allclose(c_v, c_l, rtol=1e-6, atol=1e-8)
