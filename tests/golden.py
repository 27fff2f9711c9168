"""Golden runs: the outputs of a few fixed plans, committed, so that a refactor can prove it
changed nothing (``tests/test_golden.py``). After an intended change of behaviour, rewrite
them with ``ASVTRAJ_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/test_golden.py`` and
commit the new files with the change that explains them.

**How close is the same.** Two runs on one machine agree byte for byte
(``tests/test_robustness.py`` holds that). Another machine does not: a different CPU, BLAS
build or thread count changes the order of Ipopt's (MUMPS's) floating-point sums, so its
iterates, and everything downstream, differ in their last digits. Measured on an AMD EPYC
against the machine that wrote these files: at most 1.3e-6 in ``trajectory.csv`` (columns
whose values reach 20), 5.9e-7 s in segment times, the 10th digit of ``drift_m``. A change of
behaviour worth catching moves them by 1e-3 or more (a margin of 0.3 m moved trajectories
by centimetres; a changed time weight moves segment times by tenths of a second). So numbers
are held to :data:`RTOL` of the largest magnitude in their column (or of the value, in
``summary.json``), with :data:`ATOL` as a floor for values near zero, and times to
:data:`TIME_TOL`: 10x the noise measured, 100x below a real change. What is not floating
point is compared exactly: headers, keys, row and segment counts, status words, flags.
"""

from __future__ import annotations

import csv
import json
import math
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
RTOL = 1e-5  # of a column's (or a value's) magnitude
ATOL = 1e-7  # floor, for values near zero (m, rad, N, ...)
TIME_TOL = 1e-4  # s, knot and segment times
# How many iterations Ipopt took is not part of the answer: on the AMD EPYC one solve took
# 56 where these files say 85, and the trajectories still agreed to 1e-6.
SOLVER_STEPS = ("iterations", "solve_s")


def stable_summary(path: Path) -> dict:
    """``summary.json`` (or a golden run's copy) without what a rerun may change (timings,
    versions, paths, Ipopt's step counts)."""
    data = json.loads(path.read_text())
    for key in VOLATILE:
        data.pop(key, None)
    for solve in (data.get("backend") or {}).get("solves", []):
        for key in SOLVER_STEPS:
            solve.pop(key, None)
    return data


def run_case(name: str, out: Path) -> Path:
    """Plan golden case ``name`` into ``out``; return the scenario's output folder."""
    args = CASES[name]
    result = CliRunner().invoke(app, ["plan", str(ROOT / args[0]), *args[1:], "--out",
                                      str(out), "--no-figures"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return out / Path(args[0]).stem


def _close(a: float, b: float, scale: float, tol: float = RTOL) -> bool:
    return abs(a - b) <= ATOL + tol * scale


def csv_differences(got: Path, want: Path) -> list[str]:
    """Where ``got`` differs from ``want`` (trajectory.csv) beyond the tolerances above."""
    rows_got = list(csv.reader(got.open()))
    rows_want = list(csv.reader(want.open()))
    if rows_got[0] != rows_want[0]:
        return [f"header {rows_got[0]} != {rows_want[0]}"]
    if len(rows_got) != len(rows_want):
        return [f"{len(rows_got) - 1} rows, want {len(rows_want) - 1}"]
    header, out = rows_want[0], []
    body_got, body_want = rows_got[1:], rows_want[1:]
    for j, name in enumerate(header):
        col_got = [r[j] for r in body_got]
        col_want = [r[j] for r in body_want]
        if name == "segment":
            if col_got != col_want:
                out.append("segment numbers differ")
            continue
        a, b = [float(v) for v in col_got], [float(v) for v in col_want]
        scale = max(max(abs(v) for v in b), 1.0 if name == "t" else 0.0)
        tol_abs = TIME_TOL if name == "t" else None
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            ok = abs(x - y) <= tol_abs if tol_abs is not None else _close(x, y, scale)
            if not ok:
                out.append(f"row {i + 1} {name}: {x!r} against {y!r}")
                break
    return out


def summary_differences(got: object, want: object, where: str = "") -> list[str]:
    """Where two ``summary.json`` mappings differ beyond the tolerances above."""
    if isinstance(want, dict):
        if not isinstance(got, dict) or set(got) != set(want):
            return [f"{where}: keys {sorted(got) if isinstance(got, dict) else got} against "
                    f"{sorted(want)}"]
        return [d for k in want for d in summary_differences(got[k], want[k],
                                                             f"{where}.{k}" if where else k)]
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            return [f"{where}: {got!r} against {want!r}"]
        scale = max((abs(v) for v in want if _number(v)), default=0.0)
        out = []
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            if _number(w) and _number(g) and isinstance(w, float):
                tol = TIME_TOL if "time" in where else None
                ok = abs(g - w) <= tol if tol is not None else _close(g, w, scale)
                if not ok:
                    out.append(f"{where}[{i}]: {g!r} against {w!r}")
            else:
                out += summary_differences(g, w, f"{where}[{i}]")
        return out
    leaf = where.rsplit(".", 1)[-1]
    if isinstance(want, float) and _number(got):
        if "time" in leaf and not leaf.endswith("weight"):
            return [] if abs(got - want) <= TIME_TOL else [f"{where}: {got!r} against {want!r}"]
        return [] if _close(got, want, abs(want)) else [f"{where}: {got!r} against {want!r}"]
    return [] if got == want and type(got) is type(want) else \
        [f"{where}: {got!r} against {want!r}"]


def _number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and \
        math.isfinite(value)
