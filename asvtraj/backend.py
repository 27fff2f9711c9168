"""The back-end's strategy: which NLPs are solved, in which order, from which guesses, and
what happens when one fails (the paper's Algorithm 2 and what we add to it).

* **sequential** (:func:`solve_sequential`) is the paper's Algorithm 2: segment after
  segment, each from the previous one's end state, greedy. A leg shorter than
  :data:`SHORT_LEG` hull lengths, or an arrival berth leg, is solved together with the one
  before it; and when a segment cannot be sailed from where the one before ended, the two are
  solved again together, once, from where the earlier one began (backtracking).
* **joint** (:func:`solve_joint`) solves all segments in one NLP, warm-started from the
  sequential answer, so its cost can only be lower.
* **fallbacks** (:func:`solve_route`): when sequential mode fails, the route is solved
  jointly from straight-line guesses; :func:`solve_objectives` then rescues an objective whose
  solves all failed by solving it jointly from the other objective's trajectory (the two share
  every constraint, so that is a feasible start).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from asvtraj.dynamics import Hydro
from asvtraj.errors import Status
from asvtraj.problem import RouteProblem
from asvtraj.scenario import Limits
from asvtraj.solve import (
    DEFAULT_SETTINGS,
    Bounds,
    IpoptSettings,
    SegmentSolution,
    SolveFailed,
    solve,
    solver,
)
from asvtraj.trajectory import SegmentTrajectory, Trajectory
from asvtraj.transcription import (
    Nlp,
    Shape,
    Window,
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


def nlp_for(problem: RouteProblem, segments: int,
            settings: IpoptSettings = DEFAULT_SETTINGS) -> tuple[Nlp, float]:
    """The (possibly cached) NLP for ``segments`` segments of ``problem``, and the time spent
    building it (and its Ipopt instance) in this call: 0 when both came from the caches."""
    started = time.perf_counter()
    lim = problem.limits
    accel = any(a is not None for a in (lim.surge_accel, lim.sway_accel, lim.yaw_accel))
    shape = Shape(Hydro.of(problem.vessel), problem.model, problem.objective, problem.intervals,
                  segments, (problem.vessel.length, problem.vessel.width), accel,
                  any(s.lane is not None for s in problem.segments))
    xs, fs, ts = scales(problem.vessel, problem.area)
    cached = transcribe.cache_info().misses
    nlp = transcribe(shape, tuple(xs), tuple(fs), ts)
    fresh = transcribe.cache_info().misses > cached or settings.key() not in nlp.solvers
    solver(nlp, settings)
    return nlp, (time.perf_counter() - started if fresh else 0.0)


def _bounds(problem: RouteProblem, window: Window) -> Bounds:
    return Bounds(window, problem.limits, problem.area, problem.vessel, problem.weight)


def _guesses(nlp: Nlp, problem: RouteProblem, window: Window,
             warm: Array | None = None) -> list[Array]:
    guesses = [] if warm is None else [warm]
    guesses += [straight_guess(nlp, window, problem.limits, problem.vessel, CRUISE_SHARE),
                straight_guess(nlp, window, problem.limits, problem.vessel,
                               0.5 * CRUISE_SHARE)]
    return guesses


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
    s = problem.start
    return np.array([s.x, s.y, s.heading, 0.0, 0.0, 0.0])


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
            goal: float | None) -> Window:
    segments = problem.segments[first:first + take]
    return Window(start[0], start[1], problem.points[first + 1:first + 1 + take], goal,
                  tuple(s.corridor for s in segments),
                  _heading_bounds(problem, range(first, first + take), goal),
                  tuple(s.lane for s in segments) if any(s.lane for s in problem.segments)
                  else ())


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
    goal = unwrap_near(problem.goal.heading, heading_in) if last else None
    window = _window(problem, first, take, start, goal)
    # After the first segment the start state is inherited: if Ipopt proves the segment
    # infeasible from it, no other guess will help (the caller backtracks).
    give_up = ("Infeasible_Problem_Detected",) if first > 0 else ()
    z, info = solve(nlp, _bounds(problem, window), _guesses(nlp, problem, window), first + 1,
                    settings, give_up)
    X, F, T = nlp.unpack(z)  # noqa: N806
    N = problem.intervals  # noqa: N806
    return Step(first, take, start, tuple(segment_trajectories(nlp, z, t0)), info,
                (X[take * N].copy(), F[take * N].copy(), t0 + float(T.sum())), merged)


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
    N = problem.intervals  # noqa: N806
    plan = _steps(problem)
    done: list[Step] = []
    start = (_start_state(problem), np.zeros(2), 0.0)
    first, k, merged, build_s = 0, 0, False, 0.0
    while k < len(plan):
        nlp, built = nlp_for(problem, plan[k], settings)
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
    return BackEnd("sequential", problem.objective, problem.model, problem.weight, N,
                   Trajectory(tuple(seg for s in done for seg in s.segments)),
                   sum(s.info.cost for s in done), solves, build_s,
                   sum(s.info.solve_s for s in done))


def solve_joint(problem: RouteProblem, warm: BackEnd | None = None,
                settings: IpoptSettings = DEFAULT_SETTINGS) -> BackEnd:
    """All segments in one NLP, the waypoints as interior constraints. Warm-started from
    ``warm`` (a sequential answer) when given, which it can then only improve on."""
    _check_reachable(problem)
    nlp, build_s = nlp_for(problem, problem.count, settings)
    N = problem.intervals  # noqa: N806
    heading_in = float(problem.start.heading)
    points = problem.points
    for a, b in zip(points[:-1], points[1:], strict=True):
        heading_in = unwrap_near(math.atan2(b[1] - a[1], b[0] - a[0]), heading_in)
    goal = unwrap_near(problem.goal.heading, heading_in)
    z_warm = None
    if warm is not None:
        segs = warm.trajectory.segments
        X = np.vstack([segs[0].x] + [s.x[1:] for s in segs[1:]])  # noqa: N806
        F = np.vstack([segs[0].F] + [s.F[1:] for s in segs[1:]])  # noqa: N806
        goal = float(X[-1, 2])
        z_warm = nlp.pack(X, F, np.array(warm.trajectory.segment_times))
    window = _window(problem, 0, problem.count, (_start_state(problem), np.zeros(2), 0.0),
                     goal)
    z, info = solve(nlp, _bounds(problem, window), _guesses(nlp, problem, window, z_warm), 0,
                    settings)
    return BackEnd("joint", problem.objective, problem.model, problem.weight, N,
                   Trajectory(tuple(segment_trajectories(nlp, z, 0.0))), info.cost, (info,),
                   build_s, info.solve_s)


def solve_route(problem: RouteProblem, mode: str,
                settings: IpoptSettings = DEFAULT_SETTINGS) -> BackEnd:
    """Sequential (the paper's Algorithm 2) or joint (warm-started from sequential).

    Sequential is greedy: a segment may end in a state from which the next one cannot be
    sailed (arriving fast and sideways at a short leg). Then the whole route is solved
    jointly from straight-line guesses, and the answer says so in ``fallback``. If that
    fails too, the sequential failure is raised, with the joint one added to its reason.
    """
    try:
        sequential = solve_sequential(problem, settings)
    except SolveFailed as exc:
        try:
            joint = solve_joint(problem, settings=settings)
        except SolveFailed as joint_exc:
            raise SolveFailed(exc.status, exc.segment, f"{exc.reason}; solving all segments "
                              f"jointly failed too: {joint_exc.reason}") from None
        note = f"sequential failed at segment {exc.segment} ({exc.reason}); solved jointly"
        return replace(joint, fallback=note)
    if mode == "sequential":
        return sequential
    joint = solve_joint(problem, warm=sequential, settings=settings)
    return replace(joint, build_s=joint.build_s + sequential.build_s,
                   solve_s=joint.solve_s + sequential.solve_s)


def rescue(problem: RouteProblem, peer: BackEnd,
           settings: IpoptSettings = DEFAULT_SETTINGS) -> BackEnd:
    """``problem`` solved jointly from ``peer``, a trajectory of the same route planned for
    the other objective."""
    joint = solve_joint(problem, warm=peer, settings=settings)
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


def solve_objectives(problems: dict[str, RouteProblem], wanted: Sequence[str], mode: str,
                     settings: IpoptSettings = DEFAULT_SETTINGS) -> list[Outcome]:
    """Solve ``problems[objective]`` for each objective in ``wanted``; one whose solves end
    ``infeasible`` is tried once more, jointly, from the other objective's trajectory (solved
    for the purpose when it was not wanted). ``problems`` holds both objectives' problems of
    the same route."""
    outcomes: dict[str, Outcome] = {}
    for objective in wanted:
        started = time.perf_counter()
        try:
            back, failure = solve_route(problems[objective], mode, settings), None
        except SolveFailed as exc:
            back, failure = None, exc
        outcomes[objective] = Outcome(objective, back, failure, time.perf_counter() - started)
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


def objective_value(trajectory: Trajectory, objective: str, weight: float) -> float:
    """The objective of a trajectory, recomputed from its knots (trapezoid rule)."""
    total = 0.0
    for seg in trajectory.segments:
        running = (seg.tau ** 2).sum(axis=1) if objective == "min_control" \
            else (seg.nu_dot ** 2).sum(axis=1)
        total += float(np.trapezoid(running, seg.t)) + weight * seg.duration ** 3 / 3.0
    return total
