"""Golden runs: the outputs of a few fixed plans, committed, so that a refactor can prove it
changed nothing (``tests/test_golden.py``). After an intended change of behaviour, rewrite
them with ``ASVTRAJ_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/test_golden.py`` and
commit the new files with the change that explains them."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from asvtraj.cli import app

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = Path(__file__).resolve().parent / "golden_runs"
# name -> the `asvtraj plan` arguments (after the scenario path)
CASES: dict[str, tuple[str, ...]] = {
    "paper": ("scenarios/paper.yaml", "--objective", "both", "--seed", "0"),
    "paper_fixed": ("scenarios/paper_fixed.yaml", "--objective", "both"),
}
OBJECTIVES = ("min_control", "min_acceleration")
# What may differ between two runs of the same plan: wall times, the machine, the path.
VOLATILE = ("timings", "versions", "source")


def stable_summary(path: Path) -> dict:
    """``summary.json`` without what a rerun may change (timings, versions, paths)."""
    data = json.loads(path.read_text())
    for key in VOLATILE:
        data.pop(key, None)
    for solve in (data.get("backend") or {}).get("solves", []):
        solve.pop("solve_s", None)
    return data


def run_case(name: str, out: Path) -> Path:
    """Plan golden case ``name`` into ``out``; return the scenario's output folder."""
    args = CASES[name]
    result = CliRunner().invoke(app, ["plan", str(ROOT / args[0]), *args[1:], "--out",
                                      str(out), "--no-figures"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return out / Path(args[0]).stem
