r"""The CFD flight adapter: the r₂ wing section in 2D Navier–Stokes, loads by strip similarity.

:class:`SectionCFD` implements :class:`periodic_flight.aero.AeroModel` (numeric path only). For a
periodic body motion x(t) it builds the section kinematics (``_section_motion``), runs the flow
cycle after cycle until the loads repeat, or phase-averages the cycles of a flow that never
becomes periodic (``_periodic_run``), and maps that cycle's section loads per unit span F', M'
to the two wings,

.. math::

    \mathbf F_w = \frac{S}{c_s}\,(F'_x\hat z_w - F'_y\hat y_w), \qquad
    \mathbf M_w = (\mathbf r_h + r_F\hat x_w)\times\mathbf F_w
                  + \frac{\int r^2c^2dr}{r_2^2c_s^2}\,M'\,\hat x_w,

    (X_A, Z_A, M_A) = 2\,(F_{w,x},\ F_{w,z},\ M_{w,y}),

the left wing being the mirror image (see :func:`strip_geometry` for the factors). Every run is
cached on disk (``_cache``) and independent runs go to a :class:`concurrent.futures.Executor`.
What one wing's runs share (strip geometry, speed unit, Reynolds number, grid:
:class:`WingSetup`) is computed once per call.

As an :class:`~periodic_flight.aero.AeroModel` it is numeric (``symbolic = False``) with flow
memory (``memory = True``): ``loads_numeric`` gives the loads of the converged periodic cycle,
``tabulate`` and ``loads_many`` run the flow for several body motions in parallel worker
processes, ``periodic_flow`` and ``coupled_flow`` (a :class:`CoupledSection`) start and step
the flow together with the body for the simulations of flight-model §12.
"""

from __future__ import annotations

import dataclasses
import math
import os
import warnings
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from ..._errors import UserInputError
from ..._frozen import freeze_fields
from ..._quadrature import periodic_mean
from ...aero import AeroModel, Tabulated, WingMotion, delta_vector
from ...aero._delta import central_difference, plus_minus
from .._solver._errors import CFDError
from .._solver._grid import EllipticGrid, ellipse_grid
from .._solver._simulate import SolverOptions, check_resolution
from ._cache import SOLVER_VERSION, RunCache
from ._coupled import CoupledSection
from ._periodic_run import (
    _COMPARE,
    PeriodicRun,
    PhaseAverage,
    SectionRun,
    mean_statistics,
    run_periodic,
)
from ._section_motion import (
    StripGeometry,
    reference_speed,
    section_kinematics,
    strip_geometry,
    wing_frames,
)

__all__ = ["MeanDerivatives", "SectionCFD", "SectionLoads", "WingSetup"]

_DEFAULT = "default"
_VARIABLES = ("u", "w", "q")


@dataclass(frozen=True, eq=False)
class _Sampled:
    """An executor task's answer: the run's cycle at the asked phases, and the run."""

    force: np.ndarray
    moment: np.ndarray
    run: PeriodicRun


def _execute(run: SectionRun, settings: dict, phase: np.ndarray) -> _Sampled:
    """Executor task: one run, its last (or phase-averaged) cycle sampled at ``phase``.

    The flow state stays behind (it is in the cache): only the samples travel back.
    """
    out = run_periodic(run, **settings)
    force, moment = out.cycle.at(phase)
    return _Sampled(force, moment, dataclasses.replace(out, state=None))


@dataclass(frozen=True, eq=False)
class WingSetup:
    """What every run of one wing shares, computed once per call of the adapter.

    Attributes
    ----------
    geometry : StripGeometry
        Section radius and chord, strip-similarity factors.
    speed : float
        U_s (m/s), the speed unit of the solver (:func:`reference_speed`).
    reynolds : float
        U_s c_s / ν.
    grid : EllipticGrid
        The grid of the runs (chord 1).
    """

    geometry: StripGeometry
    speed: float
    reynolds: float
    grid: EllipticGrid


# -- results ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SectionLoads:
    """Loads of both wings from the section flow over one converged or phase-averaged cycle (SI).

    Attributes
    ----------
    phase : (n,) ndarray
        Phases t/T of the samples.
    loads : (n, 3) ndarray
        X_A, Z_A (N), M_A (N m) about the body centre of mass, both wings.
    cycles : int
        Cycles run (from rest, or resumed from the cache).
    change : float
        Cycle-to-cycle change δ of the last cycle.
    changes : (cycles - 1,) ndarray
        δ of every cycle after the first.
    reynolds : float
        Section Reynolds number U_s c_s / ν.
    geometry : StripGeometry
        Section radius and chord, strip-similarity factors.
    averaged : int
        Cycles in the phase average (after the transient); 0 for a periodic cycle.
    stderr : (3,) ndarray
        Relative standard errors ε of the cycle-mean section force F'_x, F'_y and moment M'
        (the stopping rule of :class:`PhaseAverage`); nan for a periodic cycle.
    cycle_means : (averaged, 3) ndarray
        X_A, Z_A, M_A averaged over each of the averaged cycles (on 256 phases), in order.
    """

    phase: np.ndarray
    loads: np.ndarray
    cycles: int
    change: float
    changes: np.ndarray
    reynolds: float
    geometry: StripGeometry
    averaged: int = 0
    stderr: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    cycle_means: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def __post_init__(self):
        freeze_fields(self, ("phase", "loads", "changes", "stderr", "cycle_means"))

    def __repr__(self) -> str:
        x, z, m = self.mean
        if self.averaged:
            how = (f"phase average of {self.averaged} cycles (stderr "
                   f"{100 * np.max(self.stderr):.2g} %)")
        else:
            how = f"change {self.change:.3g}"
        return (f"SectionLoads({self.phase.size} samples, mean X_A={x:.4g} N, Z_A={z:.4g} N, "
                f"M_A={m:.4g} N m, {self.cycles} cycles, {how}, Re {self.reynolds:.4g})")

    @property
    def mean_stderr(self) -> np.ndarray:
        """Standard errors (3,) of ``mean`` (N, N, N m); nan for a periodic cycle.

        ``mean_statistics(cycle_means)``: sample standard deviation of the per-cycle means over
        √N, times the AR(1) factor √((1 + ρ)/(1 − ρ)) for ρ > 0 (see :class:`PhaseAverage`).
        """
        if self.averaged < 2:
            return np.full(3, np.nan)
        return mean_statistics(self.cycle_means)[0]

    @property
    def mean(self) -> np.ndarray:
        """Cycle-mean loads (3,), trapezoidal in phase (periodic)."""
        return periodic_mean(self.phase, self.loads)

    def plot(self, *, fig=None):
        """X_A, Z_A and M_A against phase (the mean ± its standard error when averaged).

        Returns
        -------
        control.ControlPlot
            ``axes`` (2, 1): forces, moment.
        """
        import control

        fig, grid, lines, legend = plot_loads(self.phase, self.loads, fig=fig)
        axes = grid[:, 0]
        if self.averaged:
            mean, err = self.mean, self.mean_stderr
            for ax, cols in ((axes[0], (0, 1)), (axes[1], (2,))):
                for i, line in zip(cols, ax.get_lines()[-len(cols):], strict=True):
                    ax.axhspan(mean[i] - err[i], mean[i] + err[i], color=line.get_color(),
                               alpha=0.2, lw=0)
            how = f"{self.averaged} averaged, mean ± s.e."
        else:
            how = f"change {self.change:.2g}"
        axes[0].set_title(f"2D section CFD, Re {self.reynolds:.0f}, {self.cycles} cycles, "
                          f"{how}")
        return control.ControlPlot(lines, grid, fig, legend)


@dataclass(frozen=True)
class MeanDerivatives:
    """Deprecated (the result of :meth:`SectionCFD.mean_derivatives`), SI.

    Cycle-mean loads and their derivatives at the fixed point u = w = q = 0 (flight-model §11);
    ``periodic_flight.flight.averaged_derivatives`` of a model with this aerodynamics computes
    them (one implementation for every model).

    Attributes
    ----------
    mean_loads : (3,) ndarray
        Cycle means of X_A, Z_A (N), M_A (N m) with the body at rest.
    derivatives : (3, 3) ndarray
        ``derivatives[i, j] = ∂L̄_i/∂x_j``, x_j in (u, w, q), central differences.
    delta : (3,) ndarray
        Δu, Δw (m/s), Δq (rad/s).
    cycles : (7,) ndarray of int
        Cycles run: at rest, then u±, w±, q±.
    """

    mean_loads: np.ndarray
    derivatives: np.ndarray
    delta: np.ndarray
    cycles: np.ndarray

    def __post_init__(self):
        freeze_fields(self, ("mean_loads", "derivatives", "delta"))
        freeze_fields(self, ("cycles",), int)


def plot_loads(phase, loads, *, fig=None):
    """Draw X_A, Z_A (N) and M_A (N m) of ``loads`` (n, 3) against ``phase`` (two panels).

    Shared by the section and the vortex-lattice loads' ``plot``.

    Returns
    -------
    fig : matplotlib.figure.Figure
    grid : (2, 1) ndarray of Axes
        Forces, moment.
    lines : (2, 1) ndarray of lists of Line2D
    legend : matplotlib.legend.Legend
    """
    import matplotlib.pyplot as plt

    fig = fig or plt.figure()
    grid = fig.subplots(2, 1, sharex=True).reshape(2, 1)
    axes = grid[:, 0]
    lines = np.empty((2, 1), dtype=object)
    lines[0, 0] = [*axes[0].plot(phase, loads[:, 0], label="$X_A$"),
                   *axes[0].plot(phase, loads[:, 1], label="$Z_A$")]
    axes[0].set_ylabel("N")
    legend = axes[0].legend()
    lines[1, 0] = axes[1].plot(phase, loads[:, 2], label="$M_A$")
    axes[1].set_ylabel("N m")
    axes[1].set_xlabel("t / T")
    return fig, grid, lines, legend


def periodic_samples(period: float, t, x, n: int) -> np.ndarray:
    """u, w, q (n, 3) at the phases k/n of a T-periodic body motion given at times ``t``.

    Constant motion is repeated; otherwise a periodic cubic spline through the distinct
    phases t/T mod 1 (at least 4). Shared by the section and the vortex-lattice adapters.
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    x = np.asarray(x, dtype=float).reshape(t.size, -1)[:, :3]
    if not np.isfinite(x).all():
        raise ValueError("body motion x contains NaN or inf")
    if np.all(x == x[:1]):
        return np.repeat(x[:1], n, axis=0)
    phase = np.mod(t / period, 1.0)
    phase, idx = np.unique(phase, return_index=True)
    if phase.size < 4:
        raise ValueError("x varies but has fewer than 4 distinct phases: give the periodic "
                         "body motion at >= 4 times over the period")
    x = x[idx]
    spline = CubicSpline(np.append(phase, phase[0] + 1.0), np.vstack([x, x[:1]]),
                         bc_type="periodic")
    grid = np.arange(n) / n
    return spline(np.where(grid < phase[0], grid + 1.0, grid))


# -- the adapter --------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SectionCFD(AeroModel):
    """Loads of flapping wings from the 2D Navier–Stokes flow of their r₂ section.

    Parameters
    ----------
    thickness : float
        Thickness ratio of the elliptic section.
    chord : {"mean", "local"}
        Section chord c_s: the mean chord c̄ (default; section Re = the insect's Re) or c(r₂).
    grid : EllipticGrid or None
        Grid of chord 1; default :func:`ellipse_grid` with ``n_theta=128``, far field 25 chords
        and the smallest ``n_mu`` (multiple of 16, at least 96) that passes the solver's
        boundary-layer check at 1.25 times the largest section speed of the wing at rest.
    options : SolverOptions or None
        Solver options (default ``SolverOptions()``).
    cycle_tol : float
        Converged when the cycle-to-cycle change of the loads is below this (0.5 %).
    max_cycles : int
        Cycles (the transient included) after which a run that has not converged raises
        :class:`CFDError` (30: the dronefly's section at Re 100 needs 14-18 cycles to change
        by less than 0.5 %).
    samples : int
        Samples per period of the section kinematics (Fourier interpolated).
    cache : path-like, "default" or None
        Run cache directory; ``"default"``: ``$PERIODIC_FLIGHT_CACHE`` or
        ``~/.cache/periodic_flight/cfd``; ``None``: no cache.
    progress : bool
        tqdm progress bars (time left), when tqdm is installed.
    average : PhaseAverage or None
        ``None``: periodic loads (``cycle_tol``). A :class:`PhaseAverage`: loads averaged at
        each phase over many cycles, for flows that do not become periodic (then
        ``max_cycles`` must be at least ``transient + min_cycles``).

    Notes
    -----
    See ``docs/cfd-flight.rst``: strip similarity, no 3D leading-edge-vortex stabilisation, no
    tip vortices. Body accelerations (``xdot``) are not used.
    """

    thickness: float = 0.1
    chord: str = "mean"
    grid: EllipticGrid | None = None
    options: SolverOptions | None = None
    cycle_tol: float = 0.005
    max_cycles: int = 30
    samples: int = 512
    cache: object = _DEFAULT
    progress: bool = False
    average: PhaseAverage | None = None

    name = "cfd"
    description = ("the 2D Navier–Stokes flow of the wing section at r₂, scaled to the wing "
                   "by strip similarity (aerodynamics §2): no 3D leading-edge-vortex "
                   "stabilisation, no tip vortices, no spanwise flow; every CFD number here "
                   "carries that assumption, and the paper's flow solver is 3D")
    symbolic = False
    memory = True
    version = SOLVER_VERSION

    def __post_init__(self):
        if not 0.0 < self.thickness < 1.0:
            raise ValueError(f"thickness={self.thickness}: use a ratio in (0, 1), e.g. 0.1")
        if self.chord not in ("mean", "local"):
            raise ValueError(f"chord={self.chord!r}; use 'mean' or 'local'")
        if not self.cycle_tol > 0 or self.max_cycles < 2 or self.samples < 16:
            raise UserInputError("cycle_tol must be > 0, max_cycles >= 2 and samples >= 16")
        if self.average is not None:
            if not isinstance(self.average, PhaseAverage):
                raise TypeError(f"average={self.average!r}: use None or "
                                "cfd.PhaseAverage(transient=..., mean_tol=..., min_cycles=...)")
            self.average.check(self.max_cycles)
        if self.grid is not None and abs(self.grid.chord - 1.0) > 1e-9:
            raise ValueError(f"grid chord is {self.grid.chord:.6g}; build it with chord=1 "
                             "(lengths are in section chords)")

    # -- set-up -------------------------------------------------------------------------------
    @property
    def cache_dir(self):
        """The cache directory, or ``None`` when caching is off."""
        if self.cache is None:
            return None
        return str(RunCache(None if self.cache == _DEFAULT else self.cache).directory)

    def _setup(self, wing: WingMotion) -> WingSetup:
        """The :class:`WingSetup` of ``wing`` (the grid search of the default grid included)."""
        geom = strip_geometry(wing, self.chord)
        speed = reference_speed(wing, geom)
        reynolds = speed * geom.chord / wing.kinematic_viscosity
        return WingSetup(geom, speed, reynolds, self._grid(wing, geom, speed, reynolds))

    def _grid(self, wing, geom, speed, reynolds) -> EllipticGrid:
        if self.grid is not None:
            return self.grid
        opts = self.options or SolverOptions()
        rest = section_kinematics(wing, np.zeros((self.samples, 3)), geom, speed).motion()
        re_edge = 1.25 * rest.max_speed() * reynolds
        n_mu = 96
        while True:
            grid = ellipse_grid(thickness=self.thickness, n_mu=n_mu, n_theta=128)
            try:
                check_resolution(grid, re_edge, opts.min_boundary_layer_points)
                return grid
            except CFDError:
                n_mu += 16

    def section_run(self, wing: WingMotion, body: np.ndarray,
                    setup: WingSetup | None = None) -> SectionRun:
        """The :class:`SectionRun` of body motion ``body`` ((samples, 3) at phases k/samples).

        ``setup``: the wing's :class:`WingSetup`, if already computed.
        """
        setup = setup or self._setup(wing)
        kin = section_kinematics(wing, body, setup.geometry, setup.speed)
        return SectionRun(kinematics=kin, grid=setup.grid, nu=1.0 / setup.reynolds,
                          options=self.options or SolverOptions())

    def _settings(self, label: str) -> dict:
        return {"cycle_tol": self.cycle_tol, "max_cycles": self.max_cycles,
                "average": self.average, "cache_dir": self.cache_dir,
                "progress": self.progress, "label": label}

    def _body_samples(self, period, t, x) -> np.ndarray:
        return periodic_samples(period, t, x, self.samples)

    def _body_loads(self, wing, geom, speed, phase, force, moment) -> np.ndarray:
        R = wing_frames(wing, np.asarray(phase) * wing.period)[0]
        xw, yw, zw = R[:, :, 0], R[:, :, 1], R[:, :, 2]
        q = wing.density * speed**2 * geom.chord  # force per span = F* ρ U² c_s
        f_span = np.asarray(force) * q
        m_span = np.asarray(moment) * q * geom.chord
        f = geom.force_factor * (f_span.real[:, None] * zw - f_span.imag[:, None] * yw)
        point = np.asarray(wing.hinge)[None, :] + geom.center_of_force * xw
        m = np.cross(point, f) + geom.couple_factor * m_span[:, None] * xw
        return 2.0 * np.column_stack([f[:, 0], f[:, 2], m[:, 1]])

    # -- loads --------------------------------------------------------------------------------
    def section_loads(self, wing: WingMotion, t, x) -> SectionLoads:
        """Periodic (or phase-averaged) loads for the periodic body motion ``x(t)``, as a result.

        Parameters
        ----------
        wing : WingMotion
        t : (n,) array_like
            Times (s); the motion is taken T-periodic, the loads returned at these times.
        x : (n, 4) or (n, 3) array_like
            u, w (m/s), q (rad/s) (θ ignored) at those times (SI).

        Returns
        -------
        SectionLoads

        Raises
        ------
        CFDError
            Not periodic within ``max_cycles`` (with the last change), the phase average not
            converged (with the standard errors), or a solver failure.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        setup = self._setup(wing)
        run = self.section_run(wing, self._body_samples(wing.period, t, x), setup)
        phase = np.mod(t / wing.period, 1.0)
        return self._result(wing, setup, phase, _execute(run, self._settings("section"), phase))

    def _result(self, wing, setup: WingSetup, phase, out: _Sampled) -> SectionLoads:
        run = out.run
        changes = run.changes
        geom, speed = setup.geometry, setup.speed
        return SectionLoads(phase=phase,
                            loads=self._body_loads(wing, geom, speed, phase, out.force,
                                                   out.moment),
                            cycles=int(run.cycles),
                            change=float(changes[-1]) if changes.size else math.nan,
                            changes=changes, reynolds=setup.reynolds, geometry=geom,
                            averaged=int(run.averaged), stderr=run.stderr,
                            cycle_means=self._cycle_means(wing, geom, speed, run))

    def _cycle_means(self, wing, geom, speed, run: PeriodicRun) -> np.ndarray:
        """X_A, Z_A, M_A (N, 3) averaged over each averaged cycle's 256 compare phases.

        The map from (F'_x, F'_y, M') to the body loads is linear at each phase, so it is
        evaluated once for unit section loads.
        """
        force, moment = run.cycle_force, run.cycle_moment
        n = _COMPARE.size
        if force.shape[0] == 0:
            return np.zeros((0, 3))
        unit = self._body_loads(wing, geom, speed, np.tile(_COMPARE, 3),
                                np.repeat([1.0, 1j, 0.0], n), np.repeat([0.0, 0.0, 1.0], n))
        bx, by, bm = unit[:n], unit[n:2 * n], unit[2 * n:]
        return (force.real @ bx + force.imag @ by + moment @ bm) / n

    def loads_numeric(self, wing: WingMotion, t, x, xdot=None) -> np.ndarray:
        """Loads (n, 3) X_A, Z_A, M_A (SI) of the converged cycle at times ``t``.

        See :meth:`section_loads`; ``xdot`` is not used.
        """
        return self.section_loads(wing, t, x).loads

    def loads_many(self, calls, *, executor: Executor | None = None) -> list[np.ndarray]:
        """:meth:`loads_numeric` of several independent cases, run in parallel.

        Parameters
        ----------
        calls : sequence of tuples
            ``(wing, t, x)`` or ``(wing, t, x, xdot)``, as :meth:`loads_numeric` takes them
            (each its own kinematics and body motion).
        executor : concurrent.futures.Executor or None
            As in :meth:`tabulate` (default: a process pool over the cores).

        Returns
        -------
        list of (n, 3) ndarray
            X_A, Z_A, M_A (SI) of each call, in order.

        Notes
        -----
        The tasks carry the sampled section runs (arrays), not the wings, so the wing motions
        need not be picklable; the flight pipeline uses this method for its held-body and
        kinematic-parameter runs. The set-up of each distinct wing is computed once.
        """
        setups: dict = {}
        specs, phases, wings = [], [], []
        for k, call in enumerate(calls):
            wing, t, x = call[:3]
            setup = setups.get(id(wing))
            if setup is None:
                setup = setups[id(wing)] = self._setup(wing)
            t = np.atleast_1d(np.asarray(t, dtype=float))
            specs.append((self.section_run(wing, self._body_samples(wing.period, t, x), setup),
                          self._settings(f"run {k + 1}")))
            phases.append(np.mod(t / wing.period, 1.0))
            wings.append((wing, setup))
        results = self._submit(specs, phases, executor)
        return [self._body_loads(wing, setup.geometry, setup.speed, ph, r.force, r.moment)
                for (wing, setup), ph, r in zip(wings, phases, results)]

    # -- derivative runs (flight-model §9, §11) -------------------------------------------------
    def tabulate(self, wing: WingMotion, phase, orbit, delta, *, xdot=None,
                 executor: Executor | None = None) -> Tabulated:
        r"""Orbit loads and ±Δ central-difference derivatives as an :class:`aero.Tabulated`.

        Parameters
        ----------
        wing : WingMotion
        phase : (n,) array_like
            Phases t/T in [0, 1), increasing, at which the loads are tabulated.
        orbit : (n, 3) or (n, 4) array_like
            Body motion u, w (m/s), q (rad/s) (θ ignored) of the periodic orbit at ``phase``.
        delta : float, (3,) sequence or mapping
            Δu, Δw (m/s), Δq (rad/s); one float applies to all three (mind the units); a
            mapping ``{"u": ..., "w": ..., "q": ...}``.
        xdot : optional
            Not used (the section flow sees the body accelerations through its own frame).
        executor : concurrent.futures.Executor or None
            Where the seven independent runs go (any object with ``.submit``, e.g.
            ``dask.distributed.Client(...).get_executor()``); default a
            :class:`~concurrent.futures.ProcessPoolExecutor` over ``os.cpu_count()`` workers.

        Returns
        -------
        aero.Tabulated

        Notes
        -----
        Runs: the orbit x₀(t), and x₀(t) ± Δ_j e_j for j in (u, w, q), each until periodic
        (or phase-averaged, ``average``; then mind the noise of the differences);
        ``∂L_i/∂x_j(t) = (L_i⁺(t) − L_i⁻(t)) / (2Δ_j)`` (flight-model §9). The ±Δ shifts are
        applied to the sampled orbit, so the seven runs share its samples exactly. Tasks carry
        sampled kinematics arrays, never CasADi objects.
        """
        return self._tabulate(wing, phase, orbit, delta, executor)[0]

    def _tabulate(self, wing, phase, orbit, delta, executor):
        phase = np.asarray(phase, dtype=float)
        orbit = np.asarray(orbit, dtype=float).reshape(phase.size, -1)[:, :3]
        if np.any(np.diff(phase) <= 0) or phase[0] < 0 or phase[-1] >= 1:
            raise ValueError("phase must increase strictly within [0, 1)")
        d = delta_vector(delta)
        setup = self._setup(wing)
        base = self._body_samples(wing.period, phase * wing.period, orbit)
        bodies = [base] + plus_minus(base, d)
        labels = ["orbit"] + [f"{v}{tag}" for v in _VARIABLES for tag in "+-"]
        specs = [(self.section_run(wing, body, setup), self._settings(label))
                 for label, body in zip(labels, bodies)]
        results = self._submit(specs, [phase] * len(specs), executor)
        geom, speed = setup.geometry, setup.speed
        loads = [self._body_loads(wing, geom, speed, phase, r.force, r.moment) for r in results]
        deriv = central_difference(loads[1:], d)
        tab = Tabulated(phase=phase, orbit_loads=loads[0], orbit=orbit, derivatives=deriv,
                        period=wing.period)
        return tab, [r.run.cycles for r in results]

    def mean_derivatives(self, wing: WingMotion, delta, *, executor: Executor | None = None,
                         n_phase: int = 256) -> MeanDerivatives:
        r"""Deprecated: ``periodic_flight.flight.averaged_derivatives`` computes them (§11).

        Cycle-mean loads and their ±Δ derivatives with the body held at u = w = q = 0, over
        ``n_phase`` uniform phases: :meth:`tabulate` of the body at rest and the periodic
        mean of its tables.

        Returns
        -------
        MeanDerivatives
        """
        warnings.warn("SectionCFD.mean_derivatives is deprecated and will be removed in the "
                      "next release; use periodic_flight.flight.averaged_derivatives(FlightModel"
                      "(insect, SectionCFD(...)), trim) (the one implementation of §11)",
                      DeprecationWarning, stacklevel=2)
        phase = np.arange(n_phase) / n_phase
        tab, cycles = self._tabulate(wing, phase, np.zeros((n_phase, 3)), delta, executor)
        return MeanDerivatives(mean_loads=periodic_mean(phase, tab.orbit_loads),
                               derivatives=periodic_mean(phase, tab.derivatives),
                               delta=delta_vector(delta), cycles=np.array(cycles, dtype=int))

    @staticmethod
    def _submit(specs, phases, executor) -> list[_Sampled]:
        if executor is None:
            workers = max(1, min(len(specs), os.cpu_count() or 1))
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(_execute, run, s, ph)
                           for (run, s), ph in zip(specs, phases)]
                return [f.result() for f in futures]
        futures = [executor.submit(_execute, run, s, ph) for (run, s), ph in zip(specs, phases)]
        return [f.result() for f in futures]

    # -- flow memory (flight-model §12) ---------------------------------------------------------
    def periodic_flow(self, wing: WingMotion, t, x):
        """The flow state at the end of the converged cycle for the periodic body motion x(t).

        The start of a simulation coupled with the body (flight-model §12) on the orbit:
        :meth:`coupled_flow`'s ``initial_flow``. The run is the one :meth:`section_loads`
        and :meth:`tabulate` make for the same ``t`` and ``x`` (a cache hit after them).

        Parameters
        ----------
        wing : WingMotion
        t, x
            As :meth:`section_loads`.

        Returns
        -------
        FlowState
            In solver units; its time is a whole number of periods (runs land on them).

        Raises
        ------
        ValueError
            ``average`` is set: a phase-averaged flow has no periodic state to start from.
        CFDError
            As :meth:`section_loads`.
        """
        if self.average is not None:
            raise ValueError("periodic_flow needs a periodic run (average=None): a flow that "
                             "is only phase-averaged has no state on the periodic orbit")
        t = np.atleast_1d(np.asarray(t, dtype=float))
        run = self.section_run(wing, self._body_samples(wing.period, t, x))
        return run_periodic(run, **self._settings("section")).state

    def coupled_flow(self, wing: WingMotion, body, *, t0: float = 0.0,
                     initial_flow=None) -> CoupledSection:
        """The section flow advanced step by step with the body (:class:`CoupledSection`).

        The coupled-flow ability of :meth:`periodic_flight.aero.AeroModel.coupled_flow` (its
        arguments), started from rest or from a :meth:`periodic_flow` state.
        """
        return CoupledSection(self, wing, body, t0=t0, initial_flow=initial_flow)

    def __repr__(self) -> str:
        avg = "" if self.average is None else f"average={self.average!r}, "
        return (f"SectionCFD(thickness={self.thickness:g}, chord={self.chord!r}, "
                f"cycle_tol={self.cycle_tol:g}, max_cycles={self.max_cycles}, {avg}"
                f"cache={self.cache_dir!r})")
