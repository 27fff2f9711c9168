"""Seeded random scenarios, for tests and benchmarks.

:func:`random_scenario_data` returns the plain mapping a scenario file holds (contract keys
only), so it can be written as YAML and fed to the CLI, or validated with
:func:`asvtraj.scenario.loader.parse_scenario`. Obstacles are cuboids (turned by a random yaw) and
cylinders scattered over the area; the start and the goal are drawn where the planner can
begin, a disc of :func:`~asvtraj.world.space.safety_radius` clear of every obstacle, and at least
a third of the area's side apart. Nothing guarantees that a path exists between them: some
draws wall the goal in, which the planner must then report.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from asvtraj.geometry.obstacles import Cuboid, Cylinder, Obstacle
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.vessel import KINGFISHER
from asvtraj.world.collision import World
from asvtraj.world.space import edge_radius, safety_radius


def _r(value: float) -> float:
    """A plain float rounded to mm (YAML-friendly, and short in files)."""
    return round(float(value), 3)


def _obstacle(rng: np.random.Generator, side: float, x0: float, y0: float) -> dict[str, Any]:
    cx, cy = _r(x0 + rng.uniform(0, side)), _r(y0 + rng.uniform(0, side))
    if rng.random() < 0.5:
        sx, sy = rng.uniform(0.04, 0.18, 2) * side + 0.3
        return {"type": "cuboid", "center": [cx, cy], "size": [_r(sx), _r(sy)],
                "yaw_deg": round(float(rng.uniform(0, 180)), 2)}
    return {"type": "cylinder", "center": [cx, cy],
            "radius": _r(rng.uniform(0.02, 0.09) * side + 0.2)}


def _as_obstacle(spec: dict[str, Any]) -> Obstacle:
    if spec["type"] == "cuboid":
        return Cuboid(tuple(spec["center"]), tuple(spec["size"]), math.radians(spec["yaw_deg"]))
    return Cylinder(tuple(spec["center"]), spec["radius"])


def _moored(rng: np.random.Generator, world: World, area: Box) -> dict[str, float] | None:
    """A start pose alongside an obstacle: nearer than the planner's disc (so it needs a
    berth leg, asvtraj.frontend.berth) with the hull 5 cm clear or more at a random heading."""
    v = KINGFISHER
    for _ in range(2000):
        x, y = rng.uniform(area.x_min, area.x_max), rng.uniform(area.y_min, area.y_max)
        psi = float(rng.uniform(-math.pi, math.pi))
        if world.disc_free((x, y), safety_radius(v, 0.0)) or \
                world.hull_in_area((x, y, psi), v.length, v.width) < 0.05 or \
                world.hull_clearance((x, y, psi), v.length, v.width) < 0.05:
            continue
        return {"x": _r(x), "y": _r(y), "heading_deg": round(math.degrees(psi), 1)}
    return None


def random_scenario_data(rng: np.random.Generator, *, side: float | None = None,
                         obstacles: int | None = None, name: str = "random",
                         iterations: int | None = None, moored: bool = False) -> dict[str, Any]:
    """A valid random scenario as plain data: a ``side`` x ``side`` m area (10 to 100 m when
    None) holding ``obstacles`` obstacles (about one per 100 m^2, at most 25, when None).
    With ``moored``, the start lies alongside an obstacle (when the map has one). The planner
    runs ``iterations`` (None: its own stopping rule)."""
    if side is None:
        side = float(rng.uniform(10.0, 100.0))
    side = _r(side)
    if obstacles is None:
        obstacles = int(rng.integers(0, min(25, int(side * side / 100.0)) + 1))
    x0, y0 = _r(rng.uniform(-50, 50)), _r(rng.uniform(-50, 50))
    area = Box(x0, x0 + side, y0, y0 + side)
    specs = [_obstacle(rng, side, x0, y0) for _ in range(obstacles)]
    world = World([_as_obstacle(o) for o in specs], area)
    radius = safety_radius(KINGFISHER, 0.0) + 0.05
    inner = area.shrunk(max(radius, edge_radius(KINGFISHER, 0.0)) + 0.05)

    def free_point() -> tuple[float, float] | None:
        for _ in range(200):
            p = (_r(rng.uniform(inner.x_min, inner.x_max)),
                 _r(rng.uniform(inner.y_min, inner.y_max)))
            if world.disc_free(p, radius):
                return p
        return None

    start = free_point()
    goal = None
    for _ in range(50):
        goal = free_point()
        if start is not None and goal is not None \
                and math.dist(start, goal) >= side / 3.0:
            break
    if start is None or goal is None or math.dist(start, goal) < side / 3.0:
        # A cluttered draw: clear the obstacles and keep the map (still a valid scenario).
        specs = []
        start = (_r(x0 + 0.2 * side), _r(y0 + 0.2 * side))
        goal = (_r(x0 + 0.8 * side), _r(y0 + 0.8 * side))
    start_pose = {"x": start[0], "y": start[1],
                  "heading_deg": round(float(rng.uniform(-180, 180)), 1)}
    if moored and specs:
        world = World([_as_obstacle(o) for o in specs], area)
        start_pose = _moored(rng, world, area) or start_pose
    return {
        "name": name,
        "area": {"x": [x0, _r(x0 + side)], "y": [y0, _r(y0 + side)]},
        "start": start_pose,
        "goal": {"x": goal[0], "y": goal[1],
                 "heading_deg": round(float(rng.uniform(-180, 180)), 1)},
        "obstacles": specs,
        "planner": {"seed": int(rng.integers(0, 2**31)),
                    **({} if iterations is None else {"iterations": iterations})},
    }


def cluttered_scenario_data(rng: np.random.Generator, side: float, count: int,
                            coverage: float = 0.09, name: str = "cluttered",
                            clear: float = 6.0) -> dict[str, Any]:
    """A ``side`` x ``side`` m map with ``count`` mixed obstacles (turned cuboids and
    cylinders) covering about ``coverage`` of the water, start and goal in opposite corners
    (``clear`` m from the corner and kept clear of obstacles), for scale tests and
    benchmarks."""
    mean_area = coverage * side * side / count
    start, goal = (clear, clear), (side - clear, side - clear)
    specs: list[dict[str, Any]] = []
    while len(specs) < count:
        cx, cy = rng.uniform(0.0, side, 2)
        area = mean_area * rng.uniform(0.3, 1.7)
        if rng.random() < 0.5:
            aspect = rng.uniform(0.3, 1.0)
            sx = math.sqrt(area / aspect)
            spec = {"type": "cuboid", "center": [_r(cx), _r(cy)],
                    "size": [_r(sx), _r(sx * aspect)],
                    "yaw_deg": round(float(rng.uniform(0, 180)), 2)}
            reach = 0.5 * math.hypot(sx, sx * aspect)
        else:
            radius = math.sqrt(area / math.pi)
            spec = {"type": "cylinder", "center": [_r(cx), _r(cy)], "radius": _r(radius)}
            reach = radius
        if min(math.dist((cx, cy), start), math.dist((cx, cy), goal)) < reach + clear:
            continue
        specs.append(spec)
    return {"name": name, "area": {"x": [0.0, _r(side)], "y": [0.0, _r(side)]},
            "start": {"x": start[0], "y": start[1], "heading_deg": 45.0},
            "goal": {"x": goal[0], "y": goal[1], "heading_deg": 45.0},
            "obstacles": specs, "limits": {"segment_time_max": 60.0}}


def entrance_scenario_data(rng: np.random.Generator, offset_deg: float,
                           name: str = "entrance") -> dict[str, Any]:
    """A harbour entrance between two breakwaters (a gap of 5-7 m in a wall across a 60 x
    40 m area), the start outside, the goal inside with its heading ``offset_deg`` off the
    line from the gap to it: the arrival a boat coming alongside must turn for early."""
    gap = rng.uniform(5.0, 7.0)
    centre = rng.uniform(16.0, 24.0)
    wall_x = _r(rng.uniform(26.0, 32.0))
    low, high = centre - gap / 2, centre + gap / 2
    goal = np.array([wall_x + rng.uniform(12.0, 18.0), centre + rng.uniform(-9.0, 9.0)])
    approach = math.degrees(math.atan2(goal[1] - centre, goal[0] - wall_x))
    side = 1.0 if rng.random() < 0.5 else -1.0
    return {"name": name, "area": {"x": [0.0, 60.0], "y": [0.0, 40.0]},
            "start": {"x": 4.0, "y": _r(rng.uniform(10.0, 30.0)), "heading_deg": 0.0},
            "goal": {"x": _r(goal[0]), "y": _r(goal[1]),
                     "heading_deg": round(approach + side * offset_deg, 1)},
            "obstacles": [
                {"type": "cuboid", "center": [wall_x, _r(low / 2)], "size": [1.5, _r(low)],
                 "yaw_deg": 0.0},
                {"type": "cuboid", "center": [wall_x, _r((high + 40.0) / 2)],
                 "size": [1.5, _r(40.0 - high)], "yaw_deg": 0.0}],
            "planner": {"seed": int(rng.integers(0, 2**31))}}


def buoy_field_scenario_data(rng: np.random.Generator, count: int = 25,
                             name: str = "buoys") -> dict[str, Any]:
    """``count`` buoys (discs of 0.3-0.6 m) scattered over a 50 x 50 m area between a start
    and a goal in opposite corners, the goal's heading that of the diagonal give or take
    20 deg: an approach among obstacles that must still arrive straight and slow."""
    start, goal = np.array([5.0, 5.0]), np.array([45.0, 45.0])
    specs: list[dict[str, Any]] = []
    while len(specs) < count:
        c = rng.uniform(8.0, 42.0, 2)
        r = rng.uniform(0.3, 0.6)
        if min(np.linalg.norm(c - start), np.linalg.norm(c - goal)) < 4.0 or any(
                math.dist(c, s["center"]) < r + s["radius"] + 2.5 for s in specs):
            continue
        specs.append({"type": "cylinder", "center": [_r(c[0]), _r(c[1])], "radius": _r(r)})
    return {"name": name, "area": {"x": [0.0, 50.0], "y": [0.0, 50.0]},
            "start": {"x": 5.0, "y": 5.0, "heading_deg": 45.0},
            "goal": {"x": 45.0, "y": 45.0,
                     "heading_deg": round(45.0 + float(rng.uniform(-20.0, 20.0)), 1)},
            "obstacles": specs, "planner": {"seed": int(rng.integers(0, 2**31))}}
