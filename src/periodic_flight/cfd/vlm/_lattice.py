r"""The vortex-ring lattice of a thin flat wing, in wing axes (Katz & Plotkin 2001, § 12.3).

Wing axes: x along the span from the root (x = 0) to the tip (x = R), z along the chord from
the leading to the trailing edge, y = z × x the normal; the plate lies in y = 0. The span is
cut at the stations s_j = R (1 − cos πj/N)/2, j = 0 … N (cosine spacing: fine at root and tip),
each strip's chord into M panels between the leading edge z_le(s) and the trailing edge
z_te(s) at the chord fractions ξ_i = ½(1 − cos πi/M) (``chord_spacing="cosine"``, the
default: fine at both edges, where the flat plate's loading is singular and where the
vorticity just shed acts on the plate) or ξ_i = i/M (``"uniform"``). Panel corners

.. math::

    \mathbf p_{ij} = \bigl(s_j,\ 0,\ z_{le}(s_j) + \xi_i\,[z_{te}(s_j) - z_{le}(s_j)]\bigr),

and the vortex ring of panel (i, j) is moved a quarter of a panel chord aft, corners
q_ij = p_ij + ¼ (p_{i+1,j} − p_ij) for i < M, so that its leading side is the panel's
quarter-chord line; the flow tangency is imposed at the panel's three-quarter-chord point
(the lumped-vortex rule that gives a 2D flat plate the exact lift slope 2π with any M and
either spacing). The last row's trailing side q_Mj = p_Mj lies on the trailing edge, where
the wake leaves the plate (:mod:`._sheets`): the last ring covers the last ¾ of its panel,
and a wing started or accelerated from rest sheds its first vorticity at the edge itself,
which gives the lattice the exact apparent mass of a 2D plate with any M (a shed row a
quarter panel behind the edge, as in Katz & Plotkin's lattice, adds +18 % on 4 uniform
chordwise panels, +11 % on 4 cosine-spaced ones, first order in 1/M:
``docs/vortex-lattice.rst``). A ring's circulation Γ is positive by the right-hand rule about
+y; its corners run q_ij → q_{i+1,j} → q_{i+1,j+1} → q_{i,j+1}.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["Lattice", "elliptic_lattice", "planform_lattice", "rectangular_lattice"]


@dataclass(frozen=True, eq=False)
class Lattice:
    """Panels and vortex rings of one flat wing in wing axes (m); see the module docstring.

    Attributes
    ----------
    panels : (M + 1, N + 1, 3) ndarray
        Panel corners p_ij.
    rings : (M + 1, N + 1, 3) ndarray
        Ring corners q_ij (the last row on the trailing edge).
    """

    panels: np.ndarray
    rings: np.ndarray

    def __post_init__(self):
        p = np.array(self.panels, dtype=float)
        q = np.array(self.rings, dtype=float)
        if p.ndim != 3 or p.shape[2] != 3 or p.shape != q.shape:
            raise ValueError(f"panels {p.shape} and rings {q.shape} must both be (M+1, N+1, 3)")
        if p.shape[0] < 2 or p.shape[1] < 2:
            raise ValueError(f"a lattice needs at least 1 x 1 panels, got {p.shape[0] - 1} x "
                             f"{p.shape[1] - 1}")
        if not (np.isfinite(p).all() and np.isfinite(q).all()):
            raise ValueError("lattice corners must be finite")
        for a in (p, q):
            a.setflags(write=False)
        object.__setattr__(self, "panels", p)
        object.__setattr__(self, "rings", q)

    @property
    def shape(self) -> tuple[int, int]:
        """(M, N): chordwise × spanwise panels."""
        return self.panels.shape[0] - 1, self.panels.shape[1] - 1

    @property
    def collocation(self) -> np.ndarray:
        """(M, N, 3) three-quarter-chord points of the panels, where the flow is tangent.

        The midpoint of the panel's ¾-chord line (the ring centre of every ring but the last
        row's, whose trailing side is on the trailing edge).
        """
        p = self.panels
        line = p[:-1] + 0.75 * (p[1:] - p[:-1])
        return 0.5 * (line[:, :-1] + line[:, 1:])

    @property
    def load_points(self) -> np.ndarray:
        """(M, N, 3) midpoints of the rings' leading sides (the panels' quarter-chord points)."""
        q = self.rings
        return 0.5 * (q[:-1, :-1] + q[:-1, 1:])

    @property
    def areas(self) -> np.ndarray:
        """(M, N) panel areas (half the cross product of the diagonals)."""
        p = self.panels
        d1 = p[1:, 1:] - p[:-1, :-1]
        d2 = p[:-1, 1:] - p[1:, :-1]
        return 0.5 * np.linalg.norm(np.cross(d1, d2), axis=2)

    @property
    def widths(self) -> np.ndarray:
        """(N,) spanwise widths of the strips Δb_j (m)."""
        return np.diff(self.panels[0, :, 0])

    @property
    def area(self) -> float:
        """Plate area (m²)."""
        return float(self.areas.sum())

    def __repr__(self) -> str:
        m, n = self.shape
        span = self.panels[0, -1, 0] - self.panels[0, 0, 0]
        return f"Lattice({m} x {n} panels, span {span:.4g} m, area {self.area:.4g} m^2)"


def _stations(span: float, n_span: int, spacing: str) -> np.ndarray:
    j = np.arange(n_span + 1)
    if spacing == "cosine":
        return 0.5 * span * (1.0 - np.cos(np.pi * j / n_span))
    if spacing == "uniform":
        return span * j / n_span
    raise ValueError(f"spacing={spacing!r}; use 'cosine' or 'uniform'")


def _check_counts(n_chord, n_span) -> None:
    for name, n in (("n_chord", n_chord), ("n_span", n_span)):
        if int(n) != n or n < 2:
            raise ValueError(f"{name}={n!r}: a vortex lattice needs at least 2 panels in each "
                             "direction (a whole number)")


def _chord_fractions(n_chord: int, spacing: str) -> np.ndarray:
    i = np.arange(n_chord + 1)
    if spacing == "uniform":
        return i / n_chord
    if spacing == "cosine":
        return 0.5 * (1.0 - np.cos(np.pi * i / n_chord))
    raise ValueError(f"chord_spacing={spacing!r}; use 'uniform' or 'cosine'")


def planform_lattice(span: float, leading_edge: Callable, trailing_edge: Callable, *,
                     n_chord: int, n_span: int, spacing: str = "cosine",
                     chord_spacing: str = "cosine") -> Lattice:
    """Lattice of a flat wing whose edges are z_le(s), z_te(s) for 0 ≤ s ≤ span.

    Parameters
    ----------
    span : float
        Length of the wing along x (m), root to tip.
    leading_edge, trailing_edge : callable
        ``f(s) -> z`` (vectorised, m) of the edges, z_te ≥ z_le (zero chord allowed at the
        ends: the end panels are then triangles).
    n_chord, n_span : int
        Panels M along the chord and N along the span, each ≥ 2.
    spacing : {"cosine", "uniform"}
        Spanwise stations.
    chord_spacing : {"cosine", "uniform"}
        Chordwise division of each strip: the fractions ½(1 − cos πi/M), fine at both
        edges (the default), or equal panels (module docstring).

    Returns
    -------
    Lattice
    """
    _check_counts(n_chord, n_span)
    if not span > 0:
        raise ValueError(f"span={span!r} must be positive (m)")
    s = _stations(span, int(n_span), spacing)
    le, te = np.asarray(leading_edge(s), dtype=float), np.asarray(trailing_edge(s), dtype=float)
    if np.any(te < le - 1e-15 * span) or not (np.isfinite(le).all() and np.isfinite(te).all()):
        raise ValueError("the trailing edge must lie behind the leading edge (z_te >= z_le)")
    frac = _chord_fractions(int(n_chord), chord_spacing)
    z = le[None, :] + frac[:, None] * (te - le)[None, :]
    panels = np.stack([np.broadcast_to(s, z.shape), np.zeros_like(z), z], axis=2)
    rings = panels.copy()
    rings[:-1] += 0.25 * (panels[1:] - panels[:-1])
    return Lattice(panels=panels, rings=rings)


def rectangular_lattice(span: float, chord: float, *, n_chord: int, n_span: int,
                        pitch_axis: float = 0.0, spacing: str = "cosine",
                        chord_spacing: str = "cosine") -> Lattice:
    """Lattice of a rectangular plate, the x axis ``pitch_axis`` chords behind the LE."""
    return planform_lattice(span, lambda s: -pitch_axis * chord + 0.0 * s,
                            lambda s: (1.0 - pitch_axis) * chord + 0.0 * s,
                            n_chord=n_chord, n_span=n_span, spacing=spacing,
                            chord_spacing=chord_spacing)


def elliptic_lattice(semi_span: float, root_chord: float, *, n_chord: int, n_span: int,
                     pitch_axis: float = 0.25, chord_spacing: str = "cosine") -> Lattice:
    """Half of a flat elliptic wing, root at x = 0, chord c(s) = c₀ √(1 − (s/b)²).

    The ``pitch_axis`` line (a fraction of the local chord behind the leading edge, ¼: an
    unswept quarter-chord line) lies on the x axis. Aspect ratio of the whole wing
    AR = (2b)² / (π b c₀ / 2) = 8 b / (π c₀).
    """
    def chord(s):
        return root_chord * np.sqrt(np.clip(1.0 - (s / semi_span) ** 2, 0.0, None))

    return planform_lattice(semi_span, lambda s: -pitch_axis * chord(s),
                            lambda s: (1.0 - pitch_axis) * chord(s), n_chord=n_chord,
                            n_span=n_span, chord_spacing=chord_spacing)
