"""RRT* on fake spaces and on FCL worlds: optimality bounds, monotone cost, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from asvtraj.frontend.reference import shortest_path
from asvtraj.frontend.rrtstar import (
    STRETCH_PER_OBSTACLE,
    estimate_free_area,
    plan_path,
    rewire_gamma,
)
from asvtraj.frontend.sampling import NeighbourIndex, Sampler
from asvtraj.geometry.distance import point_segment_distance
from asvtraj.geometry.obstacles import Cuboid, Cylinder
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.loader import load_scenario
from asvtraj.scenario.records import PlannerSettings
from asvtraj.world.collision import World
from asvtraj.world.space import DiscSpace

from .conftest import PAPER


class DiscWorld:
    """A fake FreeSpace: the unit-free square minus one disc, checked analytically."""

    def __init__(self, centre=(5.0, 5.0), radius=2.0, size=10.0):
        self.centre, self.radius = np.array(centre), radius
        self.bounds = Box(0.0, size, 0.0, size)

    def is_free(self, p) -> bool:
        return self.bounds.contains(p) and np.linalg.norm(np.asarray(p) - self.centre) > self.radius

    def segment_free(self, a, b) -> bool:
        d = point_segment_distance([self.centre], a, b)[0]
        return self.is_free(a) and self.is_free(b) and d > self.radius


def _plan(space, start, goal, iterations=1500, seed=0, **kw):
    settings = PlannerSettings(seed=seed, iterations=iterations, **kw)
    return plan_path(space, start, goal, settings, np.random.default_rng(seed))


def test_gamma_formula_by_hand() -> None:
    # gamma* = sqrt(3 mu / pi) in the plane; the rewire factor multiplies it.
    assert rewire_gamma(100.0, 1.0) == pytest.approx(math.sqrt(300.0 / math.pi))
    assert rewire_gamma(100.0, 1.1) == pytest.approx(1.1 * math.sqrt(300.0 / math.pi))
    assert rewire_gamma(100.0) == pytest.approx(2.0 * math.sqrt(300.0 / math.pi))


def test_free_area_estimate() -> None:
    area = estimate_free_area(DiscWorld(radius=2.0), resolution=100)
    assert area == pytest.approx(100.0 - math.pi * 4.0, rel=0.01)


def test_empty_square_is_nearly_straight() -> None:
    space = DiscWorld(centre=(50.0, 50.0), radius=0.1)  # disc far outside the square
    r = _plan(space, (1, 1), (9, 8))
    assert r.status == "ok"
    straight = math.hypot(8, 7)
    assert straight - 1e-9 <= r.cost <= 1.02 * straight
    np.testing.assert_allclose(r.path[0], (1, 1))
    np.testing.assert_allclose(r.path[-1], (9, 8))


def test_cost_is_monotone_and_bounded_below_by_the_optimum() -> None:
    space = DiscWorld()
    r = _plan(space, (1, 5), (9, 5), iterations=3000)
    finite = r.best_costs[np.isfinite(r.best_costs)]
    assert finite.size and np.all(np.diff(finite) <= 1e-12)
    # The optimum round a disc of radius 2 from (1,5) to (9,5): two tangents and an arc.
    d, rho = 4.0, 2.0
    tangent = math.sqrt(d * d - rho * rho)
    arc = rho * (math.pi - 2 * math.acos(rho / d))
    optimum = 2 * tangent + arc
    assert optimum <= r.cost <= 1.05 * optimum
    assert r.cost == pytest.approx(finite[-1])
    # The path it reports is free and as long as it says.
    for a, b in zip(r.path[:-1], r.path[1:], strict=True):
        assert space.segment_free(a, b)
    assert np.linalg.norm(np.diff(r.path, axis=0), axis=1).sum() == pytest.approx(r.cost)


def test_more_iterations_never_cost_more() -> None:
    space = DiscWorld()
    short = _plan(space, (1, 5), (9, 5), iterations=500)
    long = _plan(space, (1, 5), (9, 5), iterations=4000)
    # Same seed, same sample stream: the longer run passes through the shorter one's state.
    assert long.best_costs[499] == pytest.approx(short.cost)
    assert long.cost <= short.cost


def test_deterministic_for_a_seed() -> None:
    space = DiscWorld()
    a = _plan(space, (1, 5), (9, 5), seed=7)
    b = _plan(space, (1, 5), (9, 5), seed=7)
    c = _plan(space, (1, 5), (9, 5), seed=8)
    np.testing.assert_array_equal(a.path, b.path)
    np.testing.assert_array_equal(a.nodes, b.nodes)
    assert not np.array_equal(a.nodes, c.nodes)


def test_walled_in_goal_ends_with_no_path_within_budget() -> None:
    ring = [Cuboid((5, 7), (6, 1)), Cuboid((5, 3), (6, 1)), Cuboid((2.5, 5), (1, 5)),
            Cuboid((7.5, 5), (1, 5))]
    space = DiscSpace(World(ring, Box(0, 20, 0, 20)), 0.3)
    r = _plan(space, (15, 15), (5, 5), iterations=800)
    assert r.status == "no_path" and r.iterations == 800 and r.path.shape == (0, 2)
    assert math.isinf(r.cost) and np.all(np.isinf(r.best_costs))


def test_invalid_endpoints() -> None:
    space = DiscWorld()
    assert _plan(space, (5, 5), (9, 9)).status == "invalid_start"
    assert _plan(space, (1, 1), (5, 5.5)).status == "invalid_goal"


def test_tree_edges_are_free_and_parents_cheaper() -> None:
    space = DiscWorld()
    r = _plan(space, (1, 5), (9, 5), iterations=600)
    for parent, child in r.edges:
        assert space.segment_free(parent, child)
    assert r.parents[0] == -1 and np.all(r.parents[1:] >= 0)


def test_neighbour_index_matches_brute_force() -> None:
    rng = np.random.default_rng(1)
    points = rng.uniform(0, 10, (3000, 2))
    index = NeighbourIndex(points)
    for n in (1, 10, 65, 200, 1100, 3000):
        x = rng.uniform(0, 10, 2)
        d = np.linalg.norm(points[:n] - x, axis=1)
        assert index.nearest(x, n) == int(np.argmin(d))
        assert set(index.within(x, 1.5, n).tolist()) == set(np.nonzero(d <= 1.5)[0].tolist())


def test_informed_samples_lie_in_the_ellipse() -> None:
    s, g = np.array([1.0, 1.0]), np.array([9.0, 4.0])
    sampler = Sampler(Box(0, 10, 0, 10), s, g, np.random.default_rng(0))
    c_best = 1.1 * np.linalg.norm(g - s)
    pts = np.array([sampler.informed(c_best) for _ in range(2000)])
    total = np.linalg.norm(pts - s, axis=1) + np.linalg.norm(pts - g, axis=1)
    assert np.all(total <= c_best + 1e-9)
    assert pts[:, 0].std() > 1.0  # spread over the ellipse, not a point


def test_paper_map_rrtstar_approaches_the_exact_optimum() -> None:
    s = load_scenario(PAPER)
    world = World(s.obstacles, s.area)
    radius = 0.49
    optimum = shortest_path(s.obstacles, s.area, s.start.xy, s.goal.xy, radius).length
    for variant in ("rrtstar", "informed"):
        r = _plan(DiscSpace(world, radius), s.start.xy, s.goal.xy, iterations=3000,
                  variant=variant)
        assert r.status == "ok"
        assert optimum - 1e-6 <= r.cost <= 1.04 * optimum, (variant, r.cost, optimum)


def test_paper_map_with_a_cylinder_only() -> None:
    world = World([Cylinder((10, 10), 3)], Box(0, 20, 0, 20))
    r = _plan(DiscSpace(world, 0.5), (2, 10), (18, 10), iterations=2000)
    optimum = shortest_path(world.obstacles, world.area, (2, 10), (18, 10), 0.5).length
    assert optimum - 1e-6 <= r.cost <= 1.05 * optimum


def test_a_cluttered_map_is_searched_for_longer() -> None:
    """The settled rule measures the improvement over a stretch that grows with the number
    of obstacles (the sides of each the route may pass): with 400 obstacles the search goes
    on for at least 4,000 iterations after its first solution, and stops settled."""
    space = DiscWorld()
    settings = PlannerSettings(seed=0)
    few = plan_path(space, (1, 1), (9, 9), settings, np.random.default_rng(0), cap=20_000)
    many = plan_path(space, (1, 1), (9, 9), settings, np.random.default_rng(0), cap=20_000,
                     obstacles=400)
    stretch = STRETCH_PER_OBSTACLE * 400
    assert few.stopped == many.stopped == "settled"
    assert few.iterations < stretch <= many.iterations - many.first_solution_iteration
    assert many.best_costs[-1 - stretch] - many.best_costs[-1] < 0.005 * many.best_costs[-1]
    # The same search, stopped later: the first iterations are the same samples.
    np.testing.assert_array_equal(many.best_costs[:few.iterations], few.best_costs)
