"""The import graph: no circles, nothing below the CLI imports the CLI, layers point one way.

Every module of the package is parsed (``ast``, nothing is imported) and every import
statement is an edge, including imports made inside functions; imports under
``if TYPE_CHECKING:`` only are not edges (they never run). ``from a.b import c`` is an edge
to ``a.b.c`` when that is a module, else to ``a.b``. Importing ``a.b.c`` also runs the
package ``a.b``'s ``__init__``, but that implicit edge is not counted: a package that
re-exports its modules would otherwise be a circle with each of them.

The brief's layering: ``forces`` imports neither ``vpp`` nor ``sim``; ``logs`` takes plain
arrays and records (it imports no ``vpp``/``sim``); nothing outside ``yachtsim.cli``
imports ``yachtsim.cli``.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

import yachtsim

ROOT = Path(__file__).resolve().parents[1]


def module_files(bases: dict[str, Path]) -> dict[str, Path]:
    """Module name -> file, for every ``.py`` under each base folder (import prefix -> folder)."""
    found: dict[str, Path] = {}
    for prefix, base in bases.items():
        for p in base.rglob("*.py"):
            rel = p.relative_to(base).with_suffix("").parts
            if any(part.startswith(".") or part == "__pycache__" for part in rel):
                continue
            if rel[-1] == "__init__":
                rel = rel[:-1]
            found[".".join((prefix, *rel))] = p
    return found


def _package_files() -> dict[str, Path]:
    """Every module of the one import package (the checkout's folders as installed)."""
    bases = {"yachtsim": ROOT / "yachtsim"}
    bases.update({f"yachtsim.{n}": ROOT / n for n in yachtsim.SUBPACKAGES})
    return module_files(bases)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST, module: str, is_package: bool) -> list[tuple[str, int]]:
    """(imported module, line) for every import that can run, skipping TYPE_CHECKING blocks.

    ``from a.b import c`` gives ``a.b.c`` when that is a module of the package, else ``a.b``
    (resolved against the package's files by :func:`import_graph`)."""
    out: list[tuple[str, int]] = []

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            out.extend((a.name, node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".")
                base = base[:len(base) - node.level + (1 if is_package else 0)]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            out.extend((f"{name}.{a.name}\0{name}", node.lineno) for a in node.names)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return out


def import_graph(files: dict[str, Path]) -> dict[str, dict[str, int]]:
    """module -> {imported module of the package: line of its first import}."""
    graph: dict[str, dict[str, int]] = {}
    for mod, path in files.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        edges: dict[str, int] = {}
        for name, line in _imports(tree, mod, path.name == "__init__.py"):
            target, _, parent = name.partition("\0")
            if target not in files:
                target = parent or target
            if target in files and target != mod:
                edges.setdefault(target, line)
        graph[mod] = edges
    return graph


def find_cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = 0

    def strong(v: str) -> None:
        nonlocal counter
        index[v] = low[v] = counter
        counter += 1
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, {}):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return sorted(out)


def _describe(graph: dict[str, dict[str, int]], comp: list[str]) -> str:
    members = set(comp)
    return "; ".join(f"{a} -> {b} (line {ln})" for a in comp
                     for b, ln in sorted(graph[a].items()) if b in members)


#: layer -> the layers its modules may import ("root" is ``yachtsim/__init__.py`` and the
#: modules beside it that every package uses: ``files.py``, ``cache.py``).
ALLOWED = {
    "root": {"root"},
    "scenarios": {"root", "scenarios"},
    "forces": {"root", "forces"},
    "logs": {"root", "logs"},
    "vpp": {"root", "forces", "logs", "vpp"},
    "sim": {"root", "forces", "logs", "scenarios", "vpp", "sim"},
    "cli": {"root", "forces", "logs", "scenarios", "vpp", "sim", "cli"},
}


def layer(module: str) -> str:
    """``forces``, ``vpp``, ``sim``, ``logs``, ``scenarios``, ``cli`` (with ``__main__``), or
    ``root`` (``yachtsim`` itself and its other modules: files, cache)."""
    parts = module.split(".")
    if len(parts) > 1 and parts[1] in (*yachtsim.SUBPACKAGES, "cli"):
        return parts[1]
    return "cli" if parts[-1] == "__main__" else "root"


def layer_violations(graph: dict[str, dict[str, int]]) -> list[str]:
    return sorted(f"{a} -> {b} (line {ln})" for a, edges in graph.items()
                  for b, ln in edges.items() if layer(b) not in ALLOWED[layer(a)])


def test_no_import_cycles():
    graph = import_graph(_package_files())
    cycles = find_cycles(graph)
    assert not cycles, "import circles:\n" + "\n".join(_describe(graph, c) for c in cycles)


def test_imports_point_down_the_layers():
    """forces imports neither vpp nor sim; logs takes plain arrays; only the CLI imports the
    CLI (vpp/exports.py, vpp/polar.py, vpp/plots.py once imported yachtsim.cli.common)."""
    graph = import_graph(_package_files())
    assert set(map(layer, graph)) == set(ALLOWED)
    bad = layer_violations(graph)
    assert not bad, "imports pointing up a layer:\n" + "\n".join(bad)


def _write(root: Path, files: dict[str, str]) -> dict[str, Path]:
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text, encoding="utf-8")
    return module_files({"yachtsim": root / "yachtsim"} | {
        f"yachtsim.{n}": root / n for n in ("forces", "vpp", "sim", "logs", "scenarios")
        if (root / n).is_dir()})


def test_the_checks_fire_on_a_constructed_package(tmp_path):
    """A circle made by an import inside a function is found; one closed only under
    TYPE_CHECKING is not; ``from pkg import mod`` is an edge to the module; relative imports
    resolve; an upward import (forces -> sim, vpp -> cli) is reported."""
    files = _write(tmp_path, {
        "yachtsim/__init__.py": "",
        "yachtsim/cli/__init__.py": "",
        "yachtsim/cli/common.py": "from yachtsim.forces import a\n",
        "forces/__init__.py": "",
        "forces/a.py": "def f():\n    from yachtsim.forces.b import g\n    return g\n",
        "forces/b.py": "from yachtsim.forces import a\n\ng = 1\n",
        "forces/c.py": ("from typing import TYPE_CHECKING\nfrom . import d\n"
                        "if TYPE_CHECKING:\n    from yachtsim.forces.c2 import X\n"),
        "forces/c2.py": "from yachtsim.forces.c import d\n",
        "forces/d.py": "import yachtsim.sim.e\n",
        "sim/__init__.py": "",
        "sim/e.py": "",
        "vpp/__init__.py": "",
        "vpp/exports.py": "def w():\n    from yachtsim.cli.common import a\n    return a\n",
    })
    graph = import_graph(files)
    assert graph["yachtsim.forces.c"] == {"yachtsim.forces.d": 2}
    assert graph["yachtsim.forces.c2"] == {"yachtsim.forces.c": 1}
    assert find_cycles(graph) == [["yachtsim.forces.a", "yachtsim.forces.b"]]
    assert "yachtsim.forces.a -> yachtsim.forces.b (line 2)" in _describe(
        graph, find_cycles(graph)[0])
    assert layer_violations(graph) == ["yachtsim.forces.d -> yachtsim.sim.e (line 1)",
                                       "yachtsim.vpp.exports -> yachtsim.cli.common (line 2)"]


if __name__ == "__main__":
    g = import_graph(_package_files())
    for c in find_cycles(g):
        print(_describe(g, c))


#: libraries that `yachtsim run` and `yachtsim polar` do not use (scipy.interpolate alone
#: cost 0.54 s a process before the C1 interpolation of forces/interp.py replaced it; numba
#: is used (the compiled kernel), and numba itself imports scipy and scipy.linalg)
HEAVY = ("scipy.interpolate", "scipy.optimize", "scipy.integrate", "matplotlib", "dask",
         "distributed", "pandas", "pyarrow", "bokeh")


@pytest.mark.slow
@pytest.mark.parametrize("argv", [
    ["polar", "yd41", "--tws-kn", "10", "--twa-deg", "90", "-o", "{tmp}/p.json"],
    ["run", "tack", "--dt", "0.1", "-o", "{tmp}/t.mcap"],
], ids=["polar", "run"])
def test_run_and_polar_do_not_import_what_they_do_not_use(argv, tmp_path):
    code = ("import runpy, sys\n"
            f"sys.argv = ['yachtsim'] + {[a.format(tmp=tmp_path) for a in argv]!r}\n"
            "try:\n    runpy.run_module('yachtsim', run_name='__main__')\n"
            "except SystemExit as e:\n    code = e.code\n"
            f"print('HEAVY', sorted(m for m in {HEAVY!r} if m in sys.modules), code)\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    line = [x for x in out.stdout.splitlines() if x.startswith("HEAVY")]
    assert line, out.stderr[-2000:]
    assert line[-1] in ("HEAVY [] 0", "HEAVY [] None"), line[-1]
