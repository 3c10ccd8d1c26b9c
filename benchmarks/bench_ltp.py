"""Speed of the LTP core against baselines measured in the same run (issues 2 and 13).

1. Monodromy of a smooth 4-state periodic system given as a Python callable with harmonics up
   to 3, to relative error <= 1e-9 (``tol=1e-9``), against scipy's DOP853 (rtol 1e-10,
   atol 1e-12) on the 16-dimensional variational equation with the same callable. Each
   repetition times ``monodromy(sys)`` on a freshly built system (nothing cached from the
   previous one), and the calls of the callable are counted.
2. 20 periods of forced response at 2001 points against control.input_output_response at
   rtol 1e-8, both compared with a tight reference (DOP853, rtol 1e-12).

Times are the best of several runs, wall clock and CPU (``process_time``); the machine's load
(``os.getloadavg``) is reported beside them. Rows (``benchmarks/_rows.py``): ratio = ours /
baseline (below 1: faster; the CPU-time ratio, the same way round, is in the note); the
targets ≥ 10x and ≥ 50x faster than the baseline are given in the row's unit, as
baseline / 10 and baseline / 50. ``run(repeat=1)`` is a quick structure check.
"""

from __future__ import annotations

import os
import time
import warnings

import control as ct
import numpy as np
from _rows import print_rows, row
from scipy.integrate import solve_ivp

import periodic_flight as pf

T = 2 * np.pi
CALLS = [0]


def A4(t):
    """A smooth 4-state periodic system (two parametrically coupled oscillators), 3 harmonics."""
    CALLS[0] += 1
    c, s, c2, s3 = np.cos(t), np.sin(t), np.cos(2 * t), np.sin(3 * t)
    return np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-(2.0 + 0.6 * c), -0.1, 0.3 * s, 0.1 * s3],
        [0.0, 0.0, 0.0, 1.0],
        [0.2 * c2, 0.0, -(3.0 + 0.5 * s), -0.05 + 0.02 * c],
    ])


def _best_of(fn, repeat):
    best = cpu = np.inf
    out = None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        best = min(best, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return best, cpu, out


def _load():
    return "load {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def bench_monodromy(repeat=7):
    def baseline(rtol=1e-10, atol=1e-12):
        rhs = lambda t, y: (A4(t) @ y.reshape(4, 4)).ravel()  # noqa: E731
        sol = solve_ivp(rhs, (0, T), np.eye(4).ravel(), method="DOP853", rtol=rtol,
                        atol=atol)
        return sol.y[:, -1].reshape(4, 4)

    reference = baseline(rtol=1e-13, atol=1e-15)  # independent of our method
    CALLS[0] = 0
    baseline()
    calls_base = CALLS[0]
    t_base, c_base, M_base = _best_of(baseline, repeat)
    err = lambda M: np.linalg.norm(M - reference) / np.linalg.norm(reference)  # noqa: E731
    rows = []
    for label, kwargs in (("tol 1e-9", {"tol": 1e-9}), ("default tol 1e-13", {})):
        best = cpu = np.inf
        for _ in range(repeat):
            sys = pf.ltp(A4, period=T)  # fresh, untimed: monodromy(sys) is what is timed
            CALLS[0] = 0
            t0, c0 = time.perf_counter(), time.process_time()
            M_ours = pf.monodromy(sys, **kwargs)
            best = min(best, time.perf_counter() - t0)
            cpu = min(cpu, time.process_time() - c0)
            calls = CALLS[0]
        rows.append(row(
            f"monodromy, 4 states, Python callable (3 harmonics), {label}", best * 1e3, "ms",
            baseline=t_base * 1e3, target=t_base * 1e3 / 10,
            target_note="issue target: ≥ 10x faster than the baseline (target = baseline / 10)",
            note=f"baseline: scipy DOP853 on the variational equation; CPU ratio "
                 f"{cpu / c_base:.3g}; rel. error ours {err(M_ours):.1e}, "
                 f"DOP853 {err(M_base):.1e}; callable calls ours {calls}, DOP853 "
                 f"{calls_base}; {_load()}"))
    return rows


def bench_forced_response(repeat=3):
    B = np.array([[0.0], [1.0], [0.0], [0.5]])
    C = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
    t = np.linspace(0, 20 * T, 2001)
    u = np.sin(0.7 * t) + 0.3 * np.cos(3.1 * t)

    def system():
        return pf.ltp(A4, B, C, period=T, inputs="u", outputs=["y1", "y2"])

    def baseline(rtol=1e-8, atol=1e-10, method="RK45"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", pf.LTPSimulationWarning)
            return ct.input_output_response(
                system(), t, u, np.zeros(4),
                solve_ivp_kwargs=dict(method=method, rtol=rtol, atol=atol)).outputs

    reference = baseline(rtol=1e-12, atol=1e-14, method="DOP853")
    t_base, c_base, y_base = _best_of(baseline, 1)
    CALLS[0] = 0
    pf.forced_response(system(), t, u)
    calls = CALLS[0]
    t_ours, c_ours, y_ours = _best_of(lambda: pf.forced_response(system(), t, u).outputs,
                                      repeat)
    scale = np.max(np.abs(reference))
    err = lambda y: np.max(np.abs(y - reference)) / scale  # noqa: E731
    return row(
        "forced response, 4 states, 20 periods x 2001 points", t_ours * 1e3, "ms",
        baseline=t_base * 1e3, target=t_base * 1e3 / 50,
        target_note="issue target: ≥ 50x faster than the baseline (target = baseline / 50)",
        note=f"baseline: control.input_output_response (RK45, rtol 1e-8); CPU ratio "
             f"{c_ours / c_base:.3g}; max rel. error ours {err(y_ours):.1e}, "
             f"input_output_response {err(y_base):.1e}; callable calls ours {calls}; "
             f"{_load()}")


def run(repeat: int | None = None):
    """Run the LTP benchmarks; return one row per measurement (``repeat``: best of how many)."""
    if repeat is None:
        return [*bench_monodromy(), bench_forced_response()]
    return [*bench_monodromy(repeat), bench_forced_response(repeat)]


if __name__ == "__main__":
    print_rows(run())
