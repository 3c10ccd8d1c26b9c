"""LTP model of the hover (flight-model §9, §10): AD against the paper's central differences."""

import shutil

import numpy as np
import pytest
from scipy.integrate import quad

import periodic_flight as pf
from periodic_flight.flight import (
    INPUT_NAMES,
    KINEMATIC_PARAMETERS,
    NumericOptions,
    linearize,
    stability_analysis,
)
from periodic_flight.flight._functions import kink_times, trim_parameters


@pytest.fixture(scope="module")
def ltp_ad(dronefly_model, dronefly_hover):
    return linearize(dronefly_model, dronefly_hover)


@pytest.fixture(scope="module")
def exponents_ad(ltp_ad):
    return pf.floquet(ltp_ad).exponents


def _slope(deltas, errors):
    return np.polyfit(np.log(deltas), np.log(errors), 1)[0]


def test_system_layout(ltp_ad, dronefly_model):
    sys = ltp_ad
    assert isinstance(sys, pf.LTPSystem)
    assert sys.state_labels == ["u", "w", "q", "theta"]
    assert sys.input_labels == ["dPhi", "dphi_bar", "dalpha_d", "dalpha_u"]
    assert sys.period == 1.0
    # kinks declared: stroke reversals and the flip starts/ends (dt_r = 0.3)
    assert set(kink_times(dronefly_model)) <= set(np.round(sys.breakpoints, 12))
    assert {0.0, 0.5, 0.15, 0.35, 0.65, 0.85} == set(np.round(sys.breakpoints, 12))
    # theta row is q; theta enters u and w only through gravity
    A = sys.A(0.123)
    assert A[3] == pytest.approx([0.0, 0.0, 1.0, 0.0])
    assert sys.B(0.3)[3] == pytest.approx(np.zeros(4))


def test_inputs_by_signal_name_and_errors(dronefly_model, dronefly_hover, ltp_ad):
    sys = linearize(dronefly_model, dronefly_hover, inputs=("dalpha_u", "phi_bar"))
    assert sys.input_labels == ["dalpha_u", "dphi_bar"]
    t = np.array([0.1, 0.6])
    assert sys.B(t) == pytest.approx(ltp_ad.B(t)[:, :, [3, 1]], abs=1e-14)
    assert linearize(dronefly_model, dronefly_hover, inputs=()).ninputs == 0
    with pytest.raises(ValueError, match="method"):
        linearize(dronefly_model, dronefly_hover, method="forward")
    with pytest.raises(ValueError, match="inputs"):
        linearize(dronefly_model, dronefly_hover, inputs=("frequency",))
    with pytest.raises(ValueError, match="delta"):
        linearize(dronefly_model, dronefly_hover, method="central",
                  options=NumericOptions(delta=0.0))


def test_periodic(ltp_ad):
    t = np.linspace(0.0, 1.0, 23)
    assert ltp_ad.A(t + 1.0) == pytest.approx(ltp_ad.A(t), abs=1e-12)
    assert ltp_ad.A(1.0) == pytest.approx(ltp_ad.A(0.0), abs=1e-10)
    assert ltp_ad.B(t + 3.0) == pytest.approx(ltp_ad.B(t), abs=1e-12)


def test_floquet_matches_shooting_sensitivities(exponents_ad, dronefly_hover):
    # two algorithms: collocation of A(t) by AD here, CVODES sensitivities in the trim
    assert exponents_ad == pytest.approx(dronefly_hover.orbit.exponents, abs=1e-7)


def test_liouville(ltp_ad, exponents_ad):
    # sum of exponents = ln det Psi = integral of tr A over one period
    # (adaptive quadrature: along the orbit tr A(t) has sharp, not exactly located features
    # next to the reversals, where a blade element's velocity passes close to zero)
    inner = [b for b in ltp_ad.breakpoints if 0.0 < b < 1.0]
    trace, _ = quad(lambda t: np.trace(ltp_ad.A(t)), 0.0, 1.0, points=inner, limit=400,
                    epsabs=1e-12, epsrel=1e-10)
    assert exponents_ad.sum().real == pytest.approx(trace, rel=1e-8)
    assert abs(exponents_ad.sum().imag) < 1e-12


def test_B_against_finite_differences(dronefly_model, dronefly_hover, ltp_ad):
    f = pf.flight.hover_problem(dronefly_model, free=KINEMATIC_PARAMETERS).f
    p0 = trim_parameters(dronefly_hover)
    h = 1e-6
    for t in (0.07, 0.3, 0.62):
        x = dronefly_hover.orbit.orbit(t)
        cols = []
        for j in range(4):
            e = np.zeros(4)
            e[j] = h
            cols.append((np.array(f(t, x, p0 + e)) - np.array(f(t, x, p0 - e))).ravel() / (2 * h))
        fd = np.column_stack(cols)
        order = [KINEMATIC_PARAMETERS.index(k) for k in
                 [n for n, s in INPUT_NAMES.items() if s in ltp_ad.input_labels]]
        assert ltp_ad.B(t) == pytest.approx(fd[:, order], abs=1e-6 * np.abs(fd).max())


def test_central_differences_converge_at_second_order(dronefly_model, dronefly_hover, ltp_ad,
                                                      exponents_ad):
    """The paper's route against AD; measured orders (see the module docstring).

    Away from the stroke reversals the aerodynamic derivatives converge at O(Δ²) from
    Δ ≈ 5e-4 (measured pairwise orders 2.8, 2.0, 2.0 for Δ = 1e-3 … 1.25e-4: the largest error,
    in ∂M/∂w just outside the reversals, is pre-asymptotic at 1e-3 since the Munk moment of the
    added mass, #16; without it 2.0 from 1e-3); within them the smoothed lift sign varies on
    the scale δ|v| → 0, and the Floquet exponents reach O(Δ²) only for Δ ≲ 4e-4 (order ≈ 1
    between Δ = 1e-2 and 1e-3).
    """
    t = (np.arange(800) + 0.5) / 800
    far = np.min(np.abs(t[:, None] - np.array([0.0, 0.5, 1.0])), axis=1) > 0.05
    A_ad = ltp_ad.A(t)
    deltas = np.array([5e-4, 2.5e-4, 1.25e-4])
    errors = []
    for d in deltas:
        A_c = linearize(dronefly_model, dronefly_hover, method="central",
                        options=NumericOptions(delta=d), inputs=()).A(t)
        errors.append(np.abs(A_c - A_ad)[far].max())
    assert 1.8 < _slope(deltas, errors) < 2.3
    assert errors[-1] < 1e-6
    # exponents: O(delta^2) once delta resolves the reversals
    deltas = np.array([2e-4, 1e-4])
    errors = [np.abs(pf.floquet(linearize(dronefly_model, dronefly_hover, method="central",
                                          options=NumericOptions(delta=d), inputs=())).exponents
                     - exponents_ad).max() for d in deltas]
    assert 1.7 < _slope(deltas, errors) < 2.4
    assert errors[-1] < 1e-6


def test_central_at_the_papers_step(dronefly_model, dronefly_hover, exponents_ad):
    # delta = 0.01 (the paper's): not yet in the O(delta^2) regime, but close (measured 1.6e-4)
    sys = linearize(dronefly_model, dronefly_hover, method="central")
    rho = pf.floquet(sys).exponents
    assert np.abs(rho - exponents_ad).max() < 1e-3
    assert sys.input_labels == ["dPhi", "dphi_bar", "dalpha_d", "dalpha_u"]


def test_mode_structure(dronefly_model, dronefly_hover, ltp_ad):
    """§11: an unstable oscillatory pair, a fast and a slow subsidence, in all three models."""
    result = stability_analysis(dronefly_model, dronefly_hover, sys=ltp_ad)
    for which in ("floquet", "averaged", "cycle_mean"):
        assert result.has_reference_structure(which), (which, result)
    assert not result.is_stable()
    with pytest.warns(DeprecationWarning, match="StabilityAnalysis.is_stable is a method now"):
        assert not result.is_stable  # the former property, still answering
    osc, fast, slow = result.modes["floquet"]
    assert osc.growing and osc.period_wingbeats > 10
    assert fast.value.real < slow.value.real < 0
    assert osc.time_s == pytest.approx(osc.time_wingbeats * dronefly_model.scales.time)
    assert osc.time_wingbeats == pytest.approx(np.log(2) / osc.value.real)
    # dronefly: averaged and Floquet agree (flight-model §1), loosely
    assert 0.8 < result.growth_ratio("averaged") < 1.25
    assert result.multipliers == pytest.approx(np.exp(result.exponents))
    text = repr(result)
    assert "averaged (§11)" in text and "cycle mean of A(t)" in text and "doubles" in text
    handles = result.plot()
    assert handles.axes.shape == (1, 2)
    labels = [line.get_label() for line in handles.lines[0, 1]]
    assert labels == ["Floquet (LTP)", "averaged (§11)", "cycle mean of A(t)"]


def test_functions_are_built_once_per_model(dronefly_model, dronefly_hover, ltp_ad, monkeypatch):
    """A second linearisation and averaged model reuse the CasADi functions of the model."""
    from periodic_flight.flight import FlightModel, averaged_model

    averaged_model(dronefly_model, dronefly_hover)  # builds the fixed-point function

    def rebuild(*args, **kwargs):
        raise AssertionError("equations rebuilt")

    monkeypatch.setattr(FlightModel, "equations", rebuild)
    sys = linearize(dronefly_model, dronefly_hover)
    assert sys.A._fun is ltp_ad.A._fun and sys.B._fun is ltp_ad.B._fun
    t = np.array([0.1, 0.4, 0.77])
    assert np.array_equal(sys.A(t), ltp_ad.A(t))
    assert np.array_equal(sys.A(0.4), ltp_ad.A(t)[1])
    averaged_model(dronefly_model, dronefly_hover)
    # the cache is per model: an equal but distinct model builds its own functions
    other = FlightModel(dronefly_model.insect, dronefly_model.aero)
    with pytest.raises(AssertionError, match="rebuilt"):
        linearize(other, dronefly_hover)


def test_mapped_evaluation_in_chunks(ltp_ad):
    # more times than one mapped call takes (chunks, padded last chunk) against one by one
    t = np.linspace(0.0, 1.0, 301)
    many = ltp_ad.A(t)
    assert many.shape == (301, 4, 4)
    for i in (0, 150, 255, 256, 300):
        assert np.allclose(many[i], ltp_ad.A(float(t[i])), rtol=1e-14, atol=1e-14)


@pytest.mark.slow  # compiles A(t) with gcc: 2-15 s depending on the machine's load
@pytest.mark.skipif(shutil.which("gcc") is None, reason="jit=True needs a C compiler (gcc)")
def test_compiled_functions_give_the_same_values(dronefly_model, dronefly_hover, ltp_ad):
    sys = linearize(dronefly_model, dronefly_hover, inputs=(), jit=True)
    t = np.linspace(0.0, 1.0, 41)
    assert np.allclose(sys.A(t), ltp_ad.A(t), rtol=1e-14, atol=1e-14 * np.abs(ltp_ad.A(t)).max())
    assert sys.A(0.3) == pytest.approx(ltp_ad.A(0.3), rel=1e-14, abs=1e-14)
    again = linearize(dronefly_model, dronefly_hover, inputs=(), jit=True)
    assert again.A._fun.fun is sys.A._fun.fun  # compiled once per model
