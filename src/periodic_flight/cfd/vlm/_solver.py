r"""The unsteady vortex-lattice step: convect, shed, solve the flow tangency, take the loads.

For flat wings of vortex rings Γ (:mod:`._lattice`) moving through still air, with wake sheets
shed from the trailing edge and, with leading-edge separation, from the leading edge
(:mod:`._sheets`), one step from t_k to t_{k+1} (Katz & Plotkin 2001, § 13.8):

1. every vertex of the free near wake (``free_wake_rows``) moves with the flow
   (Adams–Bashforth 2), u induced by the wings, the wakes and their mirror images at t_k
   (:mod:`._biot_savart`; every segment seen from a wake vertex has a core: r₀ for the
   wings' rings, the viscous r_c(age) for the wake's); the older rows (the far wake) descend
   rigidly with the actuator disk's inflow of the wings' mean force (:func:`inflow`,
   :func:`far_wake_velocity`);
2. where a vertex's path crosses its own wing's plate (the wing meeting its own wake), it
   passes through (``penetration="none"``, the default), or the rings at that vertex lose
   their circulation (``"remove"``), or it is put back on its side (``"push"``);
3. the wings move to t_{k+1}; each shedding edge gets a new vertex row, so that a new ring
   row spans the edge and the old edge row, which is placed ``shed_fraction`` f = ¼ of the
   way from the new edge to where the flow took it (:mod:`._sheets`: the shed vorticity at
   the quarter point of the step's travel, the lumped-vortex rule of the plate's own rings);
4. the circulations solve the flow tangency at the panels' three-quarter-chord points x_c
   (:mod:`._lattice`; the last ring row closes on the trailing edge) with normals n,

   .. math::

      \sum_r A_{cr}\Gamma_r = \bigl(\dot{\mathbf x}_c - \mathbf u_{wake}(\mathbf x_c)\bigr)
      \cdot\mathbf n_c,

   where the new rows are tied to the edge rings (Γ_TE,0 = Γ of the last chordwise ring,
   Γ_LE,0 = Γ of the first: the unsteady Kutta condition at each shedding edge, taken
   implicitly at t_{k+1}), u_wake is that of the older, known rows (cored with r_c(age),
   from ``tangency_core`` instead of r₀ if given), and a wing's own rings seen from its own
   collocation points are singular (the classical lattice);
5. the loads follow from the unsteady Bernoulli equation (:mod:`._loads`).

Mirror symmetry (``symmetric=True``): the flow of a wing pair mirrored in the plane y = 0 is
u(x) = u_R(x) + M u_R(M x), M = diag(1, −1, 1), so only the right wing and its wakes are kept
and every velocity adds the mirrored field.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._solver._errors import CFDError
from ._biot_savart import induced_velocity, velocity_matrix
from ._frames import MIRROR, Frames
from ._lattice import Lattice
from ._lesp import lesp_solve, strip_geometry, strip_speed, suction_totals
from ._loads import panel_loads, rate_of_change, wing_totals
from ._sheets import Sheet, grid_cores, grid_segments, segment_map
from ._wake import far_wake_velocity, inflow, mean_force, penetration

__all__ = ["LAMB_OSEEN", "VLMError", "VLMProblem", "VLMState", "initial_state", "make_step"]

#: a of r_c² = r₀² + 4aνt for a laminar (Lamb–Oseen) vortex, r_c the radius of peak swirl.
LAMB_OSEEN = 1.25643


class VLMError(CFDError):
    """A vortex-lattice run failed (non-finite or exploding flow); ``time`` and ``reason``."""


@dataclass(frozen=True, eq=False)
class VLMProblem:
    """Everything fixed during a run: the lattice, the physics options, the air.

    Parameters
    ----------
    lattice : Lattice
        The wing, in wing axes (every wing has the same one).
    core : float
        r₀ (m): core radius of a wake segment when it is shed, and of the wings' rings seen from
        anywhere but their own ring centres.
    density : float
        Air density ρ (kg/m³).
    kinematic_viscosity : float
        ν (m²/s) of the viscous core growth r_c² = r₀² + 4aνt; 0 keeps every core at r₀.
    core_growth : float
        a (Lamb–Oseen: 1.25643, :data:`LAMB_OSEEN`).
    leading_edge : bool
        Shed a wake from the leading edge too (leading-edge separation).
    critical_lesp : float or None
        With ``leading_edge``: A₀*, the critical leading-edge suction parameter of the LESP
        criterion (:mod:`._lesp`; 0.11, :data:`FLAT_PLATE_LESP`, for a flat plate): a strip
        sheds from its leading edge only while the attached flow would exceed it, and the
        suction it keeps is added to the loads. None: the full Kutta condition at the leading
        edge at every instant (Γ_LE,0 = Γ of the first ring, no suction).
    symmetric : bool
        Add the mirror image in y = 0 of every wing and wake.
    max_wake_rows : int or None
        Ring rows kept in each wake sheet (None: all).
    free_wake_rows : int or None
        Ring rows of each sheet that move with the flow (the near wake); older rows (the far
        wake) descend rigidly with the momentum-theory inflow (module docstring). None: the
        whole wake is free.
    disk_area : float or None
        A (m²), the area the wings sweep (the actuator disk of the far wake's inflow);
        required with ``free_wake_rows``.
    averaging_time : float
        T_a (s), the time over which the wings' force is averaged for the inflow (a wingbeat).
    convection : {"ab2", "euler"}
        Time stepping of the wake vertices.
    penetration : {"remove", "push", "none"}
        What happens to wake vertices whose path crosses their own wing's plate: the rings
        at them lose their circulation, the vertex is put back on its side, or nothing.
    shed_fraction : float
        f: the newest wake vertex row is placed this fraction of the step's relative travel
        behind its edge (:mod:`._sheets`; ¼, the lumped-vortex rule).
    tangency_core : float or None
        r₀ (m) of the wake segments seen from the wings' collocation points (the flow
        tangency), growing with age as every wake core; None: ``core`` (the default: a
        smaller one makes the hovering wing's passages through its own wake spikes,
        ``docs/vortex-lattice.rst``).
    blowup : float
        Raise :class:`VLMError` when a wake vertex moves faster than this many times the
        fastest point of the wings seen so far.
    diagnostics : bool
        Record the condition number of the solve and the closest wake vertex in each state.
    """

    lattice: Lattice
    core: float
    density: float = 1.225
    kinematic_viscosity: float = 0.0
    core_growth: float = LAMB_OSEEN
    leading_edge: bool = False
    critical_lesp: float | None = None
    symmetric: bool = True
    max_wake_rows: int | None = None
    free_wake_rows: int | None = None
    disk_area: float | None = None
    averaging_time: float = 1.0
    convection: str = "ab2"
    penetration: str = "none"
    shed_fraction: float = 0.25
    tangency_core: float | None = None
    blowup: float = 50.0
    diagnostics: bool = False
    _maps: dict = field(init=False, repr=False, compare=False)
    _strips: tuple | None = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self):
        if not isinstance(self.lattice, Lattice):
            raise TypeError(f"lattice must be a Lattice, got {type(self.lattice).__name__}")
        if not (np.isfinite(self.core) and self.core > 0):
            raise ValueError(f"core={self.core!r}: the vortex core radius must be positive (m)")
        if not self.density > 0:
            raise ValueError(f"density={self.density!r} must be positive (kg/m^3)")
        if not (np.isfinite(self.kinematic_viscosity) and self.kinematic_viscosity >= 0):
            raise ValueError(f"kinematic_viscosity={self.kinematic_viscosity!r} must be >= 0")
        if not (np.isfinite(self.core_growth) and self.core_growth >= 0):
            raise ValueError(f"core_growth={self.core_growth!r} must be >= 0")
        if self.max_wake_rows is not None and int(self.max_wake_rows) < 1:
            raise ValueError(f"max_wake_rows={self.max_wake_rows!r}: keep at least 1 row")
        if self.penetration not in ("remove", "push", "none"):
            raise ValueError(f"penetration={self.penetration!r}; use 'remove', 'push' or "
                             "'none'")
        if self.free_wake_rows is not None:
            if int(self.free_wake_rows) < 1:
                raise ValueError(f"free_wake_rows={self.free_wake_rows!r}: at least 1, or "
                                 "None")
            if self.disk_area is None or not self.disk_area > 0:
                raise ValueError(f"disk_area={self.disk_area!r}: a far wake "
                                 "(free_wake_rows) needs the swept area A > 0 (m^2)")
        if not self.averaging_time > 0:
            raise ValueError(f"averaging_time={self.averaging_time!r} must be > 0 (s)")
        if self.tangency_core is not None and not (np.isfinite(self.tangency_core)
                                                   and self.tangency_core > 0):
            raise ValueError(f"tangency_core={self.tangency_core!r}: a positive core radius "
                             "(m), or None")
        if not (np.isfinite(self.shed_fraction) and 0.0 < self.shed_fraction <= 1.0):
            raise ValueError(f"shed_fraction={self.shed_fraction!r}: a fraction of the step's "
                             "travel in (0, 1] (0.25: the lumped-vortex rule)")
        if self.critical_lesp is not None:
            if not self.leading_edge:
                raise ValueError(f"critical_lesp={self.critical_lesp!r} needs "
                                 "leading_edge=True (the LESP criterion sheds from the "
                                 "leading edge)")
            if not (np.isfinite(self.critical_lesp) and self.critical_lesp >= 0):
                raise ValueError(f"critical_lesp={self.critical_lesp!r}: a critical leading-"
                                 "edge suction parameter >= 0 (0.11 for a flat plate)")
            object.__setattr__(self, "_strips", strip_geometry(self.lattice))
        if self.convection not in ("ab2", "euler"):
            raise ValueError(f"convection={self.convection!r}; use 'ab2' or 'euler'")
        object.__setattr__(self, "_maps", {})

    @property
    def edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Span stations s_j and the leading- and trailing-edge z at them (wing axes, m)."""
        p = self.lattice.panels
        return p[0, :, 0], p[0, :, 2], p[-1, :, 2]

    @property
    def tangency_r0(self) -> float:
        """r₀ (m) of the wake seen from the wings' collocation points."""
        return self.core if self.tangency_core is None else float(self.tangency_core)

    @property
    def growth(self) -> float:
        """4aν (m²/s): the growth rate of r_c²."""
        return 4.0 * self.core_growth * self.kinematic_viscosity

    def extended_map(self, le: bool, te: bool, free_le: bool = False) -> np.ndarray:
        """(S, M·N) segments of [LE tied row | wing | TE tied row] per unit wing circulation.

        With ``free_le`` the newest leading-edge row is an unknown of its own: (S, (M+1)·N),
        the unknowns [LE row | wing].
        """
        key = (le, te, free_le)
        if key not in self._maps:
            m, n = self.lattice.shape
            if free_le:
                rows = np.arange(1, m + 1)
                ext = np.concatenate([[0], rows] + [rows[-1:]] * te)
            else:
                rows = np.arange(m)
                ext = np.concatenate([rows[:1]] * le + [rows] + [rows[-1:]] * te)
            e = np.zeros((ext.size * n, (m + free_le) * n))
            e[np.arange(ext.size * n), (ext[:, None] * n + np.arange(n)[None, :]).ravel()] = 1.0
            self._maps[key] = segment_map(ext.size, n) @ e
        return self._maps[key]


@dataclass(frozen=True)
class VLMState:
    """The flow after a step: wing circulations, wake sheets, loads (immutable by convention).

    Attributes
    ----------
    t : float
        Time (s).
    steps : int
        Steps taken.
    frames : Frames
        Placement of the wings at ``t``.
    gamma : (W, M, N) ndarray
        Ring circulations (m²/s).
    gamma_rate : (W, M, N) ndarray
        dΓ/dt of each ring (second-order backward differences after the first step).
    previous : tuple or None
        ``(t, gamma)`` of the step before (for dΓ/dt).
    te, le : Sheet or None
        Trailing- and leading-edge wakes (``le`` None without leading-edge separation).
    force, moment : (W, 3) ndarray
        Load of each wing (N) and its moment about the reference origin (N m), reference axes.
    panel_force : (W, M, N) ndarray
        Normal force of each panel (N), along the wing normal.
    speed : float
        Fastest wing point seen so far (m/s), the scale of the blow-up test.
    start : float
        Time the run started (s).
    force_history : tuple
        ``(times, forces)``: the force on all wings (mirror included, inertial axes, N) at
        the steps of the last ``averaging_time`` (for :func:`mean_force`).
    info : dict
        ``pushed`` (wake vertices that crossed the plate in this step), with ``diagnostics``
        also ``condition`` (2-norm condition number of the solve), ``closest`` (m, closest
        wake vertex to a ring centre of its wing, rows shed two or more steps ago) and
        ``wake_speed`` (m/s, fastest wake vertex).
    geometry : dict
        The wings' rings, ring centres, normals and point velocities at ``t``.
    """

    t: float
    steps: int
    frames: Frames
    gamma: np.ndarray
    gamma_rate: np.ndarray
    previous: tuple | None
    te: Sheet
    le: Sheet | None
    force: np.ndarray
    moment: np.ndarray
    panel_force: np.ndarray
    speed: float
    info: dict = field(repr=False)
    geometry: dict = field(repr=False)
    start: float = 0.0
    force_history: tuple = field(default=None, repr=False)

    @property
    def wake_rows(self) -> int:
        """Ring rows in the trailing-edge wake."""
        return self.te.rows


# -- geometry and velocities ----------------------------------------------------------------------
def _geometry(problem: VLMProblem, frames: Frames) -> dict:
    lat = problem.lattice
    rings = frames.points(lat.rings)                        # (W, M+1, N+1, 3)
    colloc = frames.points(lat.collocation)                 # (W, M, N, 3)
    w, m, n, _ = colloc.shape
    return {"rings": rings, "colloc": colloc.reshape(w, m * n, 3), "normal": frames.axis(1),
            "kinematic": frames.point_velocity(colloc).reshape(w, m * n, 3), "frames": frames}


def _velocity(problem: VLMProblem, points: np.ndarray, a, b, g, core) -> np.ndarray:
    """Velocity induced at ``points`` (P, 3) by segments and, if symmetric, their images."""
    if not problem.symmetric:
        return induced_velocity(points, a, b, g, core)
    p = points.shape[0]
    u = induced_velocity(np.concatenate([points, points @ MIRROR]), a, b, g, core)
    return u[:p] + u[p:] @ MIRROR


def _all_segments(problem: VLMProblem, geom: dict, gamma, te: Sheet, le: Sheet | None, t):
    """Segments (a, b, Γ, r_c) of [LE wake reversed | wing | TE wake] of every wing, cored."""
    r02 = problem.core**2
    m = gamma.shape[1]
    verts, gams, core2 = [geom["rings"][:, 1:-1]], [gamma], [np.full(m - 1, r02)]
    if le is not None:
        verts.insert(0, le.vertices[:, ::-1])
        gams.insert(0, le.gamma[:, ::-1])
        core2.insert(0, le.core2(t, problem.core, problem.growth)[::-1])
    else:
        verts.insert(0, geom["rings"][:, :1])
        core2.insert(0, np.array([r02]))
    verts.append(te.vertices)
    gams.append(te.gamma)
    core2.append(te.core2(t, problem.core, problem.growth))
    v = np.concatenate(verts, axis=1)
    a, b, g = grid_segments(v, np.concatenate(gams, axis=1))
    return a, b, g, grid_cores(np.concatenate(core2), v.shape[0], v.shape[2] - 1)


def _known_wake(problem: VLMProblem, te: Sheet, le: Sheet | None, t):
    """Segments of the wake rows older than the tied ones (every sheet, its own grid)."""
    parts = []
    for sheet, order in ((te, 1), (le, -1)):
        if sheet is None or sheet.rows < 2:
            continue
        # the leading-edge sheet's rows run towards its edge, as in the wing's grid, so
        # that its rings turn the same way as in :func:`_all_segments`
        old = sheet.older()
        a, b, g = grid_segments(old.vertices[:, ::order], old.gamma[:, ::order])
        c = grid_cores(old.core2(t, problem.tangency_r0, problem.growth)[::order],
                       old.vertices.shape[0], old.gamma.shape[2])
        parts.append((a, b, g, c))
    if not parts:
        return None
    return tuple(np.concatenate([p[i] for p in parts]) for i in range(4))


def _system(problem: VLMProblem, geom: dict, te: Sheet, le: Sheet | None, t,
            free_le: bool = False) -> np.ndarray:
    """V (W·M·N, 3, W·M·N): velocity at the collocation points per unit wing circulation.

    The tied wake rows are included; a wing's own rings are singular at its own ring centres,
    the other wings' (the mirror image, whose root meets this wing's at the hinge) have the
    core r₀, the tied rows the tangency core of their age. With ``free_le`` the newest
    leading-edge row has unknowns of its own: V is (W·M·N, 3, W·(M+1)·N).
    """
    rings = geom["rings"]
    w = rings.shape[0]
    m, n = problem.lattice.shape
    mn = m * n
    tie_le = bool(le is not None and le.rows)
    tie_te = bool(te.rows)
    emap = problem.extended_map(tie_le and not free_le, tie_te, free_le)
    cols = emap.shape[1]
    own2, far2 = [np.zeros(m + 1)], [np.full(m + 1, problem.core**2)]
    if tie_le:
        c = le.core2(t, problem.tangency_r0, problem.growth)[1:2]
        own2.insert(0, c)
        far2.insert(0, c)
    if tie_te:
        c = te.core2(t, problem.tangency_r0, problem.growth)[1:2]
        own2.append(c)
        far2.append(c)
    own = grid_cores(np.concatenate(own2), 1, n)
    far = grid_cores(np.concatenate(far2), 1, n)
    targets = geom["colloc"]
    out = np.zeros((w * mn, 3, w * cols))
    for k in range(w):
        verts = [rings[k]]
        if tie_le:
            verts.insert(0, le.vertices[k, 1:2])
        if tie_te:
            verts.append(te.vertices[k, 1:2])
        v = np.concatenate(verts, axis=0)[None]
        a, b, _ = grid_segments(v, np.zeros((1, v.shape[1] - 1, v.shape[2] - 1)))
        for j in range(w):
            vm = velocity_matrix(targets[j], a, b, own if j == k else far)
            if problem.symmetric:
                vm += velocity_matrix(targets[j] @ MIRROR, a, b, far) @ MIRROR
            out[j * mn:(j + 1) * mn, :, k * cols:(k + 1) * cols] = np.einsum(
                "psi,sr->pir", vm, emap)
    return out


def _solve(problem: VLMProblem, geom: dict, te: Sheet, le: Sheet | None, t: float):
    w, mn, _ = geom["colloc"].shape
    m, n = problem.lattice.shape
    targets = geom["colloc"].reshape(-1, 3)
    known = _known_wake(problem, te, le, t)
    u_known = (np.zeros_like(targets) if known is None
               else _velocity(problem, targets, *known))
    normal = np.repeat(geom["normal"], mn, axis=0)                    # (W·MN, 3)
    rhs = np.einsum("pi,pi->p", geom["kinematic"].reshape(-1, 3) - u_known, normal)
    lesp = problem.critical_lesp is not None and le is not None and le.rows > 0
    vel = _system(problem, geom, te, le, t, free_le=lesp)
    a = np.einsum("pi,pir->pr", normal, vel)
    shedding = None
    try:
        if lesp:
            chords, _, kappa, le_mid = problem._strips
            bound = problem.critical_lesp * kappa * chords * strip_speed(geom["frames"],
                                                                         le_mid)
            x, shedding = lesp_solve(a, rhs, (w, m, n), bound)
        else:
            x = np.linalg.solve(a, rhs)
    except np.linalg.LinAlgError as exc:
        raise VLMError(f"singular influence matrix ({exc}): a wake row lies on the wing's "
                       "ring centres; use a larger core or a smaller time step", t) from exc
    u = np.einsum("pir,r->pi", vel, x) + u_known
    if lesp:
        x = x.reshape(w, m + 1, n)
        gamma, le = x[:, 1:], le.with_newest(x[:, 0])
    else:
        gamma = x.reshape(w, m, n)
    if te.rows:
        te = te.with_newest(gamma[:, -1])
    if le is not None and le.rows and not lesp:
        le = le.with_newest(gamma[:, 0])
    cond = float(np.linalg.cond(a)) if problem.diagnostics and not lesp else None
    return gamma, te, le, u.reshape(w, m, n, 3), cond, shedding


def _finish(problem, frames, t, steps, geom, gamma, u, previous, older, te, le, speed, info,
            start=None, history=None):
    rate = rate_of_change(gamma, t, previous, older)
    w, m, n = gamma.shape
    le0 = le.gamma[:, 0] if (le is not None and le.rows) else np.zeros((w, n))
    relative = u - geom["kinematic"].reshape(w, m, n, 3)
    panel = panel_loads(problem.lattice, problem.density, frames, gamma, rate, relative, le0)
    force, moment = wing_totals(problem.lattice, frames, panel)
    if problem.critical_lesp is not None:
        chords, widths, kappa, le_mid = problem._strips
        f_s, m_s = suction_totals(frames, problem.density, chords, widths, kappa, le_mid,
                                  gamma[:, 0] - le0)
        force, moment = force + f_s, moment + m_s
        info = dict(info, edge_strength=(gamma[:, 0] - le0) / (kappa * chords))
    if not (np.isfinite(gamma).all() and np.isfinite(force).all()):
        raise VLMError("non-finite circulation or loads: the flow blew up; use a larger core "
                       "or a smaller time step", t)
    speed = max(speed, float(np.linalg.norm(geom["kinematic"], axis=-1).max()))
    total = frames.reference_rotation @ force.sum(axis=0)
    if problem.symmetric:
        total = total + MIRROR @ total
    if start is None:
        start, history = float(t), (np.array([float(t)]), total[None])
    else:
        times = np.append(history[0], float(t))
        forces = np.vstack([history[1], total])
        keep = max(0, int(np.searchsorted(times, t - problem.averaging_time, "right")) - 1)
        history = (times[keep:], forces[keep:])
    return VLMState(t=float(t), steps=steps, frames=frames, gamma=gamma, gamma_rate=rate,
                    previous=previous, te=te, le=le, force=force, moment=moment,
                    panel_force=panel, speed=speed, info=info, geometry=geom, start=start,
                    force_history=history)


# -- the public pair: initial state and step ------------------------------------------------------
def initial_state(problem: VLMProblem, frames: Frames, t: float = 0.0) -> VLMState:
    """The flow at ``t``: the wing placed by ``frames``, no wake, Γ from the flow tangency.

    Parameters
    ----------
    problem : VLMProblem
    frames : Frames
        Placement and velocity of the wings at ``t`` (an impulsive start if they move).
    t : float
        Start time (s).

    Returns
    -------
    VLMState
        Loads without the dΓ/dt term (no history yet).
    """
    _check_frames(frames, t)
    geom = _geometry(problem, frames)
    te = Sheet.empty(geom["rings"][:, -1], t)
    le = Sheet.empty(geom["rings"][:, 0], t) if problem.leading_edge else None
    gamma, te, le, u, cond, shed = _solve(problem, geom, te, le, t)
    info = {"pushed": 0, "shedding": shed}
    if problem.diagnostics:
        info.update(condition=cond, closest=np.inf, wake_speed=0.0)
    return _finish(problem, frames, t, 0, geom, gamma, u, None, None, te, le, 0.0, info)


def _check_frames(frames: Frames, t: float) -> None:
    for name in ("origin", "rotation", "velocity", "omega"):
        if not np.isfinite(getattr(frames, name)).all():
            raise ValueError(f"wing {name} at t = {t:.6g} s is not finite (NaN or inf in the "
                             "kinematics)")


def _closest(geom: dict, sheets) -> float:
    c = geom["colloc"]
    best = np.inf
    for s in sheets:
        v = s.vertices[:, 2:]
        if v.size:
            d = v.reshape(v.shape[0], -1, 1, 3) - c[:, None, :, :]
            best = min(best, float(np.sqrt(np.einsum("wpqi,wpqi->wpq", d, d).min())))
    return best


def make_step(problem: VLMProblem):
    """The step function of ``problem``: ``step(state, frames, t) -> state``.

    Parameters
    ----------
    problem : VLMProblem

    Returns
    -------
    callable
        ``step(state: VLMState, frames: Frames, t: float) -> VLMState`` advances the flow from
        ``state.t`` to ``t`` with the wings arriving at ``frames`` (module docstring); the
        caller may choose each placement from the loads so far (coupled simulation).

    Raises
    ------
    VLMError
        Non-finite flow, or a wake vertex faster than ``problem.blowup`` times the fastest
        wing point (with the time and the fix: a larger core or a smaller time step).
    """
    def step(state: VLMState, frames: Frames, t: float) -> VLMState:
        dt = float(t) - state.t
        if not dt > 0:
            raise ValueError(f"step to t = {t!r} from {state.t!r}: time must increase")
        _check_frames(frames, t)
        geom1 = _geometry(problem, frames)
        speed = max(state.speed, float(np.linalg.norm(geom1["kinematic"], axis=-1).max()))
        segments = _all_segments(problem, state.geometry, state.gamma, state.te, state.le,
                                 state.t)
        sheets = [state.te] + ([state.le] if state.le is not None else [])
        free = [s.free_rows(problem.free_wake_rows) for s in sheets]
        points = np.concatenate([s.vertices[:, :f].reshape(-1, 3) for s, f in zip(sheets, free)])
        vel = _velocity(problem, points, *segments)
        fastest = float(np.sqrt(np.einsum("pi,pi->p", vel, vel).max()))
        if not np.isfinite(fastest) or fastest > problem.blowup * speed:
            raise VLMError(f"wake velocity {fastest:.3g} m/s is more than {problem.blowup:g} "
                           f"times the wings' fastest point ({speed:.3g} m/s): the wake "
                           f"blew up; use a larger vortex core (now {problem.core:.3g} m) or "
                           f"a smaller time step (now {dt:.3g} s)", state.t)
        sizes = [s.vertices[:, :f, :, 0].size for s, f in zip(sheets, free)]
        vel = np.split(vel, np.cumsum(sizes)[:-1])
        pushed = 0
        new = []
        v_i = inflow(problem, mean_force(problem, state)) if problem.free_wake_rows else None
        centre = state.frames.origin
        if problem.symmetric:
            centre = centre @ np.diag([1.0, 0.0, 1.0])  # the pair's disk: on the mirror plane
        for s, v, f, edge in zip(sheets, vel, free, (-1, 0)):
            w, _, n1, _ = s.vertices.shape
            v = v.reshape(w, f, n1, 3)
            far = None
            if f < s.vertices.shape[1]:
                far = far_wake_velocity(problem, v_i, s.vertices[:, f:].mean(axis=2),
                                        centre[:, None, :])
            moved = s.moved(v, dt, problem.convection, far)
            if problem.penetration != "none":
                moved, gamma, count = penetration(problem, state.frames, frames, s, moved)
                s = s.with_gamma(gamma)
                pushed += count
            new.append(s.shed(moved, v, dt, geom1["rings"][:, edge], t, problem.max_wake_rows,
                              problem.shed_fraction))
        te, le = new[0], (new[1] if state.le is not None else None)
        gamma, te, le, u, cond, shed = _solve(problem, geom1, te, le, t)
        info = {"pushed": pushed, "shedding": shed}
        if problem.diagnostics:
            info.update(condition=cond, closest=_closest(geom1, new), wake_speed=fastest)
        return _finish(problem, frames, t, state.steps + 1, geom1, gamma, u,
                       (state.t, state.gamma), state.previous, te, le, speed, info,
                       state.start, state.force_history)

    return step
