"""Run every benchmark module (``bench_*.py`` beside this file) and print one table.

Each module defines ``run() -> list[dict]``, rows built by ``_rows.row`` (fields name, value,
unit, baseline, ratio, target, target_op, target_note, met, note; see ``benchmarks/_rows.py``):
baselines are measured in the same process and ``ratio = value / baseline``; absolute goals
(an issue's "≤ 3 s") are in ``target``, with ``met``. Every row is checked as it comes in.
Usage: ``python benchmarks/run.py [NAME ...]`` (e.g. ``ltp``), ``--json FILE`` to save the
rows (each with its ``module``) as a JSON list.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import pathlib
import sys
import time

from _rows import check_row, format_row


def main(argv=None):
    here = pathlib.Path(__file__).parent
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("names", nargs="*", help="benchmark modules (bench_NAME.py) to run")
    parser.add_argument("--json", help="write the rows to this JSON file")
    args = parser.parse_args(argv)
    files = sorted(here.glob("bench_*.py"))
    if args.names:
        files = [f for f in files if f.stem.removeprefix("bench_") in args.names]
    rows = []
    for f in files:
        spec = importlib.util.spec_from_file_location(f.stem, f)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        t0 = time.perf_counter()
        for row in mod.run():
            check_row(row)
            row.setdefault("module", f.stem)
            rows.append(row)
            print(format_row(row), flush=True)
        print(f"  [{f.stem}: {time.perf_counter() - t0:.1f} s]", flush=True)
    if args.json:
        path = pathlib.Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(rows, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
