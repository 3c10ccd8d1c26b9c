"""The segment integrators: order of the fixed-step method, random linear systems (seeded)."""

import casadi as ca
import numpy as np
import pytest

from periodic_flight.shooting import PeriodicOrbitProblem, find_periodic_orbit

ZETA, WN, OM = 0.1, 1.5, 1.0
H = 1.0 / (WN ** 2 - OM ** 2 + 2j * ZETA * WN * OM)
EXACT = np.array([H.real, (1j * OM * H).real])


def oscillator(t, x, p):
    return [x[1], -2 * ZETA * WN * x[1] - WN ** 2 * x[0] + ca.cos(OM * t)]


def test_rk_is_tenth_order():
    steps = np.array([4, 8, 16])
    errors = []
    for n in steps:  # a loose tol keeps the step count fixed (no refinement)
        orbit = find_periodic_orbit(oscillator, [0.0, 0.0], 2 * np.pi / OM, integrator="rk",
                                    integrator_options={"steps": int(n)}, tol=1e-2)
        errors.append(np.max(np.abs(orbit.x0 - EXACT)))
    slope = -np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 9.0 < slope < 11.5, (slope, errors)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("integrator", ["cvodes", "rk"])
def test_random_stable_linear_systems(seed, integrator):
    # x' = A x + b cos Ωt: orbit Re((iΩ - A)⁻¹ b e^{iΩt}), multipliers e^{λ(A) T}
    rng = np.random.default_rng(seed)
    n = 3
    Q = np.linalg.qr(rng.normal(size=(n, n)))[0]
    A = Q @ np.diag(-rng.uniform(0.2, 2.0, n)) @ Q.T + 0.5 * rng.normal(size=(n, n))
    A -= np.eye(n) * max(0.0, np.max(np.linalg.eigvals(A).real) + 0.1)  # make it stable
    b = rng.normal(size=n)
    omega = rng.uniform(0.5, 2.0)
    T = 2 * np.pi / omega

    def f(t, x, p):
        return [sum(A[i, j] * x[j] for j in range(n)) + b[i] * ca.cos(omega * t)
                for i in range(n)]

    orbit = find_periodic_orbit(f, np.zeros(n), T, integrator=integrator)
    amp = np.linalg.solve(1j * omega * np.eye(n) - A, b)
    t = np.linspace(0, T, 7)
    exact = (amp[:, None] * np.exp(1j * omega * t)[None, :]).real
    np.testing.assert_allclose(orbit.orbit(t), exact, atol=1e-9)
    nu = np.exp(np.linalg.eigvals(A) * T)
    got = np.array([orbit.multipliers[np.argmin(np.abs(orbit.multipliers - v))] for v in nu])
    np.testing.assert_allclose(got, nu, atol=1e-10, rtol=1e-8)


def test_cvodes_method_follows_stiffness_unless_given():
    slow = PeriodicOrbitProblem(oscillator, [0.0, 0.0], 2 * np.pi)
    stiff = PeriodicOrbitProblem(lambda t, x, p: [-100 * x[0] + ca.cos(t)], [0.0], 2 * np.pi)
    forced = PeriodicOrbitProblem(lambda t, x, p: [-100 * x[0] + ca.cos(t)], [0.0], 2 * np.pi,
                                  integrator_options={"linear_multistep_method": "adams"})
    assert slow._integ.options["linear_multistep_method"] == "adams"
    assert stiff._integ.options["linear_multistep_method"] == "bdf"
    assert forced._integ.options["linear_multistep_method"] == "adams"
    exact = 100 / (100 ** 2 + 1)  # x = (100 cos t + sin t) / (100² + 1)
    for problem in (stiff, forced):
        # ‖G‖∞ ≤ tol = 1e-10 with |∂G/∂x0| = |Ψ - 1| ≈ 1 bounds the error of x0 by tol
        assert abs(problem.solve().x0[0] - exact) < 1e-10
