"""Non-dimensionalisation of flight-model §5 (the paper's choice of units).

Reference length c (mean chord), velocity U = 2 Φ n r₂, time T = 1/n; forces by ½ρU²(2S),
moments by ½ρU²(2S)c, masses by ½ρU(2S)T, moments of inertia by ½ρU²(2S)cT², g by U/T.
Note c/U ≠ T: a velocity q × r mixes the two, so the package computes wing inertia and
aerodynamics in SI and scales the results (:meth:`ReferenceScales.state_to_si`).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ._insect import Insect

__all__ = ["ReferenceScales", "reference_scales"]


@dataclass(frozen=True)
class ReferenceScales:
    """Reference quantities of §5 and the derived non-dimensional numbers (SI).

    Attributes
    ----------
    length : float
        c, mean chord (m).
    velocity : float
        U = 2 Φ n r₂ (m/s), Φ in rad.
    time : float
        T = 1/n (s).
    force, moment, mass, inertia : float
        ½ρU²(2S) (N), ½ρU²(2S)c (N m), ½ρU(2S)T (kg), ½ρU²(2S)cT² (kg m²).
    mass_nd, gravity_nd, weight_nd : float
        m* = m / mass, g* = g T / U, weight* = m* g* (the cycle-mean vertical force coefficient
        the wings must produce in hover).
    nu_from_re : float
        ν = c U / Re (m²/s) implied by the data's Reynolds number.
    reynolds : float
        c U / ν with the data's ν.
    """

    length: float
    velocity: float
    time: float
    force: float
    moment: float
    mass: float
    inertia: float
    mass_nd: float
    gravity_nd: float
    weight_nd: float
    nu_from_re: float
    reynolds: float

    @property
    def state(self) -> np.ndarray:
        """(4,) scale of the longitudinal state: x_SI = state * x_nd for (u, w, q, θ)."""
        return np.array([self.velocity, self.velocity, 1.0 / self.time, 1.0])

    def state_to_si(self, x):
        """(u*, w*, q*, θ) → (u, w, q, θ) in m/s, m/s, rad/s, rad (works on CasADi too)."""
        return x * self.state if isinstance(x, np.ndarray) else _scale(x, self.state)

    def state_from_si(self, x):
        """(u, w, q, θ) SI → (u/U, w/U, q T, θ)."""
        return x / self.state if isinstance(x, np.ndarray) else _scale(x, 1.0 / self.state)


def _scale(x, factors):
    return ca.diag(ca.DM(factors)) @ x


def reference_scales(insect: Insect) -> ReferenceScales:
    """Reference scales of flight-model §5 for an insect.

    Parameters
    ----------
    insect : Insect
        Validated insect data (:func:`load_insect`).

    Returns
    -------
    ReferenceScales

    Notes
    -----
    ``U = 2 Φ n r₂``, ``T = 1/n``, ``F_ref = ½ ρ U² (2S)``, ``M_ref = F_ref c``,
    ``m_ref = ½ ρ U (2S) T``, ``I_ref = ½ ρ U² (2S) c T²``, ``g* = g T / U``; m is the total mass
    (body and two wings) and S the area of one wing.

    Examples
    --------
    >>> from periodic_flight.flight import load_insect, reference_scales
    >>> s = reference_scales(load_insect("dronefly"))
    >>> round(s.weight_nd, 3)
    1.467
    """
    w, k, a = insect.wing, insect.kinematics, insect.air
    U = insect.reference_velocity
    T = 1.0 / k.frequency
    q = 0.5 * a.density * U * (2.0 * w.area)
    mass = q * T
    return ReferenceScales(
        length=w.mean_chord, velocity=U, time=T, force=q * U, moment=q * U * w.mean_chord,
        mass=mass, inertia=q * U * w.mean_chord * T ** 2,
        mass_nd=insect.total_mass / mass, gravity_nd=a.gravity * T / U,
        weight_nd=insect.total_mass / mass * a.gravity * T / U,
        nu_from_re=w.mean_chord * U / k.reynolds_number,
        reynolds=w.mean_chord * U / a.kinematic_viscosity)
