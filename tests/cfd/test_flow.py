"""Flow-solver checks on coarse grids: symmetry, potential flow, a rotating cylinder against an
independent 1D solution, frame kinematics, error paths."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import periodic_flight.cfd as cfd
from periodic_flight.cfd._solver._stepping import (
    contravariant_velocity,
    convection,
    initial_state,
    laplacian,
    make_step,
)

FAST = cfd.SolverOptions(min_boundary_layer_points=0)


def test_initial_state_is_the_potential_flow_of_a_translating_circle():
    # body moving at −U x̂ in still air: ψ = −U R² sin θ / r outside the circle
    g = cfd.circle_grid(n_mu=64, n_theta=64, far_field=20)
    s = cfd.initial_state(g, cfd.translation(speed=1.0))
    r = np.abs(g.z)
    exact = -(0.5**2) * np.sin(g.theta)[None, :] / r
    assert np.abs(s.psi[1:-1] - exact[1:-1]).max() < 2e-3
    # the vortex sheet on the wall carries the slip velocity 2U sin θ: Thom's ω₀ ≈ −2 u_s / Δn
    assert np.abs(s.omega[1:-1]).max() == 0.0


def test_symmetric_ellipse_at_zero_incidence_has_no_lift_and_no_moment():
    g = cfd.ellipse_grid(n_mu=40, n_theta=64, thickness=0.2, far_field=10)
    res = cfd.simulate(g, cfd.translation(speed=1.0), 1 / 50, 0.5, options=FAST)
    drag = res.force_inertial.real[-1]
    assert drag > 0.1
    assert np.abs(res.force_inertial.imag).max() < 1e-10 * drag
    assert np.abs(res.moment).max() < 1e-10 * drag


def test_circle_has_no_moment_about_its_centre_and_lift_appears_only_at_incidence():
    g = cfd.circle_grid(n_mu=40, n_theta=48, far_field=10)
    res = cfd.simulate(g, cfd.translation(speed=1.0, alpha=0.3), 1 / 40, 0.4, options=FAST)
    # a translating circle feels only a drag along its velocity, no moment about its centre
    # (exactly zero for the pressure; the grid, rotated by α against the flow, leaves a
    # discretisation residue in the shear)
    f = res.force_inertial[-1]
    assert abs(f.imag) < 1e-5 * abs(f.real)
    assert np.abs(res.moment).max() < 1e-4 * abs(f.real)
    ell = cfd.ellipse_grid(n_mu=40, n_theta=64, thickness=0.2, far_field=10)
    lift = cfd.simulate(ell, cfd.translation(speed=1.0, alpha=0.3), 1 / 50, 0.4, options=FAST)
    assert lift.force_inertial.imag[-1] > 0.3  # lift upwards at positive incidence


def _rayleigh_torque(nu, R, omega, t_end, n=600):
    """Torque on a cylinder spun impulsively at Ω: 1D axisymmetric diffusion of u_θ(r, t)."""
    s = np.linspace(0.0, math.log(40.0), n)  # r = R e^s
    r = R * np.exp(s)
    ds = s[1] - s[0]

    def rhs(t, u):
        full = np.concatenate([[omega * R], u, [0.0]])
        us = (full[2:] - full[:-2]) / (2 * ds)
        uss = (full[2:] - 2 * full[1:-1] + full[:-2]) / ds**2
        rr = r[1:-1]
        # u_rr + u_r / r − u / r² with d/dr = (1/r) d/ds
        return nu * (uss - us + us - full[1:-1]) / rr**2

    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(n - 2), method="BDF", rtol=1e-8, atol=1e-10)
    u = np.concatenate([[omega * R], sol.y[:, -1], [0.0]])
    du_dr = (-3 * u[0] + 4 * u[1] - u[2]) / (2 * ds * R)
    tau = nu * (du_dr - u[0] / R)  # rθ shear stress on the wall (ρ = 1)
    return 2 * math.pi * R**2 * tau


@pytest.mark.parametrize("coupling", ["implicit", "lagged"])
@pytest.mark.parametrize("wall", list(cfd.WallVorticity))
def test_spun_cylinder_torque_matches_axisymmetric_solution(wall, coupling):
    # the frame rotates with the cylinder: checks the 2Ω terms of the wall vorticity and stress
    # (measured: 0.01-0.3 % off the 1D solution at Δt = 0.02, about 2.4 Δn²/ν)
    nu, omega, t_end = 0.05, 1.0, 1.0
    g = cfd.circle_grid(n_mu=64, n_theta=16, far_field=20)
    motion = cfd.RigidMotion(position=lambda t: 0j, angle=lambda t: omega * t)
    opts = cfd.SolverOptions(min_boundary_layer_points=0, wall=wall, wall_coupling=coupling,
                             dt_max=0.02)
    res = cfd.simulate(g, motion, nu, t_end, options=opts)
    ref = _rayleigh_torque(nu, 0.5, omega, t_end)
    assert ref < 0
    assert res.moment[-1] == pytest.approx(ref, rel=0.01)
    assert np.abs(res.force[-1]) < 1e-10


def test_implicit_wall_coupling_is_stable_beyond_the_lagged_limit():
    # Δt = 0.05 = 3 Δn²/ν: the lagged wall vorticity blows up above about 1 Δn²/ν (measured: at
    # 2 it raises, at 1 the torque is 8 times off); the influence-matrix coupling stays within
    # 0.5 % of the 1D solution (measured 0.28 %) with Thom's formula. (Woods' formula rings at
    # this step, 4.5 %: Crank–Nicolson is not L-stable.)
    nu, omega, t_end = 0.05, 1.0, 1.0
    g = cfd.circle_grid(n_mu=64, n_theta=16, far_field=20)
    motion = cfd.RigidMotion(position=lambda t: 0j, angle=lambda t: omega * t)
    ref = _rayleigh_torque(nu, 0.5, omega, t_end)
    res = cfd.simulate(g, motion, nu, t_end, options=cfd.SolverOptions(
        min_boundary_layer_points=0, dt_max=0.05))
    assert res.steps == 20
    assert res.moment[-1] == pytest.approx(ref, rel=0.005)
    with pytest.raises(cfd.CFDError):
        cfd.simulate(g, motion, nu, t_end, options=cfd.SolverOptions(
            min_boundary_layer_points=0, wall_coupling="lagged", viscous=2.0))


def _cn_residual(g, nu, s0, s1):
    """Residual of the factored Crank–Nicolson step s0 → s1 with the wall value of s1.

    (1 − B_θ)(1 − B_μ)Δω = Δt[ν∇²ω⁰ + AB2 convection], Δω the change of the interior with
    the wall row's change inside B_μ and the far-field row held (explicit outer condition);
    written out here with the reference operators, independently of the fused kernel.
    """
    dt = s1.dt
    rel = s0.psi - s0.frame.stream_function(g.z)
    conv = convection(g, s0.omega, *contravariant_velocity(g, rel))
    if s0.convection is not None:
        r = dt / s0.dt
        conv = (1 + 0.5 * r) * conv - 0.5 * r * s0.convection
    rhs = dt * (nu * laplacian(g, s0.omega) + conv)
    d = s1.omega - s0.omega
    d[-1] = 0.0
    s = g.S[1:-1]
    b_mu, b_th = 0.5 * nu * dt / g.dmu**2 / s, 0.5 * nu * dt / g.dtheta**2 / s
    y = d[1:-1] - b_mu * (d[2:] - 2 * d[1:-1] + d[:-2])
    x = y - b_th * (np.roll(y, -1, 1) - 2 * y + np.roll(y, 1, 1))
    return np.abs(x - rhs).max() / np.abs(rhs).max()


@pytest.mark.parametrize("far_field", list(cfd.FarField))
@pytest.mark.parametrize("wall", list(cfd.WallVorticity))
def test_implicit_wall_vorticity_is_that_of_the_new_time_level(wall, far_field):
    # after each step the interior satisfies Crank–Nicolson with the NEW wall value (which is
    # the wall formula on the new ψ): no-slip at the new time level, to round-off; the lagged
    # coupling does not (its residual is O(1)): the check can fail. Sponge off and a close
    # far field, so that vorticity reaches the outer row (where a far-row change between the
    # two Poisson solves once spoilt it: 1e-2)
    # (measured: 1.5e-10 with the fix, 0.23 without it, far field 1.2 chords)
    g = cfd.ellipse_grid(n_mu=32, n_theta=48, thickness=0.15, far_field=1.2)
    motion = cfd.RigidMotion(position=lambda t: -(0.5 * t + 0.2j * t**2), angle=lambda t: 0.5 * t)
    nu = 1 / 100
    worst = {}
    for coupling in ("implicit", "lagged"):
        step = make_step(g, motion, nu, wall=wall, far_field=far_field, sponge=0.0,
                         wall_coupling=coupling, dt_max=0.05)
        s = initial_state(g, motion, wall=wall, far_field=far_field)
        worst[coupling] = 0.0
        while s.t < 0.7:
            s1 = step(s, 0.7)  # the last steps are shortened to land on t = 0.7
            worst[coupling] = max(worst[coupling], _cn_residual(g, nu, s, s1))
            s = s1
        assert s.t == 0.7 and s.steps > 50
    assert worst["implicit"] < 1e-8
    assert worst["lagged"] > 1e-2



def test_rotation_about_the_leading_edge_equals_translation_of_the_centre():
    # early in a pitch-up from rest about the leading edge (Ω̇ = 1), the centre translates
    # normal to the chord with acceleration c/2 and the rotation about the centre adds no force:
    # the normal force is half that of a translation with unit acceleration
    g = cfd.ellipse_grid(n_mu=40, n_theta=64, thickness=0.3, far_field=10)
    opts = cfd.SolverOptions(min_boundary_layer_points=0, dt_max=1e-3)
    trans = cfd.simulate(
        g,
        cfd.RigidMotion(position=lambda t: 0.5j * t * t, angle=lambda t: 0.0),
        0.02,
        0.05,
        options=opts,
    )
    pivot = -0.5 + 0j
    pitch = cfd.RigidMotion(position=lambda t: pivot, angle=lambda t: 0.5 * t * t, pivot=pivot)
    rot = cfd.simulate(g, pitch, 0.02, 0.05, options=opts)
    assert len(rot.t) == len(trans.t)
    np.testing.assert_allclose(rot.force.imag[5:], 0.5 * trans.force.imag[5:], rtol=0.02)


def test_moment_point_transfer():
    g = cfd.ellipse_grid(n_mu=40, n_theta=64, thickness=0.2, far_field=10)
    m = cfd.translation(speed=1.0, alpha=0.4)
    a = cfd.simulate(g, m, 1 / 50, 0.2, options=FAST)
    zp = -0.25 + 0.0j
    b = cfd.simulate(g, m, 1 / 50, 0.2, options=FAST, moment_point=zp)
    # M_p = M_0 − (z_p × F)
    expected = a.moment - (np.conj(zp) * a.force).imag
    np.testing.assert_allclose(b.moment, expected, rtol=1e-10, atol=1e-12)


def test_coarse_grid_is_refused_with_advice():
    g = cfd.ellipse_grid(n_mu=24, n_theta=64)
    with pytest.raises(cfd.GridResolutionError, match="n_mu >= "):
        cfd.simulate(g, cfd.translation(speed=1.0, alpha=0.3), 1 / 1000, 0.1)


def test_blow_up_raises_cfd_error_with_time():
    g = cfd.circle_grid(n_mu=32, n_theta=32, far_field=10)
    # time steps far beyond the CFL and viscous limits let the flow blow up
    opts = cfd.SolverOptions(
        min_boundary_layer_points=0, cfl=8.0, viscous=50.0, max_cfl=1e9, dt_max=1.0
    )
    with pytest.raises(cfd.CFDError) as info:
        cfd.simulate(g, cfd.translation(speed=1.0), 1 / 200, 20.0, options=opts)
    assert info.value.time is not None and 0 < info.value.time < 20.0


def test_cfl_limit_raises_when_the_motion_jumps():
    g = cfd.circle_grid(n_mu=32, n_theta=32, far_field=10)
    # the speed jumps from 0.01 to 50 at t = 0.05: the step chosen before the jump is too long
    motion = cfd.RigidMotion(
        position=lambda t: complex(-0.01 * t if t < 0.05 else -50 * t), angle=lambda t: 0.0
    )
    with pytest.raises(cfd.CFDError, match="CFL"):
        cfd.simulate(g, motion, 1 / 50, 0.2, options=FAST)


@pytest.mark.parametrize("coupling", ["implicit", "lagged"])
def test_step_adapts_to_the_motion_and_respects_the_limits(coupling):
    g = cfd.ellipse_grid(n_mu=40, n_theta=64, thickness=0.2, far_field=10)
    nu = 1 / 400  # the CFL limit binds, so the step follows the speed
    motion = cfd.translation(speed=1.0, alpha=0.3, ramp=0.5)  # from rest to speed 1
    steps = []
    opts = cfd.SolverOptions(min_boundary_layer_points=0, cfl=0.5, wall_coupling=coupling)
    cfd.simulate(g, motion, nu, 1.5, options=opts, callback=lambda s: steps.append((s.dt, s.cfl)))
    dt = np.array([d for d, _ in steps])
    cfl = np.array([c for _, c in steps])
    # the viscous limit of the lagged wall vorticity; none with the implicit coupling
    dt_visc = 0.5 * g.S[0].min() * g.dmu**2 / nu if coupling == "lagged" else math.inf
    assert dt.max() <= min(dt_visc, 0.05) * (1 + 1e-12)
    assert dt[-1] < dt[0] / 2  # the step shrinks as the section speeds up
    assert cfl[1:].max() <= 0.6  # the target plus the change of the flow over one step


def test_induced_velocity_is_the_air_moving_past_the_wing():
    # a wing moving at −U through still air and a wing held in a stream +U see the same flow
    g = cfd.ellipse_grid(n_mu=40, n_theta=64, thickness=0.2, far_field=10)
    moving = cfd.simulate(g, cfd.translation(speed=1.0, alpha=0.3), 1 / 50, 0.3, options=FAST)
    held = cfd.RigidMotion(
        position=lambda t: 0j, angle=lambda t: -0.3, induced_velocity=lambda t: 1.0 + 0j
    )
    still = cfd.simulate(g, held, 1 / 50, 0.3, options=FAST)
    np.testing.assert_allclose(still.force, moving.force, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(still.moment, moving.moment, rtol=1e-9, atol=1e-12)


def test_result_plot_and_repr():
    g = cfd.circle_grid(n_mu=32, n_theta=32, far_field=10)
    res = cfd.simulate(g, cfd.translation(speed=1.0), 1 / 20, 0.1, options=FAST)
    cplt = res.plot()
    assert len(cplt.lines[0, 0]) == 3 and cplt.axes.shape == (1, 1)
    assert "FlowResult" in repr(res) and "steps" in repr(res)
    c = res.coefficients(speed=1.0)
    np.testing.assert_allclose(c["cx"], 2 * res.force_inertial.real)


def test_fused_explicit_terms_match_the_reference_stencils():
    # the fused pass of make_step against contravariant_velocity, convection and laplacian
    # evaluated one by one on a random field, and the expanded frame stream function against
    # FrameState.stream_function
    from periodic_flight.cfd._solver import _stepping as st

    g = cfd.ellipse_grid(n_mu=24, n_theta=32, thickness=0.15, far_field=8)
    rng = np.random.default_rng(7)
    omega, psi_rel = rng.standard_normal(g.shape), rng.standard_normal(g.shape)
    nu = 0.03
    sigma = rng.random((g.n_mu - 1, 1))
    ker = st._Kernel(g, nu, sigma)
    conv, diff, rate = st._explicit_terms(ker, omega, psi_rel)
    u_mu, u_th = st.contravariant_velocity(g, psi_rel)
    np.testing.assert_allclose(conv, st.convection(g, omega, u_mu, u_th), rtol=1e-12, atol=1e-9)
    ref = nu * st.laplacian(g, omega) - sigma * omega[1:-1]
    np.testing.assert_allclose(diff, ref, rtol=1e-12, atol=1e-9)
    assert rate == pytest.approx(np.max(np.abs(u_mu) / g.dmu + np.abs(u_th) / g.dtheta))
    frame = cfd.hovering(pivot=-0.2 + 0.05j).state(0.7)
    np.testing.assert_allclose(
        ker.frame_stream(frame), frame.stream_function(g.z), rtol=1e-12, atol=1e-12
    )


def test_a_stop_time_behind_the_flow_is_refused():
    g = cfd.circle_grid(n_mu=16, n_theta=16, far_field=4)
    motion = cfd.translation(speed=1.0)
    step = make_step(g, motion, 1 / 20)
    s = step(initial_state(g, motion))
    for t_stop in (s.t, s.t - 0.01):
        with pytest.raises(ValueError, match="t_stop"):
            step(s, t_stop)


def test_landing_takes_no_extra_step_far_from_t_zero():
    # a whole number of full steps to t_end lands with the level's own step, also at large t
    # (the landing tolerance is relative, 1e-9, not beaten by the rounding of t)
    g = cfd.circle_grid(n_mu=16, n_theta=16, far_field=4)
    opts = cfd.SolverOptions(min_boundary_layer_points=0, dt_max=0.005)
    for t0 in (0.0, 1000.0):
        res = cfd.simulate(g, cfd.RigidMotion(position=lambda t: 0j, angle=lambda t: 0.0),
                           1 / 20, t0 + 0.5, t0=t0, options=opts)
        assert res.steps == 100 and res.final.t == t0 + 0.5
