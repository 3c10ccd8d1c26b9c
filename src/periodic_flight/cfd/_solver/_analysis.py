r"""Post-processing of flow results: recirculation length, shedding statistics, window means.

* Recirculation length: on the wake axis (θ = 0 of a circle grid, relative flow along +x) the
  radial relative velocity u_r = ∂_θψ_r / h changes sign at the end of the bubble; L is that
  radius minus the cylinder radius, linearly interpolated between nodes.
* Shedding: the Strouhal number St = f D / U from the mean period between upward zero
  crossings of the lift coefficient; mean drag and lift amplitude ½(max − min) over whole
  periods.
* Window means: trapezoidal ∫ y dt / (t₁ − t₀) over samples in [t₀, t₁].
"""

from __future__ import annotations

import numpy as np

from ._grid import EllipticGrid
from ._stepping import FlowState

__all__ = ["recirculation_length", "shedding_statistics", "window_mean"]


def window_mean(t: np.ndarray, y: np.ndarray, t0: float, t1: float) -> float:
    """Return the time average of samples ``y(t)`` over ``[t0, t1]`` (trapezoidal rule)."""
    sel = (t >= t0) & (t <= t1)
    if sel.sum() < 2:
        raise ValueError(f"fewer than two samples in [{t0}, {t1}]")
    ts, ys = t[sel], y[sel]
    return float(np.trapezoid(ys, ts) / (ts[-1] - ts[0]))


def recirculation_length(grid: EllipticGrid, state: FlowState) -> float:
    """Length of the recirculation bubble behind a circular cylinder, in diameters.

    Parameters
    ----------
    grid : EllipticGrid
        A circle grid; the relative flow goes along +x (wake on θ = 0).
    state : FlowState

    Returns
    -------
    float
        (r_s − R)/D with r_s where the radial relative velocity on θ = 0 turns positive;
        0 if there is no reversed flow.
    """
    psi_rel = state.psi - state.frame.stream_function(grid.z)
    h = np.sqrt(grid.S[:, 0])
    ur = (psi_rel[:, 1] - psi_rel[:, -1]) / (2.0 * grid.dtheta) / h
    r = np.abs(grid.z[:, 0])
    rev = np.nonzero(ur[1:] < 0.0)[0]
    if rev.size == 0:
        return 0.0
    after = np.nonzero(ur[1:] > 0.0)[0] + 1
    k = int(after[after > rev[0]][0])
    rz = r[k - 1] + (r[k] - r[k - 1]) * (-ur[k - 1]) / (ur[k] - ur[k - 1])
    return float((rz - grid.a) / grid.chord)


def shedding_statistics(t: np.ndarray, cd: np.ndarray, cl: np.ndarray, periods: int = 3) -> dict:
    """Strouhal number, mean drag and lift amplitude over the last whole periods.

    Parameters
    ----------
    t, cd, cl : ndarray, shape (n,)
        Times (in D/U) and force coefficients.
    periods : int
        Number of whole lift periods to average over, counted back from the end.

    Returns
    -------
    dict
        ``strouhal``, ``cd_mean``, ``cl_amplitude``, ``period_spread`` (max − min of the periods
        used, relative to their mean: a check that the shedding is periodic).
    """
    up = np.nonzero((cl[:-1] < 0.0) & (cl[1:] >= 0.0))[0]
    if up.size < periods + 1:
        raise ValueError("not enough lift periods: run longer")
    tz = t[up] - cl[up] * (t[up + 1] - t[up]) / (cl[up + 1] - cl[up])
    tz = tz[-(periods + 1) :]
    per = np.diff(tz)
    sel = (t >= tz[0]) & (t <= tz[-1])
    return {
        "strouhal": float(1.0 / per.mean()),
        "cd_mean": window_mean(t, cd, tz[0], tz[-1]),
        "cl_amplitude": float(0.5 * (cl[sel].max() - cl[sel].min())),
        "period_spread": float(np.ptp(per) / per.mean()),
    }
