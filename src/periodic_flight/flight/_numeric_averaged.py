r"""The averaged ("fixed-point") model of §11 for a numeric aerodynamic model, by ±Δ runs.

The body is held at the fixed point u = w = q = θ = 0 while the wings flap with the trimmed
kinematics p₀; the cycle means of the loads and of their central differences give

    X_u = (1/2Δu) ∫₀¹ [X_A(t; Δu e_u) - X_A(t; -Δu e_u)] dt,  …,
    X_p = (1/2δ) ∫₀¹ [X_A(t; p₀ + δ e_p) - X_A(t; p₀ - δ e_p)] dt,

(units of §5), the body held on x = ±Δ e_j (a constant history, ẋ = 0 except θ̇ = q).
Cycle means by composite Gauss–Legendre quadrature with a piece per kinematic phase
(:func:`._hover._wingbeat_quadrature`, split at the reversals and flip ends, where the
loads are not smooth). Mass, pitch inertia, gravity and the wings' weight moment are the
model-independent ones of :func:`averaged_derivatives` (evaluated with no aerodynamics); the
result is the same :class:`AveragedDerivatives` and LTI model as for a symbolic model.
"""

from __future__ import annotations

import numpy as np

from ..aero import NoAerodynamics
from ._averaged import AveragedDerivatives, averaged_derivatives
from ._eom import FlightModel
from ._hover import _wingbeat_quadrature
from ._numeric_aero import check_loads, delta_si, parameter_calls, run_loads

__all__ = ["averaged_derivatives_numeric", "averaged_model_numeric"]

#: Gauss nodes per smooth piece of the wingbeat (6 pieces).
NODES = 16


def averaged_derivatives_numeric(model: FlightModel, trim, *,
                                 inputs=("stroke_amplitude", "phi_bar", "alpha_d", "alpha_u"),
                                 delta=0.01, parameter_step: float = 0.01, nodes: int = NODES,
                                 executor=None) -> AveragedDerivatives:
    r"""Cycle-mean loads and their ±Δ central differences with the body on the fixed point.

    Parameters
    ----------
    model : FlightModel
        Insect and numeric aerodynamic model (only ``loads_numeric`` is used).
    trim : TrimResult
        Supplies the kinematic parameters p₀ (e.g. :func:`trim_numeric`).
    inputs : sequence of str
        Kinematic parameters for the control derivatives (two runs each).
    delta : float or (3,) array_like
        Δu, Δw, Δq (units of §5).
    parameter_step : float
        δ (rad) of the parameter runs.
    nodes : int
        Gauss nodes per piece of the wingbeat (6 pieces).
    executor : optional
        ``submit``-able executor for the 1 + 6 + 2·len(inputs) runs.

    Returns
    -------
    AveragedDerivatives

    Notes
    -----
    See the module notes. The runs are held-body histories sampled at the quadrature nodes
    (not uniform in time); the rate derivatives are neglected, as in §11.
    """
    from ._linearize import _input_parameters

    names = _input_parameters(inputs)
    sc = model.scales
    tq, wq = _wingbeat_quadrature(model.insect.kinematics.rotation_duration, int(nodes))
    order = np.argsort(tq)
    tq, wq = tq[order], wq[order]
    n = tq.size
    t = sc.time * tq
    params = dict(trim.params)
    d = delta_si(model, delta)
    rest = np.zeros((n, 4))
    wing0 = model.wing_motion(params)
    calls = [(wing0, t, rest, rest)]
    for j in range(3):
        for sign in (1.0, -1.0):
            x = rest.copy()
            x[:, j] = sign * d[j]
            xdot = rest.copy()
            xdot[:, 3] = x[:, 2]  # θ̇ = q on the held body
            calls.append((wing0, t, x, xdot))
    calls += parameter_calls(model, params, names, parameter_step, t, rest, rest)
    who = type(model.aero).__name__
    out = [check_loads(v, n, who) for v in run_loads(model.aero, calls, executor)]
    scale = np.array([sc.force, sc.force, sc.moment])
    means = np.array([wq @ v for v in out]) / scale  # (runs, 3), units of §5
    state = np.zeros((3, 4))
    for j in range(3):
        state[:, j] = (means[1 + 2 * j] - means[2 + 2 * j]) / (2.0 * d[j] / sc.state[j])
    control = np.zeros((3, len(names)))
    for k in range(len(names)):
        control[:, k] = (means[7 + 2 * k] - means[8 + 2 * k]) / (2.0 * parameter_step)
    inertial = averaged_derivatives(FlightModel(model.insect, NoAerodynamics(),
                                                gravity=model.gravity), trim, inputs=())
    return AveragedDerivatives(
        insect=model.insect.name, state_derivatives=state, input_derivatives=control,
        inputs=tuple(names), mass=inertial.mass, pitch_inertia=inertial.pitch_inertia,
        gravity=inertial.gravity, mean_loads=means[0],
        wing_weight_moment=inertial.wing_weight_moment)


def averaged_model_numeric(model: FlightModel, trim, *,
                           inputs=("stroke_amplitude", "phi_bar", "alpha_d", "alpha_u"),
                           delta=0.01, parameter_step: float = 0.01, nodes: int = NODES,
                           executor=None, name: str | None = None):
    r"""The averaged LTI model of §11 of a numeric aerodynamic model.

    Parameters
    ----------
    model, trim, inputs, delta, parameter_step, nodes, executor
        As :func:`averaged_derivatives_numeric`.
    name : str, optional
        Default ``"<insect>$averaged_fixed_point"``.

    Returns
    -------
    control.StateSpace
        As :func:`averaged_model`, with ``derivatives`` the :class:`AveragedDerivatives`.

    Notes
    -----
    ``A = [[X_u/m, X_w/m, X_q/m, -g], [Z_u/m, Z_w/m, Z_q/m, 0], [M_u/I, M_w/I, M_q/I, 0],
    [0, 0, 1, 0]]`` (§11) with the derivatives by central differences.
    """
    return averaged_derivatives_numeric(
        model, trim, inputs=inputs, delta=delta, parameter_step=parameter_step, nodes=nodes,
        executor=executor).statespace(name=name)
