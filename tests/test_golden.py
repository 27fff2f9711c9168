"""Refactors change no output: fixed plans give the committed golden runs' trajectories and
summaries, to the tolerances of ``tests/golden.py`` (a different machine's floating point
cannot break them; a change of behaviour does), and the same keys, counts and words exactly.
"""

from __future__ import annotations

import json
import os
import shutil

import pytest

from .golden import (
    CASES,
    GOLDEN,
    OBJECTIVES,
    csv_differences,
    run_case,
    stable_summary,
    summary_differences,
)

UPDATE = os.environ.get("ASVTRAJ_UPDATE_GOLDEN") == "1"


@pytest.mark.parametrize("name", list(CASES))
def test_outputs_match_the_golden_run(name, tmp_path) -> None:
    folder = run_case(name, tmp_path)
    for objective in OBJECTIVES:
        got, want = folder / objective, GOLDEN / name / objective
        if UPDATE:
            want.mkdir(parents=True, exist_ok=True)
            shutil.copy(got / "trajectory.csv", want / "trajectory.csv")
            (want / "summary.json").write_text(
                json.dumps(stable_summary(got / "summary.json"), indent=2) + "\n")
            continue
        wrong = csv_differences(got / "trajectory.csv", want / "trajectory.csv")
        assert not wrong, f"{name}/{objective}: trajectory.csv: {wrong[:5]}"
        wrong = summary_differences(stable_summary(got / "summary.json"),
                                    stable_summary(want / "summary.json"))
        assert not wrong, f"{name}/{objective}: summary.json: {wrong[:5]}"


def test_the_tolerances_catch_a_real_change(tmp_path) -> None:
    """A millimetre in one position, a hundredth of a second in one time, a changed word:
    each is caught; a change in the seventh digit is not."""
    want = GOLDEN / "paper_fixed" / "min_control"
    rows = (want / "trajectory.csv").read_text().splitlines()
    header, first = rows[0].split(","), rows[5].split(",")
    for column, delta, caught in (("x", 1e-3, True), ("t", 0.01, True), ("x", 1e-7, False),
                                  ("F1", 2e-7, False)):
        edited = list(first)
        j = header.index(column)
        edited[j] = repr(float(edited[j]) + delta)
        path = tmp_path / "trajectory.csv"
        path.write_text("\n".join([rows[0], *rows[1:5], ",".join(edited), *rows[6:]]) + "\n")
        assert bool(csv_differences(path, want / "trajectory.csv")) is caught, (column, delta)
    summary = json.loads((want / "summary.json").read_text())
    assert not summary_differences(summary, summary)
    for key, value in (("status", "infeasible"), ("avg_speed", summary["avg_speed"] * 1.001),
                       ("total_time", summary["total_time"] + 0.01)):
        assert summary_differences({**summary, key: value}, summary), key
    assert not summary_differences({**summary, "avg_speed": summary["avg_speed"] * (1 + 1e-7)},
                                   summary)
