"""The ``periodic-flight`` command.

Each area of the package registers its own sub-commands through a small ``register(subparsers)``
function in a private ``_cli`` module, so this file only assembles them.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: Modules that contribute sub-commands; each defines ``register(subparsers)``.
_COMMAND_MODULES = (
    "periodic_flight.flight._cli",
    "periodic_flight.flight._sweep_cli",
    "periodic_flight.cfd._cli",
)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the ``periodic-flight`` command."""
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="periodic-flight",
        description="Floquet (LTP) and averaged (LTI) flight dynamics of hovering insects.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:  # a real missing dependency inside the module
                raise
            continue
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
