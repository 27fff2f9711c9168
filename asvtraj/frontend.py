"""The front-end: berths, RRT*, route and corridors, run in order, handing the back-end one
record per segment (the paper's Sec. III-B and IV-B).

Terms: the *route* is the polyline start -> waypoints -> goal; a *leg* is one of its straight
pieces; a *segment* is one collocation phase of the back-end, held to one corridor box. Here
each leg is one segment.

What the back-end and the verification need to know about a segment travels in one frozen
:class:`SegmentPlan` (OMPL's ``ProblemDefinition`` carries start, goal and objective to every
planner in the same way): its corridor, where it ends on the route and whether the trajectory
must pass exactly there, and the extra bounds a berth leg needs (a turned strip for the
centre, a heading held near the moored one).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from asvtraj.berth import Berth, find_berth
from asvtraj.corridors import corridors_for
from asvtraj.errors import PlanningFailed, Status
from asvtraj.geometry import Box, Strip
from asvtraj.rrtstar import RrtResult, default_step, plan_path
from asvtraj.scenario import Scenario
from asvtraj.waypoints import Route, extract_route, min_leg_time
from asvtraj.world import BoxSpace, World, edge_radius, safety_radius

# A leg is split when the boat could not sail it from rest within this share of T: the rest
# is left for turning and for arriving at the next waypoint in a useful state.
LEG_TIME_SHARE = 0.8
TIGHTEN_STEP = 0.5  # m, first pattern-search step when pulling the route taut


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
    must pass exactly there (a waypoint, the goal). ``lane`` is a turned strip the centre must
    keep to as well as the ``corridor``; ``heading`` a heading bound (both for berth legs,
    :mod:`asvtraj.berth`).
    """

    corridor: Box
    end: np.ndarray
    end_fixed: bool = True
    lane: Strip | None = None
    heading: HeadingHold | None = None

    def as_dict(self) -> dict[str, object]:
        """The segment as ``summary.json`` records it (so anyone can re-solve the problem)."""
        lane = None if self.lane is None else self.lane.as_dict()
        heading = None if self.heading is None else {
            "at_start": self.heading.at_start, "tol_deg": float(np.degrees(self.heading.tol))}
        return {"corridor": self.corridor.as_dict(), "end": [float(v) for v in self.end],
                "end_fixed": self.end_fixed, "lane": lane, "heading": heading}


@dataclass(frozen=True)
class FrontEnd:
    """The route and its segments. ``rrt`` is None when the scenario gave the waypoints."""

    route: np.ndarray  # (K + 2, 2): start, waypoints, goal
    segments: tuple[SegmentPlan, ...]
    rrt: RrtResult | None
    route_info: Route | None
    safety_radius: float
    corridor_limits: Box
    elapsed_s: float
    departure: Berth | None = None  # the straight first leg out of a berth (asvtraj.berth)
    arrival: Berth | None = None  # the straight last leg into one

    @property
    def waypoints(self) -> np.ndarray:
        return self.route[1:-1]

    @property
    def corridors(self) -> tuple[Box, ...]:
        return tuple(s.corridor for s in self.segments)


def _leg_time(scenario: Scenario) -> Callable[[float], float]:
    """Shortest time to sail a leg of a given length from rest (waypoints.min_leg_time)."""
    v = scenario.vessel
    return lambda distance: min_leg_time(distance, scenario.limits.surge[1],
                                         2.0 * v.thrust_max, v.mass, v.damping[0])


def given_segments(route: np.ndarray, corridors: tuple[Box, ...]) -> tuple[SegmentPlan, ...]:
    """One segment per leg of ``route``, each ending at its fixed route point."""
    return tuple(SegmentPlan(box, np.asarray(end, dtype=float)) for box, end in
                 zip(corridors, route[1:], strict=True))


def front_end(scenario: Scenario, world: World, seed: int | None = None) -> FrontEnd:
    """Waypoints and corridors for ``scenario``: given ones, or RRT* + route + grown boxes
    (plus a straight berth leg at a start or goal too near an obstacle for the planner's
    disc, :mod:`asvtraj.berth`).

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

    rrt, info, berths = None, None, {}
    if scenario.waypoints is not None:
        route = np.vstack([start, np.array(scenario.waypoints).reshape(-1, 2), goal])
    else:
        for name, pose in (("start", scenario.start), ("goal", scenario.goal)):
            point = np.array(pose.xy)
            if space.is_free(point):
                continue
            berth = find_berth(name, pose, space, world, v, margin,
                               astern=scenario.limits.surge[0] < 0.0)
            if berth is None:
                index, clearance = world.nearest(point)
                near = (f"{clearance:.2f} m from obstacles[{index}]" if index >= 0
                        else "too near the area's edge")
                raise PlanningFailed(
                    Status.INVALID_START if name == "start" else Status.INVALID_GOAL,
                    f"the {name} ({point[0]:g}, {point[1]:g}) is {near}; the planner keeps "
                    f"{radius:.2f} m (hull circumscribed radius + margin) from obstacles and "
                    f"{space.edge:.2f} m from the area's edge so the hull may turn freely, and "
                    f"no straight leg along its heading (ahead or astern) leads there with the "
                    f"hull clear. Move the {name}, turn its heading, or give waypoints and "
                    "corridors.")
            berths[name] = berth
        settings = scenario.planner
        if seed is not None:
            settings = replace(settings, seed=seed)
        rrt_start = berths["start"].point if "start" in berths else start
        rrt_goal = berths["goal"].point if "goal" in berths else goal
        rrt = plan_path(space, rrt_start, rrt_goal, settings,
                        np.random.default_rng(settings.seed))
        if not rrt.status.ok:
            raise PlanningFailed(
                Status.NO_PATH, f"RRT* found no path in {rrt.iterations} iterations (seed "
                f"{settings.seed}); the goal may be walled in, or a gap may be narrower than "
                f"{2 * radius:.2f} m. Raise planner.iterations, or widen the gap.")
        step = settings.step if settings.step is not None else default_step(limits)
        info = extract_route(rrt.path, space, tighten_step=min(TIGHTEN_STEP, 0.5 * step),
                             min_leg=0.5 * v.length, leg_time=_leg_time(scenario),
                             time_max=LEG_TIME_SHARE * scenario.limits.segment_time_max)
        route = np.vstack([start] * ("start" in berths) + [info.points]
                          + [goal] * ("goal" in berths))

    if scenario.corridors is not None:
        corridors = scenario.corridors
    else:
        first = 1 if "start" in berths else 0
        last = len(route) - (2 if "goal" in berths else 1)
        boxes, failed = corridors_for(route[first:last + 1], world, radius, limits)
        boxes = [b.corridor for b in berths.values() if b.end == "start"] + boxes \
            + [b.corridor for b in berths.values() if b.end == "goal"]
        failed = [i + first for i in failed]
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
            raise PlanningFailed(Status.NO_CORRIDOR, message, segment=i + 1)
        corridors = tuple(b for b in boxes if b is not None)
    segments = list(given_segments(route, corridors))
    for berth, index in ((berths.get("start"), 0), (berths.get("goal"), len(segments) - 1)):
        if berth is not None:
            segments[index] = replace(segments[index], lane=berth.lane,
                                      heading=HeadingHold(berth.end == "start",
                                                          berth.heading_tol))
    return FrontEnd(route=route, segments=tuple(segments), rrt=rrt, route_info=info,
                    safety_radius=radius, corridor_limits=limits,
                    elapsed_s=time.perf_counter() - started,
                    departure=berths.get("start"), arrival=berths.get("goal"))
