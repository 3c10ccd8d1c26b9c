r"""A hover written by an earlier analysis, read back: ``analyze(..., hover=FILE)``.

:func:`hover_record` is what :func:`~periodic_flight.flight.FlightAnalysis.write` stores of
the hover (in ``orbit.npz`` and under ``"hover_record"`` in ``summary.json``): the insect and
aerodynamic model it belongs to (names and a fingerprint of their complete data), the free
parameters, every kinematic parameter (rad), the state at t = 0 and, for a nearest hover,
what was changed. :func:`load_hover` checks the record against a model and re-solves the trim
from it: Newton starts on the converged root and stops at once, so the orbit, and every number
derived from it, is that of the run that wrote the file.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

from .._errors import UserInputError
from ._eom import KINEMATIC_PARAMETERS, FlightModel
from ._trim_result import NearestChange

__all__ = ["fingerprint", "hover_record", "load_hover", "solve_record", "trim_record"]

#: Version of the record's layout.
RECORD_VERSION = 1


def fingerprint(model: FlightModel) -> str:
    """A short hash of the insect's physical data and the aerodynamic model's settings.

    :meth:`Insect.physical_data`, so the same data loaded from another path (a copy of the
    file, another installation) has the same fingerprint.
    """
    data = json.dumps(model.insect.physical_data(), sort_keys=True, default=repr)
    text = f"{data}|{model.aero!r}"
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def trim_record(tr) -> dict:
    """The root of a trim: free parameters, every kinematic parameter (rad), x(0), nearest."""
    n = tr.nearest
    return {
        "free": list(tr.free),
        "params_rad": {k: float(tr.params[k]) for k in KINEMATIC_PARAMETERS},
        "x0": [float(v) for v in tr.x0],
        "nearest": None if n is None else {
            "vary": n.vary, "original": float(n.original), "value": float(n.value),
            "change": float(n.change), "fold_change": float(n.fold_change),
            "max_weight_fraction": None if n.max_weight_fraction is None
            else float(n.max_weight_fraction)},
    }


def _record(an) -> dict:
    return {"version": RECORD_VERSION, "insect": an.insect.name, "aero": an.aero,
            "fingerprint": fingerprint(an.model), **trim_record(an.trim)}


def hover_record(an) -> dict:
    """The hover of a :class:`FlightAnalysis` for ``orbit.npz`` (``hover_record``: JSON text)."""
    return {"hover_record": np.array(json.dumps(_record(an)))}


def summary_record(an) -> dict:
    """The same record for ``summary.json``."""
    return _record(an)


def _read(path: Path) -> dict:
    if not path.is_file():
        raise FileNotFoundError(f"hover file {str(path)!r} not found; give the orbit.npz or "
                                "summary.json of an earlier 'periodic-flight analyze' run")
    try:
        if path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as f:
                if "hover_record" not in f.files:
                    raise ValueError("it has no hover record (written before this release?)")
                return json.loads(str(f["hover_record"]))
        data = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(data, dict) or "hover_record" not in data:
            raise ValueError("it has no 'hover_record' (written before this release?)")
        return data["hover_record"]
    except (OSError, ValueError, KeyError) as exc:
        raise UserInputError(f"hover file {str(path)!r}: cannot be read as the orbit.npz or "
                         f"summary.json of an analysis: {exc}; rerun the analysis without "
                         "--hover") from exc


def load_hover(path, model: FlightModel):
    """The hover stored in an analysis' ``orbit.npz`` or ``summary.json``, for ``model``.

    Parameters
    ----------
    path : str or Path
        ``orbit.npz`` or ``summary.json`` written by :meth:`FlightAnalysis.write`.
    model : FlightModel
        The insect and aerodynamic model it must belong to.

    Returns
    -------
    TrimResult
        The trim re-solved from the stored root (Newton stops at its first iterate), with the
        nearest-hover record if there was one.

    Raises
    ------
    UserInputError
        The file is not such a file, or its hover belongs to another insect, another
        aerodynamic model, or other data or settings of the same names.
    """
    path = Path(path)
    rec = _read(path)
    where = f"hover file {str(path)!r}"
    try:
        if rec.get("version") != RECORD_VERSION:
            raise ValueError(f"record version {rec.get('version')!r}, expected "
                             f"{RECORD_VERSION}")
        insect, aero, fp = rec["insect"], rec["aero"], rec["fingerprint"]
        _parse(rec)
    except (KeyError, TypeError, AttributeError, ValueError) as exc:
        raise UserInputError(f"{where}: malformed hover record ({exc}); rerun the analysis "
                         "without --hover") from exc
    if insect != model.insect.name or aero != model.aero.name:
        raise UserInputError(f"{where} holds a hover of {insect!r} with {aero!r} aerodynamics, "
                         f"not of {model.insect.name!r} with {model.aero.name!r}; give the "
                         "file of a run of this insect and model")
    if fp != fingerprint(model):
        raise UserInputError(f"{where}: the hover of {insect!r} ({aero}) was computed with other "
                         "insect data or model settings than these (fingerprint "
                         f"{fp} ≠ {fingerprint(model)}); rerun the analysis without --hover")
    if not model.aero.symbolic:
        raise UserInputError(f"{where}: reusing a hover needs a symbolic aerodynamic model; "
                         f"{aero} is numeric (rerun its trim)")
    return solve_record(model, rec)


def _parse(rec: dict):
    """Free parameters, kinematic parameters, x(0) and NearestChange of a trim record."""
    free, params, x0 = rec["free"], dict(rec["params_rad"]), rec["x0"]
    if (not isinstance(free, list) or len(free) != 3 or len(set(free)) != 3
            or not set(free) <= set(KINEMATIC_PARAMETERS)):
        raise ValueError(f"free={free!r}: expected 3 different names of {KINEMATIC_PARAMETERS}")
    if not set(params) <= set(KINEMATIC_PARAMETERS) or not set(free) <= set(params):
        raise ValueError(f"params_rad: keys {sorted(params)}, expected the free parameters "
                         f"among {KINEMATIC_PARAMETERS}")
    params = {k: _finite(v, f"params_rad[{k!r}]") for k, v in params.items()}
    if not isinstance(x0, list) or len(x0) != 4:
        raise ValueError(f"x0={x0!r}: expected 4 numbers (u, w, q, θ)")
    x0 = [_finite(v, "x0") for v in x0]
    free = tuple(free)
    n = rec.get("nearest")
    nearest = None if n is None else NearestChange(
        n["vary"], n["original"], n["value"], n["change"], n["fold_change"],
        n["max_weight_fraction"], 0.0)
    if nearest is not None and not math.isclose(params.get(n["vary"], math.nan),
                                                 n["value"], rel_tol=1e-12):
        raise ValueError("nearest value differs from its kinematic parameter")
    return free, params, x0, nearest


def _finite(value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{what}: {value!r} is not a finite number")
    return float(value)


def solve_record(model: FlightModel, rec: dict):
    """The trim of a symbolic ``model`` re-solved from a :func:`trim_record` (same numbers).

    Newton starts on the stored root and stops at its first iterate, so the orbit is that of
    the trim that wrote the record; a nearest hover keeps its :class:`NearestChange`.
    """
    import dataclasses

    from ._shooting_trim import shooting_trim

    free, params, x0, nearest = _parse(rec)
    fixed = {k: v for k, v in params.items() if k not in free}
    trim = shooting_trim(model, free=free, fixed=fixed, x0=x0,
                         params={k: params[k] for k in free})
    return trim if nearest is None else dataclasses.replace(trim, nearest=nearest)
