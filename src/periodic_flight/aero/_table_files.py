"""Reading tables of periodic loads (CSV, NPZ) and placing their samples in the period.

A table is a set of named numeric columns of equal length, one row per time sample. Every
error names the file, and where it can the row (a CSV file's line number, an NPZ array's index)
and the column, and says what to change: a cell that is empty, not a number, NaN or infinite
is never passed on as a load.

The samples of ``t`` must cover exactly one period (:func:`sample_phases`): strictly increasing,
spanning at most one period T (a last row at t₀ + T repeats the first and is dropped), with no
gap between neighbours, the wrap-around from the last sample to t₀ + T included, wider than
T/8; evenly spaced samples must also be evenly spaced across the wrap-around (the period
matches the data). t may start anywhere (an absolute solver time): the phase is t/T mod 1.
"""

from __future__ import annotations

import csv
import difflib
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._errors import UserInputError

__all__ = ["LoadsTable", "TabulatedDataError", "read_table", "sample_phases"]

#: Largest gap between samples, as a fraction of the period.
MAX_GAP = 1.0 / 8.0

#: Relative spread of the gaps below which samples count as evenly spaced.
_EVEN = 1e-3


class TabulatedDataError(UserInputError):
    """A file of tabulated loads is unreadable, incomplete, or its samples are not one period."""


@dataclass(frozen=True)
class LoadsTable:
    """Named columns of one file (internal): raw cells, parsed on demand.

    ``cells[name]`` holds the column's cells (strings of a CSV file, or a float array of an
    NPZ file); ``rows[k]`` is how a message names row k (``"line 7"``, ``"row 3"``).
    """

    path: str
    cells: dict
    rows: tuple

    def __contains__(self, name: str) -> bool:
        return name in self.cells

    @property
    def size(self) -> int:
        """Number of rows."""
        return len(self.rows)

    def column(self, name: str) -> np.ndarray:
        """Column ``name`` as finite floats; TabulatedDataError naming the cell otherwise."""
        if name not in self.cells:
            close = _similar(name, self.cells)
            hint = f"; did you mean {close!r}? (names are case-sensitive)" if close else ""
            raise TabulatedDataError(f"{self.path}: missing column {name!r} (columns: "
                                     f"{sorted(self.cells)}){hint}")
        raw = self.cells[name]
        if isinstance(raw, np.ndarray):
            values = raw
        else:
            values = np.empty(len(raw))
            for k, cell in enumerate(raw):
                text = cell.strip()
                try:
                    values[k] = float(text)
                except ValueError:
                    what = "is empty" if not text else f"is {text!r}, not a number"
                    raise TabulatedDataError(
                        f"{self.path}: {self.rows[k]}, column {name!r}: the cell {what}; "
                        f"give a number in every cell") from None
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            k = int(bad[0])
            raise TabulatedDataError(
                f"{self.path}: {self.rows[k]}, column {name!r}: {values[k]:g} is not a finite "
                f"number ({bad.size} such cell(s) in the column); remove or repair the "
                f"sample(s) of every file")
        return values


def _similar(name, names):
    lower = {str(n).strip().lower(): n for n in names}
    if name.lower() in lower:
        return lower[name.lower()]
    close = difflib.get_close_matches(name, [str(n) for n in names], n=1, cutoff=0.75)
    return close[0] if close else None


def read_table(path) -> LoadsTable:
    """Read a ``.csv``/``.txt`` (header row of column names, commas) or ``.npz`` file.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    LoadsTable

    Raises
    ------
    TabulatedDataError
        An unreadable or non-UTF-8 file, no header or no data, a row with the wrong number of
        cells, repeated column names, columns of different lengths.
    FileNotFoundError
        No such file.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npz":
        return _read_npz(path)
    if suffix in (".csv", ".txt"):
        return _read_csv(path)
    raise TabulatedDataError(f"{path}: use a .csv (header row of column names) or .npz file")


def _read_csv(path: Path) -> LoadsTable:
    data = path.read_bytes()
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise TabulatedDataError(
            f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} on line {line}); save "
            f"the file as UTF-8 or plain ASCII") from None
    header, names, cells, rows = None, [], [], []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or (header is not None and stripped.startswith("#")):
            continue  # blank lines, and comment lines after the header
        fields = next(csv.reader([stripped]))
        if header is None:  # the first line, a leading '#' allowed (numpy.savetxt's)
            header = lineno
            names = [f.strip() for f in fields]
            names[0] = names[0].lstrip("#").strip()
            _check_names(path, names, lineno, stripped)
            continue
        if len(fields) != len(names):
            raise TabulatedDataError(
                f"{path}: line {lineno} has {len(fields)} cells but the header (line "
                f"{header}) names {len(names)} columns {names}; give one cell per column")
        cells.append(fields)
        rows.append(f"line {lineno}")
    if header is None:
        raise TabulatedDataError(f"{path}: empty file; give a header row of column names "
                                 f"(t,X,Z,M) and one row per time sample")
    if not cells:
        raise TabulatedDataError(f"{path}: no data rows after the header; give one row per "
                                 f"time sample")
    columns = {name: [row[i] for row in cells] for i, name in enumerate(names)}
    return LoadsTable(str(path), columns, tuple(rows))


def _check_names(path, names, lineno, line):
    if len(names) == 1 and any(sep in line for sep in (";", "\t", " ")):
        raise TabulatedDataError(f"{path}: line {lineno} ({line!r}) is one column name; "
                                 f"separate the columns with commas")
    for i, name in enumerate(names):
        if not name:
            raise TabulatedDataError(f"{path}: line {lineno}: column {i + 1} of the header "
                                     f"has no name; name every column")
        if name in names[:i]:
            raise TabulatedDataError(f"{path}: line {lineno}: column name {name!r} appears "
                                     f"twice; name each column once")


def _read_npz(path: Path) -> LoadsTable:
    with path.open("rb") as fh:  # our handle: closed however numpy fails
        try:
            archive = np.load(fh, allow_pickle=False)
        except (OSError, EOFError, ValueError, zipfile.BadZipFile, NotImplementedError,
                RuntimeError, KeyError) as exc:
            raise TabulatedDataError(f"{path}: not a readable .npz archive "
                                     f"({type(exc).__name__}: {exc}); write it with "
                                     f"numpy.savez") from None
        if not isinstance(archive, np.lib.npyio.NpzFile):
            raise TabulatedDataError(f"{path}: a single .npy array, not an .npz archive of "
                                     f"named columns; write it with numpy.savez(path, t=..., "
                                     f"X=...)")
        with archive:
            columns = {name: _npz_column(path, archive, name) for name in archive.files}
    sizes = {name: a.size for name, a in columns.items()}
    if not columns or len(set(sizes.values())) != 1:
        raise TabulatedDataError(f"{path}: the arrays must be columns of one length, got "
                                 f"{sizes}")
    n = next(iter(sizes.values()))
    return LoadsTable(str(path), columns, tuple(f"row {k}" for k in range(n)))


def _npz_column(path, archive, name) -> np.ndarray:
    try:
        a = archive[name]
    except Exception as exc:  # any damage of the member: zlib, header, size
        raise TabulatedDataError(f"{path}: array {name!r} is unreadable "
                                 f"({type(exc).__name__}: {exc})") from None
    if not (np.issubdtype(a.dtype, np.integer) or np.issubdtype(a.dtype, np.floating)
            or a.dtype == bool):
        raise TabulatedDataError(f"{path}: array {name!r} holds {a.dtype} values; give real "
                                 f"numbers")
    if a.ndim != 1 and not (a.ndim == 2 and 1 in a.shape):
        raise TabulatedDataError(f"{path}: array {name!r} has shape {a.shape}; give one 1-D "
                                 f"array per column")
    return np.asarray(a, dtype=float).ravel()


def sample_phases(table: LoadsTable, *, period: float, time_unit: str):
    """Phases of the samples of ``t``; check that they cover exactly one period.

    Parameters
    ----------
    table : LoadsTable
    period : float
        T in seconds (checked by the caller).
    time_unit : {"period", "s"}
        Unit of ``t``.

    Returns
    -------
    phase : (n,) ndarray
        Phases t/T mod 1 of the samples kept, increasing in [0, 1).
    rows : (n,) ndarray of int
        The table rows they come from (a closing row at t₀ + T dropped, rotated so that the
        phases increase).
    p : (m,) ndarray
        t/T of every row, for comparing the samples of other files.

    Raises
    ------
    TabulatedDataError
        Fewer than 8 samples, ``t`` not increasing, spanning more than one period, or not
        covering it (the module docstring gives the rules); the message says what to change.
    """
    t = table.column("t")
    scale = 1.0 / period if time_unit == "s" else 1.0
    p = t * scale
    unit = "s" if time_unit == "s" else "periods"
    if p.size < 8:
        raise TabulatedDataError(f"{table.path}: {p.size} time sample(s); give at least 8 "
                                 f"over one period (no gap wider than T/8)")
    what = (f"t from {t[0]:.6g} to {t[-1]:.6g} s with period = {period:.6g} s" if time_unit == "s"
            else f"t from {t[0]:.6g} to {t[-1]:.6g} with time_unit='period'")
    steps = np.diff(p)
    back = np.flatnonzero(~(steps > 0))
    if back.size:
        k = int(back[0]) + 1
        raise TabulatedDataError(
            f"{table.path}: {table.rows[k]}: t = {t[k]:.9g} does not follow t = "
            f"{t[k - 1]:.9g} of {table.rows[k - 1]}; t must increase strictly (one row per "
            f"sample, in time order)")
    span = p[-1] - p[0]
    closing = abs(span - 1.0) <= 0.01 * float(steps.min())  # the last row repeats the first
    unit_hint = ("; if t is in seconds, pass time_unit='s'" if time_unit != "s" else
                 "; check period (the wingbeat period in s) and that t is in seconds")
    if span > 1.0 and not closing:
        raise TabulatedDataError(
            f"{table.path}: the samples span {span:.6g} periods ({what}); give the samples of "
            f"one period (e.g. the last converged cycle){unit_hint}")
    keep = p.size - 1 if closing else p.size
    q = p[:keep]
    gaps = np.diff(q)
    wrap = 1.0 - (q[-1] - q[0])
    largest = max(float(gaps.max()), wrap)
    if largest > MAX_GAP * (1.0 + 1e-9):
        if wrap >= gaps.max():
            where = (f"the samples cover {100 * (1.0 - wrap):.3g} % of the period ({what}), "
                     f"a gap of {wrap:.3g} T after the last")
        else:
            k = int(np.argmax(gaps))
            where = (f"a gap of {gaps[k]:.3g} T between {table.rows[k]} and "
                     f"{table.rows[k + 1]} ({what})")
        raise TabulatedDataError(
            f"{table.path}: {where}; give samples over the whole period, none more than T/8 "
            f"apart{unit_hint}")
    mean = float(gaps.mean())
    if float(gaps.max() - gaps.min()) <= _EVEN * mean:
        if abs(wrap - mean) > _EVEN * mean:
            raise TabulatedDataError(
                f"{table.path}: the samples are evenly spaced by {mean:.6g} {unit} but the last "
                f"one is {wrap:.6g} {unit} before t₀ + T ({what}): the period does not match "
                f"the data{unit_hint}")
    elif wrap > 1.5 * float(gaps.max()):
        raise TabulatedDataError(
            f"{table.path}: the gap of {wrap:.6g} T between the last sample and t₀ + T is "
            f"wider than 1.5 times the largest gap between samples ({gaps.max():.6g} T) "
            f"({what}): the samples do not cover the period{unit_hint}")
    phase = q - np.floor(q)
    phase[phase >= 1.0] = 0.0  # rounding of a negative t just below a whole period
    rows = np.argsort(phase, kind="stable")
    phase = phase[rows]
    if not np.all(np.diff(phase) > 0):  # pragma: no cover - excluded by the span test
        raise TabulatedDataError(f"{table.path}: two samples at the same phase")
    return phase, rows, p


def _finite_positive(value, name: str) -> float:
    """A finite positive float argument, or ValueError naming it."""
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name}: expected a positive number, got {value!r}") from None
    if not math.isfinite(x) or x <= 0.0:
        raise ValueError(f"{name} = {value!r}: expected a finite number > 0")
    return x
