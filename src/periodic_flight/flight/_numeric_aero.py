r"""Flight analysis with a numeric (non-differentiable) aerodynamic model: the ±Δ runs of §9.

A numeric :class:`~periodic_flight.aero.AeroModel` (``symbolic = False``, e.g. a CFD model)
only answers :meth:`~periodic_flight.aero.AeroModel.loads_numeric`: loads at sample times
for a given body-motion history. This module turns such runs into the symbolic models the
flight pipeline needs:

* :class:`CorrectedAero` — a symbolic base model plus a tabulated periodic correction ΔL(t)
  (the model that :func:`trim_numeric` re-trims);
* :func:`tabulated_model` — the first-order model of the model reference §9 from the orbit run
  and six ±Δ runs, ``L(t, x) = L₀(t) + D(t)(x - x₀(t))``, ``D[:, j] = (L₊ - L₋)/(2Δ_j)``
  (a :class:`~periodic_flight.aero.Tabulated`); ``linearize(FlightModel(insect, tab), trim)``
  then gives A(t) with the inertial and gravity terms exact by AD;
* :func:`linearize_numeric` — that LTP model with the control matrix B(t) completed by ±δp
  runs (a :class:`Tabulated` model does not see the kinematic parameters, so its AD B(t)
  holds only the wing-inertial part).

Conventions of every numeric run (what a numeric model is called with)
    ``aero.loads_numeric(wing, t, x, xdot)`` with ``t`` (n,) increasing sample times in
    [0, T) (s), ``x`` (n, 4) the body motion (u, w, q, θ) at those times and ``xdot`` (n, 4)
    its time derivative (SI). A ±Δ run shifts one of u, w, q by a constant, so its ``xdot``
    is that of the orbit (rate derivatives are neglected, §9). Runs are independent: with an
    ``executor`` (anything with ``submit(fn, *args) -> future`` and ``future.result()``) they
    are submitted together as ``submit(aero.loads_numeric, wing, t, x, xdot)``. The
    :class:`WingMotion` carries its kinematics as a closure, which the standard pickle cannot
    ship: use a :class:`concurrent.futures.ThreadPoolExecutor` (for a thread-safe model), an
    executor that serialises closures (cloudpickle-based), or the model's own ``tabulate``.
"""

from __future__ import annotations

import dataclasses
import inspect
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..aero import AeroModel, Tabulated, WingMotion
from ..ltp import LTPSystem, SampledMatrix, ltp
from ._eom import STATES, FlightModel

__all__ = ["CorrectedAero", "orbit_samples", "tabulated_model", "linearize_numeric"]

#: Default number of uniform samples per wingbeat of every numeric run.
SAMPLES = 256


@dataclass(frozen=True, eq=False)
class CorrectedAero(AeroModel):
    r"""A symbolic base model plus a periodic correction table: ``L = L_base + ΔL(t)`` (SI).

    Parameters
    ----------
    base : AeroModel
        Symbolic model (its loads, derivatives and added mass are kept).
    correction : Tabulated
        ΔL(t) (its derivatives are zero: the correction does not depend on the state).

    Notes
    -----
    ``L(t, x, ẋ) = L_base(t, x, ẋ) + ΔL(t)``; along the orbit x_k on which ΔL = L_numeric −
    L_base was sampled, L equals the numeric loads at the samples (model of :func:`trim_numeric`).
    """

    base: AeroModel
    correction: Tabulated

    symbolic = True

    def __post_init__(self):
        if not self.base.symbolic:
            raise ValueError(f"base={self.base!r} has no symbolic path; use a symbolic model "
                             "(e.g. QuasiSteady()) as the base of the correction")

    def loads(self, wing: WingMotion, t, x, xdot=None):
        """``L_base(t, x, ẋ) + ΔL(t)``, a (3, 1) CasADi expression (SI)."""
        return self.base.loads(wing, t, x, xdot) + self.correction.loads(wing, t, x)

    def __repr__(self) -> str:
        return f"CorrectedAero({self.base!r} + table of {self.correction.phase.size} samples)"

    @classmethod
    def from_samples(cls, base: AeroModel, phase, correction, period: float,
                     interpolation: str = "linear") -> CorrectedAero:
        """Build from ΔL samples (n, 3) (SI) at ``phase`` (n,) in [0, 1)."""
        phase = np.asarray(phase, dtype=float)
        n = phase.size
        table = Tabulated(phase=phase, orbit_loads=np.asarray(correction, dtype=float),
                          orbit=np.zeros((n, 3)), derivatives=np.zeros((n, 3, 3)),
                          period=float(period), interpolation=interpolation)
        return cls(base, table)


def uniform_phase(samples: int) -> np.ndarray:
    """``k / n``, k = 0..n-1: the open uniform grid over one wingbeat."""
    n = int(samples)
    if n < 8:
        raise ValueError(f"samples={samples}: use at least 8 samples per wingbeat")
    return np.arange(n) / n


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


def run_loads(aero, calls, executor=None) -> list:
    """``aero.loads_numeric(*args)`` for each of ``calls``, as float arrays.

    Through ``aero.loads_many(calls, executor=...)`` when the model has it
    (``cfd.SectionCFD``: parallel runs that ship arrays, not the unpicklable wing motions),
    else through ``executor.submit`` if one is given, else one after the other.
    """
    calls = list(calls)
    if callable(getattr(aero, "loads_many", None)):
        out = aero.loads_many(calls, executor=executor)
    elif executor is None:
        out = [aero.loads_numeric(*args) for args in calls]
    else:
        out = [f.result() for f in [executor.submit(aero.loads_numeric, *args)
                                    for args in calls]]
    return [np.asarray(v, dtype=float) for v in out]


def check_loads(loads, n, who) -> np.ndarray:
    """Loads returned by a numeric model: (n, 3) and finite, else a ValueError naming it."""
    loads = np.asarray(loads, dtype=float)
    if loads.shape != (n, 3) or not np.all(np.isfinite(loads)):
        raise ValueError(f"{who}.loads_numeric returned shape {loads.shape} (expected ({n}, 3)) "
                         "or non-finite values")
    return loads


def delta_si(model: FlightModel, delta) -> np.ndarray:
    """Δu, Δw, Δq (3,) from §5 units (U, U, 1/T) to SI; a positive number or three."""
    d = np.broadcast_to(np.asarray(delta, dtype=float), (3,)).copy()
    if not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ValueError(f"delta: expected a positive step (or three, for u, w, q), got {delta}")
    return d * model.scales.state[:3]


def tabulated_model(model: FlightModel, trim, *, delta=0.01, samples: int = SAMPLES,
                    executor=None, interpolation: str = "bspline") -> Tabulated:
    r"""The first-order tabulated model of a numeric aerodynamic model about a trim orbit (§9).

    Parameters
    ----------
    model : FlightModel
        Insect and numeric aerodynamic model (any :class:`AeroModel`; only
        ``loads_numeric`` is used).
    trim : TrimResult
        The orbit x₀(t) and kinematic parameters p₀ (e.g. :func:`trim_numeric`).
    delta : float or (3,) array_like
        Δu, Δw, Δq in the units of §5 (U, U, 1/T); the paper's 0.01.
    samples : int
        Uniform samples per wingbeat of each run.
    executor : optional
        ``submit``-able executor for the seven runs (see the module notes).
    interpolation : {"bspline", "linear"}
        Periodic interpolation of the table in time. The cubic B-spline through the samples
        gives the same Floquet exponents as the piecewise-linear table (to 1e-8, smooth
        dronefly stand-in, 256 samples) and makes A(t) about ten times cheaper to integrate
        (CVODES need not stop at a kink at every sample).

    Returns
    -------
    Tabulated
        ``phase`` the samples, ``orbit_loads`` L₀ (with the orbit's accelerations),
        ``orbit`` x₀'s (u, w, q), ``derivatives`` D, all SI; ``period`` T.

    Notes
    -----
    ``L(t, x) = L₀(t) + D(t)(x - x₀(t))``, ``D[:, j] = (L(x₀ + Δ_j e_j) - L(x₀ - Δ_j e_j))
    / (2Δ_j)`` for j = u, w, q, θ not entering (model reference §9). Along the trim orbit the
    model gives L₀(t), so the trim's orbit and parameters are those of ``FlightModel(insect,
    tab)`` (up to the interpolation between samples), and ``linearize(FlightModel(insect,
    tab), trim)`` is the LTP model with the aerodynamic derivatives D and the inertial and
    gravity terms exact by AD; its B(t) lacks the aerodynamic control derivatives (see
    :func:`linearize_numeric`).

    If the aerodynamic model has a method ``tabulate``, it is used instead of the seven
    ``loads_numeric`` calls (duck typing, for models that run, cache or parallelise the runs
    themselves): ``aero.tabulate(wing, phase, orbit, delta, executor=executor)`` with
    ``phase`` (n,), ``orbit`` (n, 4) the body motion x₀ at the samples (SI), ``delta`` (3,)
    Δu, Δw, Δq in SI; it must return a :class:`Tabulated` on those samples.
    """
    phase = uniform_phase(samples)
    t, x, xdot = orbit_samples(model, trim, phase)
    d = delta_si(model, delta)
    wing = model.wing_motion(dict(trim.params))
    aero = model.aero
    if callable(getattr(aero, "tabulate", None)):
        kwargs = {"executor": executor}
        if "xdot" in inspect.signature(aero.tabulate).parameters:
            kwargs["xdot"] = xdot
        tab = aero.tabulate(wing, phase, x, d, **kwargs)
        if not isinstance(tab, Tabulated) or not np.allclose(tab.phase, phase, atol=1e-12):
            raise TypeError(f"{type(aero).__name__}.tabulate must return a Tabulated on the "
                            f"{phase.size} samples it was given")
        # the model's own tables, interpolated as asked here
        return dataclasses.replace(tab, interpolation=interpolation)
    calls = [(wing, t, x, xdot)]
    for j in range(3):
        for sign in (1.0, -1.0):
            xj = x.copy()
            xj[:, j] += sign * d[j]
            calls.append((wing, t, xj, xdot))
    name = type(aero).__name__
    out = [check_loads(v, phase.size, name) for v in run_loads(aero, calls, executor)]
    D = np.stack([(out[1 + 2 * j] - out[2 + 2 * j]) / (2.0 * d[j]) for j in range(3)], axis=2)
    return Tabulated(phase=phase, orbit_loads=out[0], orbit=x[:, :3], derivatives=D,
                     period=wing.period, interpolation=interpolation)


def parameter_calls(model: FlightModel, params, names, step, t, x, xdot) -> list:
    """``loads_numeric`` arguments of the runs p₀ ± δ e_k, k in ``names`` (+ before −)."""
    if not np.isfinite(step) or step <= 0:
        raise ValueError(f"parameter_step={step}: expected a positive angle (rad)")
    calls = []
    for name in names:
        for sign in (1.0, -1.0):
            p = dict(params)
            p[name] = p[name] + sign * step
            calls.append((model.wing_motion(p), t, x, xdot))
    return calls


def parameter_derivatives(model: FlightModel, params, names, t, x, xdot, *, step=0.01,
                          executor=None) -> np.ndarray:
    r"""Central differences of the numeric loads in kinematic parameters, body motion given.

    Returns
    -------
    (n, 3, m) ndarray
        ``(L(p₀ + δ e_k) - L(p₀ - δ e_k)) / (2δ)`` (SI per rad) at the samples, k in ``names``.
    """
    calls = parameter_calls(model, params, names, step, t, x, xdot)
    who = type(model.aero).__name__
    out = [check_loads(v, np.size(t), who)
           for v in run_loads(model.aero, calls, executor)]
    if not names:
        return np.zeros((np.size(t), 3, 0))
    return np.stack([(out[2 * k] - out[2 * k + 1]) / (2.0 * step) for k in range(len(names))],
                    axis=2)


def linearize_numeric(model: FlightModel, trim, *,
                      inputs=("stroke_amplitude", "phi_bar", "alpha_d", "alpha_u"),
                      delta=0.01, parameter_step=0.01, samples: int = SAMPLES,
                      tabulated: Tabulated | None = None, executor=None,
                      name: str | None = None) -> LTPSystem:
    r"""LTP model of a numeric aerodynamic model about a trim orbit, A(t) and B(t) by ±Δ runs.

    Parameters
    ----------
    model : FlightModel
        Insect and numeric aerodynamic model.
    trim : TrimResult
        The hover (e.g. :func:`trim_numeric`).
    inputs : sequence of str
        Kinematic parameters that become inputs (names as in :func:`linearize`).
    delta : float or (3,) array_like
        Δu, Δw, Δq (units of §5) of the tabulated model.
    parameter_step : float
        δp (rad) of the ±δp runs of each input (two runs per input).
    samples : int
        Samples per wingbeat of the runs.
    tabulated : Tabulated, optional
        A tabulated model of this trim already built (:func:`tabulated_model`).
    executor : optional
        For the runs.
    name : str, optional

    Returns
    -------
    LTPSystem
        As :func:`linearize`.

    Notes
    -----
    With ``tab`` the tabulated model and ``f = F(t, x, p, L)`` the equations of motion with the
    loads as an input (inertial and gravity terms exact by AD),

        A(t) = ∂f_tab/∂x = ∂F/∂x + ∂F/∂L · D(t),
        B(t) = ∂F/∂p + ∂F/∂L · E(t),   E[:, k] = (L(p₀ + δ e_k) - L(p₀ - δ e_k)) / (2δ),

    the loads E along the orbit x₀(t) (§5 units). B is sampled and interpolated periodically
    (periodic cubic spline) on the run samples.
    """
    from ._linearize import _input_parameters, _rhs_functions, linearize, trim_parameters

    names = _input_parameters(inputs)
    tab = tabulated if tabulated is not None else tabulated_model(
        model, trim, delta=delta, samples=samples, executor=executor)
    tab_model = FlightModel(model.insect, tab, gravity=model.gravity)
    sys_ad = linearize(tab_model, trim, inputs=names, name=name or f"{model.insect.name}$ltp")
    if not names:
        return sys_ad
    phase = np.asarray(tab.phase)
    t, x, xdot = orbit_samples(model, trim, phase)
    E = parameter_derivatives(model, dict(trim.params), names, t, x, xdot,
                              step=parameter_step, executor=executor)
    sc = model.scales
    E = E / np.array([sc.force, sc.force, sc.moment])[None, :, None]
    _, F = _rhs_functions(tab_model)
    ts, xs, ps, ls = ca.SX.sym("t"), ca.SX.sym("x", 4), ca.SX.sym("p", 4), ca.SX.sym("L", 3)
    dF = ca.Function("dF_dL", [ts, xs, ps, ls], [ca.jacobian(F(ts, xs, ps, ls), ls)])
    n = phase.size
    p0 = trim_parameters(trim)
    x_nd = np.asarray(trim.orbit.orbit(phase)).reshape(4, n)
    G = np.array(dF.map(n)(phase[None, :], x_nd, np.tile(p0[:, None], n),
                           np.zeros((3, n)))).reshape(4, n, 3).transpose(1, 0, 2)
    B = np.asarray(sys_ad.B(phase)).reshape(n, 4, len(names)) + G @ E
    return ltp(sys_ad.A, SampledMatrix(B, 1.0, interpolation="spline"), period=1.0,
               states=list(STATES), inputs=list(sys_ad.input_labels),
               breakpoints=sys_ad.breakpoints, name=sys_ad.name)
