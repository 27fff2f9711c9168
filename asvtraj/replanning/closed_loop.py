"""The closed loop that re-plans: the simulated boat sails the plan; every ``every_s`` seconds,
and at once when an observed vessel departs from its prediction by more than
``deviation_m`` (or one appears that the plan did not know), the planner re-plans from the
boat's state for the vessels as observed (:func:`asvtraj.replanning.replan.replan`), and the
tracker follows the new plan from when it is ready.

**What the boat observes** (:func:`observe`): each vessel it can see (once it has appeared)
where it was ``latency_s`` ago, off by AIS-like noise (``noise_m`` per axis in a report, the
track held over :data:`FILTER_REPORTS` reports by a tracking filter: a share
1 / sqrt(FILTER_REPORTS) of it), and its velocity from two such reports a second apart; it
is predicted on at that constant velocity.

**Real time**: a re-plan made at t from the state at t is followed from t + its wall time (the
boat sails the old plan meanwhile); none is started while one is pending, so a re-plan that
takes longer than its period never blocks the boat.

**No safe plan** (the re-plan ends in a failure): where the plan being followed still keeps
every vessel as observed outside its domain (:func:`still_clear`), the boat keeps it (the
re-plan's status is the failure's, its basis ``kept``); otherwise it does what a seaman
would under Rules 8 and 17(b): it slows to a stop while turning to starboard
(:func:`stop_plan`), reported as ``traffic_conflict`` with the time; it keeps re-planning,
and sails on once a plan is found.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.trajectory import SegmentTrajectory, Trajectory
from asvtraj.errors import Status
from asvtraj.pipeline import PlanResult
from asvtraj.replanning.replan import committed_sides, replan
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import positions
from asvtraj.simulate.boat import SimBoat
from asvtraj.simulate.replans import ReplanRecord
from asvtraj.simulate.sailing import Run, sail
from asvtraj.simulate.tracker import Tracker
from asvtraj.traffic.clearance import hull_to_hull
from asvtraj.traffic.domains import ShipDomain
from asvtraj.world.collision import World

Array = NDArray[np.float64]
STOP_S = 10.0  # s the boat takes to come to rest when no safe plan exists
STOP_TURN_DEG = 30.0  # and the turn to starboard it makes meanwhile (Rule 17(b), 8)
END_S = 5.0  # s: no re-plan this near the plan's end (the boat arrives as planned)
FILTER_REPORTS = 5  # reports a vessel's observed position is held over (a tracking filter)


@dataclass(frozen=True)
class ReplanSettings:
    """How the closed loop re-plans (``simulate --replan``): every ``every_s`` s, and when
    an observed vessel strays more than ``deviation_m`` from its prediction; what it
    observes: positions ``latency_s`` old, off by ``noise_m`` per axis; ``realtime``: a new
    plan is followed from when it is ready (its wall time after it was begun)."""

    every_s: float = 1.0
    deviation_m: float = 2.0
    latency_s: float = 1.0
    noise_m: float = 0.5
    realtime: bool = True
    check_s: float = 0.25  # s between looks at the vessels (for a deviation, or a new one)


@dataclass(frozen=True)
class Target:
    """One other vessel as it really sails: its true track, and from when it can be seen."""

    vessel: TrafficVessel
    appears_s: float = -math.inf


def observe(targets: Sequence[Target], t: float, settings: ReplanSettings,
            rng: np.random.Generator) -> tuple[TrafficVessel, ...]:
    """The vessels own ship can see at ``t``, each as it observes it (see the module
    docstring): a track of two points, its reported position and one second on at the
    velocity the two reports give, read at constant velocity before and after."""
    out = []
    at = t - settings.latency_s
    for target in targets:
        if t < target.appears_s:
            continue
        v = target.vessel
        now, before = positions(v, [at, at - 1.0])
        spread = settings.noise_m / math.sqrt(FILTER_REPORTS)
        noise = rng.normal(0.0, spread, 2) if spread > 0 else np.zeros(2)
        seen = now + noise
        velocity = now - before  # m/s, from two reports a second apart
        out.append(replace(v, track=((at, float(seen[0]), float(seen[1])),
                                     (at + 1.0, float(seen[0] + velocity[0]),
                                      float(seen[1] + velocity[1]))), source="observed"))
    return tuple(out)


def stop_plan(state: Array, t: float) -> Trajectory:
    """Slowing to rest in :data:`STOP_S` while turning :data:`STOP_TURN_DEG` to starboard,
    from ``state`` (x, y, psi, u, v, r) at ``t``, then holding there: what the boat does
    when no safe plan exists (the tracker follows it like any plan)."""
    n = 20
    s = np.linspace(0.0, STOP_S, n + 1)
    u0 = max(float(state[3]), 0.0)
    turn = -math.radians(STOP_TURN_DEG)
    psi = float(state[2]) + turn * s / STOP_S
    speed = u0 * (1.0 - s / STOP_S)
    # along the turning heading, the distance the falling speed covers
    step = np.concatenate([[0.0], 0.5 * (speed[1:] + speed[:-1]) * np.diff(s)])
    heading_mid = np.concatenate([[psi[0]], 0.5 * (psi[1:] + psi[:-1])])
    dx = np.cumsum(step * np.cos(heading_mid))
    dy = np.cumsum(step * np.sin(heading_mid))
    x = np.column_stack([state[0] + dx, state[1] + dy, psi, speed, np.zeros(n + 1),
                         np.full(n + 1, turn / STOP_S)])
    x[-1, 5] = 0.0
    xdot = np.column_stack([speed * np.cos(psi), speed * np.sin(psi), x[:, 5],
                            np.full(n + 1, -u0 / STOP_S), np.zeros(n + 1), np.zeros(n + 1)])
    hold = np.vstack([x[-1], x[-1]])
    hold[:, 3:] = 0.0
    zeros = np.zeros((n + 1, 2))
    return Trajectory((
        SegmentTrajectory(t + s, x, zeros, xdot, zeros),
        SegmentTrajectory(np.array([t + STOP_S, t + STOP_S + 60.0]), hold, np.zeros((2, 2)),
                          np.zeros((2, 6)), np.zeros((2, 2)))))


@dataclass(frozen=True)
class ClosedLoop:
    """A closed-loop run that re-planned: the run, each re-plan, and the plans followed in
    turn (each from when it was followed)."""

    run: Run
    replans: tuple[ReplanRecord, ...]
    plans: tuple[Trajectory, ...]
    conflicts: tuple[tuple[float, str], ...]  # (t, why): where no safe plan existed
    followed_s: tuple[float, ...] = ()  # when the boat began to follow each of ``plans``


def sail_replanning(run: PlanResult, world: World, boat: SimBoat,
                    targets: Sequence[Target], settings: ReplanSettings,
                    rng: np.random.Generator,
                    start_error: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> ClosedLoop:
    """Sail ``run``'s plan on ``boat`` closed loop, re-planning as the module docstring
    says among ``targets`` (the vessels as they really sail)."""
    assert run.trajectory is not None
    current = run
    sides = committed_sides(run, run.trajectory.t_start)
    records: list[ReplanRecord] = []
    followed: list[tuple[float, Trajectory]] = [(run.trajectory.t_start, run.trajectory)]
    conflicts: list[tuple[float, str]] = []
    pending: list[tuple[float, Trajectory]] = []  # (when, plan): the plan to switch to
    clock = {"next": run.trajectory.t_start + settings.every_s,
             "look": run.trajectory.t_start}

    def hook(t: float, state: Array, tracker: Tracker) -> None:
        nonlocal current, sides
        if pending and t + 1e-9 >= pending[0][0]:
            _, plan = pending.pop()
            tracker.follow(plan, t)
            followed.append((t, plan))
        now = current.trajectory
        if pending or t + 1e-9 < clock["look"] or now is None or \
                t > now.t_end - max(END_S, 2.0 * settings.every_s):
            return
        clock["look"] = t + settings.check_s
        seen = observe(targets, t, settings, rng)
        trigger = _trigger(current, seen, t, settings)
        if trigger is None and t + 1e-9 < clock["next"]:
            return
        trigger = trigger or "period"
        clock["next"] = t + settings.every_s
        result, info = replan(current, t, state, traffic=seen, world=world, sides=sides,
                              trigger=trigger)
        ready = t + (info.solve_s if settings.realtime else 0.0)
        note = info.note
        if result.ok and result.trajectory is not None:
            current, sides = result, dict(info.sides)
            pending.append((ready, result.trajectory))
            basis, status = info.basis, "ok"
        elif still_clear(followed[-1][1], t, seen, run):
            # a solver's failure, not the water's: the plan followed is still clear
            basis, status = "kept", str(result.status)
            note = f"the plan followed is still clear of every vessel: {result.reason}"
        else:
            conflicts.append((t, result.reason or str(result.status)))
            pending.append((ready, stop_plan(state, ready)))
            basis, status = "stop", str(Status.TRAFFIC_CONFLICT)
        records.append(ReplanRecord(t, trigger, info.solve_s, status, info.sides, basis,
                                    tuple(f"{v}:{a}->{b}" for v, a, b, _ in info.switched),
                                    note))

    duration = run.trajectory.duration
    horizon = 3.0 * duration + 120.0
    sailed = sail(run.trajectory, run.scenario, world, boat, True, start_error=start_error,
                  domains=_domains(run), hook=hook, horizon_s=horizon,
                  reference=lambda: followed_reference(followed))
    return ClosedLoop(sailed, tuple(records), tuple(p for _, p in followed), tuple(conflicts),
                      tuple(t for t, _ in followed))


def still_clear(plan: Trajectory, t: float, seen: Sequence[TrafficVessel],
                run: PlanResult) -> bool:
    """Whether ``plan`` from ``t`` on keeps own hull, hull to hull, at least each vessel's
    domain's least distance from every vessel ``seen`` (as observed and predicted): the
    plan's own domain where the run knew the vessel, the scenario's distance otherwise."""
    times, x, _, _ = plan.dense(4)
    ahead = times >= t
    if not ahead.any():
        return True
    own = run.scenario.vessel
    known = dict(zip((v.name for v in run.scenario.traffic), _domains(run), strict=False))
    for v in seen:
        least = known[v.name].least if v.name in known else \
            run.scenario.colregs.distance(own.length)
        gap = hull_to_hull(x[ahead, :3], times[ahead], own.length, own.width, v)
        if float(gap.min()) < least:
            return False
    return True


def _domains(run: PlanResult) -> tuple[ShipDomain, ...]:
    front = run.front
    return () if front is None or front.traffic is None else front.traffic.domains


def _trigger(current: PlanResult, seen: tuple[TrafficVessel, ...], t: float,
             settings: ReplanSettings) -> str | None:
    """Why re-plan now, before the period is up: a vessel appeared that the plan being
    followed does not know, or one strays more than ``deviation_m`` from its prediction."""
    predicted = {v.name: v for v in current.scenario.traffic}
    for v in seen:
        old = predicted.get(v.name)
        if old is None:
            return "appeared"
        gap = float(np.hypot(*(positions(v, [t])[0] - positions(old, [t])[0])))
        if gap > settings.deviation_m:
            return "deviation"
    return None


def followed_reference(followed: Sequence[tuple[float, Trajectory]]) -> Trajectory:
    """The plans as the boat followed them: each from when it was followed to when the next
    was, resampled on its own knots in that stretch (the last to its end)."""
    pieces = []
    for i, (start, plan) in enumerate(followed):
        end = followed[i + 1][0] if i + 1 < len(followed) else plan.t_end
        end = min(end, plan.t_end)
        if end <= start + 1e-6:
            continue
        for seg in plan.segments:
            a, b = max(seg.t[0], start), min(seg.t[-1], end)
            if b <= a + 1e-9:
                continue
            inner = seg.t[(seg.t > a + 1e-9) & (seg.t < b - 1e-9)]
            times = np.concatenate([[a], inner, [b]])
            x, f, tau = seg.sample(times)
            xdot = np.zeros_like(x)
            pieces.append(SegmentTrajectory(times, x, f, xdot, tau))
    return Trajectory(tuple(pieces))


def replan_status(loop: ClosedLoop) -> tuple[Status, str | None]:
    """``traffic_conflict`` and when, where a re-plan found no safe plan; else ok."""
    if not loop.conflicts:
        return Status.OK, None
    t, why = loop.conflicts[0]
    return Status.TRAFFIC_CONFLICT, (
        f"at t = {t:.1f} s no re-plan kept every vessel's domain ({why}); the boat slowed "
        f"and turned to starboard (Rules 8, 17(b)); {len(loop.conflicts)} re-plan(s) failed")
