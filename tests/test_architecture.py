"""The architecture, checked: no import cycles, layers respected, no private names across subpackages.

The import graph is read from the source (every ``import`` statement, at module level or inside a
function, except those under ``if TYPE_CHECKING:``), so a cycle kept alive by a deferred import is
still a cycle. A module's *group* is its subpackage (``primitives.mechanics``, ``planner.search``),
or its top-level package when it lies directly in one (``planner.query`` is in ``planner``); a name
starting with ``_`` may be imported only within its group.
"""
from __future__ import annotations

import ast
import importlib
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("primitives", "planner", "simulator")


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            parts = list(p.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = p
        for p in sorted((ROOT / pkg).rglob("*.pyx")):
            out[".".join(p.relative_to(ROOT).with_suffix("").parts)] = p
    return out


MODULES = _modules()


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or \
        (isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST):
    """Every import node, skipping ``if TYPE_CHECKING:`` blocks."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def _edges():
    """``(importer, imported module, imported names)`` for every import of a project module."""
    out = []
    for mod, path in MODULES.items():
        if path.suffix == ".pyx":
            continue
        is_pkg = path.name == "__init__.py"
        base = mod.split(".") if is_pkg else mod.split(".")[:-1]
        for node in _imports(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.split(".")[0] in PACKAGES:
                        out.append((mod, a.name, ()))
                continue
            if node.level:
                anchor = base[: len(base) - (node.level - 1)]
                target = ".".join(anchor + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] not in PACKAGES:
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                if sub in MODULES:            # ``from pkg import submodule``
                    out.append((mod, sub, ()))
                else:
                    out.append((mod, target, (a.name,)))
    return out


EDGES = _edges()


def _group(mod: str) -> str:
    parts = mod.split(".")
    path = MODULES.get(mod)
    if path is not None and path.name == "__init__.py":
        parts = parts + ["__init__"]
    return ".".join(parts[:2]) if len(parts) > 2 else parts[0]


FRONT_ENDS = ("planner.cli", "planner.commands")


def test_the_graph_sees_the_project():
    # the checks below are only as good as the graph: it must hold the known layering
    assert len(MODULES) > 60
    assert ("planner.api", "planner.search.astar", ("astar_beliefs",)) in EDGES
    assert any(a == "primitives.lp.small" and b == "primitives.lp._tableau" for a, b, _ in EDGES)


def test_no_import_cycles():
    G = nx.DiGraph()
    G.add_edges_from((a, b) for a, b, _ in EDGES if b in MODULES and a != b)
    cycles = list(nx.simple_cycles(G))
    assert not cycles, f"import cycles: {cycles[:5]}"


@pytest.mark.parametrize("lower,upper", [("primitives", "planner"), ("primitives", "simulator"),
                                         ("planner", "simulator")])
def test_layers(lower, upper):
    # the command line is the application on top of both the planner and the simulator
    bad = [(a, b) for a, b, _ in EDGES if a.split(".")[0] == lower and b.split(".")[0] == upper
           and not a.startswith(FRONT_ENDS)]
    assert not bad, f"{lower} must not import {upper}: {bad}"


def test_no_private_names_across_subpackages():
    bad = []
    for a, b, names in EDGES:
        for n in names:
            if n.startswith("_") and not n.startswith("__") and _group(a) != _group(b):
                bad.append(f"{a} imports {b}.{n}")
        last = b.rsplit(".", 1)[-1]
        if not names and last.startswith("_") and _group(a) != _group(b):
            bad.append(f"{a} imports the private module {b}")
    assert not bad, "\n".join(bad)


def test_primitives_subpackages_are_layered():
    """numerics and lp below mechanics, mechanics below the primitives (fence, disk); the foundation
    modules (errors, arcs, geometry, contract) import no subpackage except the lower ones."""
    rank = {"numerics": 0, "lp": 0, "errors": 0, "arcs": 1, "geometry": 1, "mechanics": 2, "contract": 2,
            "fence": 3, "disk": 3}

    def part(mod):
        p = mod.split(".")
        return p[1] if p[0] == "primitives" and len(p) > 1 else None

    bad = []
    for a, b, _ in EDGES:
        ga, gb = part(a), part(b)
        if ga in rank and gb in rank and ga != gb and rank[gb] > rank[ga]:
            bad.append(f"{a} -> {b}")
    assert not bad, "\n".join(bad)


def test_planner_and_simulator_use_public_names_of_primitives():
    """Every name the planner or the simulator imports from primitives is in its module's ``__all__``."""
    bad = []
    for a, b, names in EDGES:
        if a.split(".")[0] in ("planner", "simulator") and b.split(".")[0] == "primitives" and names:
            public = getattr(importlib.import_module(b), "__all__", ())
            bad += [f"{a} imports {b}.{n}" for n in names if n not in public]
    assert not bad, "\n".join(sorted(set(bad)))
