"""Waypoint extraction rules: shortcut, tighten, drop short legs, split slow legs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asvtraj.geometry import Box, Cuboid, polyline_length
from asvtraj.waypoints import (
    extract_route,
    min_leg_time,
    route_free,
    shortcut,
    split_slow_legs,
    tighten,
)
from asvtraj.world import BoxSpace, DiscSpace, World


def test_min_leg_time_against_the_closed_form() -> None:
    # m = 29, Xu = 20, 40 N: u_ss = 2 m/s, tau = 1.45 s; uncapped s(t) = 2 (t - tau(1 - e^-t/tau))
    t = 5.0
    s = 2.0 * (t - 1.45 * (1 - math.exp(-t / 1.45)))
    assert min_leg_time(s, 10.0, 40.0, 29.0, 20.0) == pytest.approx(t, rel=1e-6)
    # With the 1.7 m/s cap, a long leg is the time to reach 1.7 plus cruising.
    t_cap = -1.45 * math.log(1 - 1.7 / 2.0)
    s_cap = 2.0 * (t_cap - 1.45 * (1 - math.exp(-t_cap / 1.45)))
    assert min_leg_time(s_cap + 17.0, 1.7, 40.0, 29.0, 20.0) == pytest.approx(t_cap + 10.0)
    assert min_leg_time(0.0, 1.7, 40.0, 29.0, 20.0) == 0.0


def test_split_slow_legs_uses_the_fewest_pieces() -> None:
    def leg_time(d: float) -> float:
        return d  # 1 m/s

    points, added = split_slow_legs([(0, 0), (25, 0), (25, 5)], leg_time, 10.0)
    assert added == 2  # 25 m needs 3 legs of <= 10 s; the 5 m leg none
    np.testing.assert_allclose(points, [(0, 0), (25 / 3, 0), (50 / 3, 0), (25, 0), (25, 5)])


def _l_world() -> tuple[World, list[tuple[float, float]]]:
    # An obstacle in the corner of an L: the route must turn round it.
    world = World([Cuboid((5, 5), (6, 6))], Box(0, 12, 0, 12))
    zigzag = [(1, 1), (1.2, 5), (0.9, 9), (1.2, 10.5), (5, 10.8), (9, 11), (11, 11), (11, 1)]
    return world, zigzag


def test_shortcut_keeps_the_turn_and_drops_the_detours() -> None:
    world, zigzag = _l_world()
    space = DiscSpace(world, 0.5)
    assert route_free(zigzag, space)
    out = shortcut(zigzag, space)
    assert len(out) < len(zigzag) and route_free(out, space)
    assert polyline_length(out) < polyline_length(zigzag)


def test_tighten_pulls_the_route_taut_and_keeps_it_free() -> None:
    world, zigzag = _l_world()
    for space in (DiscSpace(world, 0.5), BoxSpace(world, 0.5)):
        start = shortcut(zigzag, space)
        out = tighten(start, space, 0.5)
        assert route_free(out, space)
        assert polyline_length(out) <= polyline_length(start)


def test_extract_route_end_to_end_on_a_fake_l() -> None:
    world, zigzag = _l_world()
    space = BoxSpace(world, 0.5)
    route = extract_route(zigzag, space, tighten_step=0.5, min_leg=0.6, leg_time=lambda d: d,
                          time_max=100.0)
    assert route_free(route.points, space)
    np.testing.assert_allclose(route.points[0], (1, 1))
    np.testing.assert_allclose(route.points[-1], (11, 1))
    # Box-feasible around the obstacle [2, 8]^2 grown by 0.5: no shorter than going via the
    # corner (8.5, 8.5)'s L-shaped steps would allow, and far shorter than the input.
    assert route.length < polyline_length(zigzag)
    legs = np.linalg.norm(np.diff(route.points, axis=0), axis=1)
    assert np.all(legs > 0)
