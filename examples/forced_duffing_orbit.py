"""Periodic orbit, Floquet multipliers and the resonance of a forced Duffing oscillator.

    x'' + 0.2 x' + x + x³ = F cos 1.2t,   forcing period T = 2π/1.2.

1. The orbit at F = 0.3 by single shooting (CasADi, Newton), its multipliers (stiff-safe,
   from the segment factors), checked against Liouville's formula |det Ψ| = e^{-0.2 T}.
2. Continuation in the forcing amplitude F through the resonance of the hardening spring:
   going up, the small-amplitude branch ends at a fold (turning point) near F ≈ 0.176; going
   down, the large-amplitude branch ends at another near F ≈ 0.175 — the jump and hysteresis
   of the Duffing resonance. Each continuation stops with a clear message at its fold.

Run: ``python examples/forced_duffing_orbit.py --out out/demo`` (about half a minute); the
figure is saved as ``forced_duffing_orbit.png`` in the output folder.
"""

from __future__ import annotations

import argparse
import pathlib
import time

import matplotlib

matplotlib.use("Agg")
import casadi as ca  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from periodic_flight.shooting import PeriodicOrbitProblem, continue_periodic_orbit  # noqa: E402

OMEGA = 1.2
PERIOD = 2 * np.pi / OMEGA


def duffing(t, x, p):
    """dx/dt of the forced Duffing oscillator, written with CasADi operations."""
    return [x[1], -0.2 * x[1] - x[0] - x[0] ** 3 + p["F"] * ca.cos(OMEGA * t)]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out", help="folder for the figure")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()

    # ---- the orbit at F = 0.3 --------------------------------------------------------
    problem = PeriodicOrbitProblem(duffing, [0.1, 0.0], PERIOD, fixed={"F": 0.3},
                                   integrator="rk", names=["x", "v"])
    orbit = problem.solve()
    print(orbit)
    liouville = np.exp(-0.2 * PERIOD)
    print(f"|det Ψ| from the multipliers {np.prod(np.abs(orbit.multipliers)):.15f}, "
          f"Liouville e^(-0.2T) {liouville:.15f}")

    # ---- continuation in F through the resonance, from both sides -----------------
    up = continue_periodic_orbit(problem, "F", np.linspace(0.02, 0.6, 59), throw=False)
    top = problem.solve([1.5, 0.0], fixed={"F": 0.6})
    down = continue_periodic_orbit(problem, "F", np.linspace(0.6, 0.02, 59), guess=top,
                                   throw=False)
    for branch in (up, down):
        print(f"{len(branch)} orbits; {branch.message or 'complete'}")

    # ---- figure -------------------------------------------------------------------
    fig, (ax_o, ax_b, ax_m) = plt.subplots(1, 3, figsize=(14, 4.2))
    for o, style in ((orbit, "-"), (top, "--")):
        ax_o.plot(o.states[0], o.states[1], style, label=f"F = {o.fixed['F']:g}")
    ax_o.set_xlabel("x")
    ax_o.set_ylabel("x'")
    ax_o.set_title("periodic orbits (phase plane)")
    ax_o.legend()
    for branch, label, ahead in ((up, "F increasing", 1), (down, "F decreasing", -1)):
        # finer steps from the last orbit of the coarse grid up to the fold: the real
        # multiplier that reaches +1 there is seen close to it
        f_last = float(branch.reached[-1])
        fine = continue_periodic_orbit(problem, "F",
                                       np.linspace(f_last, f_last + ahead * 0.01, 101),
                                       guess=branch.orbits[-1], throw=False)
        orbits = list(branch.orbits) + list(fine.orbits[1:])
        reached = np.concatenate([branch.reached, fine.reached[1:]])
        amp = [0.5 * np.ptp(o.states[0]) for o in orbits]
        ax_b.plot(reached, amp, ".-", label=label)
        nu = np.array([o.multipliers for o in orbits])
        # the largest real multiplier; a complex pair counts as none (modulus e^{-0.1T})
        real = np.where(np.abs(nu.imag) < 1e-9, nu.real, -np.inf).max(axis=1)
        line, = ax_m.plot(reached, real, ".-", label=label)
        last = int(np.flatnonzero(np.isfinite(real))[-1])
        ax_m.annotate(f"{real[last]:.2f}", (reached[last], real[last]),
                      textcoords="offset points", xytext=(4, 4), color=line.get_color())
        print(f"{label}: largest real multiplier {real[last]:.3f} at the last orbit "
              f"before the fold (F = {reached[last]:.5f})")
    ax_b.set_xlabel("forcing amplitude F")
    ax_b.set_ylabel("amplitude of x")
    ax_b.set_title("resonance: two branches end at folds")
    ax_b.legend()
    ax_m.axhline(1.0, color="0.6", lw=0.8)
    ax_m.set_xlabel("forcing amplitude F")
    ax_m.set_ylabel("largest real multiplier ν")
    ax_m.set_title("a real multiplier approaches +1 at each fold")
    ax_m.legend()
    fig.tight_layout()
    path = out / "forced_duffing_orbit.png"
    fig.savefig(path, dpi=120)
    print(f"saved {path} in {time.perf_counter() - t_start:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
