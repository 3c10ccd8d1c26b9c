"""Errors raised by the flow solver.

A failed run raises instead of returning non-finite forces: ``CFDError`` carries the simulated
time at which the run stopped and the reason, so a caller can shorten the time step, refine the
grid or change the motion.
"""

from __future__ import annotations

__all__ = ["CFDError", "GridResolutionError"]


class CFDError(RuntimeError):
    """A flow simulation failed (blow-up, CFL limit exceeded, non-finite fields).

    Parameters
    ----------
    reason : str
        What went wrong and what to change.
    time : float or None
        Simulated time at which the failure was detected.
    """

    def __init__(self, reason: str, time: float | None = None):
        self.reason = reason
        self.time = time
        where = "" if time is None else f" at t = {time:.6g}"
        super().__init__(f"CFD run failed{where}: {reason}")


class GridResolutionError(CFDError, ValueError):
    """The grid is too coarse for the Reynolds number of the requested run."""
