r"""One section-flow run, cycle after cycle: until the loads repeat, or phase-averaged.

A :class:`SectionRun` is started from rest and advanced one period T at a time; after every
cycle k its section force F_k (complex, per span) and moment M_k are sampled at the 256
compare phases φ_j = j/256. Two ways to stop (:func:`run_periodic`):

**Periodic** (``average=None``): stop at the first cycle whose change

.. math::

    \delta_k = \max\Bigl(\frac{\lVert F_k - F_{k-1}\rVert}{\lVert F_k\rVert},
                         \frac{\lVert M_k - M_{k-1}\rVert}{\lVert M_k\rVert}\Bigr) < \text{tol}

(rms norms over the φ_j) and return that last cycle.

**Phase averaged** (``average=PhaseAverage(...)``), for flows that never become periodic:
discard the first ``transient`` cycles, then for the N cycles kept

.. math::

    \bar F(\varphi_j) = \frac1N\sum_k F_k(\varphi_j), \qquad
    m_k = \frac1{256}\sum_j \bigl(\operatorname{Re}F_k, \operatorname{Im}F_k, M_k\bigr)(\varphi_j),

    \varepsilon_i = \frac{f_i\,s_i}{\sqrt N\,S_i}, \quad
    s_i^2 = \frac{\sum_k (m_{k,i} - \bar m_i)^2}{N - 1}, \quad
    f_i = \sqrt{\frac{1 + \rho_i}{1 - \rho_i}}\ (\rho_i > 0;\ 1\ \text{otherwise}),

    \rho_i = \min\Bigl(0.9,\ \frac{\sum_{k<N}(m_{k,i} - \bar m_i)(m_{k+1,i} - \bar m_i)}
                                  {\sum_k (m_{k,i} - \bar m_i)^2}\Bigr),

with S_x = S_y = rms_j |F̄| and S_M = rms_j |M̄|: the standard error of the cycle-mean section
force and moment, relative to the size of the phase-averaged loads, with the lag-1
autocorrelation factor of an AR(1) sequence (successive cycles of a chaotic wake are
correlated; Var m̄ → σ²(1 + ρ)/(N(1 − ρ)) for large N). The run stops at the first N ≥
``min_cycles`` with max ε_i < ``mean_tol``. The drift of the window,

.. math::

    D_i = \frac{\bar m_i^{(2)} - \bar m_i^{(1)}}{f_{w,i}\,s_{w,i}\sqrt{1/n_1 + 1/n_2}},

(means of the first n₁ = ⌊N/2⌋ and the last n₂ = N − n₁ cycles; s_w, f_w as s, f but about
each half's own mean, pooled, so that a trend does not pass for correlation) is reported, not
gated on: about N(0, 1) for a stationary sequence, |D| > 3 means the mean is still moving (a
transient too short).

The cache entry of a run (``_cache``) holds the flow state after the last cycle, that cycle at
full resolution and the compare-phase samples of every cycle from rest, so one flow history
serves both modes and any averaging settings: none of them is in the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..._errors import UserInputError
from ..._frozen import freeze_fields
from .._solver._errors import CFDError
from .._solver._grid import EllipticGrid
from .._solver._simulate import SolverOptions, simulate, stepper
from ._cache import RunCache, run_key, state_from_arrays, state_to_arrays
from ._section_motion import SectionKinematics

__all__ = ["PeriodicRun", "PhaseAverage", "SectionRun", "cycle_change", "mean_statistics",
           "run_periodic"]

_COMPARE = np.arange(256) / 256.0  # phases at which cycles are compared and averaged
_RHO_MAX = 0.9


# -- the run and its cycles ---------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SectionRun:
    """Everything that determines one section-flow run (picklable: arrays and dataclasses).

    Attributes
    ----------
    kinematics : SectionKinematics
    grid : EllipticGrid
        Chord 1 (solver units).
    nu : float
        1/Re in solver units.
    options : SolverOptions
    """

    kinematics: SectionKinematics
    grid: EllipticGrid
    nu: float
    options: SolverOptions

    def key(self) -> str:
        """Cache key: sha256 of the kinematics, grid, thickness, viscosity and options."""
        return run_key({"kinematics": self.kinematics, "grid": self.grid,
                        "thickness": self.grid.thickness_ratio, "nu": self.nu,
                        "options": self.options})


@dataclass(frozen=True)
class _Cycle:
    phase: np.ndarray
    force: np.ndarray
    moment: np.ndarray

    def at(self, phase):
        return (np.interp(phase, self.phase, self.force.real)
                + 1j * np.interp(phase, self.phase, self.force.imag),
                np.interp(phase, self.phase, self.moment))


def _rel(new, old):
    num, den = np.sqrt(np.mean(np.abs(new - old) ** 2)), np.sqrt(np.mean(np.abs(new) ** 2))
    return 0.0 if num == 0.0 else float(num / den) if den > 0 else math.inf


def cycle_change(new: _Cycle, old: _Cycle) -> float:
    """δ = max of the relative rms changes of section force and moment (module docstring)."""
    fn, mn = new.at(_COMPARE)
    fo, mo = old.at(_COMPARE)
    return max(_rel(fn, fo), _rel(mn, mo))


# -- phase averaging ----------------------------------------------------------------------------
@dataclass(frozen=True)
class PhaseAverage:
    """Phase averaging of a flow that does not become periodic (``run_periodic(average=...)``).

    Parameters
    ----------
    transient : int
        Cycles from rest that are run and discarded (the start and its wake).
    mean_tol : float
        Stop when the standard errors ε of the cycle-mean section force (x, y) and moment,
        relative to the rms over the cycle of the phase-averaged force (moment), are all below
        this (module ``_periodic_run``: ε = f s / (√N S)).
    min_cycles : int
        Average at least this many cycles (≥ 3) before testing ``mean_tol``.

    Notes
    -----
    ``transient`` changes the result; ``mean_tol``, ``min_cycles`` and ``max_cycles`` only
    decide when to stop. None of them enters the cache key: the cache keeps every cycle, so a
    longer run continues a shorter one.
    """

    transient: int = 4
    mean_tol: float = 0.02
    min_cycles: int = 8

    def __post_init__(self):
        if int(self.transient) != self.transient or self.transient < 0:
            raise ValueError(f"transient={self.transient!r}: use a whole number of cycles >= 0")
        if int(self.min_cycles) != self.min_cycles or self.min_cycles < 3:
            raise ValueError(f"min_cycles={self.min_cycles!r}: use a whole number >= 3 (the "
                             "standard error needs a sample variance and a lag-1 correlation)")
        if not self.mean_tol > 0:
            raise ValueError(f"mean_tol={self.mean_tol!r}: use a positive relative error, "
                             "e.g. 0.02")
        object.__setattr__(self, "transient", int(self.transient))
        object.__setattr__(self, "min_cycles", int(self.min_cycles))
        object.__setattr__(self, "mean_tol", float(self.mean_tol))

    def check(self, max_cycles: int) -> None:
        """Raise ValueError if ``max_cycles`` leaves fewer than ``min_cycles`` to average."""
        need = self.transient + self.min_cycles
        if max_cycles < need:
            raise UserInputError(f"max_cycles={max_cycles} < transient + min_cycles = {need}: "
                             f"raise max_cycles (phase averages typically need tens of cycles)")


def mean_statistics(values) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Standard error of the mean of a correlated sequence, its drift and lag-1 correlation.

    Parameters
    ----------
    values : (N, m) array_like
        N ≥ 2 successive samples (cycle means) of m quantities.

    Returns
    -------
    stderr : (m,) ndarray
        f s/√N, s the sample standard deviation, f = √((1 + ρ)/(1 − ρ)) for ρ > 0, else 1.
    drift : (m,) ndarray
        (mean of the last n₂ = N − ⌊N/2⌋ − mean of the first n₁ = ⌊N/2⌋) /
        (f_w s_w √(1/n₁ + 1/n₂)), s_w and ρ_w (in f_w) the pooled standard deviation and lag-1
        correlation about each half's own mean; 0 where s_w = 0, nan for N = 2. About N(0, 1)
        for a stationary sequence.
    rho : (m,) ndarray
        Lag-1 autocorrelation ρ = Σ d_k d_{k+1} / Σ d_k², d = values − mean, clipped to ≤ 0.9
        (0 where s = 0).

    Notes
    -----
    For an AR(1) sequence of lag-1 correlation ρ, Var(mean) = σ²/N · (1 + 2Σ_{k<N}(1 − k/N)ρ^k)
    → σ²/N · (1 + ρ)/(1 − ρ); the estimate of ρ from N samples is biased low by about
    (1 + 4ρ)/N, so ε is a few per cent low for N of tens of cycles.

    Examples
    --------
    >>> import numpy as np
    >>> from periodic_flight.cfd import mean_statistics
    >>> se, drift, rho = mean_statistics(np.array([[1.0], [2.0], [1.0], [2.0]]))
    >>> float(rho[0])  # alternating: negative correlation, no inflation
    -0.75
    >>> round(float(se[0]), 4)  # s/√N = 0.5774/2
    0.2887
    """
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or v.shape[0] < 2:
        raise ValueError(f"values has shape {v.shape}: give (N, m) with N >= 2 samples")
    n, half = v.shape[0], v.shape[0] // 2
    spread, rho = _spread(v - v.mean(axis=0), n - 1)
    first, second = v[:half], v[half:]
    diff = second.mean(axis=0) - first.mean(axis=0)
    if n < 3:
        return spread / math.sqrt(n), np.full(v.shape[1], np.nan), rho
    # Spread about each half's own mean, so that a trend does not hide itself as correlation.
    within = np.vstack([first - first.mean(axis=0), second - second.mean(axis=0)])
    scale = _spread(within, n - 2, skip=half)[0] * math.sqrt(1.0 / half + 1.0 / (n - half))
    drift = np.divide(diff, scale, out=np.zeros_like(diff), where=scale > 0)
    return spread / math.sqrt(n), drift, rho


def _spread(dev, dof, skip=None):
    """f·s and ρ of deviations ``dev`` (N, m); ``skip``: no lag product across that row."""
    ss = np.sum(dev**2, axis=0)
    prod = dev[1:] * dev[:-1]
    if skip is not None:
        prod = np.delete(prod, skip - 1, axis=0)
    lag = np.sum(prod, axis=0)
    rho = np.minimum(np.divide(lag, ss, out=np.zeros_like(ss), where=ss > 0), _RHO_MAX)
    clipped = np.maximum(rho, 0.0)
    return np.sqrt((1.0 + clipped) / (1.0 - clipped)) * np.sqrt(ss / dof), rho


@dataclass(frozen=True)
class _Average:
    cycle: _Cycle
    means: np.ndarray   # (N, 3) section Fx, Fy, M per cycle
    stderr: np.ndarray  # (3,) relative
    drift: np.ndarray   # (3,)


def _phase_average(force: np.ndarray, moment: np.ndarray) -> _Average:
    """Phase average, cycle means and relative standard errors of (N, 256) samples."""
    f_bar, m_bar = force.mean(axis=0), moment.mean(axis=0)
    means = np.column_stack([force.real.mean(axis=1), force.imag.mean(axis=1),
                             moment.mean(axis=1)])
    se, drift, _ = mean_statistics(means)
    size_f = math.sqrt(np.mean(np.abs(f_bar) ** 2))
    size_m = math.sqrt(np.mean(m_bar**2))
    size = np.array([size_f, size_f, size_m])
    rel = np.where(se == 0.0, 0.0, np.divide(se, size, out=np.full(3, np.inf), where=size > 0))
    cycle = _Cycle(np.append(_COMPARE, 1.0), np.append(f_bar, f_bar[0]),
                   np.append(m_bar, m_bar[0]))  # closed: interpolation wraps periodically
    return _Average(cycle, means, rel, drift)


# -- the flow history of a run (what the cache holds) -------------------------------------------
@dataclass
class _History:
    """Cycles run so far: changes, the last cycle, the flow state and compare-phase samples.

    ``first`` is the cycle (0-based) of the first stored sample row: 0, unless the entry was
    written before samples were kept.
    """

    cycles: int = 0
    changes: list = field(default_factory=list)
    last: _Cycle | None = None
    state: object = None
    first: int = 0
    force: list = field(default_factory=list)
    moment: list = field(default_factory=list)

    def arrays(self) -> dict:
        n = len(_COMPARE)
        return {"cycles": np.array(self.cycles), "changes": np.array(self.changes),
                "last.phase": self.last.phase, "last.force": self.last.force,
                "last.moment": self.last.moment, "samples.first": np.array(self.first),
                "samples.force": np.array(self.force, dtype=complex).reshape(-1, n),
                "samples.moment": np.array(self.moment, dtype=float).reshape(-1, n),
                **state_to_arrays(self.state)}

    def window(self, start: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
        """Samples (N, 256) of cycles ``start`` … ``stop - 1`` (0-based)."""
        rows = slice(start - self.first, stop - self.first)
        return np.array(self.force[rows]), np.array(self.moment[rows])


def _load_entry(cache, key) -> _History:
    entry = cache.load(key) if cache is not None else None
    if entry is None:
        return _History()
    try:
        cycles = int(entry["cycles"])
        hist = _History(cycles=cycles, changes=list(entry["changes"]),
                        last=_Cycle(entry["last.phase"], entry["last.force"],
                                    entry["last.moment"]),
                        state=state_from_arrays(entry))
    except (KeyError, TypeError, ValueError):
        return _History()  # written by another layout: recompute
    if "samples.force" in entry:
        hist.first = int(entry["samples.first"])
        hist.force, hist.moment = list(entry["samples.force"]), list(entry["samples.moment"])
    else:  # written before samples were kept: sample from here on
        hist.first = cycles
    return hist


def _progress_bar(enabled, total, initial, label):
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:  # optional dependency (extra "progress")
        return None
    return tqdm(total=total, initial=initial, desc=label, unit="c/U", leave=False,
                mininterval=1.0)


class _Runner:
    """Advances a run's history one cycle at a time, writing the cache after each."""

    def __init__(self, run, cache, key, hist, progress, max_cycles, label):
        self.run, self.cache, self.key, self.hist = run, cache, key, hist
        self.motion = run.kinematics.motion()
        self.period = run.kinematics.period
        self.progress, self.max_cycles, self.label = progress, max_cycles, label
        self.bar = None
        self.step = None  # one step function for all cycles: its factorisations are kept

    def advance(self) -> None:
        hist, period = self.hist, self.period
        if self.bar is None:
            self.bar = _progress_bar(self.progress, self.max_cycles * period,
                                     hist.cycles * period, self.label)
        callback = None
        if self.bar is not None:
            def callback(s, _bar=self.bar):
                _bar.update(max(0.0, min(s.t, _bar.total) - _bar.n))
        if self.step is None:
            self.step = stepper(self.run.grid, self.motion, self.run.nu, self.run.options)
        res = simulate(self.run.grid, self.motion, self.run.nu, (hist.cycles + 1) * period,
                       t0=hist.cycles * period, moment_point=self.motion.pivot,
                       options=self.run.options, initial=hist.state, callback=callback,
                       step=self.step)
        new = _Cycle((res.t - hist.cycles * period) / period, res.force, res.moment)
        if hist.last is not None:
            hist.changes.append(cycle_change(new, hist.last))
        force, moment = new.at(_COMPARE)
        hist.force.append(force)
        hist.moment.append(moment)
        hist.last, hist.state, hist.cycles = new, res.final, hist.cycles + 1
        self.postfix(change=f"{hist.changes[-1]:.2g}" if hist.changes else "-")
        if self.cache is not None:
            self.cache.store(self.key, hist.arrays())

    def postfix(self, **values) -> None:
        if self.bar is not None:
            self.bar.set_postfix(cycle=self.hist.cycles, **values)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# -- the driver ---------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PeriodicRun:
    """The result of :func:`run_periodic`: the last (or phase-averaged) cycle and its history.

    Attributes
    ----------
    cycle : _Cycle
        The last cycle, or the phase-averaged one: ``phase``, ``force``, ``moment`` per span in
        section axes, solver units (``at(phase)`` interpolates).
    cycles : int
        All cycles run, the transient included.
    changes : (cycles - 1,) ndarray
        δ of every cycle after the first.
    averaged : int
        N, the cycles in the phase average (0 in periodic mode).
    stderr, drift : (3,) ndarray
        Relative standard errors ε of the mean F'_x, F'_y, M' and the drift of the window
        (module docstring); nan in periodic mode.
    cycle_means : (N, 3) ndarray
        Per-cycle means of F'_x, F'_y, M' of the averaged cycles.
    cycle_force, cycle_moment : (N, 256) ndarray
        Samples of the averaged cycles at phases j/256.
    state : FlowState or None
        Periodic mode: the flow after the converged cycle, at exactly a whole number of
        periods; ``None`` when averaged.
    """

    cycle: _Cycle
    cycles: int
    changes: np.ndarray
    averaged: int
    stderr: np.ndarray
    drift: np.ndarray
    cycle_means: np.ndarray
    cycle_force: np.ndarray
    cycle_moment: np.ndarray
    state: object = field(default=None, repr=False)

    def __post_init__(self):
        freeze_fields(self, ("changes", "stderr", "drift", "cycle_means"))
        freeze_fields(self, ("cycle_force",), complex)
        freeze_fields(self, ("cycle_moment",))


def run_periodic(run: SectionRun, *, cycle_tol: float = 0.005, max_cycles: int = 30,
                 average: PhaseAverage | None = None, cache_dir=None, progress: bool = False,
                 label: str = "section") -> PeriodicRun:
    """Run the section flow cycle after cycle until periodic, or phase-average it; use the cache.

    Parameters
    ----------
    run : SectionRun
    cycle_tol : float
        Periodic mode: stop when the cycle-to-cycle change δ (module docstring) is below this.
        Not used when ``average`` is given.
    max_cycles : int
        Raise :class:`CFDError` if not converged after this many cycles (counting the
        transient).
    average : PhaseAverage or None
        ``None``: periodic mode, return the last cycle. A :class:`PhaseAverage`: return the
        phase average of the cycles after ``average.transient``, stopping on the standard
        error of the cycle means (module docstring).
    cache_dir : path-like or None
        Cache directory; ``None`` runs without a cache.
    progress : bool
        Show a tqdm bar (if tqdm is installed) with the time left to ``max_cycles``.
    label : str
        Name of the bar.

    Returns
    -------
    PeriodicRun

    Raises
    ------
    CFDError
        Not converged within ``max_cycles``: the message gives the last change (periodic) or
        the standard errors reached (averaged).
    ValueError
        ``max_cycles`` too small for ``average``.
    """
    if average is not None:
        average.check(max_cycles)
    cache = RunCache(cache_dir) if cache_dir is not None else None
    key = run.key()
    hist = _load_entry(cache, key)
    if average is not None and hist.first > average.transient:
        hist = _History()  # the entry lacks the samples to average: start again from rest
    runner = _Runner(run, cache, key, hist, progress, max_cycles, label)
    try:
        if average is None:
            return _until_periodic(runner, cycle_tol, max_cycles)
        return _until_averaged(runner, average, max_cycles)
    finally:
        runner.close()


def _until_periodic(runner: _Runner, cycle_tol: float, max_cycles: int) -> PeriodicRun:
    hist = runner.hist
    while not (hist.changes and hist.changes[-1] < cycle_tol):
        if hist.cycles >= max_cycles:
            change = hist.changes[-1] if hist.changes else math.nan
            raise CFDError(f"loads not periodic after {hist.cycles} cycles: cycle-to-cycle "
                           f"change {change:.3g} > cycle_tol = {cycle_tol:g}; raise max_cycles "
                           "or cycle_tol, or phase-average (average=PhaseAverage())",
                           None if hist.state is None else hist.state.t)
        runner.advance()
    n = len(_COMPARE)
    return PeriodicRun(cycle=hist.last, cycles=hist.cycles, changes=hist.changes, averaged=0,
                       stderr=np.full(3, np.nan), drift=np.full(3, np.nan),
                       cycle_means=np.zeros((0, 3)),
                       cycle_force=np.zeros((0, n), dtype=complex),
                       cycle_moment=np.zeros((0, n)), state=hist.state)


def _until_averaged(runner: _Runner, average: PhaseAverage, max_cycles: int) -> PeriodicRun:
    """Test the stopping rule at N = min_cycles, min_cycles + 1, …: the first N that passes.

    Cycles already in the cache are used, not rerun; the result does not depend on how many
    there are.
    """
    hist, start = runner.hist, average.transient
    stop = start + average.min_cycles
    while True:
        while hist.cycles < stop:
            runner.advance()
        force, moment = hist.window(start, stop)
        avg = _phase_average(force, moment)
        runner.postfix(stderr=f"{np.max(avg.stderr):.2g}")
        if np.max(avg.stderr) < average.mean_tol:
            break
        if stop >= max_cycles:
            n = stop - start
            need = math.ceil(n * (np.max(avg.stderr) / average.mean_tol) ** 2)
            eps = ", ".join(f"{e:.3g}" for e in avg.stderr)
            drift = ", ".join(f"{d:.2g}" for d in avg.drift)
            raise CFDError(f"phase average not converged after {stop} cycles ({start} "
                           f"transient, {n} averaged): relative standard errors of the mean "
                           f"section force x, y and moment {eps} > mean_tol = "
                           f"{average.mean_tol:g} (drift {drift} standard errors); raise "
                           f"max_cycles (about {start + need} for this spread) or mean_tol",
                           hist.state.t)
        stop += 1
    return PeriodicRun(cycle=avg.cycle, cycles=stop, changes=hist.changes[:stop - 1],
                       averaged=stop - start, stderr=avg.stderr, drift=avg.drift,
                       cycle_means=avg.means, cycle_force=force, cycle_moment=moment)
