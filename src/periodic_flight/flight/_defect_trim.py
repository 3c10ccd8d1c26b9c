r"""Hover trim of a numeric (non-differentiable) aerodynamic model by defect correction.

A numeric model (``symbolic = False``, e.g. a CFD model) cannot go into the CasADi shooting
problem of :func:`trim`. Defect correction trims a symbolic *base* model (quasi-steady by
default) corrected by the tabulated difference between the two models along the current orbit:

    L_k(t, x, ẋ) = L_base(t, x, ẋ) + ΔL_k(t),
    ΔL_{k+1}(t_i) = L_num(t_i, x_k(t_i), ẋ_k(t_i)) - L_base(t_i, x_k(t_i), ẋ_k(t_i)),

ΔL_0 = 0, x_k the orbit (and p_k the kinematics) of the trim of ``base + ΔL_k``
(:class:`CorrectedAero`). Each iteration costs one trim of a symbolic model and **one**
numeric evaluation (all the orbit samples in one ``loads_numeric`` call). At a fixed point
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
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from ..aero import AeroModel
from ._eom import FlightModel
from ._hover import STANDARD_FREE, hover_problem
from ._numeric_aero import (
    SAMPLES,
    CorrectedAero,
    check_loads,
    orbit_samples,
    uniform_phase,
)
from ._trim import TrimError, TrimResult, trim

__all__ = ["NumericTrimResult", "trim_numeric", "numeric_trim_residual"]


@dataclass(frozen=True, repr=False)
class NumericTrimResult(TrimResult):
    """A hover of a numeric aerodynamic model found by defect correction.

    A :class:`TrimResult` (usable wherever one is: :func:`linearize` with
    :func:`tabulated_model`, :func:`stability_analysis`, ``analyze``), with:

    * ``aero`` the numeric model's name, ``solver`` ``"defect-correction"``,
      ``iterations`` the defect-correction iterations (= numeric evaluations);
    * ``residual`` the numeric trim residual of the module notes (units of §5);
    * ``aero_loads`` and ``mean_aero`` the *numeric* loads along the orbit (interpolated to
      ``timepts``), ``inertial_loads``, ``orbit`` and ``problem`` those of the last corrected
      symbolic trim.

    Attributes
    ----------
    residual_history : (k,) ndarray
        Numeric trim residual after each iteration.
    base : str
        Name of the symbolic base model.
    phase : (n,) ndarray
        Samples (wingbeats) of the numeric runs.
    numeric_loads : (n, 3) ndarray
        Numeric loads (X_A, Z_A, M_A) on the orbit at ``phase`` (SI).
    correction : (n, 3) ndarray
        ΔL = numeric - base loads on the orbit at ``phase`` (SI).
    base_trim : TrimResult
        The last symbolic trim (of ``base + ΔL``), the orbit returned.
    """

    residual_history: np.ndarray = field(default=None)
    base: str = ""
    phase: np.ndarray = field(default=None)
    numeric_loads: np.ndarray = field(default=None)
    correction: np.ndarray = field(default=None)
    base_trim: TrimResult = field(default=None)

    def __repr__(self) -> str:
        angles = ", ".join(f"{k}={v:.3f}°" for k, v in self.params_deg.items()
                           if k in self.free)
        return (f"NumericTrimResult({self.insect}, {self.aero} by defect correction on "
                f"{self.base}: {angles}; residual={self.residual:.1e}, {self.iterations} "
                "iterations)")

    def plot(self, *, fig=None):
        """The trim plot and, below it, the residual history (log scale).

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        fig = fig or plt.figure(figsize=(11, 8), layout="constrained")
        top, bottom = fig.subfigures(2, 1, height_ratios=(3, 1))
        TrimResult.plot(self, fig=top)
        ax = bottom.subplots()
        ax.semilogy(np.arange(1, self.residual_history.size + 1), self.residual_history, "o-")
        ax.set_xlabel("defect-correction iteration (numeric evaluations)")
        ax.set_ylabel("numeric trim residual")
        return fig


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
    fixed = {k: v for k, v in trim_result.params.items() if k not in free}
    hp = hover_problem(model, free=free, fixed=fixed)
    p = np.array([trim_result.params[k] for k in free], dtype=float)
    f = hp.f

    def rhs(t, y):
        xdot = np.asarray(f(t, y[:4], p), dtype=float).ravel()
        return np.concatenate([xdot, [y[0], y[1], y[3]]])

    x0 = np.asarray(trim_result.x0, dtype=float)
    sol = solve_ivp(rhs, (0.0, 1.0), np.concatenate([x0, np.zeros(3)]), method="DOP853",
                    rtol=rtol, atol=1e-3 * rtol)
    if not sol.success:
        raise TrimError(f"integration of the orbit with {model.aero!r} failed: {sol.message}")
    end = sol.y[:, -1]
    per, means = end[:4] - x0, end[4:]
    return {"periodicity": per, "means": means,
            "residual": float(max(np.abs(per).max(), np.abs(means).max()))}


def _default_base() -> AeroModel:
    from ..aero import QuasiSteady

    return QuasiSteady()


def trim_numeric(model: FlightModel, *, base: AeroModel | None = None, tol: float = 1e-4,
                 max_iter: int = 15, samples: int = SAMPLES, free=STANDARD_FREE,
                 fixed: Mapping | None = None, x0=None, params: Mapping | None = None,
                 interpolation: str = "bspline", anderson: int = 3,
                 start: Mapping | None = None, progress: Callable | None = None,
                 trim_options: Mapping | None = None) -> NumericTrimResult:
    r"""Hover of a numeric aerodynamic model by defect correction on a symbolic base model.

    Parameters
    ----------
    model : FlightModel
        Insect and numeric aerodynamic model (``model.aero.loads_numeric`` is all that is
        used; a symbolic model works too, as a check).
    base : AeroModel, optional
        Symbolic base model; default :class:`~periodic_flight.aero.QuasiSteady` with its
        default coefficients.
    tol : float
        Tolerance on the numeric trim residual (module notes; units of §5). A change δα of
        the angles of attack shows as a defect of about (∂Z̄/∂α)/m* δα in w over a wingbeat
        (≈ 0.03 δα for the dronefly), so 1e-4 leaves the angles within ~0.2° (measured: 0.14°
        at 3.8e-5, 0.001° at 1.3e-6 for the tested stand-in); a numeric model's own noise
        (a CFD model's cycle-convergence tolerance, divided by m*) bounds what can be reached.
    max_iter : int
        Most defect-correction iterations (numeric evaluations).
    samples : int
        Uniform samples per wingbeat of each numeric evaluation (the correction table).
    free, fixed, x0, params
        As :func:`trim` (free kinematic parameters, values of the fixed ones, first guesses).
    interpolation : {"bspline", "linear"}
        Periodic interpolation of ΔL between samples (a cubic B-spline through the samples
        by default: the piecewise-linear table has a kink at every sample, which makes each
        integration of the orbit, hence each trim, about twice as slow).
    anderson : int
        Memory m of Anderson acceleration of the iteration on ΔL (0: plain defect
        correction); see Notes.
    start : mapping, optional
        Kinematic parameters (rad) of a first numeric run with the body held at rest
        (x ≡ 0), whose ΔL seeds the iteration instead of ΔL = 0: for a numeric model whose
        hover lies far from the base model's, or whose flow is irregular at the base model's
        hover (a 2D section flow at a small angle of attack). Not counted as an iteration.
    progress : callable, optional
        Called with a one-line message after each iteration (e.g. ``print``).
    trim_options : mapping, optional
        Further keywords of each symbolic :func:`trim` (``integrator``, ``tol``, ...).

    Returns
    -------
    NumericTrimResult

    Raises
    ------
    TrimError
        If the residual is not below ``tol`` after ``max_iter`` iterations, if it grows three
        times in a row (the iteration diverges: the base model's derivatives are too far from
        the numeric model's), or if a symbolic trim fails; with the residual history.

    Notes
    -----
    See the module notes: ``ΔL_{k+1} = L_num(x_k) - L_base(x_k)`` on the samples, re-trim,
    until ``r_k < tol``. The orbit returned is x_k, the one the last numeric run was made on
    (its residual is measured, not estimated). Both models are evaluated with the orbit's
    accelerations ẋ_k(t), so the added-mass loads are corrected too.

    Anderson acceleration (Walker & Ni 2011): with ``G(ΔL_k)`` the new table and ``f_k =
    G(ΔL_k) - ΔL_k``, the next table is ``G(ΔL_k) - ΔG γ``, γ minimising ``‖f_k - ΔF γ‖₂`` over
    the last m differences ΔF, ΔG of f and G (loads scaled to §5 units); the memory restarts
    when the residual grows. The map depends on ΔL only through the 7 trim unknowns, so a
    small memory captures it; the residual is always that of the orbit the last numeric run
    was made on.

    Examples
    --------
    >>> from periodic_flight.aero import WANG_2004, QuasiSteady
    >>> from periodic_flight.flight import FlightModel, load_insect
    >>> from periodic_flight.flight._defect_trim import trim_numeric
    >>> other = QuasiSteady(coefficients=WANG_2004, added_mass="acceleration")
    >>> hover = trim_numeric(FlightModel(load_insect("dronefly"), other))   # doctest: +SKIP
    >>> hover.residual_history                                             # doctest: +SKIP
    """
    base = _default_base() if base is None else base
    if not isinstance(base, AeroModel) or not base.symbolic:
        raise ValueError(f"base={base!r}: a symbolic AeroModel is needed (e.g. QuasiSteady())")
    if not (np.isfinite(tol) and tol > 0) or int(max_iter) < 1:
        raise ValueError(f"tol={tol}, max_iter={max_iter}: need tol > 0 and max_iter >= 1")
    say = progress or (lambda msg: None)
    phase = uniform_phase(samples)
    insect, period = model.insect, model.scales.time
    name = type(model.aero).__name__
    options = dict(trim_options or {})
    correction = np.zeros((phase.size, 3))
    if start is not None:
        correction = _start_correction(model, base, phase, start, name)
        say(f"{insect.name}: defect correction seeded by a held-body run at "
            + ", ".join(f"{k}={np.degrees(v):.2f}°" for k, v in dict(start).items()))
    guess_x, guess_p = x0, params
    history: list[float] = []
    grew = 0
    memory: list = []
    scale = np.array([model.scales.force, model.scales.force, model.scales.moment])
    for k in range(int(max_iter)):
        corrected = FlightModel(insect, CorrectedAero.from_samples(
            base, phase, correction, period, interpolation), gravity=model.gravity)
        try:
            tr = trim(corrected, free=free, fixed=fixed, x0=guess_x, params=guess_p,
                      **options)
        except TrimError as exc:
            raise TrimError(
                f"defect correction of {name} on {type(base).__name__}: the trim of the "
                f"corrected base model failed at iteration {k + 1}: {exc}", history,
                "start from another guess (x0, params), use a base model closer to the "
                "numeric one, or check that the numeric model can carry the weight",
                max_weight_fraction=exc.max_weight_fraction,
                last_guess=exc.last_guess) from exc
        t, x, xdot = orbit_samples(corrected, tr, phase)
        wing = corrected.wing_motion(dict(tr.params))
        numeric = check_loads(model.aero.loads_numeric(wing, t, x, xdot), phase.size, name)
        new = numeric - check_loads(base.loads_numeric(wing, t, x, xdot), phase.size,
                                    type(base).__name__)
        measured = FlightModel(insect, CorrectedAero.from_samples(
            base, phase, new, period, interpolation), gravity=model.gravity)
        r = numeric_trim_residual(measured, tr)["residual"]
        history.append(r)
        angles = ", ".join(f"{n}={tr.params_deg[n]:.4f}°" for n in tr.free)
        say(f"{insect.name}: defect correction iteration {k + 1}: numeric trim residual "
            f"{r:.3e} ({angles})")
        if r < tol:
            return _result(tr, model, base, phase, numeric, new, history)
        grew = grew + 1 if len(history) > 1 and r > history[-2] else 0
        if grew >= 3:
            break
        if grew:
            memory.clear()
        correction = _anderson(memory, correction, new, scale, anderson)
        guess_x, guess_p = tr.x0, {n: tr.params[n] for n in tr.free}
    why = ("diverges (the residual grew three times in a row)" if grew >= 3 else
           f"did not reach tol={tol:g} in {len(history)} iterations")
    raise TrimError(
        f"defect correction of {name} on {type(base).__name__} {why}; residual history "
        f"{np.array2string(np.asarray(history), precision=3)}", history,
        "raise max_iter, or use a base model whose derivatives are closer to the numeric "
        "model's (the iteration contracts by ‖1 - J_base⁻¹ J_num‖ per step)")


def _start_correction(model: FlightModel, base, phase, start: Mapping, name: str):
    """ΔL = numeric − base loads with the body held at rest and the kinematics ``start``."""
    unknown = set(start) - set(model.parameters())
    if unknown:
        raise ValueError(f"start: unknown kinematic parameters {sorted(unknown)}; use "
                         f"{sorted(model.parameters())} (rad)")
    wing = model.wing_motion(dict(start))
    t = phase * model.scales.time
    x, xdot = np.zeros((phase.size, 4)), np.zeros((phase.size, 4))
    numeric = check_loads(model.aero.loads_numeric(wing, t, x, xdot), phase.size, name)
    return numeric - check_loads(base.loads_numeric(wing, t, x, xdot), phase.size,
                                 type(base).__name__)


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


def _result(tr: TrimResult, model: FlightModel, base, phase, numeric, correction,
            history) -> NumericTrimResult:
    sc = model.scales
    scale = np.array([sc.force, sc.force, sc.moment])
    nd = numeric / scale
    ts = np.asarray(tr.timepts)
    loads = np.stack([np.interp(ts, phase, nd[:, i], period=1.0) for i in range(3)])
    fields = {f.name: getattr(tr, f.name) for f in dataclasses.fields(TrimResult)}
    fields.update(aero=type(model.aero).__name__, residual=float(history[-1]),
                  iterations=len(history), solver="defect-correction", aero_loads=loads,
                  mean_aero=nd.mean(axis=0))
    fields.update(aero_loads=_frozen(loads), mean_aero=_frozen(nd.mean(axis=0)))
    return NumericTrimResult(**fields, residual_history=_frozen(history),
                             base=type(base).__name__, phase=_frozen(phase),
                             numeric_loads=_frozen(numeric), correction=_frozen(correction),
                             base_trim=tr)


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a
