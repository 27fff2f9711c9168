"""The experiment and the Monte-Carlo trials with re-planning (``simulate --replan``): each
sailed plan sailed again closed loop, re-planned as the vessels are observed
(:mod:`asvtraj.replanning.closed_loop`), the vessels sailing as the trial has them: their
deviations (:mod:`asvtraj.simulate.deviations`) and, now and then, a manoeuvre nobody
predicted (:func:`manoeuvres`): turning towards own ship, stopping, or appearing late.
"""

from __future__ import annotations

import math
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from itertools import repeat

import numpy as np
from numpy.typing import NDArray

from asvtraj.errors import Status
from asvtraj.pipeline import PlanResult
from asvtraj.replanning.closed_loop import (
    ReplanSettings,
    Target,
    replan_status,
    sail_replanning,
)
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import positions
from asvtraj.simulate.deviations import deviated
from asvtraj.simulate.sailing import Run, unsafe
from asvtraj.simulate.trials import Trial, TrialRun, Trials, draw_trials
from asvtraj.traffic.clearance import hull_to_domain, hull_to_hull
from asvtraj.world.collision import World

Array = NDArray[np.float64]
MANOEUVRE_CHANCE = 0.3  # a trial's vessel makes a manoeuvre nobody predicted, one of:
MANOEUVRES = ("towards", "stops", "late")
TOWARDS_DEG = 30.0  # turning towards own ship by this (a stand-on vessel that does not)
TRACK_STEP_S = 1.0


@dataclass(frozen=True)
class Manoeuvre:
    """One vessel's surprise in one trial: ``kind`` (towards | stops | late | turns: a course
    change of ``turn_deg``, anticlockwise) from ``at`` s."""

    kind: str
    at: float
    turn_deg: float = 0.0


def manoeuvres(trial: int, count: int, duration: float, seed: int) -> tuple[Manoeuvre | None,
                                                                              ...]:
    """Each of ``count`` vessels' surprise in ``trial`` (None: none), from its own stream."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, trial, 35]))
    out: list[Manoeuvre | None] = []
    for _ in range(count):
        if rng.uniform() < MANOEUVRE_CHANCE:
            out.append(Manoeuvre(str(rng.choice(MANOEUVRES)),
                                 float(rng.uniform(0.1, 0.6) * duration)))
        else:
            out.append(None)
    return tuple(out)


def manoeuvred(vessel: TrafficVessel, m: Manoeuvre | None, own: Array, own_t: Array,
               duration: float) -> Target:
    """``vessel`` as it sails with its surprise: from ``m.at`` turned :data:`TOWARDS_DEG`
    towards own ship (where own ship's plan, ``own`` at ``own_t``, is then), or by
    ``m.turn_deg``, or stopped there, or only seen from then on."""
    if m is None:
        return Target(vessel)
    if m.kind == "late":
        return Target(vessel, m.at)
    t = np.arange(0.0, duration + 20.0, TRACK_STEP_S)
    path = positions(vessel, t)
    k = int(np.searchsorted(t, m.at))
    if k < len(t) - 1:
        pivot = path[k].copy()
        if m.kind == "stops":
            path[k:] = pivot
        elif m.kind == "turns":
            path[k:] = _turned(path[k:], pivot, math.radians(m.turn_deg))
        else:
            ahead = path[k + 1] - path[k]
            me = np.array([np.interp(m.at, own_t, own[:, 0]), np.interp(m.at, own_t, own[:, 1])])
            towards = math.atan2(*(me - pivot)[::-1]) - math.atan2(*ahead[::-1])
            angle = math.copysign(min(abs(math.remainder(towards, 2 * math.pi)),
                                      math.radians(TOWARDS_DEG)), math.remainder(towards,
                                                                                 2 * math.pi))
            path[k:] = _turned(path[k:], pivot, angle)
    track = tuple((float(a), float(x), float(y)) for a, (x, y) in zip(t, path, strict=True))
    return Target(replace(vessel, track=track))


def _turned(path: Array, pivot: Array, angle: float) -> Array:
    """``path`` ((N, 2)) turned by ``angle`` (rad, anticlockwise) about ``pivot``."""
    c, s = math.cos(angle), math.sin(angle)
    d = path - pivot
    out: Array = pivot + np.column_stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]])
    return out


def experiment_replanning(run: PlanResult, world: World, settings: ReplanSettings,
                          seed: int) -> PlanResult:
    """``run``'s experiment sailed closed loop with re-planning, the vessels as predicted
    (observed with the noise and latency of ``settings``); the open-loop replay as before.
    A re-plan that found no safe plan makes the run ``traffic_conflict``."""
    if run.experiment is None or run.trajectory is None:
        return run
    e = run.experiment
    targets = [Target(v) for v in run.scenario.traffic]
    loop = sail_replanning(run, world, e.boat, targets, settings,
                           np.random.default_rng(seed))
    experiment = replace(e, closed=loop.run, replans=loop.replans, plans=loop.plans,
                         plans_from_s=loop.followed_s)
    status, reason = run.status, run.reason
    if status.ok:
        problem = unsafe(loop.run)
        if problem is not None:
            status, reason = Status.UNSAFE_IN_SIMULATION, f"sailed closed loop re-planning, " \
                f"{problem}"
        else:
            status, reason = replan_status(loop)
            status = run.status if status.ok else status
    return replace(run, experiment=experiment, status=status, reason=reason)


def sail_trial_replanning(run: PlanResult, world: World, trial: Trial,
                          settings: ReplanSettings, seed: int) -> TrialRun:
    """One trial with re-planning (a worker's task): the boat as the trial perturbs it, the
    vessels with their deviations and surprises."""
    assert run.trajectory is not None and run.experiment is not None
    plan = run.trajectory
    scenario = run.scenario
    duration = plan.duration
    own_t = np.linspace(plan.t_start, plan.t_end, 200)
    own = plan.sample(own_t)[0][:, :2]
    surprises = manoeuvres(trial.index, len(scenario.traffic), duration, seed)
    targets = []
    for v, d, m in zip(scenario.traffic, trial.vessels or (None,) * len(scenario.traffic),
                       surprises, strict=True):
        truth = v if d is None else deviated(v, d, 3.0 * duration + 120.0)
        targets.append(manoeuvred(truth, m, own, own_t, 3.0 * duration + 120.0))
    boat = trial.boat(run.experiment.boat)
    loop = sail_replanning(run, world, boat, targets, settings,
                           np.random.default_rng([seed, trial.index]),
                           start_error=trial.start_error)
    metrics = loop.run.metrics
    times = [r.solve_s for r in loop.replans]
    row: dict[str, object] = {
        **trial.row(), "max_cross_track": metrics.max_cross_track,
        "max_along_track_error": metrics.max_along_track_error,
        "final_error": metrics.final_position_error,
        "min_hull_clearance": metrics.min_hull_clearance,
        "min_area_margin": metrics.min_area_margin, "collided": metrics.collided}
    if scenario.traffic:
        truths = tuple(t.vessel for t in targets)
        near = _least(loop.run, run, truths)
        row |= {"min_traffic_clearance": near[0], "nearest_vessel": near[1],
                "within_safety_distance": near[2],
                "vessel_deviations": "; ".join(
                    f"{v.name}: {s.kind} at {s.at:.0f} s" for v, s in
                    zip(scenario.traffic, surprises, strict=True) if s is not None)}
    row |= {"replans": len(loop.replans),
            "replan_p95_s": float(np.percentile(times, 95)) if times else None,
            "replans_failed": len(loop.conflicts)}
    step = max(1, len(loop.run.t) // 600)
    reason = unsafe(loop.run) or (f"no safe re-plan at t = {loop.conflicts[0][0]:.1f} s"
                                  if loop.conflicts else None)
    return TrialRun(row, loop.run.state[::step, :3].copy(), reason, loop.run.t[::step].copy(),
                    loop.run.cross_track[::step].copy())


def _least(sailed: Run, run: PlanResult, truths: tuple[TrafficVessel, ...]
           ) -> tuple[float, str | None, bool]:
    """The least hull-to-hull distance to the vessels as they really sailed, which, and
    whether the boat came inside that vessel's domain."""
    v = run.scenario.vessel
    front = run.front
    domains = () if front is None or front.traffic is None else front.traffic.domains
    least, name, inside = math.inf, None, False
    for i, other in enumerate(truths):
        d = hull_to_hull(sailed.state[:, :3], sailed.t, v.length, v.width, other)
        if d.min() < least:
            least, name = float(d.min()), other.name
        if i < len(domains):
            inside |= bool(hull_to_domain(sailed.state[:, :3], sailed.t, v.length, v.width,
                                          other, domains[i]).min() < -1e-3)
    return least, name, inside


def trials_replanning(run: PlanResult, world: World, count: int, seed: int,
                      settings: ReplanSettings, executor: Executor | None = None) -> Trials:
    """``count`` Monte-Carlo trials of ``run`` with re-planning (see the module docstring)."""
    assert run.trajectory is not None
    draws = draw_trials(count, seed, run.trajectory.duration, len(run.scenario.traffic))
    if executor is None:
        runs = [sail_trial_replanning(run, world, t, settings, seed) for t in draws]
    else:
        runs = list(executor.map(sail_trial_replanning, repeat(run), repeat(world), draws,
                                 repeat(settings), repeat(seed)))
    return Trials(seed, tuple(runs))

