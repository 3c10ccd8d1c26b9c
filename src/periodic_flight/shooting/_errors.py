"""The error raised when a periodic orbit cannot be found (or trusted), and why."""

from __future__ import annotations

import numpy as np

__all__ = ["ShootingError"]


class ShootingError(RuntimeError):
    """A periodic-orbit solve failed: no convergence, a singular Jacobian or an integrator failure.

    Parameters
    ----------
    message : str
        What went wrong.
    residuals : sequence of float, optional
        History of the residual norm ‖G(z)‖∞ of the shooting equations, one per iteration
        (Newton first, then ipopt's final value when it was tried).
    hint : str, optional
        What to change (a better guess, bounds, more segments, the other integrator...).
    branch : object, optional
        For continuation failures: the part of the branch traced before the failure
        (an :class:`~periodic_flight.shooting.OrbitBranch`).
    reason : str, default ``"failed"``
        How the solve failed, one of :attr:`REASONS` (below); code should branch on it, never
        on the message, whose wording may change.

    Attributes
    ----------
    residuals : ndarray, shape (n_iter,)
        The residual history.
    hint : str
        The suggested fix.
    branch : OrbitBranch or None
        The partial branch of a failed continuation.
    reason : str
        The machine-readable cause, one of the class constants:

        ``MAX_ITER = "max_iter"``
            Newton used its ``max_iter`` iterations without meeting ``tol``.
        ``STALLED = "stalled"``
            Newton's stall test: that many iterations in a row did not halve the best
            residual (no root nearby: a fold, or a bad guess).
        ``LINE_SEARCH = "line_search"``
            No step along the Newton direction reduced the residual.
        ``SINGULAR = "singular"``
            The Jacobian of the shooting equations is singular: during Newton, or at a
            solution that is then not isolated (a family of orbits, or conditions that do not
            fix the free parameters).
        ``INTEGRATION_FAILED = "integration_failed"``
            The integrator failed or returned non-finite values (the trajectory blows up)
            at the guess, at a Newton step or at ipopt's answer.
        ``STEP_ERROR = "step_error"``
            ``integrator="rk"``: the step error estimate stays above ``tol`` after the steps
            were refined.
        ``IPOPT = "ipopt"``
            ipopt (bounded problems, or the fallback after Newton) stopped without a root.
        ``TIME_LIMIT = "time_limit"``
            The solve's wall-clock limit ``max_time`` was reached.
        ``EVAL_TIME_LIMIT = "eval_time_limit"``
            One integration over the period took longer than ``max_eval_time``.
        ``FOLD = "fold"``
            A continuation stopped at a fold of the branch.
        ``CORRECTOR_FAILED = "corrector_failed"``
            A continuation's corrector failed on every halved step, with no sign of a fold.
        ``FAILED = "failed"``
            Not classified further (the default, for errors raised outside the solver).

        When Newton fails and the ipopt fallback fails too, ``reason`` is ``"singular"`` if
        either saw a singular Jacobian, else ipopt's.

    Examples
    --------
    >>> import casadi as ca
    >>> import numpy as np
    >>> from periodic_flight.shooting import ShootingError, find_periodic_orbit
    >>> try:  # x'' + x = cos 2t: every solution is 2π-periodic, no orbit is isolated
    ...     find_periodic_orbit(lambda t, x, p: [x[1], -x[0] + ca.cos(2 * t)], [0.3, 0.0],
    ...                         2 * np.pi)
    ... except ShootingError as err:
    ...     print(err.reason, "|", err.message.split(",")[0])
    singular | the shooting equations are satisfied but their Jacobian is singular
    >>> try:  # x' = x² + 1 + cos t grows without bound: no integration over the period
    ...     find_periodic_orbit(lambda t, x, p: [x[0] ** 2 + 1 + ca.cos(t)], [1.0], 2 * np.pi)
    ... except ShootingError as err:
    ...     if err.reason == ShootingError.INTEGRATION_FAILED:
    ...         print("blows up:", err.reason)
    blows up: integration_failed
    """

    MAX_ITER = "max_iter"
    STALLED = "stalled"
    LINE_SEARCH = "line_search"
    SINGULAR = "singular"
    INTEGRATION_FAILED = "integration_failed"
    STEP_ERROR = "step_error"
    IPOPT = "ipopt"
    TIME_LIMIT = "time_limit"
    EVAL_TIME_LIMIT = "eval_time_limit"
    FOLD = "fold"
    CORRECTOR_FAILED = "corrector_failed"
    FAILED = "failed"

    #: Every value ``reason`` can take.
    #: The reasons of a wall-clock limit (:attr:`timed_out`).
    TIME_REASONS = (TIME_LIMIT, EVAL_TIME_LIMIT)
    REASONS = (MAX_ITER, STALLED, LINE_SEARCH, SINGULAR, INTEGRATION_FAILED, STEP_ERROR, IPOPT,
               TIME_LIMIT, EVAL_TIME_LIMIT, FOLD, CORRECTOR_FAILED, FAILED)

    def __init__(self, message: str, residuals=(), hint: str = "", branch=None, *,
                 reason: str = FAILED):
        if reason not in self.REASONS:
            raise ValueError(f"reason: expected one of {self.REASONS}, got {reason!r}")
        self.reason = reason
        self.residuals = np.asarray(residuals, dtype=float).reshape(-1)
        self.hint = hint
        self.branch = branch
        self.message = message
        text = message
        if self.residuals.size:
            shown = ", ".join(f"{r:.3g}" for r in self.residuals[-8:])
            more = "..., " if self.residuals.size > 8 else ""
            text += f"\nresidual history (‖G‖∞ per iteration): [{more}{shown}]"
        if hint:
            text += f"\nhint: {hint}"
        super().__init__(text)

    @property
    def residual(self) -> float:
        """The last residual norm (nan when none was computed)."""
        return float(self.residuals[-1]) if self.residuals.size else float("nan")

    @property
    def timed_out(self) -> bool:
        """Whether a wall-clock limit ended the solve (``max_time`` or ``max_eval_time``)."""
        return self.reason in self.TIME_REASONS
