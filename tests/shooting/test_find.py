"""find_periodic_orbit against closed forms, scipy references and Liouville's formula."""

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad

from periodic_flight.shooting import PeriodicOrbitProblem, find_periodic_orbit

from .systems import (
    DUFFING_T,
    HOVER_MEANS,
    HOVER_STATES,
    THETA_MEAN,
    duffing,
    duffing_np,
    duffing_trace,
    hover,
    hover_np,
    hover_trace,
    liouville_log_det,
    log_abs_det,
    match,
    nl_damped,
    nl_damped_trace,
    reference_flow,
    reference_monodromy,
)

# ---- forced linear oscillator x'' + 2ζω x' + ω² x = F cos Ωt: closed-form orbit and ν ----
ZETA, WN, OM, F = 0.1, 1.5, 1.0, 1.0
H = F / (WN ** 2 - OM ** 2 + 2j * ZETA * WN * OM)


def oscillator(t, x, p):
    return [x[1], -2 * ZETA * WN * x[1] - WN ** 2 * x[0] + F * ca.cos(OM * t)]


def oscillator_exact(t):
    e = H * np.exp(1j * OM * np.asarray(t))
    return np.array([e.real, (1j * OM * e).real])


def oscillator_multipliers():
    lam = -ZETA * WN + 1j * WN * np.sqrt(1 - ZETA ** 2)
    return np.exp(np.array([lam, np.conj(lam)]) * 2 * np.pi / OM)


@pytest.mark.parametrize("method", ["single", "multiple"])
@pytest.mark.parametrize("integrator", ["cvodes", "rk"])
def test_forced_linear_oscillator_closed_form(method, integrator):
    # a tight Newton Jacobian for CVODES (its default jacobian_tol 1e-8 costs a second step)
    options = {"jacobian_tol": 1e-12} if integrator == "cvodes" else None
    orbit = find_periodic_orbit(oscillator, [0.0, 0.0], 2 * np.pi / OM, method=method,
                                integrator=integrator, names=["x", "v"],
                                integrator_options=options)
    np.testing.assert_allclose(orbit.x0, oscillator_exact(0.0), atol=1e-10)
    np.testing.assert_allclose(orbit.states, oscillator_exact(orbit.timepts), atol=1e-9)
    nu = oscillator_multipliers()
    np.testing.assert_allclose(match(nu, orbit.multipliers), nu, rtol=1e-9)
    assert orbit.residual <= 1e-10 and orbit.solver == "newton" and orbit.method == method
    # linear: Newton with the exact Jacobian converges in one step from any guess
    assert orbit.iterations == 1
    assert abs(log_abs_det(orbit) - (-2 * ZETA * WN * 2 * np.pi / OM)) < 1e-9


def test_first_order_orbit_with_offset_start_and_periodic_extension():
    a, t0 = 0.7, 0.9
    orbit = find_periodic_orbit(lambda t, x, p: [-a * x[0] + ca.cos(t)], [0.0], 2 * np.pi,
                                t0=t0)

    def exact(t):
        return (a * np.cos(t) + np.sin(t)) / (a ** 2 + 1)

    assert orbit.timepts[0] == t0
    np.testing.assert_allclose(orbit.x0, [exact(t0)], atol=1e-11)
    t = np.random.default_rng(3).uniform(-20, 20, 50)  # outside [t0, t0 + T] too
    np.testing.assert_allclose(orbit.orbit(t)[0], exact(t), atol=1e-9)
    np.testing.assert_allclose(orbit.multipliers, [np.exp(-2 * np.pi * a)], rtol=1e-10)
    np.testing.assert_allclose(orbit.exponents, [-a], atol=1e-11)


def test_duffing_against_scipy_reference():
    orbit = find_periodic_orbit(duffing, [0.1, 0.0], DUFFING_T, names=["x", "v"])
    x_end, Psi = reference_monodromy(
        duffing_np, lambda t, x: np.array([[0, 1], [-1 - 3 * x[0] ** 2, -0.2]]), orbit.x0,
        DUFFING_T)
    np.testing.assert_allclose(x_end, orbit.x0, atol=1e-10)  # periodic to scipy's accuracy
    nu_ref = np.linalg.eigvals(Psi)
    np.testing.assert_allclose(match(nu_ref, orbit.multipliers), nu_ref, atol=1e-10)
    np.testing.assert_allclose(orbit.monodromy, Psi, atol=1e-10)
    # the dense output agrees with a scipy integration from x0
    for t in (0.37, 2.2, 4.9):
        np.testing.assert_allclose(orbit.orbit(t), reference_flow(duffing_np, orbit.x0, 0, t),
                                   atol=1e-9)
    assert abs(log_abs_det(orbit) - liouville_log_det(orbit, duffing_trace)) < 1e-10


@pytest.mark.parametrize("integrator", ["cvodes", "rk"])
def test_liouville_with_state_dependent_trace(integrator):
    orbit = find_periodic_orbit(nl_damped, [1.0, 0.0], 2 * np.pi, integrator=integrator)
    ref = liouville_log_det(orbit, nl_damped_trace)
    assert abs(log_abs_det(orbit) - ref) < 1e-8 * abs(ref)
    x_end = reference_flow(lambda t, x: np.array(
        [x[1], -(0.2 + 0.3 * x[0] ** 2) * x[1] - x[0] - x[0] ** 3 + 0.5 * np.cos(t)]),
        orbit.x0, 0, 2 * np.pi)
    np.testing.assert_allclose(x_end, orbit.x0, atol=1e-9)


def test_subharmonic_period_doubled_orbit():
    # parametric resonance: x'' + 0.1(1 + x²)x' + (1/4 + 1/2 cos t)x + x³ = 0, forcing
    # period 2π, orbit period 4π with the symmetry x(t + 2π) = -x(t)
    def f(t, x, p):
        return [x[1], -0.1 * (1 + x[0] ** 2) * x[1] - (0.25 + 0.5 * ca.cos(t)) * x[0]
                - x[0] ** 3]

    orbit = find_periodic_orbit(f, [0.5, 0.0], 4 * np.pi, method="multiple")
    t = np.linspace(0, 2 * np.pi, 17)
    np.testing.assert_allclose(orbit.orbit(t + 2 * np.pi), -orbit.orbit(t), atol=1e-8)
    assert np.max(np.abs(orbit.x0)) > 0.1  # not the trivial orbit x = 0
    assert np.max(np.abs(orbit.orbit(2 * np.pi) - orbit.x0)) > 0.1  # not 2π-periodic
    x_end = reference_flow(lambda t, x: np.array(
        [x[1], -0.1 * (1 + x[0] ** 2) * x[1] - (0.25 + 0.5 * np.cos(t)) * x[0] - x[0] ** 3]),
        orbit.x0, 0, 4 * np.pi)
    np.testing.assert_allclose(x_end, orbit.x0, atol=1e-9)
    ref = liouville_log_det(orbit, lambda t, x: -0.1 * (1 + x[0] ** 2))
    assert abs(log_abs_det(orbit) - ref) < 1e-8 * abs(ref)


def test_stiff_orbit_small_multiplier_far_below_epsilon():
    # Duffing plus a fast state z' = -50(1 + x²/2)(z - x²) that feeds back weakly
    def f(t, x, p):
        fast = -50 * (1 + 0.5 * x[0] ** 2) * (x[2] - x[0] ** 2)
        return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + 0.3 * ca.cos(1.2 * t) + 0.1 * x[2],
                fast]

    orbit = find_periodic_orbit(f, [0.1, 0.0, 0.0], DUFFING_T)
    rho = orbit.exponents
    ref = liouville_log_det(orbit, lambda t, x: -0.2 - 50 * (1 + 0.5 * x[0] ** 2))
    # Σ ln|ν| is dominated by the small multiplier: checks it to ~1e-10 relative
    assert abs(log_abs_det(orbit) - ref) < 1e-9 * abs(ref)
    small, large = np.min(np.abs(orbit.multipliers)), np.max(np.abs(orbit.multipliers))
    assert small / large < 1e-100  # far below machine epsilon relative to the large one
    assert rho.real[-1] * orbit.period < -250
    assert orbit.factors.shape[0] > 8  # the factors were refined to stay well conditioned
    assert np.max(np.linalg.cond(orbit.factors)) < 1e3
    # the formed product cannot resolve it (this is why the factors are kept)
    naive = np.min(np.abs(np.linalg.eigvals(orbit.monodromy)))
    assert abs(naive / small - 1) > 1e3


def test_free_parameter_fixed_by_mean_condition():
    # x'' + 0.5x' + x + x³ = cos t + b with mean(x) = 0.3; for a periodic orbit
    # mean(x'') = mean(x') = 0, so b = mean(x + x³): an identity the solver never uses
    def f(t, x, p):
        return [x[1], -0.5 * x[1] - x[0] - x[0] ** 3 + ca.cos(t) + p["b"]]

    orbit = find_periodic_orbit(f, [0.0, 0.0], 2 * np.pi, params={"b": 0.0},
                                mean_conditions=[lambda t, x, p: x[0] - 0.3])
    mean = quad(lambda t: orbit.orbit(t)[0], 0, 2 * np.pi, limit=200, epsabs=1e-13)[0]
    assert abs(mean / (2 * np.pi) - 0.3) < 1e-9
    b = quad(lambda t: orbit.orbit(t)[0] + orbit.orbit(t)[0] ** 3, 0, 2 * np.pi, limit=200,
             epsabs=1e-13)[0] / (2 * np.pi)
    assert abs(orbit.params["b"] - b) < 1e-8
    assert abs(log_abs_det(orbit) - (-0.5 * 2 * np.pi)) < 1e-9


def test_free_parameter_fixed_by_point_condition_closed_form():
    # linear oscillator with free forcing amplitude such that x(0) = 0.5
    def f(t, x, p):
        return [x[1], -2 * ZETA * WN * x[1] - WN ** 2 * x[0] + p[0] * ca.cos(OM * t)]

    orbit = find_periodic_orbit(f, [0.0, 0.0], 2 * np.pi / OM, params=[1.0],
                                point_conditions=[lambda x, p: x[0] - 0.5])
    amplitude = 0.5 / (H / F).real
    assert abs(orbit.params["p[0]"] - amplitude) < 1e-10
    assert abs(orbit.x0[0] - 0.5) < 1e-11


def test_hover_like_trim_four_states_three_parameters_three_means():
    params = {"alpha_d": 0.5, "alpha_u": 0.5, "phi_bar": 0.0}
    problem = PeriodicOrbitProblem(hover, np.zeros(4), 1.0, params=params,
                                   mean_conditions=HOVER_MEANS, names=HOVER_STATES)
    orbit = problem.solve()
    p = np.array(list(orbit.params.values()))
    assert orbit.names == HOVER_STATES and list(orbit.params) == list(params)
    # independent check: scipy from x0 with the found parameters, restarted at the kinks,
    # with the cycle means integrated as extra states
    def aug(t, y):
        return np.concatenate([hover_np(t, y[:4], p), [y[0], y[1], y[3] - THETA_MEAN]])

    y = reference_flow(aug, np.concatenate([orbit.x0, np.zeros(3)]), 0.0, 1.0,
                       breaks=(0.5,))
    np.testing.assert_allclose(y[:4], orbit.x0, atol=1e-9)
    np.testing.assert_allclose(y[4:], 0.0, atol=1e-9)
    ref = liouville_log_det(orbit, lambda t, x: hover_trace(t, x, p))
    assert abs(log_abs_det(orbit) - ref) < 1e-8 * abs(ref)
    # the fixed-step integrator (steps land on the kinks) and multiple shooting agree
    for kw in ({"integrator": "rk"}, {"method": "multiple"}):
        other = PeriodicOrbitProblem(hover, np.zeros(4), 1.0, params=params,
                                     mean_conditions=HOVER_MEANS, **kw).solve()
        np.testing.assert_allclose(other.x0, orbit.x0, atol=1e-9)
        np.testing.assert_allclose(list(other.params.values()), p, atol=1e-9)
        np.testing.assert_allclose(match(orbit.multipliers, other.multipliers),
                                   orbit.multipliers, atol=1e-8)


@pytest.mark.parametrize("method,integrator", [("single", "rk"), ("multiple", "cvodes"),
                                               ("multiple", "rk")])
def test_methods_and_integrators_agree(method, integrator):
    base = find_periodic_orbit(duffing, [0.1, 0.0], DUFFING_T)
    other = find_periodic_orbit(duffing, [0.1, 0.0], DUFFING_T, method=method,
                                integrator=integrator)
    np.testing.assert_allclose(other.x0, base.x0, atol=1e-10)
    np.testing.assert_allclose(match(base.multipliers, other.multipliers), base.multipliers,
                               atol=1e-9)
    assert other.method == method and other.integrator == integrator


def test_bounds_select_the_physical_root_with_ipopt():
    # x' = -x + p² + cos t, mean(x) = 1: roots p = ±1
    def f(t, x, p):
        return [-x[0] + p["p"] ** 2 + 0.5 * ca.cos(t)]

    kw = dict(params={"p": -0.5}, mean_conditions=[lambda t, x, p: x[0] - 1.0])
    free = find_periodic_orbit(f, [0.0], 2 * np.pi, **kw)
    assert abs(free.params["p"] + 1) < 1e-10 and free.solver == "newton"
    bounded = find_periodic_orbit(f, [0.0], 2 * np.pi, bounds={"p": (0.0, None)}, **kw)
    assert abs(bounded.params["p"] - 1) < 1e-10 and bounded.solver == "ipopt"
    assert bounded.residual <= 1e-10


def test_resolve_and_warm_start_reuse_the_functions():
    problem = PeriodicOrbitProblem(
        lambda t, x, p: [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + p["F"] * ca.cos(1.2 * t)],
        [0.1, 0.0], DUFFING_T, fixed={"F": 0.3})
    newton_fun = problem._newton
    a = problem.solve()
    b = problem.solve(guess=a, fixed={"F": 0.31})
    assert problem._newton is newton_fun
    assert b.iterations <= 4 and b.fixed == {"F": 0.31}
    again = problem.solve(guess=a)
    np.testing.assert_allclose(again.x0, a.x0, atol=1e-12)
    assert again.iterations == 0
    c = problem.solve([0.5, 0.5])
    np.testing.assert_allclose(c.x0, a.x0, atol=1e-10)


def test_ipopt_rescues_newton_stuck_at_a_local_minimum():
    # point condition p³ - 2p + 2 = 0 from p = 0: Newton's damped iteration stalls at the
    # local minimum of |G| near p = √(2/3); ipopt's restoration finds the real root
    orbit = find_periodic_orbit(lambda t, x, p: [-x[0] + ca.cos(t)], [0.0], 2 * np.pi,
                                params=[0.0],
                                point_conditions=[lambda x, p: p[0] ** 3 - 2 * p[0] + 2])
    root = np.roots([1, 0, -2, 2]).real[np.abs(np.roots([1, 0, -2, 2]).imag) < 1e-12][0]
    assert orbit.solver == "ipopt"
    assert abs(orbit.params["p[0]"] - root) < 1e-10
    assert orbit.residual_history[0] == 2.0 and orbit.residual <= 1e-10


def test_stiff_orbit_by_multiple_shooting_refines_each_segment_from_its_node():
    def f(t, x, p):
        return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + 0.3 * ca.cos(1.2 * t),
                -40 * (x[2] - x[0] ** 2)]

    orbit = find_periodic_orbit(f, [0.1, 0.0, 0.0], DUFFING_T, method="multiple",
                                segments=4)
    assert orbit.factors.shape[0] % 4 == 0 and orbit.factors.shape[0] > 4
    # block triangular: the fast exponent is exactly -40, the others sum to -0.2
    rho = orbit.exponents
    assert abs(rho[-1].real + 40) < 1e-9 * 40
    assert abs(rho[0].real + rho[1].real + 0.2) < 1e-10
    np.testing.assert_allclose(orbit.states[:, -1], orbit.states[:, 0], atol=1e-10)
