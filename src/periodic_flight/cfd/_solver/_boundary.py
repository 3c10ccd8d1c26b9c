r"""Boundary values of the vorticity: no-slip wall and far field, applied in one place.

Wall (μ = μ₀). With the relative stream function ψ_r = ψ − ψ_f, no-slip means ψ_r = C and
∂ψ_r/∂μ = 0 on the wall, so ∂²ψ_r/∂θ² = 0 there and ω = −∇²ψ_r + 2Ω gives Thom's formula

.. math::

    \omega_0 = -\frac{2\,(\psi_{r,1} - C)}{S_0\,\Delta\mu^2} + 2\Omega ,

(from ψ_{r,1} = ψ_{r,0} + ½ Δμ² ∂²_μψ_r + O(Δμ³); first order), or Woods' formula, which
keeps the cubic term with ∂²_μψ_r ≈ −S(ω − 2Ω) at node 1 (second order),

.. math::

    \omega_0 - 2\Omega = -\frac{3\,(\psi_{r,1} - C)}{S_0\,\Delta\mu^2}
    - \frac{S_1}{2 S_0}\,(\omega_1 - 2\Omega) .

Far field (μ = μ_max): the vorticity of the
incoming (relative) flow is zero; where the relative flow leaves the grid the vorticity is
extrapolated with zero normal gradient, so that the wake passes out.
"""

from __future__ import annotations

from enum import Enum

import numpy as np

from ._grid import EllipticGrid

__all__ = ["FarField", "WallVorticity", "apply_boundary", "wall_vorticity"]


class WallVorticity(Enum):
    """Formula for the no-slip wall vorticity."""

    #: Thom (1933): first order, the most robust.
    THOM = "thom"
    #: Woods (1954): second order.
    WOODS = "woods"


class FarField(Enum):
    """Vorticity condition at the outer boundary."""

    #: ω = 0 everywhere on the outer boundary.
    ZERO = "zero"
    #: ω = 0 where the relative flow enters, ∂ω/∂μ = 0 where it leaves.
    CONVECTIVE = "convective"


def wall_vorticity(grid: EllipticGrid, psi1: np.ndarray, omega1: np.ndarray,
                   rotation: float, wall: WallVorticity = WallVorticity.THOM) -> np.ndarray:
    """Thom's or Woods' wall vorticity (module docstring) from the first row off the wall.

    Parameters
    ----------
    grid : EllipticGrid
    psi1 : (n_theta,) ndarray
        ψ_{r,1} − C, the relative stream function one node off the wall minus its wall value.
    omega1 : (n_theta,) ndarray
        ω₁ (used by Woods' formula only).
    rotation : float
        Ω of the wing frame. With Ω = 0 the formula is linear in (psi1, omega1), the form the
        influence matrix of ``_wall_coupling`` uses.
    wall : WallVorticity

    Returns
    -------
    (n_theta,) ndarray
        ω₀.
    """
    s0 = grid.S[0]
    if wall is WallVorticity.THOM:
        return -2.0 * psi1 / (s0 * grid.dmu**2) + 2.0 * rotation
    return (-3.0 * psi1 / (s0 * grid.dmu**2) - 0.5 * (grid.S[1] / s0) * (omega1 - 2.0 * rotation)
            + 2.0 * rotation)


def apply_boundary(
    grid: EllipticGrid,
    omega: np.ndarray,
    psi_rel: np.ndarray,
    c: float,
    rotation: float,
    far_field: FarField = FarField.CONVECTIVE,
    wall: WallVorticity = WallVorticity.THOM,
) -> np.ndarray:
    """Set the wall and far-field rows of ``omega`` in place and return it.

    Parameters
    ----------
    grid : EllipticGrid
    omega : ndarray, shape (n_mu + 1, n_theta)
        Vorticity; interior rows are used, rows 0 and n_mu overwritten.
    psi_rel : ndarray, shape (n_mu + 1, n_theta)
        Relative stream function ψ − ψ_f.
    c : float
        Wall value of ψ_r (the constant from the Poisson solve).
    rotation : float
        Angular velocity Ω of the wing frame.
    far_field : FarField
        Outer condition.
    wall : WallVorticity
        Wall formula.

    Returns
    -------
    omega : ndarray
        The same array.

    Notes
    -----
    Wall: Thom's formula (module docstring). Outer boundary: the sign of the contravariant
    velocity U^μ = ∂ψ_r/∂θ / S, estimated one node inside, decides inflow (ω = 0) or outflow
    (ω_N = ω_{N−1}).
    """
    omega[0] = wall_vorticity(grid, psi_rel[1] - c, omega[1], rotation, wall)
    if far_field is FarField.ZERO:
        omega[-1] = 0.0
    else:
        row = psi_rel[-2]
        u_mu = np.empty_like(row)  # sign of dψ_r/dθ (central difference) is that of U^μ
        np.subtract(row[2:], row[:-2], out=u_mu[1:-1])
        u_mu[0] = row[1] - row[-1]
        u_mu[-1] = row[0] - row[-2]
        omega[-1] = np.where(u_mu > 0.0, omega[-2], 0.0)
    return omega
