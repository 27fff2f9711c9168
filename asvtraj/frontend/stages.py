"""The front-end: berths, RRT*, route and corridors, run in order, handing the back-end one
record per segment (the paper's Sec. III-B and IV-B). It is a little longer than most
modules: it holds the whole order of the stages, the ends (berths, a moving start's lead-in)
included, so that one file reads as the front-end runs.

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
from typing import Any

import numpy as np
from numpy.typing import NDArray

from asvtraj.errors import PlanningFailed, ScenarioError, Status
from asvtraj.frontend.berth import Approach, Berth, find_approach, find_berth
from asvtraj.frontend.corridors import corridor_chain
from asvtraj.frontend.no_path import channel_fallback, no_path_reason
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
from asvtraj.frontend.spacetime import Schedule
from asvtraj.frontend.timing import TrafficPlan, plan_traffic
from asvtraj.frontend.water import CHANNEL_SHARE, find_water, mostly_obstacles
from asvtraj.geometry.shapes import Box, polyline_length
from asvtraj.scenario.records import PlannerSettings, Scenario
from asvtraj.traffic.fairways import RouteNote, frames, keep_to_starboard, square_crossings
from asvtraj.traffic.rulebook import RULES
from asvtraj.traffic.rules import Rulebook
from asvtraj.world.collision import World
from asvtraj.world.margins import Margins, plan_margins
from asvtraj.world.space import DiscSpace, edge_radius, safety_radius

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
    # Why the route is not the RRT*'s (it found none; the free water's channel is taken,
    # asvtraj.frontend.water); None: it is.
    fallback: str | None = None
    # What the route did for each fairway (Rule 9: moved to starboard, crossings squared).
    fairways: tuple[RouteNote, ...] = ()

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
              margins: Margins | None = None, rules: Rulebook = RULES) -> FrontEnd:
    """Route and segments for ``scenario``: the given waypoints (and corridors), or berths,
    RRT*, route and corridor chains (see the module docstring), keeping ``margins`` (default:
    :func:`asvtraj.world.margins.plan_margins`'), among traffic by the COLREGs of ``rules``.
    Where the map plans only without the default margin, it is planned without, and
    ``margins.dropped`` says why.

    Raises :class:`PlanningFailed` (``invalid_start``, ``invalid_goal``, ``no_path``,
    ``no_corridor``) or, for given waypoints that no corridor can hold, a ScenarioError.
    """
    started = time.perf_counter()
    if margins is None:
        margins = plan_margins(scenario, world, safety_radius(scenario.vessel, 0.0)
                               + ROUTE_SLACK)
    try:
        return _front_end(scenario, world, seed, margins, started, rules)
    except (PlanningFailed, ScenarioError) as exc:
        # (a traffic conflict is about other vessels' hulls: a smaller margin would not help)
        if not (margins.adaptive and margins.any) or \
                getattr(exc, "status", None) is Status.TRAFFIC_CONFLICT:
            raise
        dropped = Margins.none(len(world.obstacles),
                               f"with it, {getattr(exc, 'status', 'bad_input')}: {exc}")
        return _front_end(scenario, world, seed, dropped, started, rules)


@dataclass(frozen=True)
class _Stage:
    """What every step of one front-end run shares: the world with its obstacles grown by
    the margins, the planner's disc in it, and the speeds and limits segments are cut by."""

    scenario: Scenario
    true_world: World  # the obstacles as they are (berth legs are held to the hull in it)
    margins: Margins
    world: World  # the obstacles grown by their margins
    space: DiscSpace
    radius: float  # the safety radius (hull + margin)
    cruise: float  # m/s
    rules: Rulebook

    @staticmethod
    def of(scenario: Scenario, true_world: World, margins: Margins,
           rules: Rulebook) -> _Stage:
        v = scenario.vessel
        world = margins.world(true_world)
        radius = safety_radius(v, margins.uniform)
        return _Stage(scenario, true_world, margins, world,
                      DiscSpace(world, radius + ROUTE_SLACK, edge_radius(v, margins.uniform)),
                      radius, max(min(scenario.optimizer.cruise(v),
                                      scenario.limits.surge[1]), 1e-3), rules)

    @property
    def limits(self) -> Box:
        return self.space.bounds

    @property
    def cap(self) -> int:
        return self.scenario.optimizer.intervals

    @property
    def cruise_max(self) -> float:
        return CRUISE_TIME_SHARE * self.scenario.limits.segment_time_max

    def ahead(self, distance: float) -> float:
        return distance / self.cruise

    def front(self, route: Array, segments: list[SegmentPlan], started: float,
              **found: Any) -> FrontEnd:  # FrontEnd's own fields, checked there
        return FrontEnd(route=route, segments=tuple(segments), safety_radius=self.radius,
                        route_radius=self.space.radius, corridor_limits=self.limits,
                        elapsed_s=time.perf_counter() - started, margins=self.margins,
                        area=self.margins.area(self.true_world.area), **found)


@dataclass(frozen=True)
class _Ends:
    """The straight legs at the route's ends, where there are any: out of a berth at the
    start, into a berth or along a final approach at the goal."""

    departure: Berth | None = None
    arrival: Berth | Approach | None = None
    lead: Array | None = None  # a moving start's first point: straight ahead, to turn from

    @property
    def approach(self) -> Approach | None:
        return self.arrival if isinstance(self.arrival, Approach) else None


def _front_end(scenario: Scenario, true_world: World, seed: int | None, margins: Margins,
               started: float, rules: Rulebook) -> FrontEnd:
    stage = _Stage.of(scenario, true_world, margins, rules)
    if scenario.waypoints is not None:
        route = np.vstack([scenario.start.xy, np.array(scenario.waypoints).reshape(-1, 2),
                           scenario.goal.xy])
        segments = _given(scenario, route, stage.world, stage.radius, stage.limits,
                          stage.ahead, stage.cruise_max, stage.cap)
        traffic = plan_traffic(scenario, stage.space, route, scenario.start_time, stage.cruise,
                               0.0, None, rules)
        return stage.front(route, segments, started, rrt=None, route_info=None,
                           traffic=traffic)
    ends = _ends(stage)
    if ends.departure is None:
        ends = replace(ends, lead=_lead(stage))
    settings = scenario.planner if seed is None else replace(scenario.planner, seed=seed)
    rrt, info, ends, fallback = _searched(stage, ends, settings)
    fairway_notes: tuple[RouteNote, ...] = ()
    if scenario.colregs.fairways:  # Rule 9: the starboard side along, square across
        points, fairway_notes = _by_fairways(stage, info.points)
        info = replace(info, points=points)
    # With traffic, a timing clear of every vessel, and the route that timing needs.
    rrt_start = _rrt_start(scenario, ends)
    lead = float(np.hypot(*(rrt_start - np.array(scenario.start.xy))))
    t0 = scenario.start_time + (_leg_time(scenario, ends.departure.astern)(lead)
                                if ends.departure else
                                lead / max(abs(scenario.start_velocity[0]), 1e-3)
                                if ends.lead is not None else 0.0)
    traffic = plan_traffic(scenario, stage.space, info.points, t0, stage.cruise,
                           _step(stage, settings), np.random.default_rng(settings.seed), rules)
    if traffic.searched:
        assert traffic.schedule is not None  # a search gives a schedule
        info = replace(info, points=traffic.schedule.points)
    route, segments = _route_segments(stage, ends, info.points,
                                      traffic.schedule if traffic.searched else None)
    return stage.front(route, segments, started, rrt=rrt, route_info=info,
                       departure=ends.departure, arrival=ends.arrival, traffic=traffic,
                       fallback=fallback, fairways=fairway_notes)


def _by_fairways(stage: _Stage, points: Array) -> tuple[Array, tuple[RouteNote, ...]]:
    """The searched route kept to the starboard half along each fairway and square across
    it, where the planner's disc is free (:mod:`asvtraj.traffic.fairways`)."""
    v = stage.scenario.vessel
    found = frames(stage.scenario.colregs.fairways)
    points, notes = keep_to_starboard(points, found, v.width, stage.space.segment_free)
    return square_crossings(points, found, v.length + stage.space.radius,
                            stage.space.segment_free, notes)


def _ends(stage: _Stage) -> _Ends:
    """A berth leg at each end whose point the planner's disc cannot reach, and otherwise a
    straight final approach into the goal, where it fits."""
    scenario, space, v = stage.scenario, stage.space, stage.scenario.vessel
    margin = stage.margins.uniform
    found: dict[str, Berth | Approach | None] = {"start": None, "goal": None}
    for name, pose in (("start", scenario.start), ("goal", scenario.goal)):
        point = np.array(pose.xy)
        if space.is_free(point):
            continue
        # The leg out of a berth is held to the hull (and a given margin) in the real world.
        berth = find_berth(name, pose, space, stage.true_world, v, margin,
                           astern=scenario.limits.surge[0] < 0.0)
        if berth is None:
            index, clearance = stage.world.nearest(point)
            near = (f"{clearance:.2f} m from obstacles[{index}]" if index >= 0
                    else "too near the area's edge")
            raise PlanningFailed(
                Status.INVALID_START if name == "start" else Status.INVALID_GOAL,
                f"the {name} ({point[0]:g}, {point[1]:g}) is {near}; the planner keeps "
                f"{space.radius:.2f} m (hull circumscribed radius + margin) from obstacles and "
                f"{space.edge_distance:.2f} m from the area's edge so the hull may turn freely, "
                f"and no straight leg along its heading (ahead or astern) leads there with the "
                f"hull clear. Move the {name}, turn its heading, or give waypoints and "
                "corridors.")
        found[name] = berth
    if found["goal"] is None:  # open water: a straight final approach, where it fits
        env = scenario.environment
        arrival = scenario.goal if env.calm else replace(
            scenario.goal, heading=env.holding_heading(
                v.damping[1] + v.quadratic_damping[1] * math.hypot(*env.current)))
        found["goal"] = find_approach(arrival, space, stage.true_world, v, margin)
    departure = found["start"]
    assert departure is None or isinstance(departure, Berth)
    return _Ends(departure, found["goal"])


def _rrt_start(scenario: Scenario, ends: _Ends) -> Array:
    if ends.departure:
        return ends.departure.point
    return ends.lead if ends.lead is not None else np.array(scenario.start.xy)


def _lead(stage: _Stage) -> Array | None:
    """A moving start's first move: straight ahead along its heading for the distance it
    sails while turning a radian at the yaw rate it can make (at least its hull length), so
    the route's first turn is one the boat can sail at that speed; None at rest, or where
    the water ahead is not free for the planner's disc (the lead is then halved, twice)."""
    scenario = stage.scenario
    if not scenario.moving:
        return None
    u = abs(scenario.start_velocity[0])
    v = scenario.vessel
    rate = min(scenario.limits.yaw_rate[1], v.steady_yaw_rate_max)
    distance = max(u / max(rate, 1e-3), v.length)
    p0 = np.array(scenario.start.xy)
    ahead = np.array([math.cos(scenario.start.heading), math.sin(scenario.start.heading)])
    for share in (1.0, 0.5, 0.25):
        point: Array = p0 + share * distance * ahead
        if stage.space.is_free(point) and stage.space.segment_free(p0, point):
            return point
    return None


def _step(stage: _Stage, settings: PlannerSettings) -> float:
    """The RRT*'s longest edge (m): the scenario's, or its default for the map."""
    scenario = stage.scenario
    return settings.step if settings.step is not None else default_step(
        stage.limits, len(scenario.obstacles), _covered_area(scenario), stage.space.radius)


def _searched(stage: _Stage, ends: _Ends, settings: PlannerSettings
              ) -> tuple[RrtResult, Route, _Ends, str | None]:
    """The RRT*'s path from the start (or the end of its berth leg) to the goal (or the
    start of its approach), pulled taut; a final approach that would need a U-turn onto it
    is dropped and the route searched again to the goal itself. On a map that is mostly
    obstacles the RRT* samples the free water (:mod:`asvtraj.frontend.water`), and the route
    is the channel's through it where that is shorter than the RRT*'s path; on any map,
    where the RRT* finds no path and the channel joins the two, the route is the channel's.
    The last value says why it is (None: the route is the RRT*'s)."""
    scenario, space = stage.scenario, stage.space
    rrt_start, step = _rrt_start(scenario, ends), _step(stage, settings)
    mostly_land = mostly_obstacles(space)

    def search(goal: Array) -> tuple[RrtResult, Route, str | None]:
        water = find_water(space, rrt_start, goal) if mostly_land else None
        rrt = plan_path(space, rrt_start, goal, settings, np.random.default_rng(settings.seed),
                        cap=iteration_cap(stage.limits, step, len(scenario.obstacles)),
                        step=step, obstacles=len(scenario.obstacles), water=water,
                        channel_share=CHANNEL_SHARE)
        path, fallback = rrt.path, None
        if not rrt.status.ok:
            water = water or find_water(space, rrt_start, goal)
            if water is None or water.route is None:
                raise PlanningFailed(Status.NO_PATH, no_path_reason(rrt, space, stage.world,
                                                                     rrt_start, goal,
                                                                     settings.seed))
        if water is not None and water.route is not None and \
                polyline_length(water.route) < rrt.cost:
            path, fallback = water.route, channel_fallback(rrt, water.route, goal,
                                                           settings.seed)
        return rrt, extract_route(path, space, tighten_step=min(TIGHTEN_STEP, 0.5 * step)), \
            fallback

    rrt, info, fallback = search(ends.arrival.point if ends.arrival
                                 else np.array(scenario.goal.xy))
    approach = ends.approach
    if approach is not None and _turn_onto(info.points, approach.pose.heading) > \
            APPROACH_TURN_MAX:
        # The route would run past the goal and turn back onto its approach: a U-turn in
        # the last metres is what the approach was to spare; the boat turns at the goal.
        ends = replace(ends, arrival=None)
        rrt, info, fallback = search(np.array(scenario.goal.xy))
    return rrt, info, ends, fallback


def _route_segments(stage: _Stage, ends: _Ends, points: Array,
                    schedule: Schedule | None = None) -> tuple[Array, list[SegmentPlan]]:
    """The whole route (start to goal, the end legs included) and its segments: corridor
    chains over the searched route, a berth leg's or approach's segments at its ends. With
    the traffic stage's ``schedule`` along ``points``, a stretch it passes slowly is cut
    into more segments (:func:`~asvtraj.frontend.segments.chain_segments`)."""
    scenario, radius, cap = stage.scenario, stage.radius, stage.cap
    lead = 0.0
    if ends.lead is not None:  # the moving start's straight first move
        lead = float(np.hypot(*(points[0] - np.asarray(scenario.start.xy))))
        points = np.vstack([scenario.start.xy, points])
    links = corridor_chain(points, stage.world, radius, stage.limits)
    if links is None:
        raise PlanningFailed(Status.NO_CORRIDOR, "no chain of sailing corridors can hold the "
                             f"route: some stretch of it comes within {radius:.2f} m of an "
                             "obstacle")
    # The route ends at the goal, or joins a berth's leg or an approach anywhere in the
    # overlap of their corridors.
    time_max = LEG_TIME_SHARE * scenario.limits.segment_time_max
    scheduled = None
    if schedule is not None:
        def passed(a: float, b: float) -> float:  # (the lead is sailed as the boat is moving)
            ta, tb = schedule.time_at(np.array([max(a - lead, 0.0), max(b - lead, 0.0)]))
            return float(tb - ta)
        scheduled = (passed, time_max)
    segments = with_pivots(chain_segments(links, points, stage.ahead, stage.cruise_max, cap,
                                           ends.arrival is None, scheduled),
                           points, scenario, cap)
    route = points
    if ends.departure is not None:
        b = ends.departure
        segments = berth_segments(b, _leg_time(scenario, b.astern), time_max, cap) + segments
        route = np.vstack([scenario.start.xy, route])
    if ends.approach is not None:
        a = ends.approach
        segments = segments + approach_segments(a, _leg_time(scenario), cap)
        route = np.vstack([route, a.inner, scenario.goal.xy])
    elif ends.arrival is not None:
        assert isinstance(ends.arrival, Berth)  # not an approach
        b = ends.arrival
        arrival = berth_segments(b, _leg_time(scenario, b.astern), time_max, cap)
        segments = segments + [*arrival[:-1], replace(arrival[-1], end_fixed=True)]
        route = np.vstack([route, scenario.goal.xy])
    return route, segments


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
            assert scenario.waypoints is not None  # corridors alone need no check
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
