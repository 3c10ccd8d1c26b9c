r"""What the model can carry, and the nearest hover (model reference §8).

When the standard trim (free α_d, α_u, φ̄) has no solution with the given kinematics, two
questions have answers that are cheap next to a failed root search:

* **max weight fraction** λ*: the largest λ for which the weight λ·m g is carried on a periodic
  orbit with zero cycle means of u, w, θ (the other kinematics fixed). The equations of motion
  are affine in g, so ``f_λ = f₀ + λ (f₁ - f₀)`` with f₁ (f₀) the right-hand side with
  (without) gravity, and

  .. math:: \lambda^* = \max_{x_0, p, \lambda} \lambda \ \text{s.t.}\ G(x_0, p; \lambda) = 0 .

* **nearest hover**: the smallest relative change δ of one other kinematic datum v (default the
  stroke amplitude Φ) for which the standard trim exists,

  .. math:: \min_{x_0, p, v} \bigl((v - v_0)/v_0\bigr)^2 \quad\text{s.t.}\quad G(x_0, p; v) = 0 .

Both optima are folds of a one-parameter family of *square* shooting problems, and are found
as such, without an optimiser through the integrator. Hold one free parameter s (the *sweep*,
default the first, α_d) at a value and free the optimised quantity (λ or v) instead: the
shooting equations are square again,

.. math:: G(x_0, p_{\setminus s}, v;\ s) = 0 \quad\Rightarrow\quad v(s),

and ``v(s)`` is smooth where the family is a graph over s. Its derivative comes for free from
the Newton Jacobian at the root: with s free and the point condition ``s - s_target = 0`` the
Jacobian J is square and :math:`dz/ds_\text{target} = J^{-1} e_\text{last}`. The optimum is a
1-D problem in s: bracket the sign change of ``φ'(s)`` (φ = -λ or ((v - v₀)/v₀)²) by steps
that double, then a safeguarded secant (Illinois) on φ', each evaluation a Newton solve of
the same problem warm-started by the tangent predictor :math:`z + (dz/ds)\,Δs`.

At the nearest hover's optimum the two trims in α of the standard problem merge (its 7×7
Jacobian is singular), so the reported hover is the standard trim, by Newton, at
``v = v_0 (1 + δ (1 + margin))``, just past the fold, where the root is isolated.

No model coefficient is changed: only the weight scale λ (a diagnostic) or a kinematic datum.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..shooting import PeriodicOrbitProblem, ShootingError
from ..shooting._newton import newton
from ._eom import KINEMATIC_PARAMETERS, FlightModel
from ._hover import STANDARD_FREE, hover_problem

__all__ = ["NearestHover", "max_weight_fraction", "nearest_hover"]

#: Name of the fixed parameter that holds the sweep parameter's value.
_TARGET = "_sweep"


@dataclass(frozen=True)
class _Point:
    """One solved member of the family: sweep s, unknowns z, tangent dz/ds, objective φ, φ'."""

    s: float
    z: np.ndarray
    dz: np.ndarray
    value: float
    dvalue: float
    phi: float
    dphi: float
    iterations: int


def _family(prob: PeriodicOrbitProblem, value_index: int, objective, tol: float):
    """``solve(s, start)``: the family member at sweep s from a neighbour (None if Newton fails).

    ``objective(v, dv) -> (φ, φ')`` of the optimised unknown v and its derivative in s.
    """
    n = prob.spec.nx * prob.nodes + len(prob.spec.free)
    e_last = np.zeros(n)
    e_last[-1] = 1.0  # the point condition s - s_target = 0 is the last equation

    def solve(s, start: _Point | None = None, z0=None):
        z_guess = z0 if start is None else start.z + start.dz * (s - start.s)
        c = prob._fixed_vector(None, {_TARGET: s})
        root = newton(prob._newton, prob._residual, z_guess, c, tol)
        if not root.converged:
            return None
        try:
            dz = np.linalg.solve(root.J, e_last)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(dz)):
            return None
        phi, dphi = objective(root.z[value_index], dz[value_index])
        return _Point(float(s), root.z, dz, float(root.z[value_index]),
                      float(dz[value_index]), phi, dphi, root.iterations)

    return solve


def _minimise(solve, first: _Point, lo: float, hi: float, step: float, max_iter: int,
              vtol: float):
    """Minimise φ(s) on [lo, hi] from ``first``: bracket the sign change of φ', then Illinois.

    Stops when the bracket is shorter than 1e-7 max(1, |s|), or at a fold of v when the
    predicted remaining change of v, (dv/ds)² / (2 |d²v/ds²|), is below ``vtol``.

    Returns ``(point, status, evaluations, history)``; status ``"fold"`` (φ' = 0 inside) or
    ``"bound"`` (φ still falls at a bound of s).

    Raises
    ------
    RuntimeError
        If Newton fails at every step towards the optimum (down to a step of 1e-6).
    """
    xtol = 1e-7 * max(1.0, abs(first.s))
    history, evals = [first], 1
    a = first
    if a.dphi == 0.0:
        return a, "fold", evals, history
    h = -math.copysign(step, a.dphi)
    # ---- bracket: steps that double, towards decreasing φ --------------------------------
    while True:
        s_new = min(hi, max(lo, a.s + h))
        if abs(s_new - a.s) < xtol:
            return a, "bound", evals, history
        b = solve(s_new, a)
        evals += 1
        if b is None:  # no member there (or Newton failed from the predictor): shorter step
            h *= 0.5
            if abs(h) < 1e-6:
                raise RuntimeError(f"the family cannot be continued beyond s = {a.s:.6g} "
                                   "(Newton fails at every step)")
            continue
        history.append(b)
        if np.sign(b.dphi) != np.sign(a.dphi):
            break
        a, h = b, 2.0 * h
        if evals > max_iter:
            raise RuntimeError(f"no optimum bracketed in {max_iter} steps (last s = {a.s:.6g})")
    # ---- refine: Illinois (regula falsi with halving) on φ' ------------------------------
    left, right = (a, b) if a.s < b.s else (b, a)
    fl, fr = left.dphi, right.dphi
    side = 0
    best = min(left, right, key=lambda pt: abs(pt.dphi))
    while right.s - left.s > xtol and evals <= max_iter:
        s_new = left.s - fl * (right.s - left.s) / (fr - fl)
        width = right.s - left.s
        if not left.s + 1e-3 * width < s_new < right.s - 1e-3 * width:
            s_new = 0.5 * (left.s + right.s)
        near = left if abs(s_new - left.s) < abs(s_new - right.s) else right
        p = solve(s_new, near)
        evals += 1
        if p is None:
            p = solve(0.5 * (left.s + right.s), near)
            evals += 1
            if p is None:
                raise RuntimeError(f"Newton fails inside the bracket [{left.s:.6g}, "
                                   f"{right.s:.6g}] of the optimum")
        history.append(p)
        best = p
        curvature = (right.dvalue - left.dvalue) / (right.s - left.s)
        if p.dphi == 0.0 or abs(p.s - near.s) < xtol or (
                curvature != 0 and p.dvalue ** 2 / (2 * abs(curvature)) <= vtol):
            return p, "fold", evals, history
        if np.sign(p.dphi) == np.sign(fl):
            left, fl = p, p.dphi
            if side == -1:
                fr *= 0.5
            side = -1
        else:
            right, fr = p, p.dphi
            if side == 1:
                fl *= 0.5
            side = 1
    if right.s - left.s <= xtol:
        return best, "fold", evals, history
    raise RuntimeError(f"the optimum in [{left.s:.6g}, {right.s:.6g}] did not converge in "
                       f"{max_iter} solves (raise max_iter)")


def _fold_search(f, g, x0, params, value: str, sweep: str | None, objective, *, bounds,
                 fixed, period, integrator, tol, max_iter, step):
    """The optimum over the sweep parameter of the square family (see the module docstring).

    ``params`` holds every free parameter with its guess, ``value`` among them.
    """
    names = list(params)
    if sweep is None:
        sweep = next(n for n in names if n != value)
    if sweep not in names or sweep == value:
        raise ValueError(f"sweep={sweep!r}: must be one of the free parameters {names} other "
                         f"than {value!r}")
    fixed = dict(fixed or {})
    fixed[_TARGET] = float(params[sweep])
    # integrated 10x finer than the Newton test ‖G‖∞ ≤ tol, so that the noise of the
    # integration stays below it
    prob = PeriodicOrbitProblem(f, x0, period, params=dict(params), fixed=fixed,
                                mean_conditions=[g],
                                point_conditions=[lambda x, p: p[sweep] - p[_TARGET]],
                                integrator=integrator, tol=0.1 * tol)
    nx, free = prob.spec.nx, list(prob.spec.free)
    k = nx + free.index(value)
    z0 = np.concatenate([np.asarray(x0, float).ravel(), [float(params[n]) for n in free]])
    solve = _family(prob, k, objective, tol)
    first = solve(float(params[sweep]), z0=z0)
    if first is None:
        raise RuntimeError(f"no periodic orbit with {sweep} = {params[sweep]:.6g} held and "
                           f"{value} free from the guess: give a better x0 or params")
    lo, hi = (bounds or {}).get(sweep, (-np.inf, np.inf))
    point, status, evals, history = _minimise(solve, first, lo, hi, step, max_iter,
                                              0.1 * tol * max(1.0, abs(first.value)))
    c = prob._fixed_vector(None, {_TARGET: point.s})
    G = np.array(prob._residual(point.z, c)[0], dtype=float).ravel()
    outside = [n for n in free if n in (bounds or {})
               and not bounds[n][0] <= point.z[nx + free.index(n)] <= bounds[n][1]]
    if outside:
        status += f" (outside the bounds of {outside})"
    return point, {"x0": point.z[:nx], "params": dict(zip(free, point.z[nx:].tolist())),
                   "G": G, "residual": float(np.max(np.abs(G))), "status": status,
                   "iterations": evals, "sweep": sweep,
                   "history": [(pt.s, pt.value) for pt in history],
                   "curvature": _curvature(history, point, k), "tangent": point.dz}


def _curvature(history, point: _Point, k: int) -> float:
    """d²v/ds² at the optimum: secant of the tangents dv/ds of it and its nearest neighbour."""
    others = [pt for pt in history if pt.s != point.s]
    if not others:
        return float("nan")
    q = min(others, key=lambda pt: abs(pt.s - point.s))
    return float((point.dz[k] - q.dz[k]) / (point.s - q.s))


def max_load_fraction(f_unloaded, f_loaded, g, x0, params, *, bounds=None, fixed=None,
                      period=1.0, integrator="cvodes", tol=1e-9, max_iter=60, sweep=None,
                      step=0.02):
    r"""Largest load fraction λ with a periodic orbit of ``f₀ + λ (f₁ - f₀)`` (generic).

    Parameters
    ----------
    f_unloaded, f_loaded : callable
        ``f(t, x, p)`` without and with the full load (the system must be affine in the load).
    g : callable
        Cycle-mean conditions ``g(t, x, p)`` (their number = number of free parameters).
    x0 : array_like
        Guess of the state at t = 0.
    params : dict
        Free parameters and guesses (a dict name → value).
    bounds : dict, optional
        name → (lower, upper) of the free parameters (the sweep stays inside its bounds).
    fixed : dict, optional
        Fixed parameters, passed to f by name.
    period, integrator, tol
        Orbit period, shooting integrator and tolerance of each Newton solve.
    max_iter : int
        Most members of the family solved.
    sweep : str, optional
        The free parameter held and swept (default the first of ``params``).
    step : float
        First step of the sweep (units of the sweep parameter).

    Returns
    -------
    lam : float
        λ* (the maximum of λ(s) over the sweep s).
    orbit : dict
        ``x0``, ``params`` (with the load ``_load``), ``residual`` (‖G‖∞ at the optimum),
        ``status`` (``"fold"`` or ``"bound"``), ``iterations`` (members solved), ``sweep``,
        ``history`` ((s, λ) of each member).

    Raises
    ------
    RuntimeError
        If no orbit is found from the guess, or the family cannot be continued.

    Notes
    -----
    ``λ(s)``: with s held, the unknowns (x₀, p without s, λ) match the equations; λ* =
    max_s λ(s), a fold of the standard problem in λ (see the module docstring).
    """
    guess = dict(params)
    guess.setdefault("_load", 1.0)

    def as_column(v):
        return ca.vertcat(*v) if isinstance(v, (list, tuple)) else v

    def f(t, x, p):
        f0, f1 = as_column(f_unloaded(t, x, p)), as_column(f_loaded(t, x, p))
        return f0 + p["_load"] * (f1 - f0)

    point, info = _fold_search(f, g, x0, guess, "_load", sweep,
                               lambda v, dv: (-v, -dv), bounds=bounds, fixed=fixed,
                               period=period, integrator=integrator, tol=tol,
                               max_iter=max_iter, step=step)
    info.pop("G")
    return point.value, info


def min_relative_change(f, g, x0, params, vary, original, *, bounds=None, fixed=None,
                        period=1.0, integrator="cvodes", tol=1e-9, max_iter=60, sweep=None,
                        step=0.02):
    r"""Smallest relative change of the free parameter ``vary`` giving a periodic orbit (generic).

    Minimises :math:`((v - v_0)/v_0)^2` over the one-parameter family of periodic orbits with
    the cycle-mean conditions ``g`` and ``params`` (``vary`` among them) free: the sweep
    parameter s is held, v solved for, and the minimum over s found (module docstring).

    Parameters
    ----------
    f, g : callable
        ``f(t, x, p)`` and the cycle-mean conditions ``g(t, x, p)``.
    x0 : array_like
        Guess of the state at t = 0.
    params : dict
        Free parameters and guesses, ``vary`` among them.
    vary : str
        The parameter whose change is minimised.
    original : float
        Its original value v₀.
    bounds, fixed, period, integrator, tol, max_iter, sweep, step
        As :func:`max_load_fraction`.

    Returns
    -------
    value : float
        The optimal v (v₀ to the solver's tolerance when the family crosses v₀).
    info : dict
        ``x0``, ``params`` (all free, at the optimum), ``G``, ``residual``, ``status``,
        ``iterations``, ``sweep``, ``history``.
    """
    v0 = float(original)
    point, info = _fold_search(
        f, g, x0, dict(params), vary, sweep,
        lambda v, dv: (((v - v0) / v0) ** 2, 2.0 * (v - v0) * dv / v0 ** 2), bounds=bounds,
        fixed=fixed, period=period, integrator=integrator, tol=tol, max_iter=max_iter,
        step=step)
    return point.value, info


def _trim_bounds(free):
    from ._trim import _default_bounds

    return _default_bounds(free)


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
    from ._trim import _built, cached_hover_problem

    start = time.perf_counter()
    free = tuple(free)
    names = list(free)
    hp1 = cached_hover_problem(model, free)
    hp0 = _built(model, ("hover, no gravity", free),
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
    lam, info = max_load_fraction(_rhs(hp0), _rhs(hp1), _mean_conditions, xg, guess,
                                  bounds=_trim_bounds(names), fixed=fixed_values,
                                  integrator=integrator, tol=tol, sweep=names[0])
    info["time_s"] = time.perf_counter() - start
    return lam, info


def _rhs(hp):
    """``f(t, x, p)`` of a hover problem with every kinematic parameter passed by name."""
    return lambda t, x, p: hp.f_all(t, x, ca.vertcat(*[p[n] for n in KINEMATIC_PARAMETERS]))


def _mean_conditions(t, x, p):
    return ca.vertcat(x[0], x[1], x[3])


def _held_max_load(model: FlightModel, free, fixed_values):
    """The held-body λ*: maximum over α_d of λ with (α_u, φ̄, λ) balancing the held body.

    Returns ``(x0, params)`` (params with ``_load``) or None (other free sets, no balance).
    """
    from scipy.optimize import minimize_scalar

    from ._trim import cached_held_body_problem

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


@dataclass(frozen=True, repr=False)
class NearestHover:
    """The nearest hover: the standard trim after the smallest change of one kinematic datum.

    Attribute access falls through to :attr:`trim` (a :class:`TrimResult`), so it is used like
    one; every output should say that ``vary`` was changed by ``change``.

    Attributes
    ----------
    trim : TrimResult
        The (Newton-converged) standard trim at the changed datum.
    vary : str
        The kinematic datum changed (e.g. ``"stroke_amplitude"``).
    original, value : float
        Its data value and the value used (rad).
    change : float
        Relative change ``value / original - 1`` used (0 when the trim exists unchanged).
    fold_change : float
        The minimal relative change found by the optimiser (the fold; ``change`` exceeds it
        by ``margin``).
    max_weight_fraction : float or None
        λ* with the original datum (None when not computed).
    time_s : float
        Wall time of the search.
    """

    trim: object
    vary: str
    original: float
    value: float
    change: float
    fold_change: float
    max_weight_fraction: float | None
    time_s: float

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(object.__getattribute__(self, "trim"), name)

    def describe(self) -> str:
        """One line for every output: which datum was changed, by how much."""
        return (f"nearest hover: {self.vary} changed by {100 * self.change:+.3f} % "
                f"({math.degrees(self.original):.4g}° → {math.degrees(self.value):.4g}°)")

    def __repr__(self) -> str:
        return f"NearestHover({self.describe()}; {self.trim!r})"

    def plot(self, *, fig=None):
        """As :meth:`TrimResult.plot`, with the change of the datum in the title."""
        fig = self.trim.plot(fig=fig)
        fig.suptitle(f"{self.trim!r}\n{self.describe()}", fontsize="medium")
        return fig


def nearest_hover(model: FlightModel, *, vary: str = "stroke_amplitude", free=STANDARD_FREE,
                  fixed=None, x0=None, params=None, integrator="cvodes", tol=1e-10,
                  margin=1e-3, max_iter=100) -> NearestHover:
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

    Returns
    -------
    NearestHover

    Raises
    ------
    TrimError
        If no change of ``vary`` within its bounds gives a hover, or the final trim fails.

    Notes
    -----
    If the standard trim exists unchanged (Newton converges inside the physical box), the
    result has ``change = 0``. Otherwise :func:`min_relative_change` finds the fold: with
    α_d (the first of ``free``) held, (x₀, the other free parameters, v) solve the square
    shooting problem, and v(α_d) is minimised over α_d (see the module docstring); Newton then
    trims at the changed v, started on the tangent of the family near the fold.
    """
    from ._trim import TrimError, trim

    start = time.perf_counter()
    free = tuple(free)
    if vary in free:
        raise ValueError(f"vary={vary!r}: must not be one of the free parameters {free}")
    base = model.parameters(fixed)
    v0 = float(base[vary])
    try:
        res = trim(model, free=free, fixed=fixed, x0=x0, params=params, integrator=integrator,
                   tol=tol)
        return NearestHover(res, vary, v0, v0, 0.0, 0.0, None, time.perf_counter() - start)
    except TrimError as exc:
        return _nearest_after(model, exc, vary=vary, free=free, fixed=fixed, x0=x0,
                              params=params, integrator=integrator, tol=tol, margin=margin,
                              max_iter=max_iter, start=start)


def _nearest_after(model, exc, *, vary, free, fixed, x0, params, integrator, tol, margin,
                   max_iter, start):
    """:func:`nearest_hover` once the unchanged trim has failed with ``exc`` (a TrimError)."""
    from ._trim import TrimError, cached_hover_problem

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
            _rhs(hp), _mean_conditions, xg, guess, vary, v0, bounds=_trim_bounds(names),
            fixed=fixed_values, integrator=integrator, tol=max(tol, 1e-9),
            max_iter=max_iter, sweep=free[0])
    except RuntimeError as err:
        raise TrimError(f"nearest hover of {model.insect.name}: no change of {vary} within "
                        f"{_trim_bounds([vary])[vary]} rad found to give a hover ({err})", (),
                        "free other parameters, vary another datum, or give x0/params",
                        max_weight_fraction=lam) from err
    fold = value_opt / v0 - 1.0
    change = fold * (1.0 + margin) if fold != 0 else 0.0
    if abs(change) < margin * 1e-3:
        change = math.copysign(margin * 1e-3, fold or 1.0)
    value = v0 * (1.0 + change)
    res = _trim_past_fold(model, free, vary, value, value_opt, info, fixed_values,
                          integrator, tol)
    return NearestHover(res, vary, v0, value, change, fold, lam, time.perf_counter() - start)


def _trim_past_fold(model, free, vary, value, value_fold, info, fixed_values, integrator, tol):
    """The standard trim at ``vary = value`` just past the fold at ``value_fold``.

    Near the fold the two trims lie at s* ± δs, δs = √(2 (v - v*) / v''(s*)), along the
    tangent of the family; the one at s* - δs (for the sweep α_d: the lower angle of attack,
    the branch that continues to the ordinary trim as v grows) is tried first, then the other,
    then the fold point itself.
    """
    from ._trim import (
        TrimError,
        _default_bounds,
        _trim_result,
        cached_hover_problem,
        orbit_problem,
    )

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
    box = _default_bounds(free)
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
            return _trim_result(model, cached_hover_problem(model, free), orbit, fixed2)
    raise TrimError(f"nearest hover of {model.insect.name}: the trim at {vary} = {value:.6g} "
                    f"just past the fold ({value_fold:.6g}) did not converge"
                    + (f": {last.message}" if last else ""),
                    () if last is None else last.residuals, "raise margin")
