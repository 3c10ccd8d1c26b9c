"""The pieces of examples/hover_control.py on small plants, against python-control and the
exact LTP responses (the hawkmoth run itself is the example's)."""

import importlib.util
import sys
from pathlib import Path

import control as ct
import numpy as np
import pytest

import periodic_flight as pf

_PATH = Path(__file__).resolve().parents[1] / "examples" / "hover_control.py"


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("hover_control_example", _PATH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclass looks itself up there
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        del sys.modules[spec.name]


def _pumped():
    """An unstable pumped oscillator with a periodic actuator, period π."""
    return pf.ltp(lambda t: [[0.0, 1.0], [-(1.0 + 1.5 * np.cos(2 * t)), 0.05]],
                  lambda t: [[0.0], [1.0 + 0.5 * np.sin(2 * t)]], period=np.pi,
                  states=["q", "v"], inputs="F")


def test_lifted_lqr_of_an_lti_plant_is_dlqr_of_its_zoh_model(example):
    G = ct.ss([[0.0, 1.0], [2.0, -0.3]], [[0.0], [1.0]], np.eye(2), 0)
    T = 0.7
    Q, R = np.diag([1.0, 0.3]), np.eye(1)
    K, rho, _ = example.lifted_lqr(pf.ltp(G, period=T), Q, R)
    Gd = ct.sample_system(G, T, method="zoh")
    K_ref, _, E_ref = ct.dlqr(Gd.A, Gd.B, Q * T, R * T)
    assert np.abs(K - K_ref).max() < 1e-8 * np.abs(K_ref).max()
    assert np.abs(np.sort_complex(np.exp(rho * T)) - np.sort_complex(E_ref)).max() < 1e-9


def test_lifted_lqr_exponents_are_those_of_the_simulated_sampled_data_loop(example):
    """Ψ − ΓK_d against the held loop simulated period by period (pf.forced_response)."""
    plant = _pumped()
    assert not plant.is_stable()
    K, rho, _ = example.lifted_lqr(plant, np.eye(2), np.eye(1))
    T = plant.period
    t = np.linspace(0.0, T, 41)

    def run(tk, U, xk):
        return pf.forced_response(plant, tk, U, xk).states

    M = np.column_stack([example._held(run, K, T, t, e)[0][:, -1] for e in np.eye(2)])
    nu = np.sort_complex(np.linalg.eigvals(M))
    assert np.abs(nu - np.sort_complex(np.exp(rho * T))).max() < 1e-9
    assert np.all(rho.real < 0)


def test_simulated_cost_of_an_lqr_loop_is_the_riccati_cost(example):
    """J of cost_row over a long horizon → x0ᵀ S x0 of control.lqr (LTI plant as LTP)."""
    A = [[0.0, 1.0, 0, 0], [2.0, -0.3, 0, 0], [0, 0, -1.0, 1.0], [0, 0, 0, -2.0]]
    G = ct.ss(A, [[0.0], [1.0], [0.0], [1.0]], np.eye(4), 0)
    Q, R = np.diag([1.0, 0.3, 0.5, 2.0]), np.eye(1)
    K, S, _ = ct.lqr(G, Q, R)
    plant = pf.ltp(G, period=1.0)
    design = example.Design("lqr", example.constant_gain(K), False, np.zeros(4),
                            loop=ct.feedback(plant, K))
    t = np.linspace(0.0, 30.0, 6001)
    x0 = np.array([1.0, -0.5, 0.3, 0.2])
    x, u = example.simulate_ltp(plant, design, t, x0)
    row = example.cost_row(t, x, u, Q=Q, R=R)
    # the trapezoid rule on steps of 0.005: measured 2.1e-5 relative
    assert row["J"] == pytest.approx(x0 @ S @ x0, rel=1e-4)
    assert row["effort"] == pytest.approx(float(np.trapezoid((u * u)[0], t)), rel=1e-12)
