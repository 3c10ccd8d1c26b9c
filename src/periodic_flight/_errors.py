"""The error of bad input from the user: a data file, an option, a path (a private helper).

Imports nothing of the package, so that every subpackage may raise it.
"""

from __future__ import annotations

__all__ = ["UserInputError"]


class UserInputError(ValueError):
    """Bad input from the user, with a message that names the field and the fix.

    Raised by the checks of what a user writes: the insect data files
    (:class:`~periodic_flight.flight.InsectDataError`), the tables of tabulated aerodynamics
    (:class:`~periodic_flight.aero.TabulatedDataError`), the hover files of ``--hover``, the
    fields of a sweep (``--vary``, ``--log``, ``--hold``), the output folders, the names and
    settings of the aerodynamic models, the disturbance cases. A ``ValueError``, so code that
    catches ``ValueError`` keeps working.

    The ``periodic-flight`` command prints it as one ``error:`` line (exit status 2); a plain
    ``ValueError`` that reaches the command is a defect of the package and is shown with its
    traceback (:func:`periodic_flight.cli.main`).

    Examples
    --------
    >>> from periodic_flight import UserInputError
    >>> from periodic_flight.flight import aero_model
    >>> try:
    ...     aero_model("quasi-stedy")
    ... except UserInputError as err:
    ...     print(str(err).split(":")[0])
    aero='quasi-stedy'
    >>> issubclass(UserInputError, ValueError)
    True
    """
