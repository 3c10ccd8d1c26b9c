"""Read-only results: arrays and nested mappings that cannot be changed in place.

Results are frozen dataclasses; their array fields are read-only copies (:func:`frozen_array`)
and their nested dictionaries read-only views (:func:`frozen_mapping`), so that a result
handed to a user cannot be changed behind the back of another. :func:`thawed` gives the
JSON-ready copy back.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

__all__ = ["freeze_fields", "frozen_array", "frozen_mapping", "thawed"]


def frozen_array(a, dtype=float) -> np.ndarray:
    """A read-only copy of ``a`` as an array of ``dtype`` (``None``: keep the type)."""
    out = np.array(a, dtype=dtype)
    out.setflags(write=False)
    return out


def freeze_fields(obj, names, dtype=float) -> None:
    """Replace the array fields ``names`` of a frozen dataclass by read-only copies."""
    for name in names:
        object.__setattr__(obj, name, frozen_array(getattr(obj, name), dtype))


def frozen_mapping(obj):
    """A read-only view of nested mappings (lists and tuples become tuples).

    Examples
    --------
    >>> m = frozen_mapping({"gap": {"u": [1.0, 2.0]}})
    >>> m["gap"]["u"]
    (1.0, 2.0)
    >>> thawed(m)
    {'gap': {'u': [1.0, 2.0]}}
    """
    if isinstance(obj, Mapping):
        return MappingProxyType({k: frozen_mapping(v) for k, v in obj.items()})
    if isinstance(obj, (list, tuple)):
        return tuple(frozen_mapping(v) for v in obj)
    return obj


def thawed(obj):
    """A plain (JSON-ready) copy of a :func:`frozen_mapping`: dicts and lists."""
    if isinstance(obj, Mapping):
        return {k: thawed(v) for k, v in obj.items()}
    if isinstance(obj, tuple):
        return [thawed(v) for v in obj]
    return obj
