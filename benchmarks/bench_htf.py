"""Benchmark: harmonic transfer function, Floquet diagonal resolvents vs dense Toeplitz solve.

A 4-state, 2-input, 4-output periodic system (random, seeded, first and second harmonics in
A(t)); 21 harmonics (N = 10, blocks n, m in -10..10) at 1000 frequencies. The Toeplitz
reference is run with the smallest padding that matches the Floquet accuracy, on a subset of
the frequencies (its cost per frequency is constant, so the time is scaled to 1000).

Times are the best of several runs, wall clock (``perf_counter``) and CPU
(``process_time``); on a shared machine the CPU-time ratio is the steadier figure. Run as a
script, BLAS is limited to one thread (multithreaded OpenBLAS thrashes on small matrix
products when the cores are shared), unless OPENBLAS_NUM_THREADS is set.

Rows (``benchmarks/_rows.py``): the Floquet method's time, baseline the Toeplitz solve's in
the same process, ratio = Floquet / Toeplitz (below 1: faster), in wall and in CPU time; and
the agreement of the two methods, no baseline, target issue 3's 1e-9.

Run: ``python benchmarks/bench_htf.py``; ``run()`` returns the rows.
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # effective only before numpy loads

import numpy as np  # noqa: E402
from _rows import print_rows, row  # noqa: E402

import periodic_flight as pf  # noqa: E402
from periodic_flight.ltp import harmonic_transfer  # noqa: E402

HARMONICS = 10  # 2N + 1 = 21 harmonics
NFREQ = 1000
TOEPLITZ_SUBSET = 40


def benchmark_system(seed: int = 0):
    """A smooth 4-state, 2-input, 4-output periodic system, period 2π/3."""
    rng = np.random.default_rng(seed)
    n, m, p = 4, 2, 4
    A0 = 0.5 * rng.standard_normal((n, n)) - 1.5 * np.eye(n)
    A1 = 0.6 * rng.standard_normal((n, n))
    A2 = 0.3 * rng.standard_normal((n, n))
    coef = np.zeros((5, n, n), complex)
    coef[2] = A0
    coef[1] = coef[3] = A1 / 2
    coef[4], coef[0] = A2 / 2j, -A2 / 2j
    T = 2 * np.pi / 3
    A = pf.FourierMatrix(coef, T)
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((p, n))
    return pf.ltp(A, B, C, period=T, name="bench")


def _best_time(fn, repeat=5):
    """Best wall-clock and CPU times of ``repeat`` calls (after a warm-up), and the result."""
    out = fn()
    wall = cpu = np.inf
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu, out


def run() -> list[dict]:
    """Time both methods; return the rows."""
    sys = benchmark_system()
    omega = np.logspace(-2, 2, NFREQ)
    # a fresh system each time: the Floquet decomposition (cached on a system) is timed too
    t_floq, c_floq, H = _best_time(lambda: harmonic_transfer(benchmark_system(), omega,
                                                             harmonics=HARMONICS))
    sub = np.linspace(0, NFREQ - 1, TOEPLITZ_SUBSET).astype(int)
    ref = harmonic_transfer(sys, omega[sub], harmonics=HARMONICS, method="toeplitz",
                            padding=40, error_estimate=False).blocks
    scale = np.max(np.abs(ref))
    err_floq = np.max(np.abs(H.blocks[..., sub] - ref)) / scale
    # smallest Toeplitz padding that is as accurate as the Floquet method
    for padding in range(4, 41):
        Ht = harmonic_transfer(sys, omega[sub], harmonics=HARMONICS, method="toeplitz",
                               padding=padding, error_estimate=False)
        err_toep = np.max(np.abs(Ht.blocks - ref)) / scale
        if err_toep <= max(err_floq, 1e-13):
            break
    t_sub, c_sub, _ = _best_time(lambda: harmonic_transfer(
        sys, omega[sub], harmonics=HARMONICS, method="toeplitz", padding=padding,
        error_estimate=False), repeat=3)
    t_toep = t_sub * NFREQ / TOEPLITZ_SUBSET
    c_toep = c_sub * NFREQ / TOEPLITZ_SUBSET
    return [
        row("htf_floquet_4x2x4_N10_1000freq", t_floq, "s", baseline=t_toep,
            note=f"baseline: dense Toeplitz solve, padding {padding} (state harmonics "
                 f"±{HARMONICS + padding}), timed on {TOEPLITZ_SUBSET} frequencies and scaled; "
                 f"relative errors vs padding-40 Toeplitz: floquet {err_floq:.1e}, toeplitz "
                 f"{err_toep:.1e}; floquet includes the Floquet decomposition and its "
                 f"truncation estimate; load {os.getloadavg()[0]:.1f}"),
        row("htf_floquet_4x2x4_N10_1000freq_cpu", c_floq, "s CPU", baseline=c_toep,
            note="the same comparison in CPU time (process_time), steadier on a shared "
                 "machine"),
        row("htf_methods_agreement", float(err_floq), "relative", target=1e-9,
            target_note="issue 3: the two methods agree to ≤ 1e-9",
            note="max |G_floquet - G_toeplitz(padding 40)| / max |G| over all blocks; "
                 "no baseline"),
    ]


if __name__ == "__main__":
    print_rows(run())
