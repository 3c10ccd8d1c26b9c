"""One benchmark row: its fields, how it is built, checked and printed (all ``bench_*.py``).

A row is a plain dict with the keys of :data:`FIELDS`:

``name``, ``value``, ``unit``
    what was measured, in the row's unit;
``baseline``, ``ratio``
    a baseline measured *in the same process* (same unit as the value) and
    ``ratio = value / baseline``, never inverted (below 1: smaller than the baseline, e.g.
    faster); both ``None`` when the row has no same-process baseline. Each module's docstring
    says what its rows' baselines are;
``target``, ``target_op``, ``target_note``, ``met``
    an absolute goal in the row's unit (an issue's "≤ 3 s"), the comparison that meets it
    (``"<="`` or ``">="``), where it comes from, and ``met = value <target_op> target``; all
    four ``None`` when the row has no target. A goal stated relative to the baseline ("≥ 10×
    faster") is given in the row's unit (``baseline / 10``) and its note says so;
``note``
    anything else (accuracy, load of the machine, what the baseline is).

Build rows with :func:`row` (it computes ``ratio`` and ``met``), check them with
:func:`check_row`, print them with :func:`print_rows` (``benchmarks/run.py`` and every module's
``__main__``). The benchmark files import this module as ``_rows``: they run as scripts from
``benchmarks/`` (``python benchmarks/bench_ltp.py``, ``python benchmarks/run.py``).
"""

from __future__ import annotations

import math

FIELDS = ("name", "value", "unit", "baseline", "ratio", "target", "target_op", "target_note",
          "met", "note")
OPS = ("<=", ">=")


def _num(x):
    return None if x is None else float(x)


def row(name: str, value, unit: str, *, baseline=None, target=None, target_op: str = "<=",
        target_note: str | None = None, note: str = "") -> dict:
    """A benchmark row; ``ratio = value / baseline`` and ``met`` computed here.

    ``baseline`` must be measured in the same process (``None`` if there is none);
    ``target`` is an absolute goal in the row's unit, met when ``value <target_op> target``,
    and ``target_note`` says where it comes from (e.g. ``"issue 12: ≤ 3 s"``).
    """
    if target_op not in OPS:
        raise ValueError(f"row {name!r}: target_op must be one of {OPS}, not {target_op!r}")
    if target is None and target_note:
        raise ValueError(f"row {name!r}: target_note {target_note!r} without a target")
    if target is not None and not target_note:
        raise ValueError(f"row {name!r}: a target needs a target_note saying where it comes "
                         "from")
    value, baseline, target = _num(value), _num(baseline), _num(target)
    if baseline == 0:
        raise ValueError(f"row {name!r}: a baseline of 0 gives no ratio; measure another or "
                         "pass None")
    ratio = None if baseline is None else value / baseline
    met = None
    if target is not None:
        met = bool(value <= target) if target_op == "<=" else bool(value >= target)
    return {"name": name, "value": value, "unit": unit, "baseline": baseline, "ratio": ratio,
            "target": target, "target_op": target_op if target is not None else None,
            "target_note": target_note if target is not None else None, "met": met,
            "note": note}


def check_row(r: dict) -> None:
    """Raise ``ValueError`` naming the row and the field unless ``r`` is a consistent row."""
    name = r.get("name", "?")
    missing = [k for k in FIELDS if k not in r]
    extra = [k for k in r if k not in FIELDS and k != "module"]
    if missing or extra:
        raise ValueError(f"row {name!r}: missing fields {missing}, unknown fields {extra}")
    if (r["baseline"] is None) != (r["ratio"] is None):
        raise ValueError(f"row {name!r}: baseline and ratio must be both set or both None")
    if r["baseline"] is not None:
        expected = r["value"] / r["baseline"]
        if not (math.isclose(r["ratio"], expected, rel_tol=1e-12)
                or (math.isnan(r["ratio"]) and math.isnan(expected))):
            raise ValueError(f"row {name!r}: ratio {r['ratio']!r} is not value / baseline = "
                             f"{expected!r}")
    has_target = r["target"] is not None
    if any((x is not None) != has_target for x in (r["target_op"], r["target_note"], r["met"])):
        raise ValueError(f"row {name!r}: target, target_op, target_note and met must be all "
                         "set or all None")
    if has_target:
        if r["target_op"] not in OPS:
            raise ValueError(f"row {name!r}: target_op {r['target_op']!r} not in {OPS}")
        met = r["value"] <= r["target"] if r["target_op"] == "<=" else r["value"] >= r["target"]
        if r["met"] is not bool(met):
            raise ValueError(f"row {name!r}: met {r['met']!r} but value {r['value']!r} "
                             f"{r['target_op']} target {r['target']!r} is {bool(met)}")


def _g(x, width: int) -> str:
    return f"{'-':>{width}}" if x is None else f"{x:>{width}.4g}"


def format_row(r: dict) -> str:
    """One line of the table: name, value, unit, baseline, ratio, target and whether met."""
    if r["target"] is None:
        target = f"{'-':<19}"
    else:
        target = f"{r['target_op']} {r['target']:<9.4g} {'met' if r['met'] else 'NOT met':<7}"
    notes = "; ".join(x for x in (r["target_note"], r["note"]) if x)
    return (f"{r['name']:<60} {_g(r['value'], 10)} {r['unit']:<8} "
            f"baseline {_g(r['baseline'], 10)} ratio {_g(r['ratio'], 8)}  "
            f"target {target}  {notes}")


def print_rows(rows) -> None:
    """Print the rows as :func:`format_row` lines, each checked by :func:`check_row` first."""
    for r in rows:
        check_row(r)
        print(format_row(r), flush=True)
