"""The back-end's strategy: which NLPs are solved, in which order, from which guesses, and
what happens when one fails (the paper's Algorithm 2 and what we add to it).

* **sequential** (:func:`solve_sequential`) is the paper's Algorithm 2: segment after
  segment, each from the previous one's end state, greedy. A leg shorter than
  :data:`SHORT_LEG` hull lengths, or an arrival berth leg, is solved together with the one
  before it; and when a segment cannot be sailed from where the one before ended, the two are
  solved again together, once, from where the earlier one began (backtracking).
* **joint** (:func:`solve_joint`, the default) solves all segments in one NLP. Each junction
  the front-end chose is free within the overlap of the two corridors it joins; waypoints the
  scenario gives stay fixed, as in the paper. It starts from a guess that follows the route
  at the cruise speed (:func:`asvtraj.transcription.route_guess`).
* **fallbacks** (:func:`solve_route`): when joint mode fails from its guesses, the route is
  solved sequentially and the joint NLP again from that answer; when sequential mode fails,
  jointly. :func:`solve_objectives` then rescues an objective whose solves all failed by
  solving it jointly from the other objective's trajectory (the two share every constraint,
  so that is a feasible start).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from asvtraj.dynamics import Hydro, earth_to_body, station_keeping
from asvtraj.errors import Status
from asvtraj.frontend import SegmentPlan
from asvtraj.integrate import forward_drift
from asvtraj.problem import RouteProblem
from asvtraj.scenario import Limits, Pose
from asvtraj.solve import (
    DEFAULT_SETTINGS,
    Bounds,
    IpoptSettings,
    SegmentSolution,
    SolveFailed,
    solve,
    solver,
)
from asvtraj.tolerances import HULL_AREA_ALLOWANCE
from asvtraj.trajectory import SegmentTrajectory, Trajectory
from asvtraj.transcription import (
    TURN_SMOOTHING,
    Nlp,
    Shape,
    Weights,
    Window,
    route_guess,
    scales,
    segment_trajectories,
    straight_guess,
    transcribe,
    unwrap_near,
)

Array = NDArray[np.float64]
CRUISE_SHARE = 0.3  # initial guess: sail at this share of the surge limit
SHORT_LEG = 1.0  # hull lengths: a shorter leg is solved with the one before it
OTHER = {"min_control": "min_acceleration", "min_acceleration": "min_control"}


@dataclass(frozen=True)
class BackEnd:
    """The back-end's answer: the trajectory, the objective value, and how the solves went."""

    mode: str
    objective: str
    model: str
    time_weight: float
    intervals: int
    trajectory: Trajectory
    cost: float
    solves: tuple[SegmentSolution, ...]
    build_s: float
    solve_s: float
    fallback: str | None = None  # why a sequential request was answered jointly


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
    shape = Shape(Hydro.of(problem.vessel), problem.model, problem.objective,
                  tuple(problem.intervals_of(s) for s in window),
                  (problem.vessel.length, problem.vessel.width), accel,
                  any(s.lane is not None for s in problem.segments), problem.formulation,
                  None if all(near) else near, problem.environment is not None)
    xs, fs, ts = scales(problem.vessel, problem.area)
    cached = transcribe.cache_info().misses
    nlp = transcribe(shape, tuple(xs), tuple(fs), ts)
    fresh = transcribe.cache_info().misses > cached or settings.key() not in nlp.solvers
    solver(nlp, settings)
    return nlp, (time.perf_counter() - started if fresh else 0.0)


def _bounds(problem: RouteProblem, window: Window) -> Bounds:
    if problem.formulation == "paper":
        weights = Weights(problem.weight)
    else:
        weights = Weights(problem.weight, problem.thrust_weight if problem.objective ==
                          "min_acceleration" else 0.0, problem.turn_s, problem.thrust_rate_s,
                          problem.weight * problem.time_scale)
    return Bounds(window, problem.limits, problem.area, problem.vessel, weights)


def _straight_guesses(nlp: Nlp, problem: RouteProblem, window: Window,
                      first: int) -> list[Array]:
    ends = problem.points[first + 1:first + 1 + nlp.shape.segments]
    return [straight_guess(nlp, window, ends, problem.limits, problem.vessel, share)
            for share in (CRUISE_SHARE, 0.5 * CRUISE_SHARE)]


def _route_guesses(nlp: Nlp, problem: RouteProblem, window: Window) -> list[Array]:
    """Guesses that follow the whole route (a joint window), at the cruise speed and half."""
    path, ends = problem.path, _arc_lengths(problem)
    speed = problem.cruise_speed if problem.formulation == "asvtraj" \
        else CRUISE_SHARE * problem.limits.surge[1]
    return [route_guess(nlp, window, path, ends, problem.limits, problem.vessel, v, True)
            for v in (speed, 0.5 * speed)]


def _arc_lengths(problem: RouteProblem) -> Array:
    """Arc length along the problem's path at which each segment ends (its end point lies on
    the path, in order)."""
    path = problem.path
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    out, leg = [], 0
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


def _check_reachable(problem: RouteProblem) -> None:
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


def _start_state(problem: RouteProblem) -> Array:
    """At rest over ground: in a current the water flows past at -R(psi)^T V_c."""
    s = problem.start
    u, v = (0.0, 0.0) if problem.environment is None else \
        earth_to_body(s.heading, -problem.environment[0], -problem.environment[1])
    return np.array([s.x, s.y, s.heading, u, v, 0.0])


def _at_the_goal(problem: RouteProblem) -> tuple[float | None, tuple[float, float, float],
                                                   tuple[float, float]]:
    """How the boat arrives (see :func:`asvtraj.dynamics.station_keeping`): in calm water at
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


def _window(problem: RouteProblem, first: int, take: int, start: tuple[Array, Array, float],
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
                  velocity, thrust, problem.environment)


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


def _steps(problem: RouteProblem) -> list[int]:
    """How many segments each sequential solve takes: one, or two when the next leg is
    shorter than :data:`SHORT_LEG` hull lengths (a corner step of the route) or is an arrival
    leg that holds the heading (the leg before must arrive turned)."""
    legs = np.linalg.norm(np.diff(problem.points, axis=0), axis=1)
    short = SHORT_LEG * problem.vessel.length
    last = problem.segments[-1].heading
    arrival = problem.count - 1 if last is not None and not last.at_start else -1
    steps, i = [], 0
    while i < problem.count:
        take = 2 if i + 1 < problem.count and (legs[i + 1] < short or i + 1 == arrival) \
            else 1
        steps.append(take)
        i += take
    return steps


@dataclass(frozen=True)
class Step:
    """One solve of sequential mode: route segments ``first`` .. ``first + take - 1`` from
    ``start`` (state, thrust, time), and what came of it."""

    first: int
    take: int
    start: tuple[Array, Array, float]
    segments: tuple[SegmentTrajectory, ...]
    info: SegmentSolution
    end: tuple[Array, Array, float]
    merged: bool


def solve_step(problem: RouteProblem, nlp: Nlp, first: int, start: tuple[Array, Array, float],
               merged: bool = False, settings: IpoptSettings = DEFAULT_SETTINGS) -> Step:
    """Solve the NLP's segments from route segment ``first`` on, from ``start`` (state,
    thrust, time); the last segment of the route ends at the full goal state, any other only
    at its end point."""
    state, thrust, t0 = start
    take = nlp.shape.segments
    last = first + take == problem.count
    points = problem.points
    a, b = points[first + take - 1], points[first + take]
    heading_in = unwrap_near(math.atan2(b[1] - a[1], b[0] - a[0]), float(state[2]))
    goal = unwrap_near(goal_pose(problem).heading, heading_in) if last else None
    window = _window(problem, first, take, start, goal)
    # After the first segment the start state is inherited: if Ipopt proves the segment
    # infeasible from it, no other guess will help (the caller backtracks).
    give_up = ("Infeasible_Problem_Detected",) if first > 0 else ()
    z, info = solve(nlp, _bounds(problem, window), _straight_guesses(nlp, problem, window,
                                                                     first),
                    first + 1, settings, give_up)
    X, F, T = nlp.unpack(z)  # noqa: N806
    return Step(first, take, start,
                tuple(segment_trajectories(nlp, z, t0, problem.environment)), info,
                (X[-1].copy(), F[-1].copy(), t0 + float(T.sum())), merged)


def solve_sequential(problem: RouteProblem,
                     settings: IpoptSettings = DEFAULT_SETTINGS) -> BackEnd:
    """The paper's Algorithm 2: segment after segment, each from the previous end state.

    Greedy as it is, a segment left free at its end may arrive where the next one cannot go
    on; that happens above all before a very short leg. So a leg shorter than SHORT_LEG hull
    lengths is solved together with the one before it (both waypoints held), and when a
    segment cannot be sailed from where the one before it ended, the two are solved again
    together, once, from where the earlier one began (the earlier waypoint still held). These
    are the changes to the paper's algorithm; on its own waypoints neither happens.
    """
    _check_reachable(problem)
    plan = _steps(problem)
    done: list[Step] = []
    start = (_start_state(problem), np.zeros(2), 0.0)
    first, k, merged, build_s = 0, 0, False, 0.0
    while k < len(plan):
        nlp, built = nlp_for(problem, first, plan[k], settings)
        build_s += built  # counted even when the solve then fails
        try:
            step = solve_step(problem, nlp, first, start, merged, settings)
        except SolveFailed:
            if not done or merged or done[-1].merged:
                raise
            before = done.pop()  # backtrack: solve it again with this one
            plan[k - 1:k + 1] = [before.take + plan[k]]
            k, first, start, merged = k - 1, before.first, before.start, True
            continue
        done.append(step)
        first, start, merged = first + step.take, step.end, False
        k += 1
    solves = tuple(replace(s.info, index=s.first + 1 + j) for s in done for j in range(s.take))
    return BackEnd("sequential", problem.objective, problem.model, problem.weight,
                   problem.intervals, Trajectory(tuple(seg for s in done for seg in s.segments)),
                   sum(s.info.cost for s in done), solves, build_s,
                   sum(s.info.solve_s for s in done))


def _arrival_heading(problem: RouteProblem) -> float:
    """The goal's heading, unwrapped to the equivalent nearest the direction the route
    arrives in (followed from the start's heading), so no plan adds a full turn."""
    heading = float(problem.start.heading)
    path = problem.path
    for a, b in zip(path[:-1], path[1:], strict=True):
        if np.linalg.norm(b - a) > 1e-9:
            heading = unwrap_near(math.atan2(b[1] - a[1], b[0] - a[0]), heading)
    return unwrap_near(goal_pose(problem).heading, heading)


def solve_joint(problem: RouteProblem, warm: Trajectory | None = None,
                settings: IpoptSettings = DEFAULT_SETTINGS, refined: bool = True) -> BackEnd:
    """All segments in one NLP, each junction the front-end chose free within the overlap of
    its two corridors, the given waypoints held. Started from ``warm`` (a trajectory of the
    same segments) when given, else from guesses that follow the route; with ``refined``,
    then refined where its intervals came out long (:func:`refine`)."""
    _check_reachable(problem)
    nlp, build_s = nlp_for(problem, 0, problem.count, settings)
    goal = _arrival_heading(problem)
    z_warm = None
    if warm is not None:
        warm = _resampled(warm, [problem.intervals_of(s) for s in range(problem.count)])
        segs = warm.segments
        X = np.vstack([segs[0].x] + [s.x[1:] for s in segs[1:]])  # noqa: N806
        F = np.vstack([segs[0].F] + [s.F[1:] for s in segs[1:]])  # noqa: N806
        goal = float(X[-1, 2])
        z_warm = nlp.pack(X, F, np.array(warm.segment_times))
    window = _window(problem, 0, problem.count, (_start_state(problem), np.zeros(2), 0.0),
                     goal, free_junctions=True)
    guesses = [z_warm] if z_warm is not None else _route_guesses(nlp, problem, window)
    guesses += _straight_guesses(nlp, problem, window, 0)
    z, info = solve(nlp, _bounds(problem, window), guesses, 0, settings)
    back = BackEnd("joint", problem.objective, problem.model, problem.weight,
                   problem.intervals,
                   Trajectory(tuple(segment_trajectories(nlp, z, 0.0, problem.environment))),
                   info.cost, (info,), build_s, info.solve_s)
    return refine(problem, back, settings) if refined else back


REFINE_DRIFT = 0.02  # m: a segment whose forward simulation strays further is refined,
REFINE_TO = 0.005  # m: for about this (the trapezoid rule's error goes with h^2)
REFINE_ROUNDS = 2


def refine(problem: RouteProblem, back: BackEnd,
           settings: IpoptSettings = DEFAULT_SETTINGS) -> BackEnd:
    """Mesh refinement (Betts 2010, Sec. 4.7). The front-end gives each segment its intervals
    before anyone knows how long the boat will spend in it, and with free junctions it may
    spend much longer than its share of route suggests, on intervals too long for the
    dynamics. So each segment is integrated again (:func:`asvtraj.integrate.forward_drift`,
    what the verification does); one that strays more than :data:`REFINE_DRIFT` from the plan
    gets sqrt(drift / :data:`REFINE_TO`) times its intervals, and the route is solved again
    from the answer resampled on the new grid; at most :data:`REFINE_ROUNDS` times. The
    paper's sequential mode is never refined."""
    hydro = Hydro.of(problem.vessel)
    for _ in range(REFINE_ROUNDS):
        segs = back.trajectory.segments
        drift = [forward_drift(seg, hydro, problem.model, problem.environment)[0]
                 for seg in segs]
        if max(drift) <= REFINE_DRIFT:
            break
        plans = list(problem.segments)
        for s, d in enumerate(drift):
            if d > REFINE_DRIFT:
                n = len(segs[s].t) - 1
                plans[s] = replace(plans[s], intervals=math.ceil(
                    n * math.sqrt(min(d, 1e3) / REFINE_TO)))
        problem = replace(problem, segments=tuple(plans))
        try:
            finer = solve_joint(problem, back.trajectory, settings, refined=False)
        except SolveFailed:
            break  # keep the coarser answer; the verification judges it
        back = replace(finer, fallback=back.fallback, solves=back.solves + finer.solves,
                       build_s=back.build_s + finer.build_s,
                       solve_s=back.solve_s + finer.solve_s)
    return back


def _resampled(trajectory: Trajectory, intervals: Sequence[int]) -> Trajectory:
    """``trajectory`` sampled on a grid of ``intervals[s]`` equal intervals per segment (an
    initial guess: the derivatives are left out)."""
    out = []
    for seg, n in zip(trajectory.segments, intervals, strict=True):
        if len(seg.t) == n + 1:
            out.append(seg)
            continue
        t = np.linspace(seg.t[0], seg.t[-1], n + 1)
        x, F, tau = seg.sample(t)  # noqa: N806
        out.append(SegmentTrajectory(t=t, x=x, F=F, xdot=np.zeros_like(x), tau=tau))
    return Trajectory(tuple(out))


def solve_route(problem: RouteProblem, mode: str,
                settings: IpoptSettings = DEFAULT_SETTINGS) -> BackEnd:
    """``joint`` (the default) or ``sequential`` (the paper's Algorithm 2), each falling back
    on the other (see the module docstring); the answer says so in ``fallback``. When every
    attempt fails, the first failure is raised, with the others added to its reason."""
    if mode == "sequential":
        try:
            return solve_sequential(problem, settings)
        except SolveFailed as exc:
            try:
                joint = solve_joint(problem, settings=settings)
            except SolveFailed as joint_exc:
                raise SolveFailed(exc.status, exc.segment, f"{exc.reason}; solving all "
                                  f"segments jointly failed too: {joint_exc.reason}") from None
            note = f"sequential failed at segment {exc.segment} ({exc.reason}); solved jointly"
            return replace(joint, fallback=note)
    try:
        return solve_joint(problem, settings=settings)
    except SolveFailed as exc:
        try:
            sequential = solve_sequential(problem, settings)
        except SolveFailed as seq_exc:
            raise SolveFailed(exc.status, exc.segment, f"{exc.reason}; solving the segments "
                              f"one after another failed too, at segment {seq_exc.segment}: "
                              f"{seq_exc.reason}") from None
        note = f"the joint solve failed from its guesses ({exc.reason})"
        try:
            joint = solve_joint(problem, warm=sequential.trajectory, settings=settings)
        except SolveFailed:
            return replace(sequential, fallback=note + "; the sequential answer is kept")
        return replace(joint, fallback=note + "; solved again from the sequential answer",
                       build_s=joint.build_s + sequential.build_s,
                       solve_s=joint.solve_s + sequential.solve_s)


def rescue(problem: RouteProblem, peer: BackEnd,
           settings: IpoptSettings = DEFAULT_SETTINGS) -> BackEnd:
    """``problem`` solved jointly from ``peer``, a trajectory of the same route planned for
    the other objective."""
    joint = solve_joint(problem, warm=peer.trajectory, settings=settings)
    return replace(joint, fallback=f"sequential and joint solves failed; solved jointly from "
                   f"the {peer.objective} trajectory")


@dataclass(frozen=True)
class Outcome:
    """One objective's back-end result: its answer or its failure, and the wall time it
    cost (its own attempts, and a peer solved for its rescue)."""

    objective: str
    back: BackEnd | None
    failure: SolveFailed | None
    elapsed_s: float


def attempt(problem: RouteProblem, mode: str,
            settings: IpoptSettings = DEFAULT_SETTINGS) -> Outcome:
    """:func:`solve_route`, its failure caught (for a worker process)."""
    started = time.perf_counter()
    try:
        back, failure = solve_route(problem, mode, settings), None
    except SolveFailed as exc:
        back, failure = None, exc
    return Outcome(problem.objective, back, failure, time.perf_counter() - started)


def solve_objectives(problems: dict[str, RouteProblem], wanted: Sequence[str], mode: str,
                     settings: IpoptSettings = DEFAULT_SETTINGS,
                     executor: Executor | None = None) -> list[Outcome]:
    """Solve ``problems[objective]`` for each objective in ``wanted`` (on ``executor``'s
    workers at once, when given); one whose solves end ``infeasible`` is tried once more,
    jointly, from the other objective's trajectory (solved for the purpose when it was not
    wanted). ``problems`` holds both objectives' problems of the same route."""
    if executor is not None and len(wanted) > 1:
        futures = [executor.submit(attempt, problems[o], mode, settings) for o in wanted]
        outcomes = {o: f.result() for o, f in zip(wanted, futures, strict=True)}
    else:
        outcomes = {o: attempt(problems[o], mode, settings) for o in wanted}
    for objective in wanted:
        outcome = outcomes[objective]
        if outcome.failure is None or outcome.failure.status is not Status.INFEASIBLE:
            continue
        started = time.perf_counter()
        other = OTHER[objective]
        peer = outcomes[other].back if other in outcomes else None
        if other not in outcomes:
            try:
                peer = solve_route(problems[other], mode, settings)
            except SolveFailed:
                peer = None
        if peer is None:
            continue
        try:
            back = rescue(problems[objective], peer, settings)
        except SolveFailed:
            continue
        outcomes[objective] = Outcome(objective, back, None, outcome.elapsed_s
                                      + time.perf_counter() - started)
    return [outcomes[objective] for objective in wanted]


def objective_value(trajectory: Trajectory, problem: RouteProblem) -> float:
    """The objective of a trajectory for ``problem``, recomputed from its knots (trapezoid
    rule; see :mod:`asvtraj.problem` for the forms)."""
    total = 0.0
    for seg in trajectory.segments:
        effort = (seg.tau ** 2).sum(axis=1)
        running = effort if problem.objective == "min_control" \
            else (seg.nu_dot ** 2).sum(axis=1)
        if problem.formulation == "asvtraj":
            if problem.objective == "min_acceleration":
                running = running + problem.thrust_weight * effort
            r = seg.x[:, 5]
            turning = np.sqrt(r * r + TURN_SMOOTHING ** 2) - TURN_SMOOTHING
            running = running + problem.weight * problem.turn_s * turning
        if problem.formulation == "paper":
            time_term = seg.duration ** 3 / 3.0
        else:
            h = np.diff(seg.t)
            rate = float(((np.diff(seg.F, axis=0) ** 2).sum(axis=1) / h).sum())
            time_term = seg.duration + problem.thrust_rate_s * rate
        total += float(np.trapezoid(running, seg.t)) + problem.weight * time_term
    return total
