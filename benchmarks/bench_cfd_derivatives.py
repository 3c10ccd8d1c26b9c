"""Benchmarks of the CFD flight adapter's derivative runs (SectionCFD.tabulate).

``run()`` returns rows of ``benchmarks/_rows.py`` (ratio = value / baseline, baselines
measured in the same process; no row has a target):

* ``cfd_tabulate_parallel_s``: wall time of the seven runs of ``tabulate`` (orbit, u±, w±, q±)
  in a ``ProcessPoolExecutor`` over ``os.cpu_count()`` workers; baseline: the same seven runs
  in one process in the same call; ratio = parallel / serial (ideal: 1 / min(7, cores));
* ``cfd_tabulate_cache_hit_s``: the same call again with a warm cache; baseline: the computing
  call (ratio = fraction of the computing time);
* with ``dronefly=True``: the orbit loads of the dronefly held at rest at the quasi-steady trim
  kinematics (α_d = 20°, α_u = 21°, φ̄ = 3°) on the adapter's default grid, until periodic
  (``cfd_dronefly_wingbeat_s`` per wingbeat and ``cfd_dronefly_cycles``, no baseline; and
  ``cfd_dronefly_mean_lift`` = −Z̄_A / weight of the last cycle, baseline the quasi-steady
  value computed in the same process, ratio = CFD / quasi-steady). Long: 100-270 s per
  wingbeat on the shared 2-core machine, 12 cycles (measured: the
  flow does not become periodic, see docs/cfd-flight.rst).

Small grid of the speed-up rows: thickness 0.3, 25 x 48 nodes, far field 5 chords, Re 50,
two cycles per run (the boundary-layer check off): a plumbing benchmark, not a flow result.
Run ``python benchmarks/bench_cfd_derivatives.py [--dronefly]`` (OMP/OPENBLAS_NUM_THREADS=1).
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import tempfile
import time
from concurrent.futures import Future, ProcessPoolExecutor

import casadi as ca
import numpy as np
from _rows import print_rows, row

import periodic_flight.cfd as cfd
from periodic_flight.aero import BetaPlanform, QuasiSteady, WingMotion

PERIOD = 0.01


class _Serial:
    """Executor running each task at once in this process."""

    def submit(self, fn, *args, **kwargs):
        f = Future()
        f.set_result(fn(*args, **kwargs))
        return f


def _wing(nu=1.32e-4):
    def rotation(t):
        s = 2 * math.pi * t / PERIOD
        phi = ca.cos(s)
        a = math.pi / 2 - (math.pi / 2 - math.radians(40)) * ca.tanh(3 * ca.sin(s)) / math.tanh(3)
        y, e_s, n = ca.DM([0, 1, 0]), ca.DM([1, 0, 0]), ca.DM([0, 0, 1])
        xw = ca.cos(phi) * y - ca.sin(phi) * e_s
        zw = ca.cos(a) * (-ca.sin(phi) * y - ca.cos(phi) * e_s) + ca.sin(a) * n
        return ca.horzcat(xw, ca.cross(zw, xw), zw)

    return WingMotion(planform=BetaPlanform(0.01, 0.003, 0.55), hinge=(1e-3, 0.5e-3, 0.5e-3),
                      pitch_axis=0.25, rotation=rotation, period=PERIOD, density=1.25,
                      kinematic_viscosity=nu)


def _small_model(cache):
    return cfd.SectionCFD(grid=cfd.ellipse_grid(thickness=0.3, n_mu=24, n_theta=48, far_field=5),
                          options=cfd.SolverOptions(min_boundary_layer_points=0, record_every=2),
                          cache=cache, max_cycles=2, cycle_tol=1e9, samples=128)


def _tabulate(model, executor):
    phase = np.arange(64) / 64
    delta = {"u": 0.02, "w": 0.02, "q": 1.0}
    t0 = time.perf_counter()
    tab = model.tabulate(_wing(), phase, np.zeros((64, 3)), delta, executor=executor)
    return time.perf_counter() - t0, tab


def _dronefly_rows() -> list[dict]:
    import periodic_flight.flight as fl

    insect = fl.load_insect("dronefly")
    fm = fl.FlightModel(insect, QuasiSteady())
    wing = fm.wing_motion({"alpha_d": math.radians(20), "alpha_u": math.radians(21),
                           "phi_bar": math.radians(3)})
    weight = insect.total_mass * 9.81
    t = np.arange(200) * wing.period / 200
    rest = np.zeros((200, 4))
    with tempfile.TemporaryDirectory() as tmp:
        model = cfd.SectionCFD(cache=tmp, max_cycles=12)
        t0 = time.perf_counter()
        try:
            res = model.section_loads(wing, t, rest)
            status = "periodic"
        except cfd.CFDError:
            # not periodic within max_cycles: the last cycle, from the cache (no new run)
            res = dataclasses.replace(model, cycle_tol=math.inf).section_loads(wing, t, rest)
            status = "NOT periodic"
        wall = time.perf_counter() - t0
    qs = QuasiSteady().loads_numeric(wing, t, rest).mean(axis=0)
    run = model.section_run(wing, np.zeros((model.samples, 3)))
    return [
        row("cfd_dronefly_wingbeat_s", wall / res.cycles, "s",
            note=f"default grid {run.grid.n_mu + 1}x{run.grid.n_theta}, "
                 f"Re {res.reynolds:.0f}; no baseline"),
        row("cfd_dronefly_cycles", res.cycles, "",
            note=f"{status}: last cycle-to-cycle change {res.change:.2g} (tolerance 0.5 %)"),
        row("cfd_dronefly_mean_lift", -res.mean[1] / weight, "W", baseline=-qs[1] / weight,
            note="-mean Z_A / weight of the last cycle, body at rest; baseline: "
                 "QuasiSteady, same kinematics (ratio = CFD / quasi-steady)"),
    ]


def run(*, dronefly: bool = False) -> list[dict]:
    """Measure; return one dict per benchmark."""
    workers = os.cpu_count() or 1
    serial, _ = _tabulate(_small_model(None), _Serial())
    with ProcessPoolExecutor(max_workers=workers) as pool:
        parallel, tab = _tabulate(_small_model(None), pool)
    with tempfile.TemporaryDirectory() as tmp:
        cold, _ = _tabulate(_small_model(tmp), _Serial())
        hot, tab_hot = _tabulate(_small_model(tmp), _Serial())
    assert np.array_equal(tab.orbit_loads, tab_hot.orbit_loads)
    rows = [
        row("cfd_tabulate_parallel_s", parallel, "s", baseline=serial,
            note=f"7 runs, {workers} worker processes; baseline: the same runs serially "
                 "(ratio = parallel / serial)"),
        row("cfd_tabulate_cache_hit_s", hot, "s", baseline=cold,
            note="7 runs read from the cache; baseline: computing them"),
    ]
    if dronefly:
        rows += _dronefly_rows()
    return rows


if __name__ == "__main__":
    print_rows(run(dronefly="--dronefly" in sys.argv))
