"""From the route problem to one NLP over some of its segments: which transcribed shape
(:func:`nlp_for`), the window of values that fills it (start, ends, goal, corridors, heading
bounds, strips), its bounds and its initial guesses, and the goal state in a current.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import shapely
from numpy.typing import NDArray

from asvtraj.backend.colregs import window_knots
from asvtraj.backend.dynamics import Hydro, earth_to_body, station_keeping
from asvtraj.backend.guesses import route_guess, straight_guess, unwrap_near
from asvtraj.backend.layout import Nlp, Shape, Window, scales
from asvtraj.backend.problem import RouteProblem
from asvtraj.backend.solve import (
    DEFAULT_SETTINGS,
    Bounds,
    IpoptSettings,
    SolveFailed,
    solver,
)
from asvtraj.backend.transcription import transcribe
from asvtraj.errors import Status
from asvtraj.frontend.segments import SegmentPlan
from asvtraj.geometry.shapes import arc_lengths
from asvtraj.scenario.records import Limits, Pose
from asvtraj.scenario.tracks import positions
from asvtraj.tolerances import HULL_AREA_ALLOWANCE
from asvtraj.traffic.sides import RuleRow, rule_rows

Array = NDArray[np.float64]

CRUISE_SHARE = 0.3  # initial guess: sail at this share of the surge limit


def nlp_for(problem: RouteProblem, first: int, take: int,
            settings: IpoptSettings = DEFAULT_SETTINGS) -> tuple[Nlp, float]:
    """The (possibly cached) NLP for segments ``first`` .. ``first + take - 1`` of
    ``problem``, and the time spent building it (and its Ipopt instance) in this call: 0 when
    both came from the caches."""
    started = time.perf_counter()
    lim = problem.limits
    accel = any(a is not None for a in (lim.surge_accel, lim.sway_accel, lim.yaw_accel))
    window = range(first, first + take)
    reach = problem.area.shrunk(problem.vessel.circumscribed_radius + HULL_AREA_ALLOWANCE)
    near = tuple(not reach.contains_box(problem.segments[s].corridor) for s in window)
    slowing = tuple(problem.segments[s].slowing for s in window)
    shape = Shape(hydro=Hydro.of(problem.vessel), model=problem.model,
                  objective=problem.objective,
                  intervals=tuple(problem.intervals_of(s) for s in window),
                  hull=(problem.vessel.length, problem.vessel.width), accel_bounds=accel,
                  lanes=any(s.lane is not None for s in problem.segments),
                  formulation=problem.formulation, near_edge=None if all(near) else near,
                  environment=problem.environment is not None,
                  slowing=slowing if any(slowing) else None, traffic=problem.traffic_terms,
                  own_speed=problem.own_speed_max if problem.traffic_terms else 0.0,
                  rules=window_rules(problem, first, take),
                  traffic_knots=near_knots(problem, first, take),
                  extra_constraints=problem.extra_constraints)
    xs, fs, ts = scales(problem.vessel, problem.area)
    cached = transcribe.cache_info().misses
    nlp = transcribe(shape, tuple(xs), tuple(fs), ts)
    fresh = transcribe.cache_info().misses > cached or settings.key() not in nlp.solvers
    solver(nlp, settings)
    return nlp, (time.perf_counter() - started if fresh else 0.0)


def near_knots(problem: RouteProblem, first: int, take: int
               ) -> tuple[tuple[int, ...], ...] | None:
    """Per other vessel, the window's knots that need its clearance rows: those of the
    segments whose corridor (which bounds the knots' positions) comes within reach of the
    vessel's path over the longest the window's plan may last (every segment at
    ``limits.segment_time_max``) plus its stadium's half length. Rows elsewhere could never
    be active, and each costs the NLP's build and every iteration. None without traffic."""
    terms = problem.traffic_terms
    if not terms:
        return None
    horizon = problem.count * problem.limits.segment_time_max
    offsets = np.concatenate([[0], np.cumsum([problem.intervals_of(s)
                                              for s in range(first, first + take)])])
    boxes = [shapely.box(b.x_min, b.y_min, b.x_max, b.y_max)
             for b in (problem.segments[s].corridor for s in range(first, first + take))]
    out = []
    for vessel, term in zip(problem.traffic, terms, strict=True):
        times = sorted({0.0, horizon, *(k[0] for k in vessel.track if 0.0 < k[0] < horizon)})
        path = positions(vessel, times)
        swept = shapely.LineString(path) if len(path) > 1 else shapely.Point(path[0])
        reach = term.reach + term.half_length
        knots: set[int] = set()
        for j, box in enumerate(boxes):
            if shapely.distance(box, swept) <= reach:
                knots.update(range(int(offsets[j]), int(offsets[j + 1]) + 1))
        out.append(tuple(sorted(knots)))
    return tuple(out)


def window_rules(problem: RouteProblem, first: int, take: int) -> tuple[RuleRow, ...]:
    """The COLREGs rows of the window (asvtraj.backend.colregs): the side of each vessel the
    front-end's timing kept; none without traffic rules or a schedule."""
    clock = _clock(problem) if problem.zones and problem.traffic else None
    if clock is None:
        return ()
    times, points = window_knots(problem, first, take, clock, _arc_lengths(problem))
    return rule_rows(problem.zones, times, points, problem.safety_distance)


def nlp_bounds(problem: RouteProblem, window: Window) -> Bounds:
    weights = problem.weights
    low, high = problem.thrust_bounds  # the vessel's, less the controller's reserve
    planned = problem.vessel if (low, high) == (problem.vessel.thrust_min,
                                                problem.vessel.thrust_max) else \
        replace(problem.vessel, thrust_min=low, thrust_max=high)
    return Bounds(window, problem.limits, problem.area, planned, weights)


def straight_guesses(nlp: Nlp, problem: RouteProblem, window: Window,
                      first: int) -> list[Array]:
    ends = problem.points[first + 1:first + 1 + nlp.shape.segments]
    return [straight_guess(nlp, window, ends, problem.limits, problem.vessel, share)
            for share in (CRUISE_SHARE, 0.5 * CRUISE_SHARE)]


def route_guesses(nlp: Nlp, problem: RouteProblem, window: Window) -> list[Array]:
    """Guesses that follow the whole route (a joint window), at the cruise speed and half."""
    path, ends = problem.path, _arc_lengths(problem)
    speed = problem.cruise_speed if problem.formulation == "asvtraj" \
        else CRUISE_SHARE * problem.limits.surge[1]
    guesses = [route_guess(nlp, window, path, ends, problem.limits, problem.vessel, v, True)
               for v in (speed, 0.5 * speed)]
    clock = _clock(problem)
    if clock is not None:  # among traffic, the front-end's timing first
        guesses.insert(0, route_guess(nlp, window, path, ends, problem.limits,
                                      problem.vessel, speed, True, clock))
    return guesses


def _clock(problem: RouteProblem) -> tuple[Array, Array] | None:
    """The front-end's timing (its schedule) as arc lengths along the problem's path and the
    times the boat passes them; the path's vertices the schedule does not hold (berth legs,
    a final approach) at the cruise speed from their neighbours. None without a schedule."""
    if problem.schedule is None:
        return None
    path = problem.path
    cum = arc_lengths(path)
    times = np.full(len(path), np.nan)
    for p, t in zip(problem.schedule.points, problem.schedule.times, strict=True):
        hit = np.nonzero(np.hypot(*(path - p).T) < 1e-6)[0]
        if hit.size:
            times[hit[0]] = t
    known = np.nonzero(np.isfinite(times))[0]
    if known.size == 0:
        return None
    cruise = max(problem.cruise_speed, 1e-3)
    first, last = known[0], known[-1]
    times[:first] = times[first] - (cum[first] - cum[:first]) / cruise
    times[last + 1:] = times[last] + (cum[last + 1:] - cum[last]) / cruise
    inner = np.isnan(times)
    times[inner] = np.interp(cum[inner], cum[~inner], times[~inner])
    return cum, np.maximum.accumulate(times - times[0])


def _arc_lengths(problem: RouteProblem) -> Array:
    """Arc length along the problem's path at which each segment ends (its end point lies on
    the path, in order)."""
    path = problem.path
    cum = arc_lengths(path)
    out: list[float] = []
    leg = 0
    for seg in problem.segments:
        best = (math.inf, 0.0, leg)
        for i in range(leg, len(path) - 1):
            a, b = path[i], path[i + 1]
            d = b - a
            w = 0.0 if not d @ d else float(np.clip((seg.end - a) @ d / (d @ d), 0.0, 1.0))
            gap = float(np.linalg.norm(a + w * d - seg.end))
            if gap < best[0] - 1e-12:
                best = (gap, float(cum[i] + w * (cum[i + 1] - cum[i])), i)
            if gap < 1e-9:
                break
        out.append(max(best[1], out[-1] if out else 0.0))
        leg = best[2]
    return np.array(out)


def time_lower_bound(distance: float, limits: Limits) -> float:
    """No boat keeping |u| and |v| within ``limits`` covers ``distance`` faster (s)."""
    speed = math.hypot(max(abs(limits.surge[0]), abs(limits.surge[1])),
                       max(abs(limits.sway[0]), abs(limits.sway[1])))
    return distance / speed if speed > 0 else math.inf


def check_reachable(problem: RouteProblem) -> None:
    points, lim = problem.points, problem.limits
    for i, (a, b) in enumerate(zip(points[:-1], points[1:], strict=True), start=1):
        distance = float(np.hypot(*(b - a)))
        least = time_lower_bound(distance, lim)
        if least > lim.segment_time_max:
            raise SolveFailed(
                Status.TIME_LIMIT, i,
                f"the segment is {distance:.2f} m long; within the speed limits (|u| <= "
                f"{max(map(abs, lim.surge)):g}, |v| <= {max(map(abs, lim.sway)):g} m/s) it "
                f"takes at least {least:.2f} s, more than limits.segment_time_max = "
                f"{lim.segment_time_max:g} s; raise the limit or add waypoints")


def start_state(problem: RouteProblem) -> Array:
    """At rest over ground: in a current the water flows past at -R(psi)^T V_c."""
    s = problem.start
    u, v = (0.0, 0.0) if problem.environment is None else \
        earth_to_body(s.heading, -problem.environment[0], -problem.environment[1])
    return np.array([s.x, s.y, s.heading, u, v, 0.0])


def _at_the_goal(problem: RouteProblem) -> tuple[float | None, tuple[float, float, float],
                                                   tuple[float, float]]:
    """How the boat arrives (see :func:`asvtraj.backend.dynamics.station_keeping`): in calm water at
    rest with zero thrust, at the scenario's heading (None); in a current or wind holding
    station, heading into them, at the heading that takes."""
    if problem.environment is None:
        return None, (0.0, 0.0, 0.0), (0.0, 0.0)
    e = problem.environment
    psi, nu, thrust = station_keeping(Hydro.of(problem.vessel), problem.model, (e[0], e[1]),
                                      (e[2], e[3]))
    return psi, nu, thrust


def goal_pose(problem: RouteProblem) -> Pose:
    """The pose the plan ends in: the goal, at its heading or (in a current or wind) at the
    one that holds station there."""
    psi, _, _ = _at_the_goal(problem)
    g = problem.goal
    return g if psi is None else Pose(g.x, g.y, psi)


def _heading_bounds(problem: RouteProblem, segments: range,
                    goal: float | None) -> tuple[tuple[float, float] | None, ...]:
    """Heading bounds of route ``segments`` (one NLP's): around the start's heading on a
    departure leg, around the (unwrapped) ``goal`` heading on an arrival leg."""
    out: list[tuple[float, float] | None] = []
    for s in segments:
        hold = problem.segments[s].heading
        bounds = None
        if hold is not None and not hold.at_start and goal is not None:
            bounds = (goal - hold.tol, goal + hold.tol)
        if hold is not None and hold.at_start:
            psi = problem.start.heading
            bounds = (psi - hold.tol, psi + hold.tol)
        out.append(bounds)
    return tuple(out)


def window_for(problem: RouteProblem, first: int, take: int, start: tuple[Array, Array, float],
            goal: float | None, free_junctions: bool = False) -> Window:
    """The values of one NLP over segments ``first`` .. ``first + take - 1``; with
    ``free_junctions`` only the ends the front-end fixed are held."""
    segments = problem.segments[first:first + take]
    _, velocity, thrust = _at_the_goal(problem)
    ends = tuple(_held_end(s) if free_junctions else np.asarray(s.end, float)
                 for s in segments)
    return Window(start[0], start[1], ends, goal,
                  tuple(s.corridor for s in segments),
                  _heading_bounds(problem, range(first, first + take), goal),
                  tuple(s.lane for s in segments) if any(s.lane for s in problem.segments)
                  else (),
                  tuple(problem.formulation == "asvtraj" and not s.astern for s in segments),
                  velocity, thrust, problem.environment, float(start[2]))


def _held_end(segment: SegmentPlan) -> Array:
    """The segment's end as the joint NLP holds it: fixed, on its gate (NaN: the free
    coordinate), or free (both NaN)."""
    end = np.asarray(segment.end, dtype=float)
    if segment.end_fixed:
        return end
    held = np.full(2, np.nan)
    if segment.gate is not None:
        held[segment.gate] = end[segment.gate]
    return held


def arrival_heading(problem: RouteProblem) -> float:
    """The goal's heading, unwrapped to the equivalent nearest the direction the route
    arrives in (followed from the start's heading), so no plan adds a full turn."""
    heading = float(problem.start.heading)
    path = problem.path
    for a, b in zip(path[:-1], path[1:], strict=True):
        if np.linalg.norm(b - a) > 1e-9:
            heading = unwrap_near(math.atan2(b[1] - a[1], b[0] - a[0]), heading)
    return unwrap_near(goal_pose(problem).heading, heading)
