"""Benchmarks of the CFD wing-section solver.

``run()`` returns rows of ``benchmarks/_rows.py`` (ratio = value / baseline, baselines
measured in the same process; absolute goals in ``target``):

* ``cfd_step_ns_per_point``: cost of one time step (Poisson solve, convection, ADI diffusion,
  boundary values, loads every fifth step as ``simulate`` records them) per grid point on the
  default 97 × 128 ellipse grid, hovering at Re 150; baseline: the same step of the first
  implementation (commit ``f572ba7``, read from git into a temporary package) timed in the
  same process, interleaved, best of several rounds; ratio = new / old (below 1: faster);
* ``cfd_step_bandwidth_bound_ns_per_point``: what the step would cost if it did nothing but
  move its bytes: :data:`STEP_BYTES_PER_POINT` (8-byte reads and writes per grid point, counted
  from the code of one step, see below) divided by the bandwidth of ``np.copyto`` on arrays of
  the grid's size (they stay in cache, as the step's arrays do) measured in the same process;
  baseline: the measured (lagged) step above; ratio = bound / measured step (the fraction of
  streaming speed the step reaches; the rest is Python overhead of ~150 numpy and LAPACK
  calls, the serial recurrences of the tridiagonal solves, the FFT arithmetic);
* ``cfd_copy_bandwidth_GBps``: the copy bandwidth itself, in cache; baseline: a 64 MB copy
  (main memory); ratio = in cache / main memory;
* ``cfd_step_implicit_ns_per_point``: the default step (no-slip at the new time level);
  baseline: the lagged step above; ratio = the extra cost per step;
* ``cfd_hover_cycle_s``: wall time of one hovering wingbeat (Re 150, ``simulate`` as the
  ``convergence`` case runs it) on the default grid; no baseline; target: issue 5's 20 s;
* ``cfd_dronefly_wingbeat_s``: the first wingbeat of the dronefly's r₂ section (Re 782) on
  ``SectionCFD``'s default grid, implicit wall coupling; baseline: the lagged coupling in the
  same process (ratio = implicit / lagged, below 1: faster); target: issue 5's 20 s.

Run ``python benchmarks/bench_cfd.py [--quick]`` (OPENBLAS_NUM_THREADS=1 on shared machines;
``--quick``: the step rows only, one round of 20 steps, a structure check rather than a
measurement).
"""

from __future__ import annotations

import importlib
import math
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
from _rows import print_rows, row

import periodic_flight.cfd as cfd

#: 8-byte array reads + writes per grid point in one step, counted from the code (operands
#: and result of every full-grid numpy operation, LAPACK solves as read + write of the
#: right-hand side and the factors): frame stream function and ψ_r 17, fused convection /
#: diffusion / sponge 110, Adams–Bashforth and dt 12, θ solve 12, transposes, μ solve and
#: update 15, sponge circulation 2, Poisson (source, FFTs, mode transposes, solve) 20.
STEP_BYTES_PER_POINT = 8 * 188

BASELINE_COMMIT = "f572ba7"


def _copy_bandwidth(n: int, repeat: int) -> float:
    """Bytes per second of ``np.copyto`` of ``n`` doubles (8 bytes read + 8 written each)."""
    a = np.random.default_rng(0).random(n)
    b = np.empty(n)
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(repeat):
            np.copyto(b, a)
        best = min(best, (time.perf_counter() - t0) / repeat)
    return 16.0 * n / best


def _baseline_module():
    """The solver package of commit BASELINE_COMMIT, imported under another name, or None."""
    root = pathlib.Path(__file__).resolve().parent.parent
    sub = "src/periodic_flight/cfd"
    try:
        names = subprocess.run(
            ["git", "ls-tree", "--name-only", BASELINE_COMMIT, sub + "/"],
            cwd=root,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.split()
        tmp = pathlib.Path(tempfile.mkdtemp(prefix="cfd_baseline_"))
        pkg = tmp / "_cfd_baseline"
        pkg.mkdir()
        for name in names:
            text = subprocess.run(
                ["git", "show", f"{BASELINE_COMMIT}:{name}"],
                cwd=root,
                capture_output=True,
                text=True,
                check=True,
            ).stdout
            (pkg / pathlib.Path(name).name).write_text(text)
    except (OSError, subprocess.CalledProcessError):
        return None
    sys.path.insert(0, str(tmp))
    try:
        return importlib.import_module("_cfd_baseline")
    finally:
        sys.path.remove(str(tmp))


def _stepper(mod, nu: float, **kwargs):
    grid = mod.ellipse_grid()
    motion = mod.hovering()
    step = mod.make_step(grid, motion, nu, **kwargs)
    state = mod.initial_state(grid, motion)
    for _ in range(20):  # warm up the factorisations
        state = step(state)
    return grid, step, state


def _time_steps(mod, grid, step, state, nu: float, steps: int) -> float:
    t0 = time.perf_counter()
    for k in range(steps):
        state = step(state)
        if k % 5 == 0:
            mod.surface_loads(grid, state.omega, state.frame, nu)
    return (time.perf_counter() - t0) / steps


def run(*, cycle: bool = True, dronefly: bool = True, rounds: int = 3,
        steps: int = 300) -> list[dict]:
    """Measure the solver; return one dict per benchmark."""
    nu = 1.0 / 150.0
    # the baseline commit lags the wall vorticity: compare the same step
    grid, step, state = _stepper(cfd, nu, wall_coupling="lagged")
    implicit_setup = _stepper(cfd, nu)
    points = grid.shape[0] * grid.shape[1]
    old = _baseline_module()
    old_setup = None if old is None else _stepper(old, nu)
    new_t, old_t, imp_t = math.inf, math.inf, math.inf
    for _ in range(rounds):  # interleaved, so that the load of a shared machine hits both
        new_t = min(new_t, _time_steps(cfd, grid, step, state, nu, steps))
        imp_t = min(imp_t, _time_steps(cfd, *implicit_setup, nu, steps))
        if old_setup is not None:
            old_t = min(old_t, _time_steps(old, *old_setup, nu, steps))
    new_ns = new_t / points * 1e9
    old_ns = old_t / points * 1e9 if old is not None else None
    bw_cache = _copy_bandwidth(points, 2000)
    bw_dram = _copy_bandwidth(8 * 1024 * 1024, 5)
    bound_ns = STEP_BYTES_PER_POINT / bw_cache * 1e9
    out = [
        row("cfd_step_ns_per_point", new_ns, "ns", baseline=old_ns,
            note=f"default ellipse grid {grid.shape[0]}x{grid.shape[1]}, "
                 f"{new_t * 1e3:.3f} ms a step (lagged wall vorticity, as the baseline); "
                 f"baseline: commit {BASELINE_COMMIT} in the same process (ratio = new / old)"),
        row("cfd_step_implicit_ns_per_point", imp_t / points * 1e9, "ns", baseline=new_ns,
            note="the default step (no-slip at the new time level: one more Poisson solve "
                 "and the influence-matrix solve); baseline: the lagged step"),
        row("cfd_step_bandwidth_bound_ns_per_point", bound_ns, "ns", baseline=new_ns,
            note=f"{STEP_BYTES_PER_POINT} B per point per step / in-cache copy bandwidth; "
                 "baseline: the measured lagged step (ratio = bound / step)"),
        row("cfd_copy_bandwidth_GBps", bw_cache / 1e9, "GB/s", baseline=bw_dram / 1e9,
            note=f"np.copyto of {points} doubles (in cache); baseline: 64 MB (main memory)"),
    ]
    if cycle:
        motion = cfd.hovering()
        period = math.pi * 2.5
        t0 = time.perf_counter()
        res = cfd.simulate(grid, motion, nu, period, options=cfd.SolverOptions(record_every=5))
        wall = time.perf_counter() - t0
        out.append(row("cfd_hover_cycle_s", wall, "s", target=20.0,
                       target_note="issue 5: ≤ 20 s for one wingbeat",
                       note=f"one hovering cycle, Re 150, {res.steps} steps; no baseline"))
    if dronefly:
        out.append(_dronefly_wingbeat())
    return out


def _dronefly_wingbeat() -> dict:
    """One dronefly wingbeat of ``SectionCFD``'s default run, implicit against lagged coupling."""
    import periodic_flight.flight as fl
    from periodic_flight.aero import QuasiSteady

    wing = fl.FlightModel(fl.load_insect("dronefly"), QuasiSteady()).wing_motion(
        {"alpha_d": math.radians(32.0), "alpha_u": math.radians(32.0),
         "phi_bar": math.radians(3.0)})
    model = cfd.SectionCFD(cache=None)
    run = model.section_run(wing, np.zeros((model.samples, 3)))
    motion, period = run.kinematics.motion(), run.kinematics.period
    times, steps = {}, {}
    for coupling in ("implicit", "lagged"):
        opts = cfd.SolverOptions(wall_coupling=coupling)
        t0 = time.perf_counter()
        res = cfd.simulate(run.grid, motion, run.nu, period, moment_point=motion.pivot,
                           options=opts)
        times[coupling], steps[coupling] = time.perf_counter() - t0, res.steps
    g = run.grid
    return row(
        "cfd_dronefly_wingbeat_s", times["implicit"], "s", baseline=times["lagged"],
        target=20.0, target_note="issue 5: ≤ 20 s for one wingbeat",
        note=f"first wingbeat from rest, alpha 32 deg, Re {1 / run.nu:.0f}, SectionCFD "
             f"default grid {g.shape[0]}x{g.shape[1]}: {steps['implicit']} steps against "
             f"{steps['lagged']} with the lagged wall vorticity (baseline, same process; "
             "ratio = implicit / lagged)")


if __name__ == "__main__":
    if "--quick" in sys.argv:
        print_rows(run(cycle=False, dronefly=False, rounds=1, steps=20))
    else:
        print_rows(run())
