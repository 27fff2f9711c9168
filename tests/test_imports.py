"""The package's import graph has no cycle, and the tests use the package's public names only.

The graph is read from the source with ``ast``: every ``import asvtraj...`` and ``from
asvtraj... import ...`` anywhere in a module, at its top or inside a function (an import
put in a function to dodge a circle is still a circle: it only moves the failure to the
first call). ``from asvtraj.x import y`` where ``y`` is a module is an edge to
``asvtraj.x.y``; importing a module also runs every package ``__init__`` above it, so those
are edges too.

Imports under ``if TYPE_CHECKING:`` are not edges: they never run, so they cannot close a
circle at import time, and they are how an annotation names a type from a module that
imports this one (the direction of stages is held for them too, by
``tests/test_layering.py``)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "asvtraj"
TESTS = ROOT / "tests"


def _module_name(path: Path, package: Path) -> str:
    parts = [package.name, *path.relative_to(package).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_checking_nodes(tree: ast.Module) -> set[int]:
    """ids of the nodes under an ``if TYPE_CHECKING:`` (or ``typing.TYPE_CHECKING``)."""
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING"):
            for inner in node.body:
                skipped.update(id(n) for n in ast.walk(inner))
    return skipped


def _absolute(node: ast.ImportFrom, module: str, is_package: bool) -> str:
    """The module a ``from ... import`` names, relative imports resolved."""
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def import_graph(package: Path) -> dict[str, set[str]]:
    """Each module of ``package`` (a directory) -> the package's modules it imports."""
    files = {_module_name(p, package): p for p in sorted(package.rglob("*.py"))}
    top = package.name

    def ours(name: str) -> bool:
        return name == top or name.startswith(top + ".")

    def with_packages(name: str) -> set[str]:
        """``name`` and each package above it (importing it runs their ``__init__``)."""
        parts = name.split(".")
        return {".".join(parts[:k]) for k in range(1, len(parts) + 1)} & set(files)

    graph: dict[str, set[str]] = {}
    for module, path in files.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        skipped = _type_checking_nodes(tree)
        named: set[str] = set()  # the modules the imports name
        for node in ast.walk(tree):
            if id(node) in skipped:
                continue
            if isinstance(node, ast.Import):
                named |= {a.name for a in node.names if ours(a.name)}
            elif isinstance(node, ast.ImportFrom):
                source = _absolute(node, module, path.name == "__init__.py")
                if ours(source):  # each name a submodule of ``source``, or a name in it
                    named |= {f"{source}.{a.name}" if f"{source}.{a.name}" in files
                              else source for a in node.names}
        # The packages above a named module run first; those above this module are running
        # already (a name taken from one of them is an edge, as it is named).
        above = {p for n in named for p in with_packages(n)} - with_packages(module)
        graph[module] = ((named & set(files)) | above) - {module}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as ``[a, b, ..., a]``, or None when it is acyclic."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state:
                cycle = visit(nxt)
                if cycle is not None:
                    return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            cycle = visit(node)
            if cycle is not None:
                return cycle
    return None


def test_the_package_imports_without_a_cycle() -> None:
    graph = import_graph(PACKAGE)
    assert len(graph) > 90 and any(graph.values())  # it read the package
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or ())


def test_the_cycle_check_finds_a_cycle_through_a_function(tmp_path: Path) -> None:
    """A tiny package whose circle closes only inside a function (and one that a
    TYPE_CHECKING import would close, which is not a cycle) is reported, with its path."""
    pkg = tmp_path / "fake"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from fake.sub import b\n")
    (pkg / "sub" / "b.py").write_text("import fake.c\n")
    (pkg / "c.py").write_text("def later():\n    from fake import a\n    return a\n")
    (pkg / "d.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                              "    from fake.e import E\n")
    (pkg / "e.py").write_text("from fake.d import *\nE = 1\n")
    (pkg / "sub" / "f.py").write_text("from fake.sub import b\nfrom . import g\n")
    (pkg / "sub" / "g.py").write_text("from fake import sub\n")
    graph = import_graph(pkg)
    assert graph["fake.a"] == {"fake.sub", "fake.sub.b"}
    assert graph["fake.d"] == set() and graph["fake.e"] == {"fake.d"}
    assert graph["fake.sub.f"] == {"fake.sub.b", "fake.sub.g"}  # fake.sub is running
    assert graph["fake.sub.g"] == {"fake.sub"}  # a name from its package: named
    cycle = find_cycle(graph)
    assert cycle == ["fake.a", "fake.sub.b", "fake.c", "fake.a"]
    graph["fake.c"] = set()
    assert find_cycle(graph) is None


def _private(name: str) -> bool:
    """``_x`` is private; ``__x__`` (``__version__``, ``__main__``) is not."""
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _private_imports(path: Path) -> list[str]:
    """``name (line n)`` for each private name (or module) a file imports from asvtraj."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] == "asvtraj":
            module = node.module or ""
            if any(_private(part) for part in module.split(".")):
                bad.append(f"{module} (line {node.lineno})")
            bad += [f"{module}.{a.name} (line {node.lineno})" for a in node.names
                    if _private(a.name)]
        elif isinstance(node, ast.Import):
            bad += [f"{a.name} (line {node.lineno})" for a in node.names
                    if a.name.split(".")[0] == "asvtraj" and
                    any(_private(part) for part in a.name.split("."))]
    return bad


def test_tests_import_public_names_only() -> None:
    """No test reaches for a private (``_``) name of the package: what a test needs, the
    package offers under a public name."""
    bad = {p.name: found for p in sorted(TESTS.rglob("*.py")) if (found := _private_imports(p))}
    assert not bad, f"private names imported: {bad}"


def test_the_private_import_check_finds_one(tmp_path: Path) -> None:
    sample = tmp_path / "test_sample.py"
    sample.write_text("from asvtraj.scenario.osm_water import read_osm, _hidden_helper\n"
                      "import asvtraj.world._hidden\nfrom asvtraj.api import plan\n"
                      "from asvtraj.__main__ import main\nfrom asvtraj import __version__\n"
                      "def later():\n    from asvtraj._internal import x\n")
    assert _private_imports(sample) == ["asvtraj.scenario.osm_water._hidden_helper (line 1)",
                                        "asvtraj.world._hidden (line 2)",
                                        "asvtraj._internal (line 7)"]
