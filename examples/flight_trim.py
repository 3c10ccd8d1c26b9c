"""Trim a built-in (or user) insect with the quasi-steady model and plot its hover orbit.

Usage: python examples/flight_trim.py [INSECT] [--out DIR]
"""

import argparse
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from periodic_flight.aero import QuasiSteady  # noqa: E402
from periodic_flight.flight import FlightModel, TrimError, load_insect, trim  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("insect", nargs="?", default="dronefly")
    parser.add_argument("--out", default="out/flight")
    args = parser.parse_args()
    insect = load_insect(args.insect)
    start = time.perf_counter()
    try:
        result = trim(FlightModel(insect, QuasiSteady()))
    except TrimError as exc:
        print(exc)
        return 1
    elapsed = time.perf_counter() - start
    print(result)
    print(f"{'':10s} {'ours':>9s} {'paper':>9s}")
    for name in ("alpha_d", "alpha_u", "phi_bar"):
        paper = insect.paper_trim.get(name)
        paper_txt = f"{math.degrees(paper):8.1f}°" if paper is not None else "      n/a"
        print(f"{name:10s} {result.params_deg[name]:8.2f}° {paper_txt}")
    print(f"mean vertical force {-result.mean_aero[1]:.4f}, weight {result.weight_nd:.4f}; "
          f"trim in {elapsed:.1f} s")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result.plot().figure.savefig(out / f"{insect.name}-orbit.png", dpi=120)
    print(f"figure: {out / (insect.name + '-orbit.png')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
