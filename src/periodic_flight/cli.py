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


def user_errors() -> tuple:
    """The exception classes that mean a user's mistake (bad data, no hover, a bad path).

    The command prints them as one ``error:`` line on stderr with exit status 2; anything
    else is a defect of the package and keeps its traceback.
    """
    from .cfd import CFDError
    from .ltp import TransitionError
    from .shooting import ShootingError

    # ValueError covers InsectDataError, TabulatedDataError, UnicodeDecodeError and bad
    # arguments; OSError a missing file or an output folder that cannot be written
    return (ValueError, OSError, ShootingError, CFDError, TransitionError)


def one_line(exc: BaseException) -> str:
    """``exc``'s message on one line (its hint, if any, after a ``;``)."""
    text = str(exc) if str(exc) else type(exc).__name__
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    return "; ".join(part.strip() for part in text.splitlines() if part.strip())


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status.

    A user's error (:func:`user_errors`) is one ``error:`` line on stderr and status 2.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except user_errors() as exc:
        print(f"error: {one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
