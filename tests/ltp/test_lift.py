import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import periodic_flight as pf
from periodic_flight.ltp import lift


def plant():
    A = lambda t: np.array([[0.0, 1.0], [-(2.0 + 0.8 * np.cos(t)), -0.3]])  # noqa: E731
    B = lambda t: np.array([[0.0], [1.0 + 0.4 * np.sin(t)]])  # noqa: E731
    C = lambda t: np.array([[1.0, 0.2 * np.cos(t)]])  # noqa: E731
    return pf.ltp(A, B, C, [[0.1]], period=2 * np.pi, states=["q", "v"], inputs="F",
                  outputs="z", name="osc")


def test_lift_matches_simulation_with_zoh_inputs():
    sys = plant()
    N, periods = 6, 2
    T = sys.period
    h = T / N
    L = lift(sys, samples=N)
    assert L.dt == T and L.nstates == 2 and L.ninputs == N and L.noutputs == N
    assert L.input_labels[:2] == ["F@0", "F@1"] and L.output_labels[-1] == "z@5"
    assert L.state_labels == ["q", "v"]
    rng = np.random.default_rng(0)
    u = rng.standard_normal(N * periods)
    x = np.array([0.5, -0.2])
    ys, xs = [], []
    for k in range(N * periods):
        t0 = k * h
        ys.append((sys.C(t0) @ x + sys.D(t0)[:, 0] * u[k])[0])
        sol = solve_ivp(lambda t, x: sys.A(t) @ x + sys.B(t)[:, 0] * u[k], (t0, t0 + h), x,
                        rtol=1e-12, atol=1e-14, method="DOP853")
        x = sol.y[:, -1]
        if (k + 1) % N == 0:
            xs.append(x)
    resp = control.forced_response(L, np.arange(periods + 1) * T,
                                   np.column_stack([u.reshape(periods, N).T, np.zeros(N)]),
                                   X0=[0.5, -0.2])
    np.testing.assert_allclose(resp.outputs[:, :periods].T.ravel(), ys, atol=1e-9)
    np.testing.assert_allclose(resp.states[:, 1:].T, xs, atol=1e-9)


def test_lift_state_matrix_is_monodromy():
    sys = plant()
    L = lift(sys, samples=3)
    np.testing.assert_allclose(L.A, pf.monodromy(sys), atol=1e-12)
    def by_imag(v):  # a conjugate pair: sort_complex would order by real parts equal to 1e-17
        return v[np.argsort(v.imag)]

    nu = by_imag(np.linalg.eigvals(L.A))
    np.testing.assert_allclose(nu, by_imag(pf.floquet(sys).multipliers), atol=1e-12)


def test_lift_of_lti_is_lifted_zoh_discretisation():
    A = np.array([[-0.5, 1.0], [-1.0, -0.2]])
    B = np.array([[0.0, 1.0], [1.0, 0.0]])
    C = np.array([[1.0, 0.0]])
    N, T = 4, 2.0
    L = lift(pf.ltp(A, B, C, period=T), samples=N)
    d = control.sample_system(control.ss(A, B, C, 0), T / N, method="zoh")
    Ad, Bd = d.A, d.B
    np.testing.assert_allclose(L.A, np.linalg.matrix_power(Ad, N), atol=1e-13)
    for k in range(N):
        np.testing.assert_allclose(L.B[:, 2 * k:2 * k + 2],
                                   np.linalg.matrix_power(Ad, N - 1 - k) @ Bd, atol=1e-13)
        np.testing.assert_allclose(L.C[k:k + 1], C @ np.linalg.matrix_power(Ad, k), atol=1e-13)
    np.testing.assert_allclose(L.D[3:4, 4:6], C @ Bd, atol=1e-13)
    np.testing.assert_allclose(L.D[3:4, 2:4], C @ Ad @ Bd, atol=1e-13)
    assert np.all(L.D[0:1] == 0)


@pytest.mark.parametrize("samples", [0, -1, 2.5, "4"])
def test_lift_bad_samples(samples):
    with pytest.raises(ValueError, match="samples: expected a positive integer"):
        lift(plant(), samples=samples)


def test_lift_rejects_statespace():
    with pytest.raises(TypeError, match="sys: expected an LTPSystem"):
        lift(control.ss([[-1]], [[1]], [[1]], 0), samples=2)
