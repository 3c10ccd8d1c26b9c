r"""Implicit no-slip coupling: the wall vorticity of the new time level by an influence matrix.

With the wall vorticity lagged (taken from ψ of the previous step), the step is limited to
Δt ≲ Δn²/ν, Δn the smallest wall-normal spacing: at Re ~ 10³ and a boundary-layer grid that
is several times the convective (CFL) limit. This module removes that limit.

The Crank–Nicolson μ-sweep of the ADI step (``_stepping``) solves, on each θ-line j,

.. math::

    -b_{i,j}\,\Delta\omega_{i-1,j} + (1 + 2b_{i,j})\,\Delta\omega_{i,j}
    - b_{i,j}\,\Delta\omega_{i+1,j} = y_{i,j}, \qquad
    b_{i,j} = \frac{\nu\,\Delta t}{2\,S_{i,j}\,\Delta\mu^2},

with the wall increment Δω₀ = δ as boundary value. The solution is affine in δ,
Δω = Δω⁽⁰⁾ + G δ, where column j of G (nonzero on line j only) solves the line system with
right-hand side b_{1,j} e₁. The stream function is linear in ω and the wall formula (Thom or
Woods) is affine in (ψ_{r,1} − C, ω₁), so the new wall vorticity is

.. math::

    \omega_0^{n+1} = \omega_0^{*} + K\,\delta, \qquad K = W\,P\,G ,

with ω₀* the wall formula evaluated on the provisional field (δ = 0), P the Poisson solve
(zero wall data and far-field slope) and W the linear part of the wall formula
(``_boundary.wall_vorticity`` at Ω = 0). Requiring
ω₀^{n+1} = ω₀ⁿ + δ gives the n_θ × n_θ system

.. math::

    (I - K)\,\delta = \omega_0^{*} - \omega_0^{n} ,

whose LU factors are computed once per step size (n_θ Poisson solves). A step then costs one
extra Poisson solve: provisional field → δ → ω_int += Gδ → final ψ, at which the wall formula
returns ω₀ⁿ + δ to round-off. The coupled wall–interior update is the Crank–Nicolson step of
the Stokes problem with no-slip imposed at the new time level (the influence-matrix method of
Quartapelle, *Numerical Solution of the Incompressible Navier–Stokes Equations*, 1993).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import lu_factor, lu_solve

from ._boundary import WallVorticity, wall_vorticity
from ._grid import EllipticGrid
from ._tridiagonal import solve_lines

__all__ = ["WallInfluence"]


class WallInfluence:
    """G and the LU factors of I − K for one step size (module docstring).

    Parameters
    ----------
    grid : EllipticGrid
    poisson : callable
        ``make_poisson(grid)``.
    f_mu : tuple
        Factors of the μ-lines of the ADI step (``factor_lines``), shape (n_θ, n_μ − 1).
    b_wall : (n_θ,) ndarray
        b_{1,j} = ν Δt / (2 S_{1,j} Δμ²), the coupling of node 1 to the wall.
    wall : WallVorticity
    """

    def __init__(self, grid: EllipticGrid, poisson, f_mu, b_wall, wall: WallVorticity):
        n_th = grid.n_theta
        rhs = np.zeros((n_th, grid.n_mu - 1))
        rhs[:, 0] = b_wall
        self.G = np.ascontiguousarray(solve_lines(f_mu, rhs).T)  # (n_mu - 1, n_theta)
        field = np.zeros(grid.shape)
        zeros = np.zeros(n_th)
        K = np.empty((n_th, n_th))
        for j in range(n_th):
            field[1:-1, j] = self.G[:, j]
            psi, c = poisson(field, zeros, 0.0)
            K[:, j] = wall_vorticity(grid, psi[1] - c, field[1], 0.0, wall)  # linear at Ω = 0
            field[1:-1, j] = 0.0
        self.K = K
        self._lu = lu_factor(np.eye(n_th) - K)

    def increment(self, residual: np.ndarray) -> np.ndarray:
        """Solve (I − K) δ = ω₀* − ω₀ⁿ for the wall increment δ, shape (n_θ,)."""
        return lu_solve(self._lu, residual)
