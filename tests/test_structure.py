"""The package's shape: its import graph read from the source, ``__all__`` everywhere.

The dependencies point one way (flight → ltp, shooting, aero, cfd; cfd → aero; shooting →
ltp; ltp imports none of them), the 2D solver layer of cfd knows nothing of ``aero``, and no
package imports itself in a loop. Every ``import`` counts, at module level or inside a
function; the private helpers at the top (``periodic_flight._memo``, ``_frozen``,
``_quadrature``) may be used by all and use none.
"""

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import periodic_flight

ROOT = Path(periodic_flight.__file__).parent
PACKAGES = ("ltp", "shooting", "aero", "cfd", "flight")
ALLOWED = {("flight", "ltp"), ("flight", "shooting"), ("flight", "aero"), ("flight", "cfd"),
           ("cfd", "aero"), ("shooting", "ltp")}
HELPERS = ("_memo", "_frozen", "_quadrature", "_deprecation", "_errors")


def _modules() -> dict:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _graph(top_level_only: bool = False) -> dict:
    """Module → the package modules it imports (anywhere in its source, or at module level)."""
    mods = _modules()
    graph = {}
    for mod, path in mods.items():
        package = path.name == "__init__.py"
        targets = set()
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body if top_level_only else ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = mod.split(".")
                base = base if package else base[:-1]
                base = base[:len(base) - node.level + 1] if node.level else []
                head = ".".join(base + ([node.module] if node.module else []))
                names = [head] + [f"{head}.{a.name}" for a in node.names]
            else:
                continue
            for name in names:
                while name and name not in mods:
                    name = name.rpartition(".")[0]
                if name and name != mod:
                    targets.add(name)
        graph[mod] = targets
    return graph


GRAPH = _graph()


def _package(mod: str) -> str:
    parts = mod.split(".")
    return parts[1] if len(parts) > 1 else ""


def _cycles(graph) -> list:
    """Strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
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

    for v in graph:
        if v not in index:
            visit(v)
    return out


@pytest.mark.parametrize("package", ["flight", "cfd", "aero", "shooting"])
def test_no_import_loops(package):
    sub = {m: {t for t in ts if _package(t) == package} for m, ts in GRAPH.items()
           if _package(m) == package}
    assert _cycles(sub) == []


def test_dependencies_point_one_way():
    edges = {(_package(a), _package(b)) for a, ts in GRAPH.items() for b in ts
             if _package(a) in PACKAGES and _package(b) in PACKAGES
             and _package(a) != _package(b)}
    assert edges <= ALLOWED, sorted(edges - ALLOWED)


def test_the_helpers_import_nothing_of_the_package():
    for name in HELPERS:
        assert GRAPH[f"periodic_flight.{name}"] == set(), name


def test_the_solver_layer_knows_no_aero_and_no_adapter():
    solver = [m for m in GRAPH if m.startswith("periodic_flight.cfd._solver")]
    assert len(solver) > 10
    for mod in solver:
        bad = {t for t in GRAPH[mod] if not t.startswith("periodic_flight.cfd._solver")
               and t.split(".")[1] not in HELPERS}
        assert bad == set(), mod


def test_the_graph_sees_a_loop():
    """The test of loops can fail: a two-module loop is found."""
    assert _cycles({"a": {"b"}, "b": {"a"}, "c": {"a"}}) == [["a", "b"]]


@pytest.mark.parametrize("package", ("",) + PACKAGES)
def test_every_package_has_all(package):
    module = importlib.import_module("periodic_flight" + (f".{package}" if package else ""))
    assert hasattr(module, "__all__")
    for name in module.__all__:
        assert hasattr(module, name), name
    subpackages = [m.name for m in pkgutil.walk_packages(module.__path__, module.__name__ + ".")
                   if m.ispkg]
    for name in subpackages:
        assert hasattr(importlib.import_module(name), "__all__"), name


def test_import_of_the_ltp_subpackage_gives_the_module():
    import periodic_flight.ltp as ltp

    assert ltp is periodic_flight.ltp and ltp.floquet is periodic_flight.floquet
    assert callable(ltp) and ltp.ltp.__name__ == "ltp"
