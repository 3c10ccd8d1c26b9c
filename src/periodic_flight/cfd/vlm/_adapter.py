r"""The vortex-lattice flight adapter: :class:`VortexLattice` implements ``aero.AeroModel``.

For a T-periodic body motion x(t) it builds the lattice of the insect's own planform (the beta
chord distribution, the pitch axis x̂₀ c from the leading edge on the wing's x axis), samples
the wing's rotation and angular velocity relative to the body at the step times
(:func:`periodic_flight.cfd._adapter._section_motion.wing_frames`), runs the flow wingbeat after
wingbeat until the loads repeat (:func:`run_wingbeats`) and returns the last cycle's loads at
the requested times (periodic linear interpolation between steps). Numeric path only, with
flow memory (``memory = True``): several runs at once (``loads_many``, ``tabulate``: restarted
from one periodic flow, in parallel, ``_batch``), the periodic flow of a run
(``periodic_flow``) and the flow stepped with the body (``coupled_flow``, ``_coupled``) for
the simulations of flight-model §12.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..._errors import UserInputError
from ...aero import AeroModel, WingMotion
from .._adapter._cache import RunCache
from .._adapter._section import periodic_samples, plot_loads
from .._adapter._section_motion import wing_frames
from ._batch import LatticeRun, checked_periodic, run_batch
from ._coupled import CoupledLattice
from ._lattice import Lattice, planform_lattice
from ._periodic import VLM_VERSION
from ._solver import VLMProblem, VLMState

__all__ = ["RESTART_TOL", "VortexLattice", "WingbeatLoads"]

_DEFAULT = "default"

#: Cycle-to-cycle change below which a run restarted from a periodic flow (the ±Δ and
#: kinematic-step runs, whose loads are differenced) is periodic; Δ = 0.01 in flight-model §5
#: units changes the loads by about 0.5 %, so this leaves the differences good to ~0.2 %.
RESTART_TOL = 1e-5


@dataclass(frozen=True)
class WingbeatLoads:
    """Loads of both wings over the last of ``cycles`` wingbeats (body axes, SI).

    Attributes
    ----------
    phase : (n,) ndarray
        Phases t/T of the steps' ends, (k + 1)/n.
    loads : (n, 3) ndarray
        X_A, Z_A (N), M_A (N m) about the body centre of mass.
    cycles : int
        Wingbeats run from rest.
    changes : (cycles − 1,) ndarray
        Cycle-to-cycle change of every cycle after the first.
    cycle_means : (cycles, 3) ndarray
        Mean loads of every cycle.
    """

    phase: np.ndarray
    loads: np.ndarray
    cycles: int
    changes: np.ndarray
    cycle_means: np.ndarray

    @property
    def mean(self) -> np.ndarray:
        """Cycle-mean loads (3,) of the last cycle."""
        return self.loads.mean(axis=0)

    def at(self, phase) -> np.ndarray:
        """Loads (m, 3) at phases (periodic linear interpolation)."""
        ph = np.concatenate([[self.phase[-1] - 1.0], self.phase])
        val = np.vstack([self.loads[-1:], self.loads])
        x = np.mod(np.asarray(phase, dtype=float), 1.0)
        x = np.where(x < ph[0], x + 1.0, x)
        return np.column_stack([np.interp(x, ph, val[:, i]) for i in range(3)])

    def __repr__(self) -> str:
        x, z, m = self.mean
        last = self.changes[-1] if self.changes.size else math.nan
        return (f"WingbeatLoads({self.phase.size} steps, mean X_A={x:.4g} N, Z_A={z:.4g} N, "
                f"M_A={m:.4g} N m, {self.cycles} cycles, change {last:.3g})")

    def plot(self, *, fig=None):
        """X_A, Z_A and M_A against phase.

        Returns
        -------
        control.ControlPlot
            ``axes`` (2, 1): forces, moment.
        """
        import control

        fig, grid, lines, legend = plot_loads(self.phase, self.loads, fig=fig)
        grid[0, 0].set_title(f"vortex lattice, cycle {self.cycles}, change "
                             f"{self.changes[-1] if self.changes.size else math.nan:.2g}")
        return control.ControlPlot(lines, grid, fig, legend)


@dataclass(frozen=True, eq=False)
class VortexLattice(AeroModel):
    """Loads of flapping wings from an unsteady vortex-lattice flow (inviscid, 3D).

    Parameters
    ----------
    n_chord, n_span : int
        Panels along the chord and the span (each ≥ 2).
    steps_per_cycle : int
        Time steps per wingbeat.
    core : float
        r₀, the vortex core radius of a wake segment when it is shed (and of the wings' rings
        seen from the wake), as a fraction of the mean chord; cores then grow with age,
        r_c² = r₀² + 4aνt (Lamb–Oseen, ν of the wing's air).
    tangency_core : float or None
        r₀ of the wake seen from the wings' collocation points (fraction of the mean chord);
        None (default): ``core`` (a smaller one is worse in hover, ``docs/vortex-lattice.rst``).
    chord_spacing : {"cosine", "uniform"}
        Chordwise panels at the chord fractions ½(1 − cos πi/M), fine at both edges (the
        default), or equal.
    leading_edge : bool
        Leading-edge separation (a wake sheet shed from the leading edge too).
    critical_lesp : float or None
        With ``leading_edge``: the critical leading-edge suction parameter A₀* of the LESP
        criterion (0.11 for a flat plate, ``cfd.vlm.FLAT_PLATE_LESP``; not validated,
        ``docs/vortex-lattice.rst``); None: the full Kutta condition at the leading edge.
    near_wake_cycles : float
        Wingbeats of wake that move freely with the flow (the near wake, default ¼: the wake
        of the current half-stroke); older rows (the far wake) descend rigidly with the
        momentum-theory inflow of the wings' mean force (``docs/vortex-lattice.rst``, *Wake*).
    wake_cycles : float
        Wingbeats of wake kept in all (older rows are dropped).
    penetration : {"none", "remove", "push"}
        What happens to a wake vertex whose path crosses its own wing's plate (the wing
        meeting its own wake at the stroke reversals): it passes through (``"none"``), the
        rings at it lose their circulation (``"remove"``), or it is put back on its side
        (``"push"``) (:class:`~periodic_flight.cfd.vlm.VLMProblem`).
    cycle_tol : float
        Periodic when the cycle-to-cycle change of the loads is below this.
    max_cycles : int
        Wingbeats after which a run from rest that has not become periodic raises.
    restart_cycles : int
        Wingbeats after which a run continued from a periodic flow (the runs of
        :meth:`loads_many`, to a change below :data:`RESTART_TOL`) that has not become
        periodic raises. Such a run's change can fall by only a factor of about 3 a wingbeat
        (one of the runs that differentiate the hawkmoth's trim residual: 4·10⁻⁴, 1.1·10⁻⁴,
        4.5·10⁻⁵ at wingbeats 6–8; at 160 steps a wingbeat one fell by 0.67 a wingbeat), so it
        can need more wingbeats than ``max_cycles`` to reach 10⁻⁵.
    cache : path-like, "default" or None
        Run cache directory (as :class:`periodic_flight.cfd.SectionCFD`); the flight
        pipeline keeps its results from these runs there too (``cache_dir``).
    progress : bool
        tqdm progress bar.

    Notes
    -----
    See ``docs/vortex-lattice.rst``: inviscid (no skin friction, no vortex bursting), no body
    flow. Body accelerations (``xdot``) are not used: the lattice's own unsteady term carries
    the added mass of the body motion's history.
    """

    n_chord: int = 4
    n_span: int = 8
    steps_per_cycle: int = 40
    core: float = 0.25
    tangency_core: float | None = None
    chord_spacing: str = "cosine"
    leading_edge: bool = False
    critical_lesp: float | None = None
    near_wake_cycles: float = 0.25
    wake_cycles: float = 3.0
    penetration: str = "none"
    cycle_tol: float = 1e-3
    max_cycles: int = 8
    restart_cycles: int = 16
    cache: object = _DEFAULT
    progress: bool = False

    symbolic = False

    def __post_init__(self):
        for name in ("n_chord", "n_span"):
            v = getattr(self, name)
            if int(v) != v or v < 2:
                raise UserInputError(f"{name}={v!r}: a vortex lattice needs at least 2 panels in "
                                     "each direction")
        if int(self.steps_per_cycle) != self.steps_per_cycle or self.steps_per_cycle < 8:
            raise UserInputError(f"steps_per_cycle={self.steps_per_cycle!r}: use >= 8 steps")
        if not self.core > 0:
            raise UserInputError(f"core={self.core!r}: a positive fraction of the mean chord")
        if not 0 < self.near_wake_cycles <= self.wake_cycles:
            raise UserInputError(f"near_wake_cycles={self.near_wake_cycles!r} and wake_cycles="
                                 f"{self.wake_cycles!r}: need 0 < near_wake_cycles <= "
                                 "wake_cycles")
        if self.penetration not in ("none", "remove", "push"):
            raise UserInputError(f"penetration={self.penetration!r}; use 'none', 'remove' or "
                                 "'push'")
        if self.critical_lesp is not None and not self.leading_edge:
            raise UserInputError(f"critical_lesp={self.critical_lesp!r} needs leading_edge=True")
        if (not self.cycle_tol > 0 or self.max_cycles < 2 or self.restart_cycles < 1
                or int(self.restart_cycles) != self.restart_cycles):
            raise UserInputError(f"cycle_tol={self.cycle_tol!r}, max_cycles={self.max_cycles!r}, "
                                 f"restart_cycles={self.restart_cycles!r}: need cycle_tol > 0, "
                                 "max_cycles >= 2 and restart_cycles >= 1")

    def loads(self, wing: WingMotion, t, x, xdot=None):
        """Not available: the vortex lattice has no symbolic path (use loads_numeric)."""
        raise TypeError("VortexLattice is numeric (symbolic = False): use loads_numeric()")

    # -- set-up -------------------------------------------------------------------------------
    def lattice(self, wing: WingMotion) -> Lattice:
        """The wing's lattice: beta planform, pitch axis on the wing's x axis."""
        plan, x0 = wing.planform, wing.pitch_axis
        length = plan.length
        return planform_lattice(length, lambda s: -x0 * plan.chord(s / length),
                                lambda s: (1.0 - x0) * plan.chord(s / length),
                                n_chord=self.n_chord, n_span=self.n_span,
                                chord_spacing=self.chord_spacing)

    def disk_area(self, wing: WingMotion) -> float:
        """A = Φ R² (m²): the area both wings sweep, Φ the widest angle between span axes."""
        x = self.wing_samples(wing)[0][:, :, 0]
        stroke = float(np.arccos(np.clip(x @ x.T, -1.0, 1.0)).max())
        return stroke * wing.planform.length**2

    def problem(self, wing: WingMotion) -> VLMProblem:
        """The :class:`VLMProblem` of ``wing`` (lattice, cores, air, near and far wake)."""
        n = self.steps_per_cycle
        cbar = wing.planform.mean_chord
        tangency = None if self.tangency_core is None else self.tangency_core * cbar
        return VLMProblem(self.lattice(wing), core=self.core * cbar, tangency_core=tangency,
                          density=wing.density, kinematic_viscosity=wing.kinematic_viscosity,
                          leading_edge=self.leading_edge,
                          critical_lesp=self.critical_lesp, symmetric=True,
                          max_wake_rows=max(1, round(self.wake_cycles * n)),
                          free_wake_rows=max(1, round(self.near_wake_cycles * n)),
                          disk_area=self.disk_area(wing), averaging_time=wing.period,
                          penetration=self.penetration)

    def wing_samples(self, wing: WingMotion) -> tuple[np.ndarray, np.ndarray]:
        """Body ← wing rotation (n, 3, 3) and relative angular velocity (n, 3) at phases k/n."""
        n = self.steps_per_cycle
        return wing_frames(wing, np.arange(n) * wing.period / n)

    @property
    def cache_dir(self):
        """The cache directory, or ``None`` when caching is off."""
        if self.cache is None:
            return None
        return str(RunCache(None if self.cache == _DEFAULT else self.cache).directory)

    # -- loads --------------------------------------------------------------------------------
    def wingbeat_loads(self, wing: WingMotion, t, x) -> WingbeatLoads:
        """Periodic loads for the periodic body motion ``x(t)``, as a result.

        Parameters
        ----------
        wing : WingMotion
        t : (n,) array_like
            Times (s) at which x is given; the motion is taken T-periodic.
        x : (n, 4) or (n, 3) array_like
            u, w (m/s), q (rad/s) (θ ignored).

        Returns
        -------
        WingbeatLoads

        Raises
        ------
        VLMError
            Not periodic within ``max_cycles`` (with the changes), or the flow blew up.
        """
        n = self.steps_per_cycle
        out = checked_periodic(self._run_from_rest(wing, t, x), self.cycle_tol, wing.period)
        changes, loads = out["changes"], out["loads"]
        return WingbeatLoads(phase=np.arange(1, n + 1) / n, loads=loads[-1],
                             cycles=int(out["cycles"]), changes=changes,
                             cycle_means=loads.mean(axis=1))

    def loads_numeric(self, wing: WingMotion, t, x, xdot=None) -> np.ndarray:
        """Loads (n, 3) X_A, Z_A, M_A (SI) of the periodic cycle at times ``t``.

        See :meth:`wingbeat_loads`; ``xdot`` is not used.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return self.wingbeat_loads(wing, t, x).at(t / wing.period)

    # -- the abilities of a numeric model with flow memory (aero.AeroModel) -----------------
    name = "vortex-lattice"
    description = ("the 3D unsteady vortex lattice of both wings (aerodynamics §2b, "
                   "docs/vortex-lattice.rst): inviscid (no skin friction, no vortex "
                   "bursting), no body flow, flat rigid wings, a trailing-edge wake with a "
                   "prescribed far wake, the force normal to the plate; its revolving-plate "
                   "lift is within 15 % of Dickinson et al. (1999) and its Wagner and "
                   "panel-convergence checks pass (cycle-mean loads within 0.2 % of the "
                   "lattice with panels and step halved), but its elliptic-wing lift slope is "
                   "8.6, 5.5 and 3.9 % below lifting line at AR 4, 6 and 8 and its Theodorsen "
                   "lift amplitude 6 % and 11 % high at k = 0.5 and 1")
    memory = True
    version = VLM_VERSION

    def lattice_run(self, wing: WingMotion, t, x) -> LatticeRun:
        """The run of the periodic body motion ``x(t)`` as arrays (:class:`LatticeRun`)."""
        n = self.steps_per_cycle
        t = np.atleast_1d(np.asarray(t, dtype=float))
        body = periodic_samples(wing.period, t, x, n)
        body = np.roll(body, -1, axis=0)  # step k ends at phase (k + 1)/n
        rot, om = self.wing_samples(wing)
        return LatticeRun(self.problem(wing), rot, om, np.asarray(wing.hinge, dtype=float),
                          float(wing.period), body)

    def _run_from_rest(self, wing: WingMotion, t, x) -> dict:
        return self.lattice_run(wing, t, x).from_rest(
            cycles=self.max_cycles, cycle_tol=self.cycle_tol, cache_dir=self.cache_dir,
            progress=self.progress)

    def loads_many(self, calls, *, executor=None) -> list[np.ndarray]:
        """:meth:`loads_numeric` of several cases; those of one wing restarted from one flow.

        Parameters
        ----------
        calls : sequence of tuples
            ``(wing, t, x)`` or ``(wing, t, x, xdot)`` as :meth:`loads_numeric` takes them
            (``xdot`` is not used).
        executor : optional
            Anything with ``submit(fn, *args) -> future`` (e.g. a
            :class:`~concurrent.futures.ProcessPoolExecutor`, or
            ``dask.distributed.Client(...).get_executor()``); default a process pool over the
            cores. Tasks carry arrays (:class:`LatticeRun`), never the wings' closures.

        Returns
        -------
        list of (n, 3) ndarray
            X_A, Z_A, M_A (SI) of each call at its times.

        Notes
        -----
        The calls of one lattice, period and hinge are differences of each other in the
        pipeline (±Δ runs, kinematic steps): the first is run from rest until its change is
        below ``cycle_tol``, then every one of them (the first too) continues from that
        periodic flow until its change is below :data:`RESTART_TOL`, in parallel
        (``cfd.vlm._batch``); each run is cached (a repeated call reads them all, an
        interrupted one resumes).
        """
        calls = list(calls)
        runs = [self.lattice_run(*call[:3]) for call in calls]
        out = run_batch(runs, cycles=self.max_cycles, restart_cycles=self.restart_cycles,
                        cycle_tol=self.cycle_tol,
                        restart_tol=RESTART_TOL, cache_dir=self.cache_dir, executor=executor,
                        progress=self.progress)
        n = self.steps_per_cycle
        return [WingbeatLoads(phase=np.arange(1, n + 1) / n, loads=r["loads"],
                              cycles=r["cycles"], changes=r["changes"],
                              cycle_means=r["loads"].mean(axis=0)[None]).at(
                                  np.atleast_1d(np.asarray(call[1], dtype=float))
                                  / call[0].period)
                for call, r in zip(calls, out)]

    def periodic_flow(self, wing: WingMotion, t, x) -> VLMState:
        """The flow at the end of the periodic run of ``x(t)`` (that of :meth:`loads_numeric`).

        Returns
        -------
        VLMState
            At a whole number of wingbeats (a cache hit after :meth:`loads_numeric`).
        """
        out = self._run_from_rest(wing, t, x)
        return checked_periodic(out, self.cycle_tol, wing.period)["state"]

    def coupled_flow(self, wing: WingMotion, body, *, t0: float = 0.0,
                     initial_flow=None) -> CoupledLattice:
        """The lattice flow stepped with the body (:class:`CoupledLattice`, aero.CoupledFlow).

        Arguments as :meth:`periodic_flight.aero.AeroModel.coupled_flow`; steps of
        T/``steps_per_cycle`` on the periodic runs' step times.
        """
        rot, om = self.wing_samples(wing)
        return CoupledLattice(self.problem(wing), rot, om, wing.hinge, wing.period, body,
                              t0=t0, initial_flow=initial_flow)

    def __repr__(self) -> str:
        le = "LE+TE" if self.leading_edge else "TE"
        if self.leading_edge and self.critical_lesp is not None:
            le += f" (LESP {self.critical_lesp:g})"
        return (f"VortexLattice({self.n_chord}x{self.n_span} panels, "
                f"{self.steps_per_cycle} steps/cycle, core {self.core:g} c, {le} shedding, "
                f"wake {self.near_wake_cycles:g} free + {self.wake_cycles:g} cycles, "
                f"cache={self.cache_dir!r})")
