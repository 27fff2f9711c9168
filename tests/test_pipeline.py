"""The back-end's fallbacks in the pipeline: sequential -> joint, and the rescue of a failed
objective from the other objective's trajectory."""

from __future__ import annotations

import pytest

from asvtraj import pipeline
from asvtraj.backend import strategies as backend
from asvtraj.backend.solve import SolveFailed
from asvtraj.backend.strategies import solve_joint, solve_route
from asvtraj.frontend.stages import front_end
from asvtraj.scenario.loader import load_scenario
from asvtraj.world.collision import build_world

from .conftest import PAPER_FIXED


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(PAPER_FIXED)


@pytest.fixture(scope="module")
def front(scenario):
    return front_end(scenario, build_world(scenario))


def _fail(*_args, **_kwargs):
    raise SolveFailed("infeasible", 2, "made to fail")


def test_sequential_failure_falls_back_on_a_joint_solve(scenario, front, monkeypatch) -> None:
    monkeypatch.setattr(backend, "solve_sequential", _fail)
    back = solve_route(pipeline.route_problem(scenario, front, "min_control"), "sequential")
    assert back.mode == "joint" and "sequential failed at segment 2" in back.fallback
    assert back.trajectory.segments[-1].x[-1, :2] == pytest.approx(front.route[-1], abs=1e-6)


def test_both_failures_are_reported_together(scenario, front, monkeypatch) -> None:
    monkeypatch.setattr(backend, "solve_sequential", _fail)
    monkeypatch.setattr(backend, "solve_joint", _fail)
    with pytest.raises(SolveFailed, match="jointly failed too"):
        solve_route(pipeline.route_problem(scenario, front, "min_control"), "sequential")


@pytest.mark.parametrize("objectives", [("min_acceleration",),
                                        ("min_control", "min_acceleration")])
def test_a_failed_objective_is_rescued_from_the_other(scenario, monkeypatch,
                                                      objectives) -> None:
    """min_acceleration's own solves all fail; its joint NLP started from the min_control
    trajectory (solved for the purpose, or reused) succeeds and is verified."""
    calls: list[str] = []
    route = backend.solve_route

    def failing_for_min_acceleration(spec, mode, settings):
        calls.append(spec.objective)
        if spec.objective == "min_acceleration":
            raise SolveFailed("infeasible", 3, "made to fail")
        return route(spec, mode, settings)

    monkeypatch.setattr(backend, "solve_route", failing_for_min_acceleration)
    results = {r.objective: r for r in pipeline.plan(scenario, objectives)}
    rescued = results["min_acceleration"]
    assert rescued.ok and rescued.verification.passed and rescued.mode == "joint"
    assert "from the min_control trajectory" in rescued.back.fallback
    assert calls.count("min_control") == 1  # reused when it was planned anyway
    # The rescue is the min_acceleration optimum, not the min_control trajectory it began at.
    spec = pipeline.route_problem(scenario, rescued.front, "min_acceleration")
    assert rescued.back.cost == pytest.approx(solve_joint(spec).cost, rel=1e-3)


def test_an_objective_that_cannot_be_rescued_keeps_its_failure(scenario, monkeypatch) -> None:
    monkeypatch.setattr(backend, "solve_route", _fail)
    [result] = pipeline.plan(scenario, ("min_acceleration",))
    assert result.status == "infeasible" and result.failed_segment == 2
    assert result.back is None and "made to fail" in result.reason
    assert "limits.segment_time_max = 35 s" in result.reason  # what the user can change


def test_a_time_limit_too_short_to_speed_up_is_infeasible_and_says_what_to_raise(tmp_path,
                                                                                 cli) -> None:
    """5 s per segment passes the straight-line check on the paper's waypoints (the longest
    leg, 7.8 m, takes 3.96 s at the speed limits), but not the dynamics: from rest the boat
    needs some 6 s for it. Ipopt proves it, and the message names the limits to raise."""
    path = tmp_path / "hurried.yaml"
    path.write_text(PAPER_FIXED.read_text().replace("segment_time_max: 35",
                                                    "segment_time_max: 5"))
    result = cli("plan", path, "--out", tmp_path / "out", "--no-figures")
    assert result.exit_code == 1 and "infeasible" in result.stderr
    message = " ".join(result.stderr.split())
    assert "limits.segment_time_max = 5 s" in message and "Raise a limit" in message
