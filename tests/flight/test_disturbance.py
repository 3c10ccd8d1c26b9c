"""Validation of the linear hover models by nonlinear simulation (flight-model §12)."""

import dataclasses
import json

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import periodic_flight as pf
from periodic_flight.aero import QuasiSteady
from periodic_flight.flight import (
    DisturbanceResponse,
    FlightModel,
    NearestChange,
    averaged_model,
    disturbance_response,
    disturbance_responses,
    linearize,
    load_insect,
)
from periodic_flight.flight._disturbance import default_horizon

LABELS = ("Floquet (LTP)", "averaged (§11)", "cycle mean of A(t)")


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def linear(dronefly_model, dronefly_hover):
    """The three linear models, built once (about 7 s)."""
    sys = linearize(dronefly_model, dronefly_hover)
    return {"sys": sys, "averaged": averaged_model(dronefly_model, dronefly_hover),
            "cycle_mean": pf.average(sys)}


@pytest.fixture(scope="module")
def responses(dronefly_model, dronefly_hover, linear):
    """The four cases of §12 with the default (10-wingbeat) horizon."""
    return disturbance_responses(dronefly_model, dronefly_hover, **linear)


@pytest.fixture(scope="module")
def floquet(linear):
    return pf.floquet(linear["sys"])


def test_default_horizon_rule():
    # ceil(1 / (2 Re ρ)) clipped to 2 … 14: the paper's exponents give 11 (DF) and 3 (HM).
    assert default_horizon([0.0476 + 0.0961j, 0.0476 - 0.0961j, -0.115, -0.0144]) == 11
    assert default_horizon([0.199 + 0.562j, 0.199 - 0.562j, -0.747, -0.103]) == 3
    assert default_horizon([-0.1, -0.2]) == 14
    assert default_horizon([5.0]) == 2


def test_four_cases_default_horizon(responses):
    assert list(responses) == ["a", "b", "c", "d"]
    for case, r in responses.items():
        assert isinstance(r, DisturbanceResponse) and r.case == case
        # Our quasi-steady dronefly: Re ρ = 0.051 → 10 wingbeats, 40 samples each.
        assert r.horizon == 10 and r.timepts.size == 10 * 40 + 1
        for key in ("nonlinear", "ltp", "averaged", "cycle_mean"):
            history = getattr(r, key)
            assert history.shape == (4, r.timepts.size)
            # every prediction starts from the same δx(0)
            np.testing.assert_allclose(history[:, 0], r.initial_state, atol=1e-14)
        assert set(r.errors) == set(LABELS)
        for errors in r.errors.values():
            assert set(errors) == {"u", "w", "q", "theta", "overall"}
            assert all(np.isfinite(v) for v in errors.values())


def test_gust_and_pitch_initial_states(responses):
    np.testing.assert_array_equal(responses["c"].initial_state, [0.1, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(responses["d"].initial_state, [0.0, 0.0, 0.0, 0.2])
    assert responses["c"].name == "gust" and responses["d"].name == "pitch"


def test_mode_cases_excite_one_mode(responses, floquet):
    exponents = floquet.exponents
    pair = np.abs(exponents.imag) > 1e-9
    fast = np.argmin(np.where(pair, np.inf, exponents.real))
    for case, excited in (("a", pair), ("b", np.arange(4) == fast)):
        dx0 = responses[case].initial_state
        assert np.abs(dx0).max() == pytest.approx(0.1, rel=1e-12)
        a = np.abs(floquet.modal_amplitudes(dx0))
        assert a[excited].min() > 1e-2
        assert a[~excited].max() < 1e-12 * a.max()


def test_ltp_prediction_equals_initial_response(responses, linear):
    # Φ(t, 0) = P(t) e^{Rt} (the implementation) against the step maps of initial_response.
    r = responses["d"]
    ir = pf.initial_response(linear["sys"], r.timepts, r.initial_state)
    np.testing.assert_allclose(r.ltp, ir.states, rtol=0, atol=1e-8 * np.abs(ir.states).max())


def test_linear_predictions_close_for_small_disturbances(responses):
    # Measured: the LTP error is 0.6 % (a), 0.8 % (b), 6 % (c, θ grows to 0.44 rad), 0.9 % (d).
    for case in "abd":
        assert responses[case].errors["Floquet (LTP)"]["overall"] < 0.02
    assert responses["c"].errors["Floquet (LTP)"]["overall"] < 0.1
    # For the unstable mode the LTP model beats both LTI models (measured 0.006 vs 0.027, 0.014).
    e = {k: v["overall"] for k, v in responses["a"].errors.items()}
    assert e["Floquet (LTP)"] < e["cycle mean of A(t)"] < e["averaged (§11)"]


def test_ltp_error_is_second_order_in_the_amplitude(dronefly_model, dronefly_hover, linear):
    # Linearisation and simulation checked against each other: |δx_ltp - δx_nl| = O(ε²), so
    # halving ε quarters it (the error relative to the disturbance halves).
    errors = []
    for eps in (0.02, 0.01):
        rs = disturbance_responses(dronefly_model, dronefly_hover, ("a", "c"), horizon=6,
                                   amplitude=eps, **linear)
        errors.append([np.abs(r.ltp - r.nonlinear).max() for r in rs.values()])
    slopes = np.log2(np.array(errors[0]) / np.array(errors[1]))
    np.testing.assert_allclose(slopes, 2.0, atol=0.1)


def test_simulate_hook_is_used(dronefly_model, dronefly_hover, linear):
    # An independent nonlinear simulation (scipy's DOP853 on the same f) through the hook must
    # agree with the built-in CVODES one. The latter from a nearest hover (of zero change), which
    # every output must name.
    hp = dronefly_hover.problem
    p0 = np.array([dronefly_hover.params[name] for name in hp.free])
    calls = []

    def simulate(x_init, timepts):
        calls.append(np.array(x_init))
        sol = solve_ivp(lambda t, x: np.array(hp.f(t, x, p0)).ravel(), (0, timepts[-1]),
                        x_init, method="DOP853", t_eval=timepts, rtol=1e-10, atol=1e-12)
        return sol.y

    kw = {"horizon": 2, **linear}
    hooked = disturbance_response(dronefly_model, dronefly_hover, "pitch", simulate=simulate,
                                  **kw)
    phi = dronefly_hover.params["stroke_amplitude"]
    nearest = dataclasses.replace(dronefly_hover, nearest=NearestChange(
        vary="stroke_amplitude", original=phi, value=phi, change=0.0, fold_change=0.0))
    plain = disturbance_response(dronefly_model, nearest, "pitch", **kw)
    # one call for the reference orbit x₀(t) (from the same simulation), one for the case
    assert len(calls) == 2
    np.testing.assert_allclose(calls[0], dronefly_hover.x0, rtol=1e-14)
    np.testing.assert_allclose(calls[1], dronefly_hover.x0 + [0, 0, 0, 0.2], rtol=1e-14)
    assert hooked.simulated_by == "simulate" and plain.simulated_by == "cvodes"
    assert hooked.hover == "standard trim"
    assert plain.hover == nearest.describe() and "nearest hover" in repr(plain)
    assert plain.to_dict()["hover"] == nearest.describe()
    np.testing.assert_allclose(hooked.nonlinear, plain.nonlinear, atol=1e-6)
    assert not np.array_equal(hooked.nonlinear, plain.nonlinear)


def test_model_and_trim_must_match(dronefly_hover):
    hawk = FlightModel(load_insect("hawkmoth"), QuasiSteady())
    with pytest.raises(ValueError, match="trim: a hover of 'dronefly'"):
        disturbance_response(hawk, dronefly_hover, "gust")


def test_bad_arguments(dronefly_model, dronefly_hover, linear):
    with pytest.raises(ValueError, match="case='e'.*'gust'.*'pitch'"):
        disturbance_response(dronefly_model, dronefly_hover, "e", **linear)
    with pytest.raises(ValueError, match="timepts"):
        disturbance_response(dronefly_model, dronefly_hover, "c", timepts=[1, 2], **linear)
    with pytest.raises(ValueError, match="simulate"):
        disturbance_response(dronefly_model, dronefly_hover, "c", horizon=1, **linear,
                             simulate=lambda x, t: np.zeros((3, t.size)))


def test_to_dict_and_plot(responses):
    r = responses["a"]
    d = json.loads(json.dumps(r.to_dict()))
    assert d["case"] == "a" and d["name"] == "unstable-mode"
    assert d["errors"]["Floquet (LTP)"]["overall"] == r.errors["Floquet (LTP)"]["overall"]
    assert "unstable-mode" in repr(r)
    cplt = r.plot()
    axes = cplt.figure.axes
    assert len(axes) == 4 and cplt.axes.shape == (2, 2) and len(cplt.lines[0, 0]) == 4
    assert [ax.get_ylabel() for ax in axes] == ["δu / U", "δw / U", "δq · T", "δθ (rad)"]
    assert axes[-1].get_xlabel().startswith("t / T")
    assert [line.get_linestyle() for line in axes[0].lines[:3]] == ["-", "--", ":"]
