r"""Natural-parameter continuation of a periodic orbit in one fixed parameter.

Each requested value is reached from the previous orbit with a secant predictor
:math:`z^{\text{pred}} = z_i + (z_i - z_{i-1})\,\Delta\lambda_{i+1}/\Delta\lambda_i` and the
Newton corrector of the problem (its CasADi functions are not rebuilt); a failed or
discontinuous step is halved. The branch is a graph over the parameter only up to a fold
(turning point), where a real multiplier reaches +1 and the shooting Jacobian
:math:`\partial G/\partial z` becomes singular, changing the sign of its determinant. The
continuation stops there with a message, rather than jumping silently to another branch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._errors import ShootingError

__all__ = ["OrbitBranch", "continue_periodic_orbit"]

#: A converged step may correct the prediction by at most this times the predicted change.
_JUMP = 1.0


@dataclass(frozen=True, repr=False, eq=False)
class OrbitBranch:
    """A branch of periodic orbits traced in one parameter.

    Attributes
    ----------
    param : str
        The continuation parameter (a fixed parameter of the problem).
    values : ndarray, shape (m,)
        The requested values.
    orbits : tuple of PeriodicOrbit
        One orbit per value reached, in order (fewer than ``values`` when it stopped).
    complete : bool
        True when every value was reached.
    message : str
        Why it stopped (empty when complete).
    reason : str
        The same as a :attr:`ShootingError.reason <periodic_flight.shooting.ShootingError>`
        (``"fold"``, ``"corrector_failed"``, or the first solve's reason; empty when
        complete).
    """

    param: str
    values: np.ndarray
    orbits: tuple
    complete: bool
    message: str
    reason: str = ""

    @property
    def reached(self) -> np.ndarray:
        """The parameter values of ``orbits``."""
        return self.values[: len(self.orbits)]

    def __len__(self):
        return len(self.orbits)

    def __repr__(self):
        state = "complete" if self.complete else f"stopped: {self.message}"
        return (f"OrbitBranch(param={self.param!r}, {len(self.orbits)}/{len(self.values)} "
                f"values, {state})")

    def plot(self, *, state=0, fig=None):
        """Amplitude of one state and the largest multiplier modulus along the branch.

        Parameters
        ----------
        state : int or str
            State index or name.
        fig : matplotlib.figure.Figure, optional

        Returns
        -------
        control.ControlPlot
        """
        from ._plot import branch_plot

        return branch_plot(self, state=state, fig=fig)


def _z(problem, orbit):
    """The unknowns of ``problem`` on ``orbit`` (nodes and free parameters)."""
    K = problem.nodes
    times = problem.spec.t0 + problem.period / K * np.arange(K)
    nodes = orbit.x0[None, :] if K == 1 else orbit.orbit(times).T
    return np.concatenate([np.ravel(nodes), list(orbit.params.values())])


def _distance_to_one(orbit):
    return float(np.min(np.abs(orbit.multipliers - 1.0)))


def _det_sign(orbit):
    sign, _ = np.linalg.slogdet(orbit._shooting_jacobian)
    return sign


def continue_periodic_orbit(problem, param, values, *, guess=None, throw=True,
                            max_halvings=6):
    r"""Trace a branch of periodic orbits over values of one fixed parameter.

    Parameters
    ----------
    problem : PeriodicOrbitProblem
        The problem; ``param`` must be one of its ``fixed`` parameters.
    param : str
        The continuation parameter.
    values : array_like, shape (m,)
        Parameter values in the order to visit them (a monotone sequence).
    guess : PeriodicOrbit, optional
        A solved orbit to start from (default: the problem's initial guess).
    throw : bool, default True
        Raise :class:`ShootingError` (with the partial branch in ``.branch``) when the
        branch cannot be followed to the last value; with False return the partial branch
        with ``complete=False`` and the ``message``.
    max_halvings : int, default 6
        Step halvings allowed between two requested values.

    Returns
    -------
    OrbitBranch

    Raises
    ------
    ShootingError
        At a fold (turning point; ``reason`` ``"fold"``) or when the corrector fails
        (``"corrector_failed"``; at the first value: that solve's reason); the message gives
        the interval in which it happened.
    ValueError
        ``param`` is not a fixed parameter, or ``values`` is empty or not finite.

    Notes
    -----
    Natural-parameter continuation with a secant predictor. A fold is detected by a sign
    change of :math:`\det\partial G/\partial z` between two converged points, or by a
    corrector that fails, or jumps (its correction exceeds the predicted change), on
    steps halved ``max_halvings`` times while a multiplier approaches +1.

    Examples
    --------
    >>> import casadi as ca
    >>> import numpy as np
    >>> from periodic_flight.shooting import PeriodicOrbitProblem, continue_periodic_orbit
    >>> prob = PeriodicOrbitProblem(
    ...     lambda t, x, p: [x[1], -0.2 * x[1] - x[0] - x[0]**3 + p["F"] * ca.cos(1.2 * t)],
    ...     [0.1, 0.0], 2 * np.pi / 1.2, fixed={"F": 0.3})
    >>> branch = continue_periodic_orbit(prob, "F", np.linspace(0.3, 0.6, 4),
    ...                                  guess=prob.solve(fixed={"F": 0.3}))
    >>> branch.complete, len(branch)
    (True, 4)
    >>> [round(0.5 * float(np.ptp(o.states[0])), 3) for o in branch.orbits]
    [0.945, 1.019, 1.079, 1.13]
    """
    if param not in problem.spec.fixed:
        where = ("a free parameter (fixed by a condition)" if param in problem.spec.free
                 else "not a parameter of the problem")
        raise ValueError(f"param: {param!r} is {where}; continuation runs over the fixed "
                         f"parameters {problem.spec.fixed}")
    values = np.asarray(values, dtype=float).reshape(-1)
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise ValueError(f"values: expected finite parameter values, got {values}")
    steps = np.diff(values)
    if steps.size and not (np.all(steps > 0) or np.all(steps < 0)):
        raise ValueError("values: expected a strictly monotone sequence of parameter values")
    orbits = []

    def stop(message, reason, residuals=()):
        branch = OrbitBranch(param, values, tuple(orbits), False, message, reason)
        if throw:
            raise ShootingError(message, residuals,
                                "trace the branch around the fold from the other side, or "
                                "stop the continuation before it", branch=branch,
                                reason=reason)
        return branch

    try:
        first = problem.solve(guess=guess, fixed={param: values[0]})
    except ShootingError as err:
        return stop(f"no orbit at the first value {param}={values[0]:.6g}: {err.message}",
                    err.reason, err.residuals)
    orbits.append(first)
    lam, z = values[0], _z(problem, first)
    prev = None  # (lambda, z) of the point before, for the secant predictor
    last, sign = first, _det_sign(first)
    distance = [_distance_to_one(first)]  # of the multiplier closest to +1, per orbit
    for target in values[1:]:
        step = target - lam
        halvings = 0
        while True:
            trial = lam + step
            if prev is not None:
                rate = (z - prev[1]) / (lam - prev[0])
            else:
                rate = np.zeros_like(z)
            z_pred = z + rate * step
            expected = np.max(np.abs(rate * step))
            c = problem._fixed_vector(last.fixed, {param: trial})
            failure = None
            try:
                orbit = problem._solve_z(z_pred, c, fallback=False)
                z_new = _z(problem, orbit)
                moved = np.max(np.abs(z_new - z_pred))
                if prev is not None and moved > _JUMP * expected + 1e-6 * (1 + np.max(np.abs(z))):
                    failure = (f"the corrector jumped (moved {moved:.3g}, predicted change "
                               f"{expected:.3g})")
                elif _det_sign(orbit) != sign:
                    return stop(
                        f"continuation in {param} stopped at a fold: between {param}={lam:.6g}"
                        f" and {trial:.6g} the determinant of the shooting Jacobian changes "
                        "sign (a Floquet multiplier crosses +1), so the branch turns back; "
                        "the orbit found beyond lies on another branch", ShootingError.FOLD)
            except ShootingError as err:
                if err.timed_out:  # out of time: a shorter step would not help
                    return stop(f"continuation in {param} stopped at {param}={lam:.6g}: "
                                f"{err.message}", err.reason, err.residuals)
                failure, orbit = err.message, None
            if failure is None:
                prev, lam, z, last = (lam, z), trial, z_new, orbit
                distance.append(_distance_to_one(orbit))
                if np.isclose(trial, target, rtol=0, atol=1e-12 * (1 + abs(target))):
                    orbits.append(orbit)
                    break
                step = target - lam
                continue
            halvings += 1
            if halvings > max_halvings:
                closest = last.multipliers[np.argmin(np.abs(last.multipliers - 1.0))]
                near = abs(closest - 1.0)
                s = np.linalg.svd(last._shooting_jacobian, compute_uv=False)
                approaching = len(distance) > 2 and distance[-1] < distance[-2] < distance[-3]
                if near < 0.05 or s[-1] < 1e-3 * s[0] or (approaching and near < 0.5):
                    return stop(
                        f"continuation in {param} stopped at a fold near {param}={lam:.6g}: "
                        f"no nearby orbit beyond it (the multiplier closest to +1 is "
                        f"{closest.real:.4g}{closest.imag:+.2g}j; last failure: {failure})",
                        ShootingError.FOLD)
                return stop(f"continuation in {param} stopped at {param}={lam:.6g}: the "
                            f"corrector failed on steps down to {abs(step):.3g} ({failure})",
                            ShootingError.CORRECTOR_FAILED)
            step *= 0.5
    return OrbitBranch(param, values, tuple(orbits), True, "")
