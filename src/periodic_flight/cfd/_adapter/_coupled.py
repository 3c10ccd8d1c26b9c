r"""The section flow driven by a body motion known only step by step (coupled simulation).

:class:`SectionCFD` runs the flow for a *prescribed* periodic body motion. In a coupled
simulation the body state b = (u, w, q) is known only up to the current time, so the section
motion is assembled step by step. The section kinematics of ``_section_motion`` are affine in
the body motion (v = V + Ω × (r_h + r₂x̂_w) + ω_rel × r₂x̂_w), so with K⁰ the section
motion of the wing with the body at rest and Kʲ that with the unit body motion e_j
(u = 1 m/s, w = 1 m/s or q = 1 rad/s, held constant),

.. math::

    V_s(t) = V_s^0(t) + \sum_j b_j(t)\,\bigl(V_s^j(t) - V_s^0(t)\bigr), \qquad
    \Omega_s(t) = \Omega_s^0(t) + \sum_j b_j(t)\,\bigl(\Omega_s^j(t) - \Omega_s^0(t)\bigr),

    \dot V_s = \dot V_s^0 + \sum_j b_j\,(\dot V_s^j - \dot V_s^0)
               + \sum_j \dot b_j\,(V_s^j - V_s^0), \qquad
    a = \dot V_s + i\Omega_s V_s,

the same formulas and Fourier series as :func:`section_kinematics` (the four motions are built
by it). Over one flow step from t_k the body motion is b(t) = b_k + ḃ_k (t − t_k): held
(ḃ_k = 0) or extrapolated linearly; the chord angle continues from the flow state,
β(t) = β_k + ∫_{t_k}^t Ω_s dt (the ḃ part by the trapezoidal rule; β enters only the
inertial-axes output, not the flow). Loads: the section force and moment per span of the
flow state (``surface_loads``), mapped to the two wings by strip similarity exactly as
:meth:`SectionCFD.loads_numeric` maps them.

With b held constant the motion equals the periodic :class:`SectionMotion` of that constant
body motion to round-off, and so does the flow (checked by the tests).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ...aero import WingMotion
from .._solver._errors import CFDError
from .._solver._forces import surface_loads
from .._solver._motion import FrameState
from .._solver._simulate import check_resolution, stepper
from .._solver._stepping import FlowState, initial_state
from ._section_motion import SectionMotion

__all__ = ["CoupledSection", "DrivenSectionMotion"]


class DrivenSectionMotion:
    """A section motion whose body part is set segment by segment (duck-types ``RigidMotion``).

    Parameters
    ----------
    rest : SectionMotion
        Section motion with the body at rest (solver units).
    units : sequence of 3 SectionMotion
        Section motions with the constant unit body motions u = 1 m/s, w = 1 m/s, q = 1 rad/s.

    Notes
    -----
    :meth:`hold` sets the segment b(t) = b + ḃ (t − t₀) (b in SI, ḃ per solver time unit);
    :meth:`state` evaluates the module docstring's superposition. Mutable by design: the flow
    step (``make_step``) calls :meth:`state` at the end of each step, after the coupling has set
    the segment for it.
    """

    def __init__(self, rest: SectionMotion, units):
        if len(units) != 3:
            raise ValueError(f"units: expected 3 motions (u, w, q), got {len(units)}")
        self.rest = rest
        self.units = tuple(units)
        self._t0 = 0.0
        self._beta0 = 0.0
        self._body = np.zeros(3)
        self._rate = np.zeros(3)
        self._start_angle, self._start_dbeta = 0.0, np.zeros(3)

    @property
    def pivot(self) -> complex:
        """Pitch axis, section coordinates."""
        return self.rest.pivot

    @property
    def segment(self) -> tuple[float, float, np.ndarray, np.ndarray]:
        """(t₀, β₀, b, ḃ) of the current segment (solver time, rad, SI, SI per solver time)."""
        return self._t0, self._beta0, self._body.copy(), self._rate.copy()

    def hold(self, t0: float, beta0: float, body, rate=(0.0, 0.0, 0.0)) -> None:
        """Set the segment b(t) = body + rate (t − t0), β(t0) = beta0 (solver units, SI body)."""
        body = np.asarray(body, dtype=float).reshape(3)
        rate = np.asarray(rate, dtype=float).reshape(3)
        if not (np.all(np.isfinite(body)) and np.all(np.isfinite(rate))):
            raise ValueError(f"body={body}, rate={rate}: the body motion must be finite")
        self._t0, self._beta0, self._body, self._rate = float(t0), float(beta0), body, rate
        s0, *_, dbeta = self._parts(self._t0)
        self._start_angle, self._start_dbeta = s0.angle, dbeta

    def _parts(self, t: float):
        s0 = self.rest.state(t)
        parts = [self.units[j].state(t) for j in range(3)]
        dv = np.array([p.velocity - s0.velocity for p in parts])
        dw = np.array([p.omega - s0.omega for p in parts])
        # V̇ of each motion: its acceleration is V̇ + iΩV (SectionMotion.state)
        vdot0 = s0.acceleration - 1j * s0.omega * s0.velocity
        dvdot = np.array([p.acceleration - 1j * p.omega * p.velocity - vdot0 for p in parts])
        dalpha = np.array([p.alpha - s0.alpha for p in parts])
        dbeta = np.array([p.angle - s0.angle for p in parts])
        return s0, vdot0, dv, dw, dvdot, dalpha, dbeta

    def constant_angle(self, t: float, body) -> float:
        """β(t) = ∫₀ᵗ Ω_s dt of the body motion held at ``body`` since t = 0."""
        s0, *_, dbeta = self._parts(t)
        return float(s0.angle + np.dot(np.asarray(body, dtype=float), dbeta))

    def state(self, t: float) -> FrameState:
        """Return the :class:`FrameState` at time ``t`` (solver units) on the current segment."""
        s0, vdot0, dv, dw, dvdot, dalpha, dbeta = self._parts(t)
        tau = t - self._t0
        b = self._body + self._rate * tau
        v = complex(s0.velocity + np.dot(b, dv))
        w = float(s0.omega + np.dot(b, dw))
        vdot = complex(vdot0 + np.dot(b, dvdot) + np.dot(self._rate, dv))
        alpha = float(s0.alpha + np.dot(b, dalpha) + np.dot(self._rate, dw))
        beta = (self._beta0 + (s0.angle - self._start_angle)
                + float(np.dot(self._body + 0.5 * self._rate * tau, dbeta - self._start_dbeta)))
        return FrameState(t=float(t), angle=beta, velocity=v, omega=w,
                          acceleration=vdot + 1j * w * v, alpha=alpha, air_acceleration=0j,
                          pivot=complex(self.pivot))

    def max_speed(self, t_end: float = 0.0, *, chord: float = 1.0, samples: int = 0) -> float:
        """Largest edge speed over a period with the body held at the current segment's b."""
        k = [self.rest.kinematics] + [m.kinematics for m in self.units]
        v = k[0].velocity + sum(self._body[j] * (k[j + 1].velocity - k[0].velocity)
                                for j in range(3))
        w = k[0].omega + sum(self._body[j] * (k[j + 1].omega - k[0].omega) for j in range(3))
        tips = np.array([-0.5 * chord, 0.5 * chord]) - self.pivot
        return float(np.abs(v[:, None] + 1j * w[:, None] * tips[None, :]).max())


class CoupledSection:
    """The section flow of a :class:`SectionCFD`, advanced step by step with the body motion.

    :meth:`SectionCFD.coupled_flow` makes one; it is a
    :class:`periodic_flight.aero.CoupledFlow` (``time``, ``loads()``, ``advance(body, rate)``).

    Parameters
    ----------
    aero : SectionCFD
        Supplies the grid, solver options, thickness, chord choice and kinematics samples (its
        ``_setup``, ``section_run`` and ``_body_loads``).
    wing : WingMotion
        The right wing (SI); time 0 of its motion is time 0 of the flow.
    initial_body : (3,) array_like
        u, w (m/s), q (rad/s) at ``t0``.
    t0 : float
        Start time (s).
    initial_flow : FlowState or None
        Flow at ``t0`` or a whole number of wingbeats from it (then moved to ``t0``: the
        kinematics are periodic), in solver units, e.g. a state of a periodic run of the same
        wing and grid; default: the flow started impulsively from rest.

    Attributes
    ----------
    flow : FlowState
        The current flow (solver units: chord c_s, speed U_s).
    motion : DrivenSectionMotion
    time_unit : float
        c_s / U_s (s).

    Notes
    -----
    :meth:`advance` takes one adaptive step of the flow solver (``make_step`` with the
    ``SectionCFD``'s options, landing on every whole wingbeat as the periodic runs do) with the
    body motion b(t) = b + ḃ (t − t_k) over the step;
    :meth:`loads` gives X_A, Z_A, M_A (SI, both wings) of the current flow. The object is a
    stepper and holds the flow state; it is not thread-safe.

    Examples
    --------
    >>> import numpy as np
    >>> from periodic_flight.cfd import SectionCFD, SolverOptions, ellipse_grid
    >>> aero = SectionCFD(grid=ellipse_grid(thickness=0.3, n_mu=16, n_theta=32, far_field=4),
    ...                   options=SolverOptions(min_boundary_layer_points=0), cache=None)
    >>> flow = CoupledSection(aero, wing, (0.0, 0.0, 0.0))          # doctest: +SKIP
    >>> dt = flow.advance((0.0, 0.1, 0.0), rate=(0.0, 2.0, 0.0))    # doctest: +SKIP
    >>> flow.loads().shape                                          # doctest: +SKIP
    (3,)
    """

    def __init__(self, aero, wing: WingMotion, initial_body=(0.0, 0.0, 0.0), *,
                 t0: float = 0.0, initial_flow: FlowState | None = None):
        body = np.asarray(initial_body, dtype=float).reshape(-1)[:3]
        if body.size != 3 or not np.all(np.isfinite(body)):
            raise ValueError(f"initial_body={initial_body!r}: give finite (u, w, q) in SI")
        self.aero, self.wing = aero, wing
        setup = aero._setup(wing)
        self.geometry, self.speed, self.reynolds = setup.geometry, setup.speed, setup.reynolds
        self.time_unit = self.geometry.chord / self.speed
        zero = np.zeros((aero.samples, 3))
        rest = aero.section_run(wing, zero, setup)
        units = [aero.section_run(wing, zero + np.eye(3)[j], setup).kinematics.motion()
                 for j in range(3)]
        self.grid, self.nu, self.options = rest.grid, rest.nu, rest.options
        self.motion = DrivenSectionMotion(rest.kinematics.motion(), units)
        opts = self.options
        ts = float(t0) / self.time_unit
        if initial_flow is None:
            self.motion.hold(ts, self.motion.constant_angle(ts, body), body)
            state = initial_state(self.grid, self.motion, t0=ts, far_field=opts.far_field,
                                  wall=opts.wall)
        else:
            period = wing.period / self.time_unit
            cycles = round((initial_flow.t - ts) / period)
            if not math.isclose(initial_flow.t - cycles * period, ts, rel_tol=1e-9,
                                abs_tol=1e-9):
                raise ValueError(f"initial_flow is at solver time {initial_flow.t:.6g}, t0 is "
                                 f"{ts:.6g} (t0 = {t0:.6g} s): start at the flow's time, "
                                 f"t0 = {initial_flow.t * self.time_unit:.6g} s, or a whole "
                                 "number of wingbeats from it")
            if cycles or initial_flow.t != ts:  # periodic kinematics: whole cycles earlier
                initial_flow = dataclasses.replace(
                    initial_flow, t=ts, frame=dataclasses.replace(initial_flow.frame, t=ts))
            if initial_flow.omega.shape != self.grid.shape:
                raise ValueError(f"initial_flow has shape {initial_flow.omega.shape}, the grid "
                                 f"{self.grid.shape}: use a flow of the SectionCFD's grid")
            self.motion.hold(ts, initial_flow.frame.angle, body)
            state = initial_flow
        # as cfd.simulate: the boundary layer of the body motion at t0 must be resolved
        check_resolution(self.grid, self.motion.max_speed() / self.nu,
                         opts.min_boundary_layer_points)
        self.flow = state
        self._step = stepper(self.grid, self.motion, self.nu, opts)

    def __repr__(self) -> str:
        return (f"CoupledSection(t={self.time:.6g} s, {self.flow.steps} steps, "
                f"Re {self.reynolds:.4g}, grid {self.grid.shape})")

    @property
    def time(self) -> float:
        """Time of the current flow (s)."""
        return self.flow.t * self.time_unit

    def advance(self, body, rate=(0.0, 0.0, 0.0)) -> float:
        """Advance the flow one adaptive step with the body motion b(t) = body + rate (t − tₖ).

        Parameters
        ----------
        body : (3,) array_like
            u, w (m/s), q (rad/s) at the current time tₖ.
        rate : (3,) array_like
            u̇, ẇ (m/s²), q̇ (rad/s²) over the step (0: the body motion held).

        Returns
        -------
        float
            The step (s).

        Raises
        ------
        CFDError
            A solver failure (CFL limit, non-finite vorticity), with the time.
        """
        rate = np.asarray(rate, dtype=float) * self.time_unit  # per solver time unit
        s = self.flow
        self.motion.hold(s.t, s.frame.angle, body, rate)
        # land on every whole wingbeat, as the periodic runs do, so that a coupled flow with
        # the body held takes the steps of SectionCFD's runs
        period = self.wing.period / self.time_unit
        t_stop = (math.floor(s.t / period + 1e-9) + 1) * period
        if t_stop - s.t < 1e-6 * period:  # a hair before a wingbeat: land on the next one
            t_stop += period
        self.flow = self._step(s, t_stop)
        return self.flow.dt * self.time_unit

    def section_loads(self) -> tuple[complex, float]:
        """Section force per span F'_x + iF'_y and moment about the pitch axis (solver units)."""
        s = self.flow
        ld = surface_loads(self.grid, s.omega, s.frame, self.nu, moment_point=self.motion.pivot)
        if not (math.isfinite(ld.force.real + ld.force.imag) and math.isfinite(ld.moment)):
            raise CFDError("non-finite force (blow-up); lower cfl or refine the grid", s.t)
        return complex(ld.force), float(ld.moment)

    def loads(self) -> np.ndarray:
        """X_A, Z_A (N), M_A (N m) of both wings at the current time, (3,) ndarray (SI)."""
        force, moment = self.section_loads()
        phase = np.array([self.time / self.wing.period])
        return self.aero._body_loads(self.wing, self.geometry, self.speed, phase,
                                     np.array([force]), np.array([moment]))[0]
