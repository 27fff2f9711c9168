"""Data flows one way: a module may import only asvtraj modules of lower rank
(docs/architecture.md)."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "asvtraj"

# One module per line, lowest first: docs/architecture.md explains each one's place.
RANK = {
    "__init__": -1,
    "errors": 0, "vessel": 0, "tolerances": 0,
    "safe_yaml": 0.5, "workers": 0.5, "geo": 0.7,
    "geometry": 1,
    "scenario": 2, "schema": 2.2, "charts": 2.3, "loader": 2.5,
    "world": 3, "margins": 3.5,
    "rrtstar": 4, "reference": 4, "generate": 4,
    "waypoints": 5,
    "corridors": 6,
    "berth": 6.5,
    "frontend": 6.8,
    "dynamics": 7,
    "trajectory": 8, "integrate": 8.2,
    "problem": 8.5,
    "transcription": 9,
    "solve": 9.3,
    "backend": 9.6,
    "calibration": 10, "verify": 10,
    "simulate": 11,
    "pipeline": 12,
    "plots": 13,
    "report": 14, "exports": 14.5,
    "compare": 15,
    "cli": 17,
    "__main__": 18,
}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("asvtraj"):
            parts = node.module.split(".")
            if len(parts) > 1:
                found.add(parts[1])
            else:
                found.update(a.name for a in node.names if (PACKAGE / f"{a.name}.py").exists())
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("asvtraj."):
                    found.add(alias.name.split(".")[1])
    return found


def test_every_module_has_a_rank() -> None:
    modules = {p.stem for p in PACKAGE.glob("*.py")}
    assert modules <= set(RANK), f"give these modules a rank: {modules - set(RANK)}"


def test_imports_only_go_down() -> None:
    bad = []
    for path in PACKAGE.glob("*.py"):
        me = path.stem
        for other in _imports(path):
            if other != "__init__" and RANK[other] >= RANK[me] and me != "__init__":
                bad.append(f"{me} (rank {RANK[me]}) imports {other} (rank {RANK[other]})")
    assert not bad, "\n".join(bad)


def test_only_world_imports_fcl() -> None:
    for path in PACKAGE.glob("*.py"):
        tree = ast.parse(path.read_text())
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
        if "fcl" in names:
            assert path.stem == "world", f"{path.stem} imports fcl"
