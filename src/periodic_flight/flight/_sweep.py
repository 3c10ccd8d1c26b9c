r"""Parameter sweeps that map where the averaged model fails: ``sweep`` and ``SweepResult``.

Each point of a 1D or 2D grid of insect data (:mod:`._sweep_grid`) is a hover, its Floquet
exponents, the averaged model of flight-model §11 and the cycle mean of A(t), compared by the
growth rate of the oscillatory mode (:mod:`._sweep_point`). Points run in *chains* of
neighbours (a 2D grid: one chain per row along the second axis; a 1D grid: runs of
:data:`CHAIN` points), each chain on a worker of any :class:`concurrent.futures.Executor`
(a process pool by default; ``dask.distributed`` through ``Client.get_executor()``), each
point continued from its neighbour and cached as soon as it is done.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import os
import time
from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from .._errors import UserInputError
from ._insect import Insect, load_insect
from ._registry import aero_model
from ._sweep_grid import axis, grid
from ._sweep_point import point_key, run_chain

__all__ = ["CHAIN", "SweepResult", "sweep"]

#: Points per chain of a 1D sweep (a 2D sweep: one chain per row).
CHAIN = 6
#: The columns of ``sweep.csv`` after the varied paths.
COLUMNS = ("status", "hover", "stroke_amplitude_change", "floquet_growth", "averaged_growth",
           "cycle_mean_growth", "growth_ratio", "cycle_mean_growth_ratio", "floquet_frequency",
           "averaged_frequency", "frequency_ratio", "wing_mass_ratio", "theta_amplitude_deg",
           "u_amplitude", "mass_nd", "gravity_nd", "weight_nd", "reynolds_number",
           "frequency_hz", "alpha_d_deg", "alpha_u_deg", "phi_bar_deg", "trim_residual",
           "reference_structure", "time_s", "reason")


@dataclass(frozen=True, repr=False)
class SweepResult:
    """The points of a sweep.

    Attributes
    ----------
    insect : Insect
        The insect swept (its own values at factor 1).
    aero : str
        The aerodynamic model's name.
    axes : tuple of Axis
        The swept fields, their values and what was held.
    shape : tuple of int
        Grid shape (one entry per axis).
    records : tuple of dict
        One per point in grid order (C order), JSON-ready; ``index``, the varied values
        (SI, by path), ``status`` ("ok"/"failed"), ``reason``, ``hover`` ("standard"/"nearest")
        and the numbers of :mod:`periodic_flight.flight._sweep_point`.
    settings : Mapping
        The sweep's settings (as in ``sweep.json``).
    timing_s : Mapping
        ``total`` wall time, ``computed`` and ``cached`` point counts.
    """

    insect: Insect
    aero: str
    axes: tuple
    shape: tuple
    records: tuple
    settings: Mapping = field(default_factory=dict)
    timing_s: Mapping = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "settings", MappingProxyType(dict(self.settings)))
        object.__setattr__(self, "timing_s", MappingProxyType(dict(self.timing_s)))

    def __repr__(self) -> str:
        ok = sum(r["status"] == "ok" for r in self.records)
        near = sum(r.get("hover") == "nearest" for r in self.records)
        axes = " × ".join(f"{a.path}[{a.values.size}]" for a in self.axes)
        return (f"SweepResult({self.insect.name}, {self.aero}: {axes}; {ok} ok, "
                f"{len(self.records) - ok} failed, {near} nearest hovers)")

    @property
    def held(self) -> tuple:
        """One line per axis: what was held and what followed."""
        return tuple(a.held for a in self.axes)

    def values(self, column: str) -> np.ndarray:
        """A column over the grid, shape :attr:`shape` (nan where failed or absent)."""
        out = np.array([_float(r.get(column)) for r in self.records])
        return out.reshape(self.shape)

    def rows(self) -> list:
        """The rows of ``sweep.csv``: varied paths, then :data:`COLUMNS`."""
        return [{**{a.path: r[a.path] for a in self.axes},
                 **{c: r.get(c, "") for c in COLUMNS}} for r in self.records]

    def to_json(self) -> dict:
        """The content of ``sweep.json``: settings, axes, held, and every record in full."""
        return {"insect": self.insect.name, "aero": self.aero, "shape": list(self.shape),
                "axes": [{"path": a.path, "values": a.values.tolist(), "log": a.log,
                          "hold": a.hold, "held": a.held, "factors": a.factors.tolist()}
                         for a in self.axes],
                "held": list(self.held), "settings": dict(self.settings),
                "timing_s": dict(self.timing_s), "points": list(self.records)}

    def plot(self, **kwargs):
        """The map figures (:func:`periodic_flight.flight._sweep_plot.sweep_plot`)."""
        from ._sweep_plot import sweep_plot

        return sweep_plot(self, **kwargs)

    def write(self, out, *, figures: bool = True) -> dict:
        """Write ``sweep.csv``, ``sweep.json`` and the map figures (PNG) to ``out``.

        Returns
        -------
        dict
            File name → path.
        """
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        paths = {"sweep.csv": out / "sweep.csv", "sweep.json": out / "sweep.json"}
        rows = self.rows()
        with paths["sweep.csv"].open("w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        paths["sweep.json"].write_text(json.dumps(self.to_json(), indent=1),
                                       encoding="utf-8")
        if figures:
            import matplotlib.pyplot as plt

            for name, cp in self.plot().items():
                paths[f"{name}.png"] = out / f"{name}.png"
                cp.figure.savefig(paths[f"{name}.png"], dpi=120)
                plt.close(cp.figure)
        return paths


def _float(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _axes(insect, vary, log, hold) -> tuple:
    hold = dict(hold or {})
    log = {log} if isinstance(log, str) else set(log or ())
    items = [vary] if isinstance(vary, str) else (
        list(vary.items()) if isinstance(vary, Mapping) else list(vary))
    axes = []
    for spec in items:
        path = (spec.partition("=")[0] if isinstance(spec, str) else spec[0]).strip()
        axes.append(axis(spec, insect, log=path in log, hold=hold.pop(path, None)))
    unknown = (log | set(hold)) - {a.path for a in axes}
    if unknown:
        raise UserInputError(f"--log/--hold {sorted(unknown)}: not a swept field (swept: "
                         f"{[a.path for a in axes]})")
    return tuple(axes)


def _chains(shape, insects, keys) -> list:
    index = list(np.ndindex(*shape))
    if len(shape) == 2:
        groups = [[ij for ij in index if ij[0] == i] for i in range(shape[0])]
    else:
        groups = [index[a:a + CHAIN] for a in range(0, len(index), CHAIN)]
    return [[(ij, _portable(insects[ij]), keys[ij]) for ij in g] for g in groups]


def _portable(ins: Insect) -> Insect:
    # the read-only views of an Insect do not pickle: plain dicts to send it to a worker
    return dataclasses.replace(ins, sources=dict(ins.sources), paper_trim=dict(ins.paper_trim))


def sweep(insect, vary, *, aero="quasi-steady", log=(), hold: Mapping | None = None,
          nearest: bool = True, executor=None, workers: int | None = None, cache=None,
          progress: bool = True) -> SweepResult:
    """Map the averaging error over one or two insect-data fields (flight-model §14).

    Parameters
    ----------
    insect : str, path or Insect
        A built-in name, a TOML file or loaded data.
    vary : str, sequence or mapping
        One or two fields: ``"PATH=START:STOP:NUM"`` strings (SI units, angles in degrees, or
        factors ``0.5x:2x:5``), or ``{path: values}`` (SI).
    aero : str or AeroModel
        A symbolic aerodynamic model (default quasi-steady).
    log : str or sequence of str
        Paths spaced geometrically.
    hold : mapping, optional
        ``{path: rule}`` of :data:`._sweep_grid.HOLDS` (what is held when ``path`` varies).
    nearest : bool, default True
        The nearest hover where the standard trim does not exist (recorded per point).
    executor : concurrent.futures.Executor, optional
        Runs the chains (``submit``); default a process pool of ``workers`` processes, shut
        down at the end. ``dask.distributed``: ``Client(...).get_executor()``.
    workers : int, optional
        Size of the default process pool (default ``min(os.cpu_count(), chains)``).
    cache : path, optional
        Folder of the per-point records (created); an interrupted sweep resumes from it.
    progress : bool, default True
        A tqdm progress bar over the points.

    Returns
    -------
    SweepResult

    Raises
    ------
    ValueError
        Before any work: an unknown path (with the closest known one), a non-numeric field,
        NUM < 1, a point whose data are not physical, a numeric aerodynamic model.

    Examples
    --------
    >>> from periodic_flight.flight import sweep
    >>> res = sweep("dronefly", "wing.mass=1x:8x:4", cache="out/cache")  # doctest: +SKIP
    >>> res.values("growth_ratio")                                       # doctest: +SKIP
    """
    start = time.perf_counter()
    data = insect if isinstance(insect, Insect) else load_insect(insect)
    axes = _axes(data, vary, log, hold)
    model = aero_model(aero)
    if not model.symbolic:
        raise UserInputError(f"aero={model.name!r}: a sweep needs a symbolic aerodynamic model "
                         "(its hovers are continued by shooting)")
    shape, values, insects = grid(data, axes)
    keys = {ij: point_key(ins, repr(model), nearest) for ij, ins in insects.items()}
    if cache is not None:
        Path(cache).mkdir(parents=True, exist_ok=True)
    chains = _chains(shape, insects, keys)
    own = executor is None
    if own:
        n = max(1, min(workers or os.cpu_count() or 1, len(chains)))
        executor = ProcessPoolExecutor(n)
    done = {}
    bar = _bar(progress, int(np.prod(shape)), data.name)
    try:
        futures = [executor.submit(run_chain, c, model, None if cache is None else str(cache),
                                   nearest) for c in chains]
        for fut in as_completed(futures):
            for ij, record in fut.result():
                done[tuple(ij)] = record
            if bar is not None:
                bar.update(len(fut.result()))
    finally:
        if bar is not None:
            bar.close()
        if own:
            executor.shutdown(cancel_futures=True)
    records = []
    for k, ij in enumerate(np.ndindex(*shape)):
        rec = {"index": list(ij), **{a.path: float(values[k, d]) for d, a in enumerate(axes)},
               **done[ij]}
        records.append(rec)
    cached = sum(bool(r.get("cached")) for r in records)
    settings = {"aero": model.name, "nearest": nearest, "cache": None if cache is None
                else str(cache), "chain": CHAIN, "chains": len(chains),
                "executor": type(executor).__name__}
    return SweepResult(insect=data, aero=model.name, axes=axes, shape=shape,
                       records=tuple(records), settings=settings,
                       timing_s={"total": time.perf_counter() - start,
                                 "computed": len(records) - cached, "cached": cached})


def _bar(progress: bool, total: int, name: str):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=f"sweep {name}", unit="point")
