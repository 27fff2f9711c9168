"""The one place that knows the order of the stages.

scenario -> world -> RRT* -> waypoints -> corridors -> collocation -> verification. Each stage
is timed; nothing here reads or writes files or prints. ``compare`` and the tests call
:func:`plan`, the very code path of ``asvtraj plan``.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from asvtraj.berth import Berth, find_berth
from asvtraj.collocation import BackEnd, RouteSpec, SolveFailed, solve_joint, solve_sequential
from asvtraj.corridors import corridors_for
from asvtraj.errors import PlanningFailed, Status
from asvtraj.geometry import Box, Strip
from asvtraj.rrtstar import RrtResult, default_step, plan_path
from asvtraj.scenario import Scenario
from asvtraj.simulate import Experiment, run_experiment
from asvtraj.verify import HeldLeg, Verification, verify
from asvtraj.waypoints import Route, extract_route, min_leg_time
from asvtraj.world import BoxSpace, World, build_world, check_endpoints, edge_radius, safety_radius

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
    departure: Berth | None = None  # the straight first leg out of a berth (asvtraj.berth)
    arrival: Berth | None = None  # the straight last leg into one

    @property
    def waypoints(self) -> np.ndarray:
        return self.route[1:-1]


def _leg_time(scenario: Scenario) -> Callable[[float], float]:
    """Shortest time to sail a leg of a given length from rest (waypoints.min_leg_time)."""
    v = scenario.vessel
    return lambda distance: min_leg_time(distance, scenario.limits.surge[1],
                                         2.0 * v.thrust_max, v.mass, v.damping[0])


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
    return FrontEnd(route=route, corridors=corridors, rrt=rrt, route_info=info,
                    safety_radius=radius, corridor_limits=limits,
                    elapsed_s=time.perf_counter() - started,
                    departure=berths.get("start"), arrival=berths.get("goal"))


@dataclass(frozen=True)
class PlanResult:
    """One objective's run. ``status`` is "ok" or the failure word (then ``reason`` says why
    and later stages may be None)."""

    scenario: Scenario
    objective: str
    mode: str  # the mode that produced the answer (joint after a sequential fallback)
    model: str
    seed: int
    status: Status
    reason: str | None
    failed_segment: int | None
    front: FrontEnd | None
    back: BackEnd | None
    verification: Verification | None
    timings: dict[str, float]
    experiment: Experiment | None = None

    @property
    def ok(self) -> bool:
        return self.status.ok


def route_spec(scenario: Scenario, front: FrontEnd, objective: str) -> RouteSpec:
    """The back-end's problem for a scenario and its front-end answer."""
    o = scenario.optimizer
    weight = o.lambda_control if objective == "min_control" else o.lambda_acceleration
    return RouteSpec(points=front.route, corridors=front.corridors, area=scenario.area,
                     start_heading=scenario.start.heading, goal_heading=scenario.goal.heading,
                     limits=scenario.limits, vessel=scenario.vessel, model=o.model,
                     objective=objective, time_weight=weight, intervals=o.intervals,
                     departure_heading_tol=front.departure and front.departure.heading_tol,
                     arrival_heading_tol=front.arrival and front.arrival.heading_tol,
                     lanes=_lanes(front))


def _held_legs(front: FrontEnd) -> tuple[HeldLeg, ...]:
    """The berth legs' heading and strip bounds, for the verification to check again."""
    legs = []
    if front.departure is not None:
        legs.append(HeldLeg(0, True, front.departure.heading_tol, front.departure.lane))
    if front.arrival is not None:
        legs.append(HeldLeg(len(front.route) - 2, False, front.arrival.heading_tol,
                            front.arrival.lane))
    return tuple(legs)


def _lanes(front: FrontEnd) -> tuple[Strip | None, ...]:
    """Per segment, the turned strip of a berth leg (first or last segment), if any."""
    lanes: list[Strip | None] = [None] * (len(front.route) - 1)
    if front.departure is not None:
        lanes[0] = front.departure.lane
    if front.arrival is not None:
        lanes[-1] = front.arrival.lane
    return tuple(lanes) if any(lane is not None for lane in lanes) else ()


def back_end(spec: RouteSpec, mode: str) -> BackEnd:
    """Sequential (the paper's Algorithm 2) or joint (warm-started from sequential).

    Sequential is greedy: a segment may end in a state from which the next one cannot be
    sailed (arriving fast and sideways at a short leg). Then the whole route is solved
    jointly from straight-line guesses, and the answer says so in ``fallback``. If that
    fails too, the sequential failure is raised, with the joint one added to its reason.
    """
    try:
        sequential = solve_sequential(spec)
    except SolveFailed as exc:
        try:
            joint = solve_joint(spec)
        except SolveFailed as joint_exc:
            raise SolveFailed(exc.status, exc.segment, f"{exc.reason}; solving all segments "
                              f"jointly failed too: {joint_exc.reason}") from None
        note = f"sequential failed at segment {exc.segment} ({exc.reason}); solved jointly"
        return replace(joint, fallback=note)
    if mode == "sequential":
        return sequential
    joint = solve_joint(spec, warm=sequential)
    return replace(joint, build_s=joint.build_s + sequential.build_s,
                   solve_s=joint.solve_s + sequential.solve_s)


OTHER = {"min_control": "min_acceleration", "min_acceleration": "min_control"}


def _what_to_change(scenario: Scenario) -> str:
    """The levers a user has when Ipopt finds no trajectory, with their current values."""
    lim = scenario.limits
    return (f". No trajectory meets every bound: the boat may not turn and sail a segment "
            f"within limits.segment_time_max = {lim.segment_time_max:g} s, or the speed "
            f"(surge {lim.surge[0]:g}..{lim.surge[1]:g} m/s) and yaw-rate "
            f"({math.degrees(lim.yaw_rate[1]):g} deg/s) limits, thrust limits or corridors "
            "are too tight. Raise a limit, or give waypoints and corridors")


def _from_peer(spec: RouteSpec, peer: BackEnd) -> BackEnd:
    """``spec`` solved jointly from ``peer``, a trajectory of the same route planned for the
    other objective (the rescue in :func:`plan`)."""
    joint = solve_joint(spec, warm=peer)
    return replace(joint, fallback=f"sequential and joint solves failed; solved jointly from "
                   f"the {peer.objective} trajectory")


def plan(scenario: Scenario, objectives: tuple[str, ...] | None = None, seed: int | None = None,
         mode: str | None = None, world: World | None = None,
         simulate: bool = False) -> list[PlanResult]:
    """Plan ``scenario`` for each objective (default: the scenario's own).

    The front-end runs once and serves every objective. Bad input raises ScenarioError; a run
    that finds no feasible trajectory comes back with its status word instead of "ok". With
    ``simulate``, every verified plan is also sailed on the scenario's simulated boat
    (:mod:`asvtraj.simulate`). An objective whose back-end fails (``infeasible``) is tried
    once more, jointly, from the other objective's trajectory (solved for the purpose when
    it was not asked for).
    """
    started = time.perf_counter()
    objectives = objectives or (scenario.objective,)
    mode = mode or scenario.optimizer.mode
    seed = scenario.planner.seed if seed is None else seed
    world = world or build_world(scenario)
    check_endpoints(scenario, world)

    def failed(objective: str, exc: PlanningFailed, front: FrontEnd | None,
               timings: dict[str, float]) -> PlanResult:
        return PlanResult(scenario, objective, mode, scenario.optimizer.model, seed, exc.status,
                          exc.reason, exc.segment, front, None, None, timings)

    try:
        front = front_end(scenario, world, seed)
    except PlanningFailed as exc:
        t = {"frontend_s": time.perf_counter() - started, "backend_s": 0.0, "verify_s": 0.0,
             "total_s": time.perf_counter() - started}
        return [failed(objective, exc, None, t) for objective in objectives]

    def solve(objective: str, peer: BackEnd | None = None) -> PlanResult:
        t0 = time.perf_counter()
        timings = {"frontend_s": front.elapsed_s}
        try:
            spec = route_spec(scenario, front, objective)
            try:
                back = back_end(spec, mode) if peer is None else _from_peer(spec, peer)
            except SolveFailed as exc:
                reason = exc.reason + (_what_to_change(scenario)
                                       if exc.status is Status.INFEASIBLE
                                       else "")
                raise PlanningFailed(exc.status, reason, exc.segment) from None
            timings["backend_s"] = time.perf_counter() - t0
            timings["build_s"], timings["solve_s"] = back.build_s, back.solve_s
            t1 = time.perf_counter()
            check = verify(back.trajectory, world, scenario.vessel, scenario.limits,
                           front.corridors, scenario.goal, scenario.optimizer.model,
                           held=_held_legs(front))
            timings["verify_s"] = time.perf_counter() - t1
            status, reason = (Status.OK, None) if check.passed else \
                (Status.VERIFICATION_FAILED, "; ".join(check.problems))
            experiment = None
            if simulate and check.passed:
                t2 = time.perf_counter()
                experiment = run_experiment(back.trajectory, scenario, world)
                timings["simulate_s"] = time.perf_counter() - t2
            timings["total_s"] = front.elapsed_s + time.perf_counter() - t0
            return PlanResult(scenario, objective, back.mode, scenario.optimizer.model, seed,
                              status, reason, None, front, back, check, timings, experiment)
        except PlanningFailed as exc:
            timings.setdefault("backend_s", time.perf_counter() - t0)
            timings.setdefault("verify_s", 0.0)
            timings["total_s"] = front.elapsed_s + time.perf_counter() - t0
            return failed(objective, exc, front, timings)

    results = [solve(objective) for objective in objectives]
    # The rescue: the objectives share every constraint, so a trajectory planned for one is a
    # feasible start for the other's joint NLP, from which Ipopt rarely fails.
    for i, result in enumerate(results):
        if result.status is not Status.INFEASIBLE:
            continue
        t0 = time.perf_counter()
        other = OTHER[result.objective]
        asked = next((r for r in results if r.objective == other), None)
        peer = asked.back if asked is not None and asked.ok else None
        if asked is None:
            with contextlib.suppress(SolveFailed):
                peer = back_end(route_spec(scenario, front, other), mode)
        if peer is None:
            continue
        spent = result.timings["backend_s"] + time.perf_counter() - t0  # failures and peer
        rescued = solve(result.objective, peer)
        if rescued.ok:
            t = rescued.timings
            results[i] = replace(rescued, timings={**t, "backend_s": t["backend_s"] + spent,
                                                   "total_s": t["total_s"] + spent})
    return results
