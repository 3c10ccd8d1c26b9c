"""Benchmark of the whole pipeline on the vortex lattice (``benchmarks/run.py vlm_pipeline``).

``periodic-flight analyze dronefly --aero vortex-lattice`` as a user runs it (a subprocess,
figures included), on an empty run cache and again from that cache, and the quasi-steady
``analyze dronefly`` in the same minutes as the baseline of the machine's state:

* ``vlm_analyze_dronefly_cold_s``: wall time on an empty cache; no baseline; target issue
  #12's 10 min (600 s);
* ``vlm_analyze_dronefly_cached_s``: wall time from the cache; no baseline; target issue #12's
  30 s;
* ``vlm_analyze_dronefly_peak_rss_gb``: the largest resident memory of the process tree (the
  command and its worker processes together, sampled every 0.2 s); no baseline; target 2 GB;
* ``vlm_analyze_dronefly_cached_over_quasi_steady``: cached wall time; baseline the
  quasi-steady run's in the same process; ratio = cached lattice / quasi-steady (the
  load-independent figure).

Rows of ``benchmarks/_rows.py``: ratio = value / baseline, absolute goals in ``target``.

Each note gives the CPU time (user + system, all processes) and the load from ``uptime``.
"""

from __future__ import annotations

import os
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

from _rows import print_rows, row


def _tree_rss(pid: int) -> int:
    """Resident bytes of ``pid`` and all its descendants (Linux ``/proc``)."""
    children: dict[int, list[int]] = {}
    rss: dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        p = int(entry)
        children.setdefault(int(fields[1]), []).append(p)
        rss[p] = int(fields[21]) * os.sysconf("SC_PAGE_SIZE")
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        total += rss.get(p, 0)
        todo += children.get(p, [])
    return total


def _analyze(args, cache, out) -> dict:
    exe = pathlib.Path(sys.executable).with_name("periodic-flight")
    env = dict(os.environ, PERIODIC_FLIGHT_CACHE=str(cache), MPLBACKEND="Agg",
               OPENBLAS_NUM_THREADS="1")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    proc = subprocess.Popen([str(exe), "analyze", *args, "--quiet", "--out", str(out)],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    peak = 0
    while proc.poll() is None:
        peak = max(peak, _tree_rss(proc.pid))
        time.sleep(0.2)
    wall = time.perf_counter() - t0
    err = proc.stderr.read().decode(errors="replace")
    if proc.returncode:
        raise RuntimeError(f"analyze {' '.join(args)} failed: {err[-2000:]}")
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall": wall, "cpu": cpu, "peak": peak,
            "load": f"load {load0:.1f} → {os.getloadavg()[0]:.1f}"}


def run():
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        qs = _analyze(["dronefly"], tmp / "cache", tmp / "qs")
        cold = _analyze(["dronefly", "--aero", "vortex-lattice"], tmp / "cache", tmp / "cold")
        warm = _analyze(["dronefly", "--aero", "vortex-lattice"], tmp / "cache", tmp / "warm")
    note = "CPU {cpu:.0f} s, {load}"
    peak = max(cold["peak"], warm["peak"]) / 1e9
    return [
        row("vlm_analyze_dronefly_cold_s", cold["wall"], "s", target=600.0,
            target_note="issue #12: ≤ 10 min on an empty cache",
            note="no baseline; " + note.format(**cold)),
        row("vlm_analyze_dronefly_cached_s", warm["wall"], "s", target=30.0,
            target_note="issue #12: ≤ 30 s from the cache",
            note="no baseline; " + note.format(**warm)),
        row("vlm_analyze_dronefly_peak_rss_gb", peak, "GB", target=2.0,
            target_note="memory target: ≤ 2 GB",
            note="process tree, cold and cached runs; no baseline"),
        row("vlm_analyze_dronefly_cached_over_quasi_steady", warm["wall"], "s",
            baseline=qs["wall"],
            note=f"baseline: quasi-steady analyze, {qs['wall']:.0f} s wall, "
                 + note.format(**qs)),
    ]


if __name__ == "__main__":
    print_rows(run())
