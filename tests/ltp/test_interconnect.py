"""Closures stay LTP: python-control's arithmetic and interconnect give LTPSystem results."""

import control as ct
import numpy as np
import pytest

import periodic_flight as pf
from periodic_flight.ltp import FourierMatrix

from .systems import mathieu_A

T = np.pi


def plant():
    return pf.ltp(mathieu_A(1.0, 0.4, c=0.05), [[0.0], [1.0]], [[1.0, 0.0]], period=T,
                  states=["x", "v"], inputs="F", outputs="pos", name="P")


def controller():
    return ct.ss([[-1.0]], [[1.0]], [[2.0]], [[0.5]], inputs="pos", outputs="F", name="K")


def closed_loop_A(t, sign=-1.0):
    """x, v, k with k' = -k + pos, F = sign (2k + 0.5 pos): the loop by hand."""
    a = mathieu_A(1.0, 0.4, c=0.05)(t)
    return np.array([[0.0, 1.0, 0.0],
                     [a[1, 0] + sign * 0.5, a[1, 1], sign * 2.0],
                     [1.0, 0.0, -1.0]])


def test_feedback_is_ltp_with_names_and_the_hand_built_loop():
    P, K = plant(), controller()
    cl = ct.feedback(P, K)
    assert isinstance(cl, pf.LTPSystem)
    assert cl.input_labels == ["F"] and cl.output_labels == ["pos"]
    assert cl.state_labels == ["x", "v", "K_x[0]"]
    for t in (0.0, 0.4, 2.1):
        np.testing.assert_allclose(cl.A(t), closed_loop_A(t), atol=1e-14)
    ref = pf.floquet(pf.ltp(closed_loop_A, period=T)).exponents
    np.testing.assert_allclose(pf.floquet(cl).exponents, ref, atol=1e-11)
    # and the response of the closed loop is python-control's own simulation of its loop
    t = np.linspace(0, T, 11)
    ic = ct.interconnect([P, K], inplist=["F"], outlist=["pos"], connections=[
        ["P.F", "-K.F"], ["K.pos", "P.pos"]])
    with pytest.warns(pf.LTPSimulationWarning):
        sim = ct.input_output_response(ic, t, np.sin(t), [0.1, 0, 0],
                                       solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-11))
    exact = pf.forced_response(cl, t, np.sin(t), [0.1, 0, 0])
    np.testing.assert_allclose(exact.outputs, sim.outputs, atol=1e-7)


@pytest.mark.parametrize("make", [
    lambda P, G: P * G, lambda P, G: G * P, lambda P, G: P + G, lambda P, G: G + P,
    lambda P, G: P - G, lambda P, G: G - P, lambda P, G: ct.series(G, P),
    lambda P, G: ct.parallel(P, G), lambda P, G: -P, lambda P, G: ct.feedback(P, G, sign=1),
])
def test_operations_with_lti_equal_python_controls_own(make):
    # an LTI plant wrapped as LTP: every closure must be python-control's LTI closure
    Gp = ct.ss([[-0.5, 1.0], [-2.0, -0.3]], [[0.0], [1.0]], [[1.0, 0.2]], [[0.0]])
    G = ct.ss([[-3.0]], [[1.0]], [[2.0]], [[0.3]])
    P = pf.ltp(Gp, period=1.7)
    ours, ref = make(P, G), make(Gp, G)
    assert isinstance(ours, pf.LTPSystem)
    w = np.array([0.3, 1.1, 4.0])
    np.testing.assert_allclose(ours.frequency_response(w).frdata, ref(1j * w).reshape(
        ours.frequency_response(w).frdata.shape), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(np.sort_complex(ref.poles()), np.sort_complex(
        pf.floquet(ours, branch=ref.poles()).exponents), atol=1e-10)


def test_transfer_function_and_static_gains():
    P = plant()
    cl_tf = ct.feedback(P, ct.tf([2.0], [1.0, 1.0]))
    assert isinstance(cl_tf, pf.LTPSystem) and cl_tf.nstates == 3
    cl_k = ct.feedback(P, 3.0)
    assert cl_k.nstates == 2 and cl_k.input_labels == ["F"] and cl_k.output_labels == ["pos"]
    np.testing.assert_allclose(cl_k.A(0.3), P.A(0.3) - 3.0 * np.array([[0, 0], [1, 0]]),
                               atol=1e-14)
    assert (2.0 * P).output_labels == ["pos"] and (P * 2.0).input_labels == ["F"]
    np.testing.assert_allclose((P / 4.0).D(0.2), 0.0)
    np.testing.assert_allclose((P / 4.0).B(0.2), P.B(0.2) / 4.0)
    np.testing.assert_allclose((P + 0.5).D(0.1), [[0.5]])


def test_fourier_parts_stay_fourier_exactly():
    A = FourierMatrix([[[0, 0], [0.4, 0]], [[0, 1], [-1, -0.1]], [[0, 0], [0.4, 0]]], T)
    P = pf.ltp(A, [[0.0], [1.0]], [[1.0, 0.0]], period=T)
    cl = ct.feedback(P, 2.5)
    assert isinstance(cl.A, FourierMatrix)
    t = np.linspace(0, T, 7)
    np.testing.assert_allclose(cl.A(t), A(t) - 2.5 * np.array([[0, 0], [1, 0]]), atol=1e-14)


def test_ltp_in_the_loop_with_commensurate_period():
    P = plant()
    Q = pf.ltp(lambda t: [[-2.0 + np.cos(3 * t)]], [[1.0]], [[1.0]], period=2 * np.pi / 3,
               inputs="pos", outputs="F")
    cl = ct.feedback(P, Q)
    assert cl.period == pytest.approx(2 * np.pi)  # lcm of π and 2π/3
    A = lambda t: np.block([[mathieu_A(1.0, 0.4, c=0.05)(t) - np.zeros((2, 2)),  # noqa: E731
                             np.array([[0.0], [-1.0]])],
                            [np.array([[1.0, 0.0]]), np.array([[-2.0 + np.cos(3 * t)]])]])
    np.testing.assert_allclose(pf.floquet(cl).exponents,
                               pf.floquet(pf.ltp(A, period=2 * np.pi)).exponents, atol=1e-10)
    with pytest.raises(ValueError, match="not commensurate"):
        ct.feedback(P, pf.ltp([[-1.0]], [[1.0]], [[1.0]], period=np.sqrt(2)))


def test_ltp_of_interconnect_and_analyses_on_closed_loops():
    P, K = plant(), controller()
    ic = ct.interconnect([P, K], inputs=[], outputs=["pos"], name="cl")
    assert type(ic).__name__ == "InterconnectedSystem"
    cl = pf.ltp(ic)
    assert cl.name == "cl" and cl.state_labels == list(ic.state_labels)
    # the closure of a closure, and the analyses that used to refuse it
    loop = ct.feedback(P, K)
    assert isinstance(ct.feedback(loop, 0.2), pf.LTPSystem)
    pf.floquet(ic)  # an InterconnectedSystem of LTP/LTI parts is converted on the way in
    H = pf.harmonic_transfer(loop, [0.5, 2.0], harmonics=1)
    assert H.blocks.shape == (3, 3, 1, 1, 2)
    stable = ct.feedback(P, 2.0)  # u = -2x stabilises the Mathieu plant
    assert stable.is_stable()
    assert np.isfinite(pf.h2_norm(ct.feedback(stable, 0.0) * ct.tf([1], [1, 1])))
    res = pf.periodic_lqr(loop, np.eye(3), [[1.0]])
    assert np.all(res.exponents.real < 0)


def test_lti_first_operand_and_interconnect_of_lti_only():
    P, K = plant(), controller()
    # python-control's StateSpace.feedback returns a general InterconnectedSystem: pf.ltp
    ic = ct.feedback(K, P)
    assert not isinstance(ic, pf.LTPSystem)
    assert isinstance(pf.ltp(ic), pf.LTPSystem)
    # an interconnection of LTI parts only needs the period it is wanted with
    G = ct.ss([[-2.0]], [[1.0]], [[1.0]], [[0.0]], inputs="F", outputs="pos")
    lti_ic = ct.NonlinearIOSystem.feedback(K, G)
    with pytest.raises(ValueError, match="every part is time-invariant"):
        pf.ltp(lti_ic)
    wrapped = pf.ltp(lti_ic, period=2.0)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(wrapped.A(0.3))),
                               np.sort(ct.feedback(K, G).poles()), atol=1e-12)


def test_lti_first_feedback_is_python_controls_interconnection_named_by_keywords():
    """ct.feedback(K, P) dispatches on K (StateSpace.feedback): a general
    InterconnectedSystem with numbered signals. Names come from ct.feedback's keywords; pf.ltp
    and the analyses take it; its exponents are those of ct.feedback(P, K) (the same loop)."""
    P, K = plant(), controller()
    ic = ct.feedback(K, P)
    assert type(ic) is ct.InterconnectedSystem and ic.input_labels == ["u[0]"]
    named = ct.feedback(K, P, inputs=["pos_ref"], outputs=["F"])
    assert named.input_labels == ["pos_ref"] and named.output_labels == ["F"]
    converted = pf.ltp(named)
    assert isinstance(converted, pf.LTPSystem) and converted.input_labels == ["pos_ref"]
    ref = np.sort_complex(pf.floquet(ct.feedback(P, K)).exponents)
    for loop in (ic, converted):
        assert np.abs(np.sort_complex(pf.floquet(loop).exponents) - ref).max() < 1e-9


def test_parts_that_are_neither_ltp_nor_lti():
    P = plant()
    nl = ct.nlsys(lambda t, x, u, params: -x + u ** 3, None, inputs="pos", outputs="F",
                  states=1)
    ic = ct.feedback(P, nl)  # python-control's general result, not an LTP system
    assert not isinstance(ic, pf.LTPSystem)
    with pytest.raises(TypeError, match="neither LTP nor LTI"):
        pf.ltp(ic)
    with pytest.raises(TypeError, match="expected an LTPSystem"):
        pf.floquet(ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]))


def test_algebraic_loop_is_refused():
    P = pf.ltp([[-1.0]], [[1.0]], [[1.0]], [[1.0]], period=1.0)
    with pytest.raises(ValueError, match="algebraic loop"):
        ct.feedback(P, 1.0, sign=1).A(0.3)
