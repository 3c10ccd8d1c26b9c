"""``periodic-flight sweep``: map where the averaged model fails over one or two data fields.

    periodic-flight sweep INSECT --vary PATH=START:STOP:NUM [--vary PATH=...] [--log PATH]
                          [--hold PATH=RULE] [--workers N] [--no-cache] --out DIR

Writes ``sweep.csv``, ``sweep.json`` and the map figures to DIR, the per-point cache to
DIR/cache (a second run with the same settings resumes). A bad specification (an unknown
path, a field that is not a number, NUM < 1, a range that makes the data non-physical) is
reported in one line on stderr with exit status 2, before any work.
"""

from __future__ import annotations

import argparse

from .._errors import UserInputError

__all__ = ["register"]


def _hold(items) -> dict:
    out = {}
    for item in items or ():
        path, sep, rule = item.partition("=")
        if not sep or not rule:
            raise UserInputError(f"--hold {item}: write PATH=RULE (e.g. wing.mass=total)")
        out[path.strip()] = rule.strip()
    return out


def _sweep(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .._staging import check_output_folder
    from ._sweep import sweep

    # bad input raises UserInputError (InsectDataError among them) or FileNotFoundError:
    # one line on stderr, status 2 (periodic_flight.cli.main)
    if args.workers is not None and args.workers < 1:
        raise UserInputError(f"--workers {args.workers}: use 1 or more")
    out = check_output_folder(Path(args.out), what="--out")  # before the (long) sweep
    res = sweep(args.insect, args.vary, aero=args.aero, log=args.log or (),
                hold=_hold(args.hold), nearest=not args.no_nearest, workers=args.workers,
                cache=None if args.no_cache else out / "cache", progress=not args.quiet)
    paths = res.write(out, figures=not args.no_figures)
    print(repr(res))
    for line in res.held:
        print(f"  held: {line}")
    print(f"  time: {res.timing_s['total']:.1f} s ({res.timing_s['computed']} points computed, "
          f"{res.timing_s['cached']} from the cache)")
    print(f"results: {paths['sweep.csv']}")
    return 0


def register(subparsers) -> None:
    """Add ``sweep`` to ``subparsers``."""
    s = subparsers.add_parser(
        "sweep", help="map the averaging error over one or two insect-data fields",
        description="Sweep one or two numeric fields of the insect data (flight-model "
                    "section 14): each point a hover (continued from its neighbour; the "
                    "nearest hover where none exists), its Floquet exponents and both LTI "
                    "models. Writes sweep.csv, sweep.json and map figures.")
    s.add_argument("insect", help="a built-in insect or a TOML file")
    s.add_argument("--vary", action="append", required=True, metavar="PATH=START:STOP:NUM",
                   help="a field by its dotted path, SI units (angles in degrees) or factors "
                        "of the insect's value with a trailing x (wing.mass=0.5x:4x:8); "
                        "once or twice")
    s.add_argument("--log", action="append", metavar="PATH", help="space PATH geometrically")
    s.add_argument("--hold", action="append", metavar="PATH=RULE",
                   help="what is held when PATH varies: wing.mass=body|total, "
                        "kinematics.frequency=weight|mass")
    s.add_argument("--aero", default="quasi-steady", help="a symbolic aerodynamic model "
                                                          "(default quasi-steady)")
    s.add_argument("--out", required=True, help="output folder")
    s.add_argument("--workers", type=int, default=None,
                   help="processes (default: the number of CPUs)")
    s.add_argument("--no-nearest", action="store_true",
                   help="record a point without a standard trim as failed")
    s.add_argument("--no-cache", action="store_true", help="keep no per-point cache")
    s.add_argument("--no-figures", action="store_true", help="write no PNG figures")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.set_defaults(func=_sweep)
