"""The averaged (fixed-point) LTI model of flight-model §11, and the cycle mean of A(t)."""

import control
import numpy as np
import pytest

import periodic_flight as pf
from periodic_flight.flight import AveragedDerivatives, averaged_derivatives, averaged_model
from periodic_flight.flight._functions import aero_loads_function, kink_times, trim_parameters


@pytest.fixture(scope="module")
def averaged(dronefly_model, dronefly_hover):
    return averaged_model(dronefly_model, dronefly_hover)


def _mean_loads(model, hover, x):
    """Cycle mean of the loads with the body held at x: composite Gauss-Legendre, fine panels."""
    loads = aero_loads_function(model)
    p0 = trim_parameters(hover)
    c, b = np.polynomial.legendre.leggauss(16)
    edges = np.unique(np.concatenate([np.linspace(0.0, 1.0, 401), kink_times(model), [1.0]]))
    h = np.diff(edges)
    t = ((edges[:-1] + edges[1:])[:, None] / 2 + h[:, None] / 2 * c[None, :]).ravel()
    w = (h[:, None] / 2 * b[None, :]).ravel()
    values = np.array(loads.map(t.size)(t[None, :], np.tile(np.asarray(x)[:, None], t.size),
                                        np.tile(p0[:, None], t.size)))
    return values @ w


def test_layout(averaged, dronefly_model):
    A = averaged.A
    g = dronefly_model.scales.gravity_nd
    assert isinstance(averaged, control.StateSpace)
    assert averaged.state_labels == ["u", "w", "q", "theta"]
    assert averaged.input_labels == ["dPhi", "dphi_bar", "dalpha_d", "dalpha_u"]
    assert A[0, 3] == -g                      # gravity: theta -> u
    assert A[1, 3] == 0.0 and A[2, 3] == 0.0
    assert list(A[3]) == [0.0, 0.0, 1.0, 0.0]   # theta' = q
    assert np.all(averaged.B[3] == 0.0)
    d = averaged.derivatives
    assert isinstance(d, AveragedDerivatives)
    assert A[:3, :3] == pytest.approx(d.state_derivatives[:, :3]
                                      / np.array([d.mass, d.mass, d.pitch_inertia])[:, None])
    # physics of hover (not the paper's numbers): M_u > 0 (nose-up moment with forward speed),
    # damping in u and w, pitch damping M_q < 0
    assert A[2, 0] > 0 and A[0, 0] < 0 and A[1, 1] < 0 and A[2, 2] < 0
    assert "averaged_fixed_point" in averaged.name


def test_derivatives_against_finite_differences_of_the_mean(dronefly_model, dronefly_hover,
                                                            averaged):
    """Two algorithms: mean of AD derivatives vs central differences of the mean loads.

    Measured: the u column agrees to ~1e-9 (smooth); in w and q the mean loads are only C¹ at
    the fixed point (each blade element's velocity vanishes at the reversals), so the central
    differences converge at about first order (w column: 1.1e-2, 2.5e-3, 3.2e-4 for
    h = 1e-3, 1e-4, 1e-5).
    """
    d = averaged.derivatives

    def central(j, h):
        e = np.zeros(4)
        e[j] = h
        return (_mean_loads(dronefly_model, dronefly_hover, e)
                - _mean_loads(dronefly_model, dronefly_hover, -e)) / (2 * h)

    assert d.state_derivatives[:, 0] == pytest.approx(central(0, 1e-4), rel=1e-6, abs=1e-8)
    errors = {h: np.abs(np.column_stack([central(j, h) for j in (1, 2)])
                        - d.state_derivatives[:, 1:3]).max() for h in (1e-4, 1e-5)}
    assert errors[1e-5] < 1e-3 and errors[1e-4] / errors[1e-5] > 4
    assert np.all(d.state_derivatives[:, 3] == 0.0)


def test_force_imbalance_reported(dronefly_model, dronefly_hover, averaged):
    d = averaged.derivatives
    mean = _mean_loads(dronefly_model, dronefly_hover, np.zeros(4))
    assert d.mean_loads == pytest.approx(mean, rel=1e-6, abs=1e-9)
    assert d.weight == pytest.approx(dronefly_model.scales.weight_nd)
    assert d.imbalance[1] == pytest.approx(mean[1] + d.weight)
    # dronefly: the fixed point nearly balances (small body oscillation), but not exactly
    assert np.abs(d.relative_imbalance).max() < 0.05
    assert np.abs(d.imbalance).max() > 0
    assert "imbalance" in repr(d)


def test_pitch_inertia_includes_the_wings(dronefly_model, averaged):
    sc = dronefly_model.scales
    body = dronefly_model.insect.body.pitch_inertia / sc.inertia
    assert averaged.derivatives.pitch_inertia > body
    assert averaged.derivatives.pitch_inertia < 1.5 * body


def test_distinct_from_cycle_mean_of_A(dronefly_model, dronefly_hover, averaged):
    """pf.average(ltp) (cycle mean of A(t) on the orbit) is the other LTI approximation."""
    ltp = pf.flight.linearize(dronefly_model, dronefly_hover, inputs=())
    cycle_mean = pf.average(ltp)
    assert not np.allclose(cycle_mean.A, averaged.A, rtol=1e-6, atol=0)
    # for the dronefly both are close (small intra-cycle body oscillation)
    assert cycle_mean.A == pytest.approx(averaged.A, abs=2e-3)
    # the cycle mean keeps small gravity couplings the fixed point drops
    assert averaged.A[2, 3] == 0.0


def test_inputs_selection(dronefly_model, dronefly_hover):
    d = averaged_derivatives(dronefly_model, dronefly_hover, inputs=("dalpha_d",))
    assert d.inputs == ("alpha_d",) and d.input_derivatives.shape == (3, 1)
    sys = d.statespace()
    assert sys.input_labels == ["dalpha_d"]
    # more angle of attack in the downstroke: more lift, i.e. more negative Z
    assert d.input_derivatives[1, 0] < 0


def test_fixed_point_rule_resolves_a_feature_at_the_reversal(dronefly_model):
    """The graded rule against analytic integrals: smooth, and a sign smoothed at scale ε."""
    from periodic_flight._quadrature import graded_rule

    t, w = graded_rule(kink_times(dronefly_model))
    assert np.all((t > 0) & (t < 1)) and np.all(w > 0)
    assert w.sum() == pytest.approx(1.0, rel=1e-14)
    assert w @ np.cos(2 * np.pi * t) ** 2 == pytest.approx(0.5, rel=1e-13)
    for eps in (1e-4, 1e-7, 1e-9):
        # t (t - ½) / ((t - ½)² + ε²)^½: the smoothed sign of the velocity at the reversal
        exact = 0.5 * np.hypot(0.5, eps) - eps ** 2 * np.arcsinh(0.5 / eps)
        assert w @ (t * (t - 0.5) / np.hypot(t - 0.5, eps)) == pytest.approx(exact, rel=1e-13)


def test_fixed_point_means_against_adaptive_quadrature(dronefly_model, dronefly_hover, averaged):
    """Second method: the adaptive (8/16-node) quadrature of the same integrand."""
    from periodic_flight.flight._averaged import _fixed_point_parts
    from periodic_flight.flight._functions import AlongOrbit

    d = averaged.derivatives
    parts = _fixed_point_parts(dronefly_model, (3, 2, 0, 1))
    breaks = kink_times(dronefly_model)
    along = AlongOrbit(parts, lambda ts: np.zeros((4,) + np.shape(ts)),
                        trim_parameters(dronefly_hover), (3, 10), breaks)
    mean = along.mean(breakpoints=breaks)
    scale = np.abs(mean).max()
    assert np.abs(d.state_derivatives - mean[:, :4]).max() < 1e-11 * scale
    assert np.abs(d.input_derivatives - mean[:, 4:8]).max() < 1e-11 * scale
    assert d.mean_loads == pytest.approx(mean[:, 8], rel=1e-10)
    # without the grading (16 uniform panels of 12 nodes, split at the kinks) it is not
    plain = pf.PeriodicMatrix.mean(along, breakpoints=breaks)
    assert np.abs(plain - mean).max() > 1e-7 * scale


def test_other_aerodynamic_models_use_the_adaptive_quadrature(dronefly_model, dronefly_hover,
                                                              averaged):
    """A wrapped QuasiSteady (no ``breakpoints`` declared) takes the adaptive route: same."""
    from dataclasses import dataclass

    from periodic_flight.aero import AeroModel
    from periodic_flight.flight import FlightModel

    @dataclass(frozen=True, eq=False)
    class Wrapped(AeroModel):
        base: AeroModel
        symbolic = True

        def loads(self, wing, t, x, xdot=None):
            return self.base.loads(wing, t, x, xdot)

    model = FlightModel(dronefly_model.insect, Wrapped(dronefly_model.aero))
    d, ref = averaged_derivatives(model, dronefly_hover), averaged.derivatives
    scale = np.abs(ref.state_derivatives).max()
    assert np.abs(d.state_derivatives - ref.state_derivatives).max() < 1e-11 * scale
    assert d.input_derivatives == pytest.approx(ref.input_derivatives, rel=1e-9, abs=1e-12)
    assert d.mean_loads == pytest.approx(ref.mean_loads, rel=1e-10)
    assert d.pitch_inertia == pytest.approx(ref.pitch_inertia, rel=1e-13)
