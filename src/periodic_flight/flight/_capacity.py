r"""What the model can carry: the largest fraction of the weight on a hover orbit (§8).

When the standard trim (free α_d, α_u, φ̄) has no solution with the given kinematics, the
**max weight fraction** λ* says by how much: the largest λ for which the weight λ·m g is
carried on a periodic orbit with zero cycle means of u, w, θ (the other kinematics fixed). The
equations of motion are affine in g, so ``f_λ = f₀ + λ (f₁ - f₀)`` with f₁ (f₀) the right-hand
side with (without) gravity, and λ* is the fold of the square family in which α_d is held and λ
solved for (:func:`periodic_flight.shooting.max_load_fraction`). The trim reports λ* when it
fails; no model coefficient is changed, only the weight scale λ (a diagnostic).
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from scipy.optimize import minimize_scalar

from .._memo import memo
from ..shooting import max_load_fraction
from ._eom import KINEMATIC_PARAMETERS, FlightModel
from ._hover import (
    STANDARD_FREE,
    cached_held_body_problem,
    cached_hover_problem,
    default_bounds,
    hover_problem,
    mean_conditions,
    rhs_by_name,
)

__all__ = ["max_weight_fraction"]


def max_weight_fraction(model: FlightModel, *, free=STANDARD_FREE, fixed=None, x0=None,
                        params=None, integrator="cvodes", tol=1e-9) -> tuple[float, dict]:
    """The largest fraction of its weight the model carries on a periodic orbit (hover).

    The other kinematic data are held at their values (``fixed``, else the data); α_d (the
    first free parameter) is swept within the physical box of :func:`trim` (1° < α < 80°),
    the others are reported in ``status`` if they leave it.

    Parameters
    ----------
    model : FlightModel
    free : sequence of str
        Free kinematic parameters (default α_d, α_u, φ̄).
    fixed : mapping, optional
        Values (rad) of other kinematic parameters.
    x0, params : optional
        Guesses of (u, w, q, θ)(0) and of the free parameters (rad); default the held-body
        maximum (the same search on the cheap balance of :func:`._hover.held_body_problem`)
        and its linear estimate of x(0).
    integrator, tol
        Shooting integrator and the tolerance ‖G‖∞ of each Newton solve.

    Returns
    -------
    fraction : float
        λ*; below 1 the standard trim does not exist with these kinematics.
    info : dict
        The optimal orbit (``x0``, ``params`` in rad with the load ``_load``), ``residual``,
        ``status``, ``iterations`` (members of the family solved), ``history``, ``time_s``.

    Notes
    -----
    λ* = max over α_d of λ(α_d), where (x₀, α_u, φ̄, λ) solve the square shooting problem
    with α_d held (:func:`max_load_fraction`, module docstring): a few warm-started Newton
    solves, no optimiser through the integrator.

    Examples
    --------
    >>> from periodic_flight.aero import QuasiSteady
    >>> from periodic_flight.flight import FlightModel, load_insect, max_weight_fraction
    >>> lam, info = max_weight_fraction(FlightModel(load_insect("hawkmoth"), QuasiSteady()))
    ... # doctest: +SKIP
    """
    start = time.perf_counter()
    free = tuple(free)
    names = list(free)
    hp1 = cached_hover_problem(model, free)
    hp0 = memo(model, ("hover, no gravity", free),
               lambda: hover_problem(dataclasses.replace(model, gravity=False), free=free))
    values = model.parameters(fixed)
    fixed_values = {k: float(v) for k, v in values.items() if k not in free}
    guess = {n: float(values[n]) for n in names}
    xg = hp1.x0
    if params is None:
        held = _held_max_load(model, free, fixed_values)
        if held is not None:
            xg, guess = held
    guess.update(params or {})
    xg = xg if x0 is None else np.asarray(x0, float)
    lam, info = max_load_fraction(rhs_by_name(hp0), rhs_by_name(hp1), mean_conditions, xg,
                                  guess, bounds=default_bounds(names), fixed=fixed_values,
                                  integrator=integrator, tol=tol, sweep=names[0])
    info["time_s"] = time.perf_counter() - start
    return lam, info


def _held_max_load(model: FlightModel, free, fixed_values):
    """The held-body λ*: maximum over α_d of λ with (α_u, φ̄, λ) balancing the held body.

    Returns ``(x0, params)`` (params with ``_load``) or None (other free sets, no balance).
    """
    if tuple(free) != STANDARD_FREE:
        return None
    hb = cached_held_body_problem(model)
    unknowns = ("alpha_u", "phi_bar", "load")
    last = {}

    def solve(alpha_d):
        fixed = dict(fixed_values, alpha_d=float(alpha_d))
        guess = {k: last[k] for k in unknowns} if last else None
        try:
            sol = hb.solve(unknowns, fixed=fixed, guess=guess)
        except RuntimeError:
            return None
        last.update(sol)
        return sol

    def objective(alpha_d):
        sol = solve(alpha_d)
        return np.inf if sol is None else -sol["load"]

    opt = minimize_scalar(objective, bounds=(math.radians(10.0), math.radians(70.0)),
                          method="bounded", options={"xatol": 1e-5})
    sol = solve(opt.x)
    if sol is None:
        return None
    k = np.array([sol[n] for n in KINEMATIC_PARAMETERS])
    return (np.array(hb.x0(k), dtype=float).ravel(),
            {n: sol[n] for n in free} | {"_load": sol["load"]})
