r"""Kinematics of the r₂ wing section: from the 3D wing and body motion to a 2D rigid motion.

The section is the cut of the right wing at the radius of gyration r₂ normal to the span x_w.
Its pitch-axis point sits at r_h + r₂ x_w (body axes, from the body centre of mass) and moves
relative to still air with

.. math::

    \mathbf v = \mathbf V + \boldsymbol\Omega\times(\mathbf r_h + r_2\hat x_w)
              + \boldsymbol\omega_{rel}\times r_2\hat x_w ,
    \qquad \mathbf V = (u, 0, w),\ \boldsymbol\Omega = (0, q, 0),

(flapping, body translation and q × r). Projected on the section plane (the spanwise component
v·x_w is dropped) and written in the 2D section axes of the solver, x̂ = z_w (chord, leading to
trailing edge), ŷ = −y_w (so that ẑ = x̂ × ŷ = x_w and counter-clockwise is a positive rotation
about the span),

.. math::

    V_s = \mathbf v\cdot\hat z_w - i\,\mathbf v\cdot\hat y_w, \qquad
    \Omega_s = (\boldsymbol\omega_{rel} + \boldsymbol\Omega)\cdot\hat x_w
             = \dot\alpha + q\,(\hat y_b\cdot\hat x_w),

the flip rate plus the spanwise component of the body pitch rate. The 2D motion is the rigid
motion with these body-axis velocity and rotation rate; its acceleration is the 2D one,
a = V̇_s + iΩ_s V_s, which keeps the solver's pressure consistent with its flow (the 3D
centripetal and out-of-plane accelerations of the section are left out, as the strip model
leaves out all spanwise flow). Samples over one period are interpolated by trigonometric
(Fourier) interpolation; derivatives and the chord angle β = ∫Ω_s dt are taken on the series.

Units of the solver: length c_s (the section chord), speed U_s (the cycle-mean flapping speed
of the section, mean |ω_rel × r₂x̂_w|, independent of the body motion so that all runs of one
wing share it), time c_s/U_s, kinematic viscosity 1/Re with Re = U_s c_s/ν.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..._memo import memo
from ...aero import WingMotion, wing_angular_velocity
from .._solver._motion import FrameState

__all__ = ["SectionKinematics", "SectionMotion", "StripGeometry", "reference_speed",
           "section_kinematics", "strip_geometry", "wing_frames"]


@dataclass(frozen=True)
class StripGeometry:
    r"""Section geometry and the strip-similarity factors of one wing (SI).

    Attributes
    ----------
    radius : float
        r₂ = r̂₂ R, spanwise station of the section (m).
    chord : float
        c_s, chord of the section (m): the mean chord c̄ or the planform chord c(r₂).
    force_factor : float
        S / c_s: one wing's force is ``F = F' S / c_s`` with F' the section force per span.
    couple_factor : float
        ∫ r² c² dr / (r₂² c_s²): one wing's pitch couple about its span axis is
        ``M = M' · couple_factor`` with M' the section moment per span about the pitch axis.
    center_of_force : float
        r_F = ∫ r³ c dr / ∫ r² c dr (m), the spanwise point of action of the force.
    """

    radius: float
    chord: float
    force_factor: float
    couple_factor: float
    center_of_force: float


def strip_geometry(wing: WingMotion, chord: str = "mean") -> StripGeometry:
    r"""Strip-similarity geometry of the wing's planform.

    Parameters
    ----------
    wing : WingMotion
    chord : {"mean", "local"}
        Section chord: the mean chord c̄ = S/R (the reference length of flight-model §5,
        so that the section Reynolds number is the insect's Re) or the planform chord c(r₂).

    Returns
    -------
    StripGeometry

    Notes
    -----
    Strip similarity: every element at radius r carries the section's force coefficient at
    the speed r φ̇, dF = C_F ½ρ(rφ̇)² c(r) dr, so

    .. math::

        F = C_F\,\tfrac12\rho\dot\phi^2\!\int_0^R r^2 c\,dr = C_F\,\tfrac12\rho(r_2\dot\phi)^2 S
          = F'\,S/c_s, \qquad
        M = C_M\,\tfrac12\rho\dot\phi^2\!\int_0^R r^2 c^2 dr
          = M'\,\frac{\int r^2c^2dr}{r_2^2 c_s^2},

    with F' = C_F ½ρ(r₂φ̇)²c_s and M' = C_M ½ρ(r₂φ̇)²c_s² the section's loads per unit span.
    The force acts at r_F = ∫r³c dr / ∫r²c dr; for Ellington's beta planform with exponents
    (p, q) the moments are those of the beta distribution, r_F / R = (p + 2)/(p + q + 2).
    """
    plan = wing.planform
    R = plan.length
    r2 = plan.r2_ratio * R
    if chord == "mean":
        c_s = plan.mean_chord
    elif chord == "local":
        c_s = float(plan.chord(plan.r2_ratio))
    else:
        raise ValueError(f"chord={chord!r}; use 'mean' (c̄ = S/R) or 'local' (c(r₂))")
    p, q = plan.exponents
    r_f = R * (p + 2.0) / (p + q + 2.0)
    r, dr, c = plan.quadrature(48)
    couple = float(np.sum(r**2 * c**2 * dr)) / (r2**2 * c_s**2)
    return StripGeometry(radius=r2, chord=float(c_s), force_factor=plan.area / c_s,
                         couple_factor=couple, center_of_force=float(r_f))


def _frames_function(wing: WingMotion) -> ca.Function:
    """``frames(t) -> (R, omega)`` of the wing, built once per wing (kept on it)."""
    def build():
        t = ca.SX.sym("t")
        R = ca.SX(wing.rotation(t))
        return ca.Function("frames", [t], [R, wing_angular_velocity(R, t)], ["t"],
                           ["R", "omega"])

    return memo(wing, "frames", build)


def wing_frames(wing: WingMotion, t) -> tuple[np.ndarray, np.ndarray]:
    """Wing axes and relative angular velocity at times ``t`` (s).

    Parameters
    ----------
    wing : WingMotion
    t : (n,) array_like

    Returns
    -------
    rotation : (n, 3, 3) ndarray
        Body ← wing; columns x_w, y_w, z_w.
    omega : (n, 3) ndarray
        Angular velocity of the wing relative to the body, body axes (rad/s).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    fun = _frames_function(wing).map(t.size)
    R, om = fun(t[None, :])
    R = np.asarray(R).reshape(3, t.size, 3).transpose(1, 0, 2)  # columns stacked by map
    return R, np.asarray(om).T


@dataclass(frozen=True, eq=False)
class SectionKinematics:
    """Section kinematics sampled over one period, in solver units (picklable, hashable bytes).

    Attributes
    ----------
    velocity : (n,) complex ndarray
        V_s at phases k/n: pivot velocity relative to the air in section axes, in units U_s.
    omega : (n,) ndarray
        Ω_s, rotation rate of the section (counter-clockwise = about +x_w), units U_s/c_s.
    period : float
        Wingbeat period in units c_s/U_s.
    pivot : complex
        Pitch axis in section coordinates (chord 1, centre at 0, leading edge at −½).
    """

    velocity: np.ndarray
    omega: np.ndarray
    period: float
    pivot: complex

    def __post_init__(self):
        v = np.ascontiguousarray(self.velocity, dtype=complex)
        w = np.ascontiguousarray(self.omega, dtype=float)
        if v.ndim != 1 or v.shape != w.shape or v.size < 8:
            raise ValueError("velocity and omega must be 1D arrays of the same length >= 8, got "
                             f"{v.shape} and {w.shape}")
        if not (np.isfinite(v).all() and np.isfinite(w).all() and self.period > 0):
            raise ValueError("section kinematics must be finite and the period positive")
        object.__setattr__(self, "velocity", v)
        object.__setattr__(self, "omega", w)

    def motion(self) -> SectionMotion:
        """The rigid motion the solver runs (:class:`SectionMotion`)."""
        return SectionMotion(self)


class _Fourier:
    """Trigonometric interpolant of periodic samples: value, time derivative and integral."""

    def __init__(self, samples: np.ndarray, period: float):
        n = samples.size
        coef = np.fft.fft(samples) / n
        k = np.fft.fftfreq(n, 1.0 / n)
        if n % 2 == 0:
            coef[n // 2] = 0.0  # Nyquist mode: not resolved, dropped
        self.mean = coef[0]
        self.coef = coef
        self.omega = 2.0 * math.pi * k / period
        inv = np.zeros_like(self.omega)
        inv[1:] = 1.0 / self.omega[1:]
        self.inv = inv
        self.offset = (-1j * inv * coef).sum()

    def __call__(self, t: float):
        e = self.coef * np.exp(1j * self.omega * t)
        value = e.sum()
        rate = (1j * self.omega * e).sum()
        integral = self.mean * t + (-1j * self.inv * e).sum() - self.offset
        return value, rate, integral


@dataclass(frozen=True, eq=False)
class SectionMotion:
    """The solver's rigid motion of the section (duck-types :class:`RigidMotion`).

    :meth:`state` gives V_s, Ω_s, their rates from the Fourier series of the samples, the
    chord angle β = ∫₀ᵗ Ω_s dt and the acceleration a = V̇_s + iΩ_s V_s of a rigid 2D motion.
    """

    kinematics: SectionKinematics
    _v: _Fourier = field(init=False, repr=False)
    _w: _Fourier = field(init=False, repr=False)

    def __post_init__(self):
        k = self.kinematics
        object.__setattr__(self, "_v", _Fourier(k.velocity, k.period))
        object.__setattr__(self, "_w", _Fourier(k.omega, k.period))

    @property
    def pivot(self) -> complex:
        """Pitch axis, section coordinates."""
        return self.kinematics.pivot

    def state(self, t: float) -> FrameState:
        """Return the :class:`FrameState` at time ``t`` (solver units)."""
        v, vdot, _ = self._v(t)
        w, wdot, beta = self._w(t)
        w, wdot, beta = float(w.real), float(wdot.real), float(beta.real)
        return FrameState(t=float(t), angle=beta, velocity=complex(v), omega=w,
                          acceleration=complex(vdot + 1j * w * v), alpha=wdot,
                          air_acceleration=0j, pivot=complex(self.pivot))

    def max_speed(self, t_end: float = 0.0, *, chord: float = 1.0, samples: int = 0) -> float:
        """Largest speed of the section's edges relative to the air over a period."""
        k = self.kinematics
        tips = np.array([-0.5 * chord, 0.5 * chord]) - k.pivot
        speed = np.abs(k.velocity[:, None] + 1j * k.omega[:, None] * tips[None, :])
        return float(speed.max())


def section_kinematics(wing: WingMotion, body: np.ndarray, geometry: StripGeometry,
                       speed: float) -> SectionKinematics:
    r"""Sample the section kinematics over one period.

    Parameters
    ----------
    wing : WingMotion
    body : (n, 3) ndarray
        u, w (m/s), q (rad/s) at phases k/n, k = 0 … n−1.
    geometry : StripGeometry
    speed : float
        U_s (m/s), the speed unit (:func:`reference_speed`).

    Returns
    -------
    SectionKinematics

    Notes
    -----
    v = V + Ω × (r_h + r₂x̂_w) + ω_rel × r₂x̂_w, V_s = (v·z_w − i v·y_w)/U_s,
    Ω_s = (ω_rel + Ω)·x_w · c_s/U_s (module docstring).
    """
    body = np.asarray(body, dtype=float)
    n = body.shape[0]
    t = np.arange(n) * (wing.period / n)
    R, om_rel = wing_frames(wing, t)
    xw, yw, zw = R[:, :, 0], R[:, :, 1], R[:, :, 2]
    V = np.column_stack([body[:, 0], np.zeros(n), body[:, 1]])
    Om = np.column_stack([np.zeros(n), body[:, 2], np.zeros(n)])
    arm = geometry.radius * xw
    v = V + np.cross(Om, np.asarray(wing.hinge)[None, :] + arm) + np.cross(om_rel, arm)
    vs = (np.einsum("ij,ij->i", v, zw) - 1j * np.einsum("ij,ij->i", v, yw)) / speed
    ws = np.einsum("ij,ij->i", om_rel + Om, xw) * geometry.chord / speed
    return SectionKinematics(velocity=vs, omega=ws,
                             period=wing.period * speed / geometry.chord,
                             pivot=complex(wing.pitch_axis - 0.5))


def reference_speed(wing: WingMotion, geometry: StripGeometry, n: int = 512) -> float:
    """U_s: cycle-mean flapping speed |ω_rel × r₂x̂_w| of the section (m/s).

    A wing that does not flap gets c_s/T, so that a run at rest still has finite units.
    """
    t = np.arange(n) * (wing.period / n)
    R, om_rel = wing_frames(wing, t)
    speed = float(np.mean(np.linalg.norm(np.cross(om_rel, R[:, :, 0]), axis=1)))
    speed *= geometry.radius
    return speed if speed > 1e-12 * geometry.chord / wing.period else geometry.chord / wing.period
