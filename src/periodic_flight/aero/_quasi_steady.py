"""Quasi-steady blade-element model of a flapping flat-plate wing (aerodynamics §1).

Per element at radius r (chord c, width dr), with v the velocity of the element's pitch-axis
point relative to still air (body translation V, body rotation Ω × r and the wing's motion
relative to the body), projected on the section plane (the spanwise part dropped):
v = v_c ĉ + v_n n̂ (ĉ = z_w chord from leading to trailing edge, n̂ = y_w = z_w × x_w),
|v| = (v_c² + v_n² + ε²)^½ and α_e = atan2((v_n² + ε²)^½, -v_c) ∈ [0, π]:

    translation   dL = ½ ρ C_L(α_e) |v| σ(v_n) (-v_n ĉ + v_c n̂) c dr,
                  dD = -½ ρ C_D(α_e) |v| (v_c ĉ + v_n n̂) c dr,
    rotation      dF_r = ρ |v| ω_s c² dr π [w (¾ - x̂₀) - (1 - w)(x̂₀ - ¼)] n̂,
    added mass    P_e = m_a v_n,mid n̂,  m_a = (π/4) ρ c² dr,  Π_e = (π/128) ρ c⁴ dr ω_s x_w,
                  dF_a = -dP_e/dt,  dM_a = r_e × (-dP_e/dt) - v_e × P_e - dΠ_e/dt,

σ = tanh(v_n / (δ|v|)) the smoothed sign of v_n, ω_s = (Ω + ω_rel)·x_w the wing's total angular
velocity about its span (flip rate plus the spanwise part of the body's pitch rate), w the
leading-edge-first weight of :func:`leading_edge_weight`. Translational and rotational forces
act at the centre of pressure x̂_cp = 0.82 α_e/π + 0.05 behind the edge that leads in the local
flow. The added mass is Kirchhoff's impulse form for force *and* moment: r_e, v_e are the
position (from the body centre of mass) and the total velocity of the element's mid-chord
point, the derivatives are inertial (in body axes: the rate of the components + Ω ×), and
-v_e × P_e is the Munk moment, m_a v_n v_c about the span (and -m_a v_n v_s about the chord).
The derivation of every term's dependence on the body motion (u, w, q) is the documentation
page "Quasi-steady loads under body motion".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from ._coefficients import DICKINSON_1999, ForceCoefficients, leading_edge_weight
from ._interface import AeroModel, WingMotion, wing_angular_velocity

__all__ = ["QuasiSteady"]

_ADDED_MASS = ("impulse", "acceleration", "none")


@dataclass(frozen=True, eq=False)
class QuasiSteady(AeroModel):
    """Quasi-steady blade-element aerodynamics, symbolic in CasADi.

    Parameters
    ----------
    coefficients : ForceCoefficients
        Translational C_L, C_D fits; default Dickinson, Lehmann & Sane (1999).
    rotational : bool
        Include rotational circulation (Sane & Dickinson 2002), ``C_rot = π(¾ - x̂₀)`` with x̂₀
        from the edge that leads in the local flow, at the rate ω_s = flip rate + q (ŷ·x_w).
    added_mass : {"impulse", "acceleration", "none"}
        ``"impulse"``: Kirchhoff form, dF_a = -dP_e/dt with P_e = m_a v_n n̂ and the derivative
        in the inertial frame, moment r_e × dF_a - v_e × P_e - dΠ_e/dt (with the Munk moment
        -v_e × P_e): cycle means exactly zero with the body held, mean moment -V × P̄ in
        steady translation.
        ``"acceleration"``: the shortcut dF_a = -m_a (a·n̂) n̂ at mid-chord (Sane & Dickinson
        2001), which is not a total derivative and adds a spurious mean lift; no Munk moment.
    center_of_pressure : (2,) tuple of float
        (slope, offset) of x̂_cp = slope α_e/π + offset (Dickinson et al. 1999).
    n_span : int
        Gauss-Legendre nodes over the span.
    smoothing : float
        Width δ (rad) of the tanh smoothing of the lift sign at v_n = 0 and of the switch between
        leading-edge-first and trailing-edge-first branches at α_e = 90°; 0 gives sharp switches.
    speed_floor : float
        ε (m/s) in ``|v| = (v_c² + v_n² + ε²)^½``, which keeps derivatives finite where an
        element's velocity vanishes at stroke reversal.
    munk_moment : bool
        Default True: the impulse-form added-mass moment includes the Munk moment -v_e × P_e,
        as Kirchhoff's equations require. ``False`` drops it (moment r_e × dF_a - dΠ_e/dt
        only): the model before issue #16 (bit-identical), on the view that the measured
        centre of pressure already holds the steady Munk couple; for comparison (its
        cycle-mean moment with the body held is then not zero). No effect unless
        ``added_mass="impulse"``.

    Examples
    --------
    >>> from periodic_flight.aero import QuasiSteady
    >>> QuasiSteady().munk_moment, QuasiSteady().added_mass
    (True, 'impulse')
    """

    coefficients: ForceCoefficients = DICKINSON_1999
    rotational: bool = True
    added_mass: str = "impulse"
    center_of_pressure: tuple[float, float] = (0.82, 0.05)
    n_span: int = 12
    smoothing: float = 0.05
    speed_floor: float = 1e-6
    munk_moment: bool = True

    name = "quasi-steady"
    description = ("the quasi-steady blade-element model with literature coefficients "
                   "(Dickinson et al. 1999 fits, Sane & Dickinson rotational circulation, "
                   "impulse-form added mass; aerodynamics §1), never fitted to the paper")
    symbolic = True

    def __post_init__(self):
        if self.added_mass not in _ADDED_MASS:
            raise ValueError(f"added_mass={self.added_mass!r}; use one of {_ADDED_MASS}")
        if self.smoothing < 0 or self.speed_floor < 0 or self.n_span < 1:
            raise ValueError("smoothing and speed_floor must be >= 0 and n_span >= 1")

    def loads(self, wing: WingMotion, t, x, xdot=None):
        """Loads (X_A, Z_A, M_A) of both wings, SI, as a (3, 1) CasADi SX expression.

        Parameters
        ----------
        wing : WingMotion
        t : CasADi SX scalar
            Time (s).
        x : (4, 1) CasADi SX
            (u, w, q, θ), SI.
        xdot : (4, 1) CasADi SX, optional
            Body accelerations for the added mass; ``None`` sets them to zero.

        Returns
        -------
        (3, 1) CasADi SX

        Notes
        -----
        Element velocity ``v = V + Ω × r_h + ω × (r x_w)`` with ``V = (u, 0, w)``, ``Ω = (0, q,
        0)``, ``ω = Ω + ω_rel`` the wing's absolute angular velocity; force per element as in the
        module docstring; moment ``Σ r_cp × dF`` about the body centre of mass. Added mass per
        element with impulse ``P_e = m_a v_n,mid n̂`` at the mid-chord point r_e (velocity
        v_e): ``dF_e = -(Ṗ_e + Ω × P_e)``, ``dM_e = r_e × dF_e - v_e × P_e - (Π̇_e + Ω × Π_e)``,
        ``Π_e = (π/128) ρ c⁴ dr ω_s x_w``; dots are total time derivatives of body-axis
        components (by AD along t and the body state, using ``xdot``), the ``Ω ×`` terms turn
        them into inertial derivatives. Left wing = mirror image: X, Z, M doubled.

        References
        ----------
        .. [1] Dickinson, Lehmann & Sane, Science 284, 1954-1960 (1999).
        .. [2] Sane & Dickinson, J. Exp. Biol. 205, 1087-1096 (2002).
        """
        if xdot is None:
            xdot = ca.SX.zeros(4, 1)
        # Fresh symbols so that derivatives in t and x are taken by AD, then substituted.
        tau, xi, xidot = ca.SX.sym("tau"), ca.SX.sym("xi", 4), ca.SX.sym("xidot", 4)
        force, moment, added = self._element_sums(wing, tau, xi, xidot)
        Om = ca.vertcat(0, xi[2], 0)
        if self.added_mass == "impulse":
            # Each element's impulse and the rotational angular impulse, differentiated at once.
            impulses, points, velocities, couple = added
            stacked = ca.vertcat(*impulses, couple)
            rates = ca.jtimes(stacked, ca.vertcat(tau, xi), ca.vertcat(1, xidot))
            for k, (imp, point, vel) in enumerate(zip(impulses, points, velocities)):
                f_k = -(rates[3 * k:3 * k + 3] + ca.cross(Om, imp))
                force += f_k
                moment += ca.cross(point, f_k)
                if self.munk_moment:
                    moment -= ca.cross(vel, imp)  # Munk: the impulse carried with the point
            moment -= rates[-3:] + ca.cross(Om, couple)
        elif self.added_mass == "acceleration":
            force += added[0]
            moment += added[1]
        out = 2.0 * ca.vertcat(force[0], force[2], moment[1])
        return ca.substitute([out], [tau, xi, xidot], [t, x, xdot])[0]

    def breakpoints(self, wing: WingMotion) -> tuple[float, ...]:
        """``()``: the loads are smooth between the kinks of the kinematics."""
        return ()

    # -- blade elements ----------------------------------------------------------------------
    def _element_sums(self, wing: WingMotion, t, x, xdot):
        rho = wing.density
        R = ca.SX(wing.rotation(t))
        ex, ey, ez = R[:, 0], R[:, 1], R[:, 2]
        omega = ca.vertcat(0, x[2], 0) + wing_angular_velocity(R, t)
        V = ca.vertcat(x[0], 0, x[1])
        Om = ca.vertcat(0, x[2], 0)
        rh = wing.hinge_vector
        v_hinge = V + ca.cross(Om, rh)
        omega_s = ca.dot(omega, ex)
        x0 = wing.pitch_axis
        delta = self.smoothing
        eps2 = self.speed_floor ** 2
        slope, offset = self.center_of_pressure

        r_nodes, dr_nodes, c_nodes = wing.planform.quadrature(self.n_span)
        force = ca.SX.zeros(3, 1)
        moment = ca.SX.zeros(3, 1)
        impulses, points, velocities = [], [], []
        couple = ca.SX.zeros(3, 1)
        acc_force, acc_moment = ca.SX.zeros(3, 1), ca.SX.zeros(3, 1)
        for r, dr, c in zip(r_nodes, dr_nodes, c_nodes):
            r, dr, c = float(r), float(dr), float(c)
            # Translation and rotational circulation: velocity of the pitch-axis point.
            arm = r * ex
            v = v_hinge + ca.cross(omega, arm)
            vc, vn = ca.dot(v, ez), ca.dot(v, ey)
            speed = ca.sqrt(vc ** 2 + vn ** 2 + eps2)
            alpha = ca.atan2(ca.sqrt(vn ** 2 + eps2), -vc)
            sign_vn = ca.tanh(vn / (delta * speed)) if delta > 0 else ca.sign(vn)
            cl, cd = self.coefficients.extended(alpha, delta)
            w_le = leading_edge_weight(alpha, delta)
            q_el = 0.5 * rho * c * dr
            lift = q_el * cl * speed * sign_vn * (-vn * ez + vc * ey)
            drag = -q_el * cd * speed * (vc * ez + vn * ey)
            f_el = lift + drag
            if self.rotational:
                c_rot = math.pi * (w_le * (0.75 - x0) - (1 - w_le) * (x0 - 0.25))
                f_el = f_el + c_rot * rho * speed * omega_s * c ** 2 * dr * ey
            # Centre of pressure, measured from the edge that leads in the local flow.
            xcp_le = slope * alpha / math.pi + offset
            xcp_te = 1.0 - (slope * (math.pi - alpha) / math.pi + offset)
            xcp = w_le * xcp_le + (1 - w_le) * xcp_te
            r_cp = rh + arm + (xcp - x0) * c * ez
            force += f_el
            moment += ca.cross(r_cp, f_el)
            # Added mass of the element (flat plate), acting at mid-chord.
            rel_mid = arm + (0.5 - x0) * c * ez
            v_mid = v_hinge + ca.cross(omega, rel_mid)
            m_a = 0.25 * math.pi * rho * c ** 2 * dr
            impulses.append(m_a * ca.dot(v_mid, ey) * ey)
            points.append(rh + rel_mid)
            velocities.append(v_mid)
            couple += (math.pi / 128.0) * rho * c ** 4 * dr * omega_s * ex
            if self.added_mass == "acceleration":
                args, direction = ca.vertcat(t, x), ca.vertcat(1, xdot)
                a_mid = ca.jtimes(v_mid, args, direction) + ca.cross(Om, v_mid)
                f_acc = -m_a * ca.dot(a_mid, ey) * ey
                acc_force += f_acc
                acc_moment += ca.cross(rh + rel_mid, f_acc)
        if self.added_mass == "acceleration":
            return force, moment, (acc_force, acc_moment)
        return force, moment, (impulses, points, velocities, couple)
