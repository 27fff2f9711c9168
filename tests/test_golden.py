"""Refactors change no output: fixed plans give byte-identical trajectories and the same
summaries (apart from timings) as the committed golden runs (``tests/golden.py``)."""

from __future__ import annotations

import json
import os
import shutil

import pytest

from .golden import CASES, GOLDEN, OBJECTIVES, run_case, stable_summary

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
        assert (got / "trajectory.csv").read_bytes() == (want / "trajectory.csv").read_bytes(), \
            f"{name}/{objective}: trajectory.csv differs from the golden run"
        assert stable_summary(got / "summary.json") == \
            json.loads((want / "summary.json").read_text()), \
            f"{name}/{objective}: summary.json differs from the golden run"
