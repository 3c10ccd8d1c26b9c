"""Structure of the package: lines and public names per subpackage, import loops, a module walk.

For the closing note of issue #11 (before/after of the flight redesign)::

    python benchmarks/structure.py                 # lines, public names, import loops
    python benchmarks/structure.py --walk dronefly # + the modules analyze(insect) enters

Import graph: every ``import`` / ``from ... import`` of a ``periodic_flight`` module, at module
level and inside functions, read from the source (nothing is imported). A loop is a strongly
connected component of more than one module. The walk records, with ``sys.setprofile``, the
module of every Python call made inside ``periodic_flight`` while ``analyze`` runs, collapses
consecutive calls in the same module, and counts the visits to each module (a visit is entered
from another module; returns = visits - 1).
"""

from __future__ import annotations

import argparse
import collections
import importlib
import json
import sys
import types
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ROOT = REPO / "src" / "periodic_flight"
PACKAGES = ("ltp", "shooting", "aero", "cfd", "flight")
sys.path.insert(0, str(REPO))
from tests.test_structure import _cycles as loops  # noqa: E402  (one import-graph reader)
from tests.test_structure import _graph as import_graph  # noqa: E402


def _package_graph(graph):
    """Edges between subpackages (``__init__`` files excluded: they only re-export)."""
    edges = collections.Counter()
    for a, targets in graph.items():
        pa = a.split(".")[1] if a.count(".") else None
        for b in targets:
            pb = b.split(".")[1] if b.count(".") else None
            if pa and pb and pa != pb and pa in PACKAGES and pb in PACKAGES:
                edges[(pa, pb)] += 1
    return edges


def lines_and_names() -> dict:
    out = {}
    for pkg in PACKAGES:
        files = sorted((ROOT / pkg).rglob("*.py"))
        lines = sum(len(f.read_text(encoding="utf-8").splitlines()) for f in files)
        mod = importlib.import_module(f"periodic_flight.{pkg}")
        if hasattr(mod, "__all__"):
            names = list(mod.__all__)
        else:
            names = [n for n in dir(mod) if not n.startswith("_")
                     and not isinstance(getattr(mod, n), types.ModuleType)]
        out[pkg] = {"files": len(files), "lines": lines, "public_names": len(names),
                    "has___all__": hasattr(mod, "__all__")}
    return out


def _numeric_model(insect: str):
    """A numeric-only stand-in of the quasi-steady model (the defect-correction route)."""
    from periodic_flight.aero import WANG_2004, AeroModel, QuasiSteady
    from periodic_flight.flight import FlightModel, load_insect

    class NumericOnly(AeroModel):
        symbolic = False

        def __init__(self, qs):
            self.qs = qs

        def loads(self, wing, t, x, xdot=None):
            raise NotImplementedError("numeric only")

        def loads_numeric(self, wing, t, x, xdot=None):
            return self.qs.loads_numeric(wing, t, x, xdot)

    qs = QuasiSteady(coefficients=WANG_2004, added_mass="acceleration")
    return FlightModel(load_insect(insect), NumericOnly(qs))


def walk(insect: str, numeric: bool = False) -> dict:
    import periodic_flight.flight as flight

    seq = []

    def enter(frame):
        name = frame.f_globals.get("__name__", "") if frame is not None else ""
        if name.startswith("periodic_flight") and (not seq or seq[-1] != name):
            seq.append(name)

    def prof(frame, event, arg):
        if event == "call":
            enter(frame)
        elif event == "return":
            enter(frame.f_back)

    target = _numeric_model(insect) if numeric else insect
    kwargs = {"disturbances": (), "bode": False} if numeric else {}
    sys.setprofile(prof)
    try:
        flight.analyze(target, **kwargs)
    finally:
        sys.setprofile(None)
    visits = collections.Counter(seq)
    own = [m for m in seq if m.startswith("periodic_flight.flight")]
    own = [m for k, m in enumerate(own) if k == 0 or own[k - 1] != m]
    own_visits = collections.Counter(own)
    return {"modules_entered": len(visits), "module_switches": len(seq) - 1,
            "returns": sum(v - 1 for v in visits.values()),
            "visits": dict(visits.most_common()),
            "flight_modules_entered": len(own_visits),
            "flight_switches": len(own) - 1,
            "flight_returns": sum(v - 1 for v in own_visits.values()),
            "flight_visits": dict(own_visits.most_common()),
            "first_entries": list(dict.fromkeys(seq))}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--walk", metavar="INSECT", help="also trace analyze(INSECT)")
    p.add_argument("--numeric", action="store_true",
                   help="trace the analysis of a numeric-only stand-in of the quasi-steady "
                        "model instead (no disturbances, no Bode)")
    p.add_argument("--json", metavar="FILE", help="write the figures as JSON")
    args = p.parse_args(argv)
    graph = import_graph()
    top = import_graph(top_level_only=True)
    flight_graph = {k: {t for t in v if t.startswith("periodic_flight.flight")}
                    for k, v in graph.items() if k.startswith("periodic_flight.flight")}
    result = {
        "packages": lines_and_names(),
        "loops_all_imports": loops(graph),
        "loops_top_level_imports": loops(top),
        "loops_inside_flight": loops(flight_graph),
        "package_edges": {f"{a} -> {b}": n for (a, b), n in sorted(_package_graph(graph).items())},
        "function_level_imports": sum(len(v) for v in graph.values()) - sum(
            len(v) for v in top.values()),
    }
    if args.walk:
        result["walk"] = walk(args.walk, numeric=args.numeric)
    text = json.dumps(result, indent=2, ensure_ascii=False)
    if args.json:
        Path(args.json).write_text(text + "\n", encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
