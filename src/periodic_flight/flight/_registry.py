"""Aerodynamic models by name: what ``analyze(aero="...")`` and ``--aero`` accept.

Each entry maps a model's declared ``name`` to ``"module:attribute"`` of its class (any callable
that takes the model's options as keywords), imported on first use. A new model adds one line.
"""

from __future__ import annotations

import importlib
from types import MappingProxyType

from .._errors import UserInputError
from ..aero import AeroModel

__all__ = ["AERO_MODELS", "aero_model"]

#: name → "module:attribute" of the class; ``AERO_MODELS[m.name]`` builds ``m``'s class.
AERO_MODELS = MappingProxyType({
    "quasi-steady": "periodic_flight.aero:QuasiSteady",
    "cfd": "periodic_flight.cfd:SectionCFD",
    "vortex-lattice": "periodic_flight.cfd:VortexLattice",
})


def aero_model(aero=None, **options) -> AeroModel:
    """The aerodynamic model named ``aero`` (``None``: quasi-steady), or ``aero`` itself.

    Parameters
    ----------
    aero : str, AeroModel or None
        A name of :data:`AERO_MODELS`, or a model (returned as it is; then no ``options``).
    **options
        Keywords of the named model's class (e.g. ``cycle_tol`` of ``"cfd"``).

    Raises
    ------
    UserInputError
        An unknown name (a ``ValueError``).

    Examples
    --------
    >>> from periodic_flight.flight import aero_model
    >>> aero_model("quasi-steady").name
    'quasi-steady'
    """
    if isinstance(aero, AeroModel):
        if options:
            raise UserInputError(f"options {sorted(options)} are for a named model, not for the "
                             f"instance {aero!r}")
        return aero
    name = "quasi-steady" if aero is None else aero
    if name not in AERO_MODELS:
        raise UserInputError(f"aero={aero!r}: use one of {tuple(AERO_MODELS)} or an AeroModel "
                         "instance")
    module, attribute = AERO_MODELS[name].split(":")
    return getattr(importlib.import_module(module), attribute)(**options)
