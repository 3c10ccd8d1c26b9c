r"""Ring grids as vortex segments; the wake sheets: shedding, convection, core growth, truncation.

**Segments of a ring grid.** A grid of rings with corners V_{ij} (rows i = 0 … R, columns
j = 0 … C) and circulations G_{ij} (positive about the normal, corners run
V_ij → V_{i+1,j} → V_{i+1,j+1} → V_{i,j+1}) is the same vorticity as its unique segments with
the net circulation of the two rings that share each,

.. math::

    \text{row segment } V_{ij}\to V_{i,j+1}:\ G_{i-1,j} - G_{ij}, \qquad
    \text{column segment } V_{ij}\to V_{i+1,j}:\ G_{ij} - G_{i,j-1},

(G = 0 outside the grid): half the segments of separate rings, and no near-cancelling pairs.

**Wake sheets.** A sheet is the grid of its vertex rows (row 0 on the shedding edge) and ring
rows (row 0 the newest). In a step from t_k to t_{k+1} (Δt_k) every vertex of the free
(near) wake moves with the local flow u_k, by the second-order Adams–Bashforth rule for
unequal steps

.. math::

    \mathbf x \leftarrow \mathbf x + \Delta t_k\Bigl[\Bigl(1 + \frac{\Delta t_k}
        {2\Delta t_{k-1}}\Bigr)\mathbf u_k - \frac{\Delta t_k}{2\Delta t_{k-1}}
        \mathbf u_{k-1}\Bigr]

(explicit Euler, x ← x + Δt u, for a vertex's first move, or with ``scheme="euler"``), a new
vertex row is put on the edge at its position e_{k+1} at t_{k+1}, and the old edge row, which
the flow carried to e_k + Δt u_k, is placed a fraction f of the way there,

.. math::

    \mathbf x_1 = \mathbf e_{k+1} + f\,(\mathbf e_k + \Delta t_k\mathbf u_k - \mathbf e_{k+1}),

so that the vortex line between the newest ring row (tied to the edge ring) and the one before
it, which carries the vorticity shed in this step, lies at f of the step's relative travel
behind the edge: the lumped-vortex rule (a sheet element's vorticity at its quarter point,
f = ¼; Katz & Plotkin 2001, ch. 13, place the latest wake vortex 0.2–0.3 of the step's
travel behind the edge) that the plate's own rings follow, so that with a step's travel of
one panel chord the wake's vortex lines continue the plate's at the same spacing. With
f = 1 the shed vorticity sits a whole step's travel behind the edge, and the lift of a
started wing builds up too fast (``docs/vortex-lattice.rst``). A vertex row older than
``free`` rows leaves the free (near) wake: from then on the whole row translates rigidly
with the velocity it is given (the far wake, :mod:`._solver`: it keeps inducing its inflow on
the wing, it no longer deforms).

**Core growth.** Vertex row i remembers the time τ_i it left the edge; every segment on it has
the viscous core radius of a Lamb–Oseen vortex of that age,

.. math::

    r_c^2 = r_0^2 + 4\,a\,\nu\,(t - \tau_i),

(a = 1.25643 δ, Squire's eddy-viscosity factor δ = 1 for laminar vortices; Bhagwat &
Leishman 2002), and a column segment the mean r_c² of its two rows.

**Truncation.** Rows older than ``max_rows`` are dropped: a whole ring is a closed vortex loop,
so the wake left stays divergence-free and its circulation balanced.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Sheet", "grid_cores", "grid_segments", "segment_map"]

_SCHEMES = ("ab2", "euler")


@dataclass(frozen=True)
class Sheet:
    """Wake sheets of W wings behind one edge (arrays with a leading wing axis).

    Attributes
    ----------
    vertices : (W, K + 1, N + 1, 3) ndarray
        Vertex rows, row 0 on the edge (inertial axes, m).
    gamma : (W, K, N) ndarray
        Ring circulations (m²/s), row 0 the newest.
    birth : (K + 1,) ndarray
        Time (s) each vertex row left the edge.
    last_velocity : (W, F, N + 1, 3) ndarray or None
        Velocity with which the free vertex rows 1 … F made their last move (Adams–Bashforth;
        NaN for a row placed rather than moved, whose next move is Euler's).
    last_dt : float
        That move's time step (s).
    """

    vertices: np.ndarray
    gamma: np.ndarray
    birth: np.ndarray
    last_velocity: np.ndarray | None = None
    last_dt: float = 0.0

    @classmethod
    def empty(cls, edge: np.ndarray, t: float) -> Sheet:
        """A sheet with no rings yet, its edge row at ``edge`` (W, N + 1, 3) at time ``t``."""
        w, n1, _ = edge.shape
        return cls(vertices=edge[:, None].copy(), gamma=np.zeros((w, 0, n1 - 1)),
                   birth=np.array([float(t)]))

    @property
    def rows(self) -> int:
        """Ring rows K."""
        return self.gamma.shape[1]

    def free_rows(self, free: int | None) -> int:
        """Vertex rows that move with the flow (the rest translate rigidly)."""
        n = self.vertices.shape[1]
        return n if free is None else min(n, int(free) + 1)

    def moved(self, velocity: np.ndarray, dt: float, scheme: str = "ab2",
              far: np.ndarray | None = None) -> np.ndarray:
        """Vertices (W, K + 1, N + 1, 3) after ``dt``: free rows with ``velocity``.

        ``velocity`` (W, F, N + 1, 3) is the flow at the F free vertex rows; the rows after
        them translate rigidly, each with its velocity in ``far`` (W, K + 1 − F, 3).
        """
        if scheme not in _SCHEMES:
            raise ValueError(f"scheme={scheme!r}; use one of {_SCHEMES}")
        f = velocity.shape[1]
        step = dt * velocity
        prev = self.last_velocity
        if scheme == "ab2" and prev is not None and prev.shape[1] and self.last_dt > 0:
            r = 0.5 * dt / self.last_dt
            k = min(prev.shape[1] + 1, f)
            ab2 = dt * ((1.0 + r) * velocity[:, 1:k] - r * prev[:, :k - 1])
            step[:, 1:k] = np.where(np.isnan(ab2), step[:, 1:k], ab2)
        out = self.vertices.copy()
        out[:, :f] += step
        if f < out.shape[1]:
            out[:, f:] += dt * far[:, :, None, :]
        return out

    def shed(self, moved: np.ndarray, velocity: np.ndarray, dt: float, edge: np.ndarray,
             t: float, max_rows: int | None, fraction: float = 1.0) -> Sheet:
        """The sheet after a step: ``moved`` vertices, a new edge row at ``edge`` at ``t``.

        The moved old edge row is placed ``fraction`` of the way from the new edge to where
        the flow took it (module docstring; 1: where the flow took it). The new ring row 0
        gets circulation 0 (it is set by the solve); rows beyond ``max_rows`` (None: keep
        all) are dropped.
        """
        moved = moved.copy()
        moved[:, 0] = edge + fraction * (moved[:, 0] - edge)
        vertices = np.concatenate([edge[:, None], moved], axis=1)
        w, _, n = self.gamma.shape
        gamma = np.concatenate([np.zeros((w, 1, n)), self.gamma], axis=1)
        birth = np.concatenate([[float(t)], self.birth])
        last = velocity
        if fraction != 1.0 and last.shape[1]:
            last = last.copy()
            last[:, 0] = np.nan  # a placed row was not carried by the flow: Euler first
        if max_rows is not None and gamma.shape[1] > max_rows:
            vertices, gamma = vertices[:, :max_rows + 1], gamma[:, :max_rows]
            birth, last = birth[:max_rows + 1], last[:, :max_rows]
        return Sheet(vertices=vertices, gamma=gamma, birth=birth, last_velocity=last,
                     last_dt=float(dt))

    def with_gamma(self, gamma: np.ndarray) -> Sheet:
        """The sheet with ring circulations ``gamma`` (W, K, N)."""
        return Sheet(vertices=self.vertices, gamma=gamma, birth=self.birth,
                     last_velocity=self.last_velocity, last_dt=self.last_dt)

    def with_newest(self, gamma0: np.ndarray) -> Sheet:
        """The sheet with ring row 0 set to ``gamma0`` (W, N)."""
        g = self.gamma.copy()
        g[:, 0] = gamma0
        return self.with_gamma(g)

    def older(self) -> Sheet:
        """The sheet without its newest ring row (the rows known before a solve)."""
        return Sheet(vertices=self.vertices[:, 1:], gamma=self.gamma[:, 1:],
                     birth=self.birth[1:])

    def core2(self, t: float, r0: float, growth: float) -> np.ndarray:
        """r_c² (K + 1,) of the vertex rows at time ``t``: r₀² + ``growth`` · age."""
        return r0**2 + growth * np.maximum(t - self.birth, 0.0)


def _net(gamma: np.ndarray):
    """Net circulations of the row (W, R+1, C) and column (W, R, C+1) segments."""
    w, r, c = gamma.shape
    padded = np.zeros((w, r + 2, c + 2))
    padded[:, 1:-1, 1:-1] = gamma
    rows = padded[:, :-1, 1:-1] - padded[:, 1:, 1:-1]     # G[i-1, j] - G[i, j]
    cols = padded[:, 1:-1, 1:] - padded[:, 1:-1, :-1]     # G[i, j] - G[i, j-1]
    return rows, cols


def grid_segments(vertices: np.ndarray, gamma: np.ndarray):
    """Unique segments of W ring grids (module docstring).

    Parameters
    ----------
    vertices : (W, R + 1, C + 1, 3) ndarray
    gamma : (W, R, C) ndarray

    Returns
    -------
    a, b : (S, 3) ndarray
        Segment ends, S = W [(R + 1) C + R (C + 1)]: every grid's row segments, then every
        grid's column segments.
    strength : (S,) ndarray
        Net circulations.
    """
    rows, cols = _net(gamma)
    a = np.concatenate([vertices[:, :, :-1].reshape(-1, 3), vertices[:, :-1, :].reshape(-1, 3)])
    b = np.concatenate([vertices[:, :, 1:].reshape(-1, 3), vertices[:, 1:, :].reshape(-1, 3)])
    return a, b, np.concatenate([rows.reshape(-1), cols.reshape(-1)])


def grid_cores(row_core2: np.ndarray, wings: int, cols: int) -> np.ndarray:
    """Core radius (S,) of the segments of :func:`grid_segments` from r_c² of each vertex row.

    Row segments on vertex row i get r_c(i); column segments between rows i and i + 1 the root
    of the mean r_c² of the two.
    """
    r2 = np.asarray(row_core2, dtype=float)
    on_rows = np.broadcast_to(r2[None, :, None], (wings, r2.size, cols))
    on_cols = np.broadcast_to((0.5 * (r2[1:] + r2[:-1]))[None, :, None],
                              (wings, r2.size - 1, cols + 1))
    return np.sqrt(np.concatenate([on_rows.reshape(-1), on_cols.reshape(-1)]))


def segment_map(rows: int, cols: int) -> np.ndarray:
    """(S, R·C) matrix from ring circulations (row-major) to net segment circulations.

    The segments are in the order of :func:`grid_segments` for one grid of ``rows`` × ``cols``
    rings.
    """
    n = rows * cols
    r, c = _net(np.eye(n).reshape(n, rows, cols))  # one grid per unit ring
    return np.concatenate([r.reshape(n, -1), c.reshape(n, -1)], axis=1).T.copy()
