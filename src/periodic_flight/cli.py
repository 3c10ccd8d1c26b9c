"""The ``periodic-flight`` command.

Each area of the package registers its own sub-commands through a small ``register(subparsers)``
function in a private ``_cli`` module, so this file only assembles them.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback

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
    else is a defect of the package: its traceback is shown, then a line asking for a report
    (exit status 1).

    Returns
    -------
    tuple of type
        :class:`~periodic_flight.UserInputError` (bad input: insect data, tables, hover files,
        ``--vary``/``--log``/``--hold``, output folders, model names and settings; its
        subclasses ``InsectDataError`` and ``TabulatedDataError``), the errors of a path the
        user named that cannot be read or written (``FileNotFoundError``,
        ``PermissionError``, ``IsADirectoryError``, ``NotADirectoryError``), and the
        diagnosed failures of the solvers on the user's problem (``ShootingError`` and its
        ``TrimError``: no hover, a time limit; ``CFDError``: a flow that does not become
        periodic; ``TransitionError``). A bare ``ValueError`` is not among them: it is a bug.
    """
    from ._errors import UserInputError
    from .cfd import CFDError
    from .ltp import TransitionError
    from .shooting import ShootingError

    return (UserInputError, FileNotFoundError, PermissionError, IsADirectoryError,
            NotADirectoryError, ShootingError, CFDError, TransitionError)


#: The line after the traceback of an error that is not the user's.
INTERNAL_ERROR = ("internal error: this is a bug in periodic_flight {version}, not a problem "
                  "with your input; please report it with the traceback above and the command "
                  "line")


def one_line(exc: BaseException) -> str:
    """``exc``'s message on one line (its hint, if any, after a ``;``)."""
    text = str(exc) if str(exc) else type(exc).__name__
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    return "; ".join(part.strip() for part in text.splitlines() if part.strip())


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status.

    A user's error (:func:`user_errors`) is one ``error:`` line on stderr and status 2; any
    other exception is a defect of the package: its traceback and a line asking for a
    report (:data:`INTERNAL_ERROR`) on stderr, status 1.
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
    except Exception:
        from . import __version__

        traceback.print_exc(file=sys.stderr)
        print(INTERNAL_ERROR.format(version=__version__), file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
