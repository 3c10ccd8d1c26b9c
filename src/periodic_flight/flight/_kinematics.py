"""Prescribed wing kinematics of flight-model §4, as CasADi expressions.

Time t is in wingbeat periods (t = 0 at the rearmost position, 0 < t < ½ the downstroke).

    φ(t) = φ̄ + ½ Φ cos 2πt                                    (stroke angle, positive backwards)
    α(t) = α_d + Δα [1 - ρ(s/Δt_r) + ρ((s - ½)/Δt_r)],  Δα = π - α_u - α_d,
    s = (t + Δt_r/2) mod 1,  ρ(σ) = σ - sin(2πσ)/(2π) on [0, 1], 0 below, 1 above,

which is eqs. 2.3-2.5 of the paper: supination centred on t = ½ takes α from α_d to π - α_u,
pronation centred on t = 0 takes it back; α, α̇ and α̈ are continuous (ρ', ρ'' vanish at 0, 1).
α is the geometric angle between the chord and the stroke plane, from the same side throughout.
"""

from __future__ import annotations

import math

import casadi as ca

__all__ = ["flip_angle", "smooth_ramp", "stroke_angle", "wing_rotation"]


def smooth_ramp(sigma):
    """ρ(σ) = σ - sin(2πσ)/(2π) clipped to 0 for σ <= 0 and 1 for σ >= 1."""
    inner = sigma - ca.sin(2 * math.pi * sigma) / (2 * math.pi)
    return ca.if_else(sigma <= 0, 0.0, ca.if_else(sigma >= 1, 1.0, inner))


def stroke_angle(t, phi_bar, amplitude):
    """Stroke (positional) angle φ(t) = φ̄ + ½ Φ cos 2πt (rad), t in periods."""
    return phi_bar + 0.5 * amplitude * ca.cos(2 * math.pi * t)


def flip_angle(t, alpha_d, alpha_u, rotation_duration):
    """Geometric angle of attack α(t) of eqs. 2.3-2.5 (rad), t in periods.

    Parameters
    ----------
    t : CasADi scalar or float
        Time in wingbeat periods (any real; the motion is 1-periodic).
    alpha_d, alpha_u : CasADi scalar or float
        Angles of attack in downstroke and upstroke translation (rad).
    rotation_duration : float
        Δt_r, duration of each flip as a fraction of the period, 0 < Δt_r < ½.

    Returns
    -------
    CasADi scalar
        α(t), running from α_d (downstroke) to π - α_u (upstroke).

    Notes
    -----
    Supination starts at t₁ = m - ½ - Δt_r/2: ``α = α_d + a(t - t₁) - (a Δt_r/2π) sin(2π(t -
    t₁)/Δt_r)``, ``a = (π - α_u - α_d)/Δt_r``; pronation is the same construction back to α_d.
    """
    s = ca.fmod(ca.fmod(t + 0.5 * rotation_duration, 1.0) + 1.0, 1.0)
    delta = math.pi - alpha_u - alpha_d
    return alpha_d + delta * (1 - smooth_ramp(s / rotation_duration)
                              + smooth_ramp((s - 0.5) / rotation_duration))


def wing_rotation(phi, alpha, stroke_plane_angle):
    """Body ← wing rotation matrix of the right wing, (3, 3) CasADi.

    Parameters
    ----------
    phi : CasADi scalar
        Stroke angle, positive backwards from the lateral axis y_b, in the stroke plane.
    alpha : CasADi scalar
        Geometric angle between chord and stroke plane (§4).
    stroke_plane_angle : float
        β: stroke plane tilted down at the front by β from the body x axis.

    Returns
    -------
    (3, 3) CasADi
        Columns x_w (span, outwards), y_w = z_w × x_w (wing normal), z_w (chord, leading to
        trailing edge), in body axes (x forward, y right, z down).

    Notes
    -----
    With e_s = (cos β, 0, sin β) (forward in the stroke plane), n = (-sin β, 0, cos β) (stroke-
    plane normal, downwards) and ŷ = (0, 1, 0):
    ``x_w = cos φ ŷ - sin φ e_s``, ``e_φ = ∂x_w/∂φ = -sin φ ŷ - cos φ e_s`` (backwards along
    the stroke), ``z_w = cos α e_φ + sin α n``. In the downstroke (wing moving forward, α ≈ α_d)
    the leading edge is ahead and above the trailing edge. The relative angular velocity is
    ``φ̇ n + α̇ x_w``.
    """
    cb, sb = math.cos(stroke_plane_angle), math.sin(stroke_plane_angle)
    e_s = ca.DM([cb, 0.0, sb])
    n = ca.DM([-sb, 0.0, cb])
    y = ca.DM([0.0, 1.0, 0.0])
    x_w = ca.cos(phi) * y - ca.sin(phi) * e_s
    e_phi = -ca.sin(phi) * y - ca.cos(phi) * e_s
    z_w = ca.cos(alpha) * e_phi + ca.sin(alpha) * n
    y_w = ca.cross(z_w, x_w)
    return ca.horzcat(x_w, y_w, z_w)
