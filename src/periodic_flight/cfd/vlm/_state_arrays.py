r"""A :class:`VLMState` as plain named arrays and a JSON layout (for the run cache).

:func:`state_to_arrays` and :func:`state_from_arrays` write the flow state as named arrays plus
a JSON layout (dataclasses, dicts, tuples, arrays, numbers, None), so a run's final flow lives
in its cache entry (``allow_pickle=False``); an entry whose layout names a class this version
does not know reads as unreadable (the run is recomputed).
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from ._frames import Frames
from ._sheets import Sheet
from ._solver import VLMState

__all__ = ["state_from_arrays", "state_to_arrays"]

_CLASSES = {cls.__name__: cls for cls in (VLMState, Frames, Sheet)}
_LAYOUT = "layout"

def _encode(obj, name: str, out: dict):
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {"dataclass": type(obj).__name__,
                "fields": {f.name: _encode(getattr(obj, f.name), f"{name}.{f.name}", out)
                           for f in dataclasses.fields(obj) if f.init}}
    if obj is None:
        return {"none": True}
    if isinstance(obj, dict):
        return {"dict": {str(k): _encode(v, f"{name}.{k}", out) for k, v in obj.items()}}
    if isinstance(obj, (tuple, list)):
        return {"tuple": [_encode(v, f"{name}.{i}", out) for i, v in enumerate(obj)]}
    if isinstance(obj, (bool, int, float, np.number, np.bool_)):
        kind = ("bool" if isinstance(obj, (bool, np.bool_))
                else "int" if isinstance(obj, (int, np.integer)) else "float")
        out[name] = np.asarray(obj)
        return {"scalar": name, "kind": kind}
    if isinstance(obj, np.ndarray):
        out[name] = np.asarray(obj)
        return {"array": name}
    raise TypeError(f"cannot store a {type(obj).__name__} of the flow state ({name})")


def _decode(layout, arrays):
    if "dataclass" in layout:
        cls = _CLASSES.get(layout["dataclass"])
        if cls is None:
            raise ValueError(f"unknown class {layout['dataclass']!r} in a stored flow state")
        return cls(**{k: _decode(v, arrays) for k, v in layout["fields"].items()})
    if "none" in layout:
        return None
    if "dict" in layout:
        return {k: _decode(v, arrays) for k, v in layout["dict"].items()}
    if "tuple" in layout:
        return tuple(_decode(v, arrays) for v in layout["tuple"])
    if "scalar" in layout:
        return {"bool": bool, "int": int, "float": float}[layout["kind"]](
            arrays[layout["scalar"]].item())
    return np.array(arrays[layout["array"]])


def state_to_arrays(state: VLMState, prefix: str = "state") -> dict[str, np.ndarray]:
    """Named arrays of ``state`` and its layout (``prefix + ".layout"``, a JSON string)."""
    out: dict[str, np.ndarray] = {}
    layout = _encode(state, prefix, out)
    out[f"{prefix}.{_LAYOUT}"] = np.array(json.dumps(layout))
    return out


def state_from_arrays(arrays, prefix: str = "state") -> VLMState | None:
    """The :class:`VLMState` of :func:`state_to_arrays`, or None if it is not in ``arrays``.

    Raises
    ------
    ValueError
        A layout this version cannot read (an unknown class, a missing array).
    """
    key = f"{prefix}.{_LAYOUT}"
    if key not in arrays:
        return None
    try:
        return _decode(json.loads(str(arrays[key])), arrays)
    except (KeyError, TypeError) as exc:
        raise ValueError(f"stored flow state unreadable: {exc}") from exc
