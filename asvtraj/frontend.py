"""The front-end: berths, RRT*, route and corridors, run in order, handing the back-end one
record per segment (the paper's Sec. III-B and IV-B).

Terms: the *route* is the polyline start -> vertices -> goal that the RRT* found and
:mod:`asvtraj.waypoints` pulled taut; a *leg* is one of its straight pieces; a *segment* is
one collocation phase of the back-end, held to one corridor box. A stretch of route that one
box cannot hold is covered by a chain of boxes (:func:`asvtraj.corridors.corridor_chain`),
one segment each; a box holding more route than the boat can sail within the segment time
limit serves several segments in a row.

The stages, in order:

1. **Berths** (:mod:`asvtraj.berth`): a start or goal nearer an obstacle than the planner's
   disc gets a straight leg along its heading, out to where the planner can begin.
2. **RRT\\*** (:mod:`asvtraj.rrtstar`) on the swept disc of the planner's radius
   :func:`~asvtraj.world.safety_radius` + :data:`ROUTE_SLACK`, the straight line tried first.
3. **Route** (:mod:`asvtraj.waypoints`): shortcut, tightened and refined to the taut string of
   its homotopy for that disc.
4. **Corridors** (:mod:`asvtraj.corridors`): chains of boxes clear of the obstacles grown by
   the safety radius. The route keeps :data:`ROUTE_SLACK` more than the boxes need: a box
   holding a stretch of route that passes an obstacle's corner diagonally holds about
   2 x ROUTE_SLACK of it, so the slack sets how many boxes a corner takes.

What the back-end and the verification need to know about a segment travels in one frozen
:class:`SegmentPlan` (OMPL's ``ProblemDefinition`` carries start, goal and objective to every
planner in the same way): its corridor, where it ends on the route and whether the
trajectory must pass exactly there (a given waypoint, the goal) or may cross into the next
box anywhere in their overlap (every junction the front-end chose), its collocation
intervals, and the extra bounds a berth leg needs (a turned strip for the centre, a heading
held near the moored one).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from asvtraj.berth import Berth, find_berth
from asvtraj.corridors import Link, Polyline, corridor_chain
from asvtraj.errors import PlanningFailed, ScenarioError, Status
from asvtraj.geometry import Box, Strip
from asvtraj.margins import Margins, plan_margins
from asvtraj.rrtstar import RrtResult, default_step, iteration_cap, plan_path
from asvtraj.scenario import Scenario
from asvtraj.waypoints import Route, extract_route, min_leg_time, split_evenly
from asvtraj.world import DiscSpace, World, edge_radius, safety_radius

# A berth leg is split into more segments when the boat could not sail it from rest within
# this share of T: the rest is left for arriving in a useful state.
LEG_TIME_SHARE = 0.8
# A stretch of route is split into more segments when the boat could not sail it at the
# cruise speed within this share of T (the rest for turning, speeding up and slowing down).
# Junctions are free, so the cut costs the trajectory nothing.
CRUISE_TIME_SHARE = 0.5
TIGHTEN_STEP = 0.5  # m, first pattern-search step when pulling the route taut
ROUTE_SLACK = 0.05  # m the route keeps beyond the corridors' radius (see the docstring)
INTERVAL_SPACING = 0.5  # m of route per collocation interval in a segment the front-end made,
MIN_INTERVALS = 4  # at least this many intervals, and at most optimizer.intervals. It is a
# first guess: the back-end refines any segment whose intervals come out too long
# (asvtraj.backend.refine).
INTERVAL_GUESS_S = 0.5  # s per interval where a segment's duration can be foreseen
# The first and the last segment get the intervals to turn on the spot between the start's
# heading and the route's, or the route's and the goal's: at half the yaw-rate limit, plus
# this long to start and stop turning.
PIVOT_EXTRA_S = 4.0

Array = NDArray[np.float64]


@dataclass(frozen=True)
class HeadingHold:
    """A segment whose heading stays within ``tol`` (rad) of the start's heading
    (``at_start``) or of the heading the route arrives at the goal with (a berth leg)."""

    at_start: bool
    tol: float


@dataclass(frozen=True)
class SegmentPlan:
    """What the front-end decided about one segment.

    ``end`` is where the segment ends on the route ((2,) m); with ``end_fixed`` the trajectory
    must pass exactly there (a given waypoint, the goal), otherwise only somewhere in the
    overlap of this corridor and the next. A segment cut from a longer one in the same box
    (for the time limit) ends on a *gate* instead: the line through ``end`` on which the
    coordinate ``gate`` (0: x, 1: y) is held, across the route; else the junction could slide
    along the route with nothing to choose between its places, and Ipopt would wander.
    ``intervals`` is its number of collocation intervals (None: the optimizer's setting).
    ``lane`` is a turned strip the centre must keep to as well as the ``corridor``;
    ``heading`` a heading bound (both for berth legs, :mod:`asvtraj.berth`).
    """

    corridor: Box
    end: Array
    end_fixed: bool = True
    gate: int | None = None  # the coordinate held at ``end`` when it is not fixed
    lane: Strip | None = None
    heading: HeadingHold | None = None
    intervals: int | None = None
    astern: bool = False  # a berth leg sailed astern

    def as_dict(self) -> dict[str, object]:
        """The segment as ``summary.json`` records it (so anyone can re-solve the problem)."""
        lane = None if self.lane is None else self.lane.as_dict()
        heading = None if self.heading is None else {
            "at_start": self.heading.at_start, "tol_deg": math.degrees(self.heading.tol)}
        return {"corridor": self.corridor.as_dict(), "end": [float(v) for v in self.end],
                "end_fixed": self.end_fixed, "gate": self.gate,
                "intervals": self.intervals, "astern": self.astern, "lane": lane,
                "heading": heading}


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
    departure: Berth | None = None  # the straight first leg out of a berth (asvtraj.berth)
    arrival: Berth | None = None  # the straight last leg into one
    margins: Margins | None = None  # the clearance kept beyond the hull (asvtraj.margins)
    area: Box | None = None  # where the hull keeps to: the area, less the edges' margins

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
    (waypoints.min_leg_time), ahead or astern."""
    v, lim = scenario.vessel, scenario.limits
    speed = abs(lim.surge[0]) if astern else lim.surge[1]
    thrust = 2.0 * (abs(v.thrust_min) if astern else v.thrust_max)
    return lambda distance: min_leg_time(distance, speed, thrust, v.mass, v.damping[0])


def given_segments(route: Array, corridors: tuple[Box, ...]) -> tuple[SegmentPlan, ...]:
    """One segment per leg of ``route``, each ending at its fixed route point."""
    return tuple(SegmentPlan(box, np.asarray(end, dtype=float)) for box, end in
                 zip(corridors, route[1:], strict=True))


def intervals_for(length: float, cap: int, duration: float = 0.0) -> int:
    """Collocation intervals of a front-end segment holding ``length`` m of route that takes
    at least ``duration`` s (the first guess, see :data:`INTERVAL_SPACING`)."""
    by_time = math.ceil(duration / INTERVAL_GUESS_S)
    return int(min(max(cap, by_time),
                   max(MIN_INTERVALS, math.ceil(length / INTERVAL_SPACING), by_time)))


def chain_segments(links: Sequence[Link], route: Array, leg_time: Callable[[float], float],
                   time_max: float, cap: int, last_fixed: bool) -> list[SegmentPlan]:
    """The segments of a corridor chain along ``route``: one per box, or several in a row
    where a box holds more route than the boat sails within ``time_max`` (``leg_time(d)`` is
    the time it takes to sail d m). Each
    junction is free, placed in the middle of the overlap; the last segment ends at the
    route's end (fixed when ``last_fixed``)."""
    line = Polyline(route)
    out: list[SegmentPlan] = []
    for i, link in enumerate(links):
        # Where this box's segments begin and end on the route: the junction before it (or
        # the route's start), the junction after it (or the route's end).
        begin = 0.0 if i == 0 else 0.5 * (link.start + links[i - 1].end)
        finish = line.length if i == len(links) - 1 else 0.5 * (links[i + 1].start + link.end)
        pieces = split_evenly(finish - begin, leg_time, time_max)
        for k in range(1, pieces + 1):
            s = begin + (finish - begin) * k / pieces
            last = i == len(links) - 1 and k == pieces
            out.append(SegmentPlan(link.box, line.at(s), end_fixed=last and last_fixed,
                                   gate=_gate(line, s) if k < pieces else None,
                                   intervals=intervals_for((finish - begin) / pieces, cap)))
    return out


def _gate(line: Polyline, s: float) -> int:
    """The coordinate to hold across the route at arc length ``s``: x where the route runs
    more east-west, y where it runs more north-south."""
    d = line.at(min(s + 1e-3, line.length)) - line.at(max(s - 1e-3, 0.0))
    return 0 if abs(d[0]) >= abs(d[1]) else 1


def _with_pivots(segments: list[SegmentPlan], route: Array, scenario: Scenario,
                 cap: int) -> list[SegmentPlan]:
    """``segments`` with the first and the last given the time to turn on the spot at the
    start and at the goal (see :data:`PIVOT_EXTRA_S`)."""
    rate = 0.5 * min(abs(scenario.limits.yaw_rate[0]), abs(scenario.limits.yaw_rate[1]))

    def turn(heading: float, a: Array, b: Array) -> float:
        d = math.atan2(b[1] - a[1], b[0] - a[0])
        return abs((d - heading + math.pi) % (2.0 * math.pi) - math.pi)

    out = list(segments)
    for index, angle in ((0, turn(scenario.start.heading, route[0], route[1])),
                         (-1, turn(scenario.goal.heading + math.pi, route[-1], route[-2]))):
        seg = out[index]
        if seg.intervals is None or seg.heading is not None:
            continue
        need = angle / max(rate, 1e-9) + PIVOT_EXTRA_S
        out[index] = replace(seg, intervals=max(seg.intervals,
                                                math.ceil(need / INTERVAL_GUESS_S)))
    return out


def _berth_segments(berth: Berth, leg_time: Callable[[float], float], time_max: float,
                    cap: int) -> list[SegmentPlan]:
    """The berth leg as segments: split where it is longer than the boat sails within
    ``time_max`` (slowly astern), each holding the heading and keeping to the leg's strip."""
    here, there = np.array(berth.pose.xy), berth.point
    a, b = (here, there) if berth.end == "start" else (there, here)
    length = float(np.linalg.norm(b - a))
    pieces = split_evenly(length, leg_time, time_max)
    hold = HeadingHold(berth.end == "start", berth.heading_tol)
    gate = 0 if abs(b[0] - a[0]) >= abs(b[1] - a[1]) else 1
    least = leg_time(length / pieces) + PIVOT_EXTRA_S  # slow, astern
    return [SegmentPlan(berth.corridor, a + (b - a) * k / pieces, end_fixed=False,
                        gate=gate if k < pieces else None, lane=berth.lane, heading=hold,
                        astern=berth.astern, intervals=intervals_for(length / pieces, cap, least))
            for k in range(1, pieces + 1)]


def _covered_area(scenario: Scenario) -> float:
    return sum(o.area for o in scenario.obstacles)


def front_end(scenario: Scenario, world: World, seed: int | None = None,
              margins: Margins | None = None) -> FrontEnd:
    """Route and segments for ``scenario``: the given waypoints (and corridors), or berths,
    RRT*, route and corridor chains (see the module docstring), keeping ``margins`` (default:
    :func:`asvtraj.margins.plan_margins`'). Where the map plans only without the default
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
        if not (margins.adaptive and margins.any):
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
    cruise = max(min(scenario.optimizer.cruise_speed, lim.surge[1]), 1e-3)

    def ahead(distance: float) -> float:
        return distance / cruise

    cruise_max = CRUISE_TIME_SHARE * lim.segment_time_max

    if scenario.waypoints is not None:
        route = np.vstack([scenario.start.xy, np.array(scenario.waypoints).reshape(-1, 2),
                           scenario.goal.xy])
        segments = _given(scenario, route, world, radius, limits, ahead, cruise_max, cap)
        return FrontEnd(route=route, segments=tuple(segments), rrt=None, route_info=None,
                        safety_radius=radius, route_radius=space.radius,
                        corridor_limits=limits, elapsed_s=time.perf_counter() - started,
                        margins=margins, area=area)

    berths: dict[str, Berth] = {}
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

    settings = scenario.planner if seed is None else replace(scenario.planner, seed=seed)
    rrt_start = berths["start"].point if "start" in berths else np.array(scenario.start.xy)
    rrt_goal = berths["goal"].point if "goal" in berths else np.array(scenario.goal.xy)
    step = settings.step if settings.step is not None else default_step(
        limits, len(scenario.obstacles), _covered_area(scenario), space.radius)
    rrt = plan_path(space, rrt_start, rrt_goal, settings, np.random.default_rng(settings.seed),
                    cap=iteration_cap(limits, step, len(scenario.obstacles)), step=step,
                    obstacles=len(scenario.obstacles))
    if not rrt.status.ok:
        raise PlanningFailed(Status.NO_PATH, _no_path_reason(rrt, space, world, rrt_goal,
                                                             settings.seed))
    info = extract_route(rrt.path, space, tighten_step=min(TIGHTEN_STEP, 0.5 * step))
    links = corridor_chain(info.points, world, radius, limits)
    if links is None:
        raise PlanningFailed(Status.NO_CORRIDOR, "no chain of sailing corridors can hold the "
                             f"route: some stretch of it comes within {radius:.2f} m of an "
                             "obstacle")
    segments = _with_pivots(chain_segments(links, info.points, ahead, cruise_max, cap,
                                           "goal" not in berths), info.points, scenario, cap)
    route = info.points
    if "start" in berths:
        b = berths["start"]
        segments = _berth_segments(b, _leg_time(scenario, b.astern), time_max, cap) + segments
        route = np.vstack([scenario.start.xy, route])
    if "goal" in berths:
        b = berths["goal"]
        arrival = _berth_segments(b, _leg_time(scenario, b.astern), time_max, cap)
        segments = segments + [*arrival[:-1], replace(arrival[-1], end_fixed=True)]
        route = np.vstack([route, scenario.goal.xy])
    return FrontEnd(route=route, segments=tuple(segments), rrt=rrt, route_info=info,
                    safety_radius=radius, route_radius=space.radius, corridor_limits=limits,
                    elapsed_s=time.perf_counter() - started, departure=berths.get("start"),
                    arrival=berths.get("goal"), margins=margins, area=area)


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


def _no_path_reason(rrt: RrtResult, space: DiscSpace, world: World, goal: Array,
                    seed: int) -> str:
    """What the search measured when it found no path: its budget and how it ended, how near
    its tree came to the goal, and the gaps the planner's disc cannot pass."""
    nearest = float(np.min(np.linalg.norm(rrt.nodes - goal, axis=1))) if len(rrt.nodes) \
        else math.inf
    needed = 2.0 * space.radius
    reason = (f"RRT* (seed {seed}) ran {rrt.iterations} iterations in {rrt.elapsed_s:.1f} s "
              f"(stopped: {rrt.stopped}, cap {rrt.cap}); its tree of {len(rrt.nodes)} nodes "
              f"came within {nearest:.2f} m of the goal. ")
    gaps = world.gaps(needed, space.radius + space.edge)
    if gaps:
        width, i, j, where = gaps[-1]  # the widest of those the disc cannot pass
        between = f"obstacles[{i}] and " + ("the area's edge" if j < 0 else f"obstacles[{j}]")
        reason += (f"{len(gaps)} gap{'s' if len(gaps) > 1 else ''} in the map "
                   f"{'are' if len(gaps) > 1 else 'is'} too narrow for the planner's disc "
                   f"({needed:.2f} m between obstacles, so the hull may turn anywhere), the "
                   f"widest {width:.2f} m between {between} near ({where[0]:.1f}, "
                   f"{where[1]:.1f}). The planner does not pass gaps that a hull could only "
                   "pass held along them. ")
    else:
        reason += f"No gap between obstacles is narrower than the {needed:.2f} m disc. "
    if rrt.stopped in ("cap", "iterations", "time budget"):
        reason += "Raise planner.iterations or planner.time_budget_s, or widen the gap."
    else:
        reason += "The goal may be walled in: widen a gap or move the goal."
    return reason
