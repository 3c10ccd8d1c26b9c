r"""Force and moment on the section from wall pressure and shear.

At a no-slip wall the fluid moves with the wall, so the momentum equation
Du/Dt = −∇p/ρ − ν∇×(ω ẑ) taken along the wall tangent e_θ gives the pressure gradient

.. math::

    \frac{\partial p}{\partial\theta} = \rho\left[\nu\,\frac{\partial\omega}{\partial\mu}
    - \mathbf a_w\cdot\frac{\partial z}{\partial\theta}\right]_{\mu=\mu_0},

with a_w the *inertial* acceleration of the wall point (relative to the air). Because a_w is
inertial and ω is the absolute vorticity, p is the inertial-frame pressure: no fictitious
(centrifugal, Coriolis, Euler) force appears in the force integral. The traction of the
viscous stress is μ(ω − 2Ω) e_θ (the rigid rotation carries vorticity 2Ω but no stress).
With complex z and n ds = −i dz,

.. math::

    F = i\oint p\,dz + \rho\nu\oint(\omega - 2\Omega)\,dz + \rho A\,\dot U_a, \qquad
    M = \oint \operatorname{Im}\bigl[\overline{(z - z_m)}\, dF\bigr],

the last force term being the buoyancy of an accelerating air stream (A the section area). The
θ-integrals are trapezoidal (spectral for periodic data); p is integrated spectrally from its
gradient after removing the gradient's mean (the discretisation residual of ∮∂p/∂θ dθ = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._grid import EllipticGrid
from ._motion import FrameState

__all__ = ["SurfaceLoads", "surface_loads", "wall_pressure"]


@dataclass(frozen=True)
class SurfaceLoads:
    """Force and moment per unit span on the section (body axes).

    Attributes
    ----------
    force : complex
        Total force Fx + i Fy, body axes.
    pressure_force : complex
        Pressure part.
    viscous_force : complex
        Shear part.
    moment : float
        Moment about the chosen point, counter-clockwise positive.
    """

    force: complex
    pressure_force: complex
    viscous_force: complex
    moment: float


def wall_pressure(
    grid: EllipticGrid, omega: np.ndarray, frame: FrameState, nu: float, density: float = 1.0
) -> np.ndarray:
    """Return the wall pressure (zero mean), shape (n_theta,).

    Parameters
    ----------
    grid : EllipticGrid
    omega : ndarray, shape (n_mu + 1, n_theta)
        Vorticity with its wall row set.
    frame : FrameState
        Wing-frame kinematics at the same time.
    nu, density : float
        Kinematic viscosity and fluid density.

    Notes
    -----
    ∂p/∂θ = ρ[ν ∂ω/∂μ − a_w · ∂z/∂θ] at μ₀ (module docstring), ∂ω/∂μ at the wall by the
    one-sided second-order difference (−3ω₀ + 4ω₁ − ω₂)/(2Δμ).
    """
    # one-sided through the wall value; measured on the Re 40 cylinder it converges
    # monotonically (C_Dp 0.979, 0.990, 0.994, 0.997 on 64² … 192² grids), whereas the
    # quadratic through the first three interior nodes does not
    dw = (-3.0 * omega[0] + 4.0 * omega[1] - omega[2]) / (2.0 * grid.dmu)
    acc = frame.wall_acceleration(grid.wall_z)
    dp = density * (nu * dw - (np.conj(acc) * grid.wall_dz).real)
    dp_hat = np.fft.rfft(dp)
    k = np.arange(dp_hat.size)
    p_hat = np.zeros_like(dp_hat)
    p_hat[1:] = dp_hat[1:] / (1j * k[1:])
    if grid.n_theta % 2 == 0:
        p_hat[-1] = 0.0  # Nyquist mode has no derivative
    return np.fft.irfft(p_hat, n=grid.n_theta)


def surface_loads(
    grid: EllipticGrid,
    omega: np.ndarray,
    frame: FrameState,
    nu: float,
    *,
    moment_point: complex = 0j,
    density: float = 1.0,
) -> SurfaceLoads:
    r"""Integrate wall pressure and shear into force and moment.

    Parameters
    ----------
    grid : EllipticGrid
    omega : ndarray, shape (n_mu + 1, n_theta)
        Vorticity with its wall row set.
    frame : FrameState
        Wing-frame kinematics at the same time.
    nu : float
        Kinematic viscosity.
    moment_point : complex
        Point (body coordinates) about which the moment is taken.
    density : float
        Fluid density ρ.

    Returns
    -------
    SurfaceLoads

    Notes
    -----
    F = i∮p dz + ρν∮(ω − 2Ω) dz + ρA dU_a/dt and M = ∮Im[conj(z − z_m) dF], see the module
    docstring.
    """
    p = wall_pressure(grid, omega, frame, nu, density)
    dz = grid.wall_dz * grid.dtheta
    dfp = 1j * p * dz
    dfv = density * nu * (omega[0] - 2.0 * frame.omega) * dz
    arm = np.conj(grid.wall_z - moment_point)
    fa = density * grid.area * frame.air_acceleration
    fp, fv = complex(dfp.sum()), complex(dfv.sum())
    moment = float((arm * (dfp + dfv)).imag.sum() + (np.conj(-moment_point) * fa).imag)
    return SurfaceLoads(force=fp + fv + fa, pressure_force=fp, viscous_force=fv, moment=moment)
