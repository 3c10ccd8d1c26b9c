"""Every validation case of both flow solvers, by name (``periodic-flight cfd validate``).

The 2D section cases live in the section solver (:mod:`._solver._validate`), the 3D
vortex-lattice cases in :mod:`.vlm._validation`; this module only puts the two lists together,
so that neither solver layer imports the other.
"""

from __future__ import annotations

from ._solver._validate import _CASE_FUNCS as _SECTION_CASES
from ._solver._validate import validate as _validate
from .vlm._validation import CASES as _VLM_CASES

__all__ = ["CASES", "validate"]

#: Names of every validation case: the 2D section solver's, then the vortex lattice's.
CASES = tuple(_SECTION_CASES) + tuple(_VLM_CASES)


def validate(case: str, *, json: str | None = None, figure: str | None = None, verbose=True):
    """Run a validation case (one of :data:`CASES`, or ``'all'``) on its default resolution.

    Parameters
    ----------
    case : str
        One of :data:`CASES`, or ``'all'``.
    json : str or None
        JSON file for the measured values (for ``'all'``: one file, keyed by case name).
    figure : str or None
        PNG figure path (for ``'all'``: a directory); the vortex-lattice cases draw none.
    verbose : bool
        Print the table of each case.

    Returns
    -------
    ValidationResult, or list of ValidationResult for ``'all'``.

    Notes
    -----
    Accepted ranges: the 2D section cases as in aerodynamics §2 (see
    :func:`periodic_flight.cfd._solver._validate.validate`); the vortex-lattice cases as in
    aerodynamics §2b and ``docs/vortex-lattice.rst``.
    """
    # merged at call time: both lists are the solvers' own (mutable, e.g. in tests) mappings
    funcs = {**_SECTION_CASES, **_VLM_CASES}
    return _validate(case, json=json, figure=figure, verbose=verbose, cases=funcs)
