r"""Time stepping of the vorticity equation in the wing frame.

The absolute vorticity ω (a scalar, the same in every frame) obeys, at fixed body coordinates,

.. math::

    \frac{\partial\omega}{\partial t} + \mathbf u_r\cdot\nabla\omega = \nu\nabla^2\omega ,
    \qquad S\,\mathbf u_r\cdot\nabla\omega = U^\mu S\,\omega_\mu + U^\theta S\,\omega_\theta ,
    \quad U^\mu = \frac{\partial_\theta\psi_r}{S},\; U^\theta = -\frac{\partial_\mu\psi_r}{S},

with u_r the velocity relative to the moving frame and ψ_r = ψ − ψ_f its stream function. The
Laplacian is ν(∂²_μ + ∂²_θ)/S.

Discretisation: convection by third-order upwind-biased differences (fourth-order central plus
a fourth-difference dissipation |U| δ⁴/12, second-order central next to the boundaries),
advanced by second-order Adams–Bashforth with variable step; diffusion by Crank–Nicolson in
approximately factored (ADI, delta) form

.. math::

    \Bigl(1 - \tfrac{\nu\Delta t}{2S}\delta_\theta^2\Bigr)
    \Bigl(1 - \tfrac{\nu\Delta t}{2S}\delta_\mu^2\Bigr)\,\Delta\omega
    = \Delta t\,\Bigl[\tfrac{\nu}{S}(\delta_\mu^2 + \delta_\theta^2)\,\omega^n
    + \tfrac{2 + r}{2} N^n - \tfrac{r}{2} N^{n-1} - \sigma\omega^n\Bigr],
    \quad r = \Delta t_n / \Delta t_{n-1},

with σ the far-field sponge (see ``make_step``). No-slip is imposed at the new time level:
the wall vorticity ω₀ⁿ⁺¹ enters the μ-sweep as its boundary value and is found, together
with the interior, from Thom's (or Woods') formula on ψⁿ⁺¹ by an n_θ × n_θ influence matrix
(``_wall_coupling``; one extra Poisson solve per step). The step is then limited by the CFL
number only: min(Δt_max, CFL / max(|U^μ|/Δμ + |U^θ|/Δθ)), rounded down to the levels
Δt_max · 2^{−k/4} so that the factorisations are reused as the motion changes. The option
``wall_coupling="lagged"`` takes ω₀ from ψ of the step just taken instead, which is stable only
for Δt ≲ Δn²/ν (Δn the smallest wall-normal spacing; the ``viscous`` limit, 0.5 by default);
at the dronefly's Re 782 it takes 2.4 times as many steps per wingbeat (28,779 against 12,060).

Implementation: ``make_step`` evaluates convection, diffusion and sponge in one fused pass
(:func:`_explicit_terms`) that shares the differences of ω between the upwind stencil and the
Laplacian, takes the θ-neighbours from one θ-padded copy of ω instead of ``np.roll``, and keeps
ψ_r of the state it produced so that the frame stream function is evaluated once a step. The
reference functions :func:`contravariant_velocity`, :func:`convection` and :func:`laplacian`
spell the same terms out one by one; the tests check the fused pass against them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._boundary import FarField, WallVorticity, apply_boundary
from ._errors import CFDError
from ._grid import EllipticGrid
from ._motion import FrameState, RigidMotion
from ._poisson import make_poisson
from ._tridiagonal import factor_cyclic, factor_lines, solve_cyclic, solve_lines
from ._wall_coupling import WallInfluence

__all__ = ["FlowState", "initial_state", "make_step"]


@dataclass(frozen=True)
class FlowState:
    """Flow at one instant.

    Attributes
    ----------
    t : float
        Time.
    omega : ndarray, shape (n_mu + 1, n_theta)
        Vorticity (wall and far-field rows included).
    psi : ndarray, shape (n_mu + 1, n_theta)
        Stream function of the velocity relative to the air (body axes).
    c : float
        Wall value of the relative stream function.
    frame : FrameState
        Kinematics of the wing frame at ``t``.
    convection : ndarray or None
        Convective term of the previous step (Adams–Bashforth history).
    dt : float
        Size of the step that led here (0 for an initial state).
    cfl : float
        CFL number of that step, evaluated with the velocity at ``t``.
    steps : int
        Steps taken.
    circulation_out : float
        Circulation carried out of the grid through the outer boundary so far.
    """

    t: float
    omega: np.ndarray
    psi: np.ndarray
    c: float
    frame: FrameState
    convection: np.ndarray | None = None
    dt: float = 0.0
    cfl: float = 0.0
    steps: int = 0
    circulation_out: float = 0.0

    def __repr__(self) -> str:
        return (
            f"FlowState(t={self.t:.6g}, steps={self.steps}, dt={self.dt:.3g}, cfl={self.cfl:.3g})"
        )


def _solve_flow(
    grid, poisson, omega, frame, far_field, wall, circulation_out=0.0, frame_stream=None
):
    psi_f = frame.stream_function(grid.z) if frame_stream is None else frame_stream(frame)
    psi, c = poisson(omega, psi_f[0], circulation_out / (2.0 * math.pi))
    psi_rel = psi - psi_f
    apply_boundary(grid, omega, psi_rel, c, frame.omega, far_field, wall)
    return psi, psi_rel, c


def initial_state(
    grid: EllipticGrid,
    motion: RigidMotion,
    *,
    t0: float = 0.0,
    far_field: FarField = FarField.CONVECTIVE,
    wall: WallVorticity = WallVorticity.THOM,
) -> FlowState:
    """Return the flow started impulsively from rest at ``t0``.

    Parameters
    ----------
    grid : EllipticGrid
    motion : RigidMotion
    t0 : float
        Start time.
    far_field : FarField
        Outer vorticity condition.
    wall : WallVorticity
        No-slip wall-vorticity formula.

    Returns
    -------
    FlowState
        Zero vorticity off the wall: the potential flow of the section, bounded by the vortex
        sheet (Thom's wall vorticity) that enforces no-slip.
    """
    frame = motion.state(t0)
    omega = np.zeros(grid.shape)
    psi, _, c = _solve_flow(grid, make_poisson(grid), omega, frame, far_field, wall)
    return FlowState(t=float(t0), omega=omega, psi=psi, c=c, frame=frame)


def _padded(a: np.ndarray) -> np.ndarray:
    return np.concatenate([a[:, -2:], a, a[:, :2]], axis=1)


def contravariant_velocity(grid: EllipticGrid, psi_rel: np.ndarray) -> tuple:
    """Return (U^μ, U^θ) = (∂_θψ_r, −∂_μψ_r)/S at the interior nodes, shape (n_mu−1, n_theta)."""
    inv_s = 1.0 / grid.S[1:-1]
    p = psi_rel[1:-1]
    u_mu = (np.roll(p, -1, axis=1) - np.roll(p, 1, axis=1)) * (0.5 / grid.dtheta) * inv_s
    u_th = -(psi_rel[2:] - psi_rel[:-2]) * (0.5 / grid.dmu) * inv_s
    return u_mu, u_th


def convection(grid: EllipticGrid, omega: np.ndarray, u_mu: np.ndarray, u_th: np.ndarray):
    """Return −(U^μ ω_μ + U^θ ω_θ) at the interior nodes (third-order upwind-biased)."""
    n = grid.n_mu
    wp = _padded(omega[1:-1])
    c4 = (-wp[:, 4:] + 8.0 * wp[:, 3:-1] - 8.0 * wp[:, 1:-3] + wp[:, :-4]) / 12.0
    d4 = (
        wp[:, 4:] - 4.0 * wp[:, 3:-1] + 6.0 * wp[:, 2:-2] - 4.0 * wp[:, 1:-3] + wp[:, :-4]
    ) / 12.0
    dth = (u_th * c4 + np.abs(u_th) * d4) / grid.dtheta
    dmu = np.empty_like(u_mu)
    w = omega
    dmu[1:-1] = (
        u_mu[1:-1] * (-w[4:] + 8.0 * w[3:-1] - 8.0 * w[1:-3] + w[:-4]) / 12.0
        + np.abs(u_mu[1:-1])
        * (w[4:] - 4.0 * w[3:-1] + 6.0 * w[2:-2] - 4.0 * w[1:-3] + w[:-4])
        / 12.0
    )
    dmu[0] = u_mu[0] * 0.5 * (w[2] - w[0])
    dmu[-1] = u_mu[-1] * 0.5 * (w[n] - w[n - 2])
    return -(dth + dmu / grid.dmu)


def laplacian(grid: EllipticGrid, omega: np.ndarray) -> np.ndarray:
    """Return ∇²ω = (δ²_μ + δ²_θ)ω / S at the interior nodes (second order)."""
    w = omega
    lap_mu = (w[2:] - 2.0 * w[1:-1] + w[:-2]) / grid.dmu**2
    mid = w[1:-1]
    lap_th = (np.roll(mid, -1, axis=1) - 2.0 * mid + np.roll(mid, 1, axis=1)) / grid.dtheta**2
    return (lap_mu + lap_th) / grid.S[1:-1]


class _Kernel:
    """Constant arrays of the fused explicit terms of one grid, viscosity and sponge."""

    def __init__(self, grid: EllipticGrid, nu: float, sigma: np.ndarray):
        s = grid.S[1:-1]
        # U^mu/dmu = (psi_{i+1} - psi_{i-1}) k, U^theta/dtheta = (psi_{j-1} - psi_{j+1}) k,
        # k = 1/(2 dtheta dmu S); the 1/12 of the upwind stencils is folded in
        self.k12 = (0.5 / (grid.dtheta * grid.dmu * 12.0)) / s
        self.c_mu = (nu / grid.dmu**2) / s
        self.c_th = (nu / grid.dtheta**2) / s
        self.c_0 = -2.0 * (self.c_mu + self.c_th) - sigma
        self.n_theta = grid.n_theta
        x, y = grid.z.real, grid.z.imag
        self.x, self.y, self.r2 = x, y, x * x + y * y

    def frame_stream(self, frame: FrameState) -> np.ndarray:
        """ψ_f = Im(conj(V) z) − ½Ω|z − z_p|² on the grid, expanded in x, y and |z|²."""
        v, om, p = frame.velocity, frame.omega, frame.pivot
        out = self.x * (om * p.real - v.imag)
        out += self.y * (v.real + om * p.imag)
        out += self.r2 * (-0.5 * om)
        out -= 0.5 * om * (p.real**2 + p.imag**2)
        return out


def _explicit_terms(ker: _Kernel, omega: np.ndarray, psi_rel: np.ndarray):
    r"""Return (convection, ν∇²ω − σω, CFL rate) at the interior nodes in one fused pass.

    Parameters
    ----------
    ker : _Kernel
    omega, psi_rel : ndarray, shape (n_mu + 1, n_theta)

    Returns
    -------
    conv : ndarray, shape (n_mu − 1, n_theta)
        −(U^μ ω_μ + U^θ ω_θ), the same stencils as :func:`convection`.
    diff : ndarray, shape (n_mu − 1, n_theta)
        ν(δ²_μ + δ²_θ)ω/S − σω, as :func:`laplacian` plus the sponge.
    rate : float
        max(|U^μ|/Δμ + |U^θ|/Δθ).

    Notes
    -----
    With a = U^μ/(12Δμ), b = U^θ/(12Δθ), sums s_k = ω_{+k} + ω_{−k} and differences
    d_k = ω_{+k} − ω_{−k} along each direction,
    −conv = a(8d₁ − d₂) + |a|(s₂ − 4s₁ + 6ω) + (the same in θ with b), and
    6 a d₁ in μ next to the wall and the far field (second-order central).
    """
    w = omega[1:-1]
    nt = ker.n_theta
    wp = np.empty((w.shape[0], nt + 4))  # theta-padded copy: two ghost columns each side
    wp[:, 2:-2] = w
    wp[:, :2] = w[:, -2:]
    wp[:, -2:] = w[:, :2]
    p = psi_rel[1:-1]
    a = np.empty_like(w)
    np.subtract(p[:, 2:], p[:, :-2], out=a[:, 1:-1])
    a[:, 0] = p[:, 1] - p[:, -1]
    a[:, -1] = p[:, 0] - p[:, -2]
    a *= ker.k12
    b = psi_rel[:-2] - psi_rel[2:]
    b *= ker.k12
    aa, ab = np.abs(a), np.abs(b)
    q = aa + ab
    rate = 12.0 * float(np.max(q))
    tmp = np.empty_like(w)
    # theta direction: t = |b|(s2 - 4 s1) + b(8 d1 - d2)
    s1 = wp[:, 3:-1] + wp[:, 1:-3]
    diff = ker.c_th * s1
    np.add(wp[:, 4:], wp[:, :-4], out=tmp)
    s1 *= 4.0
    tmp -= s1
    t = tmp * ab
    np.subtract(wp[:, 3:-1], wp[:, 1:-3], out=tmp)
    tmp *= 8.0
    tmp -= wp[:, 4:]
    tmp += wp[:, :-4]
    tmp *= b
    t += tmp
    # the 6ω terms of both directions, 6ω(|a| + |b|); only 6ω|b| next to the wall and the far
    # field, where the mu difference is central
    q[0] = ab[0]
    q[-1] = ab[-1]
    np.multiply(w, q, out=tmp)
    tmp *= 6.0
    t += tmp
    # mu direction: |a|(s2 - 4 s1) + a(8 d1 - d2) inside, 6 a d1 next to the boundaries
    np.add(omega[2:], omega[:-2], out=s1)
    np.multiply(ker.c_mu, s1, out=tmp)
    diff += tmp
    np.multiply(ker.c_0, w, out=tmp)
    diff += tmp
    inner = tmp[1:-1]
    np.add(omega[4:], omega[:-4], out=inner)
    s1 *= 4.0
    inner -= s1[1:-1]
    inner *= aa[1:-1]
    t[1:-1] += inner
    np.subtract(omega[2:], omega[:-2], out=tmp)
    t[0] += 6.0 * a[0] * tmp[0]
    t[-1] += 6.0 * a[-1] * tmp[-1]
    inner *= 8.0
    inner -= omega[4:]
    inner += omega[:-4]
    inner *= a[1:-1]
    t[1:-1] += inner
    np.negative(t, out=t)
    return t, diff, rate


def _factor_adi(grid: EllipticGrid, nu: float, dt: float):
    s = grid.S[1:-1]  # (n_mu-1, n_theta)
    b_mu = (0.5 * nu * dt / grid.dmu**2) / s.T  # lines along mu: (n_theta, n_mu-1)
    f_mu = factor_lines(-b_mu, 1.0 + 2.0 * b_mu, -b_mu)
    b_th = (0.5 * nu * dt / grid.dtheta**2) / s  # cyclic lines along theta
    f_th = factor_cyclic(-b_th, 1.0 + 2.0 * b_th, -b_th)
    return f_mu, f_th


def make_step(
    grid: EllipticGrid,
    motion: RigidMotion,
    nu: float,
    *,
    cfl: float = 0.5,
    viscous: float = 0.5,
    max_cfl: float = 1.0,
    dt_max: float | None = None,
    dt_min: float | None = None,
    far_field: FarField = FarField.CONVECTIVE,
    wall: WallVorticity = WallVorticity.THOM,
    sponge: float = 1.0,
    wall_coupling: str = "implicit",
) -> Callable[[FlowState], FlowState]:
    r"""Build the time step of the vorticity–stream-function solver.

    Parameters
    ----------
    grid : EllipticGrid
    motion : RigidMotion
    nu : float
        Kinematic viscosity (in grid length units² per time unit).
    cfl : float
        Target CFL number of the adaptive step.
    viscous : float
        With ``wall_coupling="lagged"`` only: step limit Δt ≤ viscous · Δn²/ν, Δn the
        smallest wall-normal spacing (the lagged wall vorticity is unstable beyond about 1).
    max_cfl : float
        A step whose CFL number, evaluated after it, exceeds this raises :class:`CFDError`.
    dt_max : float or None
        Largest step; default 0.05 chord (for unit speeds). With the lagged coupling, capped
        by the viscous limit.
    dt_min : float or None
        Smallest step; a flow needing a smaller one is blowing up and raises. Default
        ``dt_max * 2**-20``.
    far_field : FarField
        Outer vorticity condition.
    wall : WallVorticity
        No-slip wall-vorticity formula.
    sponge : float
        Peak rate σ_max of the vorticity sponge on the outer half of the grid (radius beyond
        half the far-field distance), σ = σ_max ((r − r_s)/(r_max − r_s))²; 0 disables it.
    wall_coupling : {"implicit", "lagged"}
        ``"implicit"`` (default): the wall vorticity of the new time level, by the influence
        matrix of ``_wall_coupling`` (one extra Poisson solve per step, no viscous step
        limit); ``"lagged"``: from ψ of the step just taken, with the ``viscous`` limit.

    Returns
    -------
    step : callable
        ``step(state: FlowState, t_stop=None) -> FlowState``, one adaptive time step; with
        ``t_stop`` the step is shortened (to the remaining time, or half of it when less than
        two steps remain) so that a sequence of steps lands exactly on ``t_stop``.

    Raises
    ------
    CFDError
        From ``step``: non-finite vorticity, or the CFL limit exceeded.

    Notes
    -----
    See the module docstring for the equations: AB2 upwind-biased convection, ADI
    Crank–Nicolson diffusion, wall vorticity at the new time level, Poisson solve by FFT in θ and
    tridiagonal solves in μ. The sponge adds −σ(r) ω to the vorticity equation far from the
    body so that the wake is absorbed before it reaches the outer boundary; the circulation it
    removes, ∫σ ω dA dt, is added to the circulation carried out of the grid, which by
    Kelvin's theorem sets the circulation around the outer boundary (``make_poisson``).
    ``step`` keeps ψ_r of the state it returned last and reuses it when that state comes back
    (the arrays of a :class:`FlowState` are not to be modified in place).
    """
    if not nu > 0.0:
        raise ValueError(f"nu must be positive, got {nu}")
    if wall_coupling not in ("implicit", "lagged"):
        raise ValueError(f"wall_coupling={wall_coupling!r}; use 'implicit' or 'lagged'")
    implicit = wall_coupling == "implicit"
    dt_max = 0.05 * grid.chord if dt_max is None else float(dt_max)
    if not implicit:
        dt_max = min(dt_max, viscous * float(grid.S[0].min()) * grid.dmu**2 / nu)
    dt_min = dt_max * 2.0**-20 if dt_min is None else float(dt_min)
    poisson = make_poisson(grid)
    factors: dict[int, tuple] = {}
    radius = np.abs(grid.z[:, 0])
    r_s = 0.5 * radius[-1]
    ramp = np.clip((radius - r_s) / (radius[-1] - r_s), 0.0, None) ** 2
    sigma = (sponge * ramp[1:-1])[:, None]  # interior rows
    sigma_area = (sigma * grid.S[1:-1] * (grid.dmu * grid.dtheta)).ravel()
    kernel = _Kernel(grid, nu, sigma)
    # (psi, psi_r) of the last state this step produced, one tuple so that a step shared
    # between threads never pairs one state's psi with another's psi_r
    last: list = [(None, None)]

    def factorise(dt: float) -> tuple:
        f_mu, f_th = _factor_adi(grid, nu, dt)
        influence = None
        if implicit:
            b_wall = (0.5 * nu * dt / grid.dmu**2) / grid.S[1]
            influence = WallInfluence(grid, poisson, f_mu, b_wall, wall)
        return f_mu, f_th, influence

    def adi(level: int) -> tuple:
        if level not in factors:
            factors[level] = factorise(dt_max * 2.0 ** (-level / 4.0))
        return factors[level]

    # (t_stop, dt, factors) of the last step shortened to hit t_stop. Reused only for the
    # second of the two equal steps onto the same t_stop: a step built afresh (a resumed run)
    # then factorises exactly as this one, and the results are bit-identical.
    landing: list = [(None, None, None)]

    def adi_exact(dt: float, t_stop: float) -> tuple:
        stop, last_dt, fact = landing[0]
        if stop != t_stop or abs(dt - last_dt) > 1e-9 * dt:
            landing[0] = (t_stop, dt, factorise(dt))
        return landing[0][2]

    def step(state: FlowState, t_stop: float | None = None) -> FlowState:
        t, omega, frame = state.t, state.omega, state.frame
        cached_psi, cached_rel = last[0]
        if cached_psi is state.psi:
            psi_rel = cached_rel
        else:
            psi_rel = state.psi - kernel.frame_stream(frame)
        conv, rhs, rate = _explicit_terms(kernel, omega, psi_rel)
        if not math.isfinite(rate):
            raise CFDError("non-finite velocity field", t)
        cfl_now = rate * state.dt
        if cfl_now > max_cfl:
            raise CFDError(
                f"CFL number {cfl_now:.3g} exceeded {max_cfl:g} (the flow accelerated faster "
                "than the step adapts: lower cfl, or refine the grid)",
                t,
            )
        dt_want = min(dt_max, cfl / rate) if rate > 0 else dt_max
        if dt_want < dt_min:
            raise CFDError(
                f"the CFL condition needs dt = {dt_want:.3g} < dt_min = {dt_min:.3g}: "
                "the velocity "
                f"reached {rate * grid.dmu * math.sqrt(grid.S[0].min()):.3g} (blow-up)",
                t,
            )
        level = max(0, math.ceil(4.0 * math.log2(dt_max / dt_want) - 1e-9))
        dt = level_dt = dt_max * 2.0 ** (-level / 4.0)
        # landing on t_stop: the last one or two steps equal, at least dt/2 each, so that the
        # Adams-Bashforth step ratio stays within [1/2, 2] across t_stop
        t_new = t + dt
        if t_stop is not None:
            remaining = t_stop - t
            if not remaining > 0.0:
                raise ValueError(f"t_stop = {t_stop!r} is not after the state's time t = "
                                 f"{t!r}: give a t_stop ahead of the flow")
            if remaining <= dt * (1.0 + 1e-9):  # the last step: exactly onto t_stop
                t_new = t_stop
                if remaining < dt * (1.0 - 1e-9):
                    dt = remaining
            elif remaining < 2.0 * dt * (1.0 - 1e-9):  # two equal halves
                dt = 0.5 * remaining
                t_new = t + dt
        f_mu, f_th, influence = adi(level) if dt == level_dt else adi_exact(dt, t_stop)

        # rhs = dt [nu lap(omega) - sigma omega + (1 + r/2) N^n - (r/2) N^{n-1}]
        if state.convection is None:
            rhs += conv
        else:
            r = dt / state.dt
            rhs += (1.0 + 0.5 * r) * conv
            rhs -= (0.5 * r) * state.convection
        rhs *= dt
        delta = solve_cyclic(f_th, rhs)
        delta = solve_lines(f_mu, np.ascontiguousarray(delta.T)).T
        new = omega.copy()
        new[1:-1] += delta
        if not math.isfinite(float(delta.sum())):
            raise CFDError("non-finite vorticity (blow-up); lower cfl or refine the grid", t)
        # circulation leaving through mu_max: (u_r . n - nu d/dn) omega ds, and that the
        # sponge removes, sigma omega dA
        w_out = omega[-1]
        row = psi_rel[-1]
        dpsi = np.empty_like(row)
        dpsi[1:-1] = row[2:] - row[:-2]
        dpsi[0] = row[1] - row[-1]
        dpsi[-1] = row[0] - row[-2]
        flux = dpsi * (0.5 / grid.dtheta) * w_out
        flux -= nu * (w_out - omega[-2]) / grid.dmu
        damp = float(np.dot(omega[1:-1].ravel(), sigma_area))
        gamma_out = state.circulation_out + dt * (float(flux.sum()) * grid.dtheta + damp)
        frame_new = motion.state(t_new)
        psi_f = kernel.frame_stream(frame_new)
        psi, psi_rel_new, c = _solve_flow(
            grid, poisson, new, frame_new, far_field, wall, gamma_out, lambda _: psi_f
        )
        if influence is not None:  # no-slip at the new time level (``_wall_coupling``)
            d_wall = influence.increment(new[0] - omega[0])
            new[1:-1] += influence.G * d_wall
            # the far-field row as in the first solve (K holds it fixed; the outer condition
            # stays explicit, set again from the final ψ)
            new[-1] = omega[-1]
            psi, psi_rel_new, c = _solve_flow(
                grid, poisson, new, frame_new, far_field, wall, gamma_out, lambda _: psi_f
            )
        last[0] = (psi, psi_rel_new)
        return FlowState(
            t=t_new,
            omega=new,
            psi=psi,
            c=c,
            frame=frame_new,
            convection=conv,
            dt=dt,
            cfl=rate * dt,
            steps=state.steps + 1,
            circulation_out=gamma_out,
        )

    return step
