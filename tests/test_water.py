"""The front-end on maps that are mostly land (asvtraj.frontend.water): the RRT* samples the
free water, uniformly, a share of its samples along the channel the connectivity check found;
where it still finds no path, the channel's route (clear for the disc, pulled taut as any
route) is taken and the run says so. A winding channel through land that ends ``no_path``
with the rectangle's samples plans; Kartverket's Trondheim river mouth too (slow tier)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import shapely

import asvtraj
from asvtraj.frontend.route import route_free
from asvtraj.frontend.rrtstar import default_step, iteration_cap, plan_path
from asvtraj.frontend.sampling import WaterSampler
from asvtraj.frontend.stages import front_end
from asvtraj.frontend.water import (
    FREE_SHARE_MAX,
    find_water,
    mostly_obstacles,
    taut_route,
)
from asvtraj.geometry.obstacles import Cuboid, polygon_obstacles
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.scenario.records import PlannerSettings
from asvtraj.world.collision import World, build_world
from asvtraj.world.space import DiscSpace, edge_radius

from .conftest import PAPER, ROOT

SIDE = 300.0  # m, the map: land but for a channel near one corner
WIDTH = 6.0  # m, the channel
BENDS = [(10, 10), (30, 10), (30, 22), (10, 22), (10, 34), (30, 34), (30, 46), (10, 46)]


def _channel_scenario(**planner: object):
    """A 300 m square of land with a 6 m channel zig-zagging through its corner (0.3 % of
    the map is water): start at one end, goal at the other."""
    channel = shapely.LineString(BENDS).buffer(0.5 * WIDTH, join_style="mitre")
    land = shapely.box(0, 0, SIDE, SIDE).difference(channel)
    scenario = parse_scenario({
        "name": "channel", "area": {"x": [0, SIDE], "y": [0, SIDE]},
        "start": {"x": 11, "y": 10, "heading_deg": 0},
        "goal": {"x": 10, "y": 46, "heading_deg": 180}, "planner": {"margin": 0.0, **planner}},
        "channel")
    return replace(scenario, obstacles=tuple(polygon_obstacles(land))), channel


def test_the_funnel_turns_at_the_inner_corners() -> None:
    """The shortest way through an L and a U of corridors 2 m wide bends exactly at their
    inner corners."""
    ell = shapely.box(0, 0, 10, 2).union(shapely.box(8, 0, 10, 12))
    assert np.allclose(taut_route(ell, (1, 1), (9, 11)), [(1, 1), (8, 2), (9, 11)])
    assert np.allclose(taut_route(ell, (9, 11), (1, 1)), [(9, 11), (8, 2), (1, 1)])
    u = ell.union(shapely.box(0, 10, 10, 12))
    assert np.allclose(taut_route(u, (1, 1), (1, 11)), [(1, 1), (8, 2), (8, 10), (1, 11)])
    assert np.allclose(taut_route(shapely.box(0, 0, 5, 5), (1, 1), (4, 4)), [(1, 1), (4, 4)])
    apart = shapely.box(0, 0, 2, 2).union(shapely.box(5, 0, 7, 2))
    assert taut_route(apart, (1, 1), (6, 1)) is None


def _space() -> DiscSpace:
    """An island map: a bay (a polygon with a notch) and two cuboids, the disc 1 m."""
    bay = shapely.box(0, 0, 100, 60).difference(shapely.box(20, 10, 80, 60)) \
        .difference(shapely.box(45, 0, 55, 10))
    obstacles = (*polygon_obstacles(bay), Cuboid((50.0, 40.0), (10.0, 10.0)),
                 Cuboid((30.0, 75.0), (8.0, 4.0), math.radians(30)))
    return DiscSpace(World(obstacles, Box(0, 100, 0, 100)), 1.0)


def test_water_samples_are_uniform_in_the_free_water() -> None:
    """40,000 samples: every one in the free water (its clearance the disc's radius, to the
    buffer's chord error); two equal discs of water, one in the open and one where the
    triangles are long and thin along the bay's side, get their share within 4 binomial
    standard deviations; so do the halves of the map."""
    space = _space()
    water = find_water(space, (50.0, 20.0), (50.0, 90.0))
    assert water is not None and water.route is not None
    sampler = WaterSampler(space.bounds, np.array([50.0, 20.0]), np.array([50.0, 90.0]),
                           np.random.default_rng(7), water, channel_share=0.0)
    points = np.array([sampler.uniform()[1] for _ in range(40_000)])
    clearance = space.world.clearances(points)
    assert clearance.min() >= space.radius * math.cos(math.pi / 64) - 1e-9
    free = water.region
    assert free.area == pytest.approx(water.area, rel=1e-9)
    n = len(points)
    for region in (shapely.Point(50, 85).buffer(5, quad_segs=64),
                   shapely.Point(23.5, 30).buffer(2.4, quad_segs=64),
                   shapely.box(0, 0, 50, 100).intersection(free),
                   shapely.box(50, 0, 100, 100).intersection(free)):
        assert free.contains(region) or region.within(free.buffer(1e-9))
        p = region.area / free.area
        k = int(shapely.contains_xy(region, points[:, 0], points[:, 1]).sum())
        assert abs(k - n * p) <= 4.0 * math.sqrt(n * p * (1 - p)), (k, n * p)


def test_channel_samples_lie_on_the_channel_until_a_path_is_found() -> None:
    space = _space()
    water = find_water(space, (50.0, 20.0), (50.0, 90.0))
    sampler = WaterSampler(space.bounds, np.array([50.0, 20.0]), np.array([50.0, 90.0]),
                           np.random.default_rng(3), water, channel_share=1.0)
    route = shapely.LineString(water.route)
    searching = np.array([sampler.uniform(searching=True)[1] for _ in range(500)])
    assert shapely.distance(route, shapely.points(searching)).max() < 1e-9
    found = np.array([sampler.uniform(searching=False)[1] for _ in range(500)])
    assert shapely.distance(route, shapely.points(found)).max() > 5.0
    assert route_free(water.route, space)
    # the informed set: the ellipse's part of the water
    c_best = 1.05 * route.length
    for _ in range(200):
        x = sampler.informed(c_best)
        assert water.contains(x)
        assert math.dist(x, (50, 20)) + math.dist(x, (50, 90)) <= c_best + 1e-9


def test_only_maps_that_are_mostly_obstacles_sample_the_water() -> None:
    scenario, _ = _channel_scenario()
    assert mostly_obstacles(DiscSpace(build_world(scenario), 1.0))
    paper = load_scenario(PAPER)
    assert not mostly_obstacles(DiscSpace(build_world(paper), 1.0))
    assert not mostly_obstacles(_space(), 0.5)  # 62 % free
    assert mostly_obstacles(_space(), 0.7)
    assert 0.0 < FREE_SHARE_MAX < 0.5


def test_a_winding_channel_through_land_plans() -> None:
    """Uniform samples of the rectangle (the RRT* as it was) leave the tree stuck near the
    start; samples of the water find the goal, and the route keeps to the channel."""
    scenario, channel = _channel_scenario()
    world = build_world(scenario)
    front = front_end(scenario, world, 0)
    assert front.rrt.sampling == "free water"
    # the planner's space (planner.margin 0: the world as it is, the disc the route's)
    space = DiscSpace(world, front.route_radius, edge_radius(scenario.vessel, 0.0))
    start, goal = front.route[0], front.route[-1]
    step = default_step(space.bounds, 1, scenario.obstacles[0].area, space.radius)
    rectangle = plan_path(space, start, goal, PlannerSettings(), np.random.default_rng(0),
                          cap=iteration_cap(space.bounds, step, 1), step=step, obstacles=1)
    assert not rectangle.status.ok and len(rectangle.nodes) < 100
    assert route_free(front.route, space)
    assert shapely.LineString(front.route).within(channel)
    assert front.rrt.status.ok and front.rrt.iterations < rectangle.iterations
    assert shapely.LineString(front.route).length < shapely.LineString(BENDS).length
    assert front.fallback is None or "is shorter" in front.fallback


def test_the_channel_is_the_route_when_the_rrt_finds_none() -> None:
    """Ten iterations cannot wind through the channel: the channel's route is taken, clear
    for the disc, and the run says why (on the paper map too, which samples its rectangle)."""
    scenario, channel = _channel_scenario(iterations=10)
    front = front_end(scenario, build_world(scenario), 0)
    assert not front.rrt.status.ok and "did not reach it" in front.fallback
    assert shapely.LineString(front.route).within(channel)
    paper = asvtraj.load(PAPER)
    result = asvtraj.plan(replace(paper, planner=replace(paper.planner, iterations=3)),
                          "min_control")
    assert result.ok, result.reason
    record = result.summary["frontend"]
    assert record["sampling"] == "area" and record["rrt_cost"] is None
    assert "did not reach it" in record["fallback"]
    assert result.summary["min_hull_clearance"] > 0.0
    assert asvtraj.plan(paper, "min_control").summary["frontend"]["fallback"] is None


CHARTS = ROOT.parent / "shared" / "data" / "charts"


@pytest.mark.slow
@pytest.mark.skipif(not CHARTS.is_dir(), reason=f"{CHARTS} is absent (real chart data)")
def test_a_mostly_land_window_of_trondheim_plans(tmp_path) -> None:
    """A 2.5 km window of Kartverket's Trondheim chart round the Nidelva's mouth, 71 % land
    and shallows: from the end of the canal (Kanalen) to the harbour basin, which the
    rectangle's samples did not find (seed 0: no_path at the cap, 785 nodes 802 m short)."""
    path = tmp_path / "nidelva.yaml"
    path.write_text("name: nidelva\norigin: {lat: 63.4385, lon: 10.4000}\n"
                    "area: {x: [-1250, 1250], y: [-2000, 500]}\n"
                    "start: {x: -100, y: -314, heading_deg: 0}\n"
                    "goal: {x: -800, y: 300, heading_deg: 90}\n"
                    f"charts_from: ['{CHARTS / 'Trondheim.gdb'}']\n")
    result = asvtraj.plan(load_scenario(path), "min_control")
    assert result.ok, result.reason
    record = result.summary["frontend"]
    assert record["sampling"] == "free water"
    assert record["route_length"] < 1200.0  # the short way, not round by the south
    assert result.summary["min_hull_clearance"] > 0.0
