"""The front-end on the paper's map: the issue's acceptance checks, for ten seeds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asvtraj.corridors import check_corridor
from asvtraj.errors import PlanningFailed, ScenarioError
from asvtraj.frontend import front_end
from asvtraj.geometry import footprint_signed_distance, hull_corners
from asvtraj.loader import load_scenario
from asvtraj.world import build_world

from .conftest import BASE, PAPER, PAPER_FIXED

LOWER_BOUND = 21.79  # exact shortest path for a disc of the half-beam, 0.49 m


def hull_clear_along(route: np.ndarray, obstacles, length: float, width: float,
                     spacing: float = 0.05) -> float:
    """Smallest exact hull clearance sailing the route bow first, turning in place at each
    waypoint (independent of FCL)."""
    worst = math.inf
    headings = np.arctan2(*np.diff(route, axis=0)[:, ::-1].T)
    poses = []
    for (a, b), psi in zip(zip(route[:-1], route[1:], strict=True), headings, strict=True):
        n = max(2, int(np.linalg.norm(b - a) / spacing) + 1)
        for t in np.linspace(0.0, 1.0, n):
            p = a + t * (b - a)
            poses.append((p[0], p[1], psi))
    for i in range(1, len(route) - 1):
        turn = (headings[i] - headings[i - 1] + np.pi) % (2 * np.pi) - np.pi
        for t in np.linspace(0.0, 1.0, 12):
            poses.append((route[i][0], route[i][1], headings[i - 1] + t * turn))
    for corners in hull_corners(poses, length, width):
        for o in obstacles:
            worst = min(worst, footprint_signed_distance(o, corners))
    return worst


@pytest.fixture(scope="module")
def paper_runs():
    s = load_scenario(PAPER)
    world = build_world(s)
    return s, world, [front_end(s, world, seed=seed) for seed in range(10)]


def test_ten_seeds_give_short_hull_safe_routes(paper_runs) -> None:
    s, world, runs = paper_runs
    for seed, fe in enumerate(runs):
        length = float(np.linalg.norm(np.diff(fe.route, axis=0), axis=1).sum())
        assert 2 <= len(fe.waypoints) <= 5, (seed, fe.waypoints)
        assert length <= 1.03 * LOWER_BOUND, (seed, length)
        assert length >= LOWER_BOUND
        assert hull_clear_along(fe.route, s.obstacles, s.vessel.length, s.vessel.width) >= 0.0


def test_every_corridor_passes_the_check(paper_runs) -> None:
    s, world, runs = paper_runs
    for fe in runs:
        assert len(fe.corridors) == len(fe.route) - 1
        for box, a, b in zip(fe.corridors, fe.route[:-1], fe.route[1:], strict=True):
            assert check_corridor(box, a, b, world, fe.safety_radius, fe.corridor_limits) == []


def test_same_seed_same_waypoints(paper_runs) -> None:
    s, world, runs = paper_runs
    again = front_end(s, world, seed=3)
    np.testing.assert_array_equal(again.route, runs[3].route)
    assert not np.array_equal(runs[3].route, runs[4].route)


def test_given_waypoints_and_corridors_skip_the_front_end() -> None:
    s = load_scenario(PAPER_FIXED)
    fe = front_end(s, build_world(s))
    assert fe.rrt is None
    np.testing.assert_array_equal(fe.waypoints, [(8, 10), (10, 5), (12, 3)])
    assert fe.corridors == s.corridors


def test_given_waypoints_without_a_possible_corridor_is_bad_input(write) -> None:
    text = BASE + "obstacles: [{type: cuboid, center: [4.7, 8], size: [5, 4]}]\n" \
        "waypoints: [[8, 10]]\n"
    s = load_scenario(write(text))
    with pytest.raises(ScenarioError) as info:
        front_end(s, build_world(s))
    assert info.value.key == "waypoints[0]" and "no sailing corridor" in str(info.value)


def test_walled_in_goal_fails_with_no_path(write) -> None:
    text = BASE.replace("x: 18, y: 1", "x: 15, y: 5") + """planner: {iterations: 400}
obstacles:
  - {type: cuboid, center: [15, 8], size: [6, 1]}
  - {type: cuboid, center: [15, 2], size: [6, 1]}
  - {type: cuboid, center: [12.5, 5], size: [1, 5]}
  - {type: cuboid, center: [17.5, 5], size: [1, 5]}
"""
    s = load_scenario(write(text))
    with pytest.raises(PlanningFailed) as info:
        front_end(s, build_world(s))
    assert info.value.status == "no_path" and "400 iterations" in info.value.reason
