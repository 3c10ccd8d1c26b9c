r"""The nonlinear hover as a python-control system: deviations from the orbit (flight-model §9).

With x₀(t) the hover orbit and p₀ the trimmed kinematic parameters, the deviations
δx = x − x₀(t) and δp = p − p₀ of the full equations of motion ẋ = f(t, x, p) (flight-model
§3, units of §5) obey exactly

.. math::

    \dot{δx} = f(t, x_0(t) + δx, p_0 + E\,δp) - f(t, x_0(t), p_0), \qquad y = δx,

E selecting the kinematic parameters that are inputs. This is :func:`linearize`'s LTP model
before linearisation: same states (``u, w, q, theta``: δu/U, δw/U, δq T, δθ), same inputs
(``dPhi, dphi_bar, dalpha_d, dalpha_u``, rad), same time (wingbeats, period 1), so
``ct.feedback(nl, K)`` closes a loop designed on the LTP model around the nonlinear flight,
and ``nl.linearize(0, 0, t=t)`` is (A(t), B(t)).

The orbit enters as its dense output (cubic Hermite, ``trim.orbit.orbit``), whose error ε(t)
is about 1e-6 in q. Subtracting f at the same interpolated point keeps δx = 0 an exact
solution, so ε enters only through the change of the Jacobian, a *relative* error of order
|∂²f| ε / |∂f| in δx, instead of a forcing ẋ₀ − f(t, x₀) of size ε that the unstable hover
would amplify.
"""

from __future__ import annotations

import casadi as ca
import control
import numpy as np

from ..ltp import PeriodicMatrix
from ._eom import KINEMATIC_PARAMETERS, STATES, FlightModel
from ._functions import (
    DEFAULT_INPUTS,
    INPUT_NAMES,
    cached,
    compiled,
    input_jacobian,
    input_parameters,
    rhs,
    state_jacobian,
    trim_parameters,
)

__all__ = ["FlightSystem", "nonlinear_system"]



def _deviation(model: FlightModel, cols: tuple, jit: bool) -> ca.Function:
    """``g(z)``, ``z = (t, x0, dx, p0, dp)`` stacked: ``f(t, x0 + dx, p0 + E dp) - f(t, x0, p0)``.

    One stacked input, so that a call through a CasADi buffer copies one array (cached per
    model and input set; compiled to C once per model with ``jit``).
    """
    def build():
        f = rhs(model)
        t, x0, dx = ca.SX.sym("t"), ca.SX.sym("x0", 4), ca.SX.sym("dx", 4)
        p0, dp = ca.SX.sym("p0", len(KINEMATIC_PARAMETERS)), ca.SX.sym("dp", len(cols))
        p = ca.vertcat(*[p0[i] + (dp[cols.index(i)] if i in cols else 0)
                         for i in range(len(KINEMATIC_PARAMETERS))])
        z = ca.vertcat(t, x0, dx, p0, dp)
        return ca.Function("deviation", [z], [f(t, x0 + dx, p) - f(t, x0, p0)], ["z"],
                           ["dxdot"])

    source = cached(model, ("deviation", cols), build)
    return (compiled(model, ("deviation", cols), source) if jit else source).fun


class FlightSystem(control.NonlinearIOSystem):
    r"""The nonlinear longitudinal flight about a hover orbit, a time-periodic I/O system.

    Create with :func:`nonlinear_system`. A :class:`control.NonlinearIOSystem`: python-control's
    ``feedback``, ``interconnect``, ``input_output_response`` and ``linearize`` take it; the
    time they pass is the time since the orbit's phase 0, in wingbeats.

    Attributes
    ----------
    model : FlightModel
    trim : TrimResult
        The hover: orbit x₀(t) and parameters p₀.
    parameters : tuple of str
        The kinematic parameters that are inputs, in input order.
    """

    def __init__(self, model: FlightModel, trim, parameters, *, jit: bool = False,
                 name=None):
        self.model, self.trim = model, trim
        self.parameters = tuple(parameters)
        cols = tuple(KINEMATIC_PARAMETERS.index(n) for n in self.parameters)
        self._cols = cols
        self._p0 = trim_parameters(trim)
        # one call per right-hand side: through a CasADi buffer (no argument conversion);
        # z = (t, x0, dx, p0, dp) is written in place, so a FlightSystem is not thread-safe
        self._z = np.zeros(13 + len(cols))
        self._z[9:13] = self._p0
        self._dxdot = np.zeros(4)
        self._g = _deviation(model, cols, jit)
        buffer, self._g_eval = self._g.buffer()
        buffer.set_arg(0, memoryview(self._z))
        buffer.set_res(0, memoryview(self._dxdot))
        self._g_buffer = buffer
        self._A = state_jacobian(model, "ad", None)
        self._B = input_jacobian(model, cols) if cols else None
        super().__init__(self._update, self._output, states=list(STATES),
                         inputs=[INPUT_NAMES[n] for n in self.parameters],
                         outputs=list(STATES), dt=0,
                         name=name or f"{model.insect.name}$nonlinear")

    # -- dynamics --------------------------------------------------------------------------
    def orbit(self, t) -> np.ndarray:
        """x₀(t) of the hover (units of §5), (4,) or (4, nt); the absolute state is x₀ + δx."""
        return self.trim.orbit.orbit(t)

    def _update(self, t, x, u, params=None):
        return self._rhs(t, x, u)

    def _output(self, t, x, u, params=None):
        return np.asarray(x, dtype=float).reshape(-1)

    def _rhs(self, t, x, u):
        z = self._z
        z[0] = t
        z[1:5] = self.trim.orbit.orbit(float(t))
        z[5:9] = x
        z[13:] = u
        self._g_eval()
        return self._dxdot.copy()


    def feedback(self, other=1, sign=-1, params=None, **kwargs):
        r"""Feedback loop ``δp = r + sign · other(δx)``, the signal names kept.

        python-control's :meth:`control.NonlinearIOSystem.feedback` (what
        :func:`control.feedback` calls), with the inputs and outputs named as this system's
        (python-control would number them), and a periodic gain accepted.

        Parameters
        ----------
        other : control.InputOutputSystem, scalar, (m, 4) array or PeriodicMatrix
            The feedback path from δx to δp: a static gain, an LTI system, any I/O system,
            or a periodic gain K(t) (e.g. ``periodic_lqr(...).gain``), applied as a static
            time-varying system ``δp = sign · K(t) δx``.
        sign : float, default -1
        params : dict, optional
        **kwargs
            Signal and system names of the result.

        Returns
        -------
        control.InterconnectedSystem
            States this system's (``<name>_u``, ...) then the other part's.
        """
        if isinstance(other, PeriodicMatrix):
            gain = other

            def output(t, x, u, params):
                return gain(float(t)) @ u

            other = control.nlsys(None, output, inputs=self.output_labels,
                                  outputs=self.input_labels, name=f"{self.name}$gain")
        loop = super().feedback(other, sign, params=params)
        names = dict(inputs=self.input_labels, outputs=self.output_labels)
        names.update(kwargs)
        loop.update_names(**names)
        return loop

    def linearize(self, x0=0, u0=0, t=None, params=None, eps=None, copy_names=True,
                  **kwargs):
        r"""Exact Jacobians at a deviation (δx, δp) and time t: a :class:`control.StateSpace`.

        ``A = ∂f/∂x``, ``B = ∂f/∂p`` at ``(t, x₀(t) + δx, p₀ + δp)`` by CasADi automatic
        differentiation (not python-control's forward differences); C = I, D = 0. At
        ``δx = 0, δp = 0`` these are :func:`linearize`'s A(t), B(t).

        Parameters
        ----------
        x0 : (4,) array_like or float, default 0
            δx (0: on the orbit).
        u0 : (m,) array_like or float, default 0
            δp (rad).
        t : float
            Time (wingbeats); required: the system is time-periodic.
        params, eps : optional
            Ignored (python-control's signature).
        copy_names : bool, default True
            Keep the signal names.
        **kwargs
            Signal and system names of the result.

        Returns
        -------
        control.StateSpace

        Raises
        ------
        TypeError
            ``t`` not given.
        """
        if t is None:
            raise TypeError("linearize: the hover is time-periodic; give the time t "
                            "(wingbeats) of the frozen-time model wanted "
                            "(nl.linearize(0, 0, t=...)); flight.linearize(model, trim) is "
                            "the LTP model along the whole orbit")
        t = float(t)
        dx = np.broadcast_to(np.asarray(x0, dtype=float), (4,))
        du = np.broadcast_to(np.asarray(u0, dtype=float), (self.ninputs,))
        x = self.trim.orbit.orbit(t) + dx
        p = self._p0.copy()
        p[list(self._cols)] += du
        A = self._A.fun(t, x, p).full()
        B = self._B.fun(t, x, p).full() if self._B is not None else np.zeros((4, 0))
        names = dict(states=self.state_labels, inputs=self.input_labels,
                     outputs=self.output_labels, name=f"{self.name}$linearized") \
            if copy_names else {}
        names.update(kwargs)
        return control.StateSpace(A, B, np.eye(4), np.zeros((4, self.ninputs)),
                                  remove_useless_states=False, **names)


def nonlinear_system(model: FlightModel, trim, *, inputs=DEFAULT_INPUTS, jit: bool = False,
                     name: str | None = None) -> FlightSystem:
    r"""The nonlinear flight about the hover as a python-control system (time-periodic).

    Parameters
    ----------
    model : FlightModel
        The trimmed model; its aerodynamic model must be symbolic (``aero.symbolic``).
    trim : TrimResult
        The hover (:func:`trim` or :func:`nearest_hover`).
    inputs : sequence of str
        Kinematic parameters that become inputs, as for :func:`linearize` (names from
        ``KINEMATIC_PARAMETERS`` or the signal names ``dPhi``, ``dphi_bar``, ``dalpha_d``,
        ``dalpha_u``); empty for none.
    jit : bool
        Compile the right-hand side to C with the system compiler (CasADi JIT, ``gcc
        -O1``), once per model and input set: seconds once, then each evaluation several
        times cheaper (measured below): for long or many simulations. Same operations.
    name : str, optional
        System name; default ``"<insect>$nonlinear"``.

    Returns
    -------
    FlightSystem
        A :class:`control.NonlinearIOSystem`: states and outputs ``u, w, q, theta``, the
        deviations δx = x − x₀(t) from the orbit (δu/U, δw/U, δq T, δθ); inputs the
        deviations δp of the kinematic parameters (rad), named as :func:`linearize`'s;
        time in wingbeats from the orbit's phase 0.

    Raises
    ------
    TypeError
        The aerodynamic model is numeric (``aero.symbolic`` False): its loads are not a
        function of the instant (with flow memory they depend on the flow's history); the
        nonlinear flight with such a model is :func:`coupled_simulation`, its LTP model
        :func:`linearize`.

    Notes
    -----
    ``δẋ = f(t, x₀(t) + δx, p₀ + E δp) − f(t, x₀(t), p₀)`` with f the symbolic right-hand
    side of the equations of motion (CasADi; see the module notes for why f at the orbit is
    subtracted rather than ẋ₀). An input δp is applied as a change of the kinematic
    parameter *in the formulas of the wing motion at the current time*: the kinematics with
    p₀ + δp(t) are not differentiated in t through δp, so, as for :func:`linearize`'s B(t),
    the model is valid for inputs that change slowly on the wingbeat scale (or, for
    ``ct.feedback``, that the actuator realises within a fraction of a wingbeat).

    Measured on the quasi-steady dronefly and hawkmoth hovers
    (tests/flight/test_nonlinear.py): ``nl.linearize(0, 0, t=t)`` equals
    :func:`linearize`'s A(t), B(t) to rounding (< 1e-12), central differences of the
    nonlinear right-hand side agree with them at second order (1e-8 at step 1e-4 away from
    the stroke reversals); open-loop responses agree with the CVODES simulation of
    :func:`disturbance_response` to the integration tolerance.

    Examples
    --------
    >>> import control as ct
    >>> from periodic_flight.aero import QuasiSteady
    >>> from periodic_flight.flight import (FlightModel, linearize, load_insect,
    ...                                     nonlinear_system, trim)
    >>> model = FlightModel(load_insect("dronefly"), QuasiSteady())
    >>> hover = trim(model)                                          # doctest: +SKIP
    >>> nl = nonlinear_system(model, hover, inputs=["alpha_d"])      # doctest: +SKIP
    >>> loop = ct.feedback(nl, [[0.0, 0.0, -0.5, -0.2]])             # doctest: +SKIP
    >>> resp = ct.input_output_response(loop, [0, 5], 0, [0, 0, 0, 0.2])  # doctest: +SKIP
    """
    if not model.aero.symbolic:
        raise TypeError(
            f"nonlinear_system: the aerodynamic model {model.aero.name!r} is numeric "
            "(symbolic = False), so its loads are not a function of the current state alone; "
            "simulate the nonlinear flight with it by coupled_simulation(model, ...) (flow "
            "memory) or disturbance_response(..., simulate=...), or use a symbolic model "
            "(e.g. aero.QuasiSteady, or aero.Tabulated of its runs)")
    names = input_parameters(inputs)
    return FlightSystem(model, trim, names, jit=jit, name=name)
