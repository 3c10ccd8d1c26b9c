"""The nonlinear hover as a python-control system, against linearize, finite differences,
the CVODES disturbance simulation and the LTP closed loops (quasi-steady dronefly)."""

import control as ct
import numpy as np
import pytest

import periodic_flight as pf
from periodic_flight.aero import AeroModel
from periodic_flight.flight import (
    FlightModel,
    FlightSystem,
    disturbance_response,
    linearize,
    nonlinear_system,
)

#: Times away from the reversals and flip ends (0, ±0.15, 0.5 ± 0.15 wingbeats).
TIMES = (0.07, 0.27, 0.42, 0.71)
#: solve_ivp tolerances of the comparisons (the default rtol 1e-3 is far too loose).
TIGHT = {"rtol": 1e-9, "atol": 1e-13}


@pytest.fixture(scope="module")
def ltp_sys(dronefly_model, dronefly_hover):
    return linearize(dronefly_model, dronefly_hover)


@pytest.fixture(scope="module")
def nl(dronefly_model, dronefly_hover):
    return nonlinear_system(dronefly_model, dronefly_hover)


@pytest.fixture(scope="module")
def one_input(dronefly_model, dronefly_hover):
    """(LTP model, nonlinear system) with the one input dα_d."""
    return (linearize(dronefly_model, dronefly_hover, inputs=["alpha_d"]),
            nonlinear_system(dronefly_model, dronefly_hover, inputs=["dalpha_d"]))


def test_is_a_python_control_system_named_as_linearize(nl, ltp_sys):
    assert isinstance(nl, ct.NonlinearIOSystem) and isinstance(nl, FlightSystem)
    assert nl.state_labels == ltp_sys.state_labels == ["u", "w", "q", "theta"]
    assert nl.output_labels == nl.state_labels
    assert nl.input_labels == ltp_sys.input_labels
    assert nl.isctime()
    # the orbit is an exact solution: zero deviation, zero input -> zero derivative
    for t in TIMES:
        assert np.all(nl.dynamics(t, np.zeros(4), np.zeros(4)) == 0.0)


def test_linearization_along_the_orbit_is_linearize(nl, ltp_sys):
    for t in TIMES:
        lin = nl.linearize(0, 0, t=t)
        scale = np.abs(ltp_sys.A(t)).max()
        assert np.abs(lin.A - ltp_sys.A(t)).max() < 1e-12 * scale
        assert np.abs(lin.B - ltp_sys.B(t)).max() < 1e-12 * scale
        assert lin.state_labels == nl.state_labels and lin.input_labels == nl.input_labels


def test_central_differences_of_the_dynamics_converge_to_linearize(nl, ltp_sys):
    """The right-hand side itself, differenced: second order, 1e-8 at step 1e-4."""
    def jac(t, h):
        zero = np.zeros(4)
        A = np.column_stack([(nl.dynamics(t, h * e, zero) - nl.dynamics(t, -h * e, zero))
                             / (2 * h) for e in np.eye(4)])
        B = np.column_stack([(nl.dynamics(t, zero, h * e) - nl.dynamics(t, zero, -h * e))
                             / (2 * h) for e in np.eye(4)])
        return np.hstack([A, B])

    for t in TIMES:
        exact = np.hstack([ltp_sys.A(t), ltp_sys.B(t)])
        errors = [np.abs(jac(t, h) - exact).max() for h in (1e-3, 1e-4)]
        assert errors[1] < 1e-8
        assert 1.7 < np.log10(errors[0] / errors[1]) < 2.3  # O(h²)
        # python-control's own (forward-difference) linearisation of the same system
        fwd = ct.NonlinearIOSystem.linearize(nl, np.zeros(4), np.zeros(4), t=t)
        assert np.abs(np.hstack([fwd.A, fwd.B]) - exact).max() < 2e-6


def test_linearize_needs_a_time(nl):
    with pytest.raises(TypeError, match="time-periodic"):
        nl.linearize(0, 0)


def test_open_loop_response_equals_the_cvodes_simulation(dronefly_model, dronefly_hover, nl):
    """The pitch case of flight-model §12, 2 wingbeats: python-control's solve_ivp on the
    deviations against CVODES on the absolute state (orbit integrated alike)."""
    ref = disturbance_response(dronefly_model, dronefly_hover, "pitch", horizon=2)
    resp = ct.input_output_response(nl, ref.timepts, 0, ref.initial_state,
                                    solve_ivp_method="LSODA", solve_ivp_kwargs=TIGHT)
    assert np.abs(resp.states - ref.nonlinear).max() < 1e-6
    assert np.abs(ref.nonlinear).max() > 0.19  # a real nonlinear run


def test_feedback_keeps_names_and_closes_the_loop_on_the_nonlinear_model(one_input):
    """ct.feedback(nl, K), K = LQR of the averaged model: the nonlinear closed loop from a
    small pitch disturbance ε approaches the LTP closed loop at O(ε)."""
    sys1, nl1 = one_input
    K, _, _ = ct.lqr(pf.average(sys1), np.eye(4), np.eye(1))
    loop = ct.feedback(nl1, K)
    assert isinstance(loop, ct.InterconnectedSystem)
    assert loop.input_labels == ["dalpha_d"] and loop.output_labels == ["u", "w", "q", "theta"]
    t = np.linspace(0.0, 2.0, 81)
    linear = ct.feedback(sys1, K)
    gaps = []
    for eps in (1e-3, 1e-4):
        x0 = [0.0, 0.0, 0.0, eps]
        resp = ct.input_output_response(loop, t, 0, x0, solve_ivp_kwargs=TIGHT)
        ref = pf.initial_response(linear, t, x0)
        gaps.append(np.abs(resp.states - ref.states).max() / eps)
    assert gaps[1] < 1e-3
    assert 5 < gaps[0] / gaps[1] < 20  # the nonlinear part, O(ε²): the time reaches A(t)


def test_feedback_with_a_periodic_gain(one_input):
    """ct.feedback(nl, periodic_lqr(...).gain): the periodic LQR around the nonlinear model."""
    sys1, nl1 = one_input
    res = pf.periodic_lqr(sys1, np.eye(4), np.eye(1))
    loop = ct.feedback(nl1, res.gain)
    t = np.linspace(0.0, 1.5, 61)
    x0 = [0.0, 0.0, 0.0, 1e-4]
    resp = ct.input_output_response(loop, t, 0, x0, solve_ivp_kwargs=TIGHT)
    ref = pf.initial_response(res.closed_loop, t, x0)
    assert np.abs(resp.states - ref.states).max() < 1e-3 * 1e-4


def test_a_numeric_model_is_refused_with_the_way_out(dronefly_model, dronefly_hover):
    class Numeric(AeroModel):
        symbolic = False

        def loads_numeric(self, wing, t, x, xdot=None):
            return np.zeros((np.size(t), 3))

    model = FlightModel(dronefly_model.insect, Numeric())
    with pytest.raises(TypeError, match="numeric.*coupled_simulation"):
        nonlinear_system(model, dronefly_hover)


def test_bad_input_names_are_refused(dronefly_model, dronefly_hover):
    with pytest.raises(ValueError, match="inputs"):
        nonlinear_system(dronefly_model, dronefly_hover, inputs=["alpha"])
