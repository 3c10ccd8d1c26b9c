r"""Loads of the vortex lattice: the unsteady Bernoulli equation on each panel.

With Γ the jump of the velocity potential across the plate (Φ₋ − Φ₊ = Γ, n pointing to +),
Bernoulli's equation in the inertial frame, ∂Φ/∂t seen from the moving panel
(∂/∂t|_x = d/dt|_panel − ẋ·∇), gives the pressure jump p₋ − p₊ (Katz & Plotkin 2001,
eq. 13.37 for a flat plate)

.. math::

    \Delta p_{ij} = -\rho\Bigl[\frac{d\Gamma_{ij}}{dt}
        + (\mathbf u - \dot{\mathbf x})\cdot\hat\tau_c\,\frac{\Gamma_{ij} - \Gamma_{i-1,j}}
          {\Delta c_{ij}}
        + (\mathbf u - \dot{\mathbf x})\cdot\hat\tau_s\,\frac{\Gamma_{i,j+1} - \Gamma_{i,j-1}}
          {x_{j+1} - x_{j-1}}\Bigr],
    \qquad \mathbf F_{ij} = \Delta p_{ij}\,A_{ij}\,\mathbf n,

u the velocity induced at the collocation point by all vortices (the plate's own flat lattice
induces no velocity in its plane, so this is the mean of the two sides), ẋ the panel's velocity,
τ̂_c = z_w and τ̂_s = x_w the chordwise and spanwise unit vectors, Δc the panel chord,
Γ_{−1,j} the newest leading-edge wake ring (0 without leading-edge separation) and Γ = 0 beyond
the root and tip. The force is normal to the plate: the leading-edge suction of attached flow
is not added (the flow is taken to separate at the sharp leading edge, Polhamus's limit of a
fully separated edge). The force acts at the panel's quarter-chord point (the ring's leading
side); moments are about the reference origin.
"""

from __future__ import annotations

import numpy as np

from ._frames import Frames
from ._lattice import Lattice

__all__ = ["panel_loads", "rate_of_change", "wing_totals"]


def panel_loads(lattice: Lattice, density: float, frames: Frames, gamma, rate, relative,
                le_gamma0) -> np.ndarray:
    """Normal force (W, M, N) of each panel along the wing normal (N); module docstring.

    Parameters
    ----------
    lattice : Lattice
    density : float
        ρ (kg/m³).
    frames : Frames
        The wings' placement.
    gamma, rate : (W, M, N) ndarray
        Ring circulations and their time derivative.
    relative : (W, M, N, 3) ndarray
        u − ẋ at the collocation points (m/s).
    le_gamma0 : (W, N) ndarray
        Newest leading-edge wake ring (zeros without one).
    """
    w, m, n = gamma.shape
    tau_c, tau_s = frames.axis(2), frames.axis(0)
    v_c = np.einsum("wmnk,wk->wmn", relative, tau_c)
    v_s = np.einsum("wmnk,wk->wmn", relative, tau_s)
    p = lattice.panels
    d_c = 0.5 * (np.linalg.norm(p[1:, :-1] - p[:-1, :-1], axis=2)
                 + np.linalg.norm(p[1:, 1:] - p[:-1, 1:], axis=2))
    area = lattice.areas
    upstream = np.concatenate([le_gamma0[:, None], gamma[:, :-1]], axis=1)
    d_chord = np.divide(area, d_c, out=np.zeros_like(area), where=d_c > 0)
    x = lattice.collocation[0, :, 0]
    xs = np.concatenate([[p[0, 0, 0]], x, [p[0, -1, 0]]])
    padded = np.concatenate([np.zeros((w, m, 1)), gamma, np.zeros((w, m, 1))], axis=2)
    dgds = (padded[:, :, 2:] - padded[:, :, :-2]) / (xs[2:] - xs[:-2])
    return -density * (_ring_share(area) * rate + v_c * d_chord * (gamma - upstream)
                       + v_s * area * dgds)


def _ring_share(area: np.ndarray) -> np.ndarray:
    """Area (M, N) of the plate inside each ring: ¾ of its own panel and ¼ of the next's.

    The rings sit a quarter panel aft of the panels and the last one ends on the trailing
    edge (:mod:`._lattice`), so it covers ¾ of its own panel.
    """
    share = 0.75 * area
    share[:-1] += 0.25 * area[1:]
    return share


def wing_totals(lattice: Lattice, frames: Frames, panel_force):
    """Force and moment (W, 3) of each wing in reference axes about the reference origin."""
    points = frames.points(lattice.load_points)          # (W, M, N, 3)
    normal = frames.axis(1)
    f = panel_force[..., None] * normal[:, None, None, :]
    force = f.sum(axis=(1, 2))
    moment = np.cross(points - frames.reference_origin, f).sum(axis=(1, 2))
    q = frames.reference_rotation
    return force @ q, moment @ q


def rate_of_change(gamma, t, previous, older):
    """dΓ/dt at t: second-order backward differences over unequal steps (first order at start).

    ``previous`` and ``older`` are ``(t, Γ)`` of the two steps before (or None).
    """
    if previous is None:
        return np.zeros_like(gamma)
    t1, g1 = previous
    h2 = t - t1
    if older is None:
        return (gamma - g1) / h2
    t0, g0 = older
    h1 = t1 - t0
    return ((2 * h2 + h1) / (h2 * (h1 + h2)) * gamma - (h1 + h2) / (h1 * h2) * g1
            + h2 / (h1 * (h1 + h2)) * g0)
