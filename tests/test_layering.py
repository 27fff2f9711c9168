"""Data flows one way: a stage (subpackage) imports only the stages upstream of it, and the
modules inside a stage import each other without cycles (docs/architecture.md)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "asvtraj"

# The stages, upstream first; a stage may import the stages of lower rank and itself.
RANK = {
    "errors": 0, "tolerances": 0, "workers": 0,
    "geometry": 1,
    "scenario": 2,
    "world": 3,
    "traffic": 4,
    "frontend": 5,
    "backend": 6,
    "check": 7,
    "simulate": 8,
    "pipeline": 9,
    "replanning": 10,
    "output": 11,
    "api": 12, "batch": 12,
    "cli": 13,
    "__main__": 14,
}


def _stage(path: Path, package: Path = PACKAGE) -> str:
    return path.relative_to(package).parts[0].removesuffix(".py")


def _module(path: Path) -> str:
    parts = ["asvtraj", *path.relative_to(PACKAGE).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_checking_lines(tree: ast.Module) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for inner in node.body:
                lines.update(range(inner.lineno, inner.end_lineno + 1))
    return lines


def _imports(path: Path, runtime_only: bool = False) -> set[str]:
    """The asvtraj modules ``path`` imports (``asvtraj.backend.dynamics``, ...)."""
    tree = ast.parse(path.read_text())
    skip = _type_checking_lines(tree) if runtime_only else set()
    found: set[str] = set()
    for node in ast.walk(tree):
        if getattr(node, "lineno", None) in skip:
            continue
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("asvtraj"):
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names
                         if (PACKAGE.parent / f"{node.module}.{a.name}".replace(".", "/")).exists()
                         or (PACKAGE.parent / (f"{node.module}.{a.name}".replace(".", "/")
                                               + ".py")).exists())
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("asvtraj."))
    return {m for m in found if m != "asvtraj"}


def _sources() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if p != PACKAGE / "__init__.py")


def test_every_stage_has_a_rank_and_a_row_in_the_architecture() -> None:
    stages = {_stage(p) for p in _sources()}
    assert stages <= set(RANK), f"give these stages a rank: {stages - set(RANK)}"
    table = (ROOT / "docs" / "architecture.md").read_text()
    first_cells = [row.split("|")[1] for row in table.splitlines() if row.startswith("| `")]
    listed = {name for cell in first_cells for name in re.findall(r"`(\w+)(?:/|\.py)`", cell)}
    missing = {s for s in stages if s != "__main__"} - listed
    assert not missing, f"docs/architecture.md has no row for: {missing}"


def _violations(sources: list[Path], package: Path = PACKAGE) -> list[str]:
    bad = []
    for path in sources:
        me = _stage(path, package)
        for module in _imports(path):
            other = module.split(".")[1]
            if other != me and RANK[other] >= RANK[me]:
                bad.append(f"{path.relative_to(package)} (stage {me}, rank {RANK[me]}) "
                           f"imports {module} (stage {other}, rank {RANK[other]})")
    return bad


def test_stages_import_only_upstream() -> None:
    bad = _violations(_sources())
    assert not bad, "\n".join(bad)


def test_modules_of_a_stage_import_each_other_without_cycles() -> None:
    graph = {_module(p): {m for m in _imports(p, runtime_only=True)
                          if m.split(".")[:2] == _module(p).split(".")[:2]} - {_module(p)}
             for p in _sources()}
    done: set[str] = set()

    def visit(node: str, trail: list[str]) -> None:
        if node in trail:
            raise AssertionError("import cycle: " + " -> ".join(trail[trail.index(node):]
                                                                + [node]))
        if node in done:
            return
        for nxt in sorted(graph.get(node, ())):
            visit(nxt, [*trail, node])
        done.add(node)

    for node in sorted(graph):
        visit(node, [])


def test_the_layering_check_finds_a_downstream_import(tmp_path) -> None:
    """A world module that reaches for the figures, even inside a function, is reported;
    one that reads the geometry is not."""
    (tmp_path / "world").mkdir()
    bad = tmp_path / "world" / "bad.py"
    bad.write_text("def f():\n    from asvtraj.output.maps import map_figure\n")
    good = tmp_path / "world" / "good.py"
    good.write_text("from asvtraj.geometry.shapes import Box\n")
    found = _violations([bad, good], tmp_path)
    assert len(found) == 1 and "world/bad.py" in found[0] and "asvtraj.output.maps" in found[0]


def test_only_the_collision_world_imports_fcl() -> None:
    for path in _sources():
        tree = ast.parse(path.read_text())
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
        if "fcl" in names:
            assert path == PACKAGE / "world" / "collision.py", f"{path} imports fcl"


def test_no_module_is_long_without_a_reason() -> None:
    """~400 lines at most, unless the module says at its top why it is longer; never 500."""
    for path in _sources():
        lines = path.read_text().count("\n")
        assert lines <= 500, f"{path.relative_to(ROOT)}: {lines} lines"
        if lines > 410:
            head = path.read_text()[:1500].lower()
            assert "longer than" in head, \
                f"{path.relative_to(ROOT)}: {lines} lines and no reason at its top"
