"""Benchmarks of the vortex-lattice solver (``python benchmarks/run.py vlm``).

Rows of ``benchmarks/_rows.py`` (ratio = value / baseline, baselines measured in the same
process; absolute goals in ``target``):

* ``vlm_kernel_ns_per_pair``: the numba Biot–Savart kernel per target-segment pair on a
  dronefly-sized wake (3000 targets x 6000 segments), serial; baseline: the vectorised numpy
  kernel on the same arrays in the same process; ratio = numba / numpy;
* ``vlm_kernel_parallel_ns_per_pair``: the same kernel with numba's threads
  (``parallel=True``); baseline: the serial numba kernel; ratio = threads / serial (below 1:
  the threads pay; the machine's two cores are shared);
* ``vlm_dronefly_wingbeat_1_s``, ``..._4_s``: one wingbeat of the dronefly's held-body hover
  (α_d = 20°, α_u = 21°, φ̄ = 3°) at ``VortexLattice()``'s default resolution, the first from
  rest and the fourth (the wake at its full length); no baseline; target: issue #12's 3 s;
* ``vlm_periodicity_dronefly``, ``..._hawkmoth``: the cycle-to-cycle change of the loads at
  the sixth wingbeat from rest (``benchmarks/vlm_periodicity.py``); no baseline; target:
  issue #12's criterion, a change below 0.1 %.
"""

from __future__ import annotations

import importlib.util
import math
import os
import pathlib
import time

import numpy as np
from _rows import print_rows, row


def _load():
    return f"load {os.getloadavg()[0]:.1f}"


def _kernel_rows():
    from periodic_flight.cfd.vlm import _biot_savart as bs

    rng = np.random.default_rng(0)
    p, s = 3000, 6000
    t = rng.random((p, 3))
    a = rng.random((s, 3))
    b = a + 0.05 * rng.random((s, 3))
    g = rng.random(s)
    args = (*bs._columns(t), *bs._columns(a), *bs._columns(b), g, bs._core4(0.01, s),
            *np.empty((3, p)))

    def best(kernel, n=5):
        kernel(*args)  # compile / load the cache
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            kernel(*args)
            times.append(time.perf_counter() - t0)
        return min(times)

    serial, parallel = best(bs._SUM[False]), best(bs._SUM[True])
    t0 = time.perf_counter()
    bs.induced_velocity_numpy(t, a, b, g, 0.01)
    ref = time.perf_counter() - t0
    return [row("vlm_kernel_ns_per_pair", serial / (p * s) * 1e9, "ns",
                baseline=ref / (p * s) * 1e9,
                note=f"numba (serial); baseline: numpy on the same arrays; {_load()}"),
            row("vlm_kernel_parallel_ns_per_pair", parallel / (p * s) * 1e9, "ns",
                baseline=serial / (p * s) * 1e9,
                note=f"numba threads; baseline: numba serial; {_load()}")]


def _wingbeat_rows():
    from periodic_flight.cfd.vlm import VortexLattice, simulate
    from periodic_flight.cfd.vlm._frames import body_wing_frames
    from periodic_flight.cfd.vlm._hover_case import hover_wing
    from periodic_flight.cfd.vlm._periodic import _slice

    wing = hover_wing()
    model = VortexLattice(cache=None)
    n = model.steps_per_cycle
    rot, om = model.wing_samples(wing)
    t = np.arange(4 * n + 1) * wing.period / n
    idx = np.arange(t.size) % n
    hist = body_wing_frames(t, np.zeros((t.size, 3)), rot[idx], om[idx], wing.hinge)
    problem = model.problem(wing)
    state, times = None, []
    for k in range(4):
        t0 = time.perf_counter()
        state = simulate(problem, _slice(hist, k * n, (k + 1) * n + 1), initial=state).final
        times.append(time.perf_counter() - t0)
    note = f"{model!r}; {_load()}"
    return [row(f"vlm_dronefly_wingbeat_{k + 1}_s", times[k], "s", target=3.0,
                target_note="issue #12: ≤ 3 s a wingbeat", note=note) for k in (0, 3)]


def _periodicity_rows():
    path = pathlib.Path(__file__).with_name("vlm_periodicity.py")
    spec = importlib.util.spec_from_file_location("vlm_periodicity", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    rows = []
    for name in ("dronefly", "hawkmoth"):
        res = mod.periodicity(name)
        change = res["changes"][-1] if "changes" in res else math.inf
        rows.append(row(f"vlm_periodicity_{name}", change, "", target=1e-3,
                        target_note="issue #12: change < 0.1 % within 6 wingbeats",
                        note=f"change at wingbeat 6, "
                             f"{res.get('seconds_per_wingbeat', 0):.2f} s/wingbeat, {_load()}"))
    return rows


def run():
    return _kernel_rows() + _wingbeat_rows() + _periodicity_rows()


if __name__ == "__main__":
    print_rows(run())
