"""The route: shortcut, tightened and refined to the taut string of its homotopy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asvtraj.frontend.reference import shortest_path
from asvtraj.frontend.route import (
    extract_route,
    min_leg_time,
    refine,
    route_free,
    shortcut,
    split_evenly,
    tighten,
)
from asvtraj.geometry.obstacles import Cuboid, Cylinder
from asvtraj.geometry.shapes import Box, polyline_length
from asvtraj.world.collision import World
from asvtraj.world.space import DiscSpace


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


def test_split_evenly_uses_the_fewest_pieces() -> None:
    assert split_evenly(25.0, lambda d: d, 10.0) == 3  # 1 m/s: 25 m in pieces of <= 10 s
    assert split_evenly(5.0, lambda d: d, 10.0) == 1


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


def test_tighten_and_refine_pull_the_route_taut_and_keep_it_free() -> None:
    world, zigzag = _l_world()
    space = DiscSpace(world, 0.5)
    start = shortcut(zigzag, space)
    taut = tighten(start, space, 0.5)
    assert route_free(taut, space) and polyline_length(taut) <= polyline_length(start)
    finer = refine(taut, space, 0.5)
    assert route_free(finer, space) and polyline_length(finer) <= polyline_length(taut)


@pytest.mark.parametrize("obstacle", [Cuboid((5, 5), (4, 4), 0.3), Cylinder((5, 5), 2.0)],
                         ids=["turned cuboid", "cylinder"])
def test_the_route_reaches_the_optimum_of_its_homotopy(obstacle) -> None:
    """Round one obstacle the taut string is known exactly (the tangent graph); a route that
    starts as a wide detour ends within 0.5 % of it."""
    area, radius = Box(0, 10, 4, 10), 0.6  # the obstacle closes the way below
    world = World([obstacle], area)
    space = DiscSpace(world, radius)
    detour = [(1, 5), (1.5, 9.2), (8.5, 9.2), (9, 5)]  # over the top
    optimum = shortest_path([obstacle], area, (1, 5), (9, 5), radius)
    route = extract_route(detour, space, tighten_step=0.5)
    np.testing.assert_allclose(route.points[[0, -1]], [(1, 5), (9, 5)])
    assert route_free(route.points, space)
    assert optimum.length - 1e-6 <= route.length <= 1.005 * optimum.length
    assert np.all(route.points[1:-1, 1] > 5.0)  # it stayed on its side of the obstacle
