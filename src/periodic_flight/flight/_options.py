"""The numeric knobs of the pipeline, in one frozen object (:class:`NumericOptions`).

A numeric aerodynamic model (``symbolic = False``) is trimmed by defect correction and
linearised by ±Δ runs (flight-model §8, §9, §11); every knob of those runs lives here, so that
:func:`trim`, :func:`linearize`, :func:`averaged_model` and :func:`analyze` take one
``options=`` instead of repeating keyword defaults. For a symbolic model only ``delta`` is used
(``linearize(method="central")``, the paper's route).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..aero import AeroModel, QuasiSteady, check_delta, delta_vector

__all__ = ["NumericOptions"]

_INTERPOLATIONS = ("bspline", "linear")
FALLBACKS = ("newton", "secant", "none")


@dataclass(frozen=True)
class NumericOptions:
    r"""Numeric knobs of trim, linearisation and averaged model for numeric aerodynamics.

    Parameters
    ----------
    delta : float or (3,) tuple
        Δu, Δw, Δq of the ±Δ runs (units of flight-model §5: U, U, 1/T), also the steps of
        ``linearize(method="central")``; the paper's 0.01.
    parameter_step : float
        δ (rad) of the kinematic-parameter runs (control derivatives, two runs per input).
    samples : int
        Uniform samples per wingbeat of every orbit run (the ±Δ tables, the correction table
        of the defect correction).
    nodes : int
        Gauss nodes per piece of the wingbeat (6 pieces) of the held-body runs of the averaged
        model (§11).
    executor : optional
        Anything with ``submit(fn, *args) -> future``, for the independent runs (passed to the
        model's ``loads_many`` and ``tabulate``); ``None``: the model's default.
    interpolation : {"bspline", "linear"}
        Periodic interpolation in time of the tables (±Δ model, correction). The cubic
        B-spline through the samples gives the same Floquet exponents as the piecewise-linear
        table (to 1e-8, smooth dronefly stand-in, 256 samples) and makes A(t) about ten times
        cheaper to integrate, each defect-correction trim about twice as fast.
    trim_tol : float
        Tolerance of the numeric trim residual (units of §5). A change δα of the angles of
        attack shows as a defect of about (∂Z̄/∂α)/m* δα in w over a wingbeat (≈ 0.03 δα for
        the dronefly), so 1e-4 leaves the angles within ~0.2°; a numeric model's own noise
        (a CFD model's cycle-convergence tolerance, divided by m*) bounds what can be reached.
    max_iter : int
        Most defect-correction iterations (numeric evaluations; the runs of a Newton step's
        Jacobian are not counted).
    anderson : int
        Memory of the Anderson acceleration of the defect correction (0: plain iteration).
    fallback : {"newton", "secant", "none"}
        What the defect correction does once its numeric trim residual has grown twice (the
        base model's Jacobian is too far from the numeric model's): ``"newton"`` (default)
        Newton steps with the numeric model's own Jacobian and ±Δ derivatives (per step six
        ±Δ runs, eight for the Jacobian and at least one trial, ``flight/_defect_newton.py``;
        ``delta`` and ``parameter_step`` are their steps); ``"secant"`` Broyden steps
        seeded with the base model's Jacobian, with backtracking; ``"none"`` the plain
        iteration, which stops when the residual grows three times in a row.
    base : AeroModel, optional
        Symbolic base model of the defect correction; default
        :class:`~periodic_flight.aero.QuasiSteady` with its default coefficients.
    start : mapping, optional
        Kinematic parameters (rad) of a first numeric run with the body held at rest, whose
        correction seeds the defect correction (for a numeric model whose hover lies far from
        the base model's, or whose flow is irregular at the base model's hover).

    Examples
    --------
    >>> from periodic_flight.flight import NumericOptions
    >>> NumericOptions(delta=0.005, samples=128).delta
    0.005
    >>> NumericOptions(samples=4)
    Traceback (most recent call last):
        ...
    ValueError: samples=4: use a whole number of at least 8 samples per wingbeat
    """

    delta: float | tuple = 0.01
    parameter_step: float = 0.01
    samples: int = 256
    nodes: int = 16
    executor: object = None
    interpolation: str = "bspline"
    trim_tol: float = 1e-4
    max_iter: int = 25
    anderson: int = 3
    fallback: str = "newton"
    base: AeroModel | None = None
    start: Mapping | None = None

    def __post_init__(self):
        check_delta(self.delta)
        if not (math.isfinite(self.parameter_step) and self.parameter_step > 0):
            raise ValueError(f"parameter_step={self.parameter_step}: expected a positive "
                             "angle (rad)")
        if int(self.samples) != self.samples or self.samples < 8:
            raise ValueError(f"samples={self.samples!r}: use a whole number of at least 8 "
                             "samples per wingbeat")
        if int(self.nodes) != self.nodes or self.nodes < 1:
            raise ValueError(f"nodes={self.nodes!r}: use a whole number of Gauss nodes >= 1")
        if self.interpolation not in _INTERPOLATIONS:
            raise ValueError(f"interpolation={self.interpolation!r}; use one of "
                             f"{_INTERPOLATIONS}")
        if not (math.isfinite(self.trim_tol) and self.trim_tol > 0) or int(self.max_iter) < 1:
            raise ValueError(f"trim_tol={self.trim_tol}, max_iter={self.max_iter}: need "
                             "trim_tol > 0 and max_iter >= 1")
        if int(self.anderson) != self.anderson or self.anderson < 0:
            raise ValueError(f"anderson={self.anderson!r}: use a memory of 0 or more steps")
        if self.fallback not in FALLBACKS:
            raise ValueError(f"fallback={self.fallback!r}; use one of {FALLBACKS}")
        if self.base is not None and not (isinstance(self.base, AeroModel)
                                          and self.base.symbolic):
            raise ValueError(f"base={self.base!r}: a symbolic AeroModel is needed (e.g. "
                             "QuasiSteady())")
        if self.start is not None:
            if not isinstance(self.start, Mapping):
                raise ValueError(f"start={self.start!r}: give a mapping of kinematic "
                                 "parameters (rad)")
            object.__setattr__(self, "start", MappingProxyType(dict(self.start)))

    @property
    def base_aero(self) -> AeroModel:
        """The symbolic base model: :attr:`base`, or :class:`QuasiSteady` with its defaults."""
        return self.base if self.base is not None else QuasiSteady()

    def delta_si(self, scales) -> np.ndarray:
        """Δu, Δw, Δq (3,) in SI (m/s, m/s, rad/s), from the units of §5."""
        return delta_vector(self.delta) * scales.state[:3]
