"""The exact reference optimum (tangent graph)."""

from __future__ import annotations

import math

import pytest

from asvtraj.frontend.reference import shortest_path
from asvtraj.geometry.distance import point_signed_distance
from asvtraj.geometry.obstacles import Cylinder
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.loader import load_scenario

from .conftest import PAPER


def test_paper_map_disc_of_half_beam_is_21_79() -> None:
    s = load_scenario(PAPER)
    ref = shortest_path(s.obstacles, s.area, s.start.xy, s.goal.xy, 0.49)
    assert ref.length == pytest.approx(21.79, abs=0.005)
    # The returned polyline is the path it measured, and it keeps the disc clear.
    seg = ref.points[1:] - ref.points[:-1]
    assert math.fsum(math.hypot(*d) for d in seg) == pytest.approx(ref.length, abs=2e-3)
    for o in s.obstacles:
        assert point_signed_distance(o, ref.points).min() >= 0.49 - 1e-6


def test_no_obstacles_is_the_straight_line() -> None:
    ref = shortest_path([], Box(0, 10, 0, 10), (1, 1), (9, 7), 0.5)
    assert ref.length == pytest.approx(10.0)


def test_round_one_disc_by_hand() -> None:
    ref = shortest_path([Cylinder((5, 5), 1.5)], Box(0, 10, 0, 10), (1, 5), (9, 5), 0.5)
    d, rho = 4.0, 2.0
    expected = 2 * math.sqrt(d * d - rho * rho) + rho * (math.pi - 2 * math.acos(rho / d))
    assert ref.length == pytest.approx(expected, abs=1e-3)


def test_grows_with_radius_and_blocks_when_too_wide() -> None:
    s = load_scenario(PAPER)
    lengths = [shortest_path(s.obstacles, s.area, s.start.xy, s.goal.xy, r).length
               for r in (0.0, 0.3, 0.6, 0.9)]
    assert lengths == sorted(lengths)
    assert lengths[0] >= math.hypot(16, 14)
    wall = [Cylinder((5, y), 0.6) for y in range(0, 11)]
    assert math.isinf(shortest_path(wall, Box(0, 10, 0, 10), (1, 5), (9, 5), 0.5).length)
