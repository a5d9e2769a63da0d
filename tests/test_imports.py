"""The import graph of the packages: no cycle between modules, nothing imported upward.

The graph is read from the source with :mod:`ast` (nothing is imported): every ``import X``
and ``from X import Y`` anywhere in a module (at the top, inside functions, under
``if TYPE_CHECKING:``), relative imports resolved against the module's package.  An edge goes
to the most specific module named: ``from dem.effects import contact`` is an edge to
``dem.effects.contact``, ``from dem import Scene`` an edge to ``dem`` (its ``__init__``).
Importing a module also runs the ``__init__`` of each package it lies in, so there are edges
to those packages too, except to the importing module's own packages (already being imported).

Layers, lowest first: ``boost`` <- ``dem`` <- ``validation`` <- ``paper_figures``; a module
may import its own layer and the layers below it only.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ("boost", "dem", "validation", "paper_figures")


def _modules() -> dict[str, Path]:
    """Module name -> source file, for every module of the layered packages."""
    out: dict[str, Path] = {}
    for top in LAYERS:
        for path in sorted((ROOT / top).rglob("*.py")):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts.pop()
            # a folder without __init__.py is not a package (scripts, data)
            if all((ROOT.joinpath(*parts[:i]) / "__init__.py").is_file()
                   for i in range(1, len(parts))):
                out[".".join(parts)] = path
    return out


MODULES = _modules()


def _package_of(name: str) -> str:
    """The package a module's relative imports are resolved against."""
    is_pkg = name in MODULES and MODULES[name].name == "__init__.py"
    return name if is_pkg else name.rpartition(".")[0]


def _target(name: str) -> str | None:
    """The most specific known module that ``name`` is or lies in (None: outside the tree)."""
    while name:
        if name in MODULES:
            return name
        name = name.rpartition(".")[0]
    return None


def _ancestors(name: str) -> list[str]:
    """The packages ``name`` lies in: ``a.b.c`` -> ``["a", "a.b"]``."""
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def _edges(name: str, source: str | None = None) -> list[tuple[str, int]]:
    """``(imported module, line)`` for every import of a project module in module ``name``.

    ``source`` replaces the module's text (to test the resolution itself).
    """
    path = MODULES.get(name, Path(f"{name}.py"))
    tree = ast.parse(source if source is not None else path.read_text(), filename=str(path))
    own = {name, *_ancestors(name)}
    out: list[tuple[str, int]] = []
    for node in ast.walk(tree):
        targets: list[str | None] = []
        if isinstance(node, ast.Import):
            targets = [_target(a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                pkg = _package_of(name).split(".")
                up = pkg[: len(pkg) - (node.level - 1)]
                base = ".".join([*up, *([base] if base else [])])
            for alias in node.names:
                full = f"{base}.{alias.name}" if base else alias.name
                targets.append(full if full in MODULES else _target(base))
        for t in targets:
            if t is None:
                continue
            if t != name:
                out.append((t, node.lineno))
            out += [(m, node.lineno) for m in _ancestors(t) if m not in own and m in MODULES]
    return out


GRAPH = {name: _edges(name) for name in MODULES}


def _where(a: str, b: str) -> str:
    lines = sorted({ln for t, ln in GRAPH[a] if t == b})
    return f"{MODULES[a].relative_to(ROOT)}:{','.join(map(str, lines))}"


def _cycles() -> list[list[str]]:
    """One shortest cycle through each strongly connected component of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    comps: list[set[str]] = []

    def visit(v: str) -> None:  # Tarjan's algorithm
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w, _ in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp: set[str] = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(comp)

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    cycles = []
    for comp in comps:
        start = min(comp)
        # breadth-first search inside the component for the shortest path back to start
        prev: dict[str, str] = {}
        frontier = [start]
        found = None
        while frontier and found is None:
            nxt = []
            for v in frontier:
                for w, _ in sorted(GRAPH[v]):
                    if w == start:
                        found = v
                        break
                    if w in comp and w not in prev:
                        prev[w] = v
                        nxt.append(w)
                if found is not None:
                    break
            frontier = nxt
        path = [start]
        v = found
        while v is not None and v != start:
            path.insert(1, v)
            v = prev.get(v)
        cycles.append([*path, start])
    return cycles


def test_walk_sees_the_packages():
    """The walk finds modules of every layer and the imports between them."""
    for top in LAYERS:
        assert top in MODULES
    assert "dem.cli" in MODULES and "boost.symbolic" in MODULES
    assert any(t == "dem.cli_args" for t, _ in GRAPH["dem.cli"])


def test_import_resolution():
    """Relative, absolute and function-level imports resolve to the modules they run."""
    src = """
import numpy
from . import base
from .. import engine
from ..effects.contact import Contact
def f():
    import boost.symbolic.sectors
    from dem import Scene
from dem.observe import missing_name
"""
    got = {t for t, _ in _edges("dem.effects.fake", src)}
    assert got == {"dem.effects.base", "dem.engine", "dem.effects.contact", "boost",
                   "boost.symbolic", "boost.symbolic.sectors", "dem", "dem.observe"}
    # another package's submodule also runs that package's __init__
    assert {t for t, _ in _edges("dem.fake", "from dem.effects.bonds import Bonds")} == {
        "dem.effects", "dem.effects.bonds"}
    assert {t for t, _ in _edges("dem.fake", "from dem import Scene")} == {"dem"}


def test_no_import_cycle():
    """No module reaches itself through imports (including imports inside functions)."""
    cycles = _cycles()
    msg = "\n".join(
        " -> ".join(c) + "\n    " + "; ".join(_where(a, b) for a, b in zip(c, c[1:], strict=False))
        for c in cycles)
    assert not cycles, (f"{len(cycles)} import cycle(s) (module -> module it imports; the "
                        f"lines of those imports below each):\n{msg}\nbreak each by moving what "
                        "both sides need into a module of its own that imports neither")


@pytest.mark.parametrize("layer", LAYERS)
def test_no_upward_import(layer):
    """A layer imports nothing from a layer above it."""
    above = LAYERS[LAYERS.index(layer) + 1:]
    bad = [f"{_where(name, t)} ({name} imports {t})"
           for name in MODULES if name.split(".")[0] == layer
           for t, _ in GRAPH[name] if t.split(".")[0] in above]
    assert not bad, f"{layer} imports upward:\n" + "\n".join(sorted(set(bad)))
