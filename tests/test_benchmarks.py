"""The benchmark row format (``benchmarks/_rows.py``) and the rows of the cheap benchmarks.

Speed is not asserted here (targets live in the benchmarks): only that every row has the
fields of ``_rows.FIELDS``, that ``ratio == value / baseline`` whenever a baseline is set (and
both are None otherwise), and that ``met`` is the target's comparison.
"""

import importlib.util
import math
import pathlib
import re
import sys

import pytest

BENCH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks"
FILES = sorted(BENCH.glob("bench_*.py"))


@pytest.fixture(scope="module")
def rows_mod():
    sys.path.insert(0, str(BENCH))  # the benchmarks import their helper as ``_rows``
    try:
        yield importlib.import_module("_rows")
    finally:
        sys.path.remove(str(BENCH))


def _load(stem):
    spec = importlib.util.spec_from_file_location(stem, BENCH / f"{stem}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _check(rows_mod, rows):
    assert rows
    for r in rows:
        rows_mod.check_row(r)  # the helper's own check ...
        assert set(r) == set(rows_mod.FIELDS)  # ... and the same facts, independently
        if r["baseline"] is None:
            assert r["ratio"] is None
        else:
            assert r["ratio"] == pytest.approx(r["value"] / r["baseline"], rel=1e-12)
        if r["target"] is None:
            assert r["met"] is None and r["target_op"] is None and r["target_note"] is None
        else:
            assert r["target_note"]
            ok = r["value"] <= r["target"] if r["target_op"] == "<=" else \
                r["value"] >= r["target"]
            assert r["met"] is ok


def test_row_ratio_target_and_met(rows_mod):
    r = rows_mod.row("x", 2.0, "s", baseline=8.0, target=3.0, target_note="issue 12: ≤ 3 s")
    assert (r["ratio"], r["met"], r["target_op"]) == (0.25, True, "<=")
    r = rows_mod.row("y", 5.0, "GB/s", target=10.0, target_op=">=", target_note="t")
    assert (r["baseline"], r["ratio"], r["met"]) == (None, None, False)
    r = rows_mod.row("z", 1, "")
    assert r["target"] is r["met"] is r["target_note"] is None
    _check(rows_mod, [rows_mod.row("a", 1.5, "ms", baseline=3.0), r])
    assert "target -" in rows_mod.format_row(r)


@pytest.mark.parametrize("change, message", [
    ({"ratio": 4.0}, "not value / baseline"),  # inverted: baseline / value
    ({"ratio": None}, "both set or both None"),
    ({"met": False}, "met False but"),
    ({"target_note": None}, "all set or all None"),
    ({"extra": 1}, "unknown fields"),
])
def test_check_row_rejects(rows_mod, change, message):
    r = rows_mod.row("x", 2.0, "s", baseline=8.0, target=3.0, target_note="issue")
    with pytest.raises(ValueError, match=message):
        rows_mod.check_row({**r, **change})


def test_row_refuses_bad_input(rows_mod):
    with pytest.raises(ValueError, match="target_note"):
        rows_mod.row("x", 1.0, "s", target=3.0)
    with pytest.raises(ValueError, match="target_op"):
        rows_mod.row("x", 1.0, "s", target=3.0, target_op="<", target_note="n")
    with pytest.raises(ValueError, match="baseline of 0"):
        rows_mod.row("x", 1.0, "s", baseline=0.0)


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_every_benchmark_builds_its_rows_with_the_helper(path):
    """No hand-made row dicts: ``baseline``/``ratio`` keys appear only in ``_rows.row``."""
    text = path.read_text(encoding="utf-8")
    assert "from _rows import" in text and "print_rows(" in text
    assert not re.search(r"""["']ratio["']\s*:|\bratio=""", text), path.name


@pytest.mark.parametrize("stem, kwargs", [
    ("bench_shooting", {"repeat": 1}),
    ("bench_htf", {}),
    ("bench_cfd", {"cycle": False, "dronefly": False, "rounds": 1, "steps": 5}),
])
def test_cheap_benchmark_rows(rows_mod, stem, kwargs):
    rows = _load(stem).run(**kwargs)
    _check(rows_mod, rows)
    assert any(r["baseline"] is not None for r in rows)
    for r in rows:
        assert math.isfinite(r["value"])
