r"""Driver: run the wing-section flow over a time interval and record the loads.

Problem (grid, motion, viscosity, options) → :func:`simulate` → :class:`FlowResult`. Each step
solves ∂ω/∂t + u_r·∇ω = ν∇²ω, ∇²ψ = −ω in the wing frame (see ``_stepping``) and integrates the
wall pressure and shear (see ``_forces``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ._boundary import FarField, WallVorticity
from ._errors import CFDError, GridResolutionError
from ._forces import surface_loads
from ._grid import EllipticGrid
from ._motion import RigidMotion
from ._stepping import FlowState, initial_state, make_step

__all__ = ["SolverOptions", "FlowResult", "simulate", "check_resolution", "stepper"]


@dataclass(frozen=True)
class SolverOptions:
    """Numerical options of :func:`simulate`.

    Attributes
    ----------
    cfl : float
        Target CFL number of the adaptive step.
    viscous : float
        Viscous step limit Δt ≤ viscous · Δn²/ν (Δn smallest wall spacing); applies to
        ``wall_coupling="lagged"`` only.
    max_cfl : float
        CFL number beyond which a step raises :class:`CFDError`.
    dt_max : float or None
        Largest step (default 0.05 chord).
    far_field : FarField
        Outer vorticity condition.
    wall : WallVorticity
        No-slip wall-vorticity formula.
    sponge : float
        Peak absorption rate of the far-field vorticity sponge (0: none).
    min_boundary_layer_points : float
        Grid nodes required across the boundary-layer thickness c/√Re at the wall's widest
        spacing; coarser grids are refused (0 disables the check).
    record_every : int
        Record the loads every this many steps.
    wall_coupling : {"implicit", "lagged"}
        No-slip at the new time level by an influence matrix (default; the step is limited
        by the CFL number only), or the wall vorticity lagged one step (limited by
        ``viscous``). See ``make_step``.
    """

    cfl: float = 0.5
    viscous: float = 0.5
    max_cfl: float = 1.0
    dt_max: float | None = None
    far_field: FarField = FarField.CONVECTIVE
    wall: WallVorticity = WallVorticity.THOM
    sponge: float = 1.0
    min_boundary_layer_points: float = 3.0
    record_every: int = 1
    wall_coupling: str = "implicit"


@dataclass(frozen=True)
class FlowResult:
    """Loads history of a flow simulation.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Times.
    force : ndarray of complex, shape (n,)
        Force Fx + i Fy per unit span, body axes (x along the chord towards the trailing edge).
    moment : ndarray, shape (n,)
        Moment about ``moment_point``, counter-clockwise positive.
    angle : ndarray, shape (n,)
        Chord angle β(t).
    grid : EllipticGrid
    nu : float
        Kinematic viscosity.
    moment_point : complex
        Point of the moment, body coordinates.
    final : FlowState
        Flow at the last time.
    steps : int
        Time steps taken.
    """

    t: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    angle: np.ndarray
    grid: EllipticGrid
    nu: float
    moment_point: complex
    final: FlowState = field(repr=False)
    steps: int = 0

    @property
    def force_inertial(self) -> np.ndarray:
        """Force in inertial axes, e^{iβ} F, shape (n,)."""
        return self.force * np.exp(1j * self.angle)

    def coefficients(self, speed: float = 1.0, chord: float | None = None) -> dict:
        """Return force (inertial axes) and moment coefficients F/(½U²c), M/(½U²c²)."""
        c = self.grid.chord if chord is None else chord
        q = 0.5 * speed**2 * c
        f = self.force_inertial / q
        return {"t": self.t, "cx": f.real, "cy": f.imag, "cm": self.moment / (q * c)}

    def plot(self, *, fig=None):
        """The inertial force components and the moment against time.

        Returns
        -------
        control.ControlPlot
            ``axes`` (1, 1); ``lines[0, 0]`` F_x, F_y, M.
        """
        import control
        import matplotlib.pyplot as plt

        fig = fig or plt.figure()
        ax = fig.subplots()
        f = self.force_inertial
        lines = np.empty((1, 1), dtype=object)
        lines[0, 0] = [*ax.plot(self.t, f.real, label="$F_x$"),
                       *ax.plot(self.t, f.imag, label="$F_y$"),
                       *ax.plot(self.t, self.moment, label="$M$")]
        ax.set_xlabel("t")
        legend = ax.legend()
        return control.ControlPlot(lines, np.array([[ax]]), fig, legend)

    def __repr__(self) -> str:
        return (
            f"FlowResult({self.grid!r}, nu={self.nu:.4g}, t=[{self.t[0]:.4g}, {self.t[-1]:.4g}], "
            f"{self.steps} steps)"
        )


def check_resolution(grid: EllipticGrid, reynolds: float, min_points: float = 3.0) -> None:
    """Refuse a grid too coarse for the boundary layer at Reynolds number ``reynolds``.

    Parameters
    ----------
    grid : EllipticGrid
    reynolds : float
        U c / ν with U the largest wall speed.
    min_points : float
        Nodes required across δ = c/√Re.

    Raises
    ------
    GridResolutionError
        With the ``n_mu`` that would pass.

    Notes
    -----
    The check compares the largest wall-normal spacing Δn (mid-chord) with the laminar
    boundary-layer thickness δ ≈ c/√Re: δ/Δn ≥ ``min_points``.
    """
    if min_points <= 0 or reynolds <= 0:
        return
    delta = grid.chord / math.sqrt(reynolds)
    dn = float(grid.wall_normal_spacing.max())
    if delta / dn < min_points:
        need = math.ceil(grid.n_mu * dn * min_points / delta)
        raise GridResolutionError(
            f"grid too coarse for Re = {reynolds:.4g}: the wall spacing {dn:.3g} puts only "
            f"{delta / dn:.2f} nodes across the boundary layer c/sqrt(Re) = {delta:.3g} "
            f"(need {min_points:g}); use n_mu >= {need} (or a smaller far_field), or lower Re"
        )


def stepper(grid: EllipticGrid, motion: RigidMotion, nu: float,
            options: SolverOptions | None = None) -> Callable:
    """The adaptive step of :func:`simulate` (``make_step`` with ``options``).

    Build it once and pass it to successive :func:`simulate` calls of the same grid, motion,
    viscosity and options (``step=``) to keep its factorisations (one per step size, each
    with an n_θ-column influence matrix) from one call to the next.

    Parameters
    ----------
    grid : EllipticGrid
    motion : RigidMotion
    nu : float
        Kinematic viscosity.
    options : SolverOptions or None
        Numerical options (default ``SolverOptions()``).

    Returns
    -------
    callable
        ``step(state, t_stop=None) -> FlowState`` (see ``make_step``).

    Examples
    --------
    >>> import periodic_flight.cfd as cfd
    >>> g = cfd.circle_grid(n_mu=32, n_theta=32, far_field=8)
    >>> motion = cfd.translation(speed=1.0)
    >>> step = cfd.stepper(g, motion, 1 / 20)
    >>> a = cfd.simulate(g, motion, 1 / 20, 0.1, step=step)
    >>> b = cfd.simulate(g, motion, 1 / 20, 0.2, t0=0.1, initial=a.final, step=step)
    >>> b.final.t
    0.2
    """
    opts = SolverOptions() if options is None else options
    return make_step(grid, motion, nu, cfl=opts.cfl, viscous=opts.viscous,
                     max_cfl=opts.max_cfl, dt_max=opts.dt_max, far_field=opts.far_field,
                     wall=opts.wall, sponge=opts.sponge, wall_coupling=opts.wall_coupling)


def simulate(
    grid: EllipticGrid,
    motion: RigidMotion,
    nu: float,
    t_end: float,
    *,
    t0: float = 0.0,
    moment_point: complex = 0j,
    options: SolverOptions | None = None,
    initial: FlowState | None = None,
    callback: Callable[[FlowState], None] | None = None,
    step: Callable | None = None,
) -> FlowResult:
    r"""Simulate the 2D incompressible flow around a section in prescribed rigid motion.

    Parameters
    ----------
    grid : EllipticGrid
        Body-fitted grid (:func:`ellipse_grid`, :func:`circle_grid`).
    motion : RigidMotion
        Prescribed motion (:func:`translation`, :func:`hovering`, or your own).
    nu : float
        Kinematic viscosity, e.g. U c / Re.
    t_end : float
        End time.
    t0 : float
        Start time (flow at rest, impulsive start), unless ``initial`` is given.
    moment_point : complex
        Point (body coordinates) about which the moment is taken.
    options : SolverOptions or None
        Numerical options.
    initial : FlowState or None
        Continue from this state (e.g. ``result.final`` of an earlier run).
    callback : callable or None
        Called with every new :class:`FlowState` (progress, snapshots).
    step : callable or None
        A :func:`stepper` of the same grid, motion, ``nu`` and options, reused across calls;
        default: built here.

    Returns
    -------
    FlowResult
        Ends exactly at ``t_end``: the last one or two steps are shortened (equal, at least
        half a regular step each) to land on it, so that chained runs end on the times asked.

    Raises
    ------
    GridResolutionError
        Grid too coarse for the Reynolds number of the motion.
    CFDError
        Blow-up: non-finite fields or the CFL limit exceeded; carries the time.

    Notes
    -----
    In the wing frame, with ψ the stream function of the velocity relative to the air and
    ψ_r = ψ − ψ_f that relative to the frame,

    .. math::

        \partial_t\omega + \mathbf u_r\cdot\nabla\omega = \nu\nabla^2\omega, \quad
        \nabla^2\psi = -\omega, \quad \psi_r = C,\ \partial_n\psi_r = 0 \text{ on the wall},

    ψ → 0 far away; loads F = i∮p dz + ρν∮(ω − 2Ω) dz with ∂p/∂θ from the tangential
    momentum balance at the wall.

    Examples
    --------
    >>> import periodic_flight.cfd as cfd
    >>> g = cfd.circle_grid(n_mu=48, n_theta=64, far_field=10)
    >>> res = cfd.simulate(g, cfd.translation(speed=1.0), nu=1 / 20, t_end=0.2)
    >>> bool(res.force_inertial[-1].real > 0)
    True
    """
    opts = SolverOptions() if options is None else options
    speed = motion.max_speed(max(t_end, t0 + 1e-9), chord=grid.chord)
    check_resolution(grid, speed * grid.chord / nu, opts.min_boundary_layer_points)
    step = stepper(grid, motion, nu, opts) if step is None else step
    state = (
        initial_state(grid, motion, t0=t0, far_field=opts.far_field, wall=opts.wall)
        if initial is None
        else initial
    )
    ts, fs, ms, angles = [], [], [], []

    def record(s: FlowState) -> None:
        loads = surface_loads(grid, s.omega, s.frame, nu, moment_point=moment_point)
        if not (
            math.isfinite(loads.force.real + loads.force.imag) and math.isfinite(loads.moment)
        ):
            raise CFDError("non-finite force (blow-up); lower cfl or refine the grid", s.t)
        ts.append(s.t)
        fs.append(loads.force)
        ms.append(loads.moment)
        angles.append(s.frame.angle)

    record(state)
    while state.t < t_end - 1e-12:
        state = step(state, t_end)
        if callback is not None:
            callback(state)
        if state.steps % opts.record_every == 0 or state.t >= t_end - 1e-12:
            record(state)
    return FlowResult(
        t=np.array(ts),
        force=np.array(fs),
        moment=np.array(ms),
        angle=np.array(angles),
        grid=grid,
        nu=float(nu),
        moment_point=complex(moment_point),
        final=state,
        steps=state.steps,
    )
