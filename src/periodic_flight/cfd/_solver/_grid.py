r"""Body-fitted elliptic (or polar) grid around a wing section.

The physical plane z = x + iy is the conformal image of a rectangle in ξ = μ + iθ,

.. math::

    z = a \cosh(\mu + i\theta) \quad \text{(ellipse)}, \qquad
    z = R\, e^{\mu + i\theta} \quad \text{(circle)},

so the wall is the line μ = μ₀ (an ellipse of semi-axes a cosh μ₀, a sinh μ₀, thickness ratio
tanh μ₀; or the circle of radius R at μ₀ = 0), θ is periodic, and a uniform step in μ is an
exponential stretching of the physical grid: the far field at 20–50 chords costs a few dozen
points. The scale factor S = |dz/dξ|² turns the Laplacian into

.. math::

    \nabla^2 = \frac{1}{S}\left(\partial_\mu^2 + \partial_\theta^2\right), \qquad
    S = a^2(\sinh^2\mu + \sin^2\theta) \;\text{or}\; R^2 e^{2\mu}.

Nodes: ``mu[j] = mu0 + j*dmu`` for j = 0 … n_mu (j = 0 the wall, j = n_mu the far field) and
``theta[i] = 2π i / n_theta``; field arrays have shape ``(n_mu + 1, n_theta)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["EllipticGrid", "ellipse_grid", "circle_grid"]


@dataclass(frozen=True)
class EllipticGrid:
    """Frozen description of a body-fitted elliptic or polar grid.

    Parameters
    ----------
    kind : {'ellipse', 'circle'}
        Mapping: ``z = a cosh(ξ)`` or ``z = a exp(ξ)``.
    a : float
        Focal half-distance of the ellipse, or the radius of the circle.
    mu0 : float
        Wall coordinate (0 for the circle).
    mu_max : float
        Far-field coordinate.
    n_mu : int
        Number of intervals in μ (nodes ``n_mu + 1``).
    n_theta : int
        Number of nodes in θ (even).

    Notes
    -----
    Use :func:`ellipse_grid` or :func:`circle_grid` to build one from a chord, a thickness
    ratio and a far-field distance. Derived arrays (coordinates, scale factor) are computed
    once and cached.
    """

    kind: str
    a: float
    mu0: float
    mu_max: float
    n_mu: int
    n_theta: int

    def __post_init__(self):
        if self.kind not in ("ellipse", "circle"):
            raise ValueError(f"kind must be 'ellipse' or 'circle', not {self.kind!r}")
        if self.n_theta < 8 or self.n_theta % 2:
            raise ValueError(f"n_theta must be even and >= 8, got {self.n_theta}")
        if self.n_mu < 8:
            raise ValueError(f"n_mu must be >= 8, got {self.n_mu}")
        if not self.mu_max > self.mu0:
            raise ValueError("mu_max must exceed mu0")

    # -- one-dimensional coordinates ----------------------------------------------------------
    @property
    def dmu(self) -> float:
        """Step in μ."""
        return (self.mu_max - self.mu0) / self.n_mu

    @property
    def dtheta(self) -> float:
        """Step in θ."""
        return 2.0 * math.pi / self.n_theta

    @property
    def shape(self) -> tuple[int, int]:
        """Shape ``(n_mu + 1, n_theta)`` of the field arrays."""
        return (self.n_mu + 1, self.n_theta)

    @cached_property
    def mu(self) -> np.ndarray:
        """μ at the nodes, shape (n_mu + 1,)."""
        return self.mu0 + self.dmu * np.arange(self.n_mu + 1)

    @cached_property
    def theta(self) -> np.ndarray:
        """θ at the nodes, shape (n_theta,)."""
        return self.dtheta * np.arange(self.n_theta)

    # -- mapping ------------------------------------------------------------------------------
    def map(self, xi):
        """Return z(ξ) for complex ξ = μ + iθ."""
        return self.a * (np.cosh(xi) if self.kind == "ellipse" else np.exp(xi))

    def dmap(self, xi):
        """Return dz/dξ."""
        return self.a * (np.sinh(xi) if self.kind == "ellipse" else np.exp(xi))

    @cached_property
    def xi(self) -> np.ndarray:
        """Complex ξ at the nodes, shape (n_mu + 1, n_theta)."""
        return self.mu[:, None] + 1j * self.theta[None, :]

    @cached_property
    def z(self) -> np.ndarray:
        """Physical position x + iy of the nodes, shape (n_mu + 1, n_theta)."""
        return self.map(self.xi)

    @cached_property
    def S(self) -> np.ndarray:
        """Scale factor S = |dz/dξ|², shape (n_mu + 1, n_theta)."""
        return np.abs(self.dmap(self.xi)) ** 2

    @cached_property
    def wall_z(self) -> np.ndarray:
        """Wall points, shape (n_theta,)."""
        return self.z[0]

    @cached_property
    def wall_dz(self) -> np.ndarray:
        """dz/dθ along the wall (tangent, counter-clockwise), shape (n_theta,)."""
        return 1j * self.dmap(self.xi[0])

    # -- geometry of the section --------------------------------------------------------------
    @property
    def chord(self) -> float:
        """Length of the major axis (chord; the diameter of a circle)."""
        if self.kind == "circle":
            return 2.0 * self.a
        return 2.0 * self.a * math.cosh(self.mu0)

    @property
    def thickness_ratio(self) -> float:
        """Minor over major axis, tanh μ₀ (1 for the circle)."""
        return 1.0 if self.kind == "circle" else math.tanh(self.mu0)

    @property
    def area(self) -> float:
        """Area of the section."""
        if self.kind == "circle":
            return math.pi * self.a**2
        return math.pi * self.a**2 * math.cosh(self.mu0) * math.sinh(self.mu0)

    @property
    def far_field(self) -> float:
        """Radius of the outer boundary in chords (its smallest distance from the centre)."""
        if self.kind == "circle":
            return self.a * math.exp(self.mu_max) / self.chord
        return self.a * math.sinh(self.mu_max) / self.chord

    @cached_property
    def wall_normal_spacing(self) -> np.ndarray:
        """Physical distance between the wall and the first node off it, shape (n_theta,)."""
        return np.abs(self.z[1] - self.z[0])

    def __repr__(self) -> str:
        return (
            f"EllipticGrid({self.kind}, chord={self.chord:.4g}, "
            f"thickness={self.thickness_ratio:.3g}, {self.n_mu + 1}x{self.n_theta} nodes, "
            f"far field {self.far_field:.3g} chords)"
        )


def ellipse_grid(
    *,
    chord: float = 1.0,
    thickness: float = 0.1,
    n_mu: int = 96,
    n_theta: int = 128,
    far_field: float = 25.0,
) -> EllipticGrid:
    """Build the elliptic grid around a thin ellipse.

    Parameters
    ----------
    chord : float
        Major axis of the ellipse.
    thickness : float
        Thickness ratio (minor over major axis), ``0 < thickness < 1``.
    n_mu, n_theta : int
        Intervals in μ (wall to far field) and nodes around the section.
    far_field : float
        Distance of the outer boundary from the centre, in chords.

    Returns
    -------
    EllipticGrid

    Notes
    -----
    With tanh μ₀ = thickness and a = chord / (2 cosh μ₀), the wall is the ellipse μ = μ₀ of
    x + iy = a cosh(μ + iθ); μ_max solves a sinh μ_max = far_field · chord.

    Examples
    --------
    >>> g = ellipse_grid(thickness=0.1, n_mu=64, n_theta=128)
    >>> round(g.thickness_ratio, 6), g.shape
    (0.1, (65, 128))
    """
    if not 0.0 < thickness < 1.0:
        raise ValueError(f"thickness must lie in (0, 1), got {thickness}")
    mu0 = math.atanh(thickness)
    a = chord / (2.0 * math.cosh(mu0))
    mu_max = math.asinh(far_field * chord / a)
    return EllipticGrid("ellipse", a, mu0, mu_max, int(n_mu), int(n_theta))


def circle_grid(
    *, diameter: float = 1.0, n_mu: int = 192, n_theta: int = 256, far_field: float = 40.0
) -> EllipticGrid:
    """Build the polar (log-radial) grid around a circular cylinder.

    Parameters
    ----------
    diameter : float
        Cylinder diameter.
    n_mu, n_theta : int
        Intervals in μ (radially) and nodes around the cylinder.
    far_field : float
        Radius of the outer boundary in diameters.

    Returns
    -------
    EllipticGrid

    Notes
    -----
    z = R e^{μ + iθ}, R = diameter / 2, μ from 0 to ln(2 · far_field): the limit of the
    elliptic grid for μ₀ → ∞.
    """
    a = diameter / 2.0
    return EllipticGrid("circle", a, 0.0, math.log(2.0 * far_field), int(n_mu), int(n_theta))
