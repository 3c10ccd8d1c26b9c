"""Coupled simulation of the flight equations with a flow: order with a stand-in flow, and the
real section flow on a tiny grid for a fraction of a wingbeat (plumbing, not accuracy)."""

import dataclasses

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import periodic_flight.cfd as cfd
from periodic_flight.aero import AeroModel
from periodic_flight.cfd import CoupledSection
from periodic_flight.flight import FlightModel, load_insect
from periodic_flight.flight._coupled import (
    CoupledResult,
    coupled_simulation,
    equations_with_loads,
    make_simulator,
)

X_INIT = np.array([0.1, -0.05, 0.2, 0.1])  # u/U, w/U, qT, θ


@dataclasses.dataclass(frozen=True, eq=False)
class Damping(AeroModel):
    """Linear damping L = -D (u, w, q): the symbolic model of the stand-in flow."""

    D: np.ndarray

    def loads(self, wing, t, x, xdot=None):
        return -ca.DM(self.D) @ x[:3]


class DampingFlow:
    """Stand-in flow: fixed step ``dt``, loads -D b of the body motion it was last given."""

    def __init__(self, D, dt, t0, body):
        self.D, self.dt, self.time, self.body = D, dt, t0, np.asarray(body, dtype=float)

    def advance(self, body, rate):
        self.body = np.asarray(body) + self.dt * np.asarray(rate)
        self.time += self.dt
        return self.dt

    def loads(self):
        return -self.D @ self.body


@pytest.fixture(scope="module")
def dronefly():
    return load_insect("dronefly")


@pytest.fixture(scope="module")
def damping(dronefly):
    """Damping of about one body mass (and pitch inertia) per wingbeat."""
    T = 1.0 / dronefly.kinematics.frequency
    m, i_b = dronefly.total_mass, dronefly.body.pitch_inertia
    return np.array([[m / T, 0.2 * m / T, 0.0], [0.0, m / T, 0.0], [0.0, 0.0, i_b / T]])


def _reference(dronefly, D, timepts):
    """solve_ivp (DOP853, rtol 1e-12) of the model with the damping as its aerodynamics."""
    model = FlightModel(dronefly, Damping(D))
    t, x = ca.SX.sym("t"), ca.SX.sym("x", 4)
    f = ca.Function("f", [t, x], [model.equations(t, x)["xdot"]])
    sol = solve_ivp(lambda s, y: np.asarray(f(s, y)).ravel(), (timepts[0], timepts[-1]),
                    X_INIT, method="DOP853", t_eval=timepts, rtol=1e-12, atol=1e-13)
    return model, sol.y


def _errors(insect, D, coupling, steps_per_wingbeat):
    timepts = np.linspace(0.0, 0.5, 11)
    model, ref = _reference(insect, D, timepts)
    T = model.scales.time
    errors = []
    for n in steps_per_wingbeat:
        flow = DampingFlow(D, T / n, 0.0, model.scales.state_to_si(X_INIT)[:3])
        res = coupled_simulation(model, X_INIT, timepts, flow=flow, coupling=coupling)
        assert res.steps == n // 2
        np.testing.assert_allclose(res.states[:, 0], X_INIT, rtol=1e-14)
        errors.append(np.abs(res.states - ref).max())
    return model, ref, np.array(errors)


@pytest.mark.parametrize(("coupling", "order"), [("extrapolate", 2), ("hold", 1)])
def test_order_against_solve_ivp(dronefly, damping, coupling, order):
    """Massless wings (smooth equations): error / 2^p at every halving of the step."""
    insect = dataclasses.replace(dronefly, wing=dataclasses.replace(
        dronefly.wing, mass=0.0, inertia_x=0.0, inertia_y=0.0, inertia_z=0.0,
        inertia_xz=0.0))
    model, ref, errors = _errors(insect, damping, coupling, (16, 32, 64))
    slopes = -np.diff(np.log2(errors))
    assert np.all(np.abs(slopes - order) < 0.1), (errors, slopes)
    # the loads matter: the response without them differs by far more than the error
    free = coupled_simulation(model, X_INIT, np.linspace(0.0, 0.5, 11), coupling=coupling,
                              flow=DampingFlow(0 * damping, model.scales.time / 64, 0.0,
                                               np.zeros(3)))
    assert np.abs(free.states - ref).max() > 10 * errors[-1]


def test_order_with_flapping_wing_inertia(dronefly, damping):
    """The real wings: the flip's kinks cut RK4 to order 2 as well; fitted slope about 2."""
    _, _, errors = _errors(dronefly, damping, "extrapolate", (32, 64, 128, 256, 512))
    slope = -np.polyfit(np.log2([32, 64, 128, 256, 512]), np.log2(errors), 1)[0]
    assert abs(slope - 2.0) < 0.3, (errors, slope)


def test_given_loads_equations_match_the_model(dronefly, damping):
    """f(t, x, L(x)) of the loads-as-input equations = the model's own equations with L."""
    model = FlightModel(dronefly, Damping(damping))
    f = equations_with_loads(model)
    t, x = ca.SX.sym("t"), ca.SX.sym("x", 4)
    g = ca.Function("g", [t, x], [model.equations_si(t, x)["xdot"]])
    rng = np.random.default_rng(1)
    for _ in range(3):
        ts, xs = rng.uniform(0, 0.01), rng.normal(size=4) * np.array([0.3, 0.3, 30.0, 0.3])
        np.testing.assert_allclose(np.asarray(f(ts, xs, -damping @ xs[:3])).ravel(),
                                   np.asarray(g(ts, xs)).ravel(), rtol=1e-12, atol=1e-12)


def test_arguments_checked(dronefly, damping):
    model = FlightModel(dronefly, Damping(damping))
    flow = DampingFlow(damping, 1e-4, 0.0, np.zeros(3))
    with pytest.raises(ValueError, match="coupling"):
        coupled_simulation(model, X_INIT, [0, 0.1], flow=flow, coupling="implicit")
    with pytest.raises(ValueError, match="timepts"):
        coupled_simulation(model, X_INIT, [0.1, 0.0], flow=flow)
    with pytest.raises(ValueError, match="flow's time"):
        coupled_simulation(model, X_INIT, [0.5, 1.0], flow=flow)
    with pytest.raises(TypeError, match="no flow memory"):
        coupled_simulation(model, X_INIT, [0.0, 0.1])


# -- the real section flow, tiny grid --------------------------------------------------------
def _tiny_cfd():
    grid = cfd.ellipse_grid(thickness=0.3, n_mu=16, n_theta=32, far_field=4)
    return cfd.SectionCFD(grid=grid, options=cfd.SolverOptions(min_boundary_layer_points=0),
                          cache=None, samples=64)


def _uncoupled_loads(aero, model, x_init, wingbeats):
    """Loads (SI) of ``cfd.simulate`` with the body held at ``x_init``, at its step times (s)."""
    wing = model.wing_motion()
    body = model.scales.state_to_si(x_init)[:3]
    run = aero.section_run(wing, np.tile(body, (aero.samples, 1)))
    motion = run.kinematics.motion()
    unit = CoupledSection(aero, wing, body).time_unit
    ref = cfd.simulate(run.grid, motion, run.nu, wingbeats * wing.period / unit,
                       moment_point=motion.pivot, options=run.options)
    setup = aero._setup(wing)
    geom, speed = setup.geometry, setup.speed
    loads = aero._body_loads(wing, geom, speed, ref.t * unit / wing.period, ref.force,
                             ref.moment)
    return ref.t * unit, loads, ref.steps


def test_real_flow_runs_and_frozen_body_loads_match_uncoupled(dronefly):
    """Huge body mass, no gravity: the body stays put and the coupled loads are those of the
    uncoupled periodic-motion run (``cfd.simulate``) of the same constant body motion."""
    heavy = dataclasses.replace(dronefly, body=dataclasses.replace(
        dronefly.body, mass=1e12 * dronefly.body.mass,
        pitch_inertia=1e12 * dronefly.body.pitch_inertia))
    aero = _tiny_cfd()
    model = FlightModel(heavy, aero, gravity=False)
    timepts = np.linspace(0.0, 0.05, 6)
    x_init = np.array([0.1, -0.05, 0.0, 0.1])  # q = 0: θ and u stay (u̇ = -q w)
    res = coupled_simulation(model, x_init, timepts)
    assert isinstance(res, CoupledResult) and res.steps > 5
    assert np.all(np.isfinite(res.states)) and np.all(np.isfinite(res.step_loads))
    assert np.abs(res.states - x_init[:, None]).max() < 1e-9
    t, loads, steps = _uncoupled_loads(aero, model, x_init, 0.05)
    # cfd.simulate shortens its last one or two steps to land on t_end; before them the
    # steps are the same
    assert abs(steps - res.steps) <= 1
    k = steps - 2
    np.testing.assert_allclose(res.step_times[:k] * model.scales.time, t[:k], rtol=1e-12)
    scale = np.abs(loads).max(axis=0)
    assert np.all(scale > 0)
    np.testing.assert_allclose(res.step_loads[:k] / scale, loads[:k] / scale, atol=1e-8)


def test_real_flow_moves_the_body_as_its_loads_say(dronefly):
    """The dronefly (gravity on) over 0.05 wingbeat: the states agree with solve_ivp of the
    equations driven by the uncoupled loads (body held at x(0)) to 2 % of their change (the
    body moves by ~1 %, so do the loads), and the hook returns the function's states."""
    aero = _tiny_cfd()
    model = FlightModel(dronefly, aero)
    timepts = np.linspace(0.0, 0.05, 6)
    res = coupled_simulation(model, X_INIT, timepts)
    assert np.all(np.isfinite(res.states))
    t, loads, _ = _uncoupled_loads(aero, model, X_INIT, 0.05)
    f = equations_with_loads(model)
    sc = model.scales
    sol = solve_ivp(lambda s, y: np.asarray(f(s, y, [np.interp(s, t, v) for v in loads.T])
                                            ).ravel(),
                    (0.0, t[-1]), sc.state_to_si(X_INIT), t_eval=timepts * sc.time,
                    method="DOP853", rtol=1e-10, atol=1e-12)
    ref = np.array([sc.state_from_si(v) for v in sol.y.T]).T
    change = np.abs(res.states - X_INIT[:, None]).max(axis=1)
    assert np.all(change > 1e-3)
    assert np.all(np.abs(res.states - ref).max(axis=1) < 0.02 * change)
    sim = make_simulator(model)
    np.testing.assert_array_equal(sim(X_INIT, timepts), res.states)


def test_result_plot(dronefly, damping):
    import matplotlib.pyplot as plt

    model = FlightModel(dronefly, Damping(damping))
    flow = DampingFlow(damping, model.scales.time / 32, 0.0,
                       model.scales.state_to_si(X_INIT)[:3])
    res = coupled_simulation(model, X_INIT, np.linspace(0.0, 0.25, 6), flow=flow)
    cplt = res.plot()
    try:
        assert cplt.axes.shape == (5, 1)
        np.testing.assert_allclose(cplt.lines[0, 0][0].get_ydata(), res.states[0])
        assert "8 steps" in repr(res)
    finally:
        plt.close("all")
