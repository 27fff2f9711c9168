"""The Python API (CONTRACT.md, round 3): the README's example runs as written, and the
calls give exactly what the command line gives."""

from __future__ import annotations

import csv
import re
import subprocess
import sys

import numpy as np
import pytest

import asvtraj
from asvtraj.errors import ScenarioError, Status

from .conftest import BASE, PAPER, ROOT
from .golden import stable_summary


@pytest.fixture(scope="module")
def paper_results():
    return asvtraj.plan(asvtraj.load(PAPER), objective="both")


def test_the_readme_example_runs(tmp_path, monkeypatch) -> None:
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    example = next(b for b in blocks if "asvtraj.write_run" in b)
    monkeypatch.chdir(ROOT)
    example = example.replace('"results/"', repr(str(tmp_path)))
    namespace: dict = {}
    exec(compile(example, "README.md", "exec"), namespace)  # noqa: S102 - our own README
    assert namespace["result"].status is Status.OK
    assert set(namespace["both"]) == {"min_control", "min_acceleration"}
    again, state = namespace["again"], namespace["state"]
    assert again.status is Status.OK and again.trajectory.t[0] == 20.0
    assert [again.trajectory.x[0], again.trajectory.y[0]] == pytest.approx(state[:2], abs=1e-6)
    assert (tmp_path / "paper" / "min_control" / "trajectory.csv").is_file()


def test_public_names_are_few_and_import_light() -> None:
    assert set(asvtraj.__all__) == {"load", "plan", "replan", "write_run", "Result",
                                    "ReplanSettings", "Scenario", "ScenarioError", "Status",
                                    "TrajectoryColumns", "__version__"}
    for name in asvtraj.__all__:
        assert getattr(asvtraj, name) is not None
    code = ("import sys, asvtraj; heavy = [m for m in ('casadi', 'fcl', 'matplotlib', "
            "'scipy') if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]", out


def test_the_trajectory_is_the_csv_and_write_run_writes_what_the_cli_writes(
        paper_results, tmp_path, cli) -> None:
    result = paper_results["min_control"]
    assert result.ok and result.reason is None and result.objective == "min_control"
    folder = asvtraj.write_run(result, tmp_path / "api")
    assert folder == tmp_path / "api" / "paper" / "min_control"
    rows = list(csv.reader((folder / "trajectory.csv").open()))
    assert tuple(rows[0]) == result.trajectory.columns
    table = np.array([[float(v) for v in row] for row in rows[1:]])
    np.testing.assert_allclose(result.trajectory.as_array(), table, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(result.trajectory.segment, table[:, 0].astype(int))
    assert result.summary["avg_speed"] == stable_summary(folder / "summary.json")["avg_speed"]
    # The command line, the same scenario and seed: the same bytes.
    assert cli("plan", PAPER, "--objective", "min_control", "--out",
               tmp_path / "cli").exit_code == 0
    ours, theirs = folder, tmp_path / "cli" / "paper" / "min_control"
    assert (ours / "trajectory.csv").read_bytes() == (theirs / "trajectory.csv").read_bytes()
    assert stable_summary(ours / "summary.json") == stable_summary(theirs / "summary.json")
    assert {p.name for p in ours.iterdir()} == {p.name for p in theirs.iterdir()}


def test_both_objectives_come_as_a_mapping_and_write_together(paper_results, tmp_path) -> None:
    assert set(paper_results) == {"min_control", "min_acceleration"}
    assert all(r.ok for r in paper_results.values())
    folders = asvtraj.write_run(paper_results, tmp_path, figures=False, exports="ros2")
    assert set(folders) == set(paper_results)
    for objective, folder in folders.items():
        assert folder.name == objective and (folder / "path.yaml").is_file()
        assert not (folder / "map.png").exists()


def test_sampling_follows_the_scheme_and_matches_the_resampled_csv(paper_results,
                                                                   tmp_path) -> None:
    trajectory = paper_results["min_acceleration"].trajectory
    knots = trajectory.sample(trajectory.t[:5])
    np.testing.assert_allclose(knots.x, trajectory.x[:5], atol=1e-12)
    folder = asvtraj.write_run(paper_results["min_acceleration"], tmp_path, figures=False,
                               dt=0.5)
    rows = list(csv.reader((folder / "trajectory_resampled.csv").open()))
    # (the CSV's 10 digits may put the last time a hair past the end)
    t = np.clip([float(r[1]) for r in rows[1:]], trajectory.t[0], trajectory.t[-1])
    x = np.array([float(r[2]) for r in rows[1:]])
    np.testing.assert_allclose(trajectory.sample(t).x, x, rtol=1e-9, atol=1e-9)


def test_a_failed_plan_is_a_status_and_bad_input_an_exception(write) -> None:
    bad = write(BASE + "obstacles:\n  - {type: cylinder, center: [5, 5], radius: -1}\n")
    with pytest.raises(ScenarioError, match="radius"):
        asvtraj.load(bad)
    with pytest.raises(ValueError, match="min_control"):
        asvtraj.plan(asvtraj.load(PAPER), objective="fastest")
    data = {"name": "in_code", "area": {"x": [0, 20], "y": [0, 20]},
            "start": {"x": 2, "y": 5, "heading_deg": 0},
            "goal": {"x": 18, "y": 15, "heading_deg": 0},
            "obstacles": [{"type": "cuboid", "center": [10, 10], "size": [20, 0.6]}]}
    result = asvtraj.plan(asvtraj.load(data))
    assert not result.ok and result.status is Status.NO_PATH
    assert result.trajectory is None and result.summary["status"] == "no_path"
    assert "not reachable" in result.reason or "RRT*" in result.reason
