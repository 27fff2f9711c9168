"""The dense clearances all at once (asvtraj.world.clearances) against the world's one-at-a-time
answers: the same signed distances to 1e-9 m (overlaps included, measured the same way) and
the same nearest obstacle, on a map of every shape; a shape of its own answers its own way."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
import shapely

from asvtraj.geometry.obstacles import Cuboid, Cylinder, Obstacle, polygon_obstacles
from asvtraj.geometry.shapes import Box
from asvtraj.world.collision import World

AREA = Box(-30, 30, -30, 30)
LENGTH, WIDTH = 1.35, 0.98


def _mixed_world() -> World:
    ring = shapely.Polygon([(-25, -25), (-5, -25), (-5, -5), (-25, -5)],
                           [[(-20, -20), (-20, -10), (-10, -10), (-10, -20)]])  # a hole
    bay = shapely.Polygon([(5, -25), (25, -25), (25, -5), (18, -5), (18, -18), (12, -18),
                           (12, -5), (5, -5)])  # not convex
    obstacles = [Cuboid((-15.0, 15.0), (6.0, 3.0), math.radians(25)),
                 Cuboid((-8.0, 10.0), (2.0, 2.0)),
                 Cylinder((10.0, 12.0), 3.0), Cylinder((14.0, 17.0), 0.5),
                 Cylinder((3.0, 3.0), 1.2),
                 *polygon_obstacles(ring), *polygon_obstacles(bay)]
    return World(obstacles, AREA)


def _queries(rng: np.random.Generator, count: int) -> np.ndarray:
    """(count, 3) poses all over the map: many apart, many touching or overlapping."""
    return np.column_stack([rng.uniform(-28, 28, (count, 2)), rng.uniform(-math.pi, math.pi,
                                                                           count)])


def test_points_at_once_equal_one_at_a_time() -> None:
    world = _mixed_world()
    poses = _queries(np.random.default_rng(4), 3000)
    one = np.array([world.nearest(p[:2]) for p in poses])
    many = world.clearances(poses[:, :2])
    assert np.max(np.abs(many - one[:, 1])) < 1e-9
    assert (one[:, 1] < 0).sum() > 300 and (one[:, 1] > 1).sum() > 1000  # both kinds asked


def test_hulls_at_once_equal_one_at_a_time() -> None:
    world = _mixed_world()
    poses = _queries(np.random.default_rng(5), 3000)
    one = np.array([world.hull_nearest(p, LENGTH, WIDTH) for p in poses])
    index, many = world.hulls_nearest(poses, LENGTH, WIDTH)
    assert np.max(np.abs(many - one[:, 1])) < 1e-9
    assert np.array_equal(index, one[:, 0].astype(int))
    assert np.array_equal(world.hull_clearances(poses, LENGTH, WIDTH), many)
    overlapping = one[:, 1] < 0
    assert overlapping.sum() > 300  # penetration depths measured the one-at-a-time way
    assert np.array_equal(many[overlapping], one[overlapping, 1])


def test_an_empty_world_is_clear_everywhere() -> None:
    world = World((), AREA)
    assert np.all(np.isinf(world.clearances(np.zeros((3, 2)))))
    index, d = world.hulls_nearest(np.zeros((3, 3)), LENGTH, WIDTH)
    assert np.all(index == -1) and np.all(np.isinf(d))


@dataclass(frozen=True)
class _Square(Obstacle):
    """A shape with distances of its own (a square that answers as a disc would): the batch
    cannot know them, so it asks the shape, as one pose at a time does."""

    center: tuple[float, float]

    def footprint(self) -> shapely.Geometry:
        x, y = self.center
        return shapely.box(x - 1, y - 1, x + 1, y + 1)

    def point_distance(self, points) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.hypot(p[:, 0] - self.center[0], p[:, 1] - self.center[1]) - 1.0

    def describe(self) -> str:
        return "square"

    def as_dict(self) -> dict[str, object]:
        return {"type": "square"}


def test_a_shape_of_its_own_is_asked_one_query_at_a_time() -> None:
    world = World((_Square((0.0, 0.0)),), AREA)
    points = np.array([[3.0, 0.0], [2.0, 2.0], [0.2, 0.1]])
    assert world.clearances(points) == pytest.approx([world.clearance(p) for p in points],
                                                     abs=0.0)
