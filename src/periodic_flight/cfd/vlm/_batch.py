r"""Several independent vortex-lattice runs of one wing: a periodic base, restarts in parallel.

What the flight pipeline asks of a numeric model in one call (the ±Δ table of flight-model §9,
the held-body and kinematic-parameter runs of §11) are runs of the same lattice whose body or
wing motions differ by small steps, and whose loads are differenced. A :class:`LatticeRun`
carries one run as arrays (lattice problem, wing rotation and angular velocity at the step
times, hinge, period, body motion), so it travels to worker processes without the wing's
CasADi closure. :func:`run_batch` runs them so that their differences are accurate:

1. the runs are grouped by what a flow can be continued with (same lattice problem, period
   and hinge: only the body or wing motion differs);
2. the first run of each group is run from rest until its change is below ``cycle_tol``
   (:func:`~periodic_flight.cfd.vlm.run_wingbeats`, cached with its final flow), then
   continued with its own motion until the change is below ``restart_tol``;
3. every run of the group, the first included, is that continuation, or a run restarted
   from the first run's periodic flow with its own motion (:func:`run_restarted`), until its
   change is below ``restart_tol``: in parallel through the executor (any object with
   ``submit``; default a :class:`~concurrent.futures.ProcessPoolExecutor`).

Every run is cached by its content and its start (the key of the run it continues), so a
repeated call reads every run from disk, and an interrupted one resumes with the runs not yet
finished.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from .._adapter._cache import run_key
from .._adapter._periodic_run import _progress_bar
from ._periodic import not_periodic, run_wingbeats
from ._restart import run_restarted
from ._solver import VLMProblem

__all__ = ["LatticeRun", "run_batch"]


@dataclass(frozen=True, eq=False)
class LatticeRun:
    """One run as arrays (picklable): what :func:`run_wingbeats` takes.

    Attributes
    ----------
    problem : VLMProblem
    rotation : (n, 3, 3) ndarray
        Body ← wing axes at the phases k/n.
    omega : (n, 3) ndarray
        The wing's angular velocity relative to the body (rad/s), body axes.
    hinge : (3,) ndarray
        Wing root from the body's centre of mass (m), body axes.
    period : float
        T (s).
    body : (n, 3) ndarray
        u, w (m/s), q (rad/s) at the ends of the steps, phases (k + 1)/n.
    """

    problem: VLMProblem
    rotation: np.ndarray
    omega: np.ndarray
    hinge: np.ndarray
    period: float
    body: np.ndarray

    def group(self) -> str:
        """Key of what a flow can be continued with: lattice problem, period, hinge."""
        return run_key({"problem": self.problem, "period": float(self.period),
                        "hinge": np.asarray(self.hinge, dtype=float)})

    def from_rest(self, *, cycles: int, cycle_tol: float, cache_dir, progress: bool = False,
                  label: str = "vortex lattice") -> dict:
        """:func:`run_wingbeats` of this run (from rest until the change < ``cycle_tol``)."""
        return run_wingbeats(self.problem, self.rotation, self.omega, self.hinge, self.period,
                             self.body, cycles=cycles, cycle_tol=cycle_tol,
                             cache_dir=cache_dir, progress=progress, label=label)

    def restarted(self, base: dict, *, cycles: int, cycle_tol: float, cache_dir,
                  progress: bool = False, label: str = "vortex lattice (restart)") -> dict:
        """:func:`run_restarted` of this run from the final flow of ``base`` (a run's dict)."""
        return run_restarted(self.problem, self.rotation, self.omega, self.hinge, self.period,
                             self.body, base["state"], base["loads"][-1],
                             start_key=base["key"], cycles=cycles, cycle_tol=cycle_tol,
                             cache_dir=cache_dir, progress=progress, label=label)


def _restart_task(run: LatticeRun, base: dict, settings: dict) -> dict:
    """Executor task: the restarted run; only its last cycle and changes travel back."""
    out = run.restarted(base, **settings)
    return {"loads": out["loads"][-1], "changes": out["changes"], "cycles": out["cycles"]}


def checked_periodic(out: dict, cycle_tol: float, period: float) -> dict:
    """``out`` (a run's dict with ``changes`` and ``cycles``), or VLMError if not periodic."""
    changes = np.asarray(out["changes"])
    if not (changes.size and changes[-1] < cycle_tol):
        raise not_periodic(changes, cycle_tol, out["cycles"] * period)
    return out


def run_batch(runs, *, cycles: int, cycle_tol: float, restart_tol: float, cache_dir,
              restart_cycles: int | None = None, executor=None,
              progress: bool = False) -> list[dict]:
    """The periodic last cycles of several runs (module docstring).

    Parameters
    ----------
    runs : sequence of LatticeRun
    cycles : int
        Most wingbeats of the run from rest.
    cycle_tol : float
        Change below which the run from rest is periodic.
    restart_tol : float
        Change below which a restarted run is periodic (tighter: its loads are differenced).
    restart_cycles : int, optional
        Most wingbeats of each restarted run (default ``cycles``).
    cache_dir : path-like or None
        Run cache directory.
    executor : optional
        Anything with ``submit(fn, *args) -> future``; default a process pool over the cores
        (none for a single run).
    progress : bool
        A tqdm bar over the runs (and one over the steps of each run from rest).

    Returns
    -------
    list of dict
        Per run, in order: ``loads`` (n, 3), the periodic cycle at the phases (k + 1)/n;
        ``changes`` (the restarted run's, its first against the base's last cycle);
        ``cycles`` (wingbeats after the restart).

    Raises
    ------
    VLMError
        A run not periodic within ``cycles`` (with its changes), or a blow-up.
    """
    runs = list(runs)
    groups: dict[str, list[int]] = {}
    for k, run in enumerate(runs):
        groups.setdefault(run.group(), []).append(k)
    settings = {"cycles": cycles if restart_cycles is None else int(restart_cycles),
                "cycle_tol": restart_tol, "cache_dir": cache_dir}
    results: list = [None] * len(runs)
    bar = _progress_bar(progress and len(runs) > 1, len(runs), 0, "vortex-lattice runs")
    pool = None
    try:
        tasks = []
        for members in groups.values():
            first = runs[members[0]]
            base = checked_periodic(first.from_rest(cycles=cycles, cycle_tol=cycle_tol,
                                            cache_dir=cache_dir, progress=progress),
                            cycle_tol, first.period)
            base = checked_periodic(first.restarted(base, **settings), restart_tol, first.period)
            results[members[0]] = {"loads": base["loads"][-1], "changes": base["changes"],
                                   "cycles": base["cycles"]}
            if bar is not None:
                bar.update(1)
            tasks += [(k, base) for k in members[1:]]
        if executor is None and len(tasks) > 1:
            workers = max(1, min(len(tasks), os.cpu_count() or 1))
            executor = pool = ProcessPoolExecutor(max_workers=workers)
        if executor is None:
            for k, base in tasks:
                results[k] = checked_periodic(_restart_task(runs[k], base, settings), restart_tol,
                                      runs[k].period)
                if bar is not None:
                    bar.update(1)
        else:
            futures = [(k, executor.submit(_restart_task, runs[k], base, settings))
                       for k, base in tasks]
            for k, future in futures:
                results[k] = checked_periodic(future.result(), restart_tol, runs[k].period)
                if bar is not None:
                    bar.update(1)
    finally:
        if pool is not None:
            pool.shutdown()
        if bar is not None:
            bar.close()
    return results
