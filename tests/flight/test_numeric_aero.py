"""The pipeline with a numeric aerodynamic model, tested with a cheap numeric stand-in.

``_NumericOnly`` hides a :class:`QuasiSteady` behind ``loads_numeric`` (``symbolic = False``),
so every result can be checked against the same physics solved directly (symbolic trim, AD
linearisation, AD averaged model).

Stand-ins:

* trim: Wang, Birch & Dickinson (2004) coefficients with the acceleration form of the added
  mass (the 2D fit alone carries only ~98.9 % of the dronefly's weight; the acceleration
  form's spurious mean lift makes it trim), against the default base (Dickinson 1999,
  impulse added mass): a different model in lift slope and in the body-acceleration terms;
* derivatives: Dickinson coefficients without added mass (no rate derivatives, which the ±Δ
  runs neglect, §9) and a large speed floor and smoothing (0.5 m/s, 0.3 rad), so that the
  loads are smooth on the Δ scale and the central differences are in their O(Δ²) range
  (measured: Floquet error 6.8e-6, 1.8e-6, 4.9e-7 at Δ = 0.02, 0.01, 0.005).
"""

import json

import numpy as np
import pytest

import periodic_flight as pf
from periodic_flight._quadrature import uniform_phase
from periodic_flight.aero import WANG_2004, AeroModel, QuasiSteady
from periodic_flight.flight import (
    FlightModel,
    NumericOptions,
    TrimError,
    TrimResult,
    analyze,
    averaged_model,
    linearize,
    load_insect,
    trim,
)
from periodic_flight.flight._defect_trim import CorrectedAero, numeric_trim_residual
from periodic_flight.flight._runs import orbit_samples, tabulated_model


def trim_numeric(model, **options):
    """The defect-correction trim (``trim`` of a numeric model) with these numeric options."""
    return trim(model, options=NumericOptions(**options))


class _NumericOnly(AeroModel):
    """A numeric-only model: ``loads_numeric`` of a QuasiSteady, no symbolic path."""

    symbolic = False

    def __init__(self, qs):
        self.qs = qs
        self.calls = 0

    def loads(self, wing, t, x, xdot=None):
        raise NotImplementedError("numeric only")

    def loads_numeric(self, wing, t, x, xdot=None):
        self.calls += 1
        return self.qs.loads_numeric(wing, t, x, xdot)


class _Serial:
    """An executor that runs each submitted call at once (checks the submit path)."""

    def __init__(self):
        self.submitted = 0

    def submit(self, fn, *args):
        from concurrent.futures import Future

        self.submitted += 1
        future = Future()
        future.set_result(fn(*args))
        return future


TRIM_STANDIN = QuasiSteady(coefficients=WANG_2004, added_mass="acceleration")
SMOOTH_STANDIN = QuasiSteady(added_mass="none", smoothing=0.3, speed_floor=0.5)


@pytest.fixture(scope="module")
def insect():
    return load_insect("dronefly")


@pytest.fixture(scope="module")
def reference_trim(insect):
    """The stand-in's physics trimmed directly (symbolic), about 3 s."""
    return trim(FlightModel(insect, TRIM_STANDIN))


@pytest.fixture(scope="module")
def numeric_hover(insect):
    """Defect-correction trim of the numeric stand-in, tol 1e-4 (4 iterations, about 20 s)."""
    return trim_numeric(FlightModel(insect, _NumericOnly(TRIM_STANDIN)), trim_tol=1e-4)


@pytest.fixture(scope="module")
def smooth(insect):
    """(symbolic model, its trim, the numeric wrapper model) of the smooth stand-in."""
    model = FlightModel(insect, SMOOTH_STANDIN)
    return model, trim(model), FlightModel(insect, _NumericOnly(SMOOTH_STANDIN))


# ---- the corrected model ------------------------------------------------------------------
def test_corrected_aero_adds_the_table_at_the_samples(insect, reference_trim):
    model = FlightModel(insect, QuasiSteady())
    phase = uniform_phase(64)
    t, x, xdot = orbit_samples(model, reference_trim, phase)
    wing = model.wing_motion(dict(reference_trim.params))
    rng = np.random.default_rng(3)
    table = rng.normal(size=(64, 3)) * 1e-4
    corrected = CorrectedAero.from_samples(QuasiSteady(), phase, table, wing.period)
    got = corrected.loads_numeric(wing, t, x, xdot)
    want = QuasiSteady().loads_numeric(wing, t, x, xdot) + table
    assert got == pytest.approx(want, rel=1e-12, abs=1e-15)


# ---- trim by defect correction ------------------------------------------------------------
def test_residual_vanishes_on_a_true_hover(insect, reference_trim):
    # the residual measure itself: zero (to trim accuracy) on the model's own hover
    r = numeric_trim_residual(FlightModel(insect, TRIM_STANDIN), reference_trim)
    assert r["residual"] < 1e-8


def test_defect_correction_converges_to_the_direct_trim(numeric_hover, reference_trim):
    h = numeric_hover
    assert isinstance(h, TrimResult) and h.solver == "defect-correction"
    assert h.defect.base == "quasi-steady" and h.defect.numeric_loads.shape == (256, 3)
    assert h.residual < 1e-4 and h.residual == h.residual_history[-1]
    assert h.iterations == h.residual_history.size <= 6
    assert np.all(np.diff(h.residual_history) < 0)  # contracts at every step
    # residual 1e-4 in the units of §5 is about 0.1° in the angles for the dronefly
    for name in h.free:
        assert np.degrees(h.params[name] - reference_trim.params[name]) == pytest.approx(
            0.0, abs=0.2), name
    # the numeric loads' mean vertical force is the direct trim's (0.99969 of the weight: the
    # rest is the body's oscillation on the orbit)
    ref = -reference_trim.mean_aero[1] / reference_trim.weight_nd
    assert -h.mean_aero[1] / h.weight_nd == pytest.approx(ref, abs=3e-3)
    # the trim's 7 panels and the residual history
    assert h.plot().axes[1, 3].get_lines()[0].get_ydata() == pytest.approx(h.residual_history)


@pytest.mark.slow
def test_defect_correction_to_tight_tolerance(insect, reference_trim):
    h = trim_numeric(FlightModel(insect, _NumericOnly(TRIM_STANDIN)), trim_tol=1e-7)
    for name in h.free:
        assert np.degrees(h.params[name] - reference_trim.params[name]) == pytest.approx(
            0.0, abs=1e-3), name
    assert h.x0 == pytest.approx(reference_trim.x0, abs=1e-5)


def test_no_convergence_raises_with_history(insect):
    aero = _NumericOnly(TRIM_STANDIN)
    with pytest.raises(TrimError, match="did not reach trim_tol") as info:
        trim_numeric(FlightModel(insect, aero), trim_tol=1e-9, max_iter=1)
    assert info.value.residuals.size == 1 and info.value.residual > 1e-4
    assert aero.calls == 1  # one numeric evaluation per iteration


def test_start_from_a_held_body_run_reaches_the_same_hover(insect, reference_trim):
    # seeded by ΔL of a held-body run at 35° (far from the hover at ~20°): the same hover
    aero = _NumericOnly(TRIM_STANDIN)
    start = {"alpha_d": np.radians(35.0), "alpha_u": np.radians(35.0),
             "phi_bar": np.radians(3.0)}
    h = trim_numeric(FlightModel(insect, aero), trim_tol=1e-4, start=start)
    assert h.residual < 1e-4
    assert aero.calls == h.iterations + 1  # the start run is one more numeric evaluation
    for name in h.free:
        assert np.degrees(h.params[name] - reference_trim.params[name]) == pytest.approx(
            0.0, abs=0.2), name
    with pytest.raises(ValueError, match="start: unknown"):
        trim_numeric(FlightModel(insect, aero), start={"alpha": 0.5})


class _Cached(_NumericOnly):
    """The numeric stand-in with a run cache directory (``cache_dir``) for the pipeline."""

    def __init__(self, qs, directory):
        super().__init__(qs)
        self.directory = str(directory)

    @property
    def cache_dir(self):
        return self.directory

    def __repr__(self):
        return f"_Cached({self.qs!r})"


def test_a_converged_trim_is_replayed_from_the_cache(insect, numeric_hover, tmp_path):
    # the first trim stores its last iteration; the second replays it: one symbolic trim and
    # one numeric evaluation, the same numbers bit for bit
    aero = _Cached(TRIM_STANDIN, tmp_path)
    first = trim_numeric(FlightModel(insect, aero), trim_tol=1e-4)
    assert aero.calls == first.iterations == numeric_hover.iterations
    for name in first.free:  # the stand-in without a cache trims the same way
        assert first.params[name] == numeric_hover.params[name]
    again = _Cached(TRIM_STANDIN, tmp_path)
    second = trim_numeric(FlightModel(insect, again), trim_tol=1e-4)
    assert again.calls == 1
    assert second.residual_history == pytest.approx(first.residual_history, rel=0, abs=0)
    assert second.x0 == pytest.approx(first.x0, rel=0, abs=0)
    assert second.defect.numeric_loads == pytest.approx(first.defect.numeric_loads, rel=0,
                                                        abs=0)
    for name in first.free:
        assert second.params[name] == first.params[name]
    # another tolerance, or another model setting: another entry, trimmed afresh
    other = _Cached(TRIM_STANDIN, tmp_path)
    trim_numeric(FlightModel(insect, other), trim_tol=5e-5)
    assert other.calls > 1
    changed = _Cached(QuasiSteady(coefficients=WANG_2004, added_mass="acceleration",
                                  n_span=13), tmp_path)
    trim_numeric(FlightModel(insect, changed), trim_tol=1e-4)
    assert changed.calls > 1


def test_base_must_be_symbolic():
    with pytest.raises(ValueError, match="symbolic"):
        NumericOptions(base=_NumericOnly(TRIM_STANDIN))


class _Scaled(AeroModel):
    """A symbolic model whose loads (so all its derivatives) are ``factor`` times another's."""

    name = "scaled"

    def __init__(self, inner, factor):
        self.inner, self.factor = inner, factor

    def loads(self, wing, t, x, xdot=None):
        return self.factor * self.inner.loads(wing, t, x, xdot)


@pytest.fixture(scope="module")
def no_added_mass(insect):
    """(quasi-steady without added mass, its direct trim, its numeric-only wrapper model)."""
    qs = QuasiSteady(added_mass="none")
    return qs, trim(FlightModel(insect, qs)), FlightModel(insect, _NumericOnly(qs))


def _assert_same_hover(h, direct):
    for name in h.free:
        assert np.degrees(h.params[name] - direct.params[name]) == pytest.approx(
            0.0, abs=2e-3), name
    assert h.x0 == pytest.approx(direct.x0, abs=1e-5)


def test_secant_steps_converge_where_the_plain_defect_correction_diverges(no_added_mass):
    # base = 0.45 × the numeric model: the defect correction's rate 1 - J_base⁻¹ J_num is
    # 1 - 1/0.45 = -1.22, measured as the residual's growth 1.22 per plain iteration
    qs, direct, model = no_added_mass  # direct: the independent solution
    start = {n: direct.params[n] for n in direct.free}
    options = {"base": _Scaled(qs, 0.45), "start": start}
    with pytest.raises(TrimError, match="grew three times") as info:
        trim_numeric(model, fallback="none", **options)
    assert np.all(np.diff(info.value.residuals) / info.value.residuals[:-1]
                  == pytest.approx(0.22, abs=0.03))
    h = trim_numeric(model, trim_tol=1e-6, fallback="secant", **options)
    assert h.residual < 1e-6 and h.iterations <= 8
    assert np.all(np.diff(h.residual_history[:3]) > 0)  # the growth that starts the steps
    _assert_same_hover(h, direct)


def test_newton_steps_converge_where_the_plain_defect_correction_diverges_fast(no_added_mass):
    # base = 0.25 × the numeric model: the plain rate 1 - 1/0.25 = -3 (the residual triples
    # per iteration); after two growths, Newton steps with the numeric model's own Jacobian
    # (its ±Δ derivatives, 7 one-sided runs) start from the least residual and converge
    qs, direct, model = no_added_mass
    start = {n: direct.params[n] for n in direct.free}
    h = trim_numeric(model, trim_tol=1e-6, base=_Scaled(qs, 0.25), start=start)
    r = np.asarray(h.residual_history)
    assert np.all(np.diff(r[:3]) > 0)  # the two growths that start the Newton steps
    assert r[3] < 0.1 * r[0]  # the first step, from the least residual, gains a digit
    assert h.residual < 1e-6 and h.iterations <= 8
    _assert_same_hover(h, direct)


def test_newton_steps_raise_with_their_history_when_the_budget_ends(no_added_mass):
    qs, direct, model = no_added_mass
    start = {n: direct.params[n] for n in direct.free}
    with pytest.raises(TrimError, match="Newton steps") as info:
        trim_numeric(model, trim_tol=1e-12, max_iter=5, base=_Scaled(qs, 0.25), start=start)
    assert len(info.value.residuals) == 5


def test_a_trim_by_newton_steps_is_replayed_from_the_cache(insect, no_added_mass, tmp_path):
    # the stored inputs are those of the polishing trim: one symbolic trim and one numeric
    # evaluation give the same numbers bit for bit; the steps' differences are in the key
    from periodic_flight.flight._defect_trim import _option_inputs

    qs, direct, _ = no_added_mass
    options = {"trim_tol": 1e-6, "base": _Scaled(qs, 0.25),
               "start": {n: direct.params[n] for n in direct.free}}
    aero = _Cached(qs, tmp_path)
    first = trim_numeric(FlightModel(insect, aero), **options)
    assert aero.calls > first.iterations  # the Jacobians' runs are not iterations
    again = _Cached(qs, tmp_path)
    second = trim_numeric(FlightModel(insect, again), **options)
    assert again.calls == 1
    assert second.residual_history == pytest.approx(first.residual_history, rel=0, abs=0)
    assert second.x0 == pytest.approx(first.x0, rel=0, abs=0)
    for name in first.free:
        assert second.params[name] == first.params[name]
    base = options["base"]
    for field in ({"delta": 0.02}, {"parameter_step": 0.02}):
        assert (_option_inputs(NumericOptions(**field), base)
                != _option_inputs(NumericOptions(), base)), field


def test_unknown_fallback_is_refused():
    with pytest.raises(ValueError, match="fallback='broyden'"):
        NumericOptions(fallback="broyden")


# ---- derivatives by ±Δ runs ---------------------------------------------------------------
def test_trim_orbit_is_an_orbit_of_the_tabulated_model(insect, smooth):
    _, tr, numeric = smooth
    tab = tabulated_model(numeric, tr, NumericOptions(delta=0.01))
    r = numeric_trim_residual(FlightModel(insect, tab), tr)
    assert r["residual"] < 1e-6  # interpolation of the loads between the 256 samples


def test_tabulated_floquet_exponents_converge_at_second_order(insect, smooth):
    model, tr, numeric = smooth
    rho_ad = pf.floquet(linearize(model, tr, inputs=())).exponents
    errors = []
    for delta in (0.01, 0.005):
        tab = tabulated_model(numeric, tr, NumericOptions(delta=delta))
        rho = pf.floquet(linearize(FlightModel(insect, tab), tr, inputs=())).exponents
        errors.append(np.abs(rho - rho_ad).max())
    assert errors[0] < 5e-6
    assert 3.0 < errors[0] / errors[1] < 5.0  # O(Δ²)


def test_tabulate_method_and_executor_are_used(insect, smooth):
    _, tr, numeric = smooth
    ex = _Serial()
    direct = tabulated_model(numeric, tr, NumericOptions(samples=32, executor=ex))
    assert ex.submitted == 7

    class WithTabulate(_NumericOnly):
        def tabulate(self, wing, phase, orbit, delta, *, xdot=None, executor=None):
            self.seen = (phase.size, orbit.shape, tuple(delta), xdot.shape)
            return direct

    aero = WithTabulate(SMOOTH_STANDIN)
    tab = tabulated_model(FlightModel(insect, aero), tr, NumericOptions(samples=32))
    assert tab.interpolation == "bspline"  # as asked, whatever the model's tabulate used
    np.testing.assert_array_equal(tab.derivatives, direct.derivatives)
    np.testing.assert_array_equal(tab.orbit_loads, direct.orbit_loads)
    U, T = numeric.scales.velocity, numeric.scales.time
    assert aero.seen[:2] == (32, (32, 4)) and aero.seen[3] == (32, 4)
    assert aero.seen[2] == pytest.approx((0.01 * U, 0.01 * U, 0.01 / T))


def test_control_matrix_by_parameter_runs(insect, smooth):
    model, tr, numeric = smooth
    sys_ad = linearize(model, tr)
    at_samples = np.arange(0, 256, 5) / 256  # the runs' samples
    between = np.linspace(0.0, 1.0, 40, endpoint=False) + 0.0071
    scale = np.abs(sys_ad.B(between)).max()
    errors = []
    for step in (0.02, 0.01):
        sys = linearize(numeric, tr, options=NumericOptions(parameter_step=step))
        assert sys.input_labels == sys_ad.input_labels
        errors.append(np.abs(sys.B(at_samples) - sys_ad.B(at_samples)).max())
    assert errors[1] < 2e-4 * scale
    assert 3.0 < errors[0] / errors[1] < 5.0  # O(δ²) at the samples
    # between samples: the periodic spline of B (measured 2.2e-4, rel 4e-4)
    assert np.abs(sys.B(between) - sys_ad.B(between)).max() < 1e-3 * scale


# ---- the averaged model (§11) -------------------------------------------------------------
def test_averaged_model_matches_ad(smooth):
    model, tr, numeric = smooth
    ref = averaged_model(model, tr)
    errors = []
    for delta in (0.01, 0.005):
        avg = averaged_model(numeric, tr, options=NumericOptions(delta=delta,
                                                                  parameter_step=delta))
        errors.append(np.abs(np.sort_complex(np.linalg.eigvals(avg.A))
                             - np.sort_complex(np.linalg.eigvals(ref.A))).max())
    d, r = avg.derivatives, ref.derivatives
    assert d.mean_loads == pytest.approx(r.mean_loads, abs=1e-6 * r.weight)
    assert d.pitch_inertia == pytest.approx(r.pitch_inertia, rel=1e-12)
    assert d.imbalance == pytest.approx(r.imbalance, abs=1e-6 * r.weight)
    assert avg.B == pytest.approx(ref.B, abs=1e-4 * np.abs(ref.B).max())
    assert errors[1] < 1e-5
    assert 3.0 < errors[0] / errors[1] < 5.0  # O(Δ²)


# ---- the analysis -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def numeric_analysis(insect, numeric_hover):
    return analyze(insect, aero=_NumericOnly(TRIM_STANDIN), hover=numeric_hover, bode=False)


def test_analyze_numeric_summary(insect, numeric_analysis, reference_trim):
    an = numeric_analysis
    # no flow memory: the disturbance cases are not run, and no nearest hover: both said
    assert any("not run" in n for n in an.notes) and any("nearest" in n for n in an.notes)
    s = json.loads(json.dumps(an.summary()))
    assert s["aero"] == "_NumericOnly" and s["trim"]["solver"] == "defect-correction"
    assert {"trim", "floquet", "averaged", "cycle_mean", "mode_structure",
            "disturbances"} <= set(s)
    # Floquet exponents against the AD linearisation of the same physics at its own trim:
    # they differ by the trim tolerance (1e-4) and the neglected body-acceleration (added
    # mass) terms of the ±Δ model (~1e-4, measured)
    rho = pf.floquet(linearize(FlightModel(insect, TRIM_STANDIN), reference_trim)).exponents
    assert np.sort_complex(an.stability.exponents) == pytest.approx(np.sort_complex(rho),
                                                                    abs=2e-3)
    assert an.stability.has_reference_structure()


# ---- the numeric twins of the previous release: deprecated, the same numbers ---------------
def _deprecated(name):
    import periodic_flight.flight as flight

    with pytest.warns(DeprecationWarning):
        return getattr(flight, name)


def test_deprecated_numeric_twins_give_the_pipelines_numbers(insect, smooth):
    _, tr, numeric = smooth
    options = NumericOptions(samples=32)
    t = np.array([0.05, 0.4, 0.77])
    old = _deprecated("linearize_numeric")(numeric, tr, samples=32)
    new = linearize(numeric, tr, options=options)
    np.testing.assert_array_equal(old.A(t), new.A(t))
    np.testing.assert_array_equal(old.B(t), new.B(t))
    old_avg = _deprecated("averaged_model_numeric")(numeric, tr)
    new_avg = averaged_model(numeric, tr, options=NumericOptions())
    np.testing.assert_array_equal(old_avg.A, new_avg.A)
    d = _deprecated("averaged_derivatives_numeric")(numeric, tr)
    np.testing.assert_array_equal(d.state_derivatives, new_avg.derivatives.state_derivatives)
    tab = _deprecated("tabulated_model")(numeric, tr, samples=32)
    np.testing.assert_array_equal(tab.derivatives, tabulated_model(numeric, tr,
                                                                   options).derivatives)


def test_deprecated_trim_and_analyze(insect, numeric_hover, numeric_analysis):
    aero = _NumericOnly(TRIM_STANDIN)
    with pytest.raises(TrimError, match="did not reach trim_tol"):
        _deprecated("trim_numeric")(FlightModel(insect, aero), tol=1e-9, max_iter=1)
    an = _deprecated("analyze_numeric")(insect, aero, hover=numeric_hover, bode=False)
    np.testing.assert_array_equal(an.stability.exponents,
                                  numeric_analysis.stability.exponents)
    assert not an.notes  # as before: no disturbances asked, no note on the nearest hover
    assert an.summary()["aero"] == "_NumericOnly"
    corrected = _deprecated("CorrectedAero").from_samples(
        QuasiSteady(), uniform_phase(8), np.zeros((8, 3)), numeric_hover.problem.model.scales.time)
    assert corrected.symbolic and corrected.name == "corrected"
