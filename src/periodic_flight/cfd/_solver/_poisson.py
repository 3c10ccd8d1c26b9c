r"""Stream function from vorticity: the Poisson equation on the elliptic grid.

.. math::

    \psi_{\mu\mu} + \psi_{\theta\theta} = -S\,\omega, \qquad
    \psi(\mu_0, \theta) = \psi_w(\theta) + C, \qquad \psi \to 0 \ (\mu \to \infty).

Second-order differences in μ and θ. A discrete Fourier transform in the periodic θ turns the
θ-difference into the multiplier -κ_k² = -(4/Δθ²) sin²(kΔθ/2), so each Fourier mode k solves an
independent tridiagonal system in μ:

* k ≥ 1: Dirichlet value at the wall; at the far field the ghost node continues the decaying
  discrete solution, ψ_{N+1} = r_k ψ_N with r_k the root of r² − (2 + κ_k²Δμ²) r + 1 = 0 below
  one (exact when no vorticity lies outside the grid);
* k = 0: the θ-mean carries the circulation Γ(μ) = −∮∂ψ/∂μ dθ. Kelvin's theorem (the total
  circulation of an unbounded fluid started from rest stays zero) gives the circulation
  around the outer boundary: minus that of the vorticity which has left the grid (tracked by
  the time stepping). With ψ₀ = 0 and this slope at the far field, marching inward yields ψ₀
  at the wall and with it the constant C that makes the wall a streamline of the relative
  flow.

The systems of all modes, negated, are symmetric positive definite; they are stacked into one
tridiagonal matrix factorised once as L D Lᵀ (LAPACK ``pttrf``); each solve is one ``pttrs``
call with the real and imaginary parts as two right-hand sides.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.linalg import lapack

from ._grid import EllipticGrid

__all__ = ["make_poisson", "modified_wavenumbers"]


def modified_wavenumbers(grid: EllipticGrid) -> np.ndarray:
    r"""Return κ_k² of the second-order θ-difference for the rfft modes, shape (n_theta//2+1,).

    Notes
    -----
    κ_k² = (4/Δθ²) sin²(k Δθ / 2), the eigenvalues of −δ²_θ/Δθ² on periodic data.
    """
    k = np.arange(grid.n_theta // 2 + 1)
    return (4.0 / grid.dtheta**2) * np.sin(0.5 * k * grid.dtheta) ** 2


def make_poisson(grid: EllipticGrid) -> Callable[[np.ndarray, np.ndarray], tuple]:
    r"""Prepare the Poisson solver of ``grid``.

    Parameters
    ----------
    grid : EllipticGrid

    Returns
    -------
    solve : callable
        ``solve(omega, psi_wall, far_slope=0) -> (psi, c)``: ``omega`` of shape
        (n_mu+1, n_theta) is the vorticity at all nodes (the wall row is not used),
        ``psi_wall`` of shape (n_theta,) the wall values up to the constant, ``far_slope`` the
        θ-mean of ∂ψ/∂μ at the far field, −Γ_∞/2π (Γ_∞ the circulation around the outer
        boundary: zero, or minus the circulation that has left the grid); returns ψ of
        shape (n_mu+1, n_theta) and the constant C
        such that ``psi[0] = psi_wall + c``.

    Notes
    -----
    Solves ψ_μμ + ψ_θθ = −S ω with ψ(μ₀, θ) = ψ_w(θ) + C, ψ decaying in the far field, and
    C fixed by the far-field circulation (see the module docstring). Second order in Δμ and
    Δθ.

    Examples
    --------
    >>> from periodic_flight.cfd import circle_grid
    >>> g = circle_grid(n_mu=32, n_theta=32)
    >>> solve = make_poisson(g)
    >>> psi, c = solve(np.zeros(g.shape), np.sin(g.theta))
    >>> bool(np.allclose(psi[0], np.sin(g.theta)))
    True
    """
    n, m = grid.n_mu, grid.n_theta // 2 + 1
    h2 = grid.dmu**2
    kap2 = modified_wavenumbers(grid)[1:]  # modes k >= 1
    diag_k = 2.0 + kap2 * h2  # of the negated (positive-definite) system
    r = 0.5 * (diag_k - np.sqrt(diag_k**2 - 4.0))  # decaying root
    # stacked unknowns: mode k (1..m-1) block of n rows, psi_1 .. psi_N; the system
    # -psi_{j-1} + (2 + kap2 h2) psi_j - psi_{j+1} = -h2 (S omega)_hat_j is symmetric positive
    # definite (diagonally dominant): L D L^T without pivoting
    d = np.repeat(diag_k, n).reshape(m - 1, n)
    d[:, -1] -= r
    e = -np.ones((m - 1, n))
    e[:, -1] = 0.0  # no coupling between consecutive blocks
    d_f, e_f, info = lapack.dpttrf(d.ravel(), e.ravel()[:-1])
    if info != 0:  # pragma: no cover - the matrix is diagonally dominant
        raise RuntimeError("Poisson factorisation failed")
    source = grid.S * h2  # f = -rfft(S omega) h2 is the right-hand side of the k-systems
    n_theta, dmu = grid.n_theta, grid.dmu

    def solve(
        omega: np.ndarray, psi_wall: np.ndarray, far_slope: float = 0.0
    ) -> tuple[np.ndarray, float]:
        f = np.fft.rfft(source * omega, axis=1)  # -f of the module equations, (n+1, m)
        wall_hat = np.fft.rfft(psi_wall)
        psi_hat = np.empty((n + 1, m), dtype=complex)
        # k = 0: march inward from psi = 0 and the slope at the far field;
        # g_j = psi_j - psi_{j+1}, ghost psi_{N+1} = psi_{N-1} + 2 dmu slope
        f0 = -f[:, 0].real
        g = np.empty(n)
        g[-1] = 0.5 * f0[n] - dmu * far_slope * n_theta
        g[:-1] = g[-1] + np.cumsum(f0[n - 1 : 0 : -1])[::-1]
        psi0 = np.zeros(n + 1)
        psi0[:n] = np.cumsum(g[::-1])[::-1]
        psi_hat[:, 0] = psi0
        # k >= 1: one tridiagonal system in mu per mode; real and imaginary parts as the two
        # columns of a Fortran-ordered right-hand side (N, 2)
        b = np.empty((2, m - 1, n))
        fk = f[1:, 1:]
        b[0] = fk.real.T
        b[1] = fk.imag.T
        b[0, :, 0] += wall_hat[1:].real
        b[1, :, 0] += wall_hat[1:].imag
        x, info = lapack.dpttrs(d_f, e_f, b.reshape(2, -1).T, overwrite_b=1)
        x = x.T.reshape(2, m - 1, n)
        psi_hat.real[1:, 1:] = x[0].T
        psi_hat.imag[1:, 1:] = x[1].T
        psi_hat[0, 1:] = wall_hat[1:]
        psi = np.fft.irfft(psi_hat, n=n_theta, axis=1)
        c = (psi0[0] - wall_hat[0].real) / n_theta
        return psi, c

    return solve
