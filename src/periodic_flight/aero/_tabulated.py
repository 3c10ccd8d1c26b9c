"""Loads computed elsewhere: reading periodic histories and ±Δ runs from files (aerodynamics §3).

A 3D solver of the user's (OpenFOAM, IBAMR, a lab code) run along the periodic orbit x₀(t)
gives L₀(t) = (X_A, Z_A, M_A)(t); runs with u replaced by u₀(t) ± Δu (likewise w, q) give the
derivatives by central differences (flight-model §9), ``∂L/∂x_j = (L₊ − L₋)/(2Δx_j)``. The
files hold one row per time sample, columns named; :func:`read_runs` turns them into the
arrays of :class:`~periodic_flight.aero.Tabulated` (:meth:`Tabulated.from_files`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = ["read_runs"]

_VARIABLES = ("u", "w", "q")


def _read_table(path) -> dict[str, np.ndarray]:
    path = Path(path)
    if path.suffix.lower() == ".npz":
        with np.load(path) as data:
            return {k: np.asarray(data[k], dtype=float).ravel() for k in data.files}
    if path.suffix.lower() in (".csv", ".txt"):
        table = np.genfromtxt(path, delimiter=",", names=True, dtype=float, encoding="utf-8")
        table = np.atleast_1d(table)
        return {name: np.asarray(table[name], dtype=float) for name in table.dtype.names}
    raise ValueError(f"{path}: use a .csv (header row of column names) or .npz file")


def _column(table, name, path):
    if name not in table:
        raise ValueError(f"{path}: missing column {name!r} (columns: {sorted(table)})")
    return table[name]


def read_runs(orbit, perturbations: Mapping | None = None, *, delta=0.01, period: float,
              time_unit: str = "period", force_scale: float = 1.0, moment_scale: float = 1.0,
              velocity_scale: float = 1.0, rate_scale: float = 1.0) -> dict:
    """The orbit run and the ±Δ runs of files, as the arrays of a table (SI).

    Parameters are those of :meth:`~periodic_flight.aero.Tabulated.from_files`.

    Returns
    -------
    dict
        ``phase`` (n,), ``orbit_loads`` (n, 3), ``orbit`` (n, 3), ``derivatives`` (n, 3, 3).
    """
    if time_unit not in ("period", "s"):
        raise ValueError(f"time_unit={time_unit!r}; use 'period' or 's'")

    def phase_of(table, path):
        return _column(table, "t", path) * (1.0 / period if time_unit == "s" else 1.0)

    def loads_of(table, path):
        return np.column_stack([_column(table, "X", path) * force_scale,
                                _column(table, "Z", path) * force_scale,
                                _column(table, "M", path) * moment_scale])

    base = _read_table(orbit)
    phase = phase_of(base, orbit)
    keep = phase < 1.0 - 1e-12  # a closing sample at t = T duplicates t = 0
    phase = phase[keep]
    loads = loads_of(base, orbit)[keep]
    state_scale = (velocity_scale, velocity_scale, rate_scale)
    orbit_state = np.column_stack([base[v][keep] * s if v in base else np.zeros(keep.sum())
                                   for v, s in zip(_VARIABLES, state_scale)])
    derivatives = np.zeros((phase.size, 3, 3))
    for var, files in (perturbations or {}).items():
        if var not in _VARIABLES:
            raise ValueError(f"perturbations: unknown variable {var!r}; use {_VARIABLES}")
        j = _VARIABLES.index(var)
        d = delta[var] if isinstance(delta, Mapping) else delta
        pair = []
        for path in files:
            table = _read_table(path)
            ph = phase_of(table, path)
            if ph.size != keep.size or not np.allclose(ph[keep], phase, atol=1e-9):
                raise ValueError(f"{path}: time samples differ from those of {orbit}")
            pair.append(loads_of(table, path)[keep])
        derivatives[:, :, j] = (pair[0] - pair[1]) / (2.0 * d * state_scale[j])
    return {"phase": phase, "orbit_loads": loads, "orbit": orbit_state,
            "derivatives": derivatives}
