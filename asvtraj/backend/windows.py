"""From the route problem to one NLP over some of its segments: which transcribed shape
(:func:`nlp_for`), the window of values that fills it (start, ends, goal, corridors, heading
bounds, strips), its bounds and its initial guesses, and the goal state in a current.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.colregs import (
    near_knots,
    replan_rules,
    schedule_clock,
    segment_arcs,
    slowing_knots,
    slowing_values,
    slowings,
    start_slack,
    window_actions,
    window_fairways,
    window_rules,
)
from asvtraj.backend.dynamics import (
    Hydro,
    dynamics_function,
    earth_to_body,
    station_keeping,
    tau_to_thrust,
)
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
from asvtraj.scenario.records import Limits, Pose
from asvtraj.tolerances import HULL_AREA_ALLOWANCE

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
                  rules=() if problem.replanning else window_rules(problem, first, take),
                  fairway_rows=window_fairways(problem, first, take),
                  rule_zones=len(problem.zones) if problem.replanning and problem.traffic
                  else 0,
                  apparent_slowings=len(slowings(problem)),
                  slowing_knots=slowing_knots(problem, first, take),
                  traffic_knots=None if problem.replanning else
                  near_knots(problem, first, take),
                  extra_constraints=problem.extra_constraints)
    xs, fs, ts = scales(problem.vessel, problem.area)
    cached = transcribe.cache_info().misses
    nlp = transcribe(shape, tuple(xs), tuple(fs), ts)
    fresh = transcribe.cache_info().misses > cached or settings.key() not in nlp.solvers
    solver(nlp, settings)
    return nlp, (time.perf_counter() - started if fresh else 0.0)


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
    path, ends = problem.path, segment_arcs(problem)
    speed = problem.cruise_speed if problem.formulation == "asvtraj" \
        else CRUISE_SHARE * problem.limits.surge[1]
    guesses = [route_guess(nlp, window, path, ends, problem.limits, problem.vessel, v, True)
               for v in (speed, 0.5 * speed)]
    clock = schedule_clock(problem)
    if clock is not None:  # among traffic, the front-end's timing first
        guesses.insert(0, route_guess(nlp, window, path, ends, problem.limits,
                                      problem.vessel, speed, True, clock))
    return guesses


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
    """The first knot's state: the problem's start velocity through the water, or (at rest)
    at rest over ground: in a current the water flows past at -R(psi)^T V_c."""
    s = problem.start
    if problem.moving:
        return np.array([s.x, s.y, s.heading, *problem.start_velocity])
    u, v = (0.0, 0.0) if problem.environment is None else \
        earth_to_body(s.heading, -problem.environment[0], -problem.environment[1])
    return np.array([s.x, s.y, s.heading, u, v, 0.0])


def start_thrust(problem: RouteProblem) -> Array:
    """The first knot's thrusts: the problem's own (a re-plan: what the boat is doing), or
    those that hold the start's velocity steady (the accelerations nil: continuous with a
    boat under way; zero at rest in calm water), within the thrust bounds."""
    if problem.start_thrust is not None:
        return np.asarray(problem.start_thrust, dtype=float)
    if not problem.moving:
        return np.zeros(2)
    h = Hydro.of(problem.vessel)
    env = problem.environment or (0.0, 0.0, 0.0, 0.0)
    f = dynamics_function(h, problem.model, True)
    _, drift, _ = f(start_state(problem), np.zeros(2), np.asarray(env, dtype=float))
    drift = np.asarray(drift, dtype=float).ravel()
    tau_u, tau_r = -h.m11 * drift[0], -h.m33 * drift[2]
    low, high = problem.thrust_bounds
    out: Array = np.clip(np.asarray(tau_to_thrust(tau_u, tau_r, h.b), dtype=float), low, high)
    return out


def start_of(problem: RouteProblem) -> tuple[Array, Array, float]:
    """(state, thrusts, time) of the first knot."""
    return start_state(problem), start_thrust(problem), problem.start_time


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
                  velocity, thrust, problem.environment, float(start[2]),
                  traffic_values=problem.traffic_values,
                  held=window_actions(problem, first, take),
                  slowing_values=slowing_values(problem),
                  traffic_slack=start_slack(problem, first, take),
                  **replan_rules(problem, first, take))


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
