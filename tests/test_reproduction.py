"""The paper's Table I reproduced, within stated tolerances, and results/paper/ kept current.

Tolerances (issue 5): total times within 5 %, average speed within 10 %, minimum-control
segment times each within 25 %, average control input within 25 %, hull collision-free. The
paper's minimum obstacle distance (1.22 m) is not checked: its own waypoint (8, 10) lies
0.80 m from the left cuboid's corner (7.2, 10), so no trajectory through it can keep 1.22 m.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from asvtraj.batch.compare import (
    COLUMNS,
    PAPER_ROWS,
    TIMING_COLUMNS,
    paper_jobs,
    read_table,
    run_batch,
    write_table,
)
from asvtraj.pipeline import plan
from asvtraj.scenario.loader import load_scenario

from .conftest import PAPER_FIXED, ROOT
from .golden import ATOL, RTOL, TIME_TOL

PAPER = {
    "min_control": {"avg_speed": 0.4512, "avg_control_input": 8.3, "total_time": 49.21,
                    "segment_times": (14.76, 10.01, 10.36, 14.07)},
    "min_acceleration": {"avg_speed": 0.503, "avg_control_input": 10.21, "total_time": 48.12},
}
COMMITTED = ROOT / "results" / "paper"


@pytest.fixture(scope="module")
def ours():
    s = load_scenario(PAPER_FIXED)
    return {r.objective: r for r in plan(s, ("min_control", "min_acceleration"),
                                         mode="sequential")}


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_table_one_within_tolerances(ours, objective) -> None:
    r, paper = ours[objective], PAPER[objective]
    assert r.ok, r.reason
    v = r.verification
    assert v.total_time == pytest.approx(paper["total_time"], rel=0.05)
    assert v.avg_speed == pytest.approx(paper["avg_speed"], rel=0.10)
    assert v.avg_control_input == pytest.approx(paper["avg_control_input"], rel=0.25)
    assert v.min_hull_clearance > 0.0
    if "segment_times" in paper:
        for got, want in zip(r.back.trajectory.segment_times, paper["segment_times"],
                             strict=True):
            assert got == pytest.approx(want, rel=0.25)


def test_waypoint_8_10_caps_the_obstacle_distance(ours) -> None:
    # The README's arithmetic: (8, 10) is 0.8 m from the corner (7.2, 10).
    assert math.hypot(8 - 7.2, 10 - 10) == pytest.approx(0.8)
    for r in ours.values():
        assert r.verification.min_obstacle_distance <= 0.8 + 1e-9


def test_mean_thrust_cannot_be_below_drag_times_speed(ours) -> None:
    # Over a rest-to-rest run, integral tau_u dt = Xu * integral u dt + m * integral(-v r) dt,
    # so the time-average control input is about Xu * avg_speed = 20 * 0.4512 = 9.02 N for the
    # paper's own speed: its 8.3 N cannot be met with D = diag(20, 20, 20).
    r = ours["min_control"]
    assert r.verification.avg_control_input >= 0.97 * 20.0 * r.verification.avg_speed


def _numeric(value: str) -> list[float] | str:
    try:
        return [float(x) for x in value.split()]
    except ValueError:
        return value


def test_committed_results_match_a_fresh_reproduction(tmp_path) -> None:
    committed = read_table(COMMITTED / "comparison.csv")
    fresh = read_table(_reproduce(tmp_path) / "comparison.csv")
    assert len(committed) == len(fresh) == 6
    for old, new in zip(committed, fresh, strict=True):
        for column in COLUMNS:
            if column in TIMING_COLUMNS:
                continue
            a, b = _numeric(old[column]), _numeric(new[column])
            if isinstance(a, list) and isinstance(b, list) and a and b:
                # Another machine's floating point moves these in their last digits only
                # (tests/golden.py measures and argues the tolerances).
                if column in ("total_time", "segment_times"):
                    assert a == pytest.approx(b, rel=0, abs=TIME_TOL), column
                else:
                    assert a == pytest.approx(b, rel=RTOL, abs=ATOL), column
            else:
                assert a == b, column
    for row in committed:
        run = COMMITTED / row["folder"] / row["objective"]
        for name in ("map.png", "states.png", "summary.json", "trajectory.csv"):
            assert (run / name).is_file(), run / name
    for name in ("comparison.md", "comparison.png"):
        assert (COMMITTED / name).is_file()


def _reproduce(out: Path) -> Path:
    """What `make reproduce` (`asvtraj compare --out results/paper`) writes."""
    write_table(run_batch(paper_jobs(), out), out, PAPER_ROWS, "fresh")
    return out
