"""Sailing corridors: they hold their segment and keep the hull clear; given ones pass."""

from __future__ import annotations

import numpy as np
import pytest

from asvtraj.frontend.corridors import check_corridor, corridors_for, grow_corridor
from asvtraj.geometry.distance import footprint_signed_distance
from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.obstacles import Cuboid, Cylinder
from asvtraj.geometry.shapes import Box
from asvtraj.world.collision import World


def _world() -> World:
    return World([Cuboid((5, 5), (2, 2)), Cylinder((12, 12), 1.5)], Box(0, 20, 0, 20))


def test_corridor_touches_the_grown_obstacle_and_the_limits() -> None:
    w = _world()
    limits = Box(0.5, 19.5, 0.5, 19.5)
    box = grow_corridor((1, 8), (8, 8), w, 0.8, limits)
    assert box is not None and check_corridor(box, (1, 8), (8, 8), w, 0.8, limits) == []
    # Cuboid top is y = 6: the box stops 0.8 m above it (within the bisection tolerance),
    # and reaches the left limit.
    assert box.y_min == pytest.approx(6.8, abs=2e-3)
    assert box.x_min == pytest.approx(0.5)


def test_any_centre_in_the_box_keeps_the_hull_clear_at_any_heading() -> None:
    w = _world()
    radius = float(np.hypot(0.675, 0.49))
    limits = Box(0.49, 19.51, 0.49, 19.51)
    box = grow_corridor((2, 9), (9, 3), w, radius, limits)
    assert box is None  # the diagonal leg's box holds the cuboid
    box = grow_corridor((9, 1.5), (9, 9), w, radius, limits)
    assert box is not None
    rng = np.random.default_rng(0)
    xs = rng.uniform(box.x_min, box.x_max, 400)
    ys = rng.uniform(box.y_min, box.y_max, 400)
    psis = rng.uniform(-np.pi, np.pi, 400)
    corners = [x for x in (box.x_min, box.x_max) for _ in (0, 1)]
    xs = np.concatenate([xs, corners])
    ys = np.concatenate([ys, [box.y_min, box.y_max] * 2])
    psis = np.concatenate([psis, [np.pi / 4, -np.pi / 4, 3 * np.pi / 4, 0.6]])
    for pose in zip(xs, ys, psis, strict=True):
        hull = hull_corners([pose], 1.35, 0.98)[0]
        for o in w.obstacles:
            assert footprint_signed_distance(o, hull) >= -1e-6


def test_corridors_for_a_route_report_legs_without_one() -> None:
    w = _world()
    limits = Box(0.5, 19.5, 0.5, 19.5)
    boxes, failed = corridors_for([(1, 1), (1, 9), (9, 9), (3, 3)], w, 0.8, limits)
    assert failed == [2]
    for i in (0, 1):
        assert check_corridor(boxes[i], *[(1, 1), (1, 9), (9, 9)][i:i + 2], w, 0.8, limits) == []


def test_check_corridor_finds_problems() -> None:
    w = _world()
    limits = Box(0.5, 19.5, 0.5, 19.5)
    assert "does not hold its segment" in check_corridor(Box(1, 2, 1, 2), (1, 1), (3, 3), w,
                                                         0.5, limits)
    assert any("meets obstacles [0]" in p for p in check_corridor(Box(1, 5, 1, 5), (1, 1),
                                                                  (2, 2), w, 0.5, limits))


def test_a_slow_stretch_of_a_timing_is_cut_into_more_segments() -> None:
    """chain_segments' split by a traffic timing: 100 m at 0.74 m/s but 0.33 m/s from 40 to
    60 m. The fewest equal pieces that each pass within 28 s by that timing: more than the
    cruise speed alone needs, and one fewer would not do."""
    from asvtraj.frontend.route import split_evenly
    from asvtraj.frontend.segments import split_scheduled

    def passed(a: float, b: float) -> float:
        def t(s: float) -> float:
            return min(s, 40.0) / 0.74 + max(min(s, 60.0) - 40.0, 0.0) / 0.33 + \
                max(s - 60.0, 0.0) / 0.74
        return t(b) - t(a)

    cruising = split_evenly(100.0, lambda d: d / 0.74, 17.5)
    pieces = split_scheduled(0.0, 100.0, cruising, passed, 28.0)
    assert pieces > cruising

    def longest(n: int) -> float:
        cuts = np.linspace(0.0, 100.0, n + 1)
        return max(passed(a, b) for a, b in zip(cuts[:-1], cuts[1:], strict=True))

    assert longest(pieces) <= 28.0 < longest(pieces - 1)
    assert split_scheduled(0.0, 100.0, cruising, lambda a, b: (b - a) / 0.74, 28.0) == \
        cruising  # a timing at cruise cuts nothing more
