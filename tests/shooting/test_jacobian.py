"""The CVODES Newton Jacobian (variational equations) against central differences of G."""

import casadi as ca
import numpy as np
import pytest

from periodic_flight.shooting import PeriodicOrbitProblem, find_periodic_orbit

from .systems import DUFFING_T, HOVER_MEANS, HOVER_STATES, duffing, hover


def forced_duffing(t, x, p):
    """Duffing with a free forcing amplitude F (fixed by a point condition)."""
    return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + p["F"] * ca.cos(1.2 * t)]


def central_difference(problem, z, c, step=1e-4):
    """∂G/∂z by central differences of the residual function (G only, no derivatives)."""
    def G(v):
        return np.array(problem._residual(v, c)[0], dtype=float).ravel()

    columns = []
    for j in range(z.size):
        e = np.zeros_like(z)
        e[j] = step * max(1.0, abs(z[j]))
        columns.append((G(z + e) - G(z - e)) / (2 * e[j]))
    return np.column_stack(columns)


def assert_jacobian_matches(problem, z, c=np.zeros(0)):
    G, J = (np.array(v, dtype=float) for v in problem._newton(z, c))
    np.testing.assert_allclose(G.ravel(), np.array(problem._residual(z, c)[0]).ravel(),
                               atol=1e-14)
    # the variational J (jacobian_tol 1e-8) and the difference quotient (truncation
    # ~h² G''' ≈ 1e-8, integration noise of G ~1e-12 / h ≈ 1e-8) agree to ~1e-7
    np.testing.assert_allclose(J, central_difference(problem, z, c), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(np.array(problem._jacobian(z, c)), J, atol=1e-14)
    return J


def _z(problem, rng, scale=0.3):
    """A point off the orbit: integrated nodes from a perturbed guess, perturbed again."""
    z, c = problem._initial(problem.x0 + scale * rng.standard_normal(problem.spec.nx), None,
                            None, None)
    return z + 0.01 * rng.standard_normal(z.size), c


@pytest.mark.parametrize("method", ["single", "multiple"])
def test_duffing_jacobian_equals_central_differences(method):
    rng = np.random.default_rng(1)
    problem = PeriodicOrbitProblem(duffing, [0.1, 0.0], DUFFING_T, method=method, segments=4)
    z, c = _z(problem, rng)
    J = assert_jacobian_matches(problem, z, c)
    if method == "multiple":  # the structure of multiple shooting: -I right of each block
        nx = 2
        np.testing.assert_array_equal(J[0:2, 2:4], -np.eye(nx))
        np.testing.assert_array_equal(J[6:8, 0:2], -np.eye(nx))
        np.testing.assert_array_equal(J[0:2, 4:8], 0.0)


@pytest.mark.parametrize("method", ["single", "multiple"])
def test_point_condition_and_free_parameter_rows(method):
    # free F fixed by the point condition x(0) = 0.2: a parameter column and a point row
    rng = np.random.default_rng(2)
    problem = PeriodicOrbitProblem(forced_duffing, [0.1, 0.0], DUFFING_T, params={"F": 0.3},
                                   point_conditions=[lambda x, p: x[0] - 0.2], method=method,
                                   segments=3)
    z, c = _z(problem, rng)
    J = assert_jacobian_matches(problem, z, c)
    np.testing.assert_array_equal(J[-1], np.r_[1.0, np.zeros(z.size - 1)])  # ∂(x0 - 0.2)/∂z
    orbit = problem.solve()
    assert abs(orbit.x0[0] - 0.2) < 1e-12 and orbit.residual <= 1e-10


@pytest.mark.parametrize("method", ["single", "multiple"])
def test_mean_condition_rows(method):
    # a period T ≠ 1 and a free parameter: the rows (1/T) Σ_k ∂q_k/∂(x_k, F)
    rng = np.random.default_rng(4)
    problem = PeriodicOrbitProblem(forced_duffing, [0.1, 0.0], DUFFING_T, params={"F": 0.3},
                                   mean_conditions=[lambda t, x, p: x[0] ** 2 - 0.05],
                                   method=method, segments=3)
    z, c = _z(problem, rng)
    assert_jacobian_matches(problem, z, c)


@pytest.mark.parametrize("method", ["single", "multiple"])
def test_mean_condition_rows_with_kinks(method):
    # 4 states, 3 free parameters, 3 cycle means; f has kinks at the stroke reversals
    rng = np.random.default_rng(3)
    problem = PeriodicOrbitProblem(hover, np.zeros(4), 1.0,
                                   params={"alpha_d": 0.6, "alpha_u": 0.6, "phi_bar": 0.0},
                                   mean_conditions=list(HOVER_MEANS), names=HOVER_STATES,
                                   method=method, segments=2)
    z, c = _z(problem, rng, scale=0.05)
    assert_jacobian_matches(problem, z, c)


def test_jacobian_tolerance_sets_the_rate_not_the_answer():
    # a Jacobian integrated 1000 times more loosely converges to the same orbit
    default = find_periodic_orbit(duffing, [0.1, 0.0], DUFFING_T)
    loose = find_periodic_orbit(duffing, [0.1, 0.0], DUFFING_T,
                                integrator_options={"jacobian_tol": 1e-5})
    np.testing.assert_allclose(loose.x0, default.x0, atol=1e-10)
    np.testing.assert_allclose(loose.multipliers, default.multipliers, atol=1e-10)
    assert loose.residual <= 1e-10
    problem = PeriodicOrbitProblem(duffing, [0.1, 0.0], DUFFING_T,
                                   integrator_options={"jacobian_tol": 1e-5})
    z, c = problem._initial(None, None, None, None)
    J_loose = np.array(problem._jacobian(z, c))
    J_fd = central_difference(problem, z, c)
    assert 1e-9 < np.max(np.abs(J_loose - J_fd)) < 1e-3  # the option reaches CVODES


def test_bad_jacobian_tolerance_names_the_option():
    with pytest.raises(ValueError, match=r"integrator_options\['jacobian_tol'\]"):
        PeriodicOrbitProblem(duffing, [0.1, 0.0], DUFFING_T,
                             integrator_options={"jacobian_tol": 0.0})
    with pytest.raises(ValueError, match="unknown option"):
        PeriodicOrbitProblem(duffing, [0.1, 0.0], DUFFING_T, integrator="rk",
                             integrator_options={"jacobian_tol": 1e-8})


@pytest.mark.parametrize("method", ["single", "multiple"])
def test_symbolic_G_for_ipopt_differentiates_by_the_chain_rule(method):
    # _G_sym (ipopt, the nearest hover) carries ∂G/∂z and ∂G/∂c from the variational
    # equations: against central differences in z and in the fixed parameter F
    def f(t, x, p):
        return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + p["F"] * ca.cos(1.2 * t) + p["a"]]

    problem = PeriodicOrbitProblem(f, [0.1, 0.0], DUFFING_T, params={"a": 0.0},
                                   fixed={"F": 0.3}, method=method, segments=3,
                                   point_conditions=[lambda x, p: x[0] - 0.2 + 0.1 * p["F"]])
    z, c, G = problem._G_sym
    derivatives = ca.Function("d", [z, c], [ca.jacobian(G, z), ca.jacobian(G, c), G])
    z0, c0 = problem._initial(None, None, None, None)
    Jz, Jc, G0 = (np.array(v, dtype=float) for v in derivatives(z0, c0))
    np.testing.assert_allclose(G0.ravel(), np.array(problem._residual(z0, c0)[0]).ravel(),
                               atol=1e-14)
    np.testing.assert_allclose(Jz, central_difference(problem, z0, c0), atol=1e-7)
    step = 1e-5
    dG = [np.array(problem._residual(z0, c0 + s)[0]).ravel() for s in (step, -step)]
    np.testing.assert_allclose(Jc.ravel(), (dG[0] - dG[1]) / (2 * step), atol=1e-7)
    by_newton = problem.solve(params={"a": 0.1})
    ipopt = PeriodicOrbitProblem(f, [0.1, 0.0], DUFFING_T, params={"a": 0.0},
                                 fixed={"F": 0.3}, method=method, segments=3,
                                 bounds={"a": (-1.0, 1.0)},
                                 point_conditions=[lambda x, p: x[0] - 0.2 + 0.1 * p["F"]]
                                 ).solve()
    assert ipopt.solver == "ipopt"
    np.testing.assert_allclose(ipopt.x0, by_newton.x0, atol=1e-10)
