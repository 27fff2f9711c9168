"""The front-end: routes taut to their homotopy's optimum, box chains that hold them and keep
the hull clear, straight lines taken at once, and failures that say what was measured."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asvtraj.errors import PlanningFailed, ScenarioError
from asvtraj.frontend.berth import holds_hull
from asvtraj.frontend.corridors import Polyline
from asvtraj.frontend.no_path import no_path_reason
from asvtraj.frontend.reference import shortest_path
from asvtraj.frontend.rrtstar import STRETCH_PER_OBSTACLE, plan_path
from asvtraj.frontend.stages import ROUTE_SLACK, front_end
from asvtraj.geometry.distance import footprint_signed_distance
from asvtraj.geometry.hull import hull_corners
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.world.collision import build_world
from asvtraj.world.space import DiscSpace, edge_radius

from .conftest import BASE, PAPER, PAPER_FIXED

# m: the exact shortest path for the planner's disc (0.844 m) among the obstacles grown by
# their default margins (asvtraj.world.margins)
PAPER_OPTIMUM = 22.314


@pytest.fixture(scope="module")
def paper_runs():
    s = load_scenario(PAPER)
    world = build_world(s)
    return s, world, [front_end(s, world, seed=seed) for seed in range(10)]


def _route_length(fe) -> float:
    return float(np.linalg.norm(np.diff(fe.route, axis=0), axis=1).sum())


def test_paper_routes_are_within_half_a_percent_of_the_optimum(paper_runs) -> None:
    s, world, runs = paper_runs
    grown = runs[0].margins.world(world)  # the world the front-end plans in
    # The reference keeps the disc off the area's edges; the planner keeps the half beam.
    area = grown.area.shrunk(edge_radius(s.vessel, 0.0) - runs[0].safety_radius)
    # The paper's goal lies 1 m from the area's edge, too near for a final approach (whose
    # start must let the hull turn freely): the search ends at the goal.
    assert all(fe.arrival is None for fe in runs)
    optimum = shortest_path(grown.obstacles, area, s.start.xy, s.goal.xy,
                            runs[0].safety_radius).length
    assert optimum == pytest.approx(PAPER_OPTIMUM, abs=0.005)
    for seed, fe in enumerate(runs):
        assert optimum - 1e-6 <= _route_length(fe) <= 1.005 * optimum, seed


def _check_segments(s, world, fe) -> None:
    """Every box clear for the planner's disc and inside the limits; the route between two
    junctions inside its box; each junction in both boxes it joins; the last segment ends at
    the goal."""
    line = Polyline(fe.route)
    ends = [np.array(s.start.xy), *[seg.end for seg in fe.segments]]
    for i, seg in enumerate(fe.segments):
        box = seg.corridor
        assert fe.corridor_limits.contains_box(box, 1e-9), i
        if seg.heading is not None:  # a berth leg or the final approach: the held hull is
            # what must be clear (test_berth.py holds holds_hull to brute force)
            region = box if seg.lane is None else seg.lane.corners()
            assert holds_hull(world, region, s.goal.heading if not seg.heading.at_start
                              else s.start.heading, seg.heading.tol, s.vessel, 0.0), i
            continue
        assert world.box_hits(box, fe.safety_radius * (1 - 1e-9)) == [], i
        if fe.margins is not None:  # and clear of the obstacles grown by their margins
            assert fe.margins.world(world).box_hits(box, fe.safety_radius * (1 - 1e-9)) == [], i
        a, b = (_arc(line, p) for p in (ends[i], ends[i + 1]))
        assert box.contains(line.piece(a, b), 1e-9), i
        if i + 1 < len(fe.segments):
            assert fe.segments[i + 1].corridor.contains(seg.end, 1e-9), i
    assert fe.segments[-1].end == pytest.approx(s.goal.xy)
    assert fe.segments[-1].end_fixed


def _arc(line: Polyline, point) -> float:
    """Arc length of the route point nearest ``point`` (projected onto each leg)."""
    a, b = line.points[:-1], line.points[1:]
    d = b - a
    w = np.clip(np.einsum("ij,ij->i", point - a, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
    gaps = np.linalg.norm(a + w[:, None] * d - point, axis=1)
    k = int(np.argmin(gaps))
    return float(line.cumulative[k] + w[k] * np.linalg.norm(d[k]))


def test_every_box_of_every_chain_is_hull_safe(paper_runs) -> None:
    s, world, runs = paper_runs
    for fe in runs:
        _check_segments(s, world, fe)
    # ... and, independently of the world, the hull at any heading anywhere in a box is clear.
    rng = np.random.default_rng(0)
    for seg in runs[0].segments:
        box = seg.corridor
        centres = np.column_stack([rng.uniform(box.x_min, box.x_max, 60),
                                   rng.uniform(box.y_min, box.y_max, 60),
                                   rng.uniform(-math.pi, math.pi, 60)])
        for corners in hull_corners(centres, s.vessel.length, s.vessel.width):
            for o in s.obstacles:
                assert footprint_signed_distance(o, corners) >= -1e-9


def test_junctions_closer_than_a_hull_length_are_box_changes(paper_runs) -> None:
    """Every junction is where the corridor changes, unless it is a time-limit cut of one
    box's stretch, and those are far apart."""
    s, world, runs = paper_runs
    for fe in runs:
        segs = fe.segments
        for i in range(len(segs) - 1):
            if segs[i].corridor == segs[i + 1].corridor:  # a cut within one box
                before = segs[i - 1].end if i > 0 else np.array(s.start.xy)
                assert np.linalg.norm(segs[i].end - before) >= s.vessel.length


def test_the_route_keeps_its_slack_beyond_the_corridor_radius(paper_runs) -> None:
    s, world, runs = paper_runs
    for fe in runs:
        assert fe.route_radius == pytest.approx(fe.safety_radius + ROUTE_SLACK)
        for a, b in zip(fe.route[:-1], fe.route[1:], strict=True):
            assert world.capsule_free(a, b, fe.route_radius * (1 - 1e-9))


def test_same_seed_same_route(paper_runs) -> None:
    s, world, runs = paper_runs
    again = front_end(s, world, seed=3)
    np.testing.assert_array_equal(again.route, runs[3].route)
    assert [seg.corridor for seg in again.segments] == [seg.corridor for seg in
                                                          runs[3].segments]


def test_the_rrt_stops_when_its_cost_has_settled(paper_runs) -> None:
    s, _, runs = paper_runs
    for fe in runs:
        r = fe.rrt
        assert r.stopped == "settled" and r.iterations < r.cap
        stretch = max(500, r.first_solution_iteration, STRETCH_PER_OBSTACLE * len(s.obstacles))
        assert r.best_costs[-1 - stretch] - r.best_costs[-1] < 0.005 * r.best_costs[-1]


def test_a_free_straight_line_is_taken_at_once(write) -> None:
    s = load_scenario(write(BASE.replace("x: 18, y: 1", "x: 18, y: 3") +
                            "obstacles: [{type: cylinder, center: [15, 15], radius: 1}]\n"))
    fe = front_end(s, build_world(s))
    assert fe.rrt.stopped == "straight line" and fe.rrt.iterations == 0
    # Straight to where the final approach begins, then along it into the goal.
    approach = fe.arrival
    assert approach.kind == "approach"
    np.testing.assert_allclose(fe.route, [s.start.xy, approach.outer, approach.inner,
                                          s.goal.xy])
    along = (np.array(s.goal.xy) - approach.outer) / np.linalg.norm(
        np.array(s.goal.xy) - approach.outer)
    assert along == pytest.approx([np.cos(s.goal.heading), np.sin(s.goal.heading)])


def test_a_straight_channel_plans_for_every_seed() -> None:
    """A 50 m channel 2.5 m wide between two walls, start and goal on its centre line."""
    data = {"name": "channel", "area": {"x": [0, 60], "y": [0, 20]},
            "start": {"x": 5, "y": 10, "heading_deg": 0},
            "goal": {"x": 55, "y": 10, "heading_deg": 0},
            "obstacles": [{"type": "cuboid", "center": [30, 12.25 + 2], "size": [50, 4]},
                          {"type": "cuboid", "center": [30, 7.75 - 2], "size": [50, 4]}]}
    s = parse_scenario(data)
    world = build_world(s)
    for seed in range(10):
        fe = front_end(s, world, seed=seed)
        assert fe.rrt.status.ok
        _check_segments(s, world, fe)


def test_given_waypoints_and_corridors_skip_the_front_end() -> None:
    s = load_scenario(PAPER_FIXED)
    fe = front_end(s, build_world(s))
    assert fe.rrt is None
    np.testing.assert_array_equal(fe.waypoints, [(8, 10), (10, 5), (12, 3)])
    assert fe.corridors == s.corridors
    assert all(seg.end_fixed and seg.intervals == 40 for seg in fe.segments)


def test_given_waypoints_get_chains_with_the_waypoints_held(write) -> None:
    s = load_scenario(write(BASE + "obstacles: [{type: cuboid, center: [4.7, 8], "
                                   "size: [5, 4]}]\nwaypoints: [[9, 11]]\n"))
    world = build_world(s)
    fe = front_end(s, world)
    fixed = [seg.end for seg in fe.segments if seg.end_fixed]
    np.testing.assert_allclose(fixed, [(9, 11), s.goal.xy])
    _check_segments(s, world, fe)


def test_given_waypoints_without_a_possible_corridor_is_bad_input(write) -> None:
    text = BASE + "obstacles: [{type: cuboid, center: [4.7, 8], size: [5, 4]}]\n" \
        "waypoints: [[7.5, 10.2]]\n"
    s = load_scenario(write(text))
    with pytest.raises(ScenarioError) as info:
        front_end(s, build_world(s))
    assert info.value.key == "waypoints[0]" and "no sailing corridor" in str(info.value)


def _no_path(path) -> str:
    """The reason the front-end gives for finding no path on the scenario at ``path``."""
    s = load_scenario(path)
    with pytest.raises(PlanningFailed) as info:
        front_end(s, build_world(s))
    assert info.value.status == "no_path"
    return info.value.reason


def test_walled_in_goal_fails_with_what_was_measured(write) -> None:
    text = BASE.replace("x: 18, y: 1", "x: 15, y: 5") + """planner: {iterations: 400}
obstacles:
  - {type: cuboid, center: [15, 8], size: [6, 1]}
  - {type: cuboid, center: [15, 2], size: [6, 1]}
  - {type: cuboid, center: [12.5, 5], size: [1, 5]}
  - {type: cuboid, center: [17.5, 5], size: [1, 5]}
"""
    reason = _no_path(write(text))
    assert "ran the 400 iterations asked for" in reason
    assert "the goal is not reachable: obstacles[0..3] close it off" in reason
    assert "no path exists" in reason and "came within" in reason and "gap" in reason
    assert "stopped:" not in reason and "Raise planner.iterations" not in reason


def test_a_reachable_goal_the_search_missed_takes_the_channel(write) -> None:
    """A wall with a 3 m doorway: the goal can be reached, 5 iterations do not find it. The
    route is the free water's channel through the doorway (asvtraj.frontend.water), and the
    front-end says why; what it would have said without one still reads as a path that a
    longer search finds."""
    text = BASE + """planner: {iterations: 5}
obstacles:
  - {type: cuboid, center: [4.5, 10], size: [9, 1]}
  - {type: cuboid, center: [16, 10], size: [8, 1]}
"""
    s = load_scenario(write(text))
    world = build_world(s)
    front = front_end(s, world)
    assert not front.rrt.status.ok and "did not reach it" in front.fallback
    crossing = [(a, b) for a, b in zip(front.route[:-1], front.route[1:], strict=True)
                if (a[1] - 10) * (b[1] - 10) < 0]
    (a, b), = crossing  # the route crosses the wall's line once, in the doorway
    x = a[0] + (10 - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
    assert 9.0 < x < 12.0
    space = DiscSpace(world, front.route_radius, edge_radius(s.vessel, 0.0))
    rrt = plan_path(space, s.start.xy, s.goal.xy, s.planner, np.random.default_rng(0))
    reason = no_path_reason(rrt, space, world, np.array(s.start.xy), np.array(s.goal.xy), 0)
    assert "A path exists for the planner's disc" in reason
    assert "not reachable" not in reason and "Raise planner.iterations" in reason
