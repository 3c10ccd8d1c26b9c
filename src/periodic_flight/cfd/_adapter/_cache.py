"""On-disk cache of section-flow runs: content keys, atomic checksummed entries, resumable state.

A run is determined by the section kinematics samples, the grid, the solver options, the
thickness, the viscosity and the solver itself; its key is

    key = sha256(canonical encoding of those inputs, SOLVER_VERSION),

so that any change of an input, or a new solver version, gives a new entry. An entry is one
``.npz`` file of arrays, written to a temporary file in the same directory and moved into place
with :func:`os.replace` (atomic on POSIX and Windows), carrying a sha256 checksum of its arrays.
An entry that cannot be read or whose checksum does not match (a partial or corrupt file) is
reported with a :class:`CacheWarning` and treated as missing, so the run is recomputed. Entries
hold the final :class:`FlowState` of the last completed cycle, so a run interrupted between
cycles, or asked later for a tighter tolerance, continues from there.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import io
import json
import os
import tempfile
import warnings
import zipfile
from pathlib import Path

import numpy as np

from .._solver._motion import FrameState
from .._solver._stepping import FlowState

__all__ = ["SOLVER_VERSION", "CacheWarning", "RunCache", "default_cache_dir", "run_key"]

#: Version of the solver and of the section driver; bump it when either changes results, so
#: that old cache entries are no longer used.
SOLVER_VERSION = "section-3"  # 2: no-slip at the new level; 3: runs land on t_end

_ENV = "PERIODIC_FLIGHT_CACHE"
_CHECKSUM = "__checksum__"


class CacheWarning(UserWarning):
    """A cache entry was unreadable or corrupt and is recomputed."""


def default_cache_dir() -> Path:
    """``$PERIODIC_FLIGHT_CACHE`` if set, else ``~/.cache/periodic_flight/cfd``."""
    env = os.environ.get(_ENV)
    return Path(env).expanduser() if env else Path.home() / ".cache" / "periodic_flight" / "cfd"


def _canonical(obj):
    if isinstance(obj, np.ndarray):
        a = np.ascontiguousarray(obj)
        return ["array", a.dtype.str, list(a.shape), hashlib.sha256(a.tobytes()).hexdigest()]
    if isinstance(obj, enum.Enum):
        return f"{type(obj).__name__}.{obj.name}"
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return [type(obj).__name__, {f.name: _canonical(getattr(obj, f.name))
                                     for f in dataclasses.fields(obj) if f.init}]
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in sorted(obj.items())}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)) or obj is None or isinstance(obj, str):
        return obj if not isinstance(obj, np.bool_) else bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj).hex()
    if isinstance(obj, (complex, np.complexfloating)):
        return [float(obj.real).hex(), float(obj.imag).hex()]
    raise TypeError(f"cannot key a run on a {type(obj).__name__}")


def run_key(inputs: dict) -> str:
    """sha256 hex digest of everything that determines a run, plus :data:`SOLVER_VERSION`.

    Parameters
    ----------
    inputs : dict
        Arrays, numbers, strings, enums and dataclasses (by their init fields).

    Returns
    -------
    str
        64 hex digits.
    """
    text = json.dumps({"solver": SOLVER_VERSION, "inputs": _canonical(inputs)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


# -- FlowState <-> arrays -------------------------------------------------------------------------
def _flatten(obj, prefix: str, out: dict) -> None:
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        key = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(value):
            _flatten(value, key + ".", out)
        elif value is None:
            out[key + ":none"] = np.zeros(0)
        else:
            out[key] = np.asarray(value)


def _unflatten(cls, prefix: str, arrays) -> object:
    kwargs = {}
    for f in dataclasses.fields(cls):
        key = f"{prefix}{f.name}"
        if f.name == "frame":
            kwargs[f.name] = _unflatten(FrameState, key + ".", arrays)
        elif key + ":none" in arrays:
            kwargs[f.name] = None
        else:
            a = arrays[key]  # KeyError if the class gained a field: the entry is stale
            kwargs[f.name] = a.item() if a.ndim == 0 else np.array(a)
    return cls(**kwargs)


def state_to_arrays(state: FlowState, prefix: str = "state.") -> dict[str, np.ndarray]:
    """Flatten a :class:`FlowState` (and its :class:`FrameState`) into named arrays."""
    out: dict[str, np.ndarray] = {}
    _flatten(state, prefix, out)
    return out


def state_from_arrays(arrays, prefix: str = "state.") -> FlowState:
    """Rebuild the :class:`FlowState` written by :func:`state_to_arrays`."""
    return _unflatten(FlowState, prefix, arrays)


class RunCache:
    """A directory of run entries.

    Parameters
    ----------
    directory : path-like or None
        Where entries live; ``None``: :func:`default_cache_dir`. Created on first write.
    """

    def __init__(self, directory=None):
        self.directory = Path(directory) if directory is not None else default_cache_dir()

    def __repr__(self) -> str:
        return f"RunCache({str(self.directory)!r})"

    def path(self, key: str) -> Path:
        """File of the entry ``key``."""
        return self.directory / f"{key}.npz"

    def load(self, key: str) -> dict[str, np.ndarray] | None:
        """Arrays of entry ``key``: ``None`` if absent, or corrupt (with a CacheWarning)."""
        path = self.path(key)
        if not path.exists():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {name: np.array(data[name]) for name in data.files}
            stored = str(arrays.pop(_CHECKSUM))
            if stored != _checksum(arrays):
                raise ValueError("checksum mismatch")
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            warnings.warn(f"cache entry {path} is unreadable ({exc}); recomputing the run",
                          CacheWarning, stacklevel=2)
            return None
        return arrays

    def store(self, key: str, arrays: dict[str, np.ndarray]) -> Path:
        """Write entry ``key`` atomically (temporary file, fsync, :func:`os.replace`)."""
        arrays = {name: np.asarray(a) for name, a in arrays.items()}
        if _CHECKSUM in arrays:
            raise ValueError(f"array name {_CHECKSUM!r} is reserved")
        buffer = io.BytesIO()
        np.savez(buffer, **arrays, **{_CHECKSUM: np.array(_checksum(arrays))})
        self.directory.mkdir(parents=True, exist_ok=True)
        path = self.path(key)
        fd, tmp = tempfile.mkstemp(dir=self.directory, prefix=f".{key[:16]}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(buffer.getvalue())
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return path
