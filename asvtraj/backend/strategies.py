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
  at the cruise speed (:func:`asvtraj.backend.guesses.route_guess`).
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

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.costs import Knots, numeric_weights, total_cost
from asvtraj.backend.dynamics import Hydro
from asvtraj.backend.guesses import unwrap_near
from asvtraj.backend.integrate import simulator
from asvtraj.backend.layout import Nlp
from asvtraj.backend.problem import RouteProblem
from asvtraj.backend.refinement import resolve_segments
from asvtraj.backend.solve import (
    DEFAULT_SETTINGS,
    IpoptSettings,
    SegmentSolution,
    SolveFailed,
    solve,
)
from asvtraj.backend.trajectory import SegmentTrajectory, Trajectory
from asvtraj.backend.transcription import segment_trajectories
from asvtraj.backend.windows import (
    arrival_heading,
    check_reachable,
    goal_pose,
    nlp_bounds,
    nlp_for,
    route_guesses,
    start_of,
    straight_guesses,
    window_for,
)
from asvtraj.errors import Status

Array = NDArray[np.float64]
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
    window = window_for(problem, first, take, start, goal)
    # After the first segment the start state is inherited: if Ipopt proves the segment
    # infeasible from it, no other guess will help (the caller backtracks).
    give_up = ("Infeasible_Problem_Detected",) if first > 0 else ()
    z, info = solve(nlp, nlp_bounds(problem, window), straight_guesses(nlp, problem, window,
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
    check_reachable(problem)
    plan = _steps(problem)
    done: list[Step] = []
    start = start_of(problem)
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


def solve_joint(problem: RouteProblem, warm: Trajectory | None = None,
                settings: IpoptSettings = DEFAULT_SETTINGS, refined: bool = True,
                warm_only: bool = False) -> BackEnd:
    """All segments in one NLP, each junction the front-end chose free within the overlap of
    its two corridors, the given waypoints held. Started from ``warm`` (a trajectory of the
    same segments) when given, else from guesses that follow the route; with ``refined``,
    then refined where its intervals came out long (:func:`refine`)."""
    check_reachable(problem)
    if problem.traffic and problem.schedule is not None:
        settings = settings.warm()  # the front-end's timing is a nearly feasible guess
    nlp, build_s = nlp_for(problem, 0, problem.count, settings)
    goal = arrival_heading(problem)
    z_warm = None
    if warm is not None:
        warm = warm.resampled([problem.intervals_of(s) for s in range(problem.count)])
        segs = warm.segments
        X = np.vstack([segs[0].x] + [s.x[1:] for s in segs[1:]])  # noqa: N806
        F = np.vstack([segs[0].F] + [s.F[1:] for s in segs[1:]])  # noqa: N806
        goal = float(X[-1, 2])
        z_warm = nlp.pack(X, F, np.array(warm.segment_times))
    window = window_for(problem, 0, problem.count, start_of(problem),
                     goal, free_junctions=True)
    guesses = [z_warm] if z_warm is not None else route_guesses(nlp, problem, window)
    if not (warm_only and z_warm is not None):  # (a re-plan tries its warm start alone)
        guesses += straight_guesses(nlp, problem, window, 0)
    z, info = solve(nlp, nlp_bounds(problem, window), guesses, 0, settings)
    back = BackEnd("joint", problem.objective, problem.model, problem.weight,
                   problem.intervals,
                   Trajectory(tuple(segment_trajectories(nlp, z, problem.start_time,
                                                         problem.environment))),
                   info.cost, (info,), build_s, info.solve_s)
    return refine(problem, back, settings) if refined else back


REFINE_DRIFT = 0.02  # m: a segment whose forward simulation strays further is refined,
REFINE_TO = 0.005  # m: for about this (the trapezoid rule's error goes with h^2)
REFINE_ROUNDS = 2
# Knots from which a route's straying segments are solved again each on its own, between the
# answer's states at its ends and in its time, not the whole route again: there a second
# build and solve of the whole NLP costs seconds, a segment's own NLP a fraction of one.
# Below it the whole route is solved again, its junctions free once more
# (results/bench/settings.md).
LOCAL_REFINE_KNOTS = 1000


def refine(problem: RouteProblem, back: BackEnd,
           settings: IpoptSettings = DEFAULT_SETTINGS) -> BackEnd:
    """Mesh refinement (Betts 2010, Sec. 4.7). The front-end gives each segment its intervals
    before anyone knows how long the boat will spend in it, and with free junctions it may
    spend much longer than its share of route suggests, on intervals too long for the
    dynamics. So each segment is integrated again (:func:`asvtraj.backend.integrate.simulator`,
    what the verification does); one that strays more than :data:`REFINE_DRIFT` from the plan
    gets sqrt(drift / :data:`REFINE_TO`) times its intervals, and the route is solved again
    from the answer resampled on the new grid; at most :data:`REFINE_ROUNDS` times. From
    :data:`LOCAL_REFINE_KNOTS` knots only the straying segments are solved again
    (:func:`asvtraj.backend.refinement.resolve_segments`; the whole route where one of
    them fails). The paper's sequential mode is never refined."""
    simulate = simulator(Hydro.of(problem.vessel), problem.model, problem.environment)
    local = sum(len(seg.t) - 1 for seg in back.trajectory.segments) >= LOCAL_REFINE_KNOTS
    for _ in range(REFINE_ROUNDS):
        segs = back.trajectory.segments
        drift = [simulate(seg)[0] for seg in segs]
        if max(drift) <= REFINE_DRIFT:
            break
        plans = list(problem.segments)
        straying = [s for s, d in enumerate(drift) if d > REFINE_DRIFT]
        for s in straying:
            n = len(segs[s].t) - 1
            plans[s] = replace(plans[s], intervals=math.ceil(
                n * math.sqrt(min(drift[s], 1e3) / REFINE_TO)))
        problem = replace(problem, segments=tuple(plans))
        finer = _locally_refined(problem, back, straying, settings) if local else None
        try:
            if finer is None:
                finer = solve_joint(problem, back.trajectory, settings, refined=False)
        except SolveFailed:
            break  # keep the coarser answer; the verification judges it
        back = replace(finer, fallback=back.fallback, solves=back.solves + finer.solves,
                       build_s=back.build_s + finer.build_s,
                       solve_s=back.solve_s + finer.solve_s)
    return back


def _locally_refined(problem: RouteProblem, back: BackEnd, straying: Sequence[int],
                     settings: IpoptSettings) -> BackEnd | None:
    """``back`` with its ``straying`` segments solved again each on its own (new solves and
    times only); None where one does not solve (pinned at both ends, a segment that strayed
    far may have no room)."""
    try:
        r = resolve_segments(problem, back.trajectory, straying, settings)
    except SolveFailed:
        return None
    return replace(back, trajectory=r.trajectory, cost=back.cost + r.cost_change,
                   solves=r.solves, build_s=r.build_s, solve_s=sum(s.solve_s for s in r.solves))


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
    """The objective of a trajectory for ``problem``, from its knots: the terms of
    :mod:`asvtraj.backend.costs` evaluated on numbers (the NLP's own definition, unscaled)."""
    weights = numeric_weights(problem.formulation, problem.weights)
    weights.pop("inverse_scale", None)
    segments = [Knots.of(ca.DM(seg.x.T), ca.DM(seg.F.T), ca.DM(seg.tau.T),
                         ca.DM(seg.nu_dot.T), ca.DM(seg.duration))
                for seg in trajectory.segments]
    return float(total_cost(segments, weights, problem.formulation, problem.objective))
