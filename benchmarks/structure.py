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
import ast
import collections
import importlib
import json
import sys
import types
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "src" / "periodic_flight"
PACKAGES = ("ltp", "shooting", "aero", "cfd", "flight")


def modules() -> dict[str, Path]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _resolve(name: str, module: str, level: int, is_package: bool) -> str:
    if level == 0:
        return name
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[:len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def import_graph(top_level_only: bool = False) -> dict[str, set[str]]:
    mods = modules()
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for mod, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        nodes = tree.body if top_level_only else ast.walk(tree)
        is_pkg = path.name == "__init__.py"
        for node in nodes:
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(node.module or "", mod, node.level, is_pkg)
                targets = [base] + [f"{base}.{a.name}" for a in node.names]
            for t in targets:
                while t and t not in mods:
                    t = t.rpartition(".")[0]
                if t and t != mod and t.startswith("periodic_flight"):
                    graph[mod].add(t)
    return graph


def loops(graph) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in graph:
        if v not in index:
            visit(v)
    return out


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
