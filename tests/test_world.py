"""FCL answers against exact analytic geometry (to 1e-6), and the endpoint checks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from asvtraj.geometry.distance import (
    convex_signed_distance,
    footprint_signed_distance,
    point_segment_distance,
    point_signed_distance,
)
from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.obstacles import Cuboid, Cylinder
from asvtraj.geometry.shapes import Box, rectangle_corners
from asvtraj.world.collision import World
from asvtraj.world.space import DiscSpace

TOL = 1e-6
AREA = Box(-20, 20, -20, 20)
ROTATED = Cuboid((1.0, -2.0), (5.0, 4.0), math.radians(30))
CIRCLE = Cylinder((3.0, 4.0), 2.0)
coord = st.floats(-12, 12, allow_nan=False)
angle = st.floats(-math.pi, math.pi, allow_nan=False)


def _world(*obstacles) -> World:
    return World(obstacles, AREA)


def test_point_distances_hand_computed() -> None:
    w = _world(Cuboid((4.7, 8), (5, 4)))
    assert w.clearance((10, 8)) == pytest.approx(2.8, abs=TOL)
    assert w.clearance((8, 11)) == pytest.approx(math.hypot(0.8, 1.0), abs=TOL)
    assert w.clearance((5, 8.5)) == pytest.approx(-1.5, abs=TOL)  # 1.5 m below the top face
    assert _world().clearance((0, 0)) == math.inf
    # Hull centred in a disc: it must move r + half-beam sideways to get out.
    assert _world(CIRCLE).hull_clearance((3, 4, 0), 1.35, 0.98) == pytest.approx(-2.49, abs=TOL)
    assert _world(CIRCLE).clearance((3, 4)) == pytest.approx(-2.0, abs=TOL)


@settings(max_examples=200, deadline=None)
@given(x=coord, y=coord)
def test_point_clearance_matches_analytic_for_rotated_box_and_circle(x: float, y: float) -> None:
    for obstacle in (ROTATED, CIRCLE):
        exact = float(point_signed_distance(obstacle, [(x, y)])[0])
        assert _world(obstacle).clearance((x, y)) == pytest.approx(exact, abs=TOL)


@settings(max_examples=150, deadline=None)
@given(x=coord, y=coord, psi=angle)
def test_hull_clearance_matches_analytic(x: float, y: float, psi: float) -> None:
    corners = hull_corners([(x, y, psi)], 1.35, 0.98)[0]
    for obstacle in (ROTATED, CIRCLE):
        exact = footprint_signed_distance(obstacle, corners)
        got = _world(obstacle).hull_clearance((x, y, psi), 1.35, 0.98)
        assert got == pytest.approx(exact, abs=TOL)


def test_nearest_of_several_is_the_minimum() -> None:
    w = _world(ROTATED, CIRCLE)
    for p in [(0.0, 9.0), (8.0, 0.0), (-6.0, -6.0), (3.0, 4.0)]:
        exact = min(point_signed_distance(o, [p])[0] for o in (ROTATED, CIRCLE))
        assert w.clearance(p) == pytest.approx(exact, abs=TOL)
    index, _ = w.nearest((3.0, 7.0))
    assert index == 1


@settings(max_examples=150, deadline=None)
@given(ax=coord, ay=coord, bx=coord, by=coord, r=st.floats(0.05, 2.0))
def test_capsule_free_matches_segment_distance(ax, ay, bx, by, r) -> None:
    segment = np.array([[ax, ay], [bx, by]])
    for obstacle in (ROTATED, CIRCLE):
        if isinstance(obstacle, Cuboid):
            exact = convex_signed_distance(segment, obstacle.corners)
        else:
            exact = footprint_signed_distance(obstacle, segment)
        if abs(exact - r) < 1e-6:
            continue  # on the boundary either answer is right
        assert _world(obstacle).capsule_free(segment[0], segment[1], r) == (exact > r)


@settings(max_examples=150, deadline=None)
@given(x=coord, y=coord, w=st.floats(0.0, 6.0), h=st.floats(0.0, 6.0), r=st.floats(0.0, 2.0))
def test_box_free_matches_box_distance(x, y, w, h, r) -> None:
    box = Box(x, x + w, y, y + h)
    poly = rectangle_corners(box.center, (max(w, 1e-9), max(h, 1e-9)), 0.0)
    for obstacle in (ROTATED, CIRCLE):
        exact = footprint_signed_distance(obstacle, poly)
        if abs(exact - r) < 1e-6:
            continue
        assert _world(obstacle).box_free(box, r) == (exact > r)


def test_box_hits_names_the_obstacles() -> None:
    w = _world(ROTATED, CIRCLE)
    assert w.box_hits(Box(-1, 6, -1, 5), 0.0) == [0, 1]
    assert w.box_hits(Box(10, 11, 10, 11), 0.5) == []


def test_free_space_respects_bounds_and_radius() -> None:
    w = World([Cylinder((5.0, 5.0), 1.0)], Box(0, 10, 0, 10))
    disc = DiscSpace(w, 0.5)
    assert disc.bounds == Box(0.5, 9.5, 0.5, 9.5)
    assert not disc.is_free((0.2, 5.0))  # disc would leave the area
    assert not disc.is_free((6.4, 5.0)) and disc.is_free((6.6, 5.0))
    # A diagonal move past the cylinder: the capsule clears it, its bounding box does not.
    a, b = (4.0, 8.5), (8.5, 4.0)
    assert disc.segment_free(a, b)
    assert not w.box_free(Box(4.0, 8.5, 4.0, 8.5), 0.5)
    assert not disc.segment_free((1.0, 5.0), (9.0, 5.0))


def test_hull_in_area() -> None:
    w = _world()
    assert w.hull_in_area((0, 0, 0), 1.35, 0.98) == pytest.approx(20 - 0.675)
    assert w.hull_in_area((19.5, 0, 0), 1.35, 0.98) == pytest.approx(-0.175)


def test_many_obstacles_build_and_answer_fast() -> None:
    rng = np.random.default_rng(0)
    obstacles = [Cylinder((float(x), float(y)), 0.2) for x, y in rng.uniform(-19, 19, (5000, 2))]
    w = World(obstacles, AREA)
    exact = min(np.hypot(x - 0.1, y - 0.2) - 0.2 for x, y in (o.center for o in obstacles))
    assert w.clearance((0.1, 0.2)) == pytest.approx(exact, abs=TOL)


def _mixed_world(count: int, side: float, seed: int = 7) -> World:
    rng = np.random.default_rng(seed)
    obstacles = []
    for x, y in rng.uniform(0, side, (count, 2)):
        if rng.random() < 0.5:
            obstacles.append(Cuboid((float(x), float(y)), tuple(rng.uniform(0.5, 4.0, 2)),
                                    float(rng.uniform(-math.pi, math.pi))))
        else:
            obstacles.append(Cylinder((float(x), float(y)), float(rng.uniform(0.3, 2.0))))
    return World(obstacles, Box(0, side, 0, side))


@pytest.mark.slow
def test_many_mixed_obstacles_answer_as_brute_force() -> None:
    """Every query of a 300-obstacle world against the exact formulas over all obstacles."""
    world = _mixed_world(300, 120.0)
    rng = np.random.default_rng(11)
    for _ in range(150):
        x, y = rng.uniform(0, 120, 2)
        psi, r = float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(0.1, 2.0))
        exact = min(float(point_signed_distance(o, [(x, y)])[0]) for o in world.obstacles)
        assert world.clearance((x, y)) == pytest.approx(exact, abs=TOL)
        corners = hull_corners([(x, y, psi)], 1.35, 0.98)[0]
        hull = min(footprint_signed_distance(o, corners) for o in world.obstacles)
        assert world.hull_clearance((x, y, psi), 1.35, 0.98) == pytest.approx(hull, abs=TOL)
        if abs(exact - r) > 1e-6:
            assert world.disc_free((x, y), r) == (exact > r)
        b = np.array([x, y]) + rng.uniform(-8, 8, 2)
        seg = np.array([[x, y], b])
        swept = min(float(point_segment_distance([o.center], seg[0], seg[1])[0]) - o.radius
                    if isinstance(o, Cylinder) else convex_signed_distance(seg, o.corners)
                    for o in world.obstacles)
        if abs(swept - r) > 1e-6:
            assert world.capsule_free(seg[0], seg[1], r) == (swept > r)
        box = Box(x, x + float(rng.uniform(0, 5)), y, y + float(rng.uniform(0, 5)))
        poly = rectangle_corners(box.center, (max(box.width, 1e-9), max(box.height, 1e-9)), 0)
        inflated = min(footprint_signed_distance(o, poly) for o in world.obstacles)
        if abs(inflated - r) > 1e-6:
            assert world.box_free(box, r) == (inflated > r)


def test_a_query_costs_the_same_few_fcl_calls_however_many_obstacles() -> None:
    """One BVH of every footprint: a swept-disc query is one FCL call (two when it meets a
    cylinder's polygon), on 100 obstacles as on 10,000 at the same density."""
    per_query = []
    for count, side in ((100, 100.0), (10_000, 1000.0)):
        world = _mixed_world(count, side)
        rng = np.random.default_rng(3)
        before = world.queries
        for _ in range(500):
            a = rng.uniform(0, side, 2)
            world.capsule_free(a, a + rng.uniform(-10, 10, 2), 0.9)
        per_query.append((world.queries - before) / 500)
    assert all(1.0 <= q <= 2.0 for q in per_query)
    assert per_query[1] == pytest.approx(per_query[0], rel=0.25)
