"""The abilities AeroModel declares, and their working defaults."""

import pickle
from concurrent.futures import ThreadPoolExecutor

import casadi as ca
import numpy as np
import pytest

from periodic_flight.aero import (
    AeroModel,
    BetaPlanform,
    NoAerodynamics,
    QuasiSteady,
    Tabulated,
    WingMotion,
    check_loads,
    delta_vector,
)

K = np.array([[-0.3, 0.1, 0.02], [0.05, -0.4, 0.01], [0.002, -0.01, -0.003]])


class Linear(AeroModel):
    """L = K (u, w, q) + (sin 2πt/T, cos 2πt/T, 0): central differences are exact."""

    def loads(self, wing, t, x, xdot=None):
        s = 2 * np.pi * t / wing.period
        return ca.DM(K) @ x[0:3] + ca.vertcat(ca.sin(s), ca.cos(s), 0)


def _wing():
    def rotation(t):
        return ca.DM.eye(3) + 0 * t

    return WingMotion(planform=BetaPlanform(0.01, 0.003, 0.55), hinge=(0.0, 0.0, 0.0),
                      pitch_axis=0.25, rotation=rotation, period=0.02)


def test_declared_names_and_defaults():
    assert QuasiSteady.name == "quasi-steady" and QuasiSteady().symbolic
    assert Tabulated.name == "tabulated" and NoAerodynamics.name == "none"
    assert Linear.name == "Linear" and "Linear" in Linear.description
    m = Linear()
    assert not m.memory and m.periodic_flow(_wing(), [0.0], [[0, 0, 0, 0]]) is None
    assert m.coupled_flow(_wing(), (0, 0, 0)) is None and m.breakpoints(_wing()) is None
    assert QuasiSteady().breakpoints(_wing()) == ()


def test_a_model_must_implement_its_path():
    with pytest.raises(TypeError, match="must implement loads"):
        type("NoLoads", (AeroModel,), {})
    with pytest.raises(TypeError, match="must implement loads_numeric"):
        type("NoNumeric", (AeroModel,), {"symbolic": False})
    numeric = type("Numeric", (AeroModel,), {"symbolic": False,
                                             "loads_numeric": lambda self, *a: None})
    with pytest.raises(TypeError, match="Numeric is numeric"):
        numeric().loads(_wing(), 0.0, ca.SX.zeros(4))


def test_loads_many_one_by_one_or_through_an_executor():
    m, wing = Linear(), _wing()
    t = np.linspace(0.0, 0.02, 5, endpoint=False)
    calls = [(wing, t, np.full((5, 4), v)) for v in (0.0, 0.5)]
    serial = m.loads_many(calls)
    with ThreadPoolExecutor(2) as pool:
        pooled = m.loads_many(calls, executor=pool)
    for a, b, call in zip(serial, pooled, calls):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, m.loads_numeric(*call))


def test_default_tabulate_is_exact_on_a_linear_model():
    m, wing = Linear(), _wing()
    phase = np.arange(16) / 16
    orbit = np.column_stack([0.1 * np.cos(2 * np.pi * phase), 0.2 + 0 * phase,
                             np.sin(2 * np.pi * phase)])
    tab = m.tabulate(wing, phase, orbit, {"u": 0.01, "w": 0.02, "q": 0.5})
    assert isinstance(tab, Tabulated) and tab.period == wing.period
    np.testing.assert_allclose(tab.derivatives, np.broadcast_to(K, (16, 3, 3)), atol=1e-13)
    s = 2 * np.pi * phase
    want = orbit @ K.T + np.column_stack([np.sin(s), np.cos(s), 0 * s])
    np.testing.assert_allclose(tab.orbit_loads, want, atol=1e-13)
    # the table reproduces the model off the orbit (it is linear)
    x = np.column_stack([orbit + 0.3, 0 * phase])
    np.testing.assert_allclose(tab.loads_numeric(wing, phase * wing.period, x),
                               m.loads_numeric(wing, phase * wing.period, x), atol=1e-12)


def test_checks_name_the_fix():
    assert delta_vector([1, 2, 3]).tolist() == [1.0, 2.0, 3.0]
    for bad in (0.0, -1.0, [1, 2], {"u": 1.0}, "x"):
        with pytest.raises(ValueError, match="delta"):
            delta_vector(bad)
    with pytest.raises(ValueError, match="mine returned loads of shape"):
        check_loads(np.zeros((3, 2)), 3, "mine")
    with pytest.raises(ValueError, match="non-finite"):
        check_loads([[np.nan, 0.0, 0.0]], 1, "mine")


def test_a_model_pickles_without_its_memo():
    qs, wing = QuasiSteady(n_span=4), _wing()
    qs.loads_numeric(wing, [0.0], [[0.0, 0.0, 0.0, 0.0]])  # fills the memo (CasADi, closures)
    again = pickle.loads(pickle.dumps(qs))
    assert again.n_span == 4 and "_memo" not in vars(again)
