r"""The LTP model of small deviations from the hover orbit, for every aerodynamic model (§9).

With x₀(t) the hover orbit and p₀ the trimmed kinematic parameters, δx = x - x₀ and a constant
(or cycle-by-cycle) change δp of kinematic parameters obey

    dδx/dt = A(t) δx + B(t) δp,   A(t) = ∂f/∂x (t, x₀(t), p₀),   B(t) = ∂f/∂p (t, x₀(t), p₀),

with period 1 (wingbeats) and x = (u/U, w/U, qT, θ) (units of §5). For a symbolic model, two
routes to A(t):

* ``"ad"``: CasADi automatic differentiation of the whole right-hand side f;
* ``"central"``: the paper's route. f is written as ``f = F(t, x, p, L(t, x, p))`` with L the
  aerodynamic loads at zero body acceleration; then ``A = ∂F/∂x + ∂F/∂L · D(t)`` with the
  inertial, gravity and added-mass-acceleration terms ∂F/∂x, ∂F/∂L exact (AD) and the
  aerodynamic derivatives by central differences along the orbit,
  ``D[:, j] = (L(t, x₀ + Δ e_j) - L(t, x₀ - Δ e_j)) / (2Δ)`` for j = u, w, q, constant Δ.
  The θ column of D is zero: loads in body axes do not depend on the attitude in still air.

B(t) is by AD on both routes. For a numeric model (``aero.symbolic`` False) the only route is
the paper's: the orbit run and six ±Δ runs give the first-order tabulated model of the loads
(:func:`._runs.tabulated_model`), whose AD A(t) has the inertial and gravity terms exact, and
B(t) is completed by ±δp runs of each input (a table does not see the kinematic parameters).

Measured for the quasi-steady dronefly hover (smoothing δ = 0.05, tests/flight/test_linearize.py):
away from the reversals (|t - t_rev| > 0.05) the central-difference A(t) converges to the AD one
at O(Δ²) from Δ ≈ 1e-3 (max error 3.1e-6, 5.0e-7, 1.2e-7, 3.1e-8 at Δ = 1e-3, 4e-4, 2e-4,
1e-4); over the whole cycle the smoothed lift sign ``tanh(v_n / (δ|v|))``, which varies on the
scale δ|v| → 0 at the reversals, makes the max error 0.23 at Δ = 0.01 and O(Δ²) only for
Δ ≲ 2e-4. Floquet exponents: error 1.6e-4 at the paper's Δ = 0.01, 1.8e-5 at 1e-3 (order ≈ 1
in between), then O(Δ²) for Δ ≲ 4e-4 (4.5e-6, 1.1e-6, 2.6e-7 at 4e-4, 2e-4, 1e-4). Next to the
reversals, where a blade element's velocity passes within the speed floor ε of zero, the loads
are not differentiable at the Δ scale at all and pointwise errors of ~2e-3 in A stay even at
Δ = 1e-5; they do not reach the exponents.

Cost: the CasADi functions are derived once per :class:`FlightModel` and kept while the model
lives (:mod:`._functions`), so a second :func:`linearize` of the same model builds nothing.
"""

from __future__ import annotations

import dataclasses
import warnings

import casadi as ca
import numpy as np

from ..aero import delta_vector
from ..ltp import LTPSystem, SampledMatrix, ltp
from ._eom import KINEMATIC_PARAMETERS, STATES, FlightModel
from ._functions import (
    DEFAULT_INPUTS,
    INPUT_NAMES,
    AlongOrbit,
    Lazy,
    input_jacobian,
    input_parameters,
    kink_times,
    probed_rhs,
    state_jacobian,
    trim_parameters,
)
from ._options import NumericOptions
from ._runs import orbit_samples, parameter_derivatives, tabulated_model

__all__ = ["INPUT_NAMES", "linearize"]

_METHODS = ("ad", "central")


def linearize(model: FlightModel, trim, *, inputs=DEFAULT_INPUTS, method: str | None = None,
              options: NumericOptions | None = None, jit: bool = False,
              name: str | None = None, delta=None) -> LTPSystem:
    r"""Linear time-periodic model of small deviations from the hover orbit.

    Parameters
    ----------
    model : FlightModel
        The model that was trimmed (symbolic or numeric aerodynamics).
    trim : TrimResult
        The hover (:func:`trim`): its orbit x₀(t) and all kinematic parameters p₀.
    inputs : sequence of str
        Kinematic parameters that become inputs, free or fixed in the trim, from
        ``KINEMATIC_PARAMETERS`` or their signal names (``dPhi``, ``dphi_bar``, ``dalpha_d``,
        ``dalpha_u``); empty for none.
    method : {"ad", "central"}, optional
        A symbolic model: A(t) by automatic differentiation (default), or the paper's route
        (§9): central differences of the aerodynamic loads along x₀(t) ± Δ e_j (j = u, w, q),
        with the inertial and gravity terms exact. A numeric model: ±Δ runs (the only route;
        leave ``method`` out).
    options : NumericOptions, optional
        ``delta`` (Δu, Δw, Δq of ``"central"`` and of the runs, units of §5: U, U, 1/T); for
        a numeric model also ``parameter_step``, ``samples``, ``executor``, ``interpolation``.
    jit : bool
        Compile A(t) and B(t) to C with the system compiler (CasADi JIT, ``gcc -O1``), once
        per model and each on its first evaluation: seconds the first time (measured ~2 s for
        A, several times that for B), then evaluations about 10x faster (4 µs instead of
        38 µs per time for A): for many analyses of one model. Same operations, same order.
    name : str, optional
        System name; default ``"<insect>$ltp"``.
    delta : float or (3,) array_like, optional
        Deprecated: use ``options=NumericOptions(delta=...)``.

    Returns
    -------
    periodic_flight.LTPSystem
        Period 1 (wingbeats), states ``u, w, q, theta`` (u/U, w/U, qT, θ), inputs named by
        :data:`INPUT_NAMES` (rad), full-state output, breakpoints :func:`kink_times`.

    Notes
    -----
    ``A(t) = ∂f/∂x``, ``B(t) = ∂f/∂p`` at ``(t, x₀(t), p₀)``, x₀(t) the orbit's dense output.
    ``"central"`` computes ``A = ∂F/∂x + ∂F/∂L · D`` with ``f = F(t, x, p, L(t, x, p))``,
    L the loads at zero body acceleration (the added-mass terms in the body accelerations
    remain exact in F, the rate derivatives that the paper neglects), ``D`` their central
    differences. Its error is O(Δ²) only once Δ resolves the sharpest load feature: the
    smoothed lift sign ``tanh(v_n / (δ|v|))`` varies on the scale δ|v|, small near the stroke
    reversals, so the aerodynamic derivatives there converge at second order only for small Δ.

    B(t) is the sensitivity to a *constant* change of a parameter (the kinematics are
    differentiated in t with p held fixed), hence valid for changes slow on the wingbeat scale.

    A numeric model, with ``tab`` the tabulated model and ``f = F(t, x, p, L)``,

        A(t) = ∂f_tab/∂x = ∂F/∂x + ∂F/∂L · D(t),
        B(t) = ∂F/∂p + ∂F/∂L · E(t),   E[:, k] = (L(p₀ + δ e_k) - L(p₀ - δ e_k)) / (2δ),

    the loads E along the orbit x₀(t) (§5 units), B sampled and interpolated periodically
    (periodic cubic spline) on the run samples: 7 orbit runs and 2 per input.

    References
    ----------
    .. [1] Wu & Sun, J. R. Soc. Interface (2012), §2.3 (flight-model §9).

    Examples
    --------
    >>> from periodic_flight.aero import QuasiSteady
    >>> from periodic_flight.flight import FlightModel, linearize, load_insect, trim
    >>> model = FlightModel(load_insect("dronefly"), QuasiSteady())
    >>> sys = linearize(model, trim(model))                      # doctest: +SKIP
    >>> sys.state_labels, sys.input_labels                       # doctest: +SKIP
    (['u', 'w', 'q', 'theta'], ['dPhi', 'dphi_bar', 'dalpha_d', 'dalpha_u'])
    """
    options = options or NumericOptions()
    if delta is not None:
        warnings.warn("linearize(delta=...) is deprecated and will be removed in the next "
                      "release; use linearize(..., options=NumericOptions(delta=...))",
                      DeprecationWarning, stacklevel=2)
        options = dataclasses.replace(options, delta=delta)
    names = input_parameters(inputs)
    name = name or f"{model.insect.name}$ltp"
    if not model.aero.symbolic:
        if method is not None:
            raise ValueError(f"method={method!r}: a numeric model ({model.aero.name}) is "
                             "linearised by ±Δ runs only; leave method out")
        return _by_runs(model, trim, names, options, jit, name)
    method = "ad" if method is None else method
    if method not in _METHODS:
        raise ValueError(f"method={method!r}; use one of {_METHODS}")
    return _symbolic(model, trim, names, method, options, jit, name)


def _symbolic(model, trim, names, method, options, jit, name) -> LTPSystem:
    """A(t), B(t) by AD (or A by central differences of the loads) of a symbolic model."""
    p0 = trim_parameters(trim)
    breaks = kink_times(model)
    state = trim.orbit.orbit
    delta = delta_vector(options.delta)
    fun_A = state_jacobian(model, method, delta)
    if jit:
        fun_A = Lazy(model, (method, *(delta if method == "central" else ())), fun_A)
    A = AlongOrbit(fun_A, state, p0, (4, 4), breaks)
    B = None
    if names:
        cols = tuple(KINEMATIC_PARAMETERS.index(n) for n in names)
        fun_B = input_jacobian(model, cols)
        if jit:
            fun_B = Lazy(model, ("B", *cols), fun_B)
        B = AlongOrbit(fun_B, state, p0, (4, len(names)), breaks)
    return ltp(A, B, period=1.0, states=list(STATES),
               inputs=[INPUT_NAMES[n] for n in names] or None, breakpoints=breaks, name=name)


def _by_runs(model, trim, names, options, jit, name) -> LTPSystem:
    """A(t) of the ±Δ tabulated model, B(t) completed by ±δp runs (numeric models)."""
    tab = tabulated_model(model, trim, options)
    tab_model = FlightModel(model.insect, tab, gravity=model.gravity)
    sys_ad = _symbolic(tab_model, trim, names, "ad", options, jit, name)
    if not names:
        return sys_ad
    phase = np.asarray(tab.phase)
    t, x, xdot = orbit_samples(model, trim, phase)
    E = parameter_derivatives(model, dict(trim.params), names, t, x, xdot, options)
    sc = model.scales
    E = E / np.array([sc.force, sc.force, sc.moment])[None, :, None]
    F = probed_rhs(tab_model)
    ts, xs, ps, ls = ca.SX.sym("t"), ca.SX.sym("x", 4), ca.SX.sym("p", 4), ca.SX.sym("L", 3)
    dF = ca.Function("dF_dL", [ts, xs, ps, ls], [ca.jacobian(F(ts, xs, ps, ls), ls)])
    n = phase.size
    p0 = trim_parameters(trim)
    x_nd = np.asarray(trim.orbit.orbit(phase)).reshape(4, n)
    G = np.array(dF.map(n)(phase[None, :], x_nd, np.tile(p0[:, None], n),
                           np.zeros((3, n)))).reshape(4, n, 3).transpose(1, 0, 2)
    B = np.asarray(sys_ad.B(phase)).reshape(n, 4, len(names)) + G @ E
    return ltp(sys_ad.A, SampledMatrix(B, 1.0, interpolation="spline"), period=1.0,
               states=list(STATES), inputs=list(sys_ad.input_labels),
               breakpoints=sys_ad.breakpoints, name=sys_ad.name)
