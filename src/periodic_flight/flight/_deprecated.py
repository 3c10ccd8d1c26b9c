"""Names that went away in the redesign of issue 11, kept for one release.

Each works as before and warns (``DeprecationWarning``, naming the replacement) when taken
from :mod:`periodic_flight.flight` (the package's ``__getattr__``). The numeric twins of the
pipeline are the pipeline itself now: :func:`trim`, :func:`linearize`,
:func:`averaged_model` and :func:`analyze` take any aerodynamic model, their numeric knobs in
one :class:`NumericOptions`. Delete this module in the next release.
"""

from __future__ import annotations

import dataclasses
import functools
import warnings

import control

from ._analyze import analyze
from ._averaged import _by_runs as _averaged_by_runs
from ._defect_trim import CorrectedAero, defect_trim
from ._eom import FlightModel
from ._functions import DEFAULT_INPUTS, input_parameters
from ._insect import Insect, load_insect
from ._linearize import _by_runs as _linearize_by_runs
from ._nearest import nearest_hover
from ._options import NumericOptions
from ._runs import tabulated_model as _tabulated_model
from ._trim import trim as _trim
from ._trim_result import NearestChange, TrimResult

__all__ = ["REPLACEMENTS", "trim"]


#: Deprecated name → (the object, what replaces it).
REPLACEMENTS = {}


def _deprecated(replacement: str):
    def register(obj):
        REPLACEMENTS[obj.__name__] = (obj, replacement)
        return obj

    return register


def warn(name: str, replacement: str, stacklevel: int = 3) -> None:
    """Warn that ``name`` is deprecated in favour of ``replacement``."""
    warnings.warn(f"periodic_flight.flight.{name} is deprecated and will be removed in the "
                  f"next release; use {replacement}", DeprecationWarning, stacklevel=stacklevel)


def _options(**kwargs) -> NumericOptions:
    return NumericOptions(**{k: v for k, v in kwargs.items() if v is not None})


@functools.wraps(_trim)
def trim(model, *args, nearest: bool = False, **kwargs):
    """Wrapper of :func:`._trim.trim` that still takes the deprecated ``nearest=True``."""
    if not nearest:
        return _trim(model, *args, **kwargs)
    warnings.warn("trim(..., nearest=True) is deprecated and will be removed in the next "
                  "release; use nearest_hover(model)", DeprecationWarning, stacklevel=2)
    keep = ("free", "fixed", "x0", "params", "integrator", "tol")
    return nearest_hover(model, **{k: v for k, v in kwargs.items() if k in keep})


@_deprecated("analyze(model, options=NumericOptions(...))")
def analyze_numeric(insect, aero=None, *, base=None, hover=None, delta=0.01,
                    parameter_step: float = 0.01, samples=None, tol: float = 1e-4,
                    executor=None, bode: bool = True, disturbances=(), progress=None,
                    trim_options=None):
    """Deprecated: :func:`analyze` with ``options=NumericOptions(...)``."""
    model = insect if isinstance(insect, FlightModel) else FlightModel(
        insect if isinstance(insect, Insect) else load_insect(insect), aero)
    extra = dict(trim_options or {})
    knobs = {k: extra.pop(k) for k in ("max_iter", "interpolation", "anderson", "start",
                                       "samples") if k in extra}
    if samples is not None:
        knobs["samples"] = samples
    options = _options(delta=delta, parameter_step=parameter_step, executor=executor,
                       trim_tol=tol, base=base, **knobs)
    if hover is None and extra:  # shooting keywords and guesses of the trim
        shooting = extra.pop("trim_options", {}) or {}
        hover = _trim(model, options=options, progress=progress, **extra, **shooting)
    return analyze(model, hover=hover, nearest=False, disturbances=disturbances, bode=bode,
                   options=options, progress=progress)


@_deprecated("trim(model, options=NumericOptions(...))")
def trim_numeric(model, *, base=None, tol: float = 1e-4, max_iter: int = 15, samples: int = 256,
                 free=None, fixed=None, x0=None, params=None, interpolation: str = "bspline",
                 anderson: int = 3, start=None, progress=None, trim_options=None):
    """Deprecated: :func:`trim` with ``options=NumericOptions(...)`` (the defect correction)."""
    options = _options(base=base, trim_tol=tol, max_iter=max_iter, samples=samples,
                       interpolation=interpolation, anderson=anderson, start=start)
    return defect_trim(model, options=options, free=free, fixed=fixed, x0=x0, params=params,
                       progress=progress, **(trim_options or {}))


@_deprecated("linearize(model, trim, options=NumericOptions(...))")
def linearize_numeric(model, trim, *, inputs=DEFAULT_INPUTS, delta=0.01, parameter_step=0.01,
                      samples: int = 256, tabulated=None, executor=None, name=None):
    """Deprecated: :func:`linearize` of a numeric model (``tabulated`` is recomputed)."""
    options = _options(delta=delta, parameter_step=parameter_step, samples=samples,
                       executor=executor)
    return _linearize_by_runs(model, trim, input_parameters(inputs), options, False,
                              name or f"{model.insect.name}$ltp")


@_deprecated("averaged_derivatives(model, trim, options=NumericOptions(...))")
def averaged_derivatives_numeric(model, trim, *, inputs=DEFAULT_INPUTS, delta=0.01,
                                 parameter_step: float = 0.01, nodes: int = 16, executor=None):
    """Deprecated: :func:`averaged_derivatives` of a numeric model."""
    options = _options(delta=delta, parameter_step=parameter_step, nodes=nodes,
                       executor=executor)
    return _averaged_by_runs(model, trim, input_parameters(inputs), options)


@_deprecated("averaged_model(model, trim, options=NumericOptions(...))")
def averaged_model_numeric(model, trim, *, inputs=DEFAULT_INPUTS, delta=0.01,
                           parameter_step: float = 0.01, nodes: int = 16, executor=None,
                           name=None):
    """Deprecated: :func:`averaged_model` of a numeric model."""
    return averaged_derivatives_numeric(
        model, trim, inputs=inputs, delta=delta, parameter_step=parameter_step, nodes=nodes,
        executor=executor).statespace(name=name)


@_deprecated("the aerodynamic model's tabulate() (linearize() of a numeric model uses it)")
def tabulated_model(model, trim, *, delta=0.01, samples: int = 256, executor=None,
                    interpolation: str = "bspline"):
    """Deprecated: the first-order tabulated model of a trim orbit (§9)."""
    options = _options(delta=delta, samples=samples, executor=executor,
                       interpolation=interpolation)
    return _tabulated_model(model, trim, options)


@_deprecated("nearest_hover(...), whose TrimResult has the change in .nearest")
def NearestHover(trim, vary, original, value, change, fold_change,  # noqa: N802
                 max_weight_fraction=None, time_s=0.0):
    """Deprecated: a :class:`TrimResult` with ``nearest`` set (was a proxy class)."""
    return dataclasses.replace(trim, nearest=NearestChange(
        vary, original, value, change, fold_change, max_weight_fraction, time_s))


REPLACEMENTS["NumericTrimResult"] = (TrimResult, "TrimResult (its .defect holds the "
                                                 "defect correction's tables)")
REPLACEMENTS["CorrectedAero"] = (CorrectedAero, "trim(model, options=NumericOptions(base=...))"
                                                " (the defect correction builds it)")
REPLACEMENTS["StabilityPlot"] = (control.ControlPlot, "control.ControlPlot (what "
                                                      "StabilityAnalysis.plot returns)")
