r"""The two root finders of the shooting equations G(z) = 0.

Newton (fast path)
    :math:`J(z_i)\,\Delta z = -G(z_i)`, :math:`z_{i+1} = z_i + \alpha\Delta z` with
    backtracking on the merit :math:`\tfrac12\|G\|_2^2` (Armijo); with ``"cvodes"`` the
    trial points are tested on G alone and J (the variational equations) is integrated only
    at the accepted point. Written here rather than through
    :func:`casadi.rootfinder` so that the residual history, the singular-Jacobian test and
    the integrator failures reach :class:`ShootingError`.
ipopt (robust path)
    :math:`\min 0` subject to :math:`G(z) = 0` and the parameter bounds, with a limited-memory
    Hessian (no second-order sensitivities of the integrator), used when ``bounds`` are given
    or Newton fails.
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ._errors import ShootingError

__all__ = ["Deadline", "RootResult", "ipopt", "newton", "singular", "wall_clock"]

#: Relative size of the smallest singular value below which J counts as singular: the
#: integration error (about tol/100) divided by it would exceed the tolerance a million-fold.
_SINGULAR = 1e-8


@dataclass
class RootResult:
    """Outcome of a root finder (internal): the iterate, G and J there, and the history.

    ``reason`` says why it failed in words; ``code`` the same as one of
    :attr:`ShootingError.REASONS <periodic_flight.shooting.ShootingError.REASONS>`.
    """

    z: np.ndarray
    G: np.ndarray | None
    J: np.ndarray | None
    history: list = field(default_factory=list)
    converged: bool = False
    reason: str = ""
    iterations: int = 0
    code: str = ""


def evaluate(fun: ca.Function, z, c):
    """Call a CasADi function; None when the integrator failed or returned non-finite values."""
    try:
        out = fun(z, c)
    except RuntimeError:
        return None
    out = [np.array(o, dtype=float) for o in (out if isinstance(out, tuple) else (out,))]
    if not all(np.all(np.isfinite(o)) for o in out):
        return None
    return out


class Deadline(Exception):
    """Raised by the alarm of :func:`wall_clock` (inside CasADi: the call fails)."""


@contextlib.contextmanager
def wall_clock(deadline):
    """Interrupt a long CasADi call at ``deadline`` (:func:`time.monotonic` time).

    One evaluation (an integration over a period with its sensitivities) can take minutes
    when the dynamics are far faster than the period. In the main thread, where signals can
    be delivered, a timer raises :class:`Deadline` at the deadline and every 0.5 s after it:
    inside CasADi the call fails, in Python code the exception propagates. Elsewhere (another
    thread, no ``setitimer``) nothing is interrupted.
    """
    usable = (deadline is not None and hasattr(signal, "setitimer")
              and threading.current_thread() is threading.main_thread())
    if not usable:
        yield
        return

    def ring(signum, frame):
        raise Deadline

    previous = signal.signal(signal.SIGALRM, ring)
    try:
        signal.setitimer(signal.ITIMER_REAL, max(deadline - time.monotonic(), 1e-3), 0.5)
        yield
    finally:
        # the alarm may ring between the end of the body and the cancelling of the timer:
        # retry until the timer is off and the previous handler is back (a late ring after a
        # finished body changes nothing)
        while True:
            try:
                signal.setitimer(signal.ITIMER_REAL, 0.0)
                signal.signal(signal.SIGALRM, previous)
                break
            except Deadline:
                continue


class _Slow(Exception):
    """One evaluation exceeded ``eval_time`` (ends :func:`newton`; carries the iterate so far)."""


def singular(J: np.ndarray, threshold: float = _SINGULAR) -> bool:
    """σ_min(J) below 1e-8 (``threshold``) max(1, σ_max(J)): the solution is not isolated."""
    s = np.linalg.svd(J, compute_uv=False)
    return bool(s[-1] < threshold * max(1.0, s[0]))


#: Default trust radius of a Newton step, relative to max(1, ‖z‖∞) (see :func:`newton`).
MAX_STEP = 1.0

#: Default number of iterations without halving the best residual after which Newton stops.
STALL = 6


#: ``reason`` of a root finder stopped by a wall-clock limit starts with this (its ``code``
#: is ``ShootingError.TIME_LIMIT`` or ``ShootingError.EVAL_TIME_LIMIT``).
TIME_LIMIT = "time limit"


def newton(newton_fun, residual_fun, z0, c, tol, *, max_iter=40, max_step=MAX_STEP,
           stall=STALL, jacobian_fun=None, reuse_below=0.0, deadline: float | None = None,
           progress: Callable[[str], None] | None = None,
           eval_time: float | None = None) -> RootResult:
    """Damped Newton iteration with a bounded step; never raises, reports in ``reason``.

    Parameters
    ----------
    newton_fun, residual_fun : casadi.Function
        ``(z, c) -> (G, J)`` and ``(z, c) -> (G, ...)``.
    jacobian_fun : casadi.Function, optional
        ``(z, c) -> J`` alone. Given, every trial point is tested on G alone and J is
        computed only at the accepted one (a rejected full step then costs no Jacobian);
        without it the full step is evaluated by ``newton_fun`` (G and J together, best
        when J is cheap, as for ``"rk"``).
    reuse_below : float, default 0
        With ``jacobian_fun``: keep the last J (a chord step) when the accepted step is
        below ``reuse_below * max(1, ‖z‖∞)`` and ‖G‖∞ fell at least tenfold (or meets
        ``tol``), or whatever ‖G‖∞ did when the step is below ``reuse_below²`` (J changes
        less than its own error). J then errs by about ‖J'‖·‖Δz‖, so the next step still
        contracts the error by that relative amount (1e-4 for ``reuse_below = 1e-4``); the
        tenfold test recomputes J whenever that is not so. The last corrections, at the
        level of the integration noise of G, need no new J.
    max_step : float, default 1.0
        Trust radius: a Newton step Δz is scaled down so that ‖Δz‖∞ ≤ max_step·max(1, ‖z‖∞)
        before the line search (``inf`` for none). Near a fold, where J is nearly singular and
        no root is close, the full step is huge; the bound keeps the iterate where the model
        is meaningful and lets the stall test below end the iteration.
    stall : int, default 6
        Stop (``code`` ``"stalled"``) when ``stall`` consecutive iterations have not
        halved the best residual so far; ``0`` disables. A converging Newton iteration halves
        it every step or two, so this only ends iterations that cannot converge.
    deadline : float, optional
        :func:`time.monotonic` time after which the iteration stops (``code``
        ``"time_limit"``); tested before every evaluation, which itself is not interrupted.
    progress : callable, optional
        Called with one line per iteration (iteration, ‖G‖∞, seconds so far).
    eval_time : float, optional
        Wall-clock limit (s) of one evaluation of G or J; a longer one is interrupted
        (:func:`wall_clock`) and the iteration stops (``code`` ``"eval_time_limit"``).
    """
    try:
        return _newton(newton_fun, residual_fun, z0, c, tol, max_iter=max_iter,
                       max_step=max_step, stall=stall, jacobian_fun=jacobian_fun,
                       reuse_below=reuse_below, deadline=deadline, progress=progress,
                       eval_time=eval_time)
    except _Slow as slow:
        reason = f"{TIME_LIMIT} of one integration ({eval_time:g} s) reached"
        partial = slow.args[0] if slow.args else None
        if partial is None:  # at the initial guess
            return RootResult(np.asarray(z0, dtype=float).copy(), None, None, [], False,
                              reason, code=ShootingError.EVAL_TIME_LIMIT)
        partial.converged, partial.reason = False, reason
        partial.code = ShootingError.EVAL_TIME_LIMIT
        return partial


def _newton(newton_fun, residual_fun, z0, c, tol, *, max_iter, max_step, stall,
            jacobian_fun, reuse_below, deadline, progress, eval_time) -> RootResult:
    start = time.monotonic()
    last = [None]  # the result so far, handed out by a slow evaluation

    def ev(fun, zz):
        if eval_time is None:
            return evaluate(fun, zz, c)
        end = time.monotonic() + eval_time
        try:
            with wall_clock(end):
                out = evaluate(fun, zz, c)
        except Deadline:
            out = None
        if time.monotonic() > end:
            raise _Slow(last[0])
        return out

    def late() -> bool:
        return deadline is not None and time.monotonic() > deadline

    def stopped(res, it):
        res.reason = (f"{TIME_LIMIT} reached after {it} Newton iteration(s) "
                      f"({time.monotonic() - start:.3g} s)")
        res.code = ShootingError.TIME_LIMIT
        return res

    def failed(res, code, reason):
        res.code, res.reason = code, reason
        return res

    z = np.asarray(z0, dtype=float).copy()
    out = ev(newton_fun, z)
    if out is None:
        return RootResult(z, None, None, [], False, "integrator failed at the initial guess",
                          code=ShootingError.INTEGRATION_FAILED)
    G, J = out[0].ravel(), out[1]
    res = last[0] = RootResult(z, G, J)
    for it in range(max_iter + 1):
        r = float(np.max(np.abs(G)))
        res.history.append(r)
        res.z, res.G, res.J, res.iterations = z, G, J, it
        if progress is not None:
            progress(f"Newton {it}: ‖G‖∞ = {r:.3g} ({time.monotonic() - start:.2f} s)")
        if r <= tol:
            res.converged = True
            return res
        if late():
            return stopped(res, it)
        if it == max_iter:
            return failed(res, ShootingError.MAX_ITER,
                          f"no convergence in {max_iter} Newton iterations")
        try:
            dz = np.linalg.solve(J, -G)
        except np.linalg.LinAlgError:
            dz = np.full_like(G, np.nan)
        if not np.all(np.isfinite(dz)):
            return failed(res, ShootingError.SINGULAR,
                          "the Jacobian of the shooting equations is singular")
        if stall and it >= stall and min(res.history[-stall:]) > 0.5 * min(res.history[:-stall]):
            return failed(res, ShootingError.STALLED,
                          f"stalled: {stall} Newton iterations did not halve the residual "
                          f"{r:.3g} (no root nearby: a fold, or a bad guess)")
        radius = max_step * max(1.0, float(np.max(np.abs(z))))
        size = float(np.max(np.abs(dz)))
        if size > radius:
            dz = dz * (radius / size)
        merit = 0.5 * float(G @ G)
        alpha, accepted = 1.0, None
        full = newton_fun if jacobian_fun is None else residual_fun
        while alpha >= 1e-6:
            if late():
                return stopped(res, it)
            zt = z + alpha * dz
            trial = ev(full if alpha == 1.0 else residual_fun, zt)
            if trial is not None:
                Gt = trial[0].ravel()
                if 0.5 * float(Gt @ Gt) <= (1 - 1e-4 * alpha) * merit or \
                        np.max(np.abs(Gt)) <= tol:
                    accepted = (zt, trial)
                    break
            alpha *= 0.5
        if accepted is None and singular(J):
            return failed(res, ShootingError.SINGULAR,
                          "the Jacobian of the shooting equations is singular")
        if accepted is None:
            return failed(res, ShootingError.LINE_SEARCH,
                          "the line search failed (no step along the Newton direction "
                          "reduces the residual; the integrator may fail along it)")
        z_prev, (z, trial) = z, accepted
        G = trial[0].ravel()
        if jacobian_fun is None:
            if alpha != 1.0:
                trial = ev(newton_fun, z)
            G, J = (G, None) if trial is None else (trial[0].ravel(), trial[1])
        else:
            step = float(np.max(np.abs(z - z_prev))) / max(1.0, float(np.max(np.abs(z))))
            r_new = float(np.max(np.abs(G)))
            keep = step <= reuse_below ** 2 or (
                step <= reuse_below and (r_new <= tol or r_new <= 0.1 * r))
            if not keep:
                J = ev(jacobian_fun, z)
                J = None if J is None else J[0]
        if J is None:
            return failed(res, ShootingError.INTEGRATION_FAILED,
                          "integrator failed at an accepted Newton step")
    return res  # pragma: no cover - the loop always returns


def ipopt(solver: ca.Function, newton_fun, z0, c, lbx, ubx, ng, tol) -> RootResult:
    """Solve the feasibility problem with ipopt; G and J are re-evaluated at its answer."""
    try:
        sol = solver(x0=z0, p=c, lbx=lbx, ubx=ubx, lbg=np.zeros(ng), ubg=np.zeros(ng))
    except RuntimeError as err:
        return RootResult(np.asarray(z0, float), None, None, [], False, f"ipopt failed: {err}",
                          code=ShootingError.IPOPT)
    stats = solver.stats()
    z = np.array(sol["x"], dtype=float).ravel()
    out = evaluate(newton_fun, z, c)
    if out is None:
        return RootResult(z, None, None, [], False, "integrator failed at ipopt's answer",
                          code=ShootingError.INTEGRATION_FAILED)
    G, J = out[0].ravel(), out[1]
    r = float(np.max(np.abs(G)))
    ok = r <= tol
    status = str(stats.get("return_status", "?"))
    timed = "Time" in status  # ipopt's "Maximum_WallTime_Exceeded" (or CPU time)
    reason = "" if ok else (f"{TIME_LIMIT} reached in ipopt ('{status}')" if timed
                            else f"ipopt stopped with '{status}'")
    code = "" if ok else (ShootingError.TIME_LIMIT if timed else ShootingError.IPOPT)
    return RootResult(z, G, J, [r], ok, reason, int(stats.get("iter_count", 0)), code)
