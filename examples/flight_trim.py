"""Trim a built-in (or user) insect with the quasi-steady model and plot its hover orbit.

Usage: python examples/flight_trim.py [INSECT] [--out DIR] [--no-nearest]

When the model cannot carry the weight with the measured kinematics (the quasi-steady
hawkmoth carries about 99.7 %), the standard trim does not exist: the example says so and
uses the nearest hover, the smallest change of the stroke amplitude that makes it exist
(``--no-nearest``: stop there instead, with status 1).
"""

import argparse
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from periodic_flight.aero import QuasiSteady  # noqa: E402
from periodic_flight.flight import (  # noqa: E402
    FlightModel,
    TrimError,
    load_insect,
    nearest_hover,
    trim,
)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("insect", nargs="?", default="dronefly")
    parser.add_argument("--out", default="out/flight")
    parser.add_argument("--no-nearest", action="store_true",
                        help="stop (status 1) when the standard trim does not exist")
    args = parser.parse_args()
    insect = load_insect(args.insect)
    model = FlightModel(insect, QuasiSteady())
    start = time.perf_counter()
    try:
        result = trim(model)
    except TrimError as exc:
        print(f"standard trim: {exc.message}")
        if args.no_nearest or exc.max_weight_fraction is None \
                or not exc.max_weight_fraction < 1:
            print(f"hint: {exc.hint}")
            return 1
        print("using the nearest hover instead (the smallest change of the stroke "
              "amplitude for which the trim exists; flight-model §8) ...")
        result = nearest_hover(model)
        print(result.nearest.describe())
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
