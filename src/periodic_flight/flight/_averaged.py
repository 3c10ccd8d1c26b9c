r"""The classic averaged ("fixed-point") LTI model of the model reference §11.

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
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import control
import numpy as np

from ..aero import QuasiSteady
from ._eom import KINEMATIC_PARAMETERS, STATES, FlightModel
from ._linearize import (
    INPUT_NAMES,
    REVERSAL_TIMES,
    _AlongOrbit,
    _cached,
    _equations,
    _input_parameters,
    aero_loads_function,
    kink_times,
    trim_parameters,
)

__all__ = ["AveragedDerivatives", "averaged_derivatives", "averaged_model", "fixed_point_rule"]


def _frozen(a):
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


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
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        weight = self.mass * self.gravity
        net = self.mean_loads + np.array([0.0, weight, self.wing_weight_moment])
        object.__setattr__(self, "imbalance", _frozen(net))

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


def averaged_derivatives(model: FlightModel, trim, *,
                         inputs=("stroke_amplitude", "phi_bar", "alpha_d", "alpha_u"),
                         ) -> AveragedDerivatives:
    r"""Cycle-mean aerodynamic derivatives with the body held at the fixed point (§11).

    Parameters
    ----------
    model : FlightModel
        The trimmed model (symbolic aerodynamics).
    trim : TrimResult
        Supplies the kinematic parameters p₀ (the orbit itself is not used).
    inputs : sequence of str
        Kinematic parameters for the control derivatives.

    Returns
    -------
    AveragedDerivatives

    Notes
    -----
    ``∂L/∂x`` and ``∂L/∂p`` by AD at ``(t, x = 0, p₀)`` (one Jacobian in (x, p), built once per
    model), L the aerodynamic loads at zero body acceleration (the rate derivatives are
    neglected, as in the paper); I = ∫ I(t) dt. The wings' weight moment M_G enters only the
    reported imbalance: like §11 the model drops its θ-derivative (−g S̄_z, small).

    Cycle means, for :class:`~periodic_flight.aero.QuasiSteady` loads, by a fixed composite
    Gauss–Legendre rule (:func:`fixed_point_rule`): with the body at rest every element's
    velocity ``r φ̇ (n × x_w)`` vanishes exactly at the stroke reversals, so the sharp features
    of the loads (the speed floor ε, the smoothed lift sign) all sit at t = 0, ½, where the
    panels are graded geometrically. Other aerodynamic models: adaptive Gauss–Legendre
    quadrature (8/16 nodes, panels bisected to a relative 1e-9).
    """
    names = _input_parameters(inputs)
    p0 = trim_parameters(trim)
    cols = tuple(KINEMATIC_PARAMETERS.index(n) for n in names)
    parts = _fixed_point_parts(model, cols)
    breaks = kink_times(model)
    if isinstance(model.aero, QuasiSteady):
        t, w = fixed_point_rule(breaks)
        mean = np.tensordot(w, parts(t, np.zeros((4, t.size)), p0), axes=(0, 0))
    else:  # features elsewhere (e.g. the nodes of a table in phase): adaptive quadrature
        at_rest = _AlongOrbit(parts, lambda ts: np.zeros((4,) + np.shape(ts)), p0,
                              (3, parts.cols), breaks)
        mean = at_rest.mean(breakpoints=breaks)
    sc = model.scales
    return AveragedDerivatives(
        insect=model.insect.name, state_derivatives=mean[:, :4],
        input_derivatives=mean[:, 4:4 + len(cols)], inputs=tuple(names), mass=sc.mass_nd,
        pitch_inertia=float(mean[0, -1]), gravity=sc.gravity_nd if model.gravity else 0.0,
        mean_loads=mean[:, -2], wing_weight_moment=float(mean[1, -1]))


#: Grading of the fixed-point rule: panel ends t_r ± w₀ σᵏ (k < levels) at each reversal t_r,
#: down to 0.02 · 0.25¹⁴ ≈ 7e-11 wingbeats, below the time scale ε / |dv/dt| of the speed
#: floor; 12 nodes per panel.
_GRADING = {"width": 0.02, "ratio": 0.25, "levels": 15, "nodes": 12}


def fixed_point_rule(breakpoints=()) -> tuple[np.ndarray, np.ndarray]:
    r"""Nodes and weights of the cycle means at the fixed point, composite Gauss–Legendre.

    Parameters
    ----------
    breakpoints : sequence of float
        Further panel ends in [0, 1) (the kinks of the kinematics).

    Returns
    -------
    t : (n,) ndarray
        Nodes in [0, 1] (wingbeats).
    w : (n,) ndarray
        Weights, ``∫₀¹ g dt ≈ Σ w_i g(t_i)``.

    Notes
    -----
    Panels: 16 uniform, split at ``breakpoints`` and at ``t_r ± w₀ σᵏ``, k = 0 … K−1, next to
    each stroke reversal t_r ∈ {0, ½, 1} (w₀ = 0.02, σ = ¼, K = 15); 12 nodes each (exact for
    polynomials of degree 23 per panel). A geometric mesh resolves a feature of any width down
    to the smallest panel at a cost logarithmic in its width. Measured for the quasi-steady
    dronefly hover: the means of :func:`averaged_derivatives` agree with an adaptive
    (8/16-node, relative 1e-9) quadrature to 4e-14 of the largest entry and 1e-10 relative
    entry by entry, with 960 nodes instead of ~15 000.

    Examples
    --------
    >>> import numpy as np
    >>> from periodic_flight.flight._averaged import fixed_point_rule
    >>> t, w = fixed_point_rule((0.15, 0.35, 0.65, 0.85))
    >>> eps = 1e-8                        # |t - ½| smoothed on the scale ε
    >>> exact = 0.5 * np.hypot(0.5, eps) + eps**2 * np.arcsinh(0.5 / eps)
    >>> bool(abs(w @ np.hypot(t - 0.5, eps) / exact - 1) < 1e-13)
    True
    """
    g = _GRADING
    steps = g["width"] * g["ratio"] ** np.arange(g["levels"])
    graded = [r + s * steps for r in REVERSAL_TIMES + (1.0,) for s in (-1.0, 1.0)]
    edges = np.concatenate([np.linspace(0.0, 1.0, 17), np.mod(breakpoints, 1.0), *graded])
    edges = np.unique(edges[(edges >= 0.0) & (edges <= 1.0)])
    c, b = np.polynomial.legendre.leggauss(g["nodes"])
    h = np.diff(edges)
    mid = 0.5 * (edges[1:] + edges[:-1])
    t = (mid[:, None] + 0.5 * h[:, None] * c[None, :]).ravel()
    w = (0.5 * h[:, None] * b[None, :]).ravel()
    return t, w


def _fixed_point_parts(model: FlightModel, cols: tuple):
    """``(∂L/∂x, ∂L/∂p_cols, L, (I, M_G, 0))`` at x = 0 as one (3, 4 + m + 2) function (cached)."""
    def build():
        t, x, p, eq = _equations(model)
        loads = aero_loads_function(model)(t, x, p)
        z = ca.vertcat(x, *[p[i] for i in cols])  # one Jacobian: shared AD sweeps
        parts = ca.horzcat(ca.jacobian(loads, z), loads,
                           ca.vertcat(eq["pitch_inertia"], eq["gravity_moment"], 0))
        parts = ca.substitute(parts, x, ca.DM.zeros(4))
        return ca.Function("parts", [t, x, p], [parts], ["t", "x", "p"], ["parts"])

    return _cached(model, ("parts", cols), build)


def averaged_model(model: FlightModel, trim, *,
                   inputs=("stroke_amplitude", "phi_bar", "alpha_d", "alpha_u"),
                   name: str | None = None) -> control.StateSpace:
    r"""The classic averaged LTI model of §11 (body at the fixed point, no wing inertia).

    Not to be confused with :func:`periodic_flight.average` (``pf.average(linearize(...))``),
    the cycle mean of A(t) along the oscillating orbit.

    Parameters
    ----------
    model : FlightModel
        The trimmed model (symbolic aerodynamics).
    trim : TrimResult
        The hover (its kinematic parameters).
    inputs : sequence of str
        Kinematic parameters that become inputs (signal names as in :func:`linearize`).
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
    return averaged_derivatives(model, trim, inputs=inputs).statespace(name=name)
