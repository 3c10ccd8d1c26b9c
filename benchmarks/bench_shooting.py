"""Benchmark of the CasADi periodic-orbit solver against scipy single shooting.

Forced Duffing oscillator x'' + 0.2x' + x + x³ = 0.3 cos 1.2t, T = 2π/1.2, from the guess
(x, v) = (0.1, 0). Baseline: single-shooting Newton on ``scipy.integrate.solve_ivp(DOP853,
rtol=atol=1e-12)`` with the variational equations (Ψ from the same integration), to
‖x(T) − x(0)‖∞ ≤ 1e-10, multipliers from eig(Ψ). Ours: :class:`PeriodicOrbitProblem` built
once (construction reported separately), then timed solves (orbit, segment factors, periodic
Schur multipliers, samples and dense output), both integrators.

Rows (``benchmarks/_rows.py``): the solves' baseline is the scipy time of this run, ratio =
ours / scipy (below 1: faster); the scipy row and the construction rows have no baseline; no
row has a target. Run with
``python benchmarks/bench_shooting.py``; :func:`run` returns the rows (``run(repeat=1)``: a
quick structure check).
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np
from _rows import print_rows, row
from scipy.integrate import solve_ivp

from periodic_flight.shooting import PeriodicOrbitProblem

DAMPING, FORCE, OMEGA = 0.2, 0.3, 1.2
PERIOD = 2 * np.pi / OMEGA
GUESS = np.array([0.1, 0.0])
TOL = 1e-10


def duffing(t, x, p):
    return [x[1], -DAMPING * x[1] - x[0] - x[0] ** 3 + FORCE * ca.cos(OMEGA * t)]


def _variational(t, y):
    x, v = y[0], y[1]
    Phi = y[2:].reshape(2, 2)
    A = np.array([[0.0, 1.0], [-1.0 - 3.0 * x * x, -DAMPING]])
    dx = [v, -DAMPING * v - x - x ** 3 + FORCE * np.cos(OMEGA * t)]
    return np.concatenate([dx, (A @ Phi).ravel()])


def scipy_shooting(x0=GUESS, tol=TOL, max_iter=50):
    """Single-shooting Newton on solve_ivp(DOP853) with variational equations."""
    x = np.array(x0, dtype=float)
    for it in range(max_iter):
        sol = solve_ivp(_variational, (0.0, PERIOD), np.concatenate([x, np.eye(2).ravel()]),
                        method="DOP853", rtol=1e-12, atol=1e-12)
        end = sol.y[:, -1]
        G = end[:2] - x
        Psi = end[2:].reshape(2, 2)
        if np.max(np.abs(G)) <= tol:
            return x, np.linalg.eigvals(Psi), it
        x = x - np.linalg.solve(Psi - np.eye(2), G)
    raise RuntimeError("scipy baseline did not converge")


def _best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def run(repeat: int = 7) -> list[dict]:
    """Best-of-``repeat`` times (a shared machine is noisy); the baseline runs first and last."""
    base_time, (x_ref, nu_ref, _) = _best(scipy_shooting, repeat)
    nu_ref = nu_ref[np.argsort(-nu_ref.imag)]
    results = []
    for integrator, method in (("rk", "single"), ("rk", "multiple"), ("cvodes", "single"),
                               ("cvodes", "multiple")):
        t0 = time.perf_counter()
        problem = PeriodicOrbitProblem(duffing, GUESS, PERIOD, method=method,
                                       integrator=integrator, tol=TOL)
        build = time.perf_counter() - t0
        t0 = time.perf_counter()
        problem.solve()  # the first solve also builds the post-processing functions
        first = time.perf_counter() - t0
        solve_time, orbit = _best(lambda p=problem: p.solve(), repeat)
        results.append((integrator, method, build, first, solve_time, orbit))
    again, _ = _best(scipy_shooting, repeat)
    base_time = min(base_time, again)  # ratios against the best baseline time of the run
    rows = [row("scipy DOP853 single-shooting Newton (orbit + multipliers)", base_time * 1e3,
                "ms", note="the baseline of the solve rows; solve_ivp(DOP853, "
                           "rtol=atol=1e-12) with variational equations")]
    for integrator, method, build, first, solve_time, orbit in results:
        nu = orbit.multipliers[np.argsort(-orbit.multipliers.imag)]
        dx = np.max(np.abs(orbit.x0 - x_ref))
        dnu = np.max(np.abs(nu - nu_ref))
        rows.append(row(
            f"CasADi {integrator}/{method} solve (orbit + multipliers)", solve_time * 1e3,
            "ms", baseline=base_time * 1e3,
            note=(f"baseline: scipy; |Δx0| = {dx:.1e}, |Δν| = {dnu:.1e} vs scipy; "
                  f"construction {build * 1e3:.0f} ms, first solve {first * 1e3:.0f} ms; "
                  f"{orbit.iterations} Newton iterations")))
        rows.append(row(f"CasADi {integrator}/{method} construction", build * 1e3, "ms",
                        note="PeriodicOrbitProblem(...): CasADi functions built once"))
    return rows


if __name__ == "__main__":
    print_rows(run())
