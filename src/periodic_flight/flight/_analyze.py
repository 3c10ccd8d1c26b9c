r"""The complete hover analysis of one insect, for every aerodynamic model: ``analyze``.

Pipeline (flight-model §8–§12), the same for every :class:`~periodic_flight.aero.AeroModel`;
each stage branches once, inside, on what the model declares:

1. trim (:func:`trim`): the standard hover (free α_d, α_u, φ̄) — by shooting for a symbolic
   model, by defect correction for a numeric one — or, when a symbolic model cannot carry the
   weight with the measured kinematics, the **nearest hover** (:func:`nearest_hover`: the
   smallest relative change of Φ, said in every output);
2. the LTP model of small deviations from the orbit (:func:`linearize`: A(t) by AD, or by ±Δ
   runs for a numeric model) and its Floquet analysis;
3. the two LTI approximations, named apart: the classic *averaged model of §11* (body on the
   fixed point, cycle-mean derivatives, no wing inertia) and the *cycle mean of A(t)*;
4. the four disturbance cases of §12 (nonlinear simulation against both linear predictions;
   for a model with flow memory, the simulation coupled with its flow);
5. the Bode-style comparison of the averaged model with the LTP harmonic transfer function
   (fundamental and first sidebands) for the pitch-control input δφ̄ (:mod:`._bode`).

:func:`analyze` returns a :class:`FlightAnalysis`; :meth:`FlightAnalysis.write` writes
``summary.json``, ``report.md``, the figures (PNG) and ``orbit.npz`` (:mod:`._report`).
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .._frozen import frozen_mapping
from ..ltp import average
from ._averaged import averaged_model
from ._bode import HTF_RTOL, bode_plot, bode_stage
from ._compare import base_comparison
from ._disturbance import case_letter, disturbance_responses
from ._eom import KINEMATIC_PARAMETERS, FlightModel
from ._hover import STANDARD_FREE
from ._hover_file import load_hover
from ._insect import Insect, load_insect
from ._linearize import linearize
from ._nearest import nearest_hover
from ._options import NumericOptions
from ._registry import aero_model
from ._report import report, summary, write
from ._stability import stability_analysis
from ._trim import trim

__all__ = ["FlightAnalysis", "analyze"]

_CASES = ("a", "b", "c", "d")


class Stopwatch:
    """Wall time of consecutive stages: ``lap(name)`` ends one; ``timing()`` adds the total."""

    def __init__(self):
        self._start = self._clock = time.perf_counter()
        self._laps = {}

    def lap(self, name: str) -> None:
        """End the stage ``name``."""
        now = time.perf_counter()
        self._laps[name] = now - self._clock
        self._clock = now

    def timing(self) -> MappingProxyType:
        """The stages' wall times and their ``total`` (s)."""
        return MappingProxyType({**self._laps, "total": time.perf_counter() - self._start})


@dataclass(frozen=True, repr=False, eq=False)
class FlightAnalysis:
    """Everything ``periodic-flight analyze`` computes for one insect.

    Attributes
    ----------
    insect : Insect
        The data.
    aero : str
        Name of the aerodynamic model (its declared ``name``).
    model : FlightModel
        The insect and the aerodynamic model analysed.
    trim : TrimResult
        The hover used (its ``nearest`` says which datum the nearest hover changed).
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
    comparison : BaseComparison or None
        A numeric model: the symbolic base model's hover and stability, and the numeric
        model's lift on that hover (the report's comparison column); else None.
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
    comparison: object = field(default=None, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "bode", frozen_mapping(self.bode))
        object.__setattr__(self, "disturbances", MappingProxyType(dict(self.disturbances)))
        object.__setattr__(self, "notes", tuple(self.notes))

    @property
    def nearest(self):
        """The nearest hover's :class:`NearestChange` if the kinematics were changed, else None."""
        n = self.trim.nearest
        return n if n is not None and n.change != 0 else None

    @property
    def hover_note(self) -> str:
        """One line for every output: the standard trim, or the nearest hover and its change.

        A hover given to :func:`analyze` that was trimmed with other kinematics or other free
        parameters says which.
        """
        n = self.nearest
        if n is None:
            return _other_trim(self.model, self.trim) or \
                "standard trim with the measured kinematics"
        lam = n.max_weight_fraction
        carried = "" if lam is None or not np.isfinite(lam) else (
            f"; with the measured kinematics the model carries at most {100 * lam:.2f} % of "
            "the weight")
        return n.describe() + carried

    def __repr__(self) -> str:
        return (f"FlightAnalysis({self.insect.name}, {self.aero}; {self.hover_note})\n"
                f"{self.stability!r}")

    def summary(self) -> dict:
        """The JSON-ready summary (the schema of ``summary.json``)."""
        return summary(self)

    def report(self) -> str:
        """The Markdown report: our results beside the paper's, gaps stated and explained."""
        return report(self)

    def figures(self) -> dict:
        """Matplotlib figures by file stem: orbit, stability, modes, disturbances, bode.

        Returns
        -------
        dict
            File stem → :class:`matplotlib.figure.Figure`, each drawn now.
        """
        return {stem: make() for stem, make in self.figure_makers().items()}

    def figure_makers(self) -> dict:
        """Functions drawing each of :meth:`figures`, by file stem (nothing drawn yet).

        :meth:`write` hands them to worker processes, so that the figures are drawn in
        parallel.

        Returns
        -------
        dict
            File stem → function of no arguments returning a
            :class:`matplotlib.figure.Figure`.

        Examples
        --------
        >>> an = analyze("dronefly")                                 # doctest: +SKIP
        >>> sorted(an.figure_makers())[:3]                           # doctest: +SKIP
        ['bode', 'disturbance_a', 'disturbance_b']
        """
        makers = {"orbit": lambda: self.trim.plot().figure,
                  "stability": lambda: self.stability.plot().figure,
                  "floquet_modes": lambda: self.stability.floquet.plot().figure}
        for case, resp in self.disturbances.items():
            makers[f"disturbance_{case}"] = lambda resp=resp: resp.plot().figure
        if self.bode:
            makers["bode"] = lambda: bode_plot(self._bode, self.insect.name).figure
        return makers

    def write(self, out, *, figures: bool = True) -> dict:
        """Write ``summary.json``, ``report.md``, ``orbit.npz`` and the PNG figures to ``out``.

        Returns
        -------
        dict
            File kind → path.
        """
        return write(self, out, figures=figures)


def _other_trim(model, trim) -> str:
    """How ``trim`` differs from the standard trim with the data's kinematics ('' if not)."""
    data = model.parameters()
    changed = [f"{k} {math.degrees(data[k]):.4g}° → {math.degrees(trim.params[k]):.4g}°"
               for k in KINEMATIC_PARAMETERS
               if k not in trim.free and k in trim.params
               and not math.isclose(trim.params[k], data[k], rel_tol=1e-12, abs_tol=1e-15)]
    if tuple(trim.free) == tuple(STANDARD_FREE) and not changed:
        return ""
    free = "" if tuple(trim.free) == tuple(STANDARD_FREE) else \
        f"free parameters {', '.join(trim.free)}"
    what = "; ".join(x for x in (free, ", ".join(changed)) if x)
    return f"trim given to analyze, not the standard trim with the measured kinematics: {what}"


#: Default wall-clock limit (s) of one integration over the wingbeat in the trim of
#: :func:`analyze` (the built-in insects need well under a second, even on a loaded machine).
MAX_INTEGRATION_TIME = 20.0


def analyze(insect, *, aero="quasi-steady", hover=None, nearest: bool = True,
            disturbances=_CASES, bode: bool = True, options: NumericOptions | None = None,
            progress=None, compare: bool = True,
            max_integration_time: float | None = MAX_INTEGRATION_TIME,
            solver_progress=None) -> FlightAnalysis:
    """Trim, linearise and analyse the hover of one insect (flight-model §8–§12).

    Parameters
    ----------
    insect : str, path, Insect or FlightModel
        A built-in name (``periodic-flight insects``), a TOML file, loaded data, or a model
        (then ``aero`` is ignored).
    aero : str or AeroModel
        A name of :data:`AERO_MODELS` (``"quasi-steady"``, the default; ``"cfd"``:
        :class:`periodic_flight.cfd.SectionCFD`) or an aerodynamic model instance. A numeric
        (non-symbolic) model is trimmed by defect correction and linearised by ±Δ runs.
    hover : TrimResult, str or path, optional
        A hover of this model already computed (skips the trim), or the ``orbit.npz`` or
        ``summary.json`` of an earlier analysis of this insect and model (its hover is
        checked to belong to them and re-solved from its root: the same numbers).
    nearest : bool, default True
        When a symbolic model cannot carry the weight with the measured kinematics, analyse
        the nearest hover (smallest relative change of Φ) instead of failing; it is reported.
        (No nearest hover for numeric models: a note says so.)
    disturbances : sequence of str
        Cases of §12 to simulate (``()`` for none); for a numeric model, only when it has
        flow memory (simulated coupled with its flow), else a note says they were not run.
    bode : bool
        Run the LTI-vs-LTP Bode comparison.
    options : NumericOptions, optional
        The numeric knobs of a numeric model (Δ, parameter step, samples, executor, the
        defect correction's ``start`` ...).
    progress : callable, optional
        Called with a short message before each stage (e.g. ``print``).
    compare : bool, default True
        A numeric model: analyse the symbolic base model's hover too (trim, Floquet,
        averaged model) and the numeric model's lift on it, for the report's comparison
        column (:func:`base_comparison`). When the base model has only a nearest hover, its
        angles seed the defect correction (``NumericOptions.start``, unless given).
    max_integration_time : float or None, default 20
        Wall-clock limit (s) of one integration over the wingbeat in the (symbolic) trim
        with the unchanged kinematics: an insect whose dynamics are far faster than its
        wingbeat (one integration taking minutes) ends with a :class:`TrimError` that says
        so instead of hanging. None: no limit.
    solver_progress : callable, optional
        Receives the shooting solver's line per Newton iteration of that trim.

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
    say = progress or (lambda msg: None)
    watch = Stopwatch()
    # check the cheap arguments before the expensive stages
    disturbances = (disturbances,) if isinstance(disturbances, str) else tuple(disturbances)
    disturbances = tuple(dict.fromkeys(case_letter(c) for c in disturbances))
    if isinstance(insect, FlightModel):
        model = insect
    else:
        data = insect if isinstance(insect, Insect) else load_insect(insect)
        model = FlightModel(data, aero_model(aero))
    options = options or NumericOptions()
    data, name = model.insect, model.aero.name
    symbolic, notes = model.aero.symbolic, []
    default_tol = NumericOptions().trim_tol
    if not symbolic and options.trim_tol > default_tol:
        notes.append(f"trim tolerance {options.trim_tol:g}, looser than the default "
                     f"{default_tol:g}: the hover is a hover of the numeric model only to a "
                     "residual of that order (units of flight-model §5), and its angles and "
                     "roots are accordingly less certain")
    if not symbolic and nearest:
        notes.append("no nearest hover for numeric aerodynamic models: the defect-"
                     "correction trim raises TrimError if the hover does not exist")
    if isinstance(hover, (str, os.PathLike)):  # checked before any expensive stage
        say(f"{data.name}: hover read from {hover}")
        hover = load_hover(hover, model)
    comparison = None
    if not symbolic and compare:
        say(f"{data.name}: the base model's hover beside {name}'s")
        comparison = base_comparison(model, options)
        seed = comparison.trim.nearest
        if hover is None and options.start is None and seed is not None and seed.change:
            start = {k: comparison.trim.params[k] for k in comparison.trim.free}
            options = dataclasses.replace(options, start=start)
            notes.append(f"the base model ({comparison.aero}) has no hover with the measured "
                         "kinematics; the defect correction started from a held-body run of "
                         f"{name} at the angles of its nearest hover ("
                         + ", ".join(f"{k} = {comparison.trim.params_deg[k]:.2f}°"
                                     for k in start) + ")")
        watch.lap("comparison")
    if hover is None:
        say(f"{data.name}: trim ({name}{'' if symbolic else ', by defect correction'})")
        hover = (nearest_hover(model, max_integration_time=max_integration_time,
                                 progress=solver_progress)
                 if symbolic and nearest else
                 trim(model, options=options, max_integration_time=max_integration_time,
                      progress=solver_progress if symbolic else progress))
    watch.lap("trim")
    say(f"{data.name}: LTP model and Floquet analysis"
        + ("" if symbolic else f" (±Δ runs of {name})"))
    sys = linearize(model, hover, options=options)
    avg = averaged_model(model, hover, options=options)
    cmean = average(sys)
    stab = stability_analysis(model, hover, sys=sys, averaged=avg, cycle_mean=cmean)
    watch.lap("linear_models")
    responses = {}
    if disturbances and not (symbolic or model.aero.memory):
        notes.append(f"disturbance cases of §12 not run: {name} cannot be simulated coupled "
                     "with the body (it has no flow memory to step with it)")
    elif disturbances:
        say(f"{data.name}: disturbance simulations {tuple(disturbances)}"
            + ("" if symbolic else f" coupled with {name}"))
        responses = disturbance_responses(model, hover, cases=disturbances, sys=sys,
                                          averaged=avg, cycle_mean=cmean, options=options)
        watch.lap("disturbances")
    bode_info, bode_data = {}, None
    if bode:
        say(f"{data.name}: Bode comparison")
        bode_info, bode_data = bode_stage(sys, avg)
        rel = bode_info.get("htf_relative_truncation_estimate", 0.0)
        if rel > HTF_RTOL:
            notes.append(f"harmonic transfer of the Bode comparison: truncation-error estimate "
                         f"{rel:.1e} of its largest block (above {HTF_RTOL:g}; A(t) has kinks "
                         "at the stroke reversals, so its harmonics decay slowly): the LTP "
                         "curves, the sidebands above all, are accurate to about that "
                         "fraction of their peak; steps in them at high ω are this error")
        watch.lap("bode")
    return FlightAnalysis(insect=data, aero=name, model=model, trim=hover, sys=sys,
                          averaged=avg, cycle_mean=cmean, stability=stab,
                          disturbances=responses, bode=bode_info, timing_s=watch.timing(),
                          notes=tuple(notes), _bode=bode_data, comparison=comparison)
