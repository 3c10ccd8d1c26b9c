r"""Validation of the linear hover models by nonlinear simulation (flight-model §12).

Start on the hover orbit plus a disturbance, x(0) = x₀(0) + δx(0), integrate the full equations
of motion ẋ = f(t, x, p₀) and compare the perturbation δx_nl(t) = x(t) - x₀(t) with the
predictions of the three linear models, from the same δx(0):

    Floquet (LTP)        δx(t) = Φ(t, 0) δx(0) = P(t) e^{R t} δx(0)     (§10, :func:`floquet`)
    averaged (§11)       δx(t) = e^{A_av t} δx(0)               (:func:`averaged_model`)
    cycle mean of A(t)   δx(t) = e^{Ā t} δx(0),  Ā = ∫₀¹ A(t) dt  (:func:`average`)

The four disturbances of §12: (a) only the unstable oscillatory Floquet mode, (b) only the fast
subsidence mode, (c) a horizontal gust δu(0) = 0.1, (d) a pitch disturbance δθ(0) = 0.2.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import casadi as ca
import numpy as np
import scipy.linalg as sla

from .._errors import UserInputError
from .._frozen import frozen_array
from ..ltp import average
from ._averaged import averaged_model
from ._coupled import orbit_simulator
from ._eom import STATES
from ._linearize import linearize
from ._options import NumericOptions
from ._stability import LABELS, identify_modes

__all__ = ["DisturbanceResponse", "case_letter", "disturbance_response", "disturbance_responses"]

#: The cases of §12: letter → (name, default amplitude, description template).
CASES = MappingProxyType({
    "a": ("unstable-mode", 0.1, "only the unstable oscillatory Floquet mode excited: "
          "δx(0) = Re p(0), max |δx(0)| = {amp:g}"),
    "b": ("fast-subsidence", 0.1, "only the fast subsidence Floquet mode excited: "
          "δx(0) = p(0), max |δx(0)| = {amp:g}"),
    "c": ("gust", 0.1, "horizontal gust: δu(0) = {amp:g} U, other components zero"),
    "d": ("pitch", 0.2, "pitch disturbance: δθ(0) = {amp:g} rad, other components zero"),
})
_BY_NAME = {name: letter for letter, (name, _, _) in CASES.items()}
_VALID = tuple(CASES) + tuple(_BY_NAME)

#: Output samples per wingbeat of the default time grid.
SAMPLES_PER_WINGBEAT = 40
#: Default horizon: ceil(1 / (2 Re ρ)) wingbeats of the unstable mode, clipped to this range.
HORIZON_RANGE = (2, 14)
#: Relative and absolute tolerance of the CVODES integration (BDF): δx_nl good to ≈4e-8
#: absolute over 12 dronefly wingbeats from δθ(0) = 0.2 (measured against 1e-14; 1e-9 at a
#: tolerance of 1e-12 for 1.8 times the cost; Adams is no faster).
TOLERANCE = 1e-10

_PREDICTIONS = ("ltp", "averaged", "cycle_mean")
_NAMES = {"ltp": LABELS["floquet"], "averaged": LABELS["averaged"],
          "cycle_mean": LABELS["cycle_mean"]}


def case_letter(case) -> str:
    """The letter (a–d) of a case of §12 given by letter or name, else a ValueError."""
    if isinstance(case, str) and case in CASES:
        return case
    if isinstance(case, str) and case in _BY_NAME:
        return _BY_NAME[case]
    raise UserInputError(f"case={case!r}: use one of {_VALID} (flight-model §12)")


def relative_errors(prediction, nonlinear) -> dict:
    """Per-state and overall errors of a linear prediction (see :func:`disturbance_response`)."""
    diff = np.abs(np.asarray(prediction) - np.asarray(nonlinear))
    peak = np.abs(np.asarray(nonlinear))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = {s: float(diff[k].max() / peak[k].max()) for k, s in enumerate(STATES)}
        out["overall"] = float(diff.max() / peak.max())
    return out


@dataclass(frozen=True, repr=False, eq=False)
class DisturbanceResponse:
    """Response of the hover to one disturbance of §12: simulation and three linear predictions.

    Create with :func:`disturbance_response`. States x = (u/U, w/U, qT, θ), time in wingbeats.

    Attributes
    ----------
    case : str
        ``"a"``, ``"b"``, ``"c"`` or ``"d"``.
    name : str
        ``"unstable-mode"``, ``"fast-subsidence"``, ``"gust"`` or ``"pitch"``.
    description : str
        The disturbance in words.
    insect : str
    amplitude : float
        Size of the disturbance (see :func:`disturbance_response`).
    timepts : (nt,) ndarray
        t/T, from 0.
    initial_state : (4,) ndarray
        δx(0).
    nonlinear, ltp, averaged, cycle_mean : (4, nt) ndarray
        δx(t) of the nonlinear simulation, of the Floquet (LTP) model, of the averaged model
        of §11 and of the cycle mean of A(t).
    errors : Mapping[str, Mapping[str, float]]
        ``"Floquet (LTP)"``, ``"averaged (§11)"``, ``"cycle mean of A(t)"`` → per-state
        (``u, w, q, theta``) and ``"overall"`` relative errors (see :func:`disturbance_response`).
    simulated_by : str
        ``"cvodes"`` (the full symbolic model) or ``"simulate"`` (the hook: a simulation
        coupled with the flow, or the user's).
    hover : str
        ``"standard trim"``, or what the nearest hover changed (:meth:`TrimResult.describe`).
    """

    case: str
    name: str
    description: str
    insect: str
    amplitude: float
    timepts: np.ndarray
    initial_state: np.ndarray
    nonlinear: np.ndarray = field(repr=False)
    ltp: np.ndarray = field(repr=False)
    averaged: np.ndarray = field(repr=False)
    cycle_mean: np.ndarray = field(repr=False)
    simulated_by: str = "cvodes"
    hover: str = "standard trim"
    errors: object = field(init=False)

    def __post_init__(self):
        for key in ("timepts", "initial_state", "nonlinear", *_PREDICTIONS):
            object.__setattr__(self, key, frozen_array(getattr(self, key)))
        object.__setattr__(self, "errors", MappingProxyType({
            _NAMES[k]: MappingProxyType(relative_errors(getattr(self, k), self.nonlinear))
            for k in _PREDICTIONS}))

    @property
    def horizon(self) -> float:
        """Length of the simulation, wingbeats."""
        return float(self.timepts[-1] - self.timepts[0])

    def __repr__(self) -> str:
        errs = ", ".join(f"{k} {v['overall']:.3g}" for k, v in self.errors.items())
        return (f"DisturbanceResponse({self.insect} ({self.hover}), case {self.case} "
                f"({self.name}), "
                f"{self.horizon:g} wingbeats; overall errors: {errs})")

    def to_dict(self) -> dict:
        """JSON-friendly summary (no histories): case, description, δx(0), errors, peaks."""
        return {"case": self.case, "name": self.name, "description": self.description,
                "insect": self.insect, "amplitude": self.amplitude,
                "horizon_wingbeats": self.horizon, "simulated_by": self.simulated_by,
                "hover": self.hover,
                "initial_state": dict(zip(STATES, self.initial_state.tolist())),
                "max_nonlinear": dict(zip(STATES, np.abs(self.nonlinear).max(axis=1).tolist())),
                "errors": {k: dict(v) for k, v in self.errors.items()}}

    def plot(self, *, fig=None):
        """δu, δw, δq, δθ versus t/T, as the paper's figures 5–7.

        Nonlinear simulation solid, Floquet (LTP) dashed, averaged (§11) dotted, cycle mean of
        A(t) dash-dotted.

        Returns
        -------
        control.ControlPlot
            ``axes`` (2, 2): δu, δw / δq, δθ; ``lines[i, j]`` the four series of each.
        """
        import control
        import matplotlib.pyplot as plt

        fig = fig or plt.figure(figsize=(11, 6.5), layout="constrained")
        grid = fig.subplots(2, 2, sharex=True)
        axes = grid.ravel()
        lines = np.empty(grid.shape, dtype=object)
        labels = ("δu / U", "δw / U", "δq · T", "δθ (rad)")
        series = (("nonlinear", "nonlinear simulation", "-", 1.8, "k"),
                  ("ltp", _NAMES["ltp"], "--", 1.4, "C0"),
                  ("averaged", _NAMES["averaged"], ":", 1.8, "C3"),
                  ("cycle_mean", _NAMES["cycle_mean"], "-.", 1.0, "C2"))
        for k, ax in enumerate(axes):
            lines.flat[k] = [ax.plot(self.timepts, getattr(self, key)[k], ls=ls, lw=lw,
                                     color=color, label=label)[0]
                             for key, label, ls, lw, color in series]
            ax.set_ylabel(labels[k])
            ax.axhline(0.0, color="0.85", lw=0.6, zorder=0)
        for ax in axes[2:]:
            ax.set_xlabel("t / T (wingbeats)")
        legend = axes[0].legend(fontsize="small")
        err = "; ".join(f"{k}: {v['overall']:.2g}" for k, v in self.errors.items())
        fig.suptitle(f"{self.insect}, {self.hover}\ncase ({self.case}): {self.description}\n"
                     f"relative errors: {err}", fontsize="medium")
        return control.ControlPlot(lines, grid, fig, legend)


# ---- shared pieces: linear models, time grid and the integrator ---------------------------
@dataclass(frozen=True, eq=False)
class _Context:
    """What the cases share: linear models, Floquet factors on the grid, integrator, x₀(t)."""

    insect: str
    hover: str
    timepts: np.ndarray
    floquet: object
    transition: Mapping  # prediction → (nt, 4, 4) transition matrices Φ(t_i, 0)
    integrate: Callable
    reference: np.ndarray  # (4, nt): x₀(t_i)
    x0: np.ndarray
    simulate: Callable | None  # None: the CVODES integration of the full model


def default_horizon(exponents) -> int:
    """Default horizon (wingbeats): the time in which the unstable mode grows by e^{1/2}.

    ``ceil(1 / (2 max Re ρ))`` clipped to :data:`HORIZON_RANGE`; its upper end if nothing grows.
    """
    growth = float(np.max(np.real(exponents)))
    lo, hi = HORIZON_RANGE
    if not growth > 0:
        return hi
    return int(min(hi, max(lo, math.ceil(1.0 / (2.0 * growth) - 1e-9))))


def _grid(timepts, horizon, exponents) -> np.ndarray:
    if timepts is not None:
        t = np.asarray(timepts, dtype=float).reshape(-1)
        if t.size < 2 or not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0) or t[0] != 0:
            raise ValueError("timepts: expected at least two finite, strictly increasing times "
                             "(wingbeats) starting at 0, the phase of the orbit's x₀(0)")
        if horizon is not None and not math.isclose(t[-1], horizon):
            raise ValueError(f"horizon={horizon} and timepts (ending at {t[-1]:g}) disagree; "
                             "give one of them")
        return t
    if horizon is None:
        horizon = default_horizon(exponents)
    if not (np.isfinite(horizon) and horizon > 0):
        raise ValueError(f"horizon={horizon}: expected a positive number of wingbeats")
    n = max(2, math.ceil(SAMPLES_PER_WINGBEAT * horizon))
    return np.linspace(0.0, float(horizon), n + 1)


def _integrator(trim, timepts) -> Callable:
    """``integrate(x_init) -> (4, nt)``: CVODES on the output grid, ẋ = f(t, x, p₀) of §5."""
    hp = trim.problem
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", 4)
    p = ca.SX.sym("p", len(hp.free))
    dae = {"t": t, "x": x, "p": p, "ode": hp.f(t, x, p)}
    opts = {"abstol": TOLERANCE, "reltol": TOLERANCE, "max_num_steps": 200000,
            "disable_internal_warnings": True}
    F = ca.integrator("disturbance", "cvodes", dae, float(timepts[0]), timepts[1:], opts)
    p0 = np.array([trim.params[name] for name in hp.free], dtype=float)

    def integrate(x_init):
        try:
            xf = np.array(F(x0=x_init, p=p0)["xf"])
        except RuntimeError as exc:
            raise RuntimeError(
                f"the nonlinear simulation from x(0) = {np.asarray(x_init)} failed ({exc}); "
                "use a smaller disturbance (amplitude=) or a shorter horizon") from exc
        return np.hstack([np.asarray(x_init, dtype=float).reshape(4, 1), xf])

    return integrate


def _transition(fd, timepts) -> np.ndarray:
    """Φ(t, 0) = P(t mod 1) e^{R t} on the grid; P only at the distinct phases."""
    phase = np.round(np.mod(timepts, fd.period), 12)
    phase[phase >= fd.period] = 0.0
    unique, index = np.unique(phase, return_inverse=True)
    P = np.asarray(fd.P(unique))
    out = np.stack([P[i] @ sla.expm(fd.R * t) for i, t in zip(index, timepts)])
    return out.real


def _context(model, trim, *, horizon, timepts, sys, averaged, cycle_mean, simulate=None,
             options=None) -> _Context:
    if trim.insect != model.insect.name:
        raise ValueError(f"trim: a hover of {trim.insect!r}, but model is of "
                         f"{model.insect.name!r}; pass the trim of this model")
    if not model.aero.symbolic and simulate is None and not model.aero.memory:
        raise ValueError(f"model: its aerodynamics ({model.aero.name}) are numeric and have no "
                         "flow to simulate with the body (memory = False), so the nonlinear "
                         "simulation needs simulate=")
    if timepts is not None or horizon is not None:  # validate before the costly parts
        _grid(timepts, horizon, [1.0])
    sys = linearize(model, trim, options=options) if sys is None else sys
    fd = sys.floquet()  # computed once per system (cached by LTPSystem.floquet)
    t = _grid(timepts, horizon, fd.exponents)
    averaged = averaged_model(model, trim, options=options) if averaged is None else averaged
    cycle_mean = average(sys) if cycle_mean is None else cycle_mean
    if simulate is None and not model.aero.symbolic:  # flow memory: coupled with the flow
        simulate = orbit_simulator(model, trim, options)
    integrate = _integrator(trim, t)
    x0 = np.asarray(trim.x0, dtype=float)
    transition = {"ltp": _transition(fd, t)}
    for key, lti in (("averaged", averaged), ("cycle_mean", cycle_mean)):
        A = np.asarray(lti.A, dtype=float)
        transition[key] = np.stack([sla.expm(A * ti) for ti in t])
    # with a simulation hook the orbit x₀(t) comes from the same simulation, so that its own
    # integration error (or a flow that is not exactly periodic) is not counted as model error
    reference = integrate(x0) if simulate is None else _simulated(simulate, x0, t)
    return _Context(insect=model.insect.name, hover=trim.describe(), timepts=t, floquet=fd,
                    transition=transition, integrate=integrate, reference=reference, x0=x0,
                    simulate=simulate)


def _mode_state(fd, kind, amplitude) -> np.ndarray:
    """Re of the mode shape p_j(0), phase fixed so its largest entry is real, max |·| = amp."""
    modes = identify_modes(fd.exponents, 1.0)
    chosen = [m for m in modes if m.kind == kind]
    if not chosen:
        raise UserInputError(
            f"no {kind} Floquet mode: the exponents {np.round(fd.exponents, 5)} have the "
            f"structure {tuple(m.kind for m in modes)}; use case 'c' or 'd'")
    j = int(np.argmin(np.abs(fd.exponents - chosen[0].value)))
    v = np.asarray(fd.eigenvectors[:, j], dtype=complex)
    v = v * np.exp(-1j * np.angle(v[np.argmax(np.abs(v))]))
    x = v.real
    return amplitude * x / np.abs(x).max()


def _initial_state(case, fd, amplitude) -> np.ndarray:
    if case == "a":
        return _mode_state(fd, "oscillatory", amplitude)
    if case == "b":
        return _mode_state(fd, "fast subsidence", amplitude)
    dx = np.zeros(4)
    dx[0 if case == "c" else 3] = amplitude
    return dx


def _simulated(simulate, x_init, t) -> np.ndarray:
    out = np.asarray(simulate(x_init.copy(), t.copy()), dtype=float)
    if out.shape != (4, t.size) or not np.all(np.isfinite(out)):
        raise ValueError(f"simulate: expected finite states of shape (4, {t.size}) (u, w, q, θ "
                         f"at timepts, units of §5), got shape {out.shape}")
    return out


def _response(ctx: _Context, case: str, amplitude) -> DisturbanceResponse:
    name, default, text = CASES[case]
    amp = default if amplitude is None else float(amplitude)
    if not (np.isfinite(amp) and amp != 0):
        raise ValueError(f"amplitude={amplitude}: expected a finite, non-zero number")
    dx0 = _initial_state(case, ctx.floquet, amp)
    t = ctx.timepts
    x_init = ctx.x0 + dx0
    simulate = ctx.simulate
    states = ctx.integrate(x_init) if simulate is None else _simulated(simulate, x_init, t)
    linear = {key: (Phi @ dx0).T for key, Phi in ctx.transition.items()}
    return DisturbanceResponse(
        case=case, name=name, description=text.format(amp=amp), insect=ctx.insect,
        amplitude=amp, timepts=t, initial_state=dx0, nonlinear=states - ctx.reference,
        **linear,
        simulated_by="cvodes" if simulate is None else "simulate", hover=ctx.hover)


def disturbance_response(model, trim, case, *, horizon=None, timepts=None, amplitude=None,
                         sys=None, averaged=None, cycle_mean=None, simulate=None,
                         options: NumericOptions | None = None) -> DisturbanceResponse:
    r"""Simulate the hover after one disturbance of §12 and compare the three linear models.

    Parameters
    ----------
    model : FlightModel
        The trimmed model.
    trim : TrimResult
        The hover: orbit x₀(t), free parameters p₀ (in the order of ``trim.problem.free``).
    case : {"a", "unstable-mode", "b", "fast-subsidence", "c", "gust", "d", "pitch"}
        (a) only the unstable oscillatory Floquet mode: δx(0) = Re(e^{iφ} p(0)), φ making the
        largest entry of p(0) real positive, scaled to max ``|δx(0)|`` = amplitude (default 0.1);
        (b) only the fast subsidence mode, likewise (default 0.1); (c) gust δu(0) = amplitude
        (default 0.1); (d) pitch δθ(0) = amplitude (default 0.2 rad); other components zero.
    horizon : float, optional
        Wingbeats. Default: ``ceil(1 / (2 Re ρ₁))``, ρ₁ the largest Floquet exponent (the time
        in which the unstable mode grows by e^{1/2}), clipped to 2 … 14 (the paper's horizons:
        10–14 for the dronefly, 2–3 for the hawkmoth). 12 for the quasi-steady dronefly.
    timepts : (nt,) array_like, optional
        Output times, wingbeats, from 0 (default 40 per wingbeat up to ``horizon``).
    amplitude : float, optional
        Size of the disturbance, units of §5 (see ``case``).
    sys : LTPSystem, optional
        LTP model; default ``linearize(model, trim)``.
    averaged : control.StateSpace, optional
        Averaged model of §11; default ``averaged_model(model, trim)``.
    cycle_mean : control.StateSpace, optional
        Cycle mean of A(t); default ``periodic_flight.average(sys)``.
    simulate : callable, optional
        ``simulate(x_init, timepts) -> (4, nt)`` states (u/U, w/U, qT, θ) at ``timepts`` from
        x(0) = ``x_init`` (= x₀(0) + δx(0)), replacing the CVODES integration of the
        full model. Default for a numeric model with flow memory: the simulation coupled with
        its flow, started on the periodic flow of the orbit (:func:`coupled_simulation`); a
        numeric model without flow memory needs one. The reference x₀(t) is then
        ``simulate(x₀(0), timepts)``, one more call, so that the simulation's own drift off
        the orbit is not counted as an error of the linear models.
    options : NumericOptions, optional
        A numeric model: the knobs of the default ``sys``, ``averaged`` and of the orbit run
        that starts the coupled flow.

    Returns
    -------
    DisturbanceResponse

    Notes
    -----
    Nonlinear: ``ẋ = f(t, x, p₀)`` (``trim.problem.f``) by CVODES (tolerance
    :data:`TOLERANCE`) from ``x₀(0) + δx(0)``; ``δx_nl(t) = x(t) - x₀(t)`` with x₀(t)
    integrated the same way from x₀(0), so that integration errors cancel (the orbit's cubic
    dense output is good to only ~1e-6 in q). Linear predictions from the same δx(0): Floquet
    (LTP) ``Φ(t, 0) δx(0) = P(t) e^{Rt} δx(0)`` (:func:`periodic_flight.floquet` of ``sys``;
    equal to :func:`periodic_flight.initial_response` to ~1e-10, P evaluated once per phase
    and shared between cases), averaged (§11) and cycle mean of A(t) ``e^{At} δx(0)``.
    Errors, per state s and overall:

    .. math::

        e_s = \frac{\max_t |δx_{lin,s}(t) - δx_{nl,s}(t)|}{\max_t |δx_{nl,s}(t)|}, \qquad
        e = \frac{\max_{t,s} |δx_{lin,s} - δx_{nl,s}|}{\max_{t,s} |δx_{nl,s}|}.

    The overall e weighs the states by their size (units of §5). A state the disturbance
    hardly excites has e_s near 1 whatever the model: for the dronefly δw is of second order
    (g θ²/2 from gravity), which no linear model predicts.

    Examples
    --------
    >>> from periodic_flight.aero import QuasiSteady
    >>> from periodic_flight.flight import FlightModel, disturbance_response, load_insect, trim
    >>> model = FlightModel(load_insect("dronefly"), QuasiSteady())
    >>> r = disturbance_response(model, trim(model), "pitch")           # doctest: +SKIP
    >>> r.errors["Floquet (LTP)"]["overall"] < 0.02                     # doctest: +SKIP
    True
    """
    case = case_letter(case)
    ctx = _context(model, trim, horizon=horizon, timepts=timepts, sys=sys, averaged=averaged,
                   cycle_mean=cycle_mean, simulate=simulate, options=options)
    return _response(ctx, case, amplitude)


def disturbance_responses(model, trim, cases=("a", "b", "c", "d"), *, horizon=None,
                          timepts=None, amplitude=None, sys=None, averaged=None,
                          cycle_mean=None, simulate=None,
                          options: NumericOptions | None = None) -> dict:
    """Several cases of :func:`disturbance_response`, sharing the linear models and integrator.

    Parameters
    ----------
    model, trim
        As :func:`disturbance_response`.
    cases : sequence of str
        Cases (letters or names).
    horizon, timepts, amplitude, sys, averaged, cycle_mean, simulate, options
        As :func:`disturbance_response`, for every case.

    Returns
    -------
    dict
        Case letter → :class:`DisturbanceResponse`, in the order given.
    """
    letters = [case_letter(c) for c in cases]
    ctx = _context(model, trim, horizon=horizon, timepts=timepts, sys=sys, averaged=averaged,
                   cycle_mean=cycle_mean, simulate=simulate, options=options)
    return {c: _response(ctx, c, amplitude) for c in dict.fromkeys(letters)}
