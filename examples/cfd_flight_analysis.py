"""Complete hover analysis with CFD loads: trim, Floquet, averaged model, coupled disturbances.

The 2D section flow of ``periodic_flight.cfd.SectionCFD`` at the dronefly's Re 782 never
becomes periodic (docs/cfd-flight.rst), so this example runs the whole CFD pipeline on the
methods-demonstration insect ``examples/dronefly-re100.toml``: the dronefly in a fluid 7.82
times more viscous than air, Re 100, where the section flow becomes periodic at large enough
angles of attack. The defect-correction trim is seeded by a held-body run at 32° (at the
quasi-steady hover, 20°, the Re-100 section flow is not periodic either).

Every flow run is cached (``$PERIODIC_FLIGHT_CACHE`` or ``~/.cache/periodic_flight/cfd``): an
interrupted run resumes where it stopped. Cold, on 2 cores, it takes about an hour.

    python examples/cfd_flight_analysis.py [--insect FILE] [--out DIR] [--cases a,b,c,d]
"""

import argparse
import math
import os

import matplotlib

matplotlib.use("Agg")

import periodic_flight.cfd as cfd  # noqa: E402
import periodic_flight.flight as fl  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--insect", default=os.path.join(HERE, "dronefly-re100.toml"))
    parser.add_argument("--out", default="out/cfd-analysis")
    parser.add_argument("--cases", default="a,b,c,d", help="disturbance cases ('' for none)")
    parser.add_argument("--start", default="32,32,3",
                        help="alpha_d,alpha_u,phi_bar (deg) of the held-body seed run")
    parser.add_argument("--max-cycles", type=int, default=40)
    args = parser.parse_args()

    start = dict(zip(("alpha_d", "alpha_u", "phi_bar"),
                     (math.radians(float(v)) for v in args.start.split(","))))
    aero = cfd.SectionCFD(max_cycles=args.max_cycles, progress=True)
    model = fl.FlightModel(fl.load_insect(args.insect), aero)
    an = fl.analyze(model, options=fl.NumericOptions(start=start), nearest=False,
                    disturbances=tuple(c for c in args.cases.split(",") if c),
                    progress=lambda msg: print(f"... {msg}", flush=True))
    paths = an.write(args.out)
    print(an.stability)
    print(f"trim: {an.trim!r}")
    print(f"written: {', '.join(sorted(str(p) for p in paths.values()))}")


if __name__ == "__main__":
    main()
