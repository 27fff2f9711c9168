"""The one place that knows the order of the stages.

scenario -> world -> front-end (berths, RRT*, route, corridors) -> back-end (collocation) ->
verification (-> simulation). Each stage is timed; nothing here reads or writes files or
prints. ``compare`` and the tests call :func:`plan`, the very code path of ``asvtraj plan``.
"""

from __future__ import annotations

import contextlib
import math
import time
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from typing import cast

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.colregs import RELAX_S
from asvtraj.backend.layout import ConstraintFamily
from asvtraj.backend.problem import RouteProblem
from asvtraj.backend.strategies import BackEnd, solve_objectives
from asvtraj.backend.trajectory import Trajectory
from asvtraj.backend.windows import goal_pose
from asvtraj.check.fairways import FairwayPassage, check_fairways
from asvtraj.check.quality import Quality, quality
from asvtraj.check.traffic import TrafficCheck, check_traffic
from asvtraj.check.verify import Verification, verify
from asvtraj.errors import PlanningFailed, Status
from asvtraj.frontend.stages import FrontEnd, front_end
from asvtraj.scenario.records import OBJECTIVES, Scenario
from asvtraj.simulate.experiment import Experiment, run_experiment, unsafe
from asvtraj.simulate.trials import run_trials
from asvtraj.traffic.domains import ShipDomain
from asvtraj.traffic.rulebook import RULES
from asvtraj.traffic.rules import Rulebook
from asvtraj.workers import cores
from asvtraj.workers import pool as worker_pool
from asvtraj.world.collision import World, build_world
from asvtraj.world.margins import Kept
from asvtraj.world.space import check_endpoints

Array = NDArray[np.float64]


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
    problem: RouteProblem | None = None  # what the back-end was asked
    quality: Quality | None = None
    # The least clearance beyond the hull the trajectory keeps, up to the wanted margin, and
    # where and why (asvtraj.world.margins.Margins.kept_along).
    margin_kept: Kept | None = None
    mode_requested: str | None = None  # the mode asked for (None: the same as ``mode``)
    traffic: TrafficCheck | None = None  # the plan against the other vessels (with traffic)
    blocked: tuple[str, float] | None = None  # traffic_conflict: who blocked the search, when (s)
    fairways: tuple[FairwayPassage, ...] = ()  # the plan in each fairway (Rule 9)

    @property
    def trajectory(self) -> Trajectory | None:
        """The planned trajectory (None when the back-end found none)."""
        return None if self.back is None else self.back.trajectory

    @property
    def route(self) -> Array | None:
        """(K, 2) the front-end's route, start to goal (None when it found none)."""
        return None if self.front is None else self.front.route

    @property
    def fallback(self) -> str | None:
        """Why the back-end answered otherwise than asked (None: as asked, or no answer)."""
        return None if self.back is None else self.back.fallback

    @property
    def cost(self) -> float | None:
        """The objective's value of the trajectory (None without one)."""
        return None if self.back is None else self.back.cost

    @property
    def ok(self) -> bool:
        return self.status.ok


def with_budget(scenario: Scenario, iterations: int | None = None,
                time_budget_s: float | None = None) -> Scenario:
    """``scenario`` with the RRT*'s iterations and time budget replaced where given
    (``--iterations``, ``--time-budget``)."""
    planner = scenario.planner
    if iterations is not None:
        planner = replace(planner, iterations=iterations)
    if time_budget_s is not None:
        planner = replace(planner, time_budget_s=time_budget_s)
    return replace(scenario, planner=planner)


def route_problem(scenario: Scenario, front: FrontEnd, objective: str,
                  constraints: tuple[ConstraintFamily, ...] = ()) -> RouteProblem:
    """The back-end's problem for a scenario and its front-end answer (with ``constraints``,
    constraint families of the caller's own, :mod:`asvtraj.backend.families`)."""
    o = scenario.optimizer
    weight = o.lambda_control if objective == "min_control" else o.lambda_acceleration
    env = scenario.environment
    known = (*env.current, *env.wind)
    problem = RouteProblem(start=scenario.start, goal=scenario.goal, segments=front.segments,
                        area=front.area or scenario.area, limits=scenario.limits,
                        vessel=scenario.vessel, model=o.model, objective=objective,
                        time_weight=weight, intervals=o.intervals, formulation=o.formulation,
                        cruise_speed=o.cruise(scenario.vessel), turn_cost_s=o.turn_cost_s,
                        thrust_reserve=o.reserve,
                        route=front.route, environment=known if any(known) else None,
                        traffic=scenario.traffic,
                        safety_distance=scenario.colregs.distance(scenario.vessel.length),
                        domains=() if front.traffic is None else front.traffic.domains,
                        schedule=None if front.traffic is None else front.traffic.schedule,
                        zones=() if front.traffic is None else front.traffic.zones,
                        actions=() if front.traffic is None or not scenario.colregs.rules
                        else front.traffic.actions,
                        extra_constraints=tuple(constraints),
                        start_velocity=scenario.start_velocity, start_time=scenario.start_time,
                        fairways=scenario.colregs.fairways)
    return problem if o.thrust_weight is None else replace(problem, thrust_weight=o.thrust_weight)


def _what_to_change(scenario: Scenario) -> str:
    """The levers a user has when Ipopt finds no trajectory, with their current values."""
    lim = scenario.limits
    return (f". No trajectory meets every bound: the boat may not turn and sail a segment "
            f"within limits.segment_time_max = {lim.segment_time_max:g} s, or the speed "
            f"(surge {lim.surge[0]:g}..{lim.surge[1]:g} m/s) and yaw-rate "
            f"({math.degrees(lim.yaw_rate[1]):g} deg/s) limits, thrust limits or corridors "
            "are too tight. Raise a limit, or give waypoints and corridors")


# Collocation knots per objective from which both objectives are solved on worker processes
# at once. Workers build their own NLPs (a process that plans again reuses its own), so
# below it, where a plan takes seconds, a script that plans many times loses by them; above,
# solving one objective alone takes longer than building both (results/bench/settings.md).
PARALLEL_KNOTS = 1000


def _workers(requested: int | None, problems: dict[str, RouteProblem],
             objectives: tuple[str, ...]) -> int:
    """How many processes plan the objectives: as asked, or (None) one per objective up to
    the machine's cores when the problem is large enough to pay for them."""
    if requested is not None:
        return max(1, min(requested, len(objectives)))
    problem = problems[objectives[0]]
    knots = sum(problem.intervals_of(s) for s in range(problem.count))
    return min(len(objectives), cores()) if knots >= PARALLEL_KNOTS else 1


@dataclass(frozen=True)
class _Checked:
    """What the verification, the simulation and the quality figures made of one answer."""

    verification: Verification
    experiment: Experiment | None
    quality: Quality
    verify_s: float
    simulate_s: float | None
    margin_kept: Kept | None
    traffic: TrafficCheck | None = None
    fairways: tuple[FairwayPassage, ...] = ()


def check(back: BackEnd, problem: RouteProblem, scenario: Scenario, world: World,
          front: FrontEnd, simulate: bool, rules: Rulebook = RULES) -> _Checked:
    """Verify ``back``'s trajectory, sail it (with ``simulate``, when verified), grade it."""
    t1 = time.perf_counter()
    check = verify(back.trajectory, world, scenario.vessel, scenario.limits, front.segments,
                   goal_pose(problem), scenario.optimizer.model, problem.environment)
    traffic = None
    if scenario.traffic and front.traffic is not None:
        plan_ = front.traffic
        assert plan_.nominal_route is not None  # planned with traffic
        traffic = check_traffic(back.trajectory, scenario.vessel, scenario.traffic,
                                plan_.encounters, plan_.domains, plan_.nominal_route,
                                problem.cruise_speed, rules=rules, planned=plan_.actions,
                                no_action=plan_.no_action,
                                judged_from=problem.start_time + RELAX_S if problem.replanning
                                else -math.inf)
    fairways = check_fairways(back.trajectory, scenario.colregs.fairways,
                              scenario.vessel.width, traffic, front.fairways) \
        if scenario.colregs.fairways else ()
    verify_s = time.perf_counter() - t1
    experiment, simulate_s = None, None
    if simulate and check.passed:
        t2 = time.perf_counter()
        experiment = run_experiment(back.trajectory, scenario, world,
                                    domains=_domains(front))
        simulate_s = time.perf_counter() - t2
    astern = [i for i, seg in enumerate(front.segments) if seg.astern]
    grade = quality(back.trajectory, front.route, scenario.start.heading,
                    scenario.goal.heading, scenario.vessel, astern, scenario.environment.current)
    kept = None
    if front.margins is not None and (front.margins.wanted or front.margins.dropped):
        _, dense, _, _ = back.trajectory.dense(4)
        kept = front.margins.kept_along(dense[:, :3], world, scenario.vessel.length,
                                        scenario.vessel.width)
    return _Checked(check, experiment, grade, verify_s, simulate_s, kept, traffic, fairways)


def _domains(front: FrontEnd | None) -> tuple[ShipDomain, ...]:
    """Each vessel's domain, as the front-end sized it (none without traffic)."""
    return () if front is None or front.traffic is None else front.traffic.domains


def _sailed_safely(experiment: Experiment) -> tuple[Status, str | None]:
    """``ok``, or ``unsafe_in_simulation`` and what happened, for a simulated plan: a
    closed-loop run that touches an obstacle or leaves the area is never a success."""
    problem = unsafe(experiment.closed)
    if problem is None:
        return Status.OK, None
    return Status.UNSAFE_IN_SIMULATION, (
        f"sailed closed loop on the {experiment.boat.name} model, {problem}. The plan keeps "
        "its clearances for the planner's model only: raise planner.margin, or state the "
        "current and wind under environment so the plan allows for them")


def _with_trials(results: list[PlanResult], world: World, count: int,
                 workers: int | None) -> list[PlanResult]:
    """``results`` with ``count`` Monte-Carlo trials (seeded by the run's seed) of every plan
    that was sailed; a trial that collides makes its objective ``unsafe_in_simulation``."""
    sailed = [r for r in results if r.experiment is not None]
    if not sailed:
        return results
    processes = max(1, min(count, cores() if workers is None else workers))
    out = []
    with worker_pool(processes) if processes > 1 else contextlib.nullcontext() as executor:
        for r in results:
            if r.experiment is None:
                out.append(r)
                continue
            started = time.perf_counter()
            assert r.back is not None  # an experiment ran on the back-end's plan
            trials = run_trials(r.back.trajectory, r.scenario, world, count, r.seed, executor,
                                _domains(r.front))
            timings = {**r.timings, "trials_s": time.perf_counter() - started}
            timings["total_s"] += timings["trials_s"]
            status, reason = r.status, r.reason
            if status.ok and trials.collided:
                status = Status.UNSAFE_IN_SIMULATION
                first = next(t for t in trials.runs if t.unsafe)
                reason = (f"{trials.collided} of {len(trials.runs)} Monte-Carlo trials "
                          f"collide (the first, trial {first.row['trial']}: {first.unsafe}); "
                          "raise planner.margin, or state the current and wind under "
                          "environment")
            out.append(replace(r, status=status, reason=reason, timings=timings,
                               experiment=replace(r.experiment, trials=trials)))
    return out


def plan(scenario: Scenario, objectives: tuple[str, ...] | None = None, seed: int | None = None,
         mode: str | None = None, world: World | None = None,
         simulate: bool = False, workers: int | None = 1, trials: int = 0,
         executor: Executor | None = None,
         constraints: tuple[ConstraintFamily, ...] = (),
         rules: Rulebook = RULES) -> list[PlanResult]:
    """Plan ``scenario`` for each objective (default: the scenario's own).

    The front-end runs once and serves every objective. Bad input raises ScenarioError; a run
    that finds no feasible trajectory comes back with its status word instead of "ok". With
    ``simulate``, every verified plan is also sailed on the scenario's simulated boat
    (:mod:`asvtraj.simulate.experiment`). The back-end's fallbacks, and the rescue of an objective
    from the other objective's trajectory, are
    :func:`asvtraj.backend.strategies.solve_objectives`'. The objectives are solved and checked on
    ``workers`` processes (None: as many as pay, see :func:`_workers`; a script that asks for more
    than one needs the usual ``if __name__ == "__main__":`` guard, as with any multiprocessing), or
    on ``executor``'s when one is given (a caller that made its pool early). With ``trials`` (and
    ``simulate``), every sailed plan is also sailed that many times more on a boat perturbed
    by what the planner did not know (:func:`asvtraj.simulate.trials.draw_trials`, seeded by
    ``seed``), on as many processes as the machine has (or ``workers``). ``constraints`` are
    constraint families of the caller's own, added to every NLP
    (:class:`asvtraj.backend.layout.ConstraintFamily`); ``rules`` the COLREGs kept among
    traffic (:data:`asvtraj.traffic.rulebook.RULES`, or a rulebook of the caller's own).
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
                          exc.reason, exc.segment, front, None, None, timings,
                          problem=problems.get(objective), mode_requested=mode,
                          blocked=getattr(exc, "blocked", None))

    problems: dict[str, RouteProblem] = {}
    try:
        front = front_end(scenario, world, seed, rules=rules)
    except PlanningFailed as exc:
        t = {"frontend_s": time.perf_counter() - started, "backend_s": 0.0, "verify_s": 0.0,
             "total_s": time.perf_counter() - started}
        return [failed(objective, exc, None, t) for objective in objectives]

    problems.update({o: route_problem(scenario, front, o, constraints) for o in OBJECTIVES})
    processes = 1 if executor is not None else _workers(workers, problems, objectives)
    with worker_pool(processes) if processes > 1 else contextlib.nullcontext(executor) \
            as executor:
        outcomes = solve_objectives(problems, objectives, mode, executor=executor)
        solved = [o for o in outcomes if o.back is not None]
        if executor is not None and len(solved) > 1:
            futures = [executor.submit(check, cast(BackEnd, o.back), problems[o.objective],
                                       scenario, world, front, simulate, rules) for o in solved]
            checked = {o.objective: f.result() for o, f in zip(solved, futures, strict=True)}
        else:
            checked = {o.objective: check(cast(BackEnd, o.back), problems[o.objective],
                                          scenario, world, front, simulate, rules)
                       for o in solved}  # (solved: o.back is set)
    results = []
    for outcome in outcomes:
        reason: str | None  # why not ok (None: ok)
        timings = {"frontend_s": front.elapsed_s, "backend_s": outcome.elapsed_s}
        if outcome.back is None:
            failure = outcome.failure
            assert failure is not None  # no answer: a failure
            reason = failure.reason + (_what_to_change(scenario)
                                       if failure.status is Status.INFEASIBLE else "")
            timings.update(verify_s=0.0, total_s=front.elapsed_s + outcome.elapsed_s)
            results.append(failed(outcome.objective, PlanningFailed(failure.status, reason,
                                                                    failure.segment),
                                  front, timings))
            continue
        results.append(answered(scenario, outcome.objective, mode, seed, front,
                                problems[outcome.objective], outcome.back,
                                checked[outcome.objective], timings, outcome.elapsed_s))
    return _with_trials(results, world, trials, workers) if trials > 0 else results


def answered(scenario: Scenario, objective: str, mode: str, seed: int, front: FrontEnd,
             problem: RouteProblem, back: BackEnd, c: _Checked, timings: dict[str, float],
             backend_s: float) -> PlanResult:
    """The result of one objective the back-end answered, as checked: ok, or the check's
    failure word (verification, traffic, the sailed run) and why."""
    timings = {**timings, "build_s": back.build_s, "solve_s": back.solve_s,
               "verify_s": c.verify_s}
    if c.simulate_s is not None:
        timings["simulate_s"] = c.simulate_s
    timings["total_s"] = front.elapsed_s + backend_s + c.verify_s + (c.simulate_s or 0.0)
    status, reason = (Status.OK, None) if c.verification.passed else \
        (Status.VERIFICATION_FAILED, "; ".join(c.verification.problems))
    if status.ok and c.traffic is not None and not c.traffic.passed:
        status, reason = Status.TRAFFIC_CONFLICT, "; ".join(c.traffic.problems) + (
            ": the plan could not keep the safety distance; lower "
            "colregs.safety_distance, or change the departure, the start or the goal")
    if status.ok and c.experiment is not None:
        status, reason = _sailed_safely(c.experiment)
    return PlanResult(scenario, objective, back.mode, scenario.optimizer.model, seed, status,
                      reason, None, front, back, c.verification, timings, c.experiment,
                      problem, c.quality, c.margin_kept, mode_requested=mode,
                      traffic=c.traffic, fairways=c.fairways)
