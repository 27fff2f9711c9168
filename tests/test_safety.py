"""Safe in water: plans made for the current the scenario states, a margin beyond the hull
kept where the water allows, and Monte-Carlo trials that sail each plan on boats the planner
did not know."""

from __future__ import annotations

import csv
import json
import math
import re
from dataclasses import replace

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from asvtraj.backend.dynamics import Hydro, earth_to_body, station_keeping
from asvtraj.backend.windows import goal_pose
from asvtraj.frontend.stages import front_end
from asvtraj.geometry.distance import footprint_signed_distance
from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.obstacles import Cuboid
from asvtraj.output.console import margin_line
from asvtraj.pipeline import plan
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.scenario.records import Environment
from asvtraj.scenario.vessel import KINGFISHER
from asvtraj.simulate.boat import SimBoat
from asvtraj.simulate.experiment import sail
from asvtraj.simulate.trials import TRIAL_CURRENT, draw_trials
from asvtraj.world.collision import build_world
from asvtraj.world.margins import DEFAULT_MARGIN, plan_margins
from asvtraj.world.space import safety_radius

from .conftest import PAPER, SCENARIOS

MARINA = SCENARIOS / "marina.yaml"
HARBOUR = SCENARIOS / "harbour.yaml"
CROSS = Environment(current=(0.0, 0.2))  # 0.2 m/s to the north, across the paper's route


def _paper_in_a_current():
    return replace(load_scenario(PAPER), name="paper_current", environment=CROSS)


@pytest.fixture(scope="module")
def known_current():
    """Plans made for a known current, sailed on the simulator's boat: the paper map in a
    0.2 m/s cross current, and the two harbour-like maps in their own currents and winds."""
    out = {}
    for scenario in (_paper_in_a_current(), load_scenario(MARINA), load_scenario(HARBOUR)):
        for r in plan(scenario, ("min_control", "min_acceleration"), simulate=True):
            out[(scenario.name, r.objective)] = r
    return out


@pytest.mark.parametrize("name", ["paper_current", "marina", "harbour"])
@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_a_plan_for_a_known_current_is_tracked_within_10_cm(known_current, name,
                                                            objective) -> None:
    r = known_current[(name, objective)]
    assert r.ok, r.reason
    closed = r.experiment.closed.metrics
    assert closed.max_cross_track < 0.1
    assert closed.max_tracking_error < 0.1
    assert closed.min_hull_clearance > 0.0 and closed.min_area_margin > 0.0
    assert not closed.collided
    # Even the thrusts alone, replayed open loop, follow a plan made for the current.
    assert r.experiment.open.metrics.max_cross_track < 0.5


def test_the_plan_allows_for_the_current() -> None:
    calm = load_scenario(PAPER)
    (unaware,) = plan(calm, ("min_control",))
    (aware,) = plan(_paper_in_a_current(), ("min_control",))
    a, b = unaware.back.trajectory, aware.back.trajectory
    assert not np.allclose(a.segments[0].F, b.segments[0].F)  # different thrusts
    # A plan that ignores the current drifts when its thrusts are replayed in it; the plan
    # made for it does not.
    world = build_world(calm)
    boat = SimBoat.of(calm.vessel, calm.simulation, CROSS)
    drift_unaware = sail(a, replace(calm, environment=CROSS), world, boat, closed_loop=False)
    drift_aware = sail(b, replace(calm, environment=CROSS), world, boat, closed_loop=False)
    assert drift_unaware.metrics.max_cross_track > 1.0
    assert drift_aware.metrics.max_cross_track < 0.3


def test_no_current_leaves_the_plan_unchanged() -> None:
    calm = load_scenario(PAPER)
    still = replace(calm, environment=Environment(current=(0.0, 0.0), wind=(0.0, 0.0)))
    (a,), (b,) = plan(calm, ("min_control",)), plan(still, ("min_control",))
    for sa, sb in zip(a.back.trajectory.segments, b.back.trajectory.segments, strict=True):
        assert np.array_equal(sa.x, sb.x) and np.array_equal(sa.F, sb.F)


def test_arriving_in_a_current_means_holding_station_facing_it(known_current) -> None:
    """At the goal the boat is at rest over ground, heading into the push of the current
    and wind (a boat that cannot push sideways holds station no other way), with the thrust
    that holds it there."""
    r = known_current[("paper_current", "min_control")]
    s = r.scenario
    last = r.back.trajectory.segments[-1]
    x, thrust = last.x[-1], last.F[-1]
    c, w = s.environment.current, s.environment.wind
    ground = np.array(earth_to_body(x[2], *c)) + x[3:5]  # body frame, over ground
    assert np.abs(ground).max() < 1e-6 and abs(x[5]) < 1e-6
    psi, _, hold = station_keeping(Hydro.of(s.vessel), s.optimizer.model, c, w)
    assert math.isclose(math.cos(x[2] - psi), 1.0, abs_tol=1e-9)
    assert goal_pose(r.problem).heading == pytest.approx(psi)
    # It faces into the current: the current pushes it astern.
    assert math.cos(psi) * c[0] + math.sin(psi) * c[1] == pytest.approx(-0.2)
    assert thrust == pytest.approx(hold, abs=1e-6)
    assert r.verification.passed


def test_the_cross_track_error_is_the_distance_to_the_planned_path(known_current) -> None:
    r = known_current[("marina", "min_control")]
    run = r.experiment.closed
    _, dense, _, _ = r.back.trajectory.dense(20)
    a, b = dense[:-1, :2], dense[1:, :2]
    for k in range(0, len(run.t), 97):  # brute force over every leg of the path
        p = run.state[k, :2]
        ab = b - a
        w = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(
            np.einsum("ij,ij->i", ab, ab), 1e-18), 0.0, 1.0)
        assert run.cross_track[k] == pytest.approx(
            float(np.min(np.hypot(*(p - (a + w[:, None] * ab)).T))), abs=1e-12)


# -- the margin ------------------------------------------------------------------------------

def _hull_clearance_to(obstacle, trajectory, vessel) -> float:
    _, dense, _, _ = trajectory.dense(4)
    corners = hull_corners(dense[:, :3], vessel.length, vessel.width)
    return min(footprint_signed_distance(obstacle, c) for c in corners)


def test_the_default_margin_is_kept_on_open_water() -> None:
    s = load_scenario(PAPER)
    for r in plan(s, ("min_control", "min_acceleration")):
        assert r.ok
        assert r.front.margins.adaptive and r.front.margins.wanted == DEFAULT_MARGIN
        assert r.verification.min_hull_clearance >= DEFAULT_MARGIN
        assert r.margin_kept.where is None
        assert margin_line(r) == f"margin {DEFAULT_MARGIN:.2f} m kept along the whole trajectory"


def _gap_data(gap: float, margin: float | None = None) -> dict:
    """A wall across a 30 x 12 m area with one gap of ``gap`` m between its two halves."""
    half = (12.0 - gap) / 2.0
    planner = {"seed": 0} if margin is None else {"seed": 0, "margin": margin}
    return {
        "name": "gap", "area": {"x": [0, 30], "y": [0, 12]}, "vessel": "kingfisher",
        "start": {"x": 3, "y": 6, "heading_deg": 0}, "goal": {"x": 27, "y": 6, "heading_deg": 0},
        "obstacles": [{"type": "cuboid", "center": [15, half / 2], "size": [2, half]},
                      {"type": "cuboid", "center": [15, 12 - half / 2], "size": [2, half]}],
        "planner": planner}


def test_a_passage_too_narrow_for_the_margin_keeps_what_fits_and_says_so(tmp_path, cli) -> None:
    disc = safety_radius(load_scenario(PAPER).vessel, 0.0) + 0.05  # the route's disc
    gap = 2.0 * disc + 0.4  # open, with 0.4 m to spare: not enough for 2 x 0.3 m
    s = parse_scenario(_gap_data(gap))
    results = plan(s, ("min_control", "min_acceleration"))
    for r in results:
        assert r.ok, r.reason
        m = r.front.margins
        assert m.obstacles[0] == m.obstacles[1] == pytest.approx(0.1)  # a quarter of 0.4 m
        assert "passage" in m.limits["obstacles[0]"].because
        for i in (0, 1):  # each wall half keeps its own margin
            assert _hull_clearance_to(s.obstacles[i], r.back.trajectory, s.vessel) >= \
                m.obstacles[i]
        # Held along the gap, the hull itself keeps more than the disc's margin there.
        assert r.margin_kept.least >= 0.1
    # The same margin demanded everywhere closes the passage.
    (strict,) = plan(parse_scenario(_gap_data(gap, DEFAULT_MARGIN)), ("min_control",))
    assert strict.status == "no_path"
    # What the user reads: the line after the table, and summary.json.
    path = tmp_path / "gap.yaml"
    path.write_text(yaml.safe_dump(_gap_data(gap)))
    run = cli("plan", path, "--out", tmp_path / "out", "--no-figures")
    assert run.exit_code == 0
    assert "min_control: margin 0.30 m kept" in run.stdout
    summary = json.loads((tmp_path / "out" / "gap" / "min_control" / "summary.json").read_text())
    margins = summary["frontend"]["margins"]
    assert margins["wanted"] == DEFAULT_MARGIN and margins["least"] == pytest.approx(0.1)
    assert margins["least_at"] in ("obstacles[0]", "obstacles[1]")
    assert {r["where"] for r in margins["reduced"]} == {"obstacles[0]", "obstacles[1]"}
    assert summary["min_hull_clearance"] >= margins["kept_along_trajectory"]["least"] >= 0.1


def test_an_end_near_an_obstacle_stays_an_end_the_planner_starts_from() -> None:
    """A start the planner's disc fits at without a margin needs no berth leg with one."""
    base = load_scenario(PAPER)
    disc = safety_radius(base.vessel, 0.0) + 0.05
    s = replace(base, start=replace(base.start, x=2.2 - disc - 0.1, y=8.0, heading=math.pi / 2))
    world = build_world(s)
    margins = plan_margins(s, world, disc)
    assert margins.obstacles[0] == pytest.approx(0.1, abs=1e-5)
    assert "start" in margins.limits["obstacles[0]"].because
    fe = front_end(s, world)
    assert fe.departure is None  # no berth leg


def test_a_map_that_plans_only_without_the_margin_drops_it() -> None:
    """Given waypoints that pass nearer an obstacle than the margin: planned without it."""
    s = load_scenario(PAPER)
    above = 10.0 + safety_radius(s.vessel, 0.0) + 0.1  # 0.1 m beyond the disc from the
    # first cuboid's top (y = 10), whose margin is 0.2 m
    s = replace(s, waypoints=((4.7, above), (9.0, above), (11.5, 2.5)))
    (r,) = plan(s, ("min_control",))
    assert r.ok, r.reason
    assert r.front.margins.dropped and "obstacles[0]" in r.front.margins.dropped
    assert "margin dropped" in margin_line(r)


@settings(max_examples=40, deadline=None)
@given(gap=st.floats(0.0, 2.0), yaw_deg=st.floats(0.0, 90.0), dy=st.floats(-3.0, 3.0))
def test_grown_obstacles_leave_half_of_a_passage_s_spare_room(gap, yaw_deg, dy) -> None:
    """However the square corners of grown cuboids meet, a passage the planner's disc
    passes keeps at least half of its spare room."""
    disc = safety_radius(load_scenario(PAPER).vessel, 0.0) + 0.05
    need = 2.0 * disc
    a = {"type": "cuboid", "center": [10, 10], "size": [3, 3]}
    s = parse_scenario({
        "name": "pair", "area": {"x": [0, 40], "y": [0, 20]}, "vessel": "kingfisher",
        "start": {"x": 2, "y": 2, "heading_deg": 0}, "goal": {"x": 38, "y": 2, "heading_deg": 0},
        "obstacles": [a, {"type": "cuboid", "center": [0, 0], "size": [3, 3],
                          "yaw_deg": yaw_deg}]})
    world0 = build_world(s)
    # Place the second one so that its gap to the first is need + gap.
    def at(x: float) -> Cuboid:
        return Cuboid((x, 10.0 + dy), (3.0, 3.0), math.radians(yaw_deg))

    lo, hi = 10.0, 30.0
    target = need + gap
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        width = footprint_signed_distance(at(mid), world0.obstacles[0].corners)
        lo, hi = (mid, hi) if width < target else (lo, mid)
    s = replace(s, obstacles=(s.obstacles[0], at(hi)))
    world = build_world(s)
    width = footprint_signed_distance(s.obstacles[1], s.obstacles[0].corners)
    m = plan_margins(s, world, disc)
    grown = m.world(world)
    left = footprint_signed_distance(grown.obstacles[1], grown.obstacles[0].corners)
    assert left >= need + 0.5 * (width - need) - 1e-6
    assert 0.0 <= min(m.obstacles) <= max(m.obstacles) <= DEFAULT_MARGIN


# -- Monte-Carlo trials ---------------------------------------------------------------------

def test_trial_draws_are_seeded_bounded_and_independent_of_their_count() -> None:
    few, many = draw_trials(3, 7, 30.0), draw_trials(20, 7, 30.0)
    assert few == many[:3]  # trial k is the same whatever the count
    assert draw_trials(3, 8, 30.0) != few
    for t in many:
        assert math.hypot(*t.current) <= TRIAL_CURRENT
        assert 0.9 <= t.mass_factor <= 1.1
        assert all(0.8 <= f <= 1.2 for f in t.damping_factors)
        assert t.gusts[-1][0] >= 30.0  # the gusts last the whole run
    speeds = [math.hypot(*t.current) for t in many]
    assert max(speeds) > 0.5 * TRIAL_CURRENT  # the draws do reach strong currents


def test_simulate_trials_writes_what_the_trials_did(tmp_path, cli) -> None:
    path = tmp_path / "short.yaml"
    path.write_text(
        "name: short\narea: {x: [0, 16], y: [0, 10]}\nvessel: kingfisher\n"
        "start: {x: 2, y: 5, heading_deg: 0}\ngoal: {x: 13, y: 6, heading_deg: 0}\n"
        "obstacles: [{type: cylinder, center: [7.5, 3], radius: 1}]\n")
    run = cli("simulate", path, "--out", tmp_path / "a", "--trials", "3", "--seed", "4",
              "--workers", "2")
    assert run.exit_code == 0, run.output
    assert "3 trials (seed 4): 0 collided" in run.stdout
    folder = tmp_path / "a" / "short" / "min_control"
    with (folder / "trials.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [int(r["trial"]) for r in rows] == [0, 1, 2]
    assert all(float(r["current_speed"]) <= TRIAL_CURRENT for r in rows)
    assert (folder / "trials.png").is_file()
    trials = json.loads((folder / "summary.json").read_text())["experiment"]["trials"]
    assert trials["runs"] == 3 and trials["collided"] == 0 and trials["seed"] == 4
    cross = [float(r["max_cross_track"]) for r in rows]
    assert trials["max_cross_track_m"]["max"] == pytest.approx(max(cross), rel=1e-6)
    assert trials["max_cross_track_m"]["p50"] == pytest.approx(float(np.median(cross)),
                                                               rel=1e-6)
    for key in ("final_error_m", "min_hull_clearance_m"):
        assert set(trials[key]) >= {"p50", "p95", "max"}
    # Seeded: the same seed sails the same trials, on one process or two.
    again = cli("simulate", path, "--out", tmp_path / "b", "--trials", "3", "--seed", "4",
                "--workers", "1", "--no-figures")
    assert again.exit_code == 0
    assert (tmp_path / "b" / "short" / "min_control" / "trials.csv").read_bytes() == \
        (folder / "trials.csv").read_bytes()


def _real_paper():
    """The paper's map with the real Kingfisher (its measured drag) instead of the paper's."""
    return replace(load_scenario(PAPER), name="paper_real", vessel=KINGFISHER)


@pytest.mark.slow
@pytest.mark.parametrize(("load", "at_the_goal"), [
    (lambda: load_scenario(PAPER), False), (_real_paper, True),
    (lambda: load_scenario(MARINA), False), (lambda: load_scenario(HARBOUR), False)],
    ids=["paper", "paper_real_drag", "marina", "harbour"])
def test_twenty_trials_in_an_unknown_current_do_not_collide(load, at_the_goal) -> None:
    """``simulate --trials 20``: a current of up to 0.2 m/s nobody told the planner of, gusts,
    mass and damping spread, start errors; with the default margin, no trial touches
    anything or leaves the area (the marina and the harbour sail the real Kingfisher).

    One exception, measured and reported: on the paper's map the goal lies 1.0 m from the
    area's south edge, and the real Kingfisher, coming to rest there at the goal heading
    (east) in an unknown current of 0.14-0.18 m/s setting south, is pushed 0.3-0.5 m towards
    the edge before its controller has turned it into the current: 4 of the 40 trials (seed
    0) cross the edge, by 0.02-0.17 m, all within 1.5 m of the goal. Those runs are reported
    (``unsafe_in_simulation``, as they should be); an obstacle touched, or the area left
    anywhere else or by more, fails.
    """
    results = plan(load(), ("min_control", "min_acceleration"), simulate=True,
                   trials=20, workers=None)
    for r in results:
        t = r.experiment.trials
        assert len(t.runs) == 20
        assert all(run.row["min_hull_clearance"] > 0.0 for run in t.runs), r.objective
        if not at_the_goal:
            assert r.ok and t.collided == 0, r.reason
            assert all(run.row["min_area_margin"] > 0.0 for run in t.runs)
            continue
        assert r.ok or r.status == "unsafe_in_simulation", r.reason
        goal = np.array(r.scenario.goal.xy)
        for run in t.runs:
            if run.row["min_area_margin"] > 0.0:
                continue
            near = re.search(r"leaves the area at t = [\d.]+ s near \(([-\d.]+), ([-\d.]+)\)",
                             run.unsafe)
            assert near and run.row["min_area_margin"] > -0.25, run.unsafe
            assert np.hypot(*(np.array([float(near[1]), float(near[2])]) - goal)) < 1.5


@pytest.mark.slow
def test_the_real_boat_follows_its_plans_round_chelsea_piers() -> None:
    """600 m past the piers of the Hudson in a 0.2 m/s ebb, the real Kingfisher's drag known
    to the planner: closed loop within 0.1 m, the hull clear, both objectives."""
    scenario = load_scenario(SCENARIOS / "chelsea_piers.yaml")
    assert scenario.vessel == KINGFISHER
    for r in plan(scenario, ("min_control", "min_acceleration"), simulate=True,
                  workers=None):
        assert r.ok, r.reason
        closed = r.experiment.closed.metrics
        assert closed.max_cross_track <= 0.1 and not closed.collided, r.objective
