r"""The classic averaged ("fixed-point") LTI model of flight-model §11, for every model.

The body is held at the fixed point u = w = q = θ = 0 while the wings flap with the trimmed
kinematics; the aerodynamic derivatives are the cycle means of the derivatives of the loads
there, wing inertia is dropped (its cycle mean vanishes) and the rate derivatives are
neglected:

    ẋ = A x + B δp,   A = [[X_u/m, X_w/m, X_q/m, -g],
                           [Z_u/m, Z_w/m, Z_q/m,  0],
                           [M_u/I, M_w/I, M_q/I,  0],
                           [0,     0,     1,      0]],
    X_u = ∫₀¹ ∂X_A/∂u (t, 0, p₀) dt, …,   B = cycle-mean ∂(X_A, Z_A, M_A)/∂p scaled alike,

m the total mass, I the pitch inertia of body and wings about the body centre of mass averaged
over the cycle (units of §5). This is *not* :func:`periodic_flight.average` of the LTP model
(the cycle mean of A(t) along the orbit, which keeps the intra-cycle body oscillation and the
wing inertia): reports name them "averaged (§11)" and "cycle mean of A(t)".

Two routes to the cycle-mean derivatives, chosen by what the model declares: a symbolic model
by AD at the fixed point (one Jacobian in (x, p)), the cycle mean by the graded rule of
:mod:`periodic_flight._quadrature` when the model declares where its loads are not smooth
(``aero.breakpoints``), else adaptively; a numeric model by held-body ±Δ runs, the cycle
means by composite Gauss–Legendre quadrature with a piece per kinematic phase
(:func:`periodic_flight._quadrature.wingbeat_rule`: the runs are sampled at its nodes),

    X_u = (1/2Δu) ∫₀¹ [X_A(t; Δu e_u) - X_A(t; -Δu e_u)] dt,  …,
    X_p = (1/2δ) ∫₀¹ [X_A(t; p₀ + δ e_p) - X_A(t; p₀ - δ e_p)] dt,

the body held on x = ±Δ e_j (a constant history, ẋ = 0 except θ̇ = q); its mass, pitch inertia,
gravity and wings' weight moment are those of the same model with no aerodynamics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import control
import numpy as np

from .._frozen import frozen_array
from .._quadrature import adaptive_mean, graded_rule, wingbeat_rule
from ..aero import NoAerodynamics
from ..aero._delta import central_difference, plus_minus
from ._eom import KINEMATIC_PARAMETERS, STATES, FlightModel
from ._functions import (
    DEFAULT_INPUTS,
    INPUT_NAMES,
    REVERSAL_TIMES,
    AlongOrbit,
    aero_loads_function,
    cached,
    equations,
    input_parameters,
    kink_times,
    trim_parameters,
)
from ._options import NumericOptions
from ._runs import parameter_calls, run_many

__all__ = ["AveragedDerivatives", "averaged_derivatives", "averaged_model"]



@dataclass(frozen=True, repr=False, eq=False)
class AveragedDerivatives:
    """Cycle-mean aerodynamic derivatives at the fixed point and the force balance there.

    All in the units of §5 (forces /½ρU²(2S), moments /½ρU²(2S)c, x = (u/U, w/U, qT, θ)).

    Attributes
    ----------
    insect : str
    state_derivatives : (3, 4) ndarray
        Rows X_A, Z_A, M_A; columns u, w, q, θ (the θ column is zero).
    input_derivatives : (3, m) ndarray
        Cycle-mean derivatives with respect to the ``inputs`` parameters (per rad).
    inputs : tuple of str
        Parameter names of the input columns.
    mass : float
        m*, body and two wings.
    pitch_inertia : float
        Cycle mean of I(t) = I_b + wings' J_O,yy(t) about the body centre of mass.
    gravity : float
        g*.
    mean_loads : (3,) ndarray
        Cycle means of X_A, Z_A, M_A at the fixed point.
    wing_weight_moment : float
        Cycle mean of the wings' weight moment M_G about the body centre of mass.
    imbalance : (3,) ndarray
        (X̄_A, Z̄_A + m g, M̄_A + M̄_G): net mean force and moment at the fixed point, zero for
        an exact balance. The hover orbit balances the loads *along the oscillating orbit*;
        at the fixed point they need not balance (§11).
    """

    insect: str
    state_derivatives: np.ndarray
    input_derivatives: np.ndarray
    inputs: tuple
    mass: float
    pitch_inertia: float
    gravity: float
    mean_loads: np.ndarray
    wing_weight_moment: float
    imbalance: np.ndarray = field(init=False)

    def __post_init__(self):
        for name in ("state_derivatives", "input_derivatives", "mean_loads"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))
        weight = self.mass * self.gravity
        net = self.mean_loads + np.array([0.0, weight, self.wing_weight_moment])
        object.__setattr__(self, "imbalance", frozen_array(net))

    @property
    def weight(self) -> float:
        """m* g*, the weight in force units."""
        return self.mass * self.gravity

    @property
    def relative_imbalance(self) -> np.ndarray:
        """``imbalance / weight`` (the moment per weight × mean chord)."""
        return self.imbalance / self.weight

    @property
    def A(self) -> np.ndarray:
        """(4, 4) system matrix in the layout of §11."""
        scale = np.array([self.mass, self.mass, self.pitch_inertia])[:, None]
        A = np.zeros((4, 4))
        A[:3, :3] = self.state_derivatives[:, :3] / scale
        A[0, 3] = -self.gravity
        A[3, 2] = 1.0
        return A

    @property
    def B(self) -> np.ndarray:
        """(4, m) input matrix: mean load derivatives over (m, m, I); zero θ row."""
        scale = np.array([self.mass, self.mass, self.pitch_inertia])[:, None]
        return np.vstack([self.input_derivatives / scale, np.zeros((1, len(self.inputs)))])

    def statespace(self, *, name: str | None = None) -> control.StateSpace:
        """The averaged model as a :class:`control.StateSpace` (full-state output)."""
        m = len(self.inputs)
        sys = control.StateSpace(
            self.A, self.B, np.eye(4), np.zeros((4, m)), states=list(STATES),
            inputs=[INPUT_NAMES[n] for n in self.inputs], outputs=list(STATES),
            name=name or f"{self.insect}$averaged_fixed_point", remove_useless_states=False)
        sys.derivatives = self
        return sys

    def __repr__(self) -> str:
        rel = ", ".join(f"{v:+.2e}" for v in self.relative_imbalance)
        return (f"AveragedDerivatives({self.insect}: m*={self.mass:.4g}, "
                f"I*={self.pitch_inertia:.4g}, g*={self.gravity:.4g}; "
                f"imbalance/weight (X, Z, M)=({rel}))")


def averaged_derivatives(model: FlightModel, trim, *, inputs=DEFAULT_INPUTS,
                         options: NumericOptions | None = None) -> AveragedDerivatives:
    r"""Cycle-mean aerodynamic derivatives with the body held at the fixed point (§11).

    Parameters
    ----------
    model : FlightModel
        The trimmed model (symbolic or numeric aerodynamics).
    trim : TrimResult
        Supplies the kinematic parameters p₀ (the orbit itself is not used).
    inputs : sequence of str
        Kinematic parameters for the control derivatives.
    options : NumericOptions, optional
        A numeric model: ``delta``, ``parameter_step``, ``nodes``, ``executor`` of the
        held-body runs.

    Returns
    -------
    AveragedDerivatives

    Notes
    -----
    Symbolic: ``∂L/∂x`` and ``∂L/∂p`` by AD at ``(t, x = 0, p₀)`` (one Jacobian in (x, p),
    built once per model), L the aerodynamic loads at zero body acceleration (the rate
    derivatives are neglected, as in the paper); I = ∫ I(t) dt. The wings' weight moment M_G
    enters only the reported imbalance: like §11 the model drops its θ-derivative (−g S̄_z,
    small). Cycle means by :func:`periodic_flight._quadrature.graded_rule` split at the kinks
    of the kinematics and at the model's ``breakpoints`` (the quasi-steady model: with the body
    at rest every element's velocity vanishes exactly at the stroke reversals, where the panels
    are graded), or, for a model that does not declare them, by adaptive Gauss–Legendre
    quadrature (8/16 nodes, panels bisected to a relative 1e-9).

    Numeric: 1 + 6 + 2·len(inputs) held-body runs at the nodes of the wingbeat rule (module
    notes), through the model's ``loads_many`` in one batch.
    """
    names = input_parameters(inputs)
    if not model.aero.symbolic:
        return _by_runs(model, trim, names, options or NumericOptions())
    p0 = trim_parameters(trim)
    cols = tuple(KINEMATIC_PARAMETERS.index(n) for n in names)
    parts = _fixed_point_parts(model, cols)
    breaks = kink_times(model)
    own = model.aero.breakpoints(model.wing_motion(dict(trim.params)))
    if own is not None:  # the loads' kinks are known: a fixed rule graded at the reversals
        t, w = graded_rule(tuple(breaks) + tuple(own), REVERSAL_TIMES)
        mean = np.tensordot(w, parts(t, np.zeros((4, t.size)), p0), axes=(0, 0))
    else:  # features elsewhere (e.g. the nodes of a table in phase): adaptive quadrature
        at_rest = AlongOrbit(parts, lambda ts: np.zeros((4,) + np.shape(ts)), p0,
                             (3, parts.cols), breaks)
        mean = adaptive_mean(at_rest, at_rest.shape, breaks)
    sc = model.scales
    return AveragedDerivatives(
        insect=model.insect.name, state_derivatives=mean[:, :4],
        input_derivatives=mean[:, 4:4 + len(cols)], inputs=tuple(names), mass=sc.mass_nd,
        pitch_inertia=float(mean[0, -1]), gravity=sc.gravity_nd if model.gravity else 0.0,
        mean_loads=mean[:, -2], wing_weight_moment=float(mean[1, -1]))


def _by_runs(model: FlightModel, trim, names, options: NumericOptions) -> AveragedDerivatives:
    """The cycle means of held-body ±Δ and ±δp runs (numeric models, module notes)."""
    sc = model.scales
    tq, wq = wingbeat_rule(model.insect.kinematics.rotation_duration, int(options.nodes))
    order = np.argsort(tq)
    tq, wq = tq[order], wq[order]
    n = tq.size
    t = sc.time * tq
    params = dict(trim.params)
    d = options.delta_si(sc)
    rest = np.zeros((n, 4))
    wing0 = model.wing_motion(params)
    calls = [(wing0, t, rest, rest)]
    for x in plus_minus(rest, d):
        xdot = rest.copy()
        xdot[:, 3] = x[:, 2]  # θ̇ = q on the held body
        calls.append((wing0, t, x, xdot))
    step = options.parameter_step
    calls += parameter_calls(model, params, names, step, t, rest, rest)
    out = run_many(model, calls, options)
    scale = np.array([sc.force, sc.force, sc.moment])
    means = np.array([wq @ v for v in out]) / scale  # (runs, 3), units of §5
    state = np.zeros((3, 4))
    state[:, :3] = central_difference(means[1:7], d / sc.state[:3])
    control = (central_difference(means[7:7 + 2 * len(names)], np.full(len(names), step))
               if names else np.zeros((3, 0)))
    inertial = averaged_derivatives(FlightModel(model.insect, NoAerodynamics(),
                                                gravity=model.gravity), trim, inputs=())
    return AveragedDerivatives(
        insect=model.insect.name, state_derivatives=state, input_derivatives=control,
        inputs=tuple(names), mass=inertial.mass, pitch_inertia=inertial.pitch_inertia,
        gravity=inertial.gravity, mean_loads=means[0],
        wing_weight_moment=inertial.wing_weight_moment)


def _fixed_point_parts(model: FlightModel, cols: tuple):
    """``(∂L/∂x, ∂L/∂p_cols, L, (I, M_G, 0))`` at x = 0 as one (3, 4 + m + 2) function (cached)."""
    def build():
        t, x, p, eq = equations(model)
        loads = aero_loads_function(model)(t, x, p)
        z = ca.vertcat(x, *[p[i] for i in cols])  # one Jacobian: shared AD sweeps
        parts = ca.horzcat(ca.jacobian(loads, z), loads,
                           ca.vertcat(eq["pitch_inertia"], eq["gravity_moment"], 0))
        parts = ca.substitute(parts, x, ca.DM.zeros(4))
        return ca.Function("parts", [t, x, p], [parts], ["t", "x", "p"], ["parts"])

    return cached(model, ("parts", cols), build)


def averaged_model(model: FlightModel, trim, *, inputs=DEFAULT_INPUTS,
                   options: NumericOptions | None = None,
                   name: str | None = None) -> control.StateSpace:
    r"""The classic averaged LTI model of §11 (body at the fixed point, no wing inertia).

    Not to be confused with :func:`periodic_flight.average` (``pf.average(linearize(...))``),
    the cycle mean of A(t) along the oscillating orbit.

    Parameters
    ----------
    model : FlightModel
        The trimmed model (symbolic or numeric aerodynamics).
    trim : TrimResult
        The hover (its kinematic parameters).
    inputs : sequence of str
        Kinematic parameters that become inputs (signal names as in :func:`linearize`).
    options : NumericOptions, optional
        A numeric model: the knobs of the held-body runs (:func:`averaged_derivatives`).
    name : str, optional
        Default ``"<insect>$averaged_fixed_point"``.

    Returns
    -------
    control.StateSpace
        States ``u, w, q, theta`` (units of §5, time in wingbeats), full-state output; the
        companion :class:`AveragedDerivatives` (derivatives, mass, inertia and the mean force
        imbalance at the fixed point) as the attribute ``derivatives``.

    Notes
    -----
    The layout of §11: ``A = [[X_u/m, X_w/m, X_q/m, -g], [Z_u/m, Z_w/m, Z_q/m, 0], [M_u/I,
    M_w/I, M_q/I, 0], [0, 0, 1, 0]]``; see :func:`averaged_derivatives`.

    Examples
    --------
    >>> from periodic_flight.aero import QuasiSteady
    >>> from periodic_flight.flight import FlightModel, averaged_model, load_insect, trim
    >>> model = FlightModel(load_insect("dronefly"), QuasiSteady())
    >>> lti = averaged_model(model, trim(model))                 # doctest: +SKIP
    >>> lti.derivatives.relative_imbalance                       # doctest: +SKIP
    """
    return averaged_derivatives(model, trim, inputs=inputs, options=options).statespace(
        name=name)
