"""Hover trim, one entry for every aerodynamic model (flight-model §8).

:func:`trim` branches once on what the model declares: a symbolic model (``aero.symbolic``)
goes into the CasADi shooting problem (:mod:`._shooting_trim`), a numeric one is trimmed by
defect correction on a symbolic base model (:mod:`._defect_trim`). Both return a
:class:`TrimResult`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from ._defect_trim import defect_trim
from ._eom import FlightModel
from ._hover import STANDARD_FREE
from ._options import NumericOptions
from ._shooting_trim import shooting_trim
from ._trim_result import TrimResult

__all__ = ["trim"]


def trim(model: FlightModel, *, free=STANDARD_FREE, fixed: Mapping | None = None,
         x0=None, params: Mapping | None = None, method: str = "single",
         integrator: str = "cvodes", tol: float = 1e-10, bounds="default",
         diagnose: bool = True, options: NumericOptions | None = None,
         progress: Callable | None = None,
         max_integration_time: float | None = None) -> TrimResult:
    """Find the hover: the periodic orbit with zero cycle-mean u, w and θ.

    Parameters
    ----------
    model : FlightModel
        Insect and aerodynamic model (symbolic or numeric).
    free : sequence of str
        Free kinematic parameters (default α_d, α_u, φ̄); see :func:`hover_problem`.
    fixed : mapping, optional
        Values (rad) of the other kinematic parameters.
    x0 : (4,) array_like, optional
        Guess of (u, w, q, θ)(0); default zeros.
    params : mapping, optional
        Guesses (rad) of the free parameters; default the held-body balance (the cycle-mean
        loads carry the weight with the body held at x = 0), else α = 35°, φ̄ from the §6
        estimate. Default x0: the linear estimate of the held body.
    method, integrator, tol
        Passed to :func:`periodic_flight.shooting.find_periodic_orbit` (for a numeric model:
        to each trim of the corrected base model).
    bounds : "default", dict or None
        Parameter bounds (rad). ``"default"``: Newton first; if it fails or ends outside
        1° < α < 80°, ``|φ̄| < 60°`` (mirrored or beyond-the-peak roots), the bounded problem is
        solved by ipopt and polished by Newton. A dict: bounded from the start. ``None``: plain
        Newton.
    diagnose : bool, default True
        When Newton fails, compute the largest fraction of the weight the model carries with
        these kinematics (:func:`max_weight_fraction`, a few Newton solves); below 1 raise
        :class:`TrimError` at once (no bounded feasibility search), stating it.
    options : NumericOptions, optional
        A numeric model only: the knobs of the defect correction (``trim_tol``, ``max_iter``,
        ``samples``, ``base``, ``start``, ...).
    progress : callable, optional
        Called with a one-line message after each iteration (Newton's, for a symbolic
        model; the defect correction's, for a numeric one).
    max_integration_time : float, optional
        A symbolic model: wall-clock limit (s) of one integration over the wingbeat (with
        its sensitivities); past it the trim raises
        :class:`TrimError` saying so (a model whose dynamics are far faster than the
        wingbeat can need minutes per integration).

    Returns
    -------
    TrimResult
        ``solver`` says how it was found (``"newton"``, ``"ipopt"``,
        ``"defect-correction"``).

    Raises
    ------
    TrimError
        If no hover is found; with its residual history, the max weight fraction
        (``diagnose``) and a hint (e.g. the nearest hover, :func:`nearest_hover`).

    Notes
    -----
    Unknowns ``z = (x(0), p)``; equations ``Φ(1; x(0), p) - x(0) = 0`` and ``∫₀¹ (u, w, θ) dt
    = 0`` (flight-model §8), with ``ẋ = f(t, x, p)`` of :func:`hover_problem`. The CasADi
    problem is built once per model and options; a second trim of the same model builds
    nothing. A numeric model: defect correction (each iteration one numeric run along the
    orbit and one trim of the base model corrected by the difference of the loads).

    Examples
    --------
    >>> from periodic_flight.aero import QuasiSteady
    >>> from periodic_flight.flight import FlightModel, load_insect, trim
    >>> hover = trim(FlightModel(load_insect("dronefly"), QuasiSteady()))  # doctest: +SKIP
    >>> round(hover.params_deg["phi_bar"], 1)                             # doctest: +SKIP
    3.0
    """
    shooting = {"free": free, "fixed": fixed, "x0": x0, "params": params, "method": method,
                "integrator": integrator, "tol": tol, "bounds": bounds, "diagnose": diagnose}
    if model.aero.symbolic:
        return shooting_trim(model, **shooting, max_integration_time=max_integration_time,
                             progress=progress)
    return defect_trim(model, options=options, progress=progress, **shooting)
