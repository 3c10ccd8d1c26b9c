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


# ---- the trim branches on ShootingError.reason, never on the wording of the message -------
class _FailsFirst:
    """An orbit problem whose first solve raises ``error``; later solves are the real ones."""

    def __init__(self, problem, error, calls):
        self.problem, self.error, self.calls = problem, error, calls

    def solve(self, *args, **kwargs):
        self.calls.append((kwargs.get("stall"), kwargs.get("fallback")))
        if len(self.calls) == 1:
            raise self.error
        return self.problem.solve(*args, **kwargs)


@pytest.mark.parametrize("reason, second", [
    ("stalled", (None, False)),     # the weight can be carried: Newton again, default stall
    ("max_iter", (None, True)),     # not a stall: straight to the bounded solve
])
def test_trim_retries_a_stalled_newton_by_its_reason(reason, second, dronefly_model,
                                                     monkeypatch):
    from periodic_flight.flight import _shooting_trim
    from periodic_flight.shooting import ShootingError

    real, calls = _shooting_trim.orbit_problem, []
    # worded unlike any solver message: only the reason can steer the trim
    error = ShootingError("Newton gave up", [1.0, 0.9], "a hint", reason=reason)
    monkeypatch.setattr(_shooting_trim, "orbit_problem",
                        lambda *a, **k: _FailsFirst(real(*a, **k), error, calls))
    result = _shooting_trim.shooting_trim(dronefly_model)
    assert result.residual <= 1e-10
    assert calls == [(_shooting_trim.QUICK_STALL, False), second]


@pytest.mark.parametrize("reason", ["time_limit", "eval_time_limit"])
def test_a_timed_out_trim_is_not_diagnosed_and_keeps_its_reason(reason, dronefly_model,
                                                               monkeypatch):
    from periodic_flight.flight import _nearest, _shooting_trim, nearest_hover
    from periodic_flight.shooting import ShootingError

    real, calls = _shooting_trim.orbit_problem, []
    monkeypatch.setattr(_shooting_trim, "orbit_problem", lambda *a, **k: _FailsFirst(
        real(*a, **k), ShootingError("too slow", [1.0], "raise it", reason=reason), calls))
    monkeypatch.setattr(_shooting_trim, "max_weight_fraction", _never)
    with pytest.raises(TrimError, match="this slow when the body's dynamics") as info:
        _shooting_trim.shooting_trim(dronefly_model)
    assert info.value.reason == reason and info.value.timed_out
    assert info.value.max_weight_fraction is None and len(calls) == 1
    # nearest_hover does not search for a fold after a time-out: it re-raises
    calls.clear()
    monkeypatch.setattr(_nearest, "_nearest_after", _never)
    with pytest.raises(TrimError) as again:
        nearest_hover(dronefly_model)
    assert again.value.reason == reason


def _never(*args, **kwargs):
    raise AssertionError("not to be called after a time-out")
