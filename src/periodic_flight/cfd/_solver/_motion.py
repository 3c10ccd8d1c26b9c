r"""Prescribed rigid motion of the wing section, and the frame quantities the solver needs.

A body point r (body axes, the section centre at the origin) sits at the inertial position

.. math::

    Z(t) + e^{i\beta(t)} (r - r_p),

with Z(t) the inertial path of the pivot r_p and β(t) the chord angle (counter-clockwise from
the inertial x axis). Seen from the wing, the air (uniform velocity U_a(t), the "induced"
velocity, zero by default) moves past a rigid frame whose velocity field, in body axes, is

.. math::

    u_f(r) = V + i\Omega (r - r_p), \qquad V = e^{-i\beta}(\dot Z - U_a), \quad \Omega = \dot\beta,

with stream function ψ_f = Im(conj(V) r) − ½ Ω |r − r_p|², and the wall points accelerate
(inertially, relative to the air) at a(r) = e^{−iβ}(Z̈ − U̇_a) + (iΩ̇ − Ω²)(r − r_p). Complex
numbers stand for plane vectors throughout.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["RigidMotion", "FrameState", "translation", "hovering"]


@dataclass(frozen=True)
class FrameState:
    """Kinematics of the wing frame at one instant (body axes, relative to the air).

    Attributes
    ----------
    t : float
        Time.
    angle : float
        Chord angle β (rad, counter-clockwise from the inertial x axis).
    velocity : complex
        Velocity V of the pivot relative to the air, body axes.
    omega : float
        Angular velocity Ω = dβ/dt.
    acceleration : complex
        Acceleration of the pivot relative to the air, body axes.
    alpha : float
        Angular acceleration dΩ/dt.
    air_acceleration : complex
        Acceleration of the uniform air stream, body axes (zero unless an induced velocity
        varies in time).
    pivot : complex
        Pivot point r_p, body coordinates.
    """

    t: float
    angle: float
    velocity: complex
    omega: float
    acceleration: complex
    alpha: float
    air_acceleration: complex
    pivot: complex

    def stream_function(self, z: np.ndarray) -> np.ndarray:
        """Stream function ψ_f of the frame's rigid velocity field at body points ``z``."""
        d = z - self.pivot
        return (np.conj(self.velocity) * z).imag - 0.5 * self.omega * (d.real**2 + d.imag**2)

    def wall_velocity(self, z: np.ndarray) -> np.ndarray:
        """Rigid-body velocity V + iΩ(z − r_p) at body points ``z`` (body axes)."""
        return self.velocity + 1j * self.omega * (z - self.pivot)

    def wall_acceleration(self, z: np.ndarray) -> np.ndarray:
        """Inertial acceleration of body points ``z`` relative to the air (body axes)."""
        return self.acceleration + (1j * self.alpha - self.omega**2) * (z - self.pivot)


def _derivatives(f, t, h):
    fp, f0, fm = f(t + h), f(t), f(t - h)
    return f0, (fp - fm) / (2 * h), (fp - 2 * f0 + fm) / (h * h)


@dataclass(frozen=True)
class RigidMotion:
    r"""Prescribed rigid motion of a wing section.

    Parameters
    ----------
    position : callable
        ``position(t) -> complex``: inertial position Z(t) of the pivot.
    angle : callable
        ``angle(t) -> float``: chord angle β(t), rad, counter-clockwise from the inertial x axis.
    pivot : complex
        Body point (body coordinates, section centre at 0, leading edge at −chord/2) that
        follows ``position``; the rotation axis.
    induced_velocity : callable or None
        ``induced_velocity(t) -> complex``: uniform velocity of the air at the section
        (inertial axes), e.g. the body's translation or an induced flow.
    step : float
        Time step of the central differences that give velocities and accelerations.

    Notes
    -----
    Velocities and accelerations come from second-order central differences of the callables
    with step ``step`` (error ~ step² · third derivative); see :class:`FrameState` for the
    quantities passed to the solver.
    """

    position: Callable[[float], complex]
    angle: Callable[[float], float]
    pivot: complex = 0j
    induced_velocity: Callable[[float], complex] | None = None
    step: float = 1e-4

    def state(self, t: float) -> FrameState:
        """Return the :class:`FrameState` at time ``t``."""
        h = self.step
        _, zd, zdd = _derivatives(self.position, t, h)
        beta, om, al = _derivatives(self.angle, t, h)
        ua, uad = 0j, 0j
        if self.induced_velocity is not None:
            ua = complex(self.induced_velocity(t))
            uad = (self.induced_velocity(t + h) - self.induced_velocity(t - h)) / (2 * h)
        rot = complex(math.cos(beta), -math.sin(beta))  # e^{-i beta}
        return FrameState(
            t=float(t),
            angle=float(beta),
            velocity=complex(rot * (zd - ua)),
            omega=float(om),
            acceleration=complex(rot * (zdd - uad)),
            alpha=float(al),
            air_acceleration=complex(rot * uad),
            pivot=complex(self.pivot),
        )

    def max_speed(self, t_end: float, *, chord: float = 1.0, samples: int = 400) -> float:
        """Largest wall speed relative to the air over ``[0, t_end]`` (for the Reynolds number)."""
        tips = np.array([-0.5 * chord, 0.5 * chord])
        speeds = [
            np.abs(s.wall_velocity(tips)).max()
            for s in map(self.state, np.linspace(0.0, t_end, samples))
        ]
        return float(max(speeds))


def translation(*, speed: float = 1.0, alpha: float = 0.0, ramp: float = 0.0) -> RigidMotion:
    r"""Translation at angle of attack ``alpha`` towards −x, from rest.

    Parameters
    ----------
    speed : float
        Final speed U.
    alpha : float
        Angle of attack (rad); the leading edge (body x = −chord/2) ahead and up.
    ramp : float
        Time constant τ of the start, u(t) = U (1 − e^{−t/τ}); 0 for an impulsive start.

    Returns
    -------
    RigidMotion

    Notes
    -----
    The relative flow comes from −x: the drag is the +x force and the lift the +y force in
    inertial axes. Position Z(t) = −U (t − τ(1 − e^{−t/τ})), β = −α.
    """
    U, tau = float(speed), float(ramp)

    def position(t):
        if tau == 0.0:
            return complex(-U * t)
        return complex(-U * (t - tau * (1.0 - math.exp(-t / tau))))

    return RigidMotion(position=position, angle=lambda t: -float(alpha))


def hovering(
    *,
    amplitude: float = 2.5,
    frequency: float | None = None,
    alpha: float = math.radians(45.0),
    flip_sharpness: float = 2.0,
    flip_phase: float = 0.0,
    pivot: complex = 0j,
) -> RigidMotion:
    r"""Hovering-like section kinematics: horizontal sinusoidal stroke with a smooth flip.

    Parameters
    ----------
    amplitude : float
        Stroke amplitude A (peak to peak, in chords).
    frequency : float or None
        Stroke frequency f; default 1/(πA), which makes the peak speed πAf equal to 1.
    alpha : float
        Angle of attack at mid-stroke (rad).
    flip_sharpness : float
        K of the flip profile; larger is a faster flip.
    flip_phase : float
        Phase φ of the flip relative to stroke reversal (rad; positive advances it).
    pivot : complex
        Pitch axis in body coordinates (0: mid-chord).

    Returns
    -------
    RigidMotion

    Notes
    -----
    Z(t) = (A/2) cos(2πft), and with s(t) = tanh(K sin(2πft + φ)) / tanh K,

    .. math:: \beta(t) = -\pi/2 + (\pi/2 - \alpha)\, s(t),

    so that β = −α on the stroke towards −x and β = −(π − α) on the return, the leading edge
    (body x = −chord/2) always ahead.
    """
    A = float(amplitude)
    f = 1.0 / (math.pi * A) if frequency is None else float(frequency)
    K, phi = float(flip_sharpness), float(flip_phase)
    w = 2.0 * math.pi * f

    def position(t):
        return complex(0.5 * A * math.cos(w * t))

    def angle(t):
        s = math.tanh(K * math.sin(w * t + phi)) / math.tanh(K)
        return -0.5 * math.pi + (0.5 * math.pi - alpha) * s

    return RigidMotion(position=position, angle=angle, pivot=complex(pivot))
