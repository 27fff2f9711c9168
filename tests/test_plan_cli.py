"""`asvtraj plan` end to end through the CLI: files, metrics recomputed from the CSV,
failures, atomic output."""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest
from typer.testing import CliRunner

from asvtraj.backend.solve import SolveFailed
from asvtraj.cli import app
from asvtraj.errors import PlanningFailed, ScenarioError, Status
from asvtraj.geometry.distance import point_signed_distance
from asvtraj.output import run_files as report
from asvtraj.output.exports.runs import ExportError
from asvtraj.scenario.loader import load_scenario

from .conftest import BASE, PAPER_FIXED
from .golden import stable_summary
from .helpers import dense_from_csv, read_csv

HEADER = "segment,t,x,y,psi,u,v,r,u_dot,v_dot,r_dot,tau_u,tau_r,F1,F2"
CONTRACT_KEYS = {"scenario", "objective", "status", "model", "vessel", "waypoints", "corridors",
                 "segment_times", "total_time", "path_length", "avg_speed",
                 "min_obstacle_distance", "min_hull_clearance", "avg_control_input", "timings"}
VESSEL_KEYS = {"mass", "inertia_z", "damping", "half_beam_b", "length", "width", "thrust_min",
               "thrust_max"}


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs")
    result = CliRunner().invoke(app, ["plan", str(PAPER_FIXED), "--objective", "both",
                                      "--out", str(out)], catch_exceptions=False)
    return result, out / "paper_fixed"


def test_plan_both_objectives_writes_the_contract_files(planned) -> None:
    result, folder = planned
    assert result.exit_code == 0, result.output
    assert "min_control" in result.stdout and "avg m/s" in result.stdout
    for objective in ("min_control", "min_acceleration"):
        d = folder / objective
        assert {p.name for p in d.iterdir()} == {"trajectory.csv", "summary.json", "map.png",
                                                 "states.png"}
        assert (d / "trajectory.csv").read_text().splitlines()[0] == HEADER
        summary = json.loads((d / "summary.json").read_text())
        assert set(summary) >= CONTRACT_KEYS
        assert set(summary["vessel"]) >= VESSEL_KEYS
        assert summary["status"] == "ok" and summary["objective"] == objective
        assert summary["model"] == "fossen"
        assert {"frontend_s", "backend_s", "total_s"} <= set(summary["timings"])
        assert len(summary["backend"]["solves"]) == 4
        assert all(sv["iterations"] > 0 for sv in summary["backend"]["solves"])
        assert summary["verification"]["passed"] is True
        for png in ("map.png", "states.png"):
            assert (d / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(folder.glob(".*"))  # no temporary folders left behind


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_csv_reloads_to_the_summary_metrics(planned, objective) -> None:
    _, folder = planned
    header, data = read_csv(folder / objective / "trajectory.csv")
    summary = json.loads((folder / objective / "summary.json").read_text())
    seg, t = data[:, 0], data[:, 1]
    assert np.all(np.diff(t) >= -1e-12)  # time order
    for i in range(1, 4):  # the last row of segment i is the first of segment i + 1
        last, first = data[seg == i][-1], data[seg == i + 1][0]
        assert last[1:] == pytest.approx(first[1:], abs=1e-8)
    ts, xs, taus = dense_from_csv(data)
    total = ts[-1] - ts[0]
    length = np.hypot(*np.diff(xs[:, :2], axis=0).T).sum()
    assert summary["total_time"] == pytest.approx(total, rel=1e-6)
    assert summary["path_length"] == pytest.approx(length, rel=1e-5)
    assert summary["avg_speed"] == pytest.approx(length / total, rel=1e-5)
    effort = np.trapezoid(np.hypot(taus[:, 0], taus[:, 1]), ts) / total
    assert summary["avg_control_input"] == pytest.approx(effort, rel=1e-5)
    s = load_scenario(PAPER_FIXED)
    nearest = min(point_signed_distance(o, xs[:, :2]).min() for o in s.obstacles)
    assert summary["min_obstacle_distance"] == pytest.approx(nearest, abs=1e-5)
    assert summary["segment_times"] == pytest.approx(
        [data[seg == i][-1, 1] - data[seg == i][0, 1] for i in range(1, 5)], abs=1e-8)
    # tau is the allocation of the thrusts: tau_u = F1 + F2, tau_r = b (F1 - F2).
    assert data[:, 11] == pytest.approx(data[:, 13] + data[:, 14], abs=1e-8)
    assert data[:, 12] == pytest.approx(0.381 * (data[:, 13] - data[:, 14]), abs=1e-8)


def test_planning_failure_exits_1_and_names_the_segment(tmp_path, cli) -> None:
    path = tmp_path / "slow.yaml"
    path.write_text(BASE + "limits: {segment_time_max: 3}\nwaypoints: [[10, 8]]\n"
                    "corridors: [{}, {}]\n")
    result = cli("plan", path, "--out", tmp_path / "out")
    assert result.exit_code == 1, result.output
    assert "segment 1" in result.stderr and "time_limit" in result.stderr
    assert "Traceback" not in result.output
    summary = json.loads((tmp_path / "out" / "test" / "min_control" / "summary.json").read_text())
    assert summary["status"] == "time_limit" and summary["failed_segment"] == 1
    assert not (tmp_path / "out" / "test" / "min_control" / "trajectory.csv").exists()


def test_bad_objective_is_bad_input(cli) -> None:
    result = cli("plan", PAPER_FIXED, "--objective", "fastest")
    assert result.exit_code == 2 and "fastest" in result.output


def test_interrupted_write_leaves_nothing_half_written(tmp_path, monkeypatch) -> None:
    runner = CliRunner()
    out = tmp_path / "out"
    first = runner.invoke(app, ["plan", str(PAPER_FIXED), "--out", str(out)])
    assert first.exit_code == 0
    before = (out / "paper_fixed" / "min_control" / "summary.json").read_text()

    def broken(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "save", broken)
    second = runner.invoke(app, ["plan", str(PAPER_FIXED), "--out", str(out)])
    assert second.exit_code != 0
    folder = out / "paper_fixed"
    assert [p.name for p in folder.iterdir()] == ["min_control"]  # no temporary folder left
    assert (folder / "min_control" / "summary.json").read_text() == before
    assert math.isfinite(json.loads(before)["total_time"])


def test_both_objectives_on_worker_processes_write_what_one_process_writes(tmp_path) -> None:
    """`plan --objective both` solves, checks and writes each objective on a worker of its
    own (on a machine with two cores or more); one process (--workers 1) must write the same
    bytes, figures and exports included."""
    serial = tmp_path / "serial"
    again = CliRunner().invoke(app, ["plan", str(PAPER_FIXED), "--objective", "both",
                                     "--out", str(serial), "--workers", "1", "--export",
                                     "ros2", "--dt", "0.5"], catch_exceptions=False)
    assert again.exit_code == 0, again.output
    parallel = tmp_path / "parallel"
    result = CliRunner().invoke(app, ["plan", str(PAPER_FIXED), "--objective", "both",
                                      "--out", str(parallel), "--export", "ros2", "--dt",
                                      "0.5"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    for objective in ("min_control", "min_acceleration"):
        a, b = serial / "paper_fixed" / objective, parallel / "paper_fixed" / objective
        names = sorted(p.name for p in a.iterdir())
        assert names == sorted(p.name for p in b.iterdir())
        assert {"map.png", "states.png", "trajectory_resampled.csv"} <= set(names)
        for name in names:
            if name != "summary.json":
                assert (a / name).read_bytes() == (b / name).read_bytes(), name
        assert stable_summary(b / "summary.json") == stable_summary(a / "summary.json")


@pytest.mark.parametrize("error", [
    ScenarioError.one("harbour.yaml", "obstacles[2].radius", "must be > 0, got -1", line=9),
    PlanningFailed(Status.NO_PATH, "the goal is walled in", 3),
    SolveFailed(Status.INFEASIBLE, 2, "corridor (x) at knot 7"),
    ExportError("gpx needs the scenario's origin")])
def test_errors_cross_to_and_from_worker_processes(error) -> None:
    """What a worker raises reaches the command line whole (its message, its exit status)."""
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is type(error) and str(again) == str(error)
    assert getattr(again, "exit_code", None) == getattr(error, "exit_code", None)


def test_workers_run_their_linear_algebra_on_one_thread_unless_the_user_says(monkeypatch) -> None:
    """Workers run one per core: each gets OMP_NUM_THREADS=1 (Ipopt's MUMPS), where the user
    did not set it; a value the user set is kept."""
    import os

    from asvtraj import workers

    monkeypatch.setenv("OMP_NUM_THREADS", "3")
    workers.context()
    assert os.environ["OMP_NUM_THREADS"] == "3"
    monkeypatch.delenv("OMP_NUM_THREADS")
    workers.context()
    assert os.environ["OMP_NUM_THREADS"] == workers.WORKER_THREADS == "1"
    with workers.pool(1) as executor:
        assert executor.submit(os.getenv, "OMP_NUM_THREADS").result() == "1"
