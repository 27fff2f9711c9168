"""A moving start and re-planning (issue 35): a plan from a boat under way starts at its
velocity, steady; a re-plan starts where the boat is, keeps the sides already committed to,
and re-uses the old plan's NLP; the closed loop re-plans when a vessel does what nobody
predicted, and writes what it did (replans.csv, summary ``experiment.replans``)."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace

import numpy as np
import pytest

import asvtraj
from asvtraj.pipeline import PlanResult, plan
from asvtraj.replanning.closed_loop import (
    ReplanSettings,
    Target,
    sail_replanning,
    still_clear,
    stop_plan,
)
from asvtraj.replanning.replan import committed_sides, replan
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import positions
from asvtraj.simulate.replans import REPLANS_HEADER
from asvtraj.simulate.sailing import unsafe
from asvtraj.world.collision import build_world
from tests.problems import scenario_mapping

TWO_VESSELS = scenario_mapping("two_vessels")


@pytest.fixture(scope="module")
def crossing() -> PlanResult:
    (run,) = plan(asvtraj.load(TWO_VESSELS))
    assert run.status.ok, run.reason
    return run


def _state(run: PlanResult, t: float) -> np.ndarray:
    return run.trajectory.sample([t])[0][0]


def test_a_moving_start_begins_at_its_velocity_and_steady() -> None:
    # 0.8 m/s: a speed the plan's thrusts (less their reserve) can hold against the drag
    moving = scenario_mapping("open_water", start={"x": 4, "y": 10, "heading_deg": 0,
                                                    "surge": 0.8})
    (run,) = plan(asvtraj.load(moving))
    (rest,) = plan(asvtraj.load(scenario_mapping("open_water")))
    assert run.status.ok and rest.status.ok, (run.reason, rest.reason)
    first = run.trajectory.segments[0]
    assert first.x[0][3:] == pytest.approx([0.8, 0.0, 0.0], abs=1e-6)
    # The thrusts hold it steady: no acceleration at the first knot (a boat under way).
    assert first.xdot[0][3:] == pytest.approx([0.0, 0.0, 0.0], abs=1e-3)
    assert run.verification is not None and run.verification.passed
    assert run.trajectory.duration < rest.trajectory.duration  # already under way


def test_a_moving_start_outside_the_limits_is_refused() -> None:
    fast = scenario_mapping("open_water", start={"x": 4, "y": 10, "heading_deg": 0,
                                                  "surge": 2.5})
    with pytest.raises(asvtraj.ScenarioError, match=r"start\.surge"):
        asvtraj.load(fast)


def test_a_replan_starts_where_the_boat_is_and_keeps_the_sides(crossing: PlanResult) -> None:
    t = 0.3 * crossing.trajectory.duration
    state = _state(crossing, t) + np.array([0.4, -0.3, 0.05, 0.0, 0.0, 0.0])
    kept = committed_sides(crossing, after=t)
    again, info = replan(crossing, t, state)
    assert again.status.ok, again.reason
    assert info.basis == "warm" and info.trigger
    assert again.trajectory.t_start == pytest.approx(t)
    assert _state(again, t) == pytest.approx(state, abs=1e-6)
    assert dict(info.sides) == kept and not info.switched
    assert again.traffic is not None and again.traffic.passed
    assert again.verification is not None and again.verification.passed


def test_a_vessel_that_turns_is_planned_around(crossing: PlanResult) -> None:
    """The launch, crossing from starboard, stops dead short of the route: the re-plan
    keeps its domain."""
    t = 0.25 * crossing.trajectory.duration
    launch = crossing.scenario.traffic[1]
    start, here = positions(launch, [0.0, t])
    stopped = replace(launch, track=((0.0, *start), (t, *here), (t + 1000.0, *here)))
    again, _ = replan(crossing, t, _state(crossing, t),
                      traffic=(crossing.scenario.traffic[0], stopped))
    assert again.status.ok, again.reason
    check = again.traffic
    assert check is not None and check.passed, check.problems
    passage = check.passages[1]
    assert passage.vessel.track[-1][1:] == pytest.approx(here)
    assert passage.domain_clearance >= -0.05


def test_a_replan_within_the_plan_reuses_its_nlp(crossing: PlanResult) -> None:
    t = 0.3 * crossing.trajectory.duration
    first, _ = replan(crossing, t, _state(crossing, t))
    second, _ = replan(crossing, t + 0.5, _state(crossing, t + 0.5))
    assert first.status.ok and second.status.ok
    assert second.timings["build_s"] < 0.25 * max(first.timings["build_s"], 1e-3) + 0.05


def test_the_stop_plan_comes_to_rest_turning_to_starboard() -> None:
    state = np.array([10.0, 5.0, 0.0, 1.2, 0.0, 0.0])
    stop = stop_plan(state, 3.0)
    x = stop.sample([stop.t_start, stop.t_end])[0]
    assert x[0][:4] == pytest.approx(state[:4])
    assert x[1][3] == pytest.approx(0.0, abs=1e-9)  # at rest
    assert x[1][2] < state[2]  # turned to starboard (clockwise)


def test_the_closed_loop_replans_when_a_vessel_appears() -> None:
    """The plan knows only the ferry; the launch is first seen at 8 s: the loop re-plans for
    it at once (not at the next period, 10 s) and sails clear of it."""
    ferry_only = asvtraj.load(dict(TWO_VESSELS, traffic=TWO_VESSELS["traffic"][:1]))
    (run,) = plan(ferry_only, simulate=True)
    assert run.status.ok, run.reason
    launch = asvtraj.load(TWO_VESSELS).traffic[1]
    targets = [Target(ferry_only.traffic[0]), Target(launch, appears_s=8.0)]
    loop = sail_replanning(run, build_world(ferry_only), run.experiment.boat, targets,
                           ReplanSettings(every_s=5.0, realtime=False),
                           np.random.default_rng(3))
    first_after = next(r for r in loop.replans if r.t >= 8.0)
    assert first_after.trigger == "appeared" and first_after.t < 8.0 + 0.5
    assert "launch" in dict(first_after.sides)
    assert unsafe(loop.run) is None and not loop.conflicts
    assert len(loop.plans) == 1 + sum(r.status == "ok" for r in loop.replans)


@pytest.fixture(scope="module")
def replanned() -> asvtraj.Result:
    result = asvtraj.plan(asvtraj.load(TWO_VESSELS), simulate=True,  # not real time: the
                          replan=ReplanSettings(every_s=4.0, realtime=False))  # same every run
    assert result.ok, result.status
    return result


def test_simulate_replan_writes_the_replans(replanned: asvtraj.Result, tmp_path) -> None:
    result = replanned
    folder = asvtraj.write_run(result, tmp_path, figures=False)
    with open(folder / "replans.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == list(REPLANS_HEADER)
    assert {"t", "trigger", "solve_s", "status", "sides"} <= set(rows[0])
    times = [float(r["t"]) for r in rows]
    assert times == sorted(times) and len(rows) >= 3
    summary = json.loads((folder / "summary.json").read_text())
    replans = summary["experiment"]["replans"]
    solves = sorted(float(r["solve_s"]) for r in rows)
    assert replans["count"] == len(rows)
    assert replans["max_s"] == pytest.approx(solves[-1], abs=1e-3)
    assert replans["median_s"] == pytest.approx(float(np.median(solves)), abs=1e-3)
    assert replans["failed"] == sum(r["status"] != "ok" and r["basis"] != "kept" for r in rows)
    assert replans["kept"] == sum(r["basis"] == "kept" for r in rows)
    assert math.isfinite(replans["p95_s"])


def test_the_map_draws_each_plan_as_re_made_from_when_it_was_followed(
        replanned: asvtraj.Result) -> None:
    """map.png's re-made plans: one faint line a re-plan, each from where the boat began to
    follow it; Experiment.plan_at gives the plan followed at a time (the animation's)."""
    from matplotlib.figure import Figure

    from asvtraj.output import maps

    run = replanned.run
    e = run.experiment
    assert len(e.plans) == len(e.plans_from_s) >= 3
    assert list(e.plans_from_s) == sorted(e.plans_from_s)
    ax = Figure().add_subplot()
    maps.replanned(ax, maps.MapView(run, "clean"))
    assert len(ax.lines) == len(e.plans) - 1
    for line, plan_, t0 in zip(ax.lines, e.plans[1:], e.plans_from_s[1:], strict=True):
        x, _, _ = plan_.sample(np.array([max(t0, plan_.t_start)]))
        assert line.get_xdata()[0] == pytest.approx(x[0, 0])
        assert line.get_ydata()[0] == pytest.approx(x[0, 1])
    assert e.plan_at(e.plans_from_s[0]) is e.plans[0]
    assert e.plan_at(e.plans_from_s[2] + 1e-6) is e.plans[2]
    assert e.plan_at(e.plans_from_s[2] - 1e-6) is e.plans[1]


def test_a_failed_replan_keeps_a_plan_that_is_still_clear() -> None:
    """A re-plan can fail for the solver's sake in open water; the loop then keeps the plan
    it follows where that plan still keeps every vessel as observed outside its domain
    (still_clear), and stops only where it does not: the planned route is clear of the
    vessels it was planned for, and not of a barge moored on it."""
    scenario = asvtraj.load(TWO_VESSELS)
    (run,) = plan(scenario)
    assert run.ok, run.reason
    trajectory = run.back.trajectory
    assert still_clear(trajectory, 0.0, scenario.traffic, run)
    t, x, _, _ = trajectory.dense(4)
    middle = x[len(x) // 2]
    barge = TrafficVessel("barge", 5.0, 2.0, ((0.0, float(middle[0]), float(middle[1])),
                                               (1e4, float(middle[0]), float(middle[1]))))
    assert not still_clear(trajectory, 0.0, (*scenario.traffic, barge), run)
    assert still_clear(trajectory, float(t[-1]) + 1.0, (barge,), run)  # nothing left ahead
