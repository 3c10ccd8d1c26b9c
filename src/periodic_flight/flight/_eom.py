"""Longitudinal equations of motion of a body with two flapping rigid wings (flight-model §3).

Newton-Euler for the whole system (body + two wings with prescribed relative motion) in body axes
at the centre of mass O of the wingless body; the derivation is in docs/flight-model.rst. With
V = (u, 0, w), Ω = (0, q, 0), g_B = g(-sin θ, 0, cos θ), the wings' first moment about O
S = Σ m_w d_k = (S_x, 0, S_z), the system's pitch inertia about O I(t) = I_b + Σ J_O,k,yy and the
wings' relative angular momentum about O h(t) = Σ [m_w d_k × ḋ_k + J_c,k ω_rel,k]_y (dots: rates
in body axes, all prescribed), the equations are

    m u̇ + S_z q̇ = X_A - m g sin θ - m q w - 2 q Ṡ_z - S̈_x + q² S_x
    m ẇ - S_x q̇ = Z_A + m g cos θ + m q u + 2 q Ṡ_x - S̈_z + q² S_z
    S_z u̇ - S_x ẇ + I q̇ = M_A - g (S_z sin θ + S_x cos θ) - q (u S_x + w S_z) - İ q - ḣ
    θ̇ = q

with m the total mass. Aerodynamic loads that depend on the body accelerations (added mass) are
affine in them and join the mass matrix. Computed in SI, then scaled to the units of §5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..aero import AeroModel, BetaPlanform, WingMotion, wing_angular_velocity
from ._insect import Insect
from ._kinematics import flip_angle, stroke_angle, wing_rotation
from ._units import ReferenceScales, reference_scales

__all__ = ["KINEMATIC_PARAMETERS", "STATES", "FlightModel"]

#: Longitudinal state, in the units of §5: u/U, w/U, q T, θ.
STATES = ("u", "w", "q", "theta")
#: Kinematic parameters that may be symbolic (free in a trim): rad.
KINEMATIC_PARAMETERS = ("alpha_d", "alpha_u", "phi_bar", "stroke_amplitude")


@dataclass(frozen=True, eq=False)
class FlightModel:
    """An insect, an aerodynamic model and the longitudinal equations of motion.

    Parameters
    ----------
    insect : Insect
        Validated data (:func:`load_insect`).
    aero : AeroModel
        Aerodynamic model (e.g. :class:`periodic_flight.aero.QuasiSteady`).
    gravity : bool
        Include gravity (switch off for the momentum-conservation check).

    Notes
    -----
    The reference scales stay those of the data (U from the data's Φ) even when Φ is a free
    parameter, so the non-dimensional state keeps its meaning.
    """

    insect: Insect
    aero: AeroModel
    gravity: bool = True
    scales: ReferenceScales = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "scales", reference_scales(self.insect))

    # -- kinematics ------------------------------------------------------------------------
    def parameters(self, values: dict | None = None) -> dict:
        """Full kinematic parameter set: data values overridden by ``values`` (rad)."""
        k = self.insect.kinematics
        full = {"alpha_d": math.radians(35.0), "alpha_u": math.radians(35.0),
                "phi_bar": self.geometric_phi_bar(), "stroke_amplitude": k.stroke_amplitude}
        for key, value in (values or {}).items():
            if key not in full:
                raise KeyError(f"unknown kinematic parameter {key!r}; use {KINEMATIC_PARAMETERS}")
            full[key] = value
        return full

    def geometric_phi_bar(self) -> float:
        """φ̄ that puts the mean lift at r₂ above the body centre of mass (§6 estimate, rad)."""
        x_hinge = self.insect.hinge_position[0]
        r2 = self.insect.wing.r2_ratio * self.insect.wing.length
        beta = self.insect.kinematics.stroke_plane_angle
        return math.asin(max(-1.0, min(1.0, x_hinge / (r2 * math.cos(beta)))))

    def wing_motion(self, params: dict | None = None) -> WingMotion:
        """The right wing's :class:`~periodic_flight.aero.WingMotion` (t in s), SI."""
        p = self.parameters(params)
        ins = self.insect
        n = ins.kinematics.frequency
        beta = ins.kinematics.stroke_plane_angle
        dtr = ins.kinematics.rotation_duration

        def rotation(t):
            phase = t * n
            phi = stroke_angle(phase, p["phi_bar"], p["stroke_amplitude"])
            alpha = flip_angle(phase, p["alpha_d"], p["alpha_u"], dtr)
            return wing_rotation(phi, alpha, beta)

        w = ins.wing
        return WingMotion(planform=BetaPlanform(w.length, w.mean_chord, w.r2_ratio, w.r1_ratio),
                          hinge=ins.hinge_position, pitch_axis=w.pitch_axis, rotation=rotation,
                          period=1.0 / n, density=ins.air.density,
                          kinematic_viscosity=ins.air.kinematic_viscosity)

    # -- wing inertia ----------------------------------------------------------------------
    def _wing_tensors(self):
        w = self.insect.wing
        j_h = np.array([[w.inertia_x, 0.0, -w.inertia_xz],
                        [0.0, w.inertia_y, 0.0],
                        [-w.inertia_xz, 0.0, w.inertia_z]])
        rho_c = np.array([w.center_of_mass_span * w.length, 0.0,
                          w.center_of_mass_chord * w.mean_chord])
        j_c = j_h - w.mass * (rho_c @ rho_c * np.eye(3) - np.outer(rho_c, rho_c))
        return ca.DM(j_c), ca.DM(rho_c)

    def wing_inertia_terms(self, wing: WingMotion, t):
        """Prescribed inertia terms of both wings, SI, as CasADi expressions of t (s).

        Returns
        -------
        dict
            ``S`` (3,1) first moment Σ m_w d_k about O, ``S_dot``, ``S_ddot``; ``I`` pitch
            inertia of body and wings about O and ``I_dot``; ``h`` the wings' relative angular
            momentum about y and ``h_dot``.

        Notes
        -----
        Right wing: ``d = r_h + R ρ_c``, ``J_O,yy = [R J_c Rᵀ + m_w(|d|² 1 - d dᵀ)]_yy``,
        ``h = [m_w d × ḋ + R J_c Rᵀ ω_rel]_y``. The mirror-image left wing adds the same x, z
        components of S and the same y components of J and h.
        """
        tau = ca.SX.sym("tau")
        m_w = self.insect.wing.mass
        j_c, rho_c = self._wing_tensors()
        R = wing.rotation(tau)
        rh = wing.hinge_vector
        d = rh + R @ rho_c
        d_dot = ca.jacobian(d, tau)
        w_rel = wing_angular_velocity(R, tau)
        j_b = R @ j_c @ R.T
        j_o = j_b + m_w * (ca.dot(d, d) * ca.SX.eye(3) - d @ d.T)
        mirror = ca.DM([1.0, 0.0, 1.0])
        S = 2.0 * m_w * d * mirror
        S_dot = ca.jacobian(S, tau)
        inertia = self.insect.body.pitch_inertia + 2.0 * j_o[1, 1]
        h = 2.0 * (m_w * ca.cross(d, d_dot) + j_b @ w_rel)[1]
        out = {"S": S, "S_dot": S_dot, "S_ddot": ca.jacobian(S_dot, tau), "I": inertia,
               "I_dot": ca.jacobian(inertia, tau), "h": h, "h_dot": ca.jacobian(h, tau)}
        keys = list(out)
        vals = ca.substitute([out[k] for k in keys], [tau], [t])
        return dict(zip(keys, vals))

    # -- equations of motion ---------------------------------------------------------------
    def equations_si(self, t, x, params: dict | None = None) -> dict:
        """Equations of motion in SI as CasADi SX expressions.

        Parameters
        ----------
        t : CasADi SX scalar
            Time (s).
        x : (4, 1) CasADi SX
            (u, w, q, θ) in m/s, m/s, rad/s, rad.
        params : dict, optional
            Kinematic parameters (rad; numbers or SX symbols), see :meth:`parameters`.

        Returns
        -------
        dict of CasADi SX
            ``xdot`` (4,1); ``aero`` (X_A, Z_A, M_A); ``inertial`` (X_I, Z_I, M_I): the wing
            reactions such that ``u̇ = (X_A - X_I)/m - g sin θ - q w``, ``ẇ = (Z_A - Z_I)/m + g
            cos θ + q u``, ``I_b q̇ = M_A - M_I + M_G``; ``gravity_moment`` M_G = -g(S_z sin θ +
            S_x cos θ); ``pitch_inertia`` I(t).

        Notes
        -----
        See the module docstring for the equations; the added-mass part of the aerodynamic
        loads, affine in a = (u̇, ẇ, q̇), is moved to the left: ``(M - ∂L/∂a) a = r(t, x) +
        L(t, x, 0)``.
        """
        ins = self.insect
        wing = self.wing_motion(params)
        terms = self.wing_inertia_terms(wing, t)
        m = ins.total_mass
        g = ins.air.gravity if self.gravity else 0.0
        u, w, q, theta = x[0], x[1], x[2], x[3]
        S, Sd, Sdd = terms["S"], terms["S_dot"], terms["S_ddot"]
        sx, sz = S[0], S[2]
        mass_matrix = ca.vertcat(ca.horzcat(m, 0, sz), ca.horzcat(0, m, -sx),
                                 ca.horzcat(sz, -sx, terms["I"]))
        m_g = -g * (sz * ca.sin(theta) + sx * ca.cos(theta))
        rest = ca.vertcat(
            -m * g * ca.sin(theta) - m * q * w - 2 * q * Sd[2] - Sdd[0] + q ** 2 * sx,
            m * g * ca.cos(theta) + m * q * u + 2 * q * Sd[0] - Sdd[2] + q ** 2 * sz,
            m_g - q * (u * sx + w * sz) - terms["I_dot"] * q - terms["h_dot"])
        # Aerodynamics, affine in the body accelerations a.
        a = ca.SX.sym("a", 3)
        loads_a = self.aero.loads(wing, t, x, ca.vertcat(a, q))
        loads_jac = ca.jacobian(loads_a, a)
        loads0 = ca.substitute(loads_a, a, ca.SX.zeros(3))
        acc = ca.solve(mass_matrix - loads_jac, rest + loads0)
        loads = loads0 + loads_jac @ acc
        xdot = ca.vertcat(acc, q)
        i_b = ins.body.pitch_inertia
        inertial = ca.vertcat(loads[0] - m * (acc[0] + g * ca.sin(theta) + q * w),
                              loads[1] - m * (acc[1] - g * ca.cos(theta) - q * u),
                              loads[2] + m_g - i_b * acc[2])
        return {"xdot": xdot, "aero": loads, "inertial": inertial, "gravity_moment": m_g,
                "pitch_inertia": terms["I"]}

    def equations(self, t, x, params: dict | None = None) -> dict:
        """Equations of motion in the units of §5 (period 1), CasADi SX.

        Parameters
        ----------
        t : CasADi SX scalar
            Time in wingbeat periods.
        x : (4, 1) CasADi SX
            (u/U, w/U, q T, θ).
        params : dict, optional
            Kinematic parameters (rad).

        Returns
        -------
        dict of CasADi SX
            As :meth:`equations_si`, with ``xdot`` = d x/dt in these units, forces divided by
            ½ρU²(2S), moments by ½ρU²(2S)c, inertia by ½ρU²(2S)cT².

        Notes
        -----
        ``dx*/dt* = T D⁻¹ f_SI(T t*, D x*)``, ``D = diag(U, U, 1/T, 1)``.
        """
        sc = self.scales
        out = self.equations_si(sc.time * t, sc.state_to_si(x), params)
        force = ca.DM([sc.force, sc.force, sc.moment])
        return {"xdot": sc.time * sc.state_from_si(out["xdot"]),
                "aero": out["aero"] / force, "inertial": out["inertial"] / force,
                "gravity_moment": out["gravity_moment"] / sc.moment,
                "pitch_inertia": out["pitch_inertia"] / sc.inertia}

    # -- momentum (independent of the equations, for checks) -------------------------------
    def momentum_si(self, t, x, params: dict | None = None):
        """Linear momentum P (3,) and angular momentum H_O (3,) about O of the whole system, SI.

        Computed body by body from the definitions, both wings explicitly (the left one as the
        mirror image), in body axes: ``P = m_b V + Σ m_w v_c,k``, ``H_O = I_b Ω + Σ (m_w d_k ×
        v_c,k + J_c,k ω_k)`` with ``v_c,k = V + Ω × d_k + ḋ_k`` and ``ω_k = Ω + ω_rel,k``.
        """
        tau = ca.SX.sym("tau")
        wing = self.wing_motion(params)
        m_w = self.insect.wing.mass
        j_c, rho_c = self._wing_tensors()
        V = ca.vertcat(x[0], 0, x[1])
        Om = ca.vertcat(0, x[2], 0)
        M = ca.diag(ca.DM([1.0, -1.0, 1.0]))
        R_r = wing.rotation(tau)
        P = self.insect.body.mass * V
        H = self.insect.body.pitch_inertia * Om
        for R, rh in ((R_r, wing.hinge_vector), (M @ R_r @ M, M @ wing.hinge_vector)):
            d = rh + R @ rho_c
            d_dot = ca.jacobian(d, tau)
            v_c = V + ca.cross(Om, d) + d_dot
            omega = Om + wing_angular_velocity(R, tau)
            P = P + m_w * v_c
            H = H + m_w * ca.cross(d, v_c) + R @ j_c @ R.T @ omega
        return ca.substitute([P, H], [tau], [t])
