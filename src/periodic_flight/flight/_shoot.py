"""One wingbeat of the hover equations from given unknowns (the shot of the hover, §8)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.integrate import solve_ivp

from ..shooting import ShootingError
from ._eom import FlightModel
from ._hover import hover_problem
from ._trim_result import TrimError

__all__ = ["shoot"]


def shoot(model: FlightModel, free, params: Mapping, x0, p, *, phase=None,
          rtol: float = 1e-10) -> dict:
    r"""One wingbeat of the hover equations from ``x0`` with the free parameters ``p``.

    Parameters
    ----------
    model : FlightModel
        A symbolic model.
    free : sequence of str
        Names of the free kinematic parameters, in the order of ``p``.
    params : mapping
        Values (rad) of the other kinematic parameters (free ones are taken from ``p``).
    x0 : (4,) array_like
        (u, w, q, θ)(0) in the units of §5.
    p : (m,) array_like
        The free parameters (rad).
    phase : (n,) array_like, optional
        Phases at which to return the orbit and its derivative (units of §5).
    rtol : float
        Relative tolerance (DOP853; absolute 1e-3 rtol).

    Returns
    -------
    dict
        ``periodicity``, ``means``, ``residual`` as :func:`numeric_trim_residual`; with
        ``phase``, also ``x`` (n, 4) and ``xdot`` (n, 4) at those phases.
    """
    free = tuple(free)
    fixed = {k: v for k, v in params.items() if k not in free}
    hp = hover_problem(model, free=free, fixed=fixed)
    p = np.asarray(p, dtype=float)
    f = hp.f

    def rhs(t, y):
        xdot = np.asarray(f(t, y[:4], p), dtype=float).ravel()
        return np.concatenate([xdot, [y[0], y[1], y[3]]])

    x0 = np.asarray(x0, dtype=float)
    sol = solve_ivp(rhs, (0.0, 1.0), np.concatenate([x0, np.zeros(3)]), method="DOP853",
                    rtol=rtol, atol=1e-3 * rtol, dense_output=phase is not None)
    if not sol.success:
        raise TrimError(f"integration of the orbit with {model.aero!r} failed: {sol.message}",
                        reason=ShootingError.INTEGRATION_FAILED)
    end = sol.y[:, -1]
    per, means = end[:4] - x0, end[4:]
    out = {"periodicity": per, "means": means,
           "residual": float(max(np.abs(per).max(), np.abs(means).max()))}
    if phase is not None:
        phase = np.asarray(phase, dtype=float)
        xs = sol.sol(phase)[:4]
        n = phase.size
        xd = np.array(f.map(n)(phase[None, :], xs, np.tile(p[:, None], n)))
        out.update(x=xs.T, xdot=xd.T)
    return out
