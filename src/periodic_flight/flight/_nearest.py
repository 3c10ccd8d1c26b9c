r"""The nearest hover: the smallest change of one kinematic datum that makes the trim exist (§8).

When the standard trim (free α_d, α_u, φ̄) has no solution with the given kinematics, the
nearest hover is the smallest relative change δ of one other kinematic datum v (default the
stroke amplitude Φ) for which it exists,

.. math:: \min_{x_0, p, v} \bigl((v - v_0)/v_0\bigr)^2 \quad\text{s.t.}\quad G(x_0, p; v) = 0 ,

a fold of the family of square shooting problems with α_d held and v solved for
(:func:`periodic_flight.shooting.min_relative_change`). At the optimum the two trims in α of
the standard problem merge (its 7×7 Jacobian is singular), so the reported hover is the
standard trim, by Newton, at ``v = v_0 (1 + δ (1 + margin))``, just past the fold, where the
root is isolated. No model coefficient is changed: only a kinematic datum, which every output
states (:attr:`TrimResult.nearest`).
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ..shooting import ShootingError, min_relative_change
from ._eom import FlightModel
from ._hover import (
    STANDARD_FREE,
    cached_hover_problem,
    default_bounds,
    mean_conditions,
    orbit_problem,
    rhs_by_name,
)
from ._shooting_trim import shooting_trim
from ._trim_result import NearestChange, TrimError, TrimResult, trim_result

__all__ = ["nearest_hover"]


def nearest_hover(model: FlightModel, *, vary: str = "stroke_amplitude", free=STANDARD_FREE,
                  fixed=None, x0=None, params=None, integrator="cvodes", tol=1e-10,
                  margin=1e-3, max_iter=100, max_integration_time=None,
                  progress=None) -> TrimResult:
    """The standard trim after the smallest relative change of one kinematic datum (§8).

    Parameters
    ----------
    model : FlightModel
    vary : str, default "stroke_amplitude"
        The kinematic datum changed (not one of ``free``).
    free : sequence of str
        Free trim parameters (default α_d, α_u, φ̄).
    fixed : mapping, optional
        Values (rad) of other kinematic parameters; ``fixed[vary]`` is the original value.
    x0, params : optional
        Guesses (state at t = 0; free parameters in rad).
    integrator, tol
        Shooting integrator and tolerance of the final trim.
    margin : float, default 1e-3
        The change used is ``fold_change * (1 + margin)`` (and at least ``margin * 1e-3``),
        just past the fold, so that the trim is an isolated root.
    max_iter : int
        Most members of the family solved in the search of the fold.
    max_integration_time : float, optional
        Wall-clock limit (s) of one integration over the wingbeat in the trim with the
        unchanged kinematics; when it is reached the :class:`TrimError` is raised at once
        (no search).
    progress : callable, optional
        Receives that trim's line per Newton iteration.

    Returns
    -------
    TrimResult
        Its ``nearest`` (:class:`NearestChange`) says what was changed; None when the
        standard trim exists unchanged.

    Raises
    ------
    TrimError
        If no change of ``vary`` within its bounds gives a hover, or the final trim fails.
    ValueError
        For a numeric aerodynamic model (the search needs the symbolic shooting problem).

    Notes
    -----
    If the standard trim exists unchanged (Newton converges inside the physical box), it is
    returned (``nearest`` None). Otherwise
    :func:`periodic_flight.shooting.min_relative_change` finds the fold: with
    α_d (the first of ``free``) held, (x₀, the other free parameters, v) solve the square
    shooting problem, and v(α_d) is minimised over α_d (see the module docstring); Newton then
    trims at the changed v, started on the tangent of the family near the fold.
    """
    start = time.perf_counter()
    free = tuple(free)
    if vary in free:
        raise ValueError(f"vary={vary!r}: must not be one of the free parameters {free}")
    if not model.aero.symbolic:
        raise ValueError(f"nearest_hover: {model.aero.name} is numeric; the search of the fold "
                         "needs a symbolic model (trim a numeric model with trim())")
    try:
        return shooting_trim(model, free=free, fixed=fixed, x0=x0, params=params,
                             integrator=integrator, tol=tol,
                             max_integration_time=max_integration_time,
                             progress=progress)
    except TrimError as exc:
        if exc.timed_out:
            raise
        return _nearest_after(model, exc, vary=vary, free=free, fixed=fixed, x0=x0,
                              params=params, integrator=integrator, tol=tol, margin=margin,
                              max_iter=max_iter, start=start)


def _nearest_after(model, exc, *, vary, free, fixed, x0, params, integrator, tol, margin,
                   max_iter, start):
    """:func:`nearest_hover` once the unchanged trim has failed with ``exc`` (a TrimError)."""
    free = tuple(free)
    base = model.parameters(fixed)
    v0 = float(base[vary])
    lam = exc.max_weight_fraction
    stall = exc.last_guess
    names = list(free) + [vary]
    hp = cached_hover_problem(model, tuple(names))
    fixed_values = {k: float(v) for k, v in base.items() if k not in names}
    guess = {n: float(base[n]) for n in names}
    guess.update(params or {})
    xg = hp.x0 if x0 is None else np.asarray(x0, float)
    if stall is not None:
        xg = stall[0]
        guess.update(stall[1])
    if lam is not None and np.isfinite(lam) and 0 < lam < 1:
        # forces scale about as Φ²: a first guess of the change
        guess[vary] = v0 / math.sqrt(lam) if vary == "stroke_amplitude" else v0
    try:
        value_opt, info = min_relative_change(
            rhs_by_name(hp), mean_conditions, xg, guess, vary, v0, bounds=default_bounds(names),
            fixed=fixed_values, integrator=integrator, tol=max(tol, 1e-9),
            max_iter=max_iter, sweep=free[0])
    except RuntimeError as err:
        raise TrimError(f"nearest hover of {model.insect.name}: no change of {vary} within "
                        f"{default_bounds([vary])[vary]} rad found to give a hover ({err})", (),
                        "free other parameters, vary another datum, or give x0/params",
                        max_weight_fraction=lam,
                        reason=(err.reason if isinstance(err, ShootingError)
                                else ShootingError.FAILED)) from err
    fold = value_opt / v0 - 1.0
    change = fold * (1.0 + margin) if fold != 0 else 0.0
    if abs(change) < margin * 1e-3:
        change = math.copysign(margin * 1e-3, fold or 1.0)
    value = v0 * (1.0 + change)
    res = _trim_past_fold(model, free, vary, value, value_opt, info, fixed_values,
                          integrator, tol)
    return dataclasses.replace(res, nearest=NearestChange(
        vary, v0, value, change, fold, lam, time.perf_counter() - start))


def _trim_past_fold(model, free, vary, value, value_fold, info, fixed_values, integrator, tol):
    """The standard trim at ``vary = value`` just past the fold at ``value_fold``.

    Near the fold the two trims lie at s* ± δs, δs = √(2 (v - v*) / v''(s*)), along the
    tangent of the family; the one at s* - δs (for the sweep α_d: the lower angle of attack,
    the branch that continues to the ordinary trim as v grows) is tried first, then the other,
    then the fold point itself.
    """
    names = list(free) + [vary]
    nx = len(info["x0"])
    z = np.concatenate([info["x0"], [info["params"][n] for n in names]])
    dz = info["tangent"]
    curv = info["curvature"]
    shift = math.sqrt(2.0 * abs(value - value_fold) / abs(curv)) if np.isfinite(curv) and \
        curv != 0 else 0.0
    fixed2 = dict(fixed_values)
    fixed2[vary] = value
    prob = orbit_problem(model, free, integrator=integrator, tol=tol)
    box = default_bounds(free)
    last = None
    for ds in (-shift, shift, 0.0) if shift else (0.0,):
        zg = z + dz * ds
        try:
            orbit = prob.solve(zg[:nx], params=dict(zip(names[:-1], zg[nx:-1].tolist())),
                               fixed=fixed2, fallback=False)
        except ShootingError as exc:
            last = exc
            continue
        if all(lo <= orbit.params[k] <= hi for k, (lo, hi) in box.items()):
            return trim_result(model, cached_hover_problem(model, free), orbit, fixed2)
    raise TrimError(f"nearest hover of {model.insect.name}: the trim at {vary} = {value:.6g} "
                    f"just past the fold ({value_fold:.6g}) did not converge"
                    + (f": {last.message}" if last else ""),
                    () if last is None else last.residuals, "raise margin",
                    reason=ShootingError.FAILED if last is None else last.reason)
