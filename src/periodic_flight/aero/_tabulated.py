"""Loads computed elsewhere: reading periodic histories and ±Δ runs from files (aerodynamics §3).

A 3D solver of the user's (OpenFOAM, IBAMR, a lab code) run along the periodic orbit x₀(t)
gives L₀(t) = (X_A, Z_A, M_A)(t); runs with u replaced by u₀(t) ± Δu (likewise w, q) give the
derivatives by central differences (flight-model §9), ``∂L/∂x_j = (L₊ − L₋)/(2Δx_j)``. The
files hold one row per time sample, columns named; :func:`read_runs` checks them and turns them
into the arrays of :class:`~periodic_flight.aero.Tabulated` (:meth:`Tabulated.from_files`).
"""

from __future__ import annotations

from collections.abc import Mapping
from os import PathLike

import numpy as np

from ._delta import VARIABLES as _VARIABLES
from ._delta import check_delta
from ._table_files import (
    TabulatedDataError,
    _finite_positive,
    _similar,
    read_table,
    sample_phases,
)

__all__ = ["read_runs"]

#: Agreement demanded between a run's column of its perturbed variable and orbit ± Δ,
#: as a fraction of Δ (it tells a swapped pair or a wrong Δ from printing round-off).
_DELTA_MATCH = 0.05


def read_runs(orbit, perturbations: Mapping | None = None, *, delta=0.01, period: float,
              time_unit: str = "period", force_scale: float = 1.0, moment_scale: float = 1.0,
              velocity_scale: float = 1.0, rate_scale: float = 1.0) -> dict:
    """The orbit run and the ±Δ runs of files, checked, as the arrays of a table (SI).

    Parameters, checks and errors are those of
    :meth:`~periodic_flight.aero.Tabulated.from_files`.

    Returns
    -------
    dict
        ``phase`` (n,), ``orbit_loads`` (n, 3), ``orbit`` (n, 3), ``derivatives`` (n, 3, 3).
    """
    if time_unit not in ("period", "s"):
        raise ValueError(f"time_unit={time_unit!r}; use 'period' (t is t/T) or 's'")
    period = _finite_positive(period, "period")
    force_scale, moment_scale, velocity_scale, rate_scale = (
        _finite_positive(v, n) for v, n in
        ((force_scale, "force_scale"), (moment_scale, "moment_scale"),
         (velocity_scale, "velocity_scale"), (rate_scale, "rate_scale")))
    runs = _perturbation_files(perturbations)
    steps = check_delta(delta, list(runs))
    state_scale = dict(zip(_VARIABLES, (velocity_scale, velocity_scale, rate_scale)))

    base = read_table(orbit)
    phase, rows, p_orbit = sample_phases(base, period=period, time_unit=time_unit)

    def loads_of(table):
        return np.column_stack([table.column("X") * force_scale,
                                table.column("Z") * force_scale,
                                table.column("M") * moment_scale])[rows]

    _check_state_names(base)
    state_file = {v: base.column(v) if v in base else np.zeros(base.size) for v in _VARIABLES}
    loads = loads_of(base)
    orbit_state = np.column_stack([state_file[v][rows] * state_scale[v] for v in _VARIABLES])
    derivatives = np.zeros((phase.size, 3, 3))
    for var, (plus, minus) in runs.items():
        j, d = _VARIABLES.index(var), steps[var]
        pair = []
        for path, sign in ((plus, 1.0), (minus, -1.0)):
            table = read_table(path)
            scale = 1.0 / period if time_unit == "s" else 1.0
            p = table.column("t") * scale
            if p.size != p_orbit.size or not np.allclose(p, p_orbit, rtol=0, atol=1e-9):
                raise TabulatedDataError(_sample_mismatch(table, p, base, p_orbit))
            if var in table:
                _check_perturbed(table, var, state_file[var], sign, d, orbit)
            pair.append(loads_of(table))
        derivatives[:, :, j] = (pair[0] - pair[1]) / (2.0 * d * state_scale[var])
    return {"phase": phase, "orbit_loads": loads, "orbit": orbit_state,
            "derivatives": derivatives}


def _perturbation_files(perturbations) -> dict:
    """``{var: (plus, minus)}`` of the perturbation mapping, checked (ValueError)."""
    if perturbations is None:
        return {}
    if not isinstance(perturbations, Mapping):
        raise ValueError(f"perturbations: expected a mapping {{'u': (plus, minus), ...}}, got "
                         f"{perturbations!r}")
    runs = {}
    for var, files in perturbations.items():
        if var not in _VARIABLES:
            close = _similar(str(var), _VARIABLES)
            hint = f"; did you mean {close!r}?" if close else ""
            raise ValueError(f"perturbations: unknown variable {var!r}; use {_VARIABLES} "
                             f"(θ does not enter the aerodynamic loads){hint}")
        if isinstance(files, (str, bytes, PathLike)) or not hasattr(files, "__len__") or \
                len(files) != 2:
            count = "one" if isinstance(files, (str, bytes, PathLike)) else (
                len(files) if hasattr(files, "__len__") else "no pair")
            raise ValueError(f"perturbations[{var!r}]: expected two files (plus, minus), the "
                             f"runs at orbit + Δ and orbit − Δ, got {count}: {files!r}")
        runs[var] = tuple(files)
    return runs


def _check_state_names(table) -> None:
    """A column named like u, w, q but for case or spaces is a typo, not another column."""
    for var in _VARIABLES:
        if var in table:
            continue
        close = [n for n in table.cells if str(n).strip().lower() == var]
        if close:
            raise TabulatedDataError(
                f"{table.path}: column {close[0]!r} is not {var!r} (names are case-sensitive; "
                f"without a column {var!r} the orbit's {var} would be taken as zero); rename it")


def _check_perturbed(table, var, orbit_values, sign, delta, orbit_path) -> None:
    """The run's own column of ``var`` must be orbit ± Δ (a swapped pair, a wrong Δ)."""
    values = table.column(var)
    offset = values - orbit_values
    want = sign * delta
    err = np.abs(offset - want)
    wrong = np.flatnonzero(err > _DELTA_MATCH * delta)
    if wrong.size:
        k = int(wrong[0])
        swapped = np.max(np.abs(offset + want)) <= _DELTA_MATCH * delta
        role = "plus (orbit + Δ)" if sign > 0 else "minus (orbit − Δ)"
        fix = ("the pair is (plus, minus): swap the two files" if swapped else
               f"check delta (Δ = {delta:g} in the files' units) and the files")
        raise TabulatedDataError(
            f"{table.path}: {table.rows[k]}, column {var!r}: {values[k]:.6g} is the orbit's "
            f"{orbit_values[k]:.6g} {offset[k]:+.6g}, but this file is the {role} run of "
            f"{var} with Δ = {delta:g} ({orbit_path}); {fix}")


def _sample_mismatch(table, p, base, p_orbit) -> str:
    """Message for a run whose time samples differ from the orbit file's."""
    if p.size != p_orbit.size:
        return (f"{table.path}: {p.size} time samples, but {base.path} has {p_orbit.size}; "
                f"the runs must be sampled at the orbit's times")
    k = int(np.argmax(np.abs(p - p_orbit)))
    return (f"{table.path}: {table.rows[k]}: time samples differ from those of {base.path} "
            f"(t/T = {p[k]:.9g} against {p_orbit[k]:.9g}); the runs must be sampled at the "
            f"orbit's times")
