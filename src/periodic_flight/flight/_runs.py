r"""The runs of a numeric aerodynamic model along a hover orbit (flight-model §9, §11).

A numeric :class:`~periodic_flight.aero.AeroModel` (``symbolic = False``) only answers
``loads_numeric`` (and ``loads_many``, ``tabulate``): loads at sample times for a given
body-motion history. This module makes those runs for the flight pipeline, in its units:

* :func:`orbit_samples` — a trim's orbit at sample phases, in SI;
* :func:`tabulated_model` — the first-order model of §9 from the orbit run and six ±Δ runs
  (the model's ``tabulate``), ``L(t, x) = L₀(t) + D(t)(x - x₀(t))``;
* :func:`parameter_derivatives` — the loads' central differences in kinematic parameters.

Conventions of every run (what a numeric model is called with)
    ``(wing, t, x, xdot)`` with ``t`` (n,) increasing sample times in [0, T) (s), ``x`` (n, 4)
    the body motion (u, w, q, θ) at those times and ``xdot`` (n, 4) its time derivative (SI).
    A ±Δ run shifts one of u, w, q by a constant, so its ``xdot`` is that of the orbit (rate
    derivatives are neglected, §9). Independent runs go to the model's ``loads_many`` together,
    with the ``executor`` of :class:`NumericOptions`.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .._quadrature import uniform_phase
from ..aero import Tabulated, check_loads
from ._eom import FlightModel
from ._options import NumericOptions

__all__ = ["orbit_samples", "parameter_calls", "parameter_derivatives", "run_many",
           "tabulated_model"]


def orbit_samples(model: FlightModel, trim, phase):
    """Time, state and state derivative of a trim's orbit at ``phase``, in SI.

    Parameters
    ----------
    model : FlightModel
        Supplies the scales of §5.
    trim : TrimResult
        Its orbit (dense output) and ``problem.f`` (the right-hand side it was trimmed with).
    phase : (n,) ndarray
        Times in wingbeats.

    Returns
    -------
    t : (n,) ndarray
        ``T · phase`` (s).
    x, xdot : (n, 4) ndarray
        ``D x*(phase)`` and ``D ẋ*(phase) / T`` with ``D = diag(U, U, 1/T, 1)``.
    """
    sc = model.scales
    phase = np.asarray(phase, dtype=float)
    xs = np.asarray(trim.orbit.orbit(phase), dtype=float).reshape(4, -1)
    p = np.array([trim.params[name] for name in trim.free], dtype=float)
    n = phase.size
    xd = np.array(trim.problem.f.map(n)(phase[None, :], xs, np.tile(p[:, None], n)))
    state = sc.state[:, None]
    return sc.time * phase, (state * xs).T, (state * xd / sc.time).T


def run_many(model: FlightModel, calls, options: NumericOptions) -> list[np.ndarray]:
    """The model's ``loads_many`` of ``calls`` (options' executor), each checked."""
    calls = list(calls)
    out = model.aero.loads_many(calls, executor=options.executor)
    return [check_loads(v, np.size(c[1]), model.aero.name) for v, c in zip(out, calls)]


def tabulated_model(model: FlightModel, trim, options: NumericOptions | None = None
                    ) -> Tabulated:
    r"""The first-order tabulated model of an aerodynamic model about a trim orbit (§9).

    Parameters
    ----------
    model : FlightModel
        Insect and aerodynamic model (its ``tabulate`` is used).
    trim : TrimResult
        The orbit x₀(t) and kinematic parameters p₀.
    options : NumericOptions, optional
        ``delta``, ``samples``, ``executor``, ``interpolation``.

    Returns
    -------
    Tabulated
        ``phase`` the samples, ``orbit_loads`` L₀ (with the orbit's accelerations),
        ``orbit`` x₀'s (u, w, q), ``derivatives`` D, all SI; ``period`` T.

    Notes
    -----
    ``L(t, x) = L₀(t) + D(t)(x - x₀(t))``, ``D[:, j] = (L(x₀ + Δ_j e_j) - L(x₀ - Δ_j e_j))
    / (2Δ_j)`` for j = u, w, q, θ not entering (§9). Along the trim orbit the model gives L₀(t),
    so the trim's orbit and parameters are those of ``FlightModel(insect, tab)`` (up to the
    interpolation between samples), and its A(t) by AD has the aerodynamic derivatives D and
    the inertial and gravity terms exact.
    """
    options = options or NumericOptions()
    phase = uniform_phase(options.samples)
    _, x, xdot = orbit_samples(model, trim, phase)
    wing = model.wing_motion(dict(trim.params))
    tab = model.aero.tabulate(wing, phase, x, options.delta_si(model.scales), xdot=xdot,
                              executor=options.executor)
    if not isinstance(tab, Tabulated) or not np.allclose(tab.phase, phase, atol=1e-12):
        raise TypeError(f"{model.aero.name}.tabulate must return an aero.Tabulated on the "
                        f"{phase.size} samples it was given")
    # the model's own tables, interpolated as asked here
    return dataclasses.replace(tab, interpolation=options.interpolation)


def parameter_derivatives(model: FlightModel, params, names, t, x, xdot,
                          options: NumericOptions) -> np.ndarray:
    r"""Central differences of the loads in kinematic parameters, the body motion given.

    Returns
    -------
    (n, 3, m) ndarray
        ``(L(p₀ + δ e_k) - L(p₀ - δ e_k)) / (2δ)`` (SI per rad) at the samples, k in ``names``,
        δ = ``options.parameter_step``.
    """
    step = options.parameter_step
    out = run_many(model, parameter_calls(model, params, names, step, t, x, xdot), options)
    if not names:
        return np.zeros((np.size(t), 3, 0))
    return np.stack([(out[2 * k] - out[2 * k + 1]) / (2.0 * step) for k in range(len(names))],
                    axis=2)


def parameter_calls(model: FlightModel, params, names, step: float, t, x, xdot) -> list:
    """The calls ``(wing, t, x, xdot)`` of the runs p₀ ± δ e_k, k in ``names`` (+ before −)."""
    calls = []
    for name in names:
        for sign in (1.0, -1.0):
            p = dict(params)
            p[name] = p[name] + sign * step
            calls.append((model.wing_motion(p), t, x, xdot))
    return calls
