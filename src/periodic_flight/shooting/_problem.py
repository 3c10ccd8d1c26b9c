r"""The periodic-orbit problem: build the CasADi shooting functions once, solve many times.

Unknowns :math:`z = (x_0, \dots, x_{K-1}, p)`: the state at the K shooting nodes
:math:`t_k = t_0 + kT/K` (K = 1 for single shooting) and the free parameters. Equations
:math:`G(z) = 0`:

.. math::

    \underbrace{\Phi_k(x_k, p) - x_{k+1}}_{\text{continuity, } x_K = x_0} = 0, \qquad
    \underbrace{\frac1T\sum_k \int_{t_k}^{t_{k+1}} g(t, x, p)\,dt}_{\text{cycle means}} = 0,
    \qquad \underbrace{c(x_0, p)}_{\text{point conditions}} = 0,

where :math:`\Phi_k` is the flow of :math:`\dot x = f(t, x, p)` over segment k and the
cycle means are quadratures integrated alongside the state. The Newton Jacobian
:math:`\partial G/\partial z` is exact for ``"rk"`` (CasADi AD of its steps) and, for
``"cvodes"``, assembled by the chain rule from the variational equations of each segment
(one CVODES call per segment for :math:`\Phi_k`, the quadratures and their derivatives with
respect to :math:`x_k` and the free parameters, see :mod:`._integrators` and
:meth:`PeriodicOrbitProblem._variational_jacobian`), at the looser ``jacobian_tol``.
"""

from __future__ import annotations

import contextlib
import io
import math
import time
import warnings

import casadi as ca
import numpy as np

from .._memo import memo
from ._errors import ShootingError
from ._integrators import INTEGRATORS, SegmentIntegrator
from ._newton import TIME_LIMIT, RootResult, evaluate, ipopt, newton, singular
from ._spec import check_periodic, make_spec

__all__ = ["PeriodicOrbitProblem"]

METHODS = ("single", "multiple")

#: Doublings of the "rk" steps allowed when its error estimate exceeds tol.
_RK_REFINEMENTS = 4

#: ρ(∂f/∂x)·T above which CVODES uses BDF rather than Adams.
_STIFF = 200.0

_HINTS = {
    "guess": ("the integrator failed from the initial guess (the trajectory may blow up within "
              "one period): give a better x0 or params, use method='multiple' with more "
              "segments, or raise integrator_options={'max_num_steps': ...}"),
    "singular": ("the orbit is not isolated or the conditions do not fix the free parameters: "
                 "an autonomous system has a family of orbits (a multiplier equal to 1), fix "
                 "its phase with a point condition and free a time-scale parameter; check that "
                 "each free parameter changes its condition"),
    "converge": ("start closer to the orbit (from a simulated steady state, or by continuation "
                 "from a solved case with continue_periodic_orbit), try method='multiple', or "
                 "give bounds to keep the parameters physical"),
    "time": ("raise max_time if the residual history was still falling; otherwise start "
             "closer to the orbit (from a simulated steady state, or by continuation from a "
             "solved case), or try method='multiple'"),
    "eval_time": ("one integration over the period took longer than max_eval_time: raise it, "
                  "or the dynamics are far faster than the period (stiff, or blowing up "
                  "from this guess); start closer to the orbit"),
}


class PeriodicOrbitProblem:
    r"""A periodic-orbit (trim) problem whose CasADi functions are built once.

    Parameters
    ----------
    f : callable
        ``f(t, x, p) -> dx/dt`` (n values), written with CasADi-compatible operations; it
        is called once, on symbols.
    x0 : array_like, shape (n,)
        Initial guess of the state at ``t0``.
    period : float
        The orbit's period T (a multiple of the forcing period for a subharmonic orbit).
    params : dict or array_like, optional
        Initial guesses of the free parameters (name → value, or an array, then ``p`` is a
        vector in f). Each needs one condition.
    fixed : dict, optional
        Parameters held fixed (name → value), passed to f by name; they can be changed in
        :meth:`solve` and traced by :func:`continue_periodic_orbit` without rebuilding.
    mean_conditions : sequence of callable
        ``g(t, x, p)`` whose cycle mean :math:`\frac1T\int_{t_0}^{t_0+T} g\,dt` must vanish
        (scalar or vector valued).
    point_conditions : sequence of callable
        ``g(x(t0), p)`` that must vanish.
    t0 : float, default 0
        Time of the first shooting node.
    method : {"single", "multiple"}, default "single"
        Single shooting (unknowns x(t0), p) or multiple shooting over ``segments`` nodes.
    segments : int, default 8
        Shooting segments (``method="multiple"``) and the initial number of segment factors
        of the monodromy matrix (refined until each has condition number below 1e3).
    integrator : {"cvodes", "rk"}, default "cvodes"
        CVODES (stiff, kinks, adaptive) or a fixed-step explicit Runge–Kutta method of
        order 10 (smooth non-stiff problems, fastest); see :mod:`._integrators`.
    tol : float, default 1e-10
        Convergence test ‖G(z)‖∞ ≤ tol on the shooting equations (state units; the mean
        conditions in the units of g).
    bounds : dict, optional
        name → (lower, upper) of free parameters (None for no bound on a side); the bounded
        problem is solved by ipopt, then polished by Newton inside the bounds.
    names : sequence of str, optional
        State names (default ``x[i]``).
    integrator_options : dict, optional
        CVODES options (``abstol``, ``reltol``, ``max_num_steps``...; default tolerances
        tol/100) and ``jacobian_tol``, the tolerance of the variational equations that give
        the Newton Jacobian (default clip(100 tol, 1e-12, 1e-6); it sets Newton's rate, not
        the answer); or ``{"steps": N}`` macro steps per period for ``"rk"`` (default 32).
    samples : int, default 256
        Samples of the orbit over one period (dense output interpolates them with cubic
        Hermite polynomials on the exact derivative f).
    max_iter : int, default 40
        Newton iterations per solve (ipopt, when tried, up to ``5 max_iter``).
    max_time : float, optional
        Wall-clock limit of one solve (s); past it the solve raises :class:`ShootingError`
        with the residual history. Checked before every evaluation of the shooting
        equations (one integration is not interrupted). Default: none.
    verbose : bool, default False
        Show CasADi's own output: CVODES warnings, the inputs of failed evaluations, ipopt's
        iterations (thousands of lines on a diverging trajectory). Off, it is discarded (by
        redirecting ``sys.stderr`` during the solve; not thread-safe).
    progress : callable, optional
        Called with one line per Newton iteration (iteration, ‖G‖∞, seconds so far); with
        ``verbose=True`` and no ``progress`` the lines are printed.

    Raises
    ------
    ValueError
        Inconsistent sizes (``x0`` shorter or longer than the state f uses, parameters that f
        reads but that are not given), a ``period`` with which f is not periodic, an unknown
        option, unknowns not matching the conditions; the message names the argument.
    TypeError
        f or a condition that cannot be evaluated on CasADi symbols.

    Notes
    -----
    f must be T-periodic in t: f(t + T, x, p) and f(t, x, p) are compared at four times
    and three states (x0 and two nearby) to 1e-6 of max(1, ‖f‖), as
    :func:`periodic_flight.ltp` compares A(t + T) with A(t). With any other period the
    shooting equations have solutions that are not periodic orbits.

    Examples
    --------
    >>> import casadi as ca
    >>> from periodic_flight.shooting import PeriodicOrbitProblem
    >>> prob = PeriodicOrbitProblem(
    ...     lambda t, x, p: [x[1], -0.2 * x[1] - x[0] - x[0]**3 + p["F"] * ca.cos(1.2 * t)],
    ...     [0.1, 0.0], 2 * ca.pi / 1.2, fixed={"F": 0.3}, names=["x", "v"])
    >>> orbit = prob.solve()
    >>> orbit.residual < 1e-10
    True
    >>> bool(prob.solve(guess=orbit, fixed={"F": 0.35}).residual < 1e-10)
    True
    """

    def __init__(self, f, x0, period, *, params=None, fixed=None, mean_conditions=(),
                 point_conditions=(), t0=0.0, method="single", segments=8,
                 integrator="cvodes", tol=1e-10, bounds=None, names=None,
                 integrator_options=None, samples=256, max_iter=40, max_time=None,
                 verbose=False, progress=None):
        if method not in METHODS:
            raise ValueError(f"method: expected 'single' or 'multiple', got {method!r}")
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator: expected 'cvodes' or 'rk', got {integrator!r}")
        if int(segments) != segments or segments < 1:
            raise ValueError(f"segments: expected a positive integer, got {segments!r}")
        if method == "multiple" and segments < 2:
            raise ValueError("segments: multiple shooting needs at least 2 segments, got "
                             f"{segments}; use method='single' for one")
        tol = float(tol)
        if not np.isfinite(tol) or tol <= 0:
            raise ValueError(f"tol: expected a positive tolerance, got {tol}")
        if int(samples) != samples or samples < 8:
            raise ValueError(f"samples: expected an integer >= 8, got {samples!r}")
        if isinstance(max_iter, bool) or int(max_iter) != max_iter or max_iter < 1:
            raise ValueError(f"max_iter: expected a positive integer, got {max_iter!r}")
        if max_time is not None and not (float(max_time) > 0 and math.isfinite(max_time)):
            raise ValueError(f"max_time: expected a positive number of seconds (or None for "
                             f"no limit), got {max_time!r}")
        if progress is not None and not callable(progress):
            raise ValueError(f"progress: expected a callable of one str, got {progress!r}")
        self.max_iter, self.verbose = int(max_iter), bool(verbose)
        self.max_time = None if max_time is None else float(max_time)
        self._eval_time = None  # a solve's max_eval_time
        self._stall = None  # a solve's Newton stall test (None: newton's default)
        self.progress = progress if progress is not None else (print if verbose else None)
        self.spec, self.x0 = make_spec(
            f, x0, period, params=params, fixed=fixed, mean_conditions=mean_conditions,
            point_conditions=point_conditions, t0=t0, names=names)
        self.method, self.integrator, self.tol = method, integrator, tol
        self.segments, self.samples = int(segments), int(samples)
        self.bounds = _check_bounds(bounds, self.spec)
        self._periodic_for = self.spec.fixed_values.copy()  # fixed values checked periodic
        self._integ = SegmentIntegrator(self.spec.dynamics, integrator, tol,
                                        integrator_options, stiff=self._stiff(),
                                        verbose=self.verbose)
        try:
            self._build()
        except RuntimeError as err:
            if integrator_options:
                raise ValueError(f"integrator_options: CVODES rejected {integrator_options} "
                                 f"({str(err).splitlines()[-1]})") from err
            raise

    def _stiff(self) -> bool:
        """ρ(∂f/∂x)·T > 200 at the guess: BDF for CVODES, else Adams (faster when non-stiff)."""
        s = self.spec
        t = s.t0 + s.period * np.arange(16) / 16
        p = np.concatenate([s.free_guess, s.fixed_values])
        A = np.array(s.jacobian.map(16)(t[None, :], np.tile(self.x0[:, None], 16),
                                        np.tile(p[:, None], 16))[0])
        A = A.reshape(s.nx, 16, s.nx).transpose(1, 0, 2)
        if not np.all(np.isfinite(A)):
            return True
        radius = np.max(np.abs(np.linalg.eigvals(A)))
        return bool(radius * s.period > _STIFF)

    # ---- sizes and names ---------------------------------------------------------------
    @property
    def nodes(self) -> int:
        """Shooting nodes K (1 for single shooting)."""
        return self.segments if self.method == "multiple" else 1

    @property
    def period(self) -> float:
        """The orbit's period T."""
        return self.spec.period

    @property
    def states(self) -> list:
        """State names."""
        return list(self.spec.states)

    @property
    def params(self) -> list:
        """Names of the free parameters."""
        return list(self.spec.free)

    @property
    def fixed(self) -> dict:
        """The fixed parameters and their current values."""
        return dict(zip(self.spec.fixed, self.spec.fixed_values.tolist()))

    def __repr__(self):
        s = self.spec
        return (f"PeriodicOrbitProblem(states={s.states}, params={s.free}, fixed={s.fixed}, "
                f"period={s.period:g}, method={self.method!r}, segments={self.segments}, "
                f"integrator={self.integrator!r}, tol={self.tol:g})")

    # ---- build the CasADi functions (once; again only if "rk" needs more steps) --------
    def _build(self):
        s, K = self.spec, self.nodes
        nx, T = s.nx, s.period
        h = T / K
        # "rk" is plain arithmetic: the whole problem is one SX graph (fast to build and to
        # run); CVODES is a black box with sensitivities: an MX graph mapping the segments
        sym = ca.SX if self.integrator == "rk" else ca.MX
        # ---- decision variables: nodes x_0..x_{K-1} and free parameters ----------------
        z = sym.sym("z", nx * K + len(s.free))
        c = sym.sym("c", len(s.fixed))
        X = ca.reshape(z[: nx * K], nx, K)
        free = z[nx * K:] if s.free else sym(0, 1)  # an empty slice would be 1 x 0
        p = ca.vertcat(free, c)
        # ---- dynamics: every segment with the same normalised-time integrator ----------
        segment = self._integ.segment(1.0 / K)
        starts = s.t0 + h * np.arange(K)
        if sym is ca.SX:
            outs = [segment(X[:, k], p, starts[k], h) for k in range(K)]
            xf, qf, err = (ca.horzcat(*[o[i] for o in outs]) for i in range(3))
        else:
            shoot = segment.map(K) if K > 1 else segment
            xf, qf, err = shoot(X, ca.repmat(p, 1, K), ca.DM(starts).T, ca.repmat(h, 1, K))
        # ---- periodicity: continuity at every node, x_K = x_0 --------------------------
        continuity = xf - ca.horzcat(X[:, 1:], X[:, :1])
        # ---- mean conditions: quadratures summed over the segments ---------------------
        means = ca.sum2(qf) / T if s.n_mean else sym(0, 1)
        # ---- point conditions at t0 ---------------------------------------------------
        points = s.point(X[:, 0], p) if s.n_point else sym(0, 1)
        G = ca.vertcat(ca.vec(continuity), means, points)
        if sym is ca.SX:  # exact derivative of the discrete "rk" map
            J = ca.jacobian(G, z)
        else:  # the variational equations, one CVODES call per segment
            J = self._variational_jacobian(z, X, p, points, starts, h)
        residual = ca.Function("residual", [z, c], [G, ca.sum2(err)], ["z", "c"],
                               ["G", "err"])
        newton_fun = ca.Function("newton", [z, c], [G, J], ["z", "c"], ["G", "J"])
        self._residual, self._newton = residual, newton_fun
        self._jacobian = ca.Function("jacobian", [z, c], [J], ["z", "c"], ["J"])
        self._jacobian_tight = None  # built on demand by _accept
        self._J_sym = (z, c, X, p, points, starts, h)
        self._G_plain = (z, c, G)
        self._G_wrapped = None  # _G_sym of "cvodes", built on first use
        self._ipopt = None

    @property
    def _G_sym(self):
        """``(z, c, G)``: MX (SX for "rk") symbols and G(z, c), for ipopt and other users.

        For ``"cvodes"`` G is a call of a Function whose CasADi derivative is the chain rule
        of :meth:`_variational_jacobian` (built on first use), not CasADi's forward
        sensitivities through CVODES.
        """
        if self.integrator == "rk":
            return self._G_plain
        if self._G_wrapped is None:
            self._G_wrapped = self._G_with_jacobian(*self._G_plain)
        return self._G_wrapped

    def _G_with_jacobian(self, z, c, G):
        """G wrapped with a custom Jacobian (∂G/∂z, ∂G/∂c) from the variational equations.

        They are integrated at G's own tolerance (tol/100) for ipopt, in place of CasADi's
        forward sensitivities through CVODES (several times slower).
        """
        z_, c_, X, p, points, starts, h = self._J_sym
        tol = min(float(self._integ.options["abstol"]), float(self._integ.options["reltol"]))
        Jz, Jc = self._variational_jacobian(z_, X, p, points, starts, h, tol=tol, c=c)
        out = ca.MX.sym("out_G", G.sparsity())
        jac = ca.Function("jac_G", [z, c, out], [Jz, Jc], ["z", "c", "out_G"],
                          ["jac_G_z", "jac_G_c"])
        fun = ca.Function("G", [z, c], [G], ["z", "c"], ["G"],
                          {"custom_jacobian": jac, "jac_penalty": 0, "never_inline": True})
        zs, cs = ca.MX.sym("z", z.size1()), ca.MX.sym("c", c.size1())
        return zs, cs, fun(zs, cs)

    def _variational_jacobian(self, z, X, p, points, starts, h, tol=None, c=None):
        r"""J = ∂G/∂z assembled by the chain rule from the segments' variational equations.

        With :math:`S_k = \partial\Phi_k/\partial x_k`, :math:`P_k = \partial\Phi_k/\partial p`,
        :math:`R_k, Q_k` the derivatives of the segment quadratures (free parameters only):

        .. math::

            \frac{\partial G}{\partial z} = \begin{pmatrix}
            S_0 & -I & & & P_0 \\ & \ddots & \ddots & & \vdots \\
            -I & & & S_{K-1} & P_{K-1} \\
            R_0/T & \cdots & & R_{K-1}/T & \sum_k Q_k/T \\
            c_x & 0 & \cdots & 0 & c_p \end{pmatrix}

        (K = 1: the first block is :math:`S_0 - I`); the point conditions c are
        differentiated by CasADi (no integrator in them). ``tol``: of the variational
        equations (default ``jacobian_tol``). Given the symbol ``c`` of the fixed
        parameters, also ∂G/∂c (the variational equations then take every parameter),
        returned as ``(J, J_c)``.
        """
        with_fixed = c is not None
        s, K = self.spec, self.nodes
        nx, T = s.nx, s.period
        nf = len(s.free)
        m = nf + (len(s.fixed) if with_fixed else 0)
        var = self._integ.variational(m, tol=tol)
        shoot = var.map(K) if K > 1 else var
        _, _, Sx, Sp, Rx, Rp = shoot(X, ca.repmat(p, 1, K), ca.DM(starts).T,
                                     ca.repmat(h, 1, K))
        eye = ca.MX.eye(nx)
        rows, rows_c = [], []
        for k in range(K):  # continuity Φ_k(x_k, p) - x_{k+1}, x_K = x_0
            blocks = [ca.MX(nx, nx) for _ in range(K)]
            blocks[k] = Sx[:, k * nx:(k + 1) * nx]
            blocks[(k + 1) % K] = blocks[(k + 1) % K] - eye
            rows.append(ca.horzcat(*blocks, Sp[:, k * m:k * m + nf]))
            rows_c.append(Sp[:, k * m + nf:(k + 1) * m])
        if s.n_mean:  # (1/T) Σ_k q_k
            Rp_sum = sum(Rp[:, k * m:(k + 1) * m] for k in range(K)) if m else \
                ca.MX(s.n_mean, 0)
            rows.append(ca.horzcat(Rx, Rp_sum[:, :nf]) / T)
            rows_c.append(Rp_sum[:, nf:] / T)
        if s.n_point:
            rows.append(ca.jacobian(points, z))
            rows_c.append(ca.jacobian(points, c) if with_fixed else None)
        J = ca.vertcat(*rows)
        return (J, ca.vertcat(*rows_c)) if with_fixed else J

    # ---- bounds ------------------------------------------------------------------------
    def _box(self):
        s, K = self.spec, self.nodes
        lbx = np.full(s.nx * K + len(s.free), -np.inf)
        ubx = np.full_like(lbx, np.inf)
        for i, name in enumerate(s.free):
            lo, hi = self.bounds.get(name, (-np.inf, np.inf))
            lbx[s.nx * K + i], ubx[s.nx * K + i] = lo, hi
        return lbx, ubx

    def _ipopt_solver(self, seconds=None):
        """The ipopt solver; with ``seconds``, a fresh one limited to that wall-clock time."""
        if self._ipopt is None or seconds is not None:
            z, c, G = self._G_sym
            opts = {"print_time": self.verbose, "ipopt.print_level": 5 if self.verbose else 0,
                    "ipopt.sb": "yes", "show_eval_warnings": self.verbose,
                    "ipopt.hessian_approximation": "limited-memory",
                    "ipopt.tol": self.tol * 1e-2, "ipopt.constr_viol_tol": self.tol * 0.1,
                    "ipopt.max_iter": 5 * self.max_iter}
            if seconds is not None:
                opts["ipopt.max_wall_time"] = max(float(seconds), 1e-3)
            solver = ca.nlpsol("orbit_ipopt", "ipopt", {"x": z, "p": c, "f": 0, "g": G}, opts)
            if seconds is not None:
                return solver
            self._ipopt = solver
        return self._ipopt

    # ---- initial guess -----------------------------------------------------------------
    def _initial(self, x0, params, fixed, guess):
        s, K = self.spec, self.nodes
        c = self._fixed_vector(guess.fixed if guess is not None else None, fixed)
        if guess is not None:
            if np.size(guess.x0) != s.nx or set(guess.params) != set(s.free):
                raise ValueError(f"guess: an orbit with states {guess.names} and free "
                                 f"parameters {list(guess.params)} does not fit this problem "
                                 f"(states {s.states}, free parameters {s.free})")
            if params is None:
                params = guess.params
            pfree = self._free_vector(params)
            times = s.t0 + s.period / K * np.arange(K)
            nodes = guess.orbit(times).T if x0 is None else None
            if nodes is None:
                x0 = _state(x0, s.nx)
        else:
            pfree = self._free_vector(params)
            nodes = None
            x0 = self.x0 if x0 is None else _state(x0, s.nx)
        if nodes is None:
            nodes = self._integrate_nodes(x0, np.concatenate([pfree, c]))
        return np.concatenate([np.ravel(nodes), pfree]), c

    def _integrate_nodes(self, x0, p):
        K = self.nodes
        if K == 1:
            return x0[None, :]
        seg = self._integ.segment(1.0 / K)
        h = self.period / K
        acc = seg.mapaccum("nodes", K - 1)
        try:
            X = np.array(acc(x0, np.tile(p[:, None], K - 1),
                             self.spec.t0 + h * np.arange(K - 1)[None, :],
                             np.full((1, K - 1), h))[0])
        except RuntimeError:
            X = np.full((len(x0), K - 1), np.nan)
        if not np.all(np.isfinite(X)):  # the guess blows up: start every node at x0
            X = np.tile(x0[:, None], K - 1)
        return np.vstack([x0[None, :], X.T])

    def _free_vector(self, params):
        s = self.spec
        if params is None:
            return s.free_guess.copy()
        if isinstance(params, dict):
            unknown = set(params) - set(s.free)
            if unknown:
                raise ValueError(f"params: unknown free parameter(s) {sorted(unknown)}; the "
                                 f"free parameters are {s.free}")
            return np.array([float(params.get(n, g)) for n, g in zip(s.free, s.free_guess)])
        v = np.asarray(params, dtype=float).reshape(-1)
        if v.size != len(s.free):
            raise ValueError(f"params: expected {len(s.free)} values {s.free}, got {v.size}")
        return v

    def _fixed_vector(self, base, fixed):
        s = self.spec
        values = dict(zip(s.fixed, s.fixed_values.tolist()))
        values.update(base or {})
        if fixed is not None:
            unknown = set(fixed) - set(s.fixed)
            if unknown:
                raise ValueError(f"fixed: unknown parameter(s) {sorted(unknown)}; the fixed "
                                 f"parameters of this problem are {s.fixed} (free parameters "
                                 "cannot be fixed without rebuilding the problem)")
            values.update({k: float(v) for k, v in fixed.items()})
        c = np.array([values[n] for n in s.fixed], dtype=float)
        if not np.all(np.isfinite(c)):
            raise ValueError(f"fixed: non-finite values {values}")
        return c

    # ---- solve -------------------------------------------------------------------------
    def solve(self, x0=None, *, params=None, fixed=None, guess=None, fallback=True,
              max_time=None, progress=None, max_eval_time=None, stall=None):
        """Solve from a new guess (the functions are not rebuilt).

        Parameters
        ----------
        x0 : array_like, shape (n,), optional
            Guess of the state at t0 (default: the one given at construction, or the
            guess orbit's).
        params : dict or array_like, optional
            Guesses of the free parameters (default: the guess orbit's, or construction's).
        fixed : dict, optional
            New values of fixed parameters (others keep their values).
        guess : PeriodicOrbit, optional
            Warm start: its nodes and parameters (e.g. the previous point of a
            continuation).
        fallback : bool, default True
            Without bounds, try ipopt when Newton fails; ``False`` raises at once.
        max_time, progress : optional
            This solve's wall-clock limit (s) and progress callable, in place of the
            problem's (a problem built once and re-solved under different guards).
        max_eval_time : float, optional
            Wall-clock limit (s) of one Newton evaluation (an integration over the period
            with its sensitivities): a longer one is interrupted and the solve raises
            :class:`ShootingError` saying so (dynamics far faster than the period).
        stall : int, optional
            Newton's stall test for this solve (stop when that many iterations in a row have
            not halved the best residual; default 6, see :func:`newton`): a smaller value
            gives up sooner where no root is near; it never changes a converging iteration's
            steps, only where a stalling one stops.

        Returns
        -------
        PeriodicOrbit

        Raises
        ------
        ShootingError
            No convergence, a singular Jacobian or an integrator failure, with the residual
            history and a hint.

        Notes
        -----
        With ``integrator="rk"`` the steps are doubled (and the functions rebuilt, up to four
        times) while the integrator's error estimate exceeds ``tol``; later solves keep the
        finer steps.
        """
        z0, c = self._initial(x0, params, fixed, guess)
        if max_time is None and progress is None and max_eval_time is None and stall is None:
            return self._solve_z(z0, c, fallback)
        for name, value in (("max_time", max_time), ("max_eval_time", max_eval_time)):
            if value is not None and not (float(value) > 0 and math.isfinite(value)):
                raise ValueError(f"{name}: expected a positive number of seconds (or None "
                                 f"for no limit), got {value!r}")
        if stall is not None and not (isinstance(stall, int) and stall >= 0):
            raise ValueError(f"stall: expected a number of iterations >= 0, got {stall!r}")
        saved = self.max_time, self.progress, self._eval_time, self._stall
        try:
            self.max_time = saved[0] if max_time is None else float(max_time)
            self.progress = saved[1] if progress is None else progress
            self._eval_time = None if max_eval_time is None else float(max_eval_time)
            self._stall = stall
            return self._solve_z(z0, c, fallback)
        finally:
            self.max_time, self.progress, self._eval_time, self._stall = saved

    def _solve_z(self, z0, c, fallback=True):
        """Solve from the unknowns z0 with fixed parameters c (warm starts, continuation).

        ``fallback=False`` skips ipopt after a failed Newton (continuation halves instead).
        """
        if self.spec.fixed and not np.array_equal(c, self._periodic_for):
            # fixed parameters of f changed (a re-solve, a continuation step): f must still be
            # T-periodic with them (a continuation in the forcing frequency is not)
            check_periodic(self.spec, np.asarray(z0[: self.spec.nx]), c)
            self._periodic_for = np.array(c)
        with _casadi_output(self.verbose):
            return self._solve_quietly(z0, c, fallback)

    def _solve_quietly(self, z0, c, fallback):
        lbx, ubx = self._box()
        deadline = None if self.max_time is None else time.monotonic() + self.max_time
        for attempt in range(_RK_REFINEMENTS + 1):  # "rk": refine until its error meets tol
            root = self._root(z0, c, lbx, ubx, fallback, deadline)
            if self.integrator != "rk":
                break
            err = float(np.array(self._residual(root.z, c)[1]).item())
            if err <= self.tol:
                break
            if attempt == _RK_REFINEMENTS:
                raise ShootingError(
                    f"integrator 'rk': the step error estimate {err:.3g} stays above tol "
                    f"with {self._integ.steps} steps per period", root.history,
                    "use integrator='cvodes' (stiff problems, kinks off the step boundaries) "
                    "or raise integrator_options={'steps': ...}",
                    reason=ShootingError.STEP_ERROR)
            self._integ.steps *= 2
            self._build()
            z0 = root.z
        from ._orbit import make_orbit

        return make_orbit(self, root, c)

    def _root(self, z0, c, lbx, ubx, fallback=True, deadline=None) -> RootResult:
        bounded = bool(self.bounds)
        history, reasons, codes = [], [], []
        if not bounded:
            root = newton(self._newton, self._residual, z0, c, self.tol,
                          **self._newton_opts(deadline))
            history += root.history
            if root.converged:
                return self._accept(root, "newton", history, c)
            reasons.append(f"Newton: {root.reason}")
            if (deadline is not None and time.monotonic() > deadline
                    and root.code not in ShootingError.TIME_REASONS):
                # an integration cut by the alarm looks like an integrator failure
                root.reason = f"{TIME_LIMIT} reached after {root.iterations} Newton iteration(s)"
                root.code = ShootingError.TIME_LIMIT
            if root.code in ShootingError.TIME_REASONS:
                self._time_out(root.reason, root.code, history)
            if root.G is None or not fallback:  # ipopt cannot start where Newton could not
                kind = "guess" if root.G is None else (
                    "singular" if root.code == ShootingError.SINGULAR else "converge")
                raise ShootingError(f"periodic orbit not found: {root.reason}", history,
                                    _HINTS[kind], reason=root.code or ShootingError.FAILED)
            codes.append(root.code)
        left = None if deadline is None else deadline - time.monotonic()
        if left is not None and left <= 0:
            self._time_out(f"{TIME_LIMIT} reached before ipopt", ShootingError.TIME_LIMIT,
                           history)
        root = ipopt(self._ipopt_solver(left), self._newton, z0, c, lbx, ubx, len(z0),
                     self.tol)
        history += root.history
        if root.code == ShootingError.TIME_LIMIT:
            self._time_out(root.reason, root.code, history)
        if not root.converged and root.G is not None:
            polish = newton(self._newton, self._residual, root.z, c, self.tol,
                            **{**self._newton_opts(deadline), "max_iter": 8})
            inside = np.all(polish.z >= lbx - 1e-9) and np.all(polish.z <= ubx + 1e-9)
            if polish.converged and inside:
                history += polish.history
                polish.iterations += root.iterations
                return self._accept(polish, "ipopt", history, c)
        if root.converged:
            return self._accept(root, "ipopt", history, c)
        reasons.append(f"ipopt: {root.reason}")
        codes.append(root.code)
        code = (ShootingError.SINGULAR if ShootingError.SINGULAR in codes
                else root.code or ShootingError.FAILED)
        kind = "singular" if code == ShootingError.SINGULAR else "converge"
        raise ShootingError("periodic orbit not found: " + "; ".join(reasons), history,
                            _HINTS[kind], reason=code)

    def _newton_opts(self, deadline=None) -> dict:
        """Newton's options: the guard; with CVODES, J apart from G (trials cost G only).

        J is kept over steps below √jacobian_tol.
        """
        opts = {"max_iter": self.max_iter, "deadline": deadline, "progress": self.progress,
                "eval_time": self._eval_time}
        if self._stall is not None:
            opts["stall"] = self._stall
        if self.integrator != "cvodes":
            return opts
        return {**opts, "jacobian_fun": self._jacobian,
                "reuse_below": float(np.sqrt(self._integ.jacobian_tol))}

    def _time_out(self, reason, code, history):
        limit = "" if self.max_time is None else f"; max_time = {self.max_time:g} s"
        hint = _HINTS["eval_time" if code == ShootingError.EVAL_TIME_LIMIT else "time"]
        raise ShootingError(f"periodic orbit not found: {reason}{limit}", history, hint,
                            reason=code)

    def _accept(self, root, solver, history, c):
        if self.integrator == "cvodes" and singular(root.J, 1e2 * self._integ.jacobian_tol):
            # J is integrated at jacobian_tol: decide a doubtful case on J at tol/1000
            if self._jacobian_tight is None:
                z, cs, *rest = self._J_sym
                J = self._variational_jacobian(z, *rest, tol=self._integ.factor_tol)
                self._jacobian_tight = ca.Function("jacobian_tight", [z, cs], [J])
            tight = evaluate(self._jacobian_tight, root.z, c)
            if tight is not None:
                root.J = tight[0]
        if singular(root.J):
            raise ShootingError(
                "the shooting equations are satisfied but their Jacobian is singular, so the "
                "orbit is not isolated (a family of periodic orbits, or conditions that do not "
                "fix the free parameters)", history, _HINTS["singular"],
                reason=ShootingError.SINGULAR)
        root.history = history
        root.solver = solver
        return root

    # ---- post-processing helpers: segment factors of the monodromy matrix -------------
    def _mapped(self, key, make):
        """A mapped CasADi function of the post-processing, built on first use and kept."""
        return memo(self, ("mapped", key), make)

    def _nodes(self, nodes, p, count):
        """Start points (count, n) of ``count`` equal segments, where the samples start.

        Each of the K shooting segments is split into ``count / K`` pieces integrated in turn
        from its own node: the states alone (no sensitivities), at the factors' tolerance
        ``factor_tol`` with ``"cvodes"`` (the nodes that :meth:`_factors` would give, to that
        tolerance), by the factors' steps with ``"rk"``.
        """
        K = nodes.shape[0]
        m = count // K
        if m == 1:
            return np.array(nodes)

        def build():
            tol = self._integ.factor_tol if self.integrator == "cvodes" else None
            chain = self._integ.segment(1.0 / count, tol=tol).mapaccum("nodes", m)
            return chain.map(K) if K > 1 else chain

        chain = memo(self, ("nodes", count), build)
        h = self.period / count
        starts = self.spec.t0 + h * np.arange(count)[None, :]
        ends = chain(nodes.T, np.tile(p[:, None], count), starts, np.full((1, count), h))[0]
        ends = np.array(ends).reshape(self.spec.nx, K, m)
        X = np.concatenate([nodes.T[:, :, None], ends[:, :, :-1]], axis=2)
        return X.reshape(self.spec.nx, count).T

    def _factors(self, nodes, p, count):
        """Start points (count, n) and factors (count, n, n) over ``count`` equal segments.

        ``count`` is a multiple of the shooting nodes K: each of the K shooting segments is
        split into ``count / K`` factors integrated from its own node, so that multiple
        shooting keeps its advantage on unstable orbits.
        """
        K = nodes.shape[0]
        m = count // K

        def build():
            x, pp, t0, h = (ca.MX.sym(n, k) for n, k in
                            (("x0", self.spec.nx), ("p", self._integ.np), ("t0", 1),
                             ("h", 1)))
            if self.integrator == "cvodes":  # variational equations, ten times tighter
                var = self._integ.variational(0, tol=self._integ.factor_tol,
                                              quadratures=False)
                out = var(x, pp, t0, h)
                xf, F = out[0], out[2]
            else:
                xf = self._integ.segment(1.0 / count)(x, pp, t0, h)[0]
                F = ca.jacobian(xf, x)
            jac = ca.Function("factor", [x, pp, t0, h], [xf, F],
                              ["x0", "p", "t0", "h"], ["xf", "F"])
            # x_{j+1} = Φ_j(x_j), F_j = ∂Φ_j/∂x_j along each shooting segment, mapped over
            # the nodes
            chain = jac.mapaccum("factors", m)
            return chain.map(K) if K > 1 else chain

        chain = memo(self, ("factors", count), build)
        h = self.period / count
        starts = self.spec.t0 + h * np.arange(count)[None, :]
        ends, F = chain(nodes.T, np.tile(p[:, None], count), starts, np.full((1, count), h))
        ends = np.array(ends).reshape(self.spec.nx, K, m)
        X = np.concatenate([nodes.T[:, :, None], ends[:, :, :-1]], axis=2)
        n = self.spec.nx
        F = np.array(F).reshape(n, count, n).transpose(1, 0, 2)
        return X.reshape(n, count).T, F


@contextlib.contextmanager
def _casadi_output(verbose: bool):
    """CasADi's printout (it writes to ``sys.stderr``) kept only when ``verbose``.

    CasADi prints the inputs of every failed evaluation and CVODES a warning per failed
    right-hand side; a diverging guess gives thousands of lines. Python warnings raised
    meanwhile are recorded and re-issued, so that only CasADi's text is discarded.
    """
    if verbose:
        yield
        return
    caught: list = []
    try:
        with warnings.catch_warnings(record=True) as caught:  # the filters stay as they are
            with contextlib.redirect_stderr(io.StringIO()):
                yield
    finally:
        for w in caught:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno,
                                   source=w.source)


def _state(x0, n):
    x0 = np.asarray(x0, dtype=float).reshape(-1)
    if x0.size != n:
        raise ValueError(f"x0: expected {n} values (one per state), got {x0.size}")
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"x0: non-finite entries {x0}")
    return x0


def _check_bounds(bounds, spec):
    if bounds is None:
        return {}
    if not isinstance(bounds, dict):
        raise ValueError(f"bounds: expected a dict name -> (lower, upper), got {bounds!r}")
    out = {}
    for name, pair in bounds.items():
        if name not in spec.free:
            raise ValueError(f"bounds: {name!r} is not a free parameter; bounds apply to the "
                             f"free parameters {spec.free}")
        try:
            lo, hi = pair
        except (TypeError, ValueError):
            raise ValueError(f"bounds[{name!r}]: expected (lower, upper), got {pair!r}") from None
        lo = -np.inf if lo is None else float(lo)
        hi = np.inf if hi is None else float(hi)
        if not lo < hi:
            raise ValueError(f"bounds[{name!r}]: lower {lo} must be below upper {hi}")
        out[name] = (lo, hi)
    return out
