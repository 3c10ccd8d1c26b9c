"""Speed of a sweep (issue 14): one point cold and warm, and a grid on 1 and on 2 workers.

    python benchmarks/bench_sweep.py [--size 12] [--workers 2]

Rows: a dronefly point cold (a fresh model, the held-body first guess: trim, LTP model,
Floquet, averaged model, cycle mean of A(t)) and warm (the next point, continued from its
neighbour), targets 5 s and 2 s; an N × N dronefly sweep (wing mass 1-5 ×, frequency at
constant weight* 0.5-1 ×, both geometric, no nearest hover) on ``--workers`` processes, target
10 min for 12 × 12 on 2 cores, and the same grid's first two rows on 1 and on 2 workers in this
process (the speed-up). Report the machine's load (``uptime``) beside the numbers.

Rows (``benchmarks/_rows.py``): the points and the N × N grid have no same-process baseline
(``baseline`` None) and issue 14's goals as ``target`` (the grid's only for 12 × 12 on 2
workers); the 2-row sweep on 2 workers has the 1-worker run as its baseline, ratio = 2 workers
/ 1 worker (below 1: faster).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

from _rows import print_rows, row

from periodic_flight.aero import QuasiSteady
from periodic_flight.flight import load_insect, sweep
from periodic_flight.flight._sweep_grid import axis, point_insect
from periodic_flight.flight._sweep_point import analyse_point

VARY = ("wing.mass=1x:5x:{n}", "kinematics.frequency=0.5x:1x:{n}")
LOG = ("wing.mass", "kinematics.frequency")


def point_rows() -> list[dict]:
    """A cold and a warm (continued) dronefly point, in this process."""
    ins = load_insect("dronefly")
    ax = axis("wing.mass=1x:1.1x:2", ins)
    t0 = time.perf_counter()
    first = analyse_point(point_insect(ins, [ax], [ax.values[0]]), QuasiSteady())
    t1 = time.perf_counter()
    analyse_point(point_insect(ins, [ax], [ax.values[1]]), QuasiSteady(),
                  (first["x0"], first["params"]))
    t2 = time.perf_counter()
    return [row("sweep point, dronefly, cold", t1 - t0, "s", target=5.0,
                target_note="issue 14: ≤ 5 s", note="no baseline"),
            row("sweep point, dronefly, warm (continued)", t2 - t1, "s", target=2.0,
                target_note="issue 14: ≤ 2 s", note="no baseline")]


def grid_rows(size: int, workers: int) -> list[dict]:
    """An N × N sweep on ``workers`` processes, and two rows on 1 and on 2 workers."""
    vary = [v.format(n=size) for v in VARY]
    rows = []
    times = {}
    for w in (1, 2):
        with tempfile.TemporaryDirectory() as cache:
            t0 = time.perf_counter()
            sweep("dronefly", [VARY[0].format(n=2), VARY[1].format(n=size)], log=LOG,
                  nearest=False, workers=w, cache=cache, progress=False)
            times[w] = time.perf_counter() - t0
    rows.append(row(f"sweep 2 × {size} dronefly, 2 workers vs 1", times[2], "s",
                    baseline=times[1],
                    note=f"baseline: the same sweep on 1 worker ({times[1]:.0f} s)"))
    with tempfile.TemporaryDirectory() as cache:
        t0 = time.perf_counter()
        res = sweep("dronefly", vary, log=LOG, nearest=False, workers=workers, cache=cache,
                    progress=False)
        total = time.perf_counter() - t0
    issue = (size, workers) == (12, 2)
    rows.append(row(f"sweep {size} × {size} dronefly, {workers} workers", total, "s",
                    target=600.0 if issue else None,
                    target_note="issue 14: ≤ 10 min for 12 × 12 on 2 cores" if issue else None,
                    note=f"no baseline; {res!r}"))
    return rows


def run(size: int = 12, workers: int = 2) -> list[dict]:
    """All rows (``benchmarks/run.py`` calls this)."""
    return point_rows() + grid_rows(size, workers)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=int, default=12)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--points-only", action="store_true")
    args = p.parse_args()
    print("load:", os.getloadavg())
    rows = point_rows() if args.points_only else run(args.size, args.workers)
    print_rows(rows)
    print("load:", os.getloadavg())
