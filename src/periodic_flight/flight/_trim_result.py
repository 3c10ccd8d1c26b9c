"""The result of a hover trim, whatever found it, and the error when there is none (§8).

One result type for every route: the shooting trim of a symbolic model, the defect correction
of a numeric one, the nearest hover. What differs is said by fields: ``solver`` and
``residual_history`` (how it was found), ``nearest`` (:class:`NearestChange`: which kinematic
datum the nearest hover changed, by how much) and ``defect`` (:class:`DefectCorrection`: the
numeric loads and the correction table of a defect-correction trim).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .._frozen import freeze_fields
from .._quadrature import closed_mean
from ..shooting import PeriodicOrbit, ShootingError
from ._eom import KINEMATIC_PARAMETERS, FlightModel
from ._hover import HoverProblem

__all__ = ["DefectCorrection", "NearestChange", "TrimError", "TrimResult", "trim_result"]


class TrimError(ShootingError):
    """The hover could not be found; carries the residual history, a hint and what is known.

    A :class:`~periodic_flight.shooting.ShootingError` (the trim is a periodic-orbit problem).

    Parameters
    ----------
    message : str
        What went wrong.
    residuals : sequence of float, optional
        Residual history (‖G‖∞ per shooting iteration, or the numeric trim residual per
        defect-correction iteration).
    hint : str, optional
        What to change.
    max_weight_fraction : float, optional
        The largest fraction of the weight the model carries on a periodic orbit with the given
        fixed kinematics (see :func:`max_weight_fraction`); None when not computed.
    last_guess : tuple, optional
        ``(x0, params)`` of the max-weight orbit (a warm start for :func:`nearest_hover`).
    reason : str, default ``"failed"``
        How it failed: a shooting trim keeps the reason of the shooting failure (``"stalled"``,
        ``"time_limit"``, ``"eval_time_limit"``...; see
        :class:`~periodic_flight.shooting.ShootingError`); ``"failed"`` for the other routes.
    """

    def __init__(self, message: str, residuals=(), hint: str = "", *,
                 max_weight_fraction: float | None = None, last_guess=None,
                 reason: str = ShootingError.FAILED):
        super().__init__(message, residuals, hint, reason=reason)
        self.max_weight_fraction = max_weight_fraction
        self.last_guess = last_guess


@dataclass(frozen=True)
class NearestChange:
    """What the nearest hover changed: one kinematic datum, the smallest relative change (§8).

    Attributes
    ----------
    vary : str
        The kinematic datum changed (e.g. ``"stroke_amplitude"``).
    original, value : float
        Its data value and the value used (rad).
    change : float
        Relative change ``value / original - 1`` used.
    fold_change : float
        The minimal relative change found (the fold; ``change`` exceeds it by the margin).
    max_weight_fraction : float or None
        λ* with the original datum (None when not computed).
    time_s : float
        Wall time of the search.
    """

    vary: str
    original: float
    value: float
    change: float
    fold_change: float
    max_weight_fraction: float | None = None
    time_s: float = 0.0

    def describe(self) -> str:
        """One line for every output: which datum was changed, by how much."""
        return (f"nearest hover: {self.vary} changed by {100 * self.change:+.3f} % "
                f"({math.degrees(self.original):.4g}° → {math.degrees(self.value):.4g}°)")


@dataclass(frozen=True, repr=False)
class DefectCorrection:
    """The numeric side of a defect-correction trim (numeric aerodynamic models).

    Attributes
    ----------
    base : str
        Name of the symbolic base model.
    phase : (n,) ndarray
        Samples (wingbeats) of the numeric runs.
    numeric_loads : (n, 3) ndarray
        Numeric loads (X_A, Z_A, M_A) on the orbit at ``phase`` (SI).
    correction : (n, 3) ndarray
        ΔL = numeric − base loads on the orbit at ``phase`` (SI).
    base_trim : TrimResult
        The last symbolic trim (of base + ΔL): its orbit is the one returned.
    """

    base: str
    phase: np.ndarray
    numeric_loads: np.ndarray
    correction: np.ndarray
    base_trim: TrimResult

    def __post_init__(self):
        freeze_fields(self, ("phase", "numeric_loads", "correction"))

    def __repr__(self) -> str:
        return f"DefectCorrection(base={self.base}, {self.phase.size} samples)"


@dataclass(frozen=True, repr=False)
class TrimResult:
    """A converged hover of the longitudinal model (units of flight-model §5).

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
        ‖G‖∞ of the shooting equations, or the numeric trim residual of a defect correction.
    iterations : int
        Root-finder (or defect-correction) iterations.
    solver : str
        ``"newton"``, ``"ipopt"`` or ``"defect-correction"``.
    timepts : (nt,) ndarray
        Samples over one period, 0 … 1.
    states : (4, nt) ndarray
        Orbit at ``timepts``.
    aero_loads, inertial_loads : (3, nt) ndarray
        (X_A, Z_A, M_A) and the wing inertial reactions (X_I, Z_I, M_I) along the orbit
        (a defect correction: the numeric loads, interpolated).
    mean_aero : (3,) ndarray
        Cycle means of X_A, Z_A, M_A (in hover -Z_A ≈ weight*).
    weight_nd : float
        m* g*, the weight in force units of §5.
    orbit : PeriodicOrbit
        The shooting solver's result (monodromy, multipliers, ``linearize``).
    problem : HoverProblem
        The CasADi functions f, g used.
    residual_history : ndarray
        The residual per iteration, when the solver keeps one (the defect correction).
    nearest : NearestChange or None
        The nearest hover's change of the kinematics; None for the standard trim with the
        kinematics given.
    defect : DefectCorrection or None
        The numeric loads and correction of a defect-correction trim; None otherwise.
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
    residual_history: np.ndarray = ()
    nearest: NearestChange | None = None
    defect: DefectCorrection | None = None

    def __post_init__(self):
        freeze_fields(self, ("x0", "timepts", "states", "aero_loads", "inertial_loads",
                             "mean_aero", "residual_history"))

    def state(self, t):
        """Orbit state at times t (periods): (4,) or (4, nt) ndarray."""
        return self.orbit.orbit(t)

    def describe(self) -> str:
        """``"standard trim"``, or the nearest hover's change of the kinematics."""
        return "standard trim" if self.nearest is None else self.nearest.describe()

    def __repr__(self) -> str:
        angles = ", ".join(f"{k}={v:.3f}°" for k, v in self.params_deg.items()
                           if k in self.free)
        how = (f"{self.iterations} {self.solver} iterations" if self.defect is None else
               f"{self.iterations} iterations of defect correction on {self.defect.base}")
        near = "" if self.nearest is None else f"; {self.nearest.describe()}"
        return (f"TrimResult({self.insect}, {self.aero}: {angles}; residual="
                f"{self.residual:.1e}, {how}{near})")

    def plot(self, *, fig=None):
        """Orbit states and aerodynamic vs wing-inertial loads over one wingbeat.

        A defect-correction trim shows its residual history in the eighth panel.

        Returns
        -------
        control.ControlPlot
            ``axes`` (2, 4): u, w, q, θ; X, Z, M and the residual history (or empty).
        """
        import control
        import matplotlib.pyplot as plt

        fig = fig or plt.figure(figsize=(11, 6), layout="constrained")
        axes = fig.subplots(2, 4)
        for ax in (*axes[0, 1:], *axes[1, :3]):
            ax.sharex(axes[0, 0])  # not the eighth panel: it may hold the residual history
        lines = np.empty(axes.shape, dtype=object)
        rows = (self.states[0], self.states[1], self.states[2], np.degrees(self.states[3]))
        for k, (vals, label) in enumerate(zip(rows, ("u / U", "w / U", "q T", "θ (deg)"))):
            lines[0, k] = axes[0, k].plot(self.timepts, vals)
            axes[0, k].set_title(label)
        for k, name in enumerate(("X", "Z", "M")):
            ax = axes[1, k]
            lines[1, k] = [*ax.plot(self.timepts, self.aero_loads[k],
                                    label=f"{name}_A (aerodynamic)"),
                           *ax.plot(self.timepts, self.inertial_loads[k],
                                    label=f"{name}_I (wing inertia)")]
            ax.set_xlabel("t / T")
            ax.legend(fontsize="small")
        history = np.asarray(self.residual_history)
        if self.defect is not None and history.size:
            ax = axes[1, 3]
            lines[1, 3] = ax.semilogy(np.arange(1, history.size + 1), history, "o-")
            ax.set_xlabel("defect-correction iteration")
            ax.set_ylabel("numeric trim residual")
        else:
            lines[1, 3] = []
            axes[1, 3].axis("off")
        fig.suptitle(repr(self), fontsize="medium")
        return control.ControlPlot(lines, axes, fig)


def trim_result(model: FlightModel, hp: HoverProblem, orbit: PeriodicOrbit,
                fixed_values: Mapping) -> TrimResult:
    """The :class:`TrimResult` of a converged orbit of the hover's shooting problem."""
    p_free = np.array([orbit.params[name] for name in hp.free])
    values = dict(fixed_values)
    values.update(dict(zip(hp.free, p_free.tolist())))
    k = np.array([values[name] for name in KINEMATIC_PARAMETERS])
    ts, xs = orbit.timepts, orbit.states
    n = ts.size
    aero, inertial = (np.array(v) for v in
                      hp.loads_all.map(n)(ts[None, :], xs, np.tile(k[:, None], n)))
    return TrimResult(
        insect=model.insect.name, aero=model.aero.name, free=hp.free,
        params=MappingProxyType(values),
        params_deg=MappingProxyType({k: math.degrees(v) for k, v in values.items()}),
        x0=np.asarray(orbit.x0, dtype=float), residual=float(orbit.residual),
        iterations=int(orbit.iterations), solver=orbit.solver, timepts=ts, states=xs,
        aero_loads=aero, inertial_loads=inertial, mean_aero=closed_mean(ts, aero, axis=1),
        weight_nd=model.scales.weight_nd, orbit=orbit, problem=hp.with_fixed(fixed_values))
