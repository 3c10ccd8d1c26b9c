"""Hover trim: a thin user of :func:`periodic_flight.shooting.find_periodic_orbit`.

Solves the 7×7 problem of the model reference §8 — x(1) = x(0) and zero cycle means of u, w, θ,
unknowns x(0) and (α_d, α_u, φ̄) — or any other selection of free kinematic parameters.

Two things make a trim cheap:

* the first guess is the *held-body* trim (:func:`._hover.held_body_problem`: the cycle-mean
  loads balance the weight with the body held at x = 0, three equations, a quadrature, no
  ODE) and x(0) its linear estimate, so that Newton starts within a fraction of a degree;
* the CasADi problem (:class:`~periodic_flight.shooting.PeriodicOrbitProblem`) is built once
  per model, free set, method, integrator, tolerance and bounds and kept on the model
  instance (it goes with the model); the fixed kinematic parameters are values of the
  built problem, changed at each solve without rebuilding.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import casadi as ca
import numpy as np

from ..shooting import PeriodicOrbit, PeriodicOrbitProblem, ShootingError
from ._eom import KINEMATIC_PARAMETERS, FlightModel
from ._hover import STANDARD_FREE, HeldBodyProblem, HoverProblem, held_body_problem, hover_problem

__all__ = ["TrimError", "TrimResult", "trim"]

#: λ* above 1 - this counts as carrying the weight (the optimiser's tolerance).
_CARRIES = 1e-6


class TrimError(RuntimeError):
    """The hover could not be found; carries the residual history and a hint.

    Attributes
    ----------
    residuals : ndarray
        ‖G‖∞ per iteration of the shooting solver.
    hint : str
        What to change.
    max_weight_fraction : float or None
        The largest fraction of the weight the model carries on a periodic orbit with the given
        fixed kinematics (see :func:`max_weight_fraction`); None when not computed.
    last_guess : tuple or None
        ``(x0, params)`` of the max-weight orbit (a warm start for :func:`nearest_hover`).
    """

    def __init__(self, message: str, residuals=(), hint: str = "", *,
                 max_weight_fraction: float | None = None, last_guess=None):
        self.residuals = np.asarray(residuals, dtype=float).reshape(-1)
        self.hint = hint
        self.max_weight_fraction = max_weight_fraction
        self.last_guess = last_guess
        super().__init__(message + (f"\nhint: {hint}" if hint else ""))

    @property
    def residual(self) -> float:
        """The last residual (nan if none)."""
        return float(self.residuals[-1]) if self.residuals.size else float("nan")


@dataclass(frozen=True, repr=False)
class TrimResult:
    """A converged hover of the longitudinal model (units of the model reference §5).

    Attributes
    ----------
    insect, aero : str
        Names of the insect and of the aerodynamic model.
    free : tuple of str
        Free kinematic parameters.
    params : Mapping[str, float]
        All kinematic parameters (rad), free and fixed.
    params_deg : Mapping[str, float]
        The same in degrees.
    x0 : (4,) ndarray
        (u, w, q, θ)(0) on the orbit.
    residual : float
        ‖G‖∞ of the shooting equations.
    iterations : int
        Root-finder iterations.
    solver : str
        ``"newton"`` or ``"ipopt"``.
    timepts : (nt,) ndarray
        Samples over one period, 0 … 1.
    states : (4, nt) ndarray
        Orbit at ``timepts``.
    aero_loads, inertial_loads : (3, nt) ndarray
        (X_A, Z_A, M_A) and the wing inertial reactions (X_I, Z_I, M_I) along the orbit.
    mean_aero : (3,) ndarray
        Cycle means of X_A, Z_A, M_A (in hover -Z_A ≈ weight*).
    weight_nd : float
        m* g*, the weight in force units of §5.
    orbit : PeriodicOrbit
        The shooting solver's result (monodromy, multipliers, ``linearize``).
    problem : HoverProblem
        The CasADi functions f, g used.
    """

    insect: str
    aero: str
    free: tuple
    params: Mapping
    params_deg: Mapping
    x0: np.ndarray
    residual: float
    iterations: int
    solver: str
    timepts: np.ndarray
    states: np.ndarray
    aero_loads: np.ndarray
    inertial_loads: np.ndarray
    mean_aero: np.ndarray
    weight_nd: float
    orbit: PeriodicOrbit = field(repr=False)
    problem: HoverProblem = field(repr=False)

    def state(self, t):
        """Orbit state at times t (periods): (4,) or (4, nt) ndarray."""
        return self.orbit.orbit(t)

    def __repr__(self) -> str:
        angles = ", ".join(f"{k}={v:.3f}°" for k, v in self.params_deg.items()
                           if k in self.free)
        return (f"TrimResult({self.insect}, {self.aero}: {angles}; residual="
                f"{self.residual:.1e}, {self.iterations} {self.solver} iterations)")

    def plot(self, *, fig=None):
        """Orbit states and aerodynamic vs wing-inertial loads over one wingbeat.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        fig = fig or plt.figure(figsize=(11, 6), layout="constrained")
        axes = fig.subplots(2, 4, sharex=True)
        rows = (self.states[0], self.states[1], self.states[2], np.degrees(self.states[3]))
        for ax, vals, label in zip(axes[0], rows, ("u / U", "w / U", "q T", "θ (deg)")):
            ax.plot(self.timepts, vals)
            ax.set_title(label)
        for k, (ax, name) in enumerate(zip(axes[1], ("X", "Z", "M"))):
            ax.plot(self.timepts, self.aero_loads[k], label=f"{name}_A (aerodynamic)")
            ax.plot(self.timepts, self.inertial_loads[k], label=f"{name}_I (wing inertia)")
            ax.set_xlabel("t / T")
            ax.legend(fontsize="small")
        axes[1, 3].axis("off")
        fig.suptitle(repr(self), fontsize="medium")
        return fig


def _store(model: FlightModel) -> dict:
    """The model's cache of built problems, ``{key: object}``, kept on the instance.

    On the instance (not in a module-level mapping) because the cached problems refer to the
    model: the cache goes with it.
    """
    return model.__dict__.setdefault("_built_problems", {})


def _built(model: FlightModel, key, build):
    """The object ``build()`` made for ``model`` and ``key`` (built on first use, then kept)."""
    store = _store(model)
    if key not in store:
        store[key] = build()
    return store[key]


def cached_hover_problem(model: FlightModel, free=STANDARD_FREE) -> HoverProblem:
    """:func:`hover_problem` with the default fixed values, built once per model and free set.

    Use :meth:`HoverProblem.with_fixed` or its ``f_all`` for other fixed values.
    """
    free = tuple(free)
    return _built(model, ("hover", free), lambda: hover_problem(model, free=free))


def cached_held_body_problem(model: FlightModel) -> HeldBodyProblem:
    """:func:`held_body_problem`, built once per model."""
    return _built(model, ("held",), lambda: held_body_problem(model))


def orbit_problem(model: FlightModel, free=STANDARD_FREE, *, method="single",
                  integrator="cvodes", tol=1e-10, bounds=None) -> PeriodicOrbitProblem:
    """The shooting problem of the hover, built once per model and options.

    Free parameters ``free``; the other kinematic parameters are *fixed* parameters of the
    problem (pass their values to ``solve(fixed=...)``). Built from the default guess (α =
    35°, x0 = 0), so that the integrator it chooses does not depend on the caller's guess.
    """
    hp = cached_hover_problem(model, free)
    box = None if bounds is None else {k: (float(lo), float(hi))
                                       for k, (lo, hi) in sorted(bounds.items())}
    key = ("orbit", hp.free, method, integrator, float(tol),
           None if box is None else tuple(box.items()))

    def build():
        def f(t, x, p):
            return hp.f_all(t, x, ca.vertcat(*[p[name] for name in KINEMATIC_PARAMETERS]))

        def g(t, x, p):
            return ca.vertcat(x[0], x[1], x[3])

        return PeriodicOrbitProblem(
            f, hp.x0, 1.0, params=dict(zip(hp.free, hp.p0.tolist())), fixed=dict(hp.fixed),
            mean_conditions=[g], method=method, integrator=integrator, tol=tol, bounds=box,
            names=list(hp.states))

    return _built(model, key, build)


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
    box = _default_bounds(free)
    if not all(lo < sol[k] < hi for k, (lo, hi) in box.items()):
        return None
    k = np.array([sol[name] for name in KINEMATIC_PARAMETERS])
    return np.array(hb.x0(k), dtype=float).ravel(), {name: sol[name] for name in free}


def _default_bounds(free) -> dict:
    # Exclude the mirrored and beyond-the-peak roots: 0 < α < 80°, |φ̄| < 60°.
    limits = {"alpha_d": (math.radians(1.0), math.radians(80.0)),
              "alpha_u": (math.radians(1.0), math.radians(80.0)),
              "phi_bar": (-math.radians(60.0), math.radians(60.0)),
              "stroke_amplitude": (math.radians(10.0), math.pi)}
    return {name: limits[name] for name in free}


def trim(model: FlightModel, *, free=STANDARD_FREE, fixed: Mapping | None = None,
         x0=None, params: Mapping | None = None, method: str = "single",
         integrator: str = "cvodes", tol: float = 1e-10, bounds="default",
         diagnose: bool = True, nearest: bool = False) -> TrimResult:
    """Find the hover: the periodic orbit with zero cycle-mean u, w and θ.

    Parameters
    ----------
    model : FlightModel
        Insect and (symbolic) aerodynamic model.
    free : sequence of str
        Free kinematic parameters (default α_d, α_u, φ̄); see :func:`hover_problem`.
    fixed : mapping, optional
        Values (rad) of the other kinematic parameters.
    x0 : (4,) array_like, optional
        Guess of (u, w, q, θ)(0); default zeros.
    params : mapping, optional
        Guesses (rad) of the free parameters; default the held-body balance (the cycle-mean
        loads carry the weight with the body held at x = 0, :func:`held_body_guess`), else α
        = 35°, φ̄ from the §6 estimate. Default x0: the linear estimate of the held body.
    method, integrator, tol
        Passed to :func:`periodic_flight.shooting.find_periodic_orbit`.
    bounds : "default", dict or None
        Parameter bounds (rad). ``"default"``: Newton first; if it fails or ends outside
        1° < α < 80°, ``|φ̄| < 60°`` (mirrored or beyond-the-peak roots), the bounded problem is
        solved by ipopt and polished by Newton. A dict: bounded from the start. ``None``: plain
        Newton.
    diagnose : bool, default True
        When Newton fails, compute the largest fraction of the weight the model carries with
        these kinematics (:func:`max_weight_fraction`, a few Newton solves); below 1 raise
        :class:`TrimError` at once (no bounded feasibility search), stating it.
    nearest : bool, default False
        When the model cannot carry the weight, return :func:`nearest_hover` (``vary=
        "stroke_amplitude"``) instead of raising; check ``result.change`` and say so.

    Returns
    -------
    TrimResult
        (a :class:`NearestHover` if ``nearest`` and the unchanged trim does not exist).

    Raises
    ------
    TrimError
        If the shooting solver fails; with its residual history, the max weight fraction
        (``diagnose``) and a hint.

    Notes
    -----
    Unknowns ``z = (x(0), p)``; equations ``Φ(1; x(0), p) - x(0) = 0`` and ``∫₀¹ (u, w, θ) dt
    = 0`` (model reference §8), with ``ẋ = f(t, x, p)`` of :func:`hover_problem`. The CasADi
    problem is built once per model and options (:func:`orbit_problem`); a second trim of the
    same model builds nothing.
    """
    started = time.perf_counter()
    free = tuple(free)
    values = model.parameters(fixed)  # validates the names
    hp = cached_hover_problem(model, free)
    fixed_values = {k: float(v) for k, v in values.items() if k not in hp.free}
    # A default-guess trim already solved with these values starts from its answer (the same
    # root: Newton stops at once); a caller's own guess is always used as given.
    default_guess = x0 is None and params is None
    last_key = ("last", hp.free, method, integrator, float(tol),
                tuple(sorted(fixed_values.items())))
    if default_guess and last_key in _store(model):
        x_guess, guess = _store(model)[last_key]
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

    def solve(box, fallback=True):
        # Without bounds and with diagnose, no unbounded ipopt after a failed Newton: the
        # max weight fraction decides whether a (bounded) search is worth it.
        prob = orbit_problem(model, hp.free, method=method, integrator=integrator, tol=tol,
                             bounds=box)
        orbit = prob.solve(x_guess, params=guess, fixed=fixed_values, fallback=fallback)
        if default_guess and box is None:
            _store(model)[last_key] = (np.array(orbit.x0), dict(orbit.params))
        return orbit

    def fail(exc, lam=None, info=None):
        error = _error(exc, lam, info)
        if nearest and lam is not None and lam < 1.0 - _CARRIES:
            from ._nearest import _nearest_after

            # the failed trim and λ* are known: straight to the search of the fold
            return _nearest_after(model, error, vary="stroke_amplitude", free=hp.free,
                                  fixed=fixed, x0=x0, params=params, integrator=integrator,
                                  tol=tol, margin=1e-3, max_iter=100, start=started)
        raise error from exc

    def _error(exc, lam, info):
        carry = "" if lam is None else (
            f"; it carries at most {100 * lam:.3f} % of its weight with these kinematics"
            if lam < 1.0 - _CARRIES else
            f"; it can carry the weight (max fraction {100 * lam:.3f} %), so the guess or the "
            "bounds are at fault" if np.isfinite(lam) else
            "; the max weight fraction could not be computed")
        guess_back = None if info is None else (
            info["x0"], {k: v for k, v in info["params"].items() if k != "_load"})
        return TrimError(
            f"no hover of {model.insect.name} with {type(model.aero).__name__} and free "
            f"parameters {hp.free}: {exc.message} (last residual {exc.residual:.2g}){carry}",
            exc.residuals,
            "use the nearest hover: periodic_flight.flight.nearest_hover(model) or "
            "trim(..., nearest=True) (the smallest change of 'stroke_amplitude' that makes the "
            "trim exist), change the fixed kinematics, or start from another guess "
            f"({exc.hint})", max_weight_fraction=lam, last_guess=guess_back)

    def weight_fraction():
        # λ* depends on the model, the free set, the fixed values and the integrator only:
        # kept with the built problems (nearest_hover after a failed trim reuses it)
        from ._nearest import max_weight_fraction

        def compute():
            try:
                return max_weight_fraction(model, free=hp.free, fixed=fixed_values,
                                           integrator=integrator)
            except RuntimeError:
                return float("nan"), None

        return _built(model, ("max weight fraction", hp.free, integrator,
                              tuple(sorted(fixed_values.items()))), compute)

    try:
        if isinstance(bounds, str) and bounds == "default":
            # Newton first (fast); bounded ipopt only if it fails or leaves the physical box
            # and the model can carry the weight at all.
            box = _default_bounds(hp.free)
            try:
                orbit = solve(None, fallback=not diagnose)
                inside = all(lo <= orbit.params[k] <= hi for k, (lo, hi) in box.items())
            except ShootingError as exc:
                inside = False
                if diagnose:
                    lam, info = weight_fraction()
                    if lam < 1.0 - _CARRIES:
                        return fail(exc, lam, info)
            if not inside:
                orbit = solve(box)
        else:
            orbit = solve(bounds)
    except ShootingError as exc:
        lam, info = weight_fraction() if diagnose else (None, None)
        return fail(exc, lam, info)

    return _trim_result(model, hp, orbit, fixed_values)


def _trim_result(model: FlightModel, hp: HoverProblem, orbit: PeriodicOrbit,
                 fixed_values: Mapping) -> TrimResult:
    """The :class:`TrimResult` of a converged orbit of :func:`orbit_problem`."""
    p_free = np.array([orbit.params[name] for name in hp.free])
    values = dict(fixed_values)
    values.update(dict(zip(hp.free, p_free.tolist())))
    k = np.array([values[name] for name in KINEMATIC_PARAMETERS])
    ts, xs = orbit.timepts, orbit.states
    n = ts.size
    aero, inertial = (np.array(v) for v in
                      hp.loads_all.map(n)(ts[None, :], xs, np.tile(k[:, None], n)))
    mean_aero = np.trapezoid(aero, ts, axis=1) / (ts[-1] - ts[0])
    return TrimResult(
        insect=model.insect.name, aero=type(model.aero).__name__, free=hp.free,
        params=MappingProxyType(values),
        params_deg=MappingProxyType({k: math.degrees(v) for k, v in values.items()}),
        x0=np.asarray(orbit.x0, dtype=float), residual=float(orbit.residual),
        iterations=int(orbit.iterations), solver=orbit.solver, timepts=ts, states=xs,
        aero_loads=aero, inertial_loads=inertial, mean_aero=mean_aero,
        weight_nd=model.scales.weight_nd, orbit=orbit, problem=hp.with_fixed(fixed_values))
