r"""Hover trim of a numeric (non-differentiable) aerodynamic model by defect correction (§8).

A numeric model (``symbolic = False``, e.g. a CFD model) cannot go into the CasADi shooting
problem of the symbolic trim. Defect correction trims a symbolic *base* model (quasi-steady by
default) corrected by the tabulated difference between the two models along the current orbit:

    L_k(t, x, ẋ) = L_base(t, x, ẋ) + ΔL_k(t),
    ΔL_{k+1}(t_i) = L_num(t_i, x_k(t_i), ẋ_k(t_i)) - L_base(t_i, x_k(t_i), ẋ_k(t_i)),

ΔL_0 = 0, x_k the orbit (and p_k the kinematics) of the trim of ``base + ΔL_k``
(:class:`CorrectedAero`). Each iteration costs one trim of a symbolic model and **one**
numeric evaluation (all the orbit samples in one ``loads_many`` call). At a fixed point
the corrected loads equal the numeric ones along the orbit, so the orbit is a hover of the
numeric model; the base model only supplies the Jacobian of the iteration, which converges
linearly with the rate ‖1 - J_base⁻¹ J_num‖ (how much the derivatives of the two models
differ).

The numeric trim residual (what is measured, cheaply)
    After the numeric run on x_k, the orbit equations are integrated over one wingbeat from
    x_k(0) with the kinematics p_k and the loads ``L_base + ΔL_{k+1}`` (the numeric loads
    along x_k, interpolated between the samples, plus the base model's response to the
    small departure from x_k), giving x̃(t). The residual is

        r_k = max(‖x̃(1) - x̃(0)‖∞, |∫₀¹ ũ dt|, |∫₀¹ w̃ dt|, |∫₀¹ θ̃ dt|)

    in the units of §5 (u, w per U, q per wingbeat, θ in rad): the periodicity defect and the
    mean conditions of §8 at the current unknowns (x_k(0), p_k), i.e. the shooting residual of
    the numeric hover to first order in the change of loads. It needs no further numeric run.

Accuracy of the numeric loads: the residual's noise floor
    The residual differences numeric loads, so their own error sets a floor under it. A model
    with flow memory returns the loads of a flow run until they repeat; stopped at a
    cycle-to-cycle change below 10⁻³ (the vortex lattice's ``cycle_tol``), the hawkmoth's
    lattice loads near its trim are 1.0e-4, 3.1e-4, 1.0e-4 (X, Z, M, relative rms) from the
    converged cycle, and that error alone gives a residual of 5.9e-5; a constant error of
    1e-4 of the rms pitching moment gives 3.2e-4 (the hawkmoth's small pitch inertia in the
    units of §5; the dronefly's is 18 times larger). That is the order of ``trim_tol`` and of
    where the secant steps stalled (3.6e-4): the iteration differenced noise. Each iteration
    therefore takes its numeric loads through ``loads_many``, the call of the ±Δ table: the
    vortex lattice continues such runs to a change below 10⁻⁵ (``RESTART_TOL``), error
    2.5e-6 … 7.3e-6, residual 1.2e-6, a floor far below ``trim_tol``; the converged
    iteration's run is then the orbit run of the ±Δ table (a cache hit), so the trim and the
    LTP model see the same loads. A model without its own ``loads_many`` is called as before.

Where the base model's Jacobian is too far off (``NumericOptions.fallback``)
    Once the residual r has grown twice (until then the plain iteration with Anderson mixing
    runs unchanged, so a case that converges with a single growth, like the dronefly with
    the vortex lattice, is not changed), the default takes Newton steps in the 7 trim
    unknowns with the numeric model's own Jacobian and derivatives
    (:mod:`._defect_newton`); ``"secant"`` takes the Broyden steps below; ``"none"`` stops
    when r grows three times in a row.

    With G(ΔL) the new table of one iteration (trim of ``base + ΔL``, numeric run on its
    orbit, ``L_num - L_base``) and f(ΔL) = G(ΔL) - ΔL (tables in §5 units, flattened), the
    trim is the root f = 0 and the plain iteration ΔL ← ΔL + f is Newton's step with the
    inverse Jacobian H₀ = -1: the Jacobian the base model implies (G' = 0, i.e. J_num =
    J_base). Its rate is the spectral radius of 1 - J_base⁻¹ J_num; above 1 it diverges.
    With ``fallback="secant"`` each further table is

        ΔL_t = ΔL_a - λ H f_a,
        H ← H + (s - H y) sᵀH / (sᵀ H y),   s = ΔL_t - ΔL_a,  y = f_t - f_a

    (Broyden's "good" update of the inverse Jacobian, H seeded by H₀ and the pairs of all
    the iterations so far), a the accepted iteration (least r). Backtracking: a trial that
    lowers r is accepted and λ doubles (at most 1), otherwise λ halves; below λ = 1/16 the
    iteration raises :class:`TrimError`. G depends on ΔL mostly through the 7 trim unknowns,
    so f' ≈ -1 + (rank ≤ 7) and a few secant pairs correct H₀ in the directions that matter
    (it also depends on ΔL through the orbit's shape, which the base model's derivatives
    set: the reason the Newton steps carry the numeric model's derivatives).
    Measured: a base model 0.45 × the numeric one (rate -1.22: the plain iteration's
    residual grows 22 % per step) reaches 6.3e-6 at the 4th iteration (dronefly, trim_tol
    1e-4), 1.1e-7 at the 8th (trim_tol 1e-6). The hawkmoth with the vortex lattice: from
    diverging to a noisy decrease (3.6e-4 after 15 iterations with the loads stopped at
    10⁻³); with them converged to 10⁻⁵ the same history to two digits for nine iterations
    (the secant steps overshoot; the noise was not what set the rate), then a lattice flow
    that does not repeat (docs/trim.rst, docs/vortex-lattice.rst; measured before the
    lattice's wake passed through the wings, ``penetration="none"``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping

import numpy as np

from .._frozen import frozen_array
from .._quadrature import periodic_mean, uniform_phase
from ..aero import check_loads
from ._corrected import CorrectedAero
from ._defect_newton import newton_steps
from ._eom import FlightModel
from ._options import NumericOptions
from ._runs import orbit_samples
from ._shoot import shoot
from ._shooting_trim import shooting_trim
from ._stage_cache import stage_cache, stage_key
from ._trim_result import DefectCorrection, TrimError, TrimResult

__all__ = ["CorrectedAero", "defect_trim", "numeric_trim_residual"]


def numeric_trim_residual(model: FlightModel, trim_result: TrimResult, *,
                          rtol: float = 1e-10) -> dict:
    r"""Periodicity defect and mean conditions of the hover, integrated with ``model``.

    Parameters
    ----------
    model : FlightModel
        A symbolic model (e.g. base + ΔL of the latest numeric run, or a tabulated model).
    trim_result : TrimResult
        Supplies x(0), the free and fixed kinematic parameters.
    rtol : float
        Relative tolerance of the integration (DOP853; absolute 1e-3 rtol).

    Returns
    -------
    dict
        ``periodicity`` (4,) x(1) - x(0), ``means`` (3,) ∫₀¹ (u, w, θ) dt, ``residual`` the
        largest magnitude of both (units of §5).
    """
    free = tuple(trim_result.free)
    p = np.array([trim_result.params[k] for k in free], dtype=float)
    return shoot(model, free, trim_result.params, trim_result.x0, p, rtol=rtol)


def defect_trim(model: FlightModel, *, options: NumericOptions | None = None,
                free=None, fixed: Mapping | None = None, x0=None,
                params: Mapping | None = None, progress: Callable | None = None,
                **shooting) -> TrimResult:
    r"""Hover of a numeric aerodynamic model by defect correction on a symbolic base model.

    Parameters
    ----------
    model : FlightModel
        Insect and numeric aerodynamic model (``model.aero.loads_numeric`` is all that is
        used; a symbolic model works too, as a check).
    options : NumericOptions, optional
        ``base``, ``trim_tol``, ``max_iter``, ``samples``, ``interpolation``, ``anderson``,
        ``fallback``, ``start`` (see :class:`NumericOptions`).
    free, fixed, x0, params
        As :func:`trim` (free kinematic parameters, values of the fixed ones, first guesses).
    progress : callable, optional
        Called with a one-line message after each iteration (e.g. ``print``).
    **shooting
        Further keywords of each symbolic trim (``integrator``, ``tol``, ...).

    Returns
    -------
    TrimResult
        ``solver`` ``"defect-correction"``, ``iterations`` the numeric evaluations,
        ``residual`` and ``residual_history`` the numeric trim residual (module notes),
        ``aero_loads`` and ``mean_aero`` the *numeric* loads along the orbit (interpolated to
        ``timepts``), ``inertial_loads``, ``orbit`` and ``problem`` those of the last
        corrected symbolic trim; ``defect`` the numeric loads and the correction table.

    Raises
    ------
    TrimError
        If the residual is not below ``trim_tol`` after ``max_iter`` iterations, if the
        Newton step halved four times (``fallback="newton"``) or the secant step halved to
        1/16 (``"secant"``) still raises it (``"none"``: if it grows three times in a row),
        or if a symbolic trim fails; with the residual history.

    Notes
    -----
    See the module notes: ``ΔL_{k+1} = L_num(x_k) - L_base(x_k)`` on the samples, re-trim,
    until ``r_k < trim_tol``. The orbit returned is x_k, the one the last numeric run was made
    on (its residual is measured, not estimated). Both models are evaluated with the orbit's
    accelerations ẋ_k(t), so the added-mass loads are corrected too.

    Anderson acceleration (Walker & Ni 2011): with ``G(ΔL_k)`` the new table and ``f_k =
    G(ΔL_k) - ΔL_k``, the next table is ``G(ΔL_k) - ΔG γ``, γ minimising ``‖f_k - ΔF γ‖₂`` over
    the last m differences ΔF, ΔG of f and G (loads scaled to §5 units); the memory restarts
    when the residual grows. The map depends on ΔL mostly through the 7 trim unknowns, so a
    small memory captures it; the residual is always that of the orbit the last numeric run
    was made on.

    Once the residual has grown twice, Newton steps with the numeric model's own Jacobian
    (``fallback="newton"``) or Broyden steps seeded by the base model's (``"secant"``) take
    over (module notes).
    """
    options = options or NumericOptions()
    base = options.base_aero
    say = progress or (lambda msg: None)
    phase = uniform_phase(options.samples)
    insect, period = model.insect, model.scales.time
    name = model.aero.name
    trims = dict(shooting, **({} if free is None else {"free": free}), fixed=fixed)
    scale = np.array([model.scales.force, model.scales.force, model.scales.moment])

    def corrected(table):
        return FlightModel(insect, CorrectedAero.from_samples(
            base, phase, table, period, options.interpolation), gravity=model.gravity)

    def iteration(table, guess_x, guess_p, k):
        """Trim of base + table, the numeric run on its orbit, the new table, the residual."""
        try:
            tr = shooting_trim(corrected(table), x0=guess_x, params=guess_p, **trims)
        except TrimError as exc:
            raise TrimError(
                f"defect correction of {name} on {base.name}: the trim of the "
                f"corrected base model failed at iteration {k + 1}: {exc}", history,
                "start from another guess (x0, params), use a base model closer to the "
                "numeric one, or check that the numeric model can carry the weight",
                max_weight_fraction=exc.max_weight_fraction,
                last_guess=exc.last_guess, reason=exc.reason) from exc
        t, x, xdot = orbit_samples(model, tr, phase)
        wing = model.wing_motion(dict(tr.params))
        # through loads_many, as the ±Δ table's orbit run: a model with flow memory converges
        # these runs as tightly as the runs it differences (module notes, *Accuracy*)
        # (one call, in this process: no executor to ship a wing's closure to)
        numeric = check_loads(model.aero.loads_many([(wing, t, x, xdot)])[0], phase.size,
                              name)
        new = numeric - check_loads(base.loads_numeric(wing, t, x, xdot), phase.size,
                                    base.name)
        return tr, numeric, new, numeric_trim_residual(corrected(new), tr)["residual"]

    history: list[float] = []

    def _converged(tr, numeric, new, table, guess_x, guess_p):
        """Store the converged trim's inputs in the stage cache; the result."""
        if key is not None:
            names = [] if guess_p is None else list(guess_p)
            cache.store(key, {
                "correction": table, "history": np.asarray(history),
                "guess_x": np.zeros(0) if guess_x is None else np.asarray(guess_x, float),
                "guess_names": np.array(names, dtype=str),
                "guess_values": np.array([guess_p[n] for n in names], dtype=float)})
        return _result(tr, model, base, phase, numeric, new, history)

    # a converged trim of this model, options and guesses is kept in the model's run cache
    # (flight._stage_cache): replayed, its last iteration gives the same numbers bit for bit
    cache = stage_cache(model)
    key = None if cache is None else stage_key(
        "defect-trim", model, options=_option_inputs(options, base), trims=trims, x0=x0,
        params=params)
    entry = None if key is None else cache.load(key)
    if entry is not None:
        history = [float(v) for v in entry["history"][:-1]]
        guess_p = (dict(zip(entry["guess_names"].tolist(), entry["guess_values"].tolist()))
                   if entry["guess_names"].size else params)
        tr, numeric, new, r = iteration(entry["correction"], entry["guess_x"]
                                        if entry["guess_x"].size else None, guess_p,
                                        len(history))
        if r < options.trim_tol:
            say(f"{insect.name}: defect correction read from the cache ({len(history) + 1} "
                f"iterations): numeric trim residual {r:.3e}")
            return _result(tr, model, base, phase, numeric, new, history + [r])
        history = []  # not converged any more (another machine, other libraries): afresh
    correction = np.zeros((phase.size, 3))
    if options.start is not None:
        correction = _start_correction(model, base, phase, options.start)
        say(f"{insect.name}: defect correction seeded by a held-body run at "
            + ", ".join(f"{k}={np.degrees(v):.2f}°" for k, v in dict(options.start).items()))
    guess_x, guess_p = x0, params
    grew = grown = 0  # growths of the residual in a row, and in all
    memory: list = []
    points: list = []  # (table, f, r) of every iteration, tables and f scaled to §5 units
    best = None  # (r, trim, new table) of the least residual
    secant: _Secant | None = None
    for k in range(int(options.max_iter)):
        tr, numeric, new, r = iteration(correction, guess_x, guess_p, k)
        history.append(r)
        angles = ", ".join(f"{n}={tr.params_deg[n]:.4f}°" for n in tr.free)
        say(f"{insect.name}: defect correction iteration {k + 1}: numeric trim residual "
            f"{r:.3e} ({angles})")
        if r < options.trim_tol:
            return _converged(tr, numeric, new, correction, guess_x, guess_p)
        if best is None or r < best[0]:
            best = (r, tr, new)
        points.append(((correction / scale).ravel(), ((new - correction) / scale).ravel(), r))
        grew = grew + 1 if len(history) > 1 and r > history[-2] else 0
        grown += bool(grew)
        if grown >= 2 and options.fallback == "newton":
            say(f"{insect.name}: the residual has grown twice; Newton steps with {name}'s "
                "own Jacobian from the least residual so far")
            _, start, start_new = best
            tr, numeric, new, *inputs = newton_steps(
                model, base, phase, tuple(start.free), dict(start.params), (start, start_new),
                polish=iteration, options=options, history=history, say=say)
            return _converged(tr, numeric, new, *inputs)
        if secant is None and grown >= 2 and options.fallback == "secant":
            secant = _Secant(points)
            say(f"{insect.name}: the residual has grown twice; secant (Broyden) steps from "
                "now on")
        if secant is not None:
            step = secant.next(*points[-1])
            if step is None:
                break
            correction = step.reshape(correction.shape) * scale
        else:
            if grew >= 3:
                break
            if grew:
                memory.clear()
            correction = _anderson(memory, correction, new, scale, int(options.anderson))
        guess_x, guess_p = tr.x0, {n: tr.params[n] for n in tr.free}
    if secant is not None and len(history) < int(options.max_iter):
        why = (f"diverges (the secant step, halved to {secant.smallest:g} of its length, "
               "still raised the residual)")
    elif grew >= 3 and secant is None:
        why = "diverges (the residual grew three times in a row)"
    else:
        why = f"did not reach trim_tol={options.trim_tol:g} in {len(history)} iterations"
    shown = np.array2string(np.asarray(history), formatter={"float_kind": "{:.3g}".format})
    raise TrimError(
        f"defect correction of {name} on {base.name} {why}; residual history {shown}", history,
        "raise NumericOptions.max_iter, or use a base model whose derivatives are closer to "
        "the numeric model's (the iteration contracts by ‖1 - J_base⁻¹ J_num‖ per step)")


def _option_inputs(options: NumericOptions, base) -> dict:
    """What of ``options`` determines the trim: every field but the executor, and the base.

    The executor only says where the runs go; the base model enters as it resolves
    (``base_aero``). A new field of :class:`NumericOptions` enters the key by itself.
    """
    return {"options": dataclasses.replace(options, executor=None, base=None), "base": base}


def _start_correction(model: FlightModel, base, phase, start: Mapping):
    """ΔL = numeric − base loads with the body held at rest and the kinematics ``start``."""
    unknown = set(start) - set(model.parameters())
    if unknown:
        raise ValueError(f"start: unknown kinematic parameters {sorted(unknown)}; use "
                         f"{sorted(model.parameters())} (rad)")
    wing = model.wing_motion(dict(start))
    t = phase * model.scales.time
    x, xdot = np.zeros((phase.size, 4)), np.zeros((phase.size, 4))
    numeric = check_loads(model.aero.loads_numeric(wing, t, x, xdot), phase.size,
                          model.aero.name)
    return numeric - check_loads(base.loads_numeric(wing, t, x, xdot), phase.size, base.name)


def _anderson(memory: list, current, new, scale, depth: int) -> np.ndarray:
    """Next correction table: Anderson mixing of the last ``depth`` steps (plain if 0)."""
    g = (new / scale).ravel()
    f = g - (current / scale).ravel()
    memory.append((f, g))
    del memory[:-(depth + 1)]
    if depth <= 0 or len(memory) < 2:
        return new
    dF = np.column_stack([b[0] - a[0] for a, b in zip(memory[:-1], memory[1:])])
    dG = np.column_stack([b[1] - a[1] for a, b in zip(memory[:-1], memory[1:])])
    gamma = np.linalg.lstsq(dF, f, rcond=None)[0]
    return (g - dG @ gamma).reshape(new.shape) * scale


class _Secant:
    r"""Broyden's "good" update of the inverse Jacobian of ``f(ΔL) = G(ΔL) - ΔL``, backtracking.

    ``H`` starts at ``-1`` (the plain defect correction, i.e. the base model's Jacobian) and
    takes the secant pairs of all the iterations so far; each trial is ``ΔL_a + λ s``,
    ``s = -H f_a`` from the accepted point a (the one of least residual). A trial that lowers
    the residual is accepted (λ doubles, at most 1); one that does not halves λ. Every trial
    updates ``H`` with ``(ΔL_t - ΔL_a, f_t - f_a)``. Below λ = 1/16, :meth:`next` gives None.
    """

    def __init__(self, points: list):
        self.H = -np.eye(points[0][0].size)
        for (x0, f0, _), (x1, f1, _) in zip(points[:-1], points[1:]):
            self._update(x1 - x0, f1 - f0)
        self.accepted = min(points, key=lambda p: p[2])
        self.lam = 1.0
        self.smallest = 1.0
        self.pending = self.accepted is not points[-1]  # points[-1] is a failed full step

    def _update(self, s, y):
        Hy = self.H @ y
        den = s @ Hy
        if abs(den) > 1e-12 * np.linalg.norm(s) * np.linalg.norm(Hy):
            self.H += np.outer(s - Hy, s @ self.H) / den

    def next(self, x, f, r):
        """The next table (scaled, flat) after the trial ``(x, f, r)``, or None."""
        xa, fa, ra = self.accepted
        if x is not xa and not self.pending:
            self._update(x - xa, f - fa)
            if r < ra:
                self.accepted, self.lam = (x, f, r), min(1.0, 2.0 * self.lam)
            else:
                self.lam /= 2.0
        self.pending = False
        self.smallest = min(self.smallest, self.lam)
        if self.lam < 1.0 / 16.0:
            return None
        xa, fa, _ = self.accepted
        return xa - self.lam * (self.H @ fa)


def _result(tr: TrimResult, model: FlightModel, base, phase, numeric, correction,
            history) -> TrimResult:
    sc = model.scales
    scale = np.array([sc.force, sc.force, sc.moment])
    nd = numeric / scale
    ts = np.asarray(tr.timepts)
    loads = np.stack([np.interp(ts, phase, nd[:, i], period=1.0) for i in range(3)])
    return dataclasses.replace(
        tr, aero=model.aero.name, residual=float(history[-1]), iterations=len(history),
        solver="defect-correction", aero_loads=loads, mean_aero=periodic_mean(phase, nd),
        residual_history=frozen_array(history),
        defect=DefectCorrection(base=base.name, phase=phase, numeric_loads=numeric,
                                correction=correction, base_trim=tr))
