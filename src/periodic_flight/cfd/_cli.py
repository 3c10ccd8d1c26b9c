"""``periodic-flight cfd ...`` sub-commands.

``periodic-flight cfd validate CASE [--json FILE] [--out DIR]`` runs a validation case of the
flow solver (see :func:`periodic_flight.cfd.validate`); the exit status is 0 when every check
passes and 1 otherwise.
"""

from __future__ import annotations

import argparse
import os

__all__ = ["register"]


def _validate(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from ._validation import validate

    figure = None
    if args.out is not None:
        from .._staging import check_output_folder

        check_output_folder(args.out, what="--out")  # a file there: the user's error, now
        os.makedirs(args.out, exist_ok=True)
        figure = args.out if args.case == "all" else os.path.join(args.out, f"{args.case}.png")
    result = validate(args.case, json=args.json, figure=figure)
    results = result if isinstance(result, list) else [result]
    return 0 if all(r.passed for r in results) else 1


def register(subparsers) -> None:
    """Add the ``cfd`` command and its sub-commands to ``subparsers``."""
    from ._validation import CASES

    cfd = subparsers.add_parser(
        "cfd", help="compact flow solvers: 2D Navier-Stokes section, 3D vortex lattice")
    sub = cfd.add_subparsers(dest="cfd_command", metavar="SUBCOMMAND")
    val = sub.add_parser(
        "validate",
        help="run a validation case against published values",
        description="Run a validation case of the CFD solver; print ours, reference, pass.",
    )
    val.add_argument(
        "case", choices=(*CASES, "all"), metavar="CASE", help=f"one of {', '.join(CASES)}, all"
    )
    val.add_argument("--json", metavar="FILE", default=None, help="write the numbers as JSON")
    val.add_argument("--out", metavar="DIR", default=None, help="directory for the figures")
    val.set_defaults(func=_validate)
    cfd.set_defaults(func=lambda args: (cfd.print_help(), 2)[1])
