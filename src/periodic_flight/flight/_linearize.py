r"""The LTP model of small deviations from the hover orbit (model reference §9).

With x₀(t) the hover orbit and p₀ the trimmed kinematic parameters, δx = x - x₀ and a constant
(or cycle-by-cycle) change δp of kinematic parameters obey

    dδx/dt = A(t) δx + B(t) δp,   A(t) = ∂f/∂x (t, x₀(t), p₀),   B(t) = ∂f/∂p (t, x₀(t), p₀),

with period 1 (wingbeats) and x = (u/U, w/U, qT, θ) (units of §5). Two routes to A(t):

* ``"ad"``: CasADi automatic differentiation of the whole right-hand side f;
* ``"central"``: the paper's route. f is written as ``f = F(t, x, p, L(t, x, p))`` with L the
  aerodynamic loads at zero body acceleration; then ``A = ∂F/∂x + ∂F/∂L · D(t)`` with the
  inertial, gravity and added-mass-acceleration terms ∂F/∂x, ∂F/∂L exact (AD) and the
  aerodynamic derivatives by central differences along the orbit,
  ``D[:, j] = (L(t, x₀ + Δ e_j) - L(t, x₀ - Δ e_j)) / (2Δ)`` for j = u, w, q, constant Δ.
  The θ column of D is zero: loads in body axes do not depend on the attitude in still air.

B(t) is by AD on both routes.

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

Cost: the symbolic equations and the CasADi functions (f, A, B, the loads, the central-difference
A with Δ as an input) are derived once per :class:`FlightModel` and kept while the model lives,
so a second :func:`linearize` of the same model builds nothing. A(t) and B(t) at an array of
times are one mapped call (the orbit state evaluated at all times at once); the Floquet
analysis asks for 14 times per collocation step and gets one call of a 14-wide map.
"""

from __future__ import annotations

import os
import tempfile
import weakref
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..aero import AeroModel
from ..ltp import LTPSystem, PeriodicMatrix, ltp
from ._eom import KINEMATIC_PARAMETERS, STATES, FlightModel

__all__ = ["INPUT_NAMES", "linearize", "kink_times"]

#: Input-signal name of each kinematic parameter.
INPUT_NAMES = {"stroke_amplitude": "dPhi", "phi_bar": "dphi_bar", "alpha_d": "dalpha_d",
               "alpha_u": "dalpha_u"}
_METHODS = ("ad", "central")
#: Stroke reversals (φ̇ = 0 for φ = φ̄ + ½Φ cos 2πt, §4), in wingbeats.
REVERSAL_TIMES = (0.0, 0.5)


def kink_times(model: FlightModel) -> tuple[float, ...]:
    """Times in one wingbeat where A(t) is not smooth: reversals and flip starts and ends.

    At the stroke reversals (t = 0, ½) the flapping velocity passes through zero, so the
    quasi-steady loads (|v|, the smoothed sign of v_n) have kinks in the state; at
    t = ±Δt_r/2 and ½ ± Δt_r/2 the third derivative of α(t) jumps (§4).
    """
    half = 0.5 * model.insect.kinematics.rotation_duration
    return tuple(sorted(float(np.mod(t, 1.0)) for t in
                        REVERSAL_TIMES + (-half, half, 0.5 - half, 0.5 + half)))


# ---- CasADi functions, built once per model -----------------------------------------------
#: model -> {key: _Mapped}; a FlightModel is immutable, so its functions never go stale.
_FUNCTIONS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
#: Evaluations of more times than this are split into chunks of ``_CHUNK`` (one mapped
#: function each), the last chunk padded to a multiple of ``_PAD``: few mapped functions, and
#: never more than ``_PAD - 1`` wasted evaluations.
_EXACT, _CHUNK, _PAD = 64, 256, 32
#: Options of the functions that the Jacobians are taken of: common subexpression
#: elimination there makes A ~6 % cheaper (on the Jacobians themselves it costs more to build
#: than it saves).
_OPTIONS = {"cse": True}
#: CasADi JIT through the system C compiler (``jit=True``), temporary files in the temp folder.
_JIT = {"jit": True, "compiler": "shell", "jit_cleanup": True,
        "jit_options": {"flags": ["-O1"], "verbose": False,
                        "directory": tempfile.gettempdir() + os.sep}}


class _Mapped:
    """A CasADi function ``fun(t, x, p)`` and its mapped copies, evaluated at many times."""

    def __init__(self, fun: ca.Function):
        self.fun = fun
        self.rows, self.cols = fun.size_out(0)
        self._maps: dict = {}

    def _map(self, size: int) -> ca.Function:
        mapped = self._maps.get(size)
        if mapped is None:
            mapped = self._maps[size] = self.fun.map(size)
        return mapped

    def __call__(self, times: np.ndarray, states: np.ndarray, p: np.ndarray) -> np.ndarray:
        """``fun`` at ``times`` (nt,), states (4, nt), one parameter vector: (nt, rows, cols)."""
        nt = times.size
        p = p.reshape(-1, 1)  # one column: CasADi repeats it over the mapped calls
        if nt <= _EXACT:
            chunks = [(0, nt, nt)]
        else:
            starts = range(0, nt, _CHUNK)
            chunks = [(a, min(a + _CHUNK, nt), _CHUNK) for a in starts]
            a, b, _ = chunks[-1]
            chunks[-1] = (a, b, -(-(b - a) // _PAD) * _PAD)
        out = np.empty((self.rows, nt, self.cols))
        for a, b, size in chunks:
            t, x = times[None, a:b], states[:, a:b]
            if size > b - a:  # pad by repeating the last time
                t = np.pad(t, ((0, 0), (0, size - (b - a))), mode="edge")
                x = np.pad(x, ((0, 0), (0, size - (b - a))), mode="edge")
            value = self._map(size)(t, x, p).full()
            out[:, a:b] = value.reshape(self.rows, size, self.cols)[:, :b - a]
        return out.transpose(1, 0, 2)


def _cached(model: FlightModel, key, build) -> _Mapped:
    """The function ``key`` of ``model``, built by ``build() -> ca.Function`` on first use."""
    store = _FUNCTIONS.setdefault(model, {})
    mapped = store.get(key)
    if mapped is None:
        mapped = store[key] = _Mapped(build())
    return mapped


def _compiled(model: FlightModel, key, source: _Mapped) -> _Mapped:
    """``source`` compiled to C (CasADi JIT), once per model."""
    def build():
        fun = source.fun
        sx = fun.sx_in()
        try:
            return ca.Function(fun.name(), sx, fun.call(sx), fun.name_in(), fun.name_out(),
                               _JIT)
        except RuntimeError as err:
            raise RuntimeError(
                f"jit=True: compiling {fun.name()}(t) with the system C compiler failed; "
                f"install one (gcc) or use jit=False. CasADi said: {err}") from err

    return _cached(model, ("jit",) + tuple(key), build)


class _Lazy:
    """A :func:`_compiled` function, compiled on its first evaluation (B(t) may never be)."""

    def __init__(self, model: FlightModel, key, source: _Mapped):
        self._args = (model, key, source)
        self._mapped: _Mapped | None = None

    def _get(self) -> _Mapped:
        if self._mapped is None:
            self._mapped = _compiled(*self._args)
        return self._mapped

    @property
    def fun(self) -> ca.Function:
        """The compiled CasADi function."""
        return self._get().fun

    def __call__(self, times, states, p):
        """As :meth:`_Mapped.__call__`."""
        return self._get()(times, states, p)


def _equations(model: FlightModel):
    """Symbols ``(t, x, p)`` and ``model.equations`` in them, SX, derived once per model."""
    store = _FUNCTIONS.setdefault(model, {})
    if "equations" not in store:
        t, x, p = _symbols()
        store["equations"] = (t, x, p, model.equations(t, x, _named(p)))
    return store["equations"]


# ---- periodic matrices evaluated along a state history ------------------------------------
class _AlongOrbit(PeriodicMatrix):
    """``M(t) = fun(t, x(t), p)`` for a CasADi function and a state history x(t), vectorised."""

    def __init__(self, fun: _Mapped, state, p, shape, breakpoints=()):
        self._fun = fun
        self._state = state
        self._p = np.asarray(p, dtype=float)
        self.period = 1.0
        self.shape = tuple(shape)
        self._breaks = tuple(breakpoints)

    @property
    def breakpoints(self) -> tuple:
        """The kinks declared at construction."""
        return self._breaks

    def _eval(self, t):
        value = self._fun.fun(t, np.asarray(self._state(t), dtype=float), self._p)
        return value.full().reshape(self.shape)

    def mean(self, *, breakpoints=()) -> np.ndarray:
        """Cycle mean ∫₀¹ M(t) dt by adaptive Gauss–Legendre quadrature (relative ~1e-11).

        Along the orbit the quasi-steady loads have sharp features next to the stroke
        reversals (a blade element's velocity passing close to zero) that a fixed composite
        rule resolves only to about 1e-4. Panels (split at the breakpoints) are bisected until
        the 8- and 16-node rules agree; all panels of a level are evaluated in one call.
        """
        edges = np.unique(np.concatenate([np.linspace(0.0, 1.0, 17), [
            b for b in tuple(breakpoints) + self._breaks if 0.0 < b < 1.0]]))
        panels = np.column_stack([edges[:-1], edges[1:]])
        (c8, b8), (c16, b16) = (np.polynomial.legendre.leggauss(k) for k in (8, 16))
        total = np.zeros(self.shape)
        scale = None
        for _ in range(60):
            h = panels[:, 1] - panels[:, 0]
            mid = 0.5 * (panels[:, 0] + panels[:, 1])
            nodes = np.concatenate([c8, c16])
            values = self(mid[:, None] + 0.5 * h[:, None] * nodes[None, :])
            w8 = 0.5 * h[:, None] * b8[None, :]
            w16 = 0.5 * h[:, None] * b16[None, :]
            i8 = np.einsum("pk,pkij->pij", w8, values[:, :8])
            i16 = np.einsum("pk,pkij->pij", w16, values[:, 8:])
            if scale is None:  # the largest cycle mean of |M_ij|
                scale = max(float(np.einsum("pk,pkij->ij", w16, np.abs(values[:, 8:])).max()),
                            1e-300)
            err = np.abs(i16 - i8).reshape(len(h), -1).max(axis=1)
            done = (err <= 1e-9 * scale * h) | (h < 1e-9) | (len(h) > 4096)
            total += i16[done].sum(axis=0)
            if done.all():
                return total
            rest = panels[~done]
            middle = 0.5 * (rest[:, 0] + rest[:, 1])
            panels = np.concatenate([np.column_stack([rest[:, 0], middle]),
                                     np.column_stack([middle, rest[:, 1]])])
        return total + i16[~done].sum(axis=0)

    def __call__(self, t):
        """Evaluate at a scalar time, shape ``shape``, or at an array, ``(nt, *shape)``."""
        if np.ndim(t) == 0:
            return self._eval(float(t))
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        if flat.size == 0:
            return np.zeros(t.shape + self.shape)
        states = np.asarray(self._state(flat), dtype=float).reshape(-1, flat.size)
        return self._fun(flat, states, self._p).reshape(t.shape + self.shape)


# ---- the pieces of f: loads at zero body acceleration and the rest -------------------------
@dataclass(frozen=True, eq=False)
class _ProbedAero(AeroModel):
    """``base`` with its loads at zero body acceleration replaced by a symbol ``probe`` (SI).

    What depends on the body accelerations (added mass) is kept, so it stays in the mass matrix
    of the equations of motion exactly as in the full model.
    """

    base: AeroModel
    probe: ca.SX

    symbolic = True

    def loads(self, wing, t, x, xdot=None):
        """``probe + L(t, x, xdot) - L(t, x, (0, 0, 0, θ̇))``, a (3, 1) SX."""
        if xdot is None:
            return self.probe
        rest = ca.vertcat(0, 0, 0, xdot[3])
        return self.probe + self.base.loads(wing, t, x, xdot) - self.base.loads(wing, t, x, rest)


def _symbols():
    return ca.SX.sym("t"), ca.SX.sym("x", 4), ca.SX.sym("p", len(KINEMATIC_PARAMETERS))


def _named(p) -> dict:
    return {name: p[i] for i, name in enumerate(KINEMATIC_PARAMETERS)}


def _load_scale(model: FlightModel) -> ca.DM:
    sc = model.scales
    return ca.DM([sc.force, sc.force, sc.moment])


def aero_loads_function(model: FlightModel) -> ca.Function:
    """``loads(t, x, p) -> L``: aerodynamic loads at zero body acceleration, units of §5.

    ``L = (X_A, Z_A, M_A) / (F_ref, F_ref, M_ref)`` at ``(T t, D x)`` with body accelerations
    u̇ = ẇ = q̇ = 0 (θ̇ = q); ``p`` holds all of ``KINEMATIC_PARAMETERS`` in that order (rad).
    Built once per model.
    """
    def build():
        t, x, p = _symbols()
        sc = model.scales
        x_si = sc.state_to_si(x)
        wing = model.wing_motion(_named(p))
        xdot = ca.vertcat(0, 0, 0, x_si[2])
        loads = model.aero.loads(wing, sc.time * t, x_si, xdot) / _load_scale(model)
        return ca.Function("aero_loads", [t, x, p], [loads], ["t", "x", "p"], ["L"], _OPTIONS)

    return _cached(model, "loads", build).fun


def _rhs(model: FlightModel) -> ca.Function:
    """``f(t, x, p) -> xdot``, the right-hand side in the units of §5 (built once per model)."""
    def build():
        t, x, p, eq = _equations(model)
        return ca.Function("f", [t, x, p], [eq["xdot"]], ["t", "x", "p"], ["xdot"], _OPTIONS)

    return _cached(model, "f", build).fun


def _probed_rhs(model: FlightModel) -> ca.Function:
    """``F(t, x, p, L)``: f with the loads at zero body acceleration as the input L."""
    def build():
        t, x, p = _symbols()
        lam = ca.SX.sym("L", 3)
        probed = FlightModel(model.insect, _ProbedAero(model.aero, lam * _load_scale(model)),
                             gravity=model.gravity)
        F = probed.equations(t, x, _named(p))["xdot"]
        return ca.Function("F", [t, x, p, lam], [F], ["t", "x", "p", "L"], ["xdot"], _OPTIONS)

    return _cached(model, "F", build).fun


def _rhs_functions(model: FlightModel):
    """``f(t, x, p)`` and ``F(t, x, p, L)`` (f with the loads at zero acceleration as input)."""
    return _rhs(model), _probed_rhs(model)


def _central_jacobian(model: FlightModel) -> ca.Function:
    """``A(t, x, p, Δ)`` of the central-difference route, Δ = (Δu, Δw, Δq) an input (cached)."""
    def build():
        t, x, p = _symbols()
        delta = ca.SX.sym("delta", 3)
        F = _probed_rhs(model)
        loads = aero_loads_function(model)
        lam = ca.SX.sym("L", 3)
        F_x = ca.Function("F_x", [t, x, p, lam],
                          [ca.jacobian(F(t, x, p, lam), x), ca.jacobian(F(t, x, p, lam), lam)])
        columns = []
        for j in range(3):
            e = ca.SX.zeros(4)
            e[j] = delta[j]
            columns.append((loads(t, x + e, p) - loads(t, x - e, p)) / (2.0 * delta[j]))
        D = ca.horzcat(*columns, ca.SX.zeros(3, 1))
        A_exact, A_loads = F_x(t, x, p, loads(t, x, p))
        return ca.Function("A_central", [t, x, p, delta], [A_exact + A_loads @ D],
                           ["t", "x", "p", "delta"], ["A"])

    return _cached(model, "A_central", build).fun


def _state_jacobian(model: FlightModel, method: str, delta) -> _Mapped:
    """``A(t, x, p)`` by AD or by the paper's central differences of the loads (cached)."""
    key = ("A", method) if method == "ad" else ("A", method, tuple(float(d) for d in delta))

    def build():
        t, x, p = _symbols()
        if method == "ad":
            A = ca.jacobian(_rhs(model)(t, x, p), x)
        else:  # the Jacobians are derived once; each step only fixes the input Δ
            A = _central_jacobian(model)(t, x, p, ca.DM(delta))
        return ca.Function("A", [t, x, p], [A], ["t", "x", "p"], ["A"])

    return _cached(model, key, build)


def _input_jacobian(model: FlightModel, cols) -> _Mapped:
    """``B(t, x, p) = ∂f/∂p`` for the parameters ``cols`` (indices), by AD (cached)."""
    cols = tuple(cols)

    def build():
        t, x, p = _symbols()
        # in the selected parameters only, by reverse mode: one sweep per row of f (measured
        # 15 % fewer instructions than the default choice of casadi.jacobian)
        seeds = ca.DM.eye(4)
        jac = ca.jtimes(_rhs(model)(t, x, p), ca.vertcat(*[p[i] for i in cols]), seeds, True).T
        return ca.Function("B", [t, x, p], [jac], ["t", "x", "p"], ["B"])

    return _cached(model, ("B", cols), build)


def _delta(delta) -> np.ndarray:
    d = np.broadcast_to(np.asarray(delta, dtype=float), (3,)).copy()
    if not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ValueError(f"delta: expected a positive step (or three, for u, w, q), got {delta}")
    return d


def _input_parameters(inputs) -> list[str]:
    if inputs is None:
        return []
    inputs = [inputs] if isinstance(inputs, str) else list(inputs)
    by_signal = {v: k for k, v in INPUT_NAMES.items()}
    names = [by_signal.get(u, u) for u in inputs]
    bad = [u for u, n in zip(inputs, names) if n not in KINEMATIC_PARAMETERS]
    if bad or len(set(names)) != len(names):
        raise ValueError(f"inputs: {inputs}; each must be one of {KINEMATIC_PARAMETERS} (or "
                         f"its signal name {tuple(INPUT_NAMES.values())}), once")
    return names


def trim_parameters(trim) -> np.ndarray:
    """All kinematic parameters of a trim, in the order of ``KINEMATIC_PARAMETERS`` (rad)."""
    return np.array([trim.params[name] for name in KINEMATIC_PARAMETERS], dtype=float)


def linearize(model: FlightModel, trim, *,
              inputs=("stroke_amplitude", "phi_bar", "alpha_d", "alpha_u"),
              method: str = "ad", delta=0.01, jit: bool = False,
              name: str | None = None) -> LTPSystem:
    r"""Linear time-periodic model of small deviations from the hover orbit.

    Parameters
    ----------
    model : FlightModel
        The model that was trimmed (symbolic aerodynamics).
    trim : TrimResult
        The hover (:func:`trim`): its orbit x₀(t) and all kinematic parameters p₀.
    inputs : sequence of str
        Kinematic parameters that become inputs, free or fixed in the trim, from
        ``KINEMATIC_PARAMETERS`` or their signal names (``dPhi``, ``dphi_bar``, ``dalpha_d``,
        ``dalpha_u``); empty for none.
    method : {"ad", "central"}
        A(t) by automatic differentiation, or the paper's route (§9): central differences of the
        aerodynamic loads along x₀(t) ± Δ e_j (j = u, w, q), with the inertial and gravity terms
        exact.
    delta : float or (3,) array_like
        Δu, Δw, Δq of ``"central"`` (units of §5: U, U, 1/T).
    jit : bool
        Compile A(t) and B(t) to C with the system compiler (CasADi JIT, ``gcc -O1``), once
        per model and each on its first evaluation: seconds the first time (measured ~2 s for
        A, several times that for B), then evaluations about 10x faster (4 µs instead of
        38 µs per time for A): for many analyses of one model. Same operations, same order.
    name : str, optional
        System name; default ``"<insect>$ltp"``.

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

    References
    ----------
    .. [1] Wu & Sun, J. R. Soc. Interface (2012), §2.3 (the model reference, §9).

    Examples
    --------
    >>> from periodic_flight.aero import QuasiSteady
    >>> from periodic_flight.flight import FlightModel, linearize, load_insect, trim
    >>> model = FlightModel(load_insect("dronefly"), QuasiSteady())
    >>> sys = linearize(model, trim(model))                      # doctest: +SKIP
    >>> sys.state_labels, sys.input_labels                       # doctest: +SKIP
    (['u', 'w', 'q', 'theta'], ['dPhi', 'dphi_bar', 'dalpha_d', 'dalpha_u'])
    """
    if method not in _METHODS:
        raise ValueError(f"method={method!r}; use one of {_METHODS}")
    names = _input_parameters(inputs)
    p0 = trim_parameters(trim)
    breaks = kink_times(model)
    state = trim.orbit.orbit
    delta = _delta(delta)
    fun_A = _state_jacobian(model, method, delta)
    if jit:
        fun_A = _Lazy(model, (method, *(delta if method == "central" else ())), fun_A)
    A = _AlongOrbit(fun_A, state, p0, (4, 4), breaks)
    B = None
    if names:
        cols = tuple(KINEMATIC_PARAMETERS.index(n) for n in names)
        fun_B = _input_jacobian(model, cols)
        if jit:
            fun_B = _Lazy(model, ("B", *cols), fun_B)
        B = _AlongOrbit(fun_B, state, p0, (4, len(names)), breaks)
    return ltp(A, B, period=1.0, states=list(STATES),
               inputs=[INPUT_NAMES[n] for n in names] or None, breakpoints=breaks,
               name=name or f"{model.insect.name}$ltp")
