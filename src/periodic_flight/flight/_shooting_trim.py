"""Hover trim of a symbolic model: a thin user of the shooting solver (flight-model §8).

Solves the 7×7 problem of §8 — x(1) = x(0) and zero cycle means of u, w, θ, unknowns x(0) and
(α_d, α_u, φ̄) — or any other selection of free kinematic parameters, by
:class:`~periodic_flight.shooting.PeriodicOrbitProblem` (:func:`._hover.orbit_problem`).

Two things make a trim cheap:

* the first guess is the *held-body* trim (:func:`._hover.held_body_problem`: the cycle-mean
  loads balance the weight with the body held at x = 0, three equations, a quadrature, no
  ODE) and x(0) its linear estimate, so that Newton starts within a fraction of a degree;
* the CasADi problem is built once per model, free set, method, integrator, tolerance and
  bounds and kept on the model instance (:mod:`._hover`); the fixed kinematic parameters are
  values of the built problem, changed at each solve without rebuilding.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .._memo import memo, memo_store
from ..shooting import ShootingError
from ._capacity import max_weight_fraction
from ._eom import KINEMATIC_PARAMETERS, FlightModel
from ._hover import (
    STANDARD_FREE,
    cached_held_body_problem,
    cached_hover_problem,
    default_bounds,
    orbit_problem,
)
from ._trim_result import TrimError, TrimResult, trim_result

__all__ = ["held_body_guess", "shooting_trim"]

#: λ* above 1 - this counts as carrying the weight (the optimiser's tolerance).
_CARRIES = 1e-6

#: Stall test of the first Newton solve of a diagnosed trim: it gives up after this many
#: iterations without halving the best residual (newton's default is 6). Where no hover
#: exists, the residual levels off at once and the last iterations, whose line searches
#: halve the step down to 1e-6, are the costliest; the max weight fraction then decides. If
#: the weight can be carried, Newton is run again with the default test from the same
#: guess (the same iterates), so a trim that converges has the same root as before.
QUICK_STALL = 3


def held_body_guess(model: FlightModel, free=STANDARD_FREE, fixed: Mapping | None = None):
    """First guess of the trim: the held-body balance and the linear estimate of x(0).

    Returns ``(x0, params)`` (params: the free ones, rad) or ``None`` when the held-body
    balance has no root inside the default bounds (then the caller keeps its default).
    Only the standard free set (α_d, α_u, φ̄) is supported; other sets return ``None``.
    """
    if set(free) != set(STANDARD_FREE):
        return None
    hb = cached_held_body_problem(model)
    try:
        sol = hb.solve(STANDARD_FREE, fixed=fixed)
    except RuntimeError:
        return None
    box = default_bounds(free)
    if not all(lo < sol[k] < hi for k, (lo, hi) in box.items()):
        return None
    k = np.array([sol[name] for name in KINEMATIC_PARAMETERS])
    return np.array(hb.x0(k), dtype=float).ravel(), {name: sol[name] for name in free}


def shooting_trim(model: FlightModel, *, free=STANDARD_FREE, fixed: Mapping | None = None,
                  x0=None, params: Mapping | None = None, method: str = "single",
                  integrator: str = "cvodes", tol: float = 1e-10, bounds="default",
                  diagnose: bool = True, max_integration_time: float | None = None,
                  progress=None) -> TrimResult:
    """The hover of a symbolic model by shooting (arguments of :func:`trim`).

    ``max_integration_time`` (s) limits each integration over the wingbeat (a time-out
    skips the weight diagnosis);
    ``progress`` receives the solver's line per Newton iteration.

    Raises
    ------
    TrimError
        If the shooting solver fails; with its residual history, the max weight fraction
        (``diagnose``) and a hint.
    """
    free = tuple(free)
    values = model.parameters(fixed)  # validates the names
    hp = cached_hover_problem(model, free)
    fixed_values = {k: float(v) for k, v in values.items() if k not in hp.free}
    # A default-guess trim already solved with these values starts from its answer (the same
    # root: Newton stops at once); a caller's own guess is always used as given.
    default_guess = x0 is None and params is None
    last_key = ("last", hp.free, method, integrator, float(tol),
                tuple(sorted(fixed_values.items())))
    if default_guess and last_key in memo_store(model):
        x_guess, guess = memo_store(model)[last_key]
    else:
        guess = {name: float(values[name]) for name in hp.free}
        x_guess = hp.x0
        held = (held_body_guess(model, hp.free, fixed_values)
                if params is None or x0 is None else None)
        if held is not None:
            if params is None:
                guess.update(held[1])
            if x0 is None:
                x_guess = held[0]
        guess.update(params or {})
        x_guess = x_guess if x0 is None else np.asarray(x0, dtype=float)

    def solve(box, fallback=True, stall=None):
        # Without bounds and with diagnose, no unbounded ipopt after a failed Newton: the
        # max weight fraction decides whether a (bounded) search is worth it.
        prob = orbit_problem(model, hp.free, method=method, integrator=integrator, tol=tol,
                             bounds=box)
        orbit = prob.solve(x_guess, params=guess, fixed=fixed_values, fallback=fallback,
                           max_eval_time=max_integration_time, progress=progress,
                           stall=stall)
        if default_guess and box is None:
            memo_store(model)[last_key] = (np.array(orbit.x0), dict(orbit.params))
        return orbit

    def error(exc, lam, info) -> TrimError:
        carry = "" if lam is None else (
            f"; it carries at most {100 * lam:.3f} % of its weight with these kinematics"
            if lam < 1.0 - _CARRIES else
            f"; it can carry the weight (max fraction {100 * lam:.3f} %), so the guess or the "
            "bounds are at fault" if np.isfinite(lam) else
            "; the max weight fraction could not be computed")
        guess_back = None if info is None else (
            info["x0"], {k: v for k, v in info["params"].items() if k != "_load"})
        if exc.timed_out:
            return TrimError(
                f"no hover of {model.insect.name} with {model.aero.name}: {exc.message} "
                "(an integration over one wingbeat is this slow when the body's dynamics "
                "are far faster than the wingbeat, e.g. a wingbeat frequency much too low "
                "for the masses)", exc.residuals,
                "check kinematics.frequency and the masses in the data, or raise the limit "
                "(max_integration_time=..., periodic-flight analyze --max-integration-time "
                "SECONDS, 0 for none)", reason=exc.reason)
        return TrimError(
            f"no hover of {model.insect.name} with {model.aero.name} and free "
            f"parameters {hp.free}: {exc.message} (last residual {exc.residual:.2g}){carry}",
            exc.residuals,
            "use the nearest hover: periodic_flight.flight.nearest_hover(model) (the smallest "
            "change of 'stroke_amplitude' that makes the trim exist), change the fixed "
            f"kinematics, or start from another guess ({exc.hint})",
            max_weight_fraction=lam, last_guess=guess_back, reason=exc.reason)

    def weight_fraction():
        # λ* depends on the model, the free set, the fixed values and the integrator only:
        # kept with the built problems (nearest_hover after a failed trim reuses it)
        def compute():
            try:
                return max_weight_fraction(model, free=hp.free, fixed=fixed_values,
                                           integrator=integrator)
            except RuntimeError:
                return float("nan"), None

        return memo(model, ("max weight fraction", hp.free, integrator,
                            tuple(sorted(fixed_values.items()))), compute)

    try:
        if isinstance(bounds, str) and bounds == "default":
            # Newton first (fast); bounded ipopt only if it fails or leaves the physical box
            # and the model can carry the weight at all.
            box = default_bounds(hp.free)
            try:
                orbit = solve(None, fallback=not diagnose,
                              stall=QUICK_STALL if diagnose else None)
                inside = all(lo <= orbit.params[k] <= hi for k, (lo, hi) in box.items())
            except ShootingError as exc:
                inside = False
                if exc.timed_out:  # no diagnosis is worth its time
                    raise error(exc, None, None) from exc
                if diagnose:
                    lam, info = weight_fraction()
                    if lam < 1.0 - _CARRIES:
                        raise error(exc, lam, info) from exc
                    if exc.reason == ShootingError.STALLED:
                        # it can carry the weight: Newton again with the default stall test
                        # (the quick one may have stopped an iteration that converges)
                        try:
                            orbit = solve(None, fallback=False)
                            inside = all(lo <= orbit.params[k] <= hi
                                         for k, (lo, hi) in box.items())
                        except ShootingError as again:
                            if again.timed_out:
                                raise error(again, None, None) from again
            if not inside:
                orbit = solve(box)
        else:
            orbit = solve(bounds)
    except TrimError:
        raise
    except ShootingError as exc:
        lam, info = weight_fraction() if diagnose and not exc.timed_out else (None, None)
        raise error(exc, lam, info) from exc
    return trim_result(model, hp, orbit, fixed_values)
