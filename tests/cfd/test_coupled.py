"""CoupledSection: the section flow driven by a body motion given step by step.

Tiny grid of ``test_section`` (17 x 32 nodes, Re 50): plumbing and exactness of the
superposition, not the flow's accuracy.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

import periodic_flight.cfd as cfd
from periodic_flight.aero import CoupledFlow
from periodic_flight.cfd._adapter._coupled import CoupledSection
from periodic_flight.cfd._adapter._section_motion import section_kinematics

from .test_section import hover_wing, tiny_model

BODY = np.array([0.3, -0.2, 20.0])  # u, w (m/s), q (rad/s)


def _constant(model, wing, body):
    """SectionRun and periodic motion of the body motion held at ``body``."""
    run = model.section_run(wing, np.tile(body, (model.samples, 1)))
    return run, run.kinematics.motion()


def _fields(s):
    return np.array([s.angle, s.velocity.real, s.velocity.imag, s.omega, s.acceleration.real,
                     s.acceleration.imag, s.alpha])


def test_held_body_motion_is_the_periodic_section_motion():
    model, wing = tiny_model(None), hover_wing()
    cs = CoupledSection(model, wing, BODY)
    _, motion = _constant(model, wing, BODY)
    for t in (0.0, 0.37, 1.9, 4.1):
        np.testing.assert_allclose(_fields(cs.motion.state(t)), _fields(motion.state(t)),
                                   atol=1e-12)


def test_linear_body_motion_by_hand():
    """b(t) = b₀ + ḃ(t - t₀): V_s, Ω_s those of the constant motion at b(t); V̇ + iΩV and Ω̇
    by central differences; β by quadrature of Ω_s (the ḃ part by the trapezoidal rule:
    error ∝ |ḃ_q| (t - t₀)³, measured 4.3e-5 |ḃ_q| (t - t₀)³ here)."""
    model, wing = tiny_model(None), hover_wing()
    cs = CoupledSection(model, wing, BODY)
    rate = np.array([4.0, -3.0, 2000.0])  # per solver time unit
    t0, beta0 = 0.8, 0.1
    cs.motion.hold(t0, beta0, BODY, rate)
    for t in (0.8, 0.83, 0.96):
        s = cs.motion.state(t)
        _, frozen = _constant(model, wing, BODY + rate * (t - t0))
        ref = frozen.state(t)
        assert s.velocity == pytest.approx(ref.velocity, abs=1e-12)
        assert s.omega == pytest.approx(ref.omega, abs=1e-12)
        h = 1e-5
        a, b = cs.motion.state(t + h), cs.motion.state(t - h)
        vdot = (a.velocity - b.velocity) / (2 * h)
        assert s.acceleration == pytest.approx(vdot + 1j * s.omega * s.velocity, abs=1e-6)
        assert s.alpha == pytest.approx((a.omega - b.omega) / (2 * h), abs=1e-5)
        angle = beta0 + quad(lambda x: cs.motion.state(x).omega, t0, t, epsabs=1e-13)[0]
        assert s.angle == pytest.approx(angle, abs=1e-4 * rate[2] * (t - t0) ** 3 + 1e-12)


def test_held_body_flow_equals_uncoupled_simulate():
    """Constant body motion: the step-by-step flow is cfd.simulate's to round-off."""
    model, wing = tiny_model(None), hover_wing()
    run, motion = _constant(model, wing, BODY)
    t_end = 0.2 * run.kinematics.period
    ref = cfd.simulate(run.grid, motion, run.nu, t_end, moment_point=motion.pivot,
                       options=run.options)
    cs = CoupledSection(model, wing, BODY)
    force, moment = [cs.section_loads()[0]], [cs.section_loads()[1]]
    while cs.flow.t < t_end - 1e-12:
        cs.advance(BODY)
        f, m = cs.section_loads()
        force.append(f)
        moment.append(m)
    # simulate shortens its last one or two steps to land on t_end; up to there the steps
    # are the same
    assert abs(cs.flow.steps - ref.steps) <= 1 and ref.t[-1] == t_end
    every = run.options.record_every
    idx = np.unique(np.r_[0:ref.steps + 1:every, ref.steps])
    same = ref.t < t_end - 2.0 * ref.final.dt - 1e-12
    assert same.sum() > 10
    force, moment = np.array(force)[idx][same], np.array(moment)[idx][same]
    assert np.abs(force - ref.force[same]).max() < 1e-12 * np.abs(ref.force).max()
    assert np.abs(moment - ref.moment[same]).max() < 1e-12 * np.abs(ref.moment).max()


def test_loads_are_those_of_loads_numeric():
    """Two cycles with the body held: the loads of the second are SectionCFD.loads_numeric's
    (same strip-similarity mapping, SI), at the flow's own times."""
    model, wing = tiny_model(None, samples=64), hover_wing()
    model = type(model)(**{**model.__dict__, "options": cfd.SolverOptions(
        min_boundary_layer_points=0, record_every=1)})
    cs = CoupledSection(model, wing, BODY)
    period = wing.period / cs.time_unit
    times, loads = [], []
    while cs.flow.t < 2 * period - 1e-12:
        cs.advance(BODY)
        if cs.flow.t > period + 1e-12 and cs.flow.steps % 37 == 0:
            times.append(cs.time)
            loads.append(cs.loads())
    assert len(times) >= 5
    ref = model.loads_numeric(wing, np.array(times),
                              np.tile(np.append(BODY, 0.0), (len(times), 1)))
    scale = np.abs(ref).max(axis=0)
    np.testing.assert_allclose(np.array(loads) / scale, ref / scale, atol=1e-9)


def test_continue_from_initial_flow():
    model, wing = tiny_model(None), hover_wing()
    a = CoupledSection(model, wing, BODY)
    for _ in range(10):
        a.advance(BODY, (1.0, 0.0, 100.0))
    b = CoupledSection(model, wing, BODY, t0=a.time, initial_flow=a.flow)
    for cs in (a, b):
        for _ in range(5):
            cs.advance(BODY, (1.0, 0.0, 100.0))
    assert a.flow.steps == b.flow.steps == 15
    np.testing.assert_allclose(b.loads(), a.loads(), rtol=1e-11)
    # the same flow one wingbeat earlier: the same loads (periodic kinematics)
    c = CoupledSection(model, wing, BODY, t0=b.time - wing.period, initial_flow=b.flow)
    assert c.time == pytest.approx(b.time - wing.period, rel=1e-12)
    np.testing.assert_allclose(c.loads(), b.loads(), rtol=1e-9)


def test_arguments_checked():
    model, wing = tiny_model(None), hover_wing()
    a = CoupledSection(model, wing, BODY)
    a.advance(BODY)
    with pytest.raises(ValueError, match="start at the flow's time"):
        CoupledSection(model, wing, BODY, t0=0.0, initial_flow=a.flow)
    # the model's coupled-flow ability gives one, a CoupledFlow of the aero interface
    flow = model.coupled_flow(wing, BODY)
    assert isinstance(flow, CoupledSection) and isinstance(flow, CoupledFlow)
    assert flow.time == 0.0 and flow.loads().shape == (3,)
    with pytest.raises(ValueError, match="initial_body"):
        CoupledSection(model, wing, (0.0, math.nan, 0.0))
    with pytest.raises(ValueError, match="finite"):
        a.advance((0.0, 0.0, math.inf))


def test_unit_motions_are_section_kinematics():
    """The superposition uses section_kinematics of the rest and the three unit motions."""
    model, wing = tiny_model(None), hover_wing()
    cs = CoupledSection(model, wing, BODY)
    setup = model._setup(wing)
    geom, speed = setup.geometry, setup.speed
    for j, unit in enumerate(cs.motion.units):
        ref = section_kinematics(wing, np.tile(np.eye(3)[j], (model.samples, 1)), geom, speed)
        np.testing.assert_array_equal(unit.kinematics.velocity, ref.velocity)
        np.testing.assert_array_equal(unit.kinematics.omega, ref.omega)


def test_periodic_flow_starts_a_coupled_flow_on_the_orbit(tmp_path):
    # a periodic run ends exactly on a whole number of periods; its end state starts a
    # coupled flow at t0 = 0 whose loads are the run's loads at the end of its last cycle
    model = tiny_model(str(tmp_path), cycle_tol=0.5, max_cycles=6)
    wing = hover_wing()
    t = np.linspace(0.0, wing.period, 16, endpoint=False)
    x = np.zeros((16, 4))
    flow = model.periodic_flow(wing, t, x)
    run = model.section_run(wing, np.zeros((model.samples, 3)))
    cycles = flow.t / run.kinematics.period
    assert cycles >= 2 and abs(cycles - round(cycles)) < 1e-12
    cs = CoupledSection(model, wing, (0.0, 0.0, 0.0), t0=0.0, initial_flow=flow)
    assert cs.time == 0.0
    end = model.section_loads(wing, np.array([(1.0 - 1e-12) * wing.period]), x[:1]).loads[0]
    np.testing.assert_allclose(cs.loads(), end, rtol=1e-6, atol=1e-9 * np.abs(end).max())
    # a state off the period is refused
    late = dataclasses.replace(flow, t=flow.t + 3.0 * flow.dt,
                               frame=dataclasses.replace(flow.frame, t=flow.t + 3.0 * flow.dt))
    with pytest.raises(ValueError, match="initial_flow"):
        CoupledSection(model, wing, (0.0, 0.0, 0.0), t0=0.0, initial_flow=late)
    averaged = tiny_model(None, max_cycles=20, average=cfd.PhaseAverage())
    with pytest.raises(ValueError, match="periodic run"):
        averaged.periodic_flow(wing, t, x)


def test_simulate_lands_on_t_end_with_bounded_step_ratio():
    # the last steps before t_end are shortened (one or two equal steps of at least dt/2), so
    # a run ends exactly at t_end and the Adams-Bashforth step ratio stays within [1/2, 2]
    g = cfd.circle_grid(n_mu=32, n_theta=32, far_field=8)
    res = cfd.simulate(g, cfd.translation(speed=1.0), 1 / 40, 1.2345,
                       options=cfd.SolverOptions(min_boundary_layer_points=0))
    assert res.final.t == 1.2345
    dts = np.diff(res.t)
    ratio = dts[1:] / dts[:-1]
    assert ratio.min() >= 0.5 - 1e-9 and ratio.max() <= 2.0 + 1e-9
    cont = cfd.simulate(g, cfd.translation(speed=1.0), 1 / 40, 2.0, t0=1.2345,
                        initial=res.final, options=cfd.SolverOptions(min_boundary_layer_points=0))
    assert cont.final.t == 2.0
    assert (np.diff(cont.t)[0] / dts[-1]) <= 2.0 + 1e-9
