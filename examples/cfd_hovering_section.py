"""Flow around a hovering wing section: forces over two strokes and the vorticity field.

A thin ellipse (thickness 0.1) strokes horizontally, x(t) = (A/2) cos(2πft) with A = 2.5
chords and peak speed 1, flips smoothly at stroke reversal (angle of attack 45° mid-stroke),
at Re = 150. Two-dimensional: see docs/cfd.rst for what that leaves out.

    python examples/cfd_hovering_section.py --out out/cfd [--coarse]

Saves ``hovering_forces.png`` (force coefficients over the run) and ``hovering_vorticity.png``
(the vorticity around the section at the end of the run, in the section's own axes).
"""

import argparse
import math
import os

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import periodic_flight.cfd as cfd  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/cfd")
    parser.add_argument("--coarse", action="store_true", help="quick run on a coarse grid")
    parser.add_argument("--cycles", type=int, default=2)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    grid = cfd.ellipse_grid(n_mu=64, n_theta=96) if args.coarse else cfd.ellipse_grid()
    reynolds = 60.0 if args.coarse else 150.0
    motion = cfd.hovering(amplitude=2.5, alpha=math.radians(45))
    period = math.pi * 2.5
    result = cfd.simulate(grid, motion, 1.0 / reynolds, args.cycles * period)
    c = result.coefficients(speed=1.0)
    last = c["t"] >= (args.cycles - 1) * period
    print(result)
    print(f"last cycle: mean vertical force coefficient {c['cy'][last].mean():.3f}")

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(c["t"] / period, c["cy"], label="vertical $C_V$")
    ax.plot(c["t"] / period, c["cx"], label="horizontal $C_H$")
    ax.set_xlabel("t / T")
    ax.set_ylabel("force / (½ρU²c)")
    ax.legend()
    fig.savefig(os.path.join(args.out, "hovering_forces.png"), dpi=120)
    print(f"figure: {os.path.join(args.out, 'hovering_forces.png')}")

    # vorticity at the end of the run, on the body-fitted grid (θ closed for the plot)
    z = np.concatenate([grid.z, grid.z[:, :1]], axis=1)
    w = np.concatenate([result.final.omega, result.final.omega[:, :1]], axis=1)
    fig, ax = plt.subplots(figsize=(7, 5))
    level = np.percentile(np.abs(w), 99)
    mesh = ax.contourf(z.real, z.imag, np.clip(w, -level, level),
                       levels=np.linspace(-level, level, 41), cmap="RdBu_r")
    ax.fill(grid.wall_z.real, grid.wall_z.imag, color="0.3")
    ax.set_xlim(-3, 3)
    ax.set_ylim(-2.5, 2.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x / c (section axes)")
    ax.set_ylabel("y / c")
    ax.set_title(f"vorticity at t = {result.final.t / period:.2f} T, Re = {reynolds:g}")
    fig.colorbar(mesh, ax=ax, label="ω c / U")
    path = os.path.join(args.out, "hovering_vorticity.png")
    fig.savefig(path, dpi=120)
    print(f"figure: {path}")


if __name__ == "__main__":
    main()
