r"""The complete hover analysis of one insect: what ``periodic-flight analyze`` runs.

Pipeline (model reference §8–§12):

1. trim — the standard hover (free α_d, α_u, φ̄), or, when the model cannot carry the weight
   with the measured kinematics, the **nearest hover** (smallest relative change of Φ, said in
   every output);
2. the LTP model of small deviations from the orbit (:func:`linearize`, A(t) by AD) and its
   Floquet analysis;
3. the two LTI approximations, named apart: the classic *averaged model of §11* (body on the
   fixed point, cycle-mean derivatives, no wing inertia) and the *cycle mean of A(t)*;
4. the four disturbance cases of §12 (nonlinear simulation against both linear predictions);
5. the Bode-style comparison of the averaged model with the LTP harmonic transfer function
   (fundamental and first sidebands) for the pitch-control input δφ̄.

:func:`analyze` returns a :class:`FlightAnalysis`; :meth:`FlightAnalysis.write` writes
``summary.json``, ``report.md``, the figures (PNG) and ``orbit.npz``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..ltp import PeriodicMatrix

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["FlightAnalysis", "analyze", "paper_results", "AERO_MODELS"]

#: Aerodynamic models ``analyze`` knows by name.
AERO_MODELS = ("quasi-steady", "cfd")

#: Input of the Bode comparison and the outputs shown (pitch control by the mean stroke angle).
BODE_INPUT = "phi_bar"
BODE_OUTPUTS = ("u", "q")

_CASES = ("a", "b", "c", "d")

#: Names of the three linear predictions (as in the stability and disturbance results).
_LTP, _AVG, _CMEAN = "Floquet (LTP)", "averaged (§11)", "cycle mean of A(t)"


def paper_results(insect: str) -> dict:
    """Published results of Wu & Sun (2012) for a built-in insect ({} if none).

    Returns
    -------
    dict
        ``trim`` (α_d, α_u, φ̄ in degrees), ``measured``, ``floquet`` and ``averaged`` (lists
        of complex roots per wingbeat, pairs once with Im > 0), ``notes``, ``source``.
    """
    path = resources.files("periodic_flight.flight").joinpath("data", "reference",
                                                              "wu-sun-2012.toml")
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    entry = data.get(insect)
    if entry is None:
        return {}
    out = dict(entry)
    for key in ("floquet", "averaged"):
        out[key] = [complex(re, im) for re, im in entry.get(key, [])]
    out["source"] = data.get("source", "")
    return out


class Stopwatch:
    """Wall time of consecutive stages: ``lap(name)`` ends one; ``timing()`` adds the total."""

    def __init__(self):
        self._start = self._clock = time.perf_counter()
        self._laps = {}

    def lap(self, name: str) -> None:
        now = time.perf_counter()
        self._laps[name] = now - self._clock
        self._clock = now

    def timing(self) -> MappingProxyType:
        return MappingProxyType({**self._laps, "total": time.perf_counter() - self._start})


def _make_aero(aero):
    from ..aero import AeroModel, QuasiSteady

    if isinstance(aero, AeroModel):
        return aero
    if aero in ("quasi-steady", "qs", None):
        return QuasiSteady()
    if aero == "cfd":
        from ..cfd import SectionCFD

        return SectionCFD()
    raise ValueError(f"aero={aero!r}: use one of {AERO_MODELS} or an AeroModel instance")


def _aero_name(aero) -> str:
    from ..aero import QuasiSteady
    from ..cfd import SectionCFD

    if isinstance(aero, QuasiSteady):
        return "quasi-steady"
    return "cfd" if isinstance(aero, SectionCFD) else type(aero).__name__


def _roots(values) -> list:
    return [{"re": float(np.real(v)), "im": float(np.imag(v))} for v in values]


@dataclass(frozen=True, repr=False, eq=False)
class FlightAnalysis:
    """Everything ``periodic-flight analyze`` computes for one insect.

    Attributes
    ----------
    insect : Insect
        The data.
    aero : str
        Name of the aerodynamic model.
    model : FlightModel
    trim : TrimResult or NearestHover
        The hover used (a :class:`NearestHover` says which datum was changed).
    sys : LTPSystem
        LTP model (states u, w, q, theta; inputs dPhi, dphi_bar, dalpha_d, dalpha_u).
    averaged : control.StateSpace
        Averaged model of §11.
    cycle_mean : control.StateSpace
        Cycle mean of A(t) (first-order averaging of ``sys``).
    stability : StabilityAnalysis
        Floquet exponents and both sets of LTI eigenvalues, modes, doubling times.
    disturbances : Mapping[str, DisturbanceResponse]
        The cases of §12 that were run.
    bode : Mapping[str, object]
        Summary of the Bode comparison (largest gap between the averaged model and the LTP
        fundamental, per output); empty if not run.
    timing_s : Mapping[str, float]
        Wall time of each stage.
    notes : tuple of str
        What was not run, or run differently, and why (repeated in the summary and report).
    """

    insect: object
    aero: str
    model: object = field(repr=False)
    trim: object = field(repr=False)
    sys: object = field(repr=False)
    averaged: object = field(repr=False)
    cycle_mean: object = field(repr=False)
    stability: object = field(repr=False)
    disturbances: Mapping = field(repr=False)
    bode: Mapping = field(repr=False)
    timing_s: Mapping = field(repr=False)
    _bode: object = field(default=None, repr=False)
    notes: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "bode", _deep_freeze(self.bode))
        object.__setattr__(self, "notes", tuple(self.notes))

    # ---- what was changed ----------------------------------------------------------------
    @property
    def nearest(self):
        """The :class:`NearestHover` if the kinematics were changed, else None."""
        from ._nearest import NearestHover

        t = self.trim
        return t if isinstance(t, NearestHover) and t.change != 0 else None

    @property
    def hover_note(self) -> str:
        """One line for every output: the standard trim, or the nearest hover and its change."""
        n = self.nearest
        if n is None:
            return "standard trim with the measured kinematics"
        lam = n.max_weight_fraction
        carried = "" if lam is None or not np.isfinite(lam) else (
            f"; with the measured kinematics the model carries at most {100 * lam:.2f} % of "
            "the weight")
        return n.describe() + carried

    def __repr__(self) -> str:
        return (f"FlightAnalysis({self.insect.name}, {self.aero}; {self.hover_note})\n"
                f"{self.stability!r}")

    # ---- summary.json ------------------------------------------------------------------
    def summary(self) -> dict:
        """The JSON-ready summary (the schema of ``summary.json``)."""
        tr = self.trim
        xs = np.asarray(tr.states)
        ptp = np.ptp(xs, axis=1)
        st = self.stability
        n = self.nearest
        out = {
            "insect": self.insect.name,
            "aero": self.aero,
            "hover": self.hover_note,
            "trim": {
                "alpha_d_deg": tr.params_deg["alpha_d"],
                "alpha_u_deg": tr.params_deg["alpha_u"],
                "phi_bar_deg": tr.params_deg["phi_bar"],
                "stroke_amplitude_deg": tr.params_deg["stroke_amplitude"],
                "residual": float(tr.residual),
                "iterations": int(tr.iterations),
                "solver": tr.solver,
                "x0": [float(v) for v in tr.x0],
                "mean_vertical_force_per_weight": float(-tr.mean_aero[1] / tr.weight_nd),
            },
            "nearest_hover": None if n is None else {
                "vary": n.vary, "change": float(n.change), "fold_change": float(n.fold_change),
                "original_deg": math.degrees(n.original), "value_deg": math.degrees(n.value),
                "max_weight_fraction": None if n.max_weight_fraction is None
                else float(n.max_weight_fraction)},
            "orbit": {"peak_to_peak": {"u": float(ptp[0]), "w": float(ptp[1]),
                                       "q": float(ptp[2]), "theta_deg": math.degrees(ptp[3])},
                      "units": "u, w in U; q in rad per wingbeat (q T); theta in degrees"},
            "floquet": {"exponents": _roots(st.exponents),
                        "multipliers": _roots(st.multipliers),
                        "modes": [_mode(m) for m in st.modes["floquet"]],
                        "units": "per wingbeat"},
            "averaged": {"model": "averaged model of §11 (fixed point, cycle-mean "
                                  "derivatives, no wing inertia)",
                         "eigenvalues": _roots(st.averaged_eigenvalues),
                         "modes": [_mode(m) for m in st.modes["averaged"]],
                         "fixed_point_imbalance_per_weight": [float(v) for v in st.imbalance]},
            "cycle_mean": {"model": "cycle mean of A(t) along the orbit",
                           "eigenvalues": _roots(st.cycle_mean_eigenvalues),
                           "modes": [_mode(m) for m in st.modes["cycle_mean"]]},
            "mode_structure": {k: list(st.structure(k)) for k in ("floquet", "averaged",
                                                                  "cycle_mean")},
            "disturbances": {k: r.to_dict() for k, r in self.disturbances.items()},
            "bode": _thaw(self.bode),
            "notes": list(self.notes),
            "timing_s": {k: float(v) for k, v in self.timing_s.items()},
            "wingbeat_period_s": float(self.model.scales.time),
        }
        return out

    # ---- report.md ----------------------------------------------------------------------
    def report(self) -> str:
        """The Markdown report: our results beside the paper's, gaps stated and explained."""
        return _report(self)

    # ---- figures and files --------------------------------------------------------------
    def figures(self) -> dict:
        """Matplotlib figures by file stem: orbit, stability, modes, disturbances, bode."""
        figs = {"orbit": self.trim.plot(), "stability": self.stability.plot().figure,
                "floquet_modes": self.stability.floquet.plot().figure}
        for case, resp in self.disturbances.items():
            figs[f"disturbance_{case}"] = resp.plot()
        if self.bode:
            figs["bode"] = _bode_figure(self)
        return figs

    def write(self, out, *, figures: bool = True) -> dict:
        """Write ``summary.json``, ``report.md``, ``orbit.npz`` and the PNG figures to ``out``.

        Returns
        -------
        dict
            File kind → path.
        """
        import matplotlib.pyplot as plt

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        paths = {}
        start = time.perf_counter()
        if figures:
            for stem, fig in self.figures().items():
                paths[stem] = out / f"{stem}.png"
                fig.savefig(paths[stem], dpi=110)
                plt.close(fig)
        summary = self.summary()  # the written one also times the figures
        summary["timing_s"]["figures"] = time.perf_counter() - start
        summary["timing_s"]["total"] += summary["timing_s"]["figures"]
        tr = self.trim
        paths["orbit.npz"] = out / "orbit.npz"
        np.savez(paths["orbit.npz"], t=np.asarray(tr.timepts), states=np.asarray(tr.states),
                 state_names=np.array(["u", "w", "q", "theta"]),
                 aero_loads=np.asarray(tr.aero_loads),
                 inertial_loads=np.asarray(tr.inertial_loads),
                 monodromy=np.asarray(self.stability.floquet.monodromy),
                 params=np.array([tr.params[k] for k in sorted(tr.params)]),
                 param_names=np.array(sorted(tr.params)))
        paths["summary.json"] = out / "summary.json"
        paths["summary.json"].write_text(json.dumps(summary, indent=2) + "\n",
                                         encoding="utf-8")
        paths["report.md"] = out / "report.md"
        paths["report.md"].write_text(self.report(), encoding="utf-8")
        return paths


def _deep_freeze(obj):
    """Read-only view of nested dicts (lists become tuples)."""
    if isinstance(obj, Mapping):
        return MappingProxyType({k: _deep_freeze(v) for k, v in obj.items()})
    if isinstance(obj, (list, tuple)):
        return tuple(_deep_freeze(v) for v in obj)
    return obj


def _thaw(obj):
    """JSON-ready copy of a frozen nested mapping."""
    if isinstance(obj, Mapping):
        return {k: _thaw(v) for k, v in obj.items()}
    if isinstance(obj, tuple):
        return [_thaw(v) for v in obj]
    return obj


def _mode(m) -> dict:
    return {"kind": m.kind, "re": m.value.real, "im": m.value.imag,
            "time_wingbeats": m.time_wingbeats, "time_s": m.time_s, "growing": m.growing}


@dataclass(frozen=True, eq=False)
class _BodeData:
    """The sub-models of the Bode comparison and the LTP harmonic transfer function."""

    ltp: object
    lti: object
    htf: object


class _Column(PeriodicMatrix):
    """Column j of a periodic matrix, evaluated (vectorised) through the matrix itself."""

    def __init__(self, matrix: PeriodicMatrix, j: int):
        self._matrix, self._j = matrix, int(j)
        self.period = matrix.period
        self.shape = (matrix.shape[0], 1)

    @property
    def breakpoints(self) -> tuple:
        return self._matrix.breakpoints

    def _eval(self, t):
        return np.asarray(self._matrix(t))[:, [self._j]]

    def __call__(self, t):
        values = np.asarray(self._matrix(t))
        return values[..., [self._j]]


def _bode_data(sys, averaged, omega) -> _BodeData:
    """Fundamental and first sidebands of the LTP model for BODE_INPUT → BODE_OUTPUTS."""
    import warnings

    import control

    from ..ltp import harmonic_transfer, ltp
    from ..ltp._harmonic_transfer import HarmonicTruncationWarning

    j = sys.input_labels.index("d" + BODE_INPUT)
    rows = [sys.state_labels.index(o) for o in BODE_OUTPUTS]
    C = np.eye(sys.nstates)[rows]
    sub = ltp(sys.A, _Column(sys.B, j), C, period=sys.period,
              states=sys.state_labels, inputs=["d" + BODE_INPUT], outputs=list(BODE_OUTPUTS),
              breakpoints=sys.breakpoints, name=sys.name)
    ja = list(averaged.input_labels).index("d" + BODE_INPUT)
    lti = control.ss(np.asarray(averaged.A), np.asarray(averaged.B)[:, [ja]], C,
                     np.zeros((len(rows), 1)), inputs=["d" + BODE_INPUT],
                     outputs=list(BODE_OUTPUTS), name=averaged.name)
    with warnings.catch_warnings():
        # A(t) has kinks at the stroke reversals: its harmonics decay slowly; the estimate
        # is reported in the summary instead
        warnings.simplefilter("ignore", HarmonicTruncationWarning)
        # 64 harmonics of the factors (512 samples): within 1e-6 of the adaptive choice
        # (2048 samples, 4x the cost) for the dronefly
        H = harmonic_transfer(sub, omega, harmonics=1, padding=64)
    return _BodeData(sub, lti, H)


def _bode_summary(data: _BodeData) -> dict:
    H = data.htf
    omega = np.asarray(H.omega)
    G = np.asarray(data.lti(1j * omega))  # (p, m, nw)
    out = {"input": "d" + BODE_INPUT, "outputs": list(BODE_OUTPUTS),
           "models": "averaged model of §11 vs LTP fundamental and first sidebands",
           "omega_rad_per_wingbeat": [float(omega[0]), float(omega[-1])],
           "htf_relative_truncation_estimate": float(H.relative_truncation_error), "gap_db": {}}
    band = omega <= math.pi  # below half the wingbeat frequency: where the body modes live
    out["gap_band_rad_per_wingbeat"] = [float(omega[band][0]), float(omega[band][-1])]
    for i, name in enumerate(BODE_OUTPUTS):
        g00 = np.abs(H.element(0, 0).frdata[i, 0])
        ga = np.abs(G[i, 0])
        side = np.maximum(np.abs(H.element(1, 0).frdata[i, 0]),
                          np.abs(H.element(-1, 0).frdata[i, 0]))
        gap = 20 * np.log10(g00[band] / ga[band])
        k = int(np.argmax(np.abs(gap)))
        out["gap_db"][name] = {"max_abs_db": float(abs(gap[k])),
                               "at_omega": float(omega[band][k]),
                               "max_sideband_over_peak_fundamental_db":
                                   float(20 * np.log10(side.max() / g00.max()))}
    return out


def bode_stage(sys, averaged, run: bool, say, watch: Stopwatch, name: str):
    """The Bode comparison of an analysis: ``(summary, data)``, or ``({}, None)`` if not run."""
    if not run:
        return {}, None
    say(f"{name}: Bode comparison")
    data = _bode_data(sys, averaged, _bode_omega())
    info = _bode_summary(data)
    watch.lap("bode")
    return info, data


def _bode_omega():
    # body modes live at 0.01 ... 1 rad per wingbeat; the wingbeat itself at 2π
    return np.logspace(-2.5, math.log10(3 * 2 * math.pi), 160)


def _bode_figure(an: FlightAnalysis):
    import matplotlib.pyplot as plt

    from ..ltp import bode_compare

    data = an._bode
    plt.figure(figsize=(8, 8))  # python-control draws into the current figure
    cplt = bode_compare(data.ltp, data.lti, sidebands=1, htf=data.htf, dB=True,
                        title=f"{an.insect.name}: averaged (§11) vs LTP, input δφ̄")
    for ax in cplt.axes[-1]:
        ax.set_xlabel("ω (rad per wingbeat)")
    return cplt.figure


def analyze(insect, *, aero="quasi-steady", hover=None, nearest: bool = True,
            disturbances=_CASES, bode: bool = True, progress=None) -> FlightAnalysis:
    """Trim, linearise and analyse the hover of one insect (model reference §8–§12).

    Parameters
    ----------
    insect : str, path, Insect or FlightModel
        A built-in name (``periodic-flight insects``), a TOML file, loaded data, or a model
        (then ``aero`` is ignored).
    aero : str or AeroModel
        ``"quasi-steady"`` (default), ``"cfd"`` (:class:`periodic_flight.cfd.SectionCFD`) or
        an aerodynamic model instance. A numeric (non-symbolic) model is analysed by
        :func:`analyze_numeric`: trim by defect correction, derivatives by ±Δ runs.
    hover : TrimResult or NearestHover, optional
        A hover of this model already computed (skips the trim).
    nearest : bool, default True
        When the model cannot carry the weight with the measured kinematics, analyse the
        nearest hover (smallest relative change of Φ) instead of failing; it is reported.
    disturbances : sequence of str
        Cases of §12 to simulate (``()`` for none).
    bode : bool
        Run the LTI-vs-LTP Bode comparison.
    progress : callable, optional
        Called with a short message before each stage (e.g. ``print``).

    Returns
    -------
    FlightAnalysis

    Raises
    ------
    TrimError
        No hover (and ``nearest`` is False, or no nearby hover exists).

    Examples
    --------
    >>> from periodic_flight.flight import analyze
    >>> an = analyze("dronefly")                         # doctest: +SKIP
    >>> an.stability.has_reference_structure()           # doctest: +SKIP
    True
    >>> paths = an.write("out/dronefly")                 # doctest: +SKIP
    """
    from ..ltp import average
    from ._disturbance import _case
    from ._eom import FlightModel
    from ._insect import Insect, load_insect
    from ._linearize import linearize
    from ._stability import stability_analysis
    from ._trim import trim

    say = progress or (lambda msg: None)
    watch = Stopwatch()
    # check the cheap arguments before the expensive stages
    disturbances = (disturbances,) if isinstance(disturbances, str) else tuple(disturbances)
    disturbances = tuple(dict.fromkeys(_case(c) for c in disturbances))
    if isinstance(insect, FlightModel):
        model = insect
    else:
        data = insect if isinstance(insect, Insect) else load_insect(insect)
        model = FlightModel(data, _make_aero(aero))
    aero_name = _aero_name(model.aero)
    data = model.insect
    if not model.aero.symbolic:  # CFD or another numeric model: defect correction, ±Δ runs
        from ._numeric_analyze import analyze_numeric

        notes = []
        if nearest:
            notes.append("no nearest hover for numeric aerodynamic models: the defect-"
                         "correction trim raises TrimError if the hover does not exist")
        an = analyze_numeric(model, hover=hover, bode=bode, disturbances=disturbances,
                             progress=progress)
        return dataclasses.replace(an, aero=aero_name, notes=an.notes + tuple(notes))
    if hover is None:
        say(f"{data.name}: trim ({aero_name})")
        hover = trim(model, nearest=nearest)
    watch.lap("trim")
    say(f"{data.name}: LTP model and Floquet analysis")
    sys = linearize(model, hover)
    from ._averaged import averaged_model

    avg = averaged_model(model, hover)
    stab = stability_analysis(model, hover, sys=sys, averaged=avg)
    cmean = average(sys)
    watch.lap("linear_models")
    responses = {}
    if disturbances:
        from ._disturbance import disturbance_responses

        say(f"{data.name}: disturbance simulations {tuple(disturbances)}")
        responses = disturbance_responses(model, hover, cases=tuple(disturbances), sys=sys,
                                          averaged=avg, cycle_mean=cmean)
        watch.lap("disturbances")
    bode_info, bode_data = bode_stage(sys, avg, bode, say, watch, data.name)
    return FlightAnalysis(insect=data, aero=aero_name, model=model, trim=hover, sys=sys,
                          averaged=avg, cycle_mean=cmean, stability=stab,
                          disturbances=MappingProxyType(responses),
                          bode=MappingProxyType(bode_info), timing_s=watch.timing(),
                          _bode=bode_data)


# ---- the Markdown report ----------------------------------------------------------------
def _fmt_root(v) -> str:
    v = complex(v)
    if abs(v.imag) > 1e-12:
        return f"{v.real:+.4f} ± {abs(v.imag):.4f}i"
    return f"{v.real:+.4f}"


def _by_mode(modes) -> dict:
    return {m.kind: m.value for m in modes}


def _paper_modes(values) -> dict:
    from ._stability import identify_modes

    full = []
    for v in values:
        full += [v, v.conjugate()] if v.imag else [v]
    return _by_mode(identify_modes(full, 1.0))


def _report(an: FlightAnalysis) -> str:
    s = an.summary()
    paper = paper_results(an.insect.name)
    tr, st = an.trim, an.stability
    L = [f"# Hover analysis: {an.insect.name} ({an.aero} aerodynamics)", ""]
    L += [f"*{an.insect.description}*", "",
          f"**Hover used:** {an.hover_note}.", ""]
    L += [f"**Note:** {n}." for n in an.notes] + ([""] if an.notes else [])
    if an.nearest is not None:
        L += ["The standard trim (free α_d, α_u, φ̄) does not exist with this aerodynamic "
              "model and the measured kinematics: the model cannot carry the whole weight "
              "on a periodic orbit. As the model reference §8 asks, no coefficient was "
              "changed; the analysis uses the *nearest hover*, the smallest relative change of "
              f"{an.nearest.vary} for which the trim exists. Every number below is for that "
              "hover.", ""]
    # ---- trim table
    L += ["## Trim (model reference §8)", "",
          "| | ours | paper | paper (measured) |", "|---|---|---|---|"]
    pt, pm = paper.get("trim", {}), paper.get("measured", {})
    for key, label in (("alpha_d_deg", "α_d"), ("alpha_u_deg", "α_u"),
                       ("phi_bar_deg", "φ̄")):
        ours = s["trim"][key]
        L.append(f"| {label} | {ours:.2f}° | "
                 f"{_opt(pt.get(key), '°')} | {_opt(pm.get(key), '°')} |")
    L += ["", f"Residual ‖G‖∞ = {tr.residual:.1e} after {tr.iterations} {tr.solver} "
          f"iterations; cycle mean of −Z_A (body axes) / weight = "
          f"{s['trim']['mean_vertical_force_per_weight']:.6f}.", ""]
    ptp = s["orbit"]["peak_to_peak"]
    L += ["Body oscillation on the orbit (peak to peak): "
          f"u {ptp['u']:.4f} U, w {ptp['w']:.4f} U, q {ptp['q']:.4f} rad/wingbeat, "
          f"θ {ptp['theta_deg']:.3f}°.", ""]
    # ---- stability table
    L += ["## Stability: Floquet (LTP) and the LTI approximations (§10, §11)", "",
          "Roots per wingbeat. *Averaged (§11)*: the classic fixed-point model (body held at "
          "u = w = q = θ = 0, cycle-mean aerodynamic derivatives, no wing inertia). *Cycle "
          "mean of A(t)*: first-order averaging of the LTP model along the oscillating orbit "
          "(not in the paper).", "",
          "| mode | Floquet (ours) | Floquet (paper) | averaged (§11), ours "
          "| averaged (§11), paper | cycle mean of A(t) |", "|---|---|---|---|---|---|"]
    ours_f, ours_a = _by_mode(st.modes["floquet"]), _by_mode(st.modes["averaged"])
    ours_c = _by_mode(st.modes["cycle_mean"])
    pap_f = _paper_modes(paper.get("floquet", []))
    pap_a = _paper_modes(paper.get("averaged", []))
    kinds = list(dict.fromkeys(list(ours_f) + list(ours_a) + list(pap_f)))
    for kind in kinds:
        L.append(f"| {kind} | {_root_or(ours_f.get(kind))} | {_root_or(pap_f.get(kind))} | "
                 f"{_root_or(ours_a.get(kind))} | {_root_or(pap_a.get(kind))} | "
                 f"{_root_or(ours_c.get(kind))} |")
    L += ["", "Doubling (growing) or halving times, in wingbeats:", "",
          "| mode | Floquet | averaged (§11) | cycle mean of A(t) |", "|---|---|---|---|"]
    tf = {m.kind: m for m in st.modes["floquet"]}
    ta = {m.kind: m for m in st.modes["averaged"]}
    tc = {m.kind: m for m in st.modes["cycle_mean"]}
    for kind in tf:
        L.append(f"| {kind} | {_time(tf.get(kind))} | {_time(ta.get(kind))} | "
                 f"{_time(tc.get(kind))} |")
    ratio = st.growth_ratio("averaged")
    L += ["", f"Mode structure (Floquet): {', '.join(st.structure('floquet'))}; "
          f"same as §11: {'yes' if st.has_reference_structure('floquet') else 'no'}. "
          f"Averaged / Floquet growth rate of the oscillatory mode: {ratio:.3f}"
          + (f" (paper: {pap_a['oscillatory'].real / pap_f['oscillatory'].real:.3f})"
             if 'oscillatory' in pap_a and 'oscillatory' in pap_f else "") + ".", ""]
    imb = ", ".join(f"{v:+.3e}" for v in st.imbalance)
    L += [f"Mean (X, Z, M) imbalance at the fixed point of the averaged model, per weight: "
          f"({imb}). The averaged model's fixed point need not balance exactly (model "
          "reference §11); its derivatives are used as they are.", ""]
    # ---- disturbances
    if an.disturbances:
        L += ["## Disturbance simulations (§12)", "",
              "Overall error of each linear prediction of δx = x − x₀(t) against the nonlinear "
              "simulation: max over the horizon and the states of |δx_lin − δx_nl|, divided by "
              "the largest |δx_nl| (per-state errors in summary.json; where δw stays small, "
              "second order in the disturbance, its own relative error is large for every "
              "linear model).", "",
              "| case | horizon (wingbeats) | Floquet (LTP) | averaged (§11) "
              "| cycle mean of A(t) |",
              "|---|---|---|---|---|"]
        for case, r in an.disturbances.items():
            errs = {k: v["overall"] for k, v in r.errors.items()}
            L.append(f"| {case}: {r.description} | {r.horizon:.3g} | "
                     f"{_pct(errs.get(_LTP))} | {_pct(errs.get(_AVG))} | "
                     f"{_pct(errs.get(_CMEAN))} |")
        L.append("")
    # ---- bode
    if an.bode:
        L += ["## Bode comparison (input δφ̄)", "",
              "Largest gap between the averaged model (§11) and the LTP fundamental Ĝ₀₀ for "
              "ω ≤ π rad per wingbeat (half the wingbeat frequency; the body modes live there), "
              "and the largest first sideband Ĝ±1,0 relative to the peak of the fundamental:",
              "",
              "| output | max gap (dB) | at ω (rad/wingbeat) | max sideband / peak Ĝ₀₀ (dB) |",
              "|---|---|---|---|"]
        for name, g in an.bode["gap_db"].items():
            L.append(f"| {name} | {g['max_abs_db']:.2f} | {g['at_omega']:.3g} | "
                     f"{g['max_sideband_over_peak_fundamental_db']:.1f} |")
        L.append("")
    # ---- gaps
    L += ["## Gaps to the paper and their reasons", ""]
    L += _gaps(an, paper, pap_f, ours_f)
    L += ["", "## Timing", "", "| stage | wall time (s) |", "|---|---|"]
    L += [f"| {k} | {v:.2f} |" for k, v in an.timing_s.items()]
    L += ["", f"Paper: {paper.get('source', 'n/a')}. {paper.get('notes', '')}", ""]
    return "\n".join(L)


def _gaps(an, paper, pap_f, ours_f) -> list:
    out = []
    if not paper:
        return ["No published results for this insect."]
    qs = an.aero == "quasi-steady"
    if qs:
        out.append("- **Aerodynamics.** The paper's forces come from 3D Navier–Stokes "
                   "simulations; ours from the quasi-steady blade-element model with literature "
                   "coefficients (Dickinson et al. 1999 fits, Sane & Dickinson rotational "
                   "circulation, impulse-form added mass; aerodynamics reference §1), never "
                   "fitted to the paper. Its lift per angle of attack differs from the 3D "
                   "solver's, so the trim angles differ; the trim angles are in the right range "
                   "(tens of degrees) as the model reference §13 expects.")
    if an.aero == "cfd":
        out.append("- **Aerodynamics.** Our forces come from the 2D Navier–Stokes flow of the "
                   "wing section at r₂, scaled to the wing by strip similarity "
                   "(aerodynamics reference §2): no 3D leading-edge-vortex stabilisation, no "
                   "tip vortices, no spanwise flow. Every CFD number here carries that "
                   "assumption; the paper's flow solver is 3D.")
    pt = paper.get("trim", {})
    dphi = an.trim.params_deg["phi_bar"] - pt.get("phi_bar_deg", float("nan"))
    out.append(f"- **φ̄** differs from the paper's by {dphi:+.2f}°: φ̄ is set by the moment "
               "balance about the centre of mass (the geometric estimate of §6), which depends "
               "little on the lift coefficient.")
    if an.nearest is not None:
        out.append(f"- **Nearest hover.** {an.hover_note}. The paper's hover carries the "
                   "weight with its 3D forces; ours needs this change to exist at all.")
    if "oscillatory" in pap_f and "oscillatory" in ours_f:
        r = ours_f["oscillatory"].real / pap_f["oscillatory"].real
        out.append(f"- **Unstable oscillatory mode.** Our Floquet growth rate is {r:.2f} times "
                   "the paper's: the aerodynamic derivatives (M_u above all) of the "
                   "quasi-steady model differ from those of the 3D flow.")
    if an.insect.name.startswith("hawkmoth"):
        out.append("- The paper's HM hover is approximate (residual mean w ≈ 0.005); its "
                   "Floquet pair 0.199 ± 0.562i is not reproduced by its own printed monodromy "
                   "matrix (0.199 ± 0.478i, model reference §10), so compare real parts.")
    return out


def _opt(v, unit="") -> str:
    return "–" if v is None else f"{v:.4g}{unit}"


def _root_or(v) -> str:
    return "–" if v is None else _fmt_root(v)


def _time(m) -> str:
    if m is None:
        return "–"
    return f"{m.time_wingbeats:.3g} ({'doubles' if m.growing else 'halves'})"


def _pct(v) -> str:
    return "–" if v is None else f"{100 * float(v):.2f} %"
