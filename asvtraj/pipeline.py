"""The one place that knows the order of the stages.

scenario -> world -> RRT* -> waypoints -> corridors -> collocation -> verification. Each stage
is timed; nothing here reads or writes files or prints.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from asvtraj.corridors import corridors_for
from asvtraj.errors import PlanningFailed
from asvtraj.geometry import Box
from asvtraj.rrtstar import RrtResult, default_step, plan_path
from asvtraj.scenario import Scenario
from asvtraj.waypoints import Route, extract_route, min_leg_time
from asvtraj.world import BoxSpace, World, edge_radius, safety_radius

# A leg is split when the boat could not sail it from rest within this share of T: the rest
# is left for turning and for arriving at the next waypoint in a useful state.
LEG_TIME_SHARE = 0.8
TIGHTEN_STEP = 0.5  # m, first pattern-search step when pulling the route taut


@dataclass(frozen=True)
class FrontEnd:
    """The route and its corridors. ``rrt`` is None when the scenario gave the waypoints."""

    route: np.ndarray  # (K + 2, 2): start, waypoints, goal
    corridors: tuple[Box, ...]
    rrt: RrtResult | None
    route_info: Route | None
    safety_radius: float
    corridor_limits: Box
    elapsed_s: float

    @property
    def waypoints(self) -> np.ndarray:
        return self.route[1:-1]


def _leg_time(scenario: Scenario):
    v = scenario.vessel
    return lambda distance: min_leg_time(distance, scenario.limits.surge[1],
                                         2.0 * v.thrust_max, v.mass, v.damping[0])


def front_end(scenario: Scenario, world: World, seed: int | None = None) -> FrontEnd:
    """Waypoints and corridors for ``scenario``: given ones, or RRT* + route + grown boxes.

    Raises :class:`PlanningFailed` (``invalid_start``, ``invalid_goal``, ``no_path``,
    ``no_corridor``) or, for given waypoints that no corridor can hold, a ScenarioError.
    """
    started = time.perf_counter()
    v = scenario.vessel
    margin = scenario.planner.margin
    radius = safety_radius(v, margin)
    space = BoxSpace(world, radius, edge_radius(v, margin))
    limits = space.bounds
    start, goal = np.array(scenario.start.xy), np.array(scenario.goal.xy)

    rrt, info = None, None
    if scenario.waypoints is not None:
        route = np.vstack([start, np.array(scenario.waypoints).reshape(-1, 2), goal])
    else:
        for name, point in (("start", start), ("goal", goal)):
            if not space.is_free(point):
                index, clearance = world.nearest(point)
                near = (f"{clearance:.2f} m from obstacles[{index}]" if index >= 0
                        else "too near the area's edge")
                raise PlanningFailed(
                    f"invalid_{name}",
                    f"the {name} ({point[0]:g}, {point[1]:g}) is {near}; the planner keeps "
                    f"{radius:.2f} m (hull circumscribed radius + margin) from obstacles and "
                    f"{space.edge:.2f} m from the area's edge so the hull may turn freely. "
                    f"Move the {name}, or give waypoints and corridors.")
        settings = scenario.planner
        if seed is not None:
            settings = replace(settings, seed=seed)
        rrt = plan_path(space, start, goal, settings, np.random.default_rng(settings.seed))
        if rrt.status != "ok":
            raise PlanningFailed(
                "no_path", f"RRT* found no path in {rrt.iterations} iterations (seed "
                f"{settings.seed}); the goal may be walled in, or a gap may be narrower than "
                f"{2 * radius:.2f} m. Raise planner.iterations, or widen the gap.")
        step = settings.step if settings.step is not None else default_step(limits)
        info = extract_route(rrt.path, space, tighten_step=min(TIGHTEN_STEP, 0.5 * step),
                             min_leg=0.5 * v.length, leg_time=_leg_time(scenario),
                             time_max=LEG_TIME_SHARE * scenario.limits.segment_time_max)
        route = info.points

    if scenario.corridors is not None:
        corridors = scenario.corridors
    else:
        boxes, failed = corridors_for(route, world, radius, limits)
        if failed:
            i = failed[0]
            a, b = route[i], route[i + 1]
            hits = world.box_hits(Box.around(np.vstack([a, b])), radius)
            what = (f"meets obstacles[{hits[0]}] grown by {radius:.2f} m" if hits
                    else "leaves the area")
            message = (f"no sailing corridor can hold the leg ({a[0]:g}, {a[1]:g}) -> "
                       f"({b[0]:g}, {b[1]:g}): its bounding box {what}")
            if scenario.waypoints is not None:
                key = f"waypoints[{min(i, len(scenario.waypoints) - 1)}]"
                raise scenario.error(key, message + "; move the waypoint, or give corridors")
            raise PlanningFailed("no_corridor", message, segment=i + 1)
        corridors = tuple(b for b in boxes if b is not None)
    return FrontEnd(route=route, corridors=corridors, rrt=rrt, route_info=info,
                    safety_radius=radius, corridor_limits=limits,
                    elapsed_s=time.perf_counter() - started)
