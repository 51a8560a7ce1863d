"""The packages' import graph: no cycles, and arrows pointing one way (synthesis -> index -> shapesim).

Every module of ``shapesim/``, ``index/`` and ``synthesis/`` is parsed (``ast``, nothing is
imported) for the project modules it imports. An edge ``a -> b`` means module ``a`` imports
module ``b``: ``import b``, ``from b import name``, or ``from b.pkg import mod`` (an edge to
``b.pkg.mod`` when that is a module). Importing ``p.q`` also runs the package ``p``'s
``__init__``; that implicit edge is left out, since a package's ``__init__`` re-exports its
own modules and Python resolves that loop by design.

Imports inside a function or method ("deferred") are kept apart from module-level ones: the
module-level graph must be acyclic, and so must the graph with the deferred imports added,
so that no deferred import is there to dodge a cycle (a deferred import of a heavy or
optional module that closes no cycle is fine).
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the packages, lowest layer first: a package may import only those before it
LAYERS = ("shapesim", "index", "synthesis")


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _modules(root: Path) -> dict:
    """Module name -> file, for every ``.py`` file of the packages under ``root``."""
    return {_module_name(p, root): p for pkg in LAYERS for p in sorted((root / pkg).rglob("*.py"))}


def _imports(name: str, path: Path, known) -> list:
    """``[(imported project module, deferred)]`` of one module; ``deferred`` is True for an
    import inside a function body."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []

    def add(target: str, deferred: bool) -> None:
        if target in known and target != name:
            found.append((target, deferred))

    def visit(node, deferred: bool) -> None:
        for child in ast.iter_child_nodes(node):
            inner = deferred or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.Import):
                for alias in child.names:
                    add(alias.name, deferred)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")[: len(package.split(".")) - (child.level - 1)]
                    source = ".".join(base + ([child.module] if child.module else []))
                else:
                    source = child.module or ""
                for alias in child.names:
                    sub = f"{source}.{alias.name}"
                    add(sub if sub in known else source, deferred)
            visit(child, inner)

    visit(tree, False)
    return found


def _graphs(root: Path = ROOT):
    """``(module-level graph, graph with the deferred imports too)`` over the project modules."""
    modules = _modules(root)
    top, every = nx.DiGraph(), nx.DiGraph()
    top.add_nodes_from(modules)
    every.add_nodes_from(modules)
    for name, path in modules.items():
        for target, deferred in _imports(name, path, modules):
            every.add_edge(name, target)
            if not deferred:
                top.add_edge(name, target)
    return top, every


def _cycles(graph) -> list:
    """Every cycle as ``"a -> b -> a"``, begun at its first module by name (networkx's start varies)."""
    out = []
    for cycle in nx.simple_cycles(graph):
        first = cycle.index(min(cycle))
        cycle = cycle[first:] + cycle[:first]
        out.append(" -> ".join(cycle + [cycle[0]]))
    return sorted(out)


def _upward(graph) -> list:
    """Imports of a higher layer's module, ``["a -> b"]``."""
    layer = lambda module: LAYERS.index(module.split(".")[0])  # noqa: E731
    return sorted(f"{a} -> {b}" for a, b in graph.edges if layer(b) > layer(a))


@pytest.fixture(scope="module")
def graphs():
    return _graphs()


def test_the_graph_is_read(graphs):
    top, every = graphs
    # edges known to exist: relative, absolute, "from . import name" and deferred imports are seen
    assert top.has_edge("index.store", "index.catalogue")
    assert top.has_edge("index.errors", "shapesim.errors")
    assert top.has_edge("synthesis.cli", "synthesis")
    assert every.has_edge("synthesis.cli", "index.store") and not top.has_edge("synthesis.cli", "index.store")
    assert {"shapesim.descriptor", "index.store", "synthesis.online.arrange"} <= set(top)


def test_no_module_level_import_cycle(graphs):
    top, _ = graphs
    assert _cycles(top) == []


def test_no_deferred_import_dodges_a_cycle(graphs):
    _, every = graphs
    assert _cycles(every) == []


def test_packages_point_one_way(graphs):
    _, every = graphs
    assert _upward(every) == []


def test_the_checks_catch_a_dodged_cycle_and_an_upward_import(tmp_path):
    files = {
        "shapesim/__init__.py": "from .a import f\n",
        "shapesim/a.py": "from . import b\n\ndef f():\n    from .b import g  # a cycle dodged\n",
        "shapesim/b.py": "import numpy\n\ndef g():\n    from shapesim.a import f\n    import index.c\n",
        "index/__init__.py": "",
        "index/c.py": "from ..shapesim import a\nfrom shapesim import b as _b\n",
        "synthesis/__init__.py": "",
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    top, every = _graphs(tmp_path)
    assert _cycles(top) == []
    assert "shapesim.a -> shapesim.b -> shapesim.a" in _cycles(every)  # and two through index.c
    assert _upward(every) == ["shapesim.b -> index.c"] and _upward(top) == []
    assert top.has_edge("index.c", "shapesim.a") and top.has_edge("index.c", "shapesim.b")
