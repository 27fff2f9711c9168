"""The front-end: berths, RRT*, route and corridors, run in order, handing the back-end one
record per segment (the paper's Sec. III-B and IV-B).

Terms: the *route* is the polyline start -> vertices -> goal that the RRT* found and
:mod:`asvtraj.frontend.route` pulled taut; a *leg* is one of its straight pieces; a *segment* is
one collocation phase of the back-end, held to one corridor box. A stretch of route that one
box cannot hold is covered by a chain of boxes (:func:`asvtraj.frontend.corridors.corridor_chain`),
one segment each; a box holding more route than the boat can sail within the segment time
limit serves several segments in a row.

The stages, in order:

1. **Berths and approaches** (:mod:`asvtraj.frontend.berth`): a start or goal nearer an
   obstacle than the planner's disc gets a straight leg along its heading, out to where the
   planner can begin; a goal in open water gets a straight final approach.
2. **RRT\\*** (:mod:`asvtraj.frontend.rrtstar`) on the swept disc of the planner's radius
   :func:`~asvtraj.world.space.safety_radius` + :data:`ROUTE_SLACK`, the straight line tried first.
3. **Route** (:mod:`asvtraj.frontend.route`): shortcut, tightened and refined to the taut string of
   its homotopy for that disc.
   With other vessels, **their timing** (:mod:`asvtraj.frontend.timing`): the route as it is
   at cruise if it keeps clear of every predicted hull, else a route and a timing from the
   search in space and time.
4. **Corridors** (:mod:`asvtraj.frontend.corridors`): chains of boxes clear of the obstacles grown
   by the safety radius. The route keeps :data:`ROUTE_SLACK` more than the boxes need: a box
   holding a stretch of route that passes an obstacle's corner diagonally holds about
   2 x ROUTE_SLACK of it, so the slack sets how many boxes a corner takes.

What the back-end and the verification need to know about a segment travels in one frozen
:class:`~asvtraj.frontend.segments.SegmentPlan` (:mod:`asvtraj.frontend.segments`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from asvtraj.errors import PlanningFailed, ScenarioError, Status
from asvtraj.frontend.berth import Approach, Berth, find_approach, find_berth
from asvtraj.frontend.corridors import corridor_chain
from asvtraj.frontend.route import Route, extract_route, min_leg_time
from asvtraj.frontend.rrtstar import RrtResult, default_step, iteration_cap, plan_path
from asvtraj.frontend.segments import (
    SegmentPlan,
    approach_segments,
    berth_segments,
    chain_segments,
    given_segments,
    with_pivots,
)
from asvtraj.frontend.timing import TrafficPlan, plan_traffic
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.records import Scenario
from asvtraj.world.collision import World
from asvtraj.world.margins import Margins, plan_margins
from asvtraj.world.space import DiscSpace, edge_radius, enclosure, safety_radius

# A berth leg is split into more segments when the boat could not sail it from rest within
# this share of T: the rest is left for arriving in a useful state.
LEG_TIME_SHARE = 0.8
# A stretch of route is split into more segments when the boat could not sail it at the
# cruise speed within this share of T (the rest for turning, speeding up and slowing down).
# Junctions are free, so the cut costs the trajectory nothing.
CRUISE_TIME_SHARE = 0.5
TIGHTEN_STEP = 0.5  # m, first pattern-search step when pulling the route taut
ROUTE_SLACK = 0.05  # m the route keeps beyond the corridors' radius (see the docstring)
# rad: a route that must turn more than this onto the final approach (it would pass the goal
# and come back) arrives without one: the approach is for turning early, not for a U-turn.
APPROACH_TURN_MAX = math.radians(100.0)

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FrontEnd:
    """The route and its segments. ``rrt`` is None when the scenario gave the waypoints."""

    route: Array  # (K + 2, 2): start, route vertices (or given waypoints), goal
    segments: tuple[SegmentPlan, ...]
    rrt: RrtResult | None
    route_info: Route | None
    safety_radius: float
    route_radius: float  # the disc the RRT* and the route keep clear (safety + slack)
    corridor_limits: Box
    elapsed_s: float
    departure: Berth | None = None  # the straight first leg out of a berth (asvtraj.frontend.berth)
    arrival: Berth | None = None  # the straight last leg into one
    margins: Margins | None = None  # the clearance kept beyond the hull (asvtraj.world.margins)
    area: Box | None = None  # where the hull keeps to: the area, less the edges' margins
    traffic: TrafficPlan | None = None  # the route's timing among other vessels (timing.py)

    @property
    def waypoints(self) -> Array:
        """(K, 2) the route's interior vertices (or the given waypoints)."""
        return self.route[1:-1]

    @property
    def junctions(self) -> Array:
        """(S - 1, 2) where consecutive segments meet, as the front-end placed them."""
        return np.array([s.end for s in self.segments[:-1]]).reshape(-1, 2)

    @property
    def corridors(self) -> tuple[Box, ...]:
        return tuple(s.corridor for s in self.segments)


def _leg_time(scenario: Scenario, astern: bool = False) -> Callable[[float], float]:
    """Shortest time to sail a straight stretch of a given length from rest
    (route.min_leg_time), ahead or astern: full thrust, at most the speed limit or the speed
    that thrust holds against the vessel's drag (its quadratic part too)."""
    v, lim = scenario.vessel, scenario.limits
    thrust = 2.0 * (abs(v.thrust_min) if astern else v.thrust_max)
    speed = min(abs(lim.surge[0]) if astern else lim.surge[1], v.steady_surge(thrust))
    return lambda distance: min_leg_time(distance, speed, thrust, v.mass, v.damping[0])


def _covered_area(scenario: Scenario) -> float:
    return sum(o.area for o in scenario.obstacles)


def front_end(scenario: Scenario, world: World, seed: int | None = None,
              margins: Margins | None = None) -> FrontEnd:
    """Route and segments for ``scenario``: the given waypoints (and corridors), or berths,
    RRT*, route and corridor chains (see the module docstring), keeping ``margins`` (default:
    :func:`asvtraj.world.margins.plan_margins`'). Where the map plans only without the default
    margin, it is planned without, and ``margins.dropped`` says why.

    Raises :class:`PlanningFailed` (``invalid_start``, ``invalid_goal``, ``no_path``,
    ``no_corridor``) or, for given waypoints that no corridor can hold, a ScenarioError.
    """
    started = time.perf_counter()
    if margins is None:
        margins = plan_margins(scenario, world, safety_radius(scenario.vessel, 0.0)
                               + ROUTE_SLACK)
    try:
        return _front_end(scenario, world, seed, margins, started)
    except (PlanningFailed, ScenarioError) as exc:
        # (a traffic conflict is about other vessels' hulls: a smaller margin would not help)
        if not (margins.adaptive and margins.any) or \
                getattr(exc, "status", None) is Status.TRAFFIC_CONFLICT:
            raise
        dropped = Margins.none(len(world.obstacles),
                               f"with it, {getattr(exc, 'status', 'bad_input')}: {exc}")
        return _front_end(scenario, world, seed, dropped, started)


def _front_end(scenario: Scenario, true_world: World, seed: int | None, margins: Margins,
               started: float) -> FrontEnd:
    v, lim, cap = scenario.vessel, scenario.limits, scenario.optimizer.intervals
    margin = margins.uniform
    world = margins.world(true_world)  # the obstacles grown by their margins
    radius = safety_radius(v, margin)
    space = DiscSpace(world, radius + ROUTE_SLACK, edge_radius(v, margin))
    limits = space.bounds
    area = margins.area(true_world.area)
    time_max = LEG_TIME_SHARE * lim.segment_time_max
    cruise = max(min(scenario.optimizer.cruise(v), lim.surge[1]), 1e-3)

    def ahead(distance: float) -> float:
        return distance / cruise

    cruise_max = CRUISE_TIME_SHARE * lim.segment_time_max

    if scenario.waypoints is not None:
        route = np.vstack([scenario.start.xy, np.array(scenario.waypoints).reshape(-1, 2),
                           scenario.goal.xy])
        segments = _given(scenario, route, world, radius, limits, ahead, cruise_max, cap)
        traffic = plan_traffic(scenario, space, route, 0.0, cruise, 0.0, None)
        return FrontEnd(route=route, segments=tuple(segments), rrt=None, route_info=None,
                        safety_radius=radius, route_radius=space.radius,
                        corridor_limits=limits, elapsed_s=time.perf_counter() - started,
                        margins=margins, area=area, traffic=traffic)

    berths: dict[str, Berth | Approach] = {}
    for name, pose in (("start", scenario.start), ("goal", scenario.goal)):
        point = np.array(pose.xy)
        if space.is_free(point):
            continue
        # The leg out of a berth is held to the hull (and a given margin) in the real world.
        berth = find_berth(name, pose, space, true_world, v, margin,
                           astern=lim.surge[0] < 0.0)
        if berth is None:
            index, clearance = world.nearest(point)
            near = (f"{clearance:.2f} m from obstacles[{index}]" if index >= 0
                    else "too near the area's edge")
            raise PlanningFailed(
                Status.INVALID_START if name == "start" else Status.INVALID_GOAL,
                f"the {name} ({point[0]:g}, {point[1]:g}) is {near}; the planner keeps "
                f"{space.radius:.2f} m (hull circumscribed radius + margin) from obstacles and "
                f"{space.edge:.2f} m from the area's edge so the hull may turn freely, and "
                f"no straight leg along its heading (ahead or astern) leads there with the "
                f"hull clear. Move the {name}, turn its heading, or give waypoints and "
                "corridors.")
        berths[name] = berth
    if "goal" not in berths:  # open water: a straight final approach, where it fits
        env = scenario.environment
        arrival = scenario.goal if env.calm else replace(
            scenario.goal, heading=env.holding_heading(
                v.damping[1] + v.quadratic_damping[1] * math.hypot(*env.current)))
        approach = find_approach(arrival, space, true_world, v, margin)
        if approach is not None:
            berths["goal"] = approach

    settings = scenario.planner if seed is None else replace(scenario.planner, seed=seed)
    rrt_start = berths["start"].point if "start" in berths else np.array(scenario.start.xy)
    step = settings.step if settings.step is not None else default_step(
        limits, len(scenario.obstacles), _covered_area(scenario), space.radius)

    def search(goal: Array) -> tuple[RrtResult, Route]:
        rrt = plan_path(space, rrt_start, goal, settings, np.random.default_rng(settings.seed),
                        cap=iteration_cap(limits, step, len(scenario.obstacles)), step=step,
                        obstacles=len(scenario.obstacles))
        if not rrt.status.ok:
            raise PlanningFailed(Status.NO_PATH, _no_path_reason(rrt, space, world, rrt_start,
                                                                 goal, settings.seed))
        return rrt, extract_route(rrt.path, space, tighten_step=min(TIGHTEN_STEP, 0.5 * step))

    rrt, info = search(berths["goal"].point if "goal" in berths else np.array(scenario.goal.xy))
    if "goal" in berths and berths["goal"].kind == "approach" and \
            _turn_onto(info.points, berths["goal"].pose.heading) > APPROACH_TURN_MAX:
        # The route would run past the goal and turn back onto its approach: a U-turn in
        # the last metres is what the approach was to spare; the boat turns at the goal.
        del berths["goal"]
        rrt, info = search(np.array(scenario.goal.xy))
    # With traffic, a timing clear of every vessel, and the route that timing needs.
    t0 = _leg_time(scenario, berths["start"].astern)(float(np.hypot(
        *(rrt_start - np.array(scenario.start.xy))))) if "start" in berths else 0.0
    traffic = plan_traffic(scenario, space, info.points, t0, cruise, step,
                           np.random.default_rng(settings.seed))
    if traffic.searched:
        info = replace(info, points=traffic.schedule.points)
    links = corridor_chain(info.points, world, radius, limits)
    if links is None:
        raise PlanningFailed(Status.NO_CORRIDOR, "no chain of sailing corridors can hold the "
                             f"route: some stretch of it comes within {radius:.2f} m of an "
                             "obstacle")
    # The route ends at the goal, or joins a berth's leg or an approach anywhere in the
    # overlap of their corridors.
    segments = with_pivots(chain_segments(links, info.points, ahead, cruise_max, cap,
                                           "goal" not in berths), info.points, scenario, cap)
    route = info.points
    if "start" in berths:
        b = berths["start"]
        segments = berth_segments(b, _leg_time(scenario, b.astern), time_max, cap) + segments
        route = np.vstack([scenario.start.xy, route])
    if "goal" in berths and berths["goal"].kind == "approach":
        b = berths["goal"]
        segments = segments + approach_segments(b, _leg_time(scenario), cap)
        route = np.vstack([route, b.inner, scenario.goal.xy])
    elif "goal" in berths:
        b = berths["goal"]
        arrival = berth_segments(b, _leg_time(scenario, b.astern), time_max, cap)
        segments = segments + [*arrival[:-1], replace(arrival[-1], end_fixed=True)]
        route = np.vstack([route, scenario.goal.xy])
    return FrontEnd(route=route, segments=tuple(segments), rrt=rrt, route_info=info,
                    safety_radius=radius, route_radius=space.radius, corridor_limits=limits,
                    elapsed_s=time.perf_counter() - started, departure=berths.get("start"),
                    arrival=berths.get("goal"), margins=margins, area=area, traffic=traffic)


def _given(scenario: Scenario, route: Array, world: World, radius: float, limits: Box,
           leg_time: Callable[[float], float], time_max: float,
           cap: int) -> list[SegmentPlan]:
    """Segments for given waypoints: one per leg with given corridors (as the paper), else a
    chain of boxes per leg, the waypoints fixed and the box changes between them free."""
    if scenario.corridors is not None:
        return [replace(s, intervals=cap) for s in given_segments(route, scenario.corridors)]
    segments: list[SegmentPlan] = []
    for i, (a, b) in enumerate(zip(route[:-1], route[1:], strict=True)):
        links = corridor_chain(np.vstack([a, b]), world, radius, limits)
        if links is None:
            hits = world.box_hits(Box.around(np.vstack([a, b])), radius)
            what = (f"meets obstacles[{hits[0]}] grown by {radius:.2f} m" if hits
                    else "leaves the area")
            key = f"waypoints[{min(i, len(scenario.waypoints) - 1)}]"
            raise scenario.error(key, f"no sailing corridor can hold the leg ({a[0]:g}, "
                                 f"{a[1]:g}) -> ({b[0]:g}, {b[1]:g}): it {what}; move the "
                                 "waypoint, or give corridors")
        segments += chain_segments(links, np.vstack([a, b]), leg_time, time_max, cap, True)
    return segments


def _turn_onto(route: Array, heading: float) -> float:
    """How far (rad) the boat turns from the route's last leg onto ``heading``."""
    d = route[-1] - route[-2] if len(route) > 1 else np.zeros(2)
    if not d.any():
        return 0.0
    return abs((heading - math.atan2(d[1], d[0]) + math.pi) % (2.0 * math.pi) - math.pi)


STOPPED = {  # RrtResult.stopped, in words
    "cap": "stopped at its cap of {cap:,} iterations",
    "iterations": "ran the {iterations:,} iterations asked for",
    "time budget": "stopped at its time budget after {iterations:,} iterations",
    "settled": "stopped when its cost settled, after {iterations:,} iterations",
}


def _no_path_reason(rrt: RrtResult, space: DiscSpace, world: World, start: Array,
                    goal: Array, seed: int) -> str:
    """What the search measured when it found no path: whether any path exists for the
    planner's disc (and, if not, which obstacles close the goal off), the search's budget and
    how it ended, how near its tree came to the goal, and the gaps the disc cannot pass."""
    nearest = float(np.min(np.linalg.norm(rrt.nodes - goal, axis=1))) if len(rrt.nodes) \
        else math.inf
    needed = 2.0 * space.radius
    walled = enclosure(space, start, goal)
    how = STOPPED.get(rrt.stopped, "stopped ({stopped})").format(
        cap=rrt.cap, iterations=rrt.iterations, stopped=rrt.stopped)
    search = (f"RRT* (seed {seed}) {how} in {rrt.elapsed_s:.1f} s; its tree of "
              f"{len(rrt.nodes):,} nodes came within {nearest:.2f} m of the goal. ")
    gaps = world.gaps(needed, space.radius + space.edge)
    if walled is not None:
        inside = [g for g in gaps if g[1] in walled.obstacles and
                  (g[2] in walled.obstacles or (g[2] < 0 and walled.edge))]
        narrow = ""
        if inside:
            width, i, j, where = inside[-1]
            other = "the area's edge" if j < 0 else f"obstacles[{j}]"
            narrow = (f"The widest gap in that wall, {width:.2f} m between obstacles[{i}] and "
                      f"{other} near ({where[0]:.1f}, {where[1]:.1f}), is narrower than the "
                      "disc: a hull could pass it only held along it, which the planner does "
                      "not. ")
        return (f"{walled.describe()} for the planner's disc ({space.radius:.2f} m from "
                f"obstacles, {space.edge:.2f} m from the area's edge, so the hull may turn "
                f"anywhere): no path exists, however long the search. {narrow}{search}Open a "
                f"gap of at least {needed:.2f} m in that wall, or move the goal.")
    reason = f"A path exists for the planner's disc, but {search}"
    if gaps:
        width, i, j, where = gaps[-1]  # the widest of those the disc cannot pass
        between = f"obstacles[{i}] and " + ("the area's edge" if j < 0 else f"obstacles[{j}]")
        reason += (f"{len(gaps)} gap{'s' if len(gaps) > 1 else ''} in the map "
                   f"{'are' if len(gaps) > 1 else 'is'} too narrow for the planner's disc "
                   f"({needed:.2f} m between obstacles), the widest {width:.2f} m between "
                   f"{between} near ({where[0]:.1f}, {where[1]:.1f}). ")
    return reason + "Raise planner.iterations or planner.time_budget_s."
