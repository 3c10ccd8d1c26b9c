"""Compare two ``summary.json`` files number by number (the "results unchanged" check).

    python benchmarks/compare_summary.py BASELINE/summary.json NEW/summary.json [--rtol 1e-9]

Every number (bool excluded) found at the same path in both files is compared with
``|a - b| <= rtol * max(|a|, |b|)``; the wall times (``timing_s``) are skipped. Paths present in
one file only, and strings that differ, are listed too (strings do not fail the check). Exit
status 0 when every number agrees.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

SKIP = ("timing_s",)


def walk(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in SKIP:
                continue
            if k not in a or k not in b:
                out["missing"].append((f"{path}/{k}", "baseline" if k in a else "new"))
                continue
            walk(a[k], b[k], f"{path}/{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out["missing"].append((path, f"lengths {len(a)} vs {len(b)}"))
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", out)
    elif isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        if a != b:
            out["strings"].append((path, a, b))
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        out["numbers"] += 1
        if not (math.isnan(a) and math.isnan(b)):
            scale = max(abs(a), abs(b))
            err = abs(a - b) / scale if scale else 0.0
            out["worst"] = max(out["worst"], err)
            if err > out["rtol"]:
                out["differ"].append((path, a, b, err))
    elif a != b:
        out["strings"].append((path, a, b))


def compare(baseline: dict, new: dict, rtol: float = 1e-9) -> dict:
    """The comparison: counts, the worst relative difference, the offending paths."""
    out = {"rtol": rtol, "numbers": 0, "worst": 0.0, "differ": [], "missing": [],
           "strings": []}
    walk(baseline, new, "", out)
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("baseline")
    p.add_argument("new")
    p.add_argument("--rtol", type=float, default=1e-9)
    args = p.parse_args(argv)
    with open(args.baseline, encoding="utf-8") as fa, open(args.new, encoding="utf-8") as fb:
        out = compare(json.load(fa), json.load(fb), args.rtol)
    print(f"{out['numbers']} numbers compared, worst relative difference {out['worst']:.3g}, "
          f"{len(out['differ'])} above rtol={args.rtol:g}")
    for path, a, b, err in out["differ"]:
        print(f"  DIFFER {path}: {a!r} vs {b!r} (rel {err:.3g})")
    for path, where in out["missing"]:
        print(f"  ONLY IN {where}: {path}")
    for path, a, b in out["strings"]:
        print(f"  TEXT {path}: {a!r} -> {b!r}")
    return 0 if not out["differ"] else 1


if __name__ == "__main__":
    sys.exit(main())
