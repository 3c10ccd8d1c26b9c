"""Hover trim of the dronefly via the shooting solver (physics checks, not the paper's numbers)."""

import math

import numpy as np
import pytest

from periodic_flight.aero import QuasiSteady
from periodic_flight.flight import FlightModel, TrimError, TrimResult, load_insect, trim


@pytest.fixture(scope="module")
def dronefly_trim():
    return trim(FlightModel(load_insect("dronefly"), QuasiSteady()), bounds=None)


def test_dronefly_trims(dronefly_trim):
    r = dronefly_trim
    assert isinstance(r, TrimResult) and r.residual <= 1e-10
    # Periodic orbit with zero cycle means of u, w, theta (independent quadrature of samples).
    ts, xs = r.timepts, r.states
    assert xs[:, -1] == pytest.approx(xs[:, 0], abs=1e-8)
    means = np.trapezoid(xs[[0, 1, 3]], ts, axis=1)
    assert np.abs(means).max() < 1e-6
    # Physics (flight-model §13): the mean vertical force carries the weight, the angles are
    # tens of degrees, phi_bar near the geometric estimate of section 6 (about 3 deg).
    assert -r.mean_aero[1] == pytest.approx(r.weight_nd, rel=0.01)
    assert abs(r.mean_aero[0]) < 0.01 * r.weight_nd
    for name in ("alpha_d", "alpha_u"):
        assert 10.0 < r.params_deg[name] < 60.0
    assert r.params_deg["phi_bar"] == pytest.approx(3.0, abs=1.5)
    assert math.degrees(r.params["phi_bar"]) == pytest.approx(r.params_deg["phi_bar"])
    # Wing-inertial loads of the same order as the aerodynamic ones.
    ratio = np.abs(r.inertial_loads).max(axis=1) / np.abs(r.aero_loads).max(axis=1)
    assert ratio[0] > 0.1 and ratio[2] > 0.1
    assert "alpha_d" in repr(r)


def test_state_callable(dronefly_trim):
    r = dronefly_trim
    assert np.asarray(r.state(0.0)).ravel() == pytest.approx(r.x0, abs=1e-9)


def test_error_is_clear():
    err = TrimError("no hover", [1e-2, 5e-3], "free 'stroke_amplitude'")
    assert err.residual == 5e-3 and "hint: free" in str(err)


def test_plot_returns_a_control_plot(dronefly_trim):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cplt = dronefly_trim.plot()
    try:
        assert cplt.axes.shape == (2, 4) and len(cplt.figure.axes) == 8
        np.testing.assert_array_equal(cplt.lines[0, 0][0].get_ydata(), dronefly_trim.states[0])
        assert not cplt.axes[1, 3].axison  # the eighth panel: a residual history only
    finally:
        plt.close(cplt.figure)


_ANGLES = ("alpha_d", "alpha_u", "phi_bar")


@pytest.mark.parametrize("d_alpha, d_phi, dx", [(+8.0, +2.0, 0.0), (-6.0, -2.0, 0.02),
                                                 (+15.0, 0.0, -0.02)])
def test_robust_from_perturbed_guesses(dronefly_model, dronefly_hover, d_alpha, d_phi, dx):
    """The same root from guesses degrees away (angles and x(0) perturbed)."""
    p = dronefly_hover.params
    guess = {"alpha_d": p["alpha_d"] + math.radians(d_alpha),
             "alpha_u": p["alpha_u"] - math.radians(0.5 * d_alpha),
             "phi_bar": p["phi_bar"] + math.radians(d_phi)}
    r = trim(dronefly_model, params=guess, x0=np.asarray(dronefly_hover.x0) + dx)
    assert r.residual <= 1e-10
    for k in _ANGLES:
        assert r.params_deg[k] == pytest.approx(dronefly_hover.params_deg[k], abs=1e-6)


def test_multiple_shooting_and_bounded_paths_agree(dronefly_model, dronefly_hover):
    """Multiple shooting, and the bounded (ipopt, then Newton) path, find the same hover."""
    multi = trim(dronefly_model, method="multiple")
    box = {"alpha_d": (math.radians(5), math.radians(70)),
           "alpha_u": (math.radians(5), math.radians(70)),
           "phi_bar": (-math.radians(30), math.radians(30))}
    bounded = trim(dronefly_model, bounds=box)
    for r in (multi, bounded):
        assert r.residual <= 1e-10
        for k in _ANGLES:
            assert r.params_deg[k] == pytest.approx(dronefly_hover.params_deg[k], abs=1e-6)
        np.testing.assert_allclose(r.x0, dronefly_hover.x0, atol=1e-8)
