"""On-disk cache of section-flow runs: content keys, atomic checksummed entries, resumable state.

A run is determined by the section kinematics samples, the grid, the solver options, the
thickness, the viscosity and the solver itself; its key is

    key = sha256(canonical encoding of those inputs, SOLVER_VERSION),

so that any change of an input, or a new solver version, gives a new entry. An entry is one
``.npz`` file of arrays, written to a temporary file in the same directory and moved into place
with :func:`os.replace` (atomic on POSIX and Windows), carrying a sha256 checksum of its arrays.
An entry that cannot be read for any reason, or whose checksum does not match (a partial or
corrupt file: every single-byte corruption of an entry is caught, see ``tests/cfd/test_cache.py``)
is reported with a :class:`CacheWarning` and treated as missing, so the run is recomputed and
the entry replaced. Entries hold the final :class:`FlowState` of the last completed cycle, so a
run interrupted between cycles, or asked later for a tighter tolerance, continues from there;
the resumed run is bit-identical to an uninterrupted one (same machine and libraries). An
entry that counts its cycles (an array ``cycles``) is never replaced by one with fewer: a slow
writer that started from an older state keeps the longer history another process has written
meanwhile (the check and the replacement hold a lock on POSIX).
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
from pathlib import Path

import numpy as np

from .._solver._motion import FrameState
from .._solver._stepping import FlowState

try:  # POSIX: the check of the stored cycles and the replacement under one lock
    import fcntl
except ImportError:  # pragma: no cover - Windows: atomic replacement, no lock
    fcntl = None

__all__ = ["SOLVER_VERSION", "CacheWarning", "RunCache", "default_cache_dir", "run_key"]

#: Version of the solver and of the section driver; bump it when either changes results, so
#: that old cache entries are no longer used.
SOLVER_VERSION = "section-4"  # 2: no-slip at the new level; 3: runs land on t_end;
# 4: landing factorisations not reused across runs (a resumed run is bit-identical)

_ENV = "PERIODIC_FLIGHT_CACHE"
_CHECKSUM = "__checksum__"
_CYCLES = "cycles"  # an entry with more of these is never replaced by one with fewer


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
        """Arrays of entry ``key``: ``None`` if absent, or unreadable (with a CacheWarning).

        Any failure to read the entry (a damaged archive, header or array, a wrong checksum,
        whatever exception numpy or zipfile raise for it) is a :class:`CacheWarning`.
        """
        path = self.path(key)
        if not path.exists():
            return None
        arrays, problem = self._read(path)
        if problem:
            warnings.warn(f"cache entry {path} is unreadable ({problem}); recomputing the run",
                          CacheWarning, stacklevel=2)
        return arrays

    @staticmethod
    def _read(path: Path) -> tuple[dict | None, str]:
        """(arrays, "") of a valid entry, or (None, what is wrong with it)."""
        try:
            with open(path, "rb") as fh, np.load(fh, allow_pickle=False) as data:
                arrays = {name: np.array(data[name]) for name in data.files}
            stored = str(arrays.pop(_CHECKSUM))
            if stored != _checksum(arrays):
                raise ValueError("checksum mismatch")
        except Exception as exc:  # any damage, in whatever part of the file: recompute
            return None, f"{type(exc).__name__}: {exc}"
        return arrays, ""

    def store(self, key: str, arrays: dict[str, np.ndarray]) -> Path:
        """Write entry ``key`` atomically (temporary file, fsync, :func:`os.replace`).

        If ``arrays`` has a scalar ``cycles`` and a valid entry with more cycles is already
        stored (written meanwhile by another process), that entry is kept.
        """
        arrays = {name: np.asarray(a) for name, a in arrays.items()}
        if _CHECKSUM in arrays:
            raise ValueError(f"array name {_CHECKSUM!r} is reserved")
        buffer = io.BytesIO()
        np.savez(buffer, **arrays, **{_CHECKSUM: np.array(_checksum(arrays))})
        self.directory.mkdir(parents=True, exist_ok=True)
        path = self.path(key)
        with open(self.directory / f".{key}.lock", "a") as lock:
            if fcntl is not None:
                fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file is closed
            if _CYCLES in arrays and path.exists():
                stored, _ = self._read(path)
                if stored is not None and _CYCLES in stored and \
                        int(stored[_CYCLES]) > int(arrays[_CYCLES]):
                    return path  # a longer history is there already
            fd, tmp = tempfile.mkstemp(dir=self.directory, prefix=f".{key[:16]}.",
                                       suffix=".tmp")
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
