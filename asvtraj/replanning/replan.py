"""Re-planning on the water: a new plan from the state the boat is in, at a time of the old
plan's clock, for the other vessels as now observed.

**Warm** (the first try): the rest of the old plan, from the segment the boat is in, is solved
again (:func:`asvtraj.backend.strategies.solve_joint`) from the boat's state and time, with
the old plan's route, corridors, timing and zones, each zone now on its vessel's observed
track, started from the rest of the old trajectory; the boat's segment is cut where the boat
is (its corridor grown to hold the boat, where the water allows), and keeps its intervals so
that a re-plan within one segment asks the same NLP shape. **Whole** (where the warm re-plan
fails its solve or its checks): the front-end and the back-end from the boat's state, as a
plan from a moving start.

**Committed sides.** Each vessel the old plan passed is committed to the side it passed on
(:attr:`ReplanInfo.sides`). A new plan that passes one on the other side switches only where
the committed side no longer keeps the vessel's domain (the warm re-plan failed): the switch
is said, with why; a plan that would switch for no such reason is refused and the whole
re-plan tried. A vessel new to the plan is committed to the side the new plan passes it on.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.backend.colregs import schedule_from
from asvtraj.backend.solve import DEFAULT_SETTINGS, SolveFailed
from asvtraj.backend.strategies import solve_joint
from asvtraj.backend.trajectory import SegmentTrajectory, Trajectory
from asvtraj.errors import PlanningFailed, Status
from asvtraj.geometry.shapes import Box, arc_lengths
from asvtraj.pipeline import PlanResult, answered, check
from asvtraj.pipeline import plan as plan_all
from asvtraj.scenario.records import Pose, Scenario, TrafficVessel
from asvtraj.traffic.domains import nominal_domain
from asvtraj.traffic.encounters import classify
from asvtraj.traffic.rules import nearest_leg
from asvtraj.world.collision import World, build_world

Array = NDArray[np.float64]
MIN_INTERVALS = 4  # a cut segment keeps at least this many intervals
# A warm re-plan starts next to its answer: past these iterations it is cheaper to re-plan
# the whole route than to wait.
REPLAN_SETTINGS = replace(DEFAULT_SETTINGS, max_iter_single=150, max_iter_multi=150)


@dataclass(frozen=True)
class ReplanInfo:
    """How a re-plan went: at ``t`` (s, the plan's clock), why (``trigger``), how (``basis``:
    warm | whole), its wall time, the side each vessel is passed on, and the switches made
    (vessel, from, to, why)."""

    t: float
    trigger: str
    basis: str
    solve_s: float
    sides: tuple[tuple[str, str], ...]
    switched: tuple[tuple[str, str, str, str], ...] = ()
    note: str | None = None

    def as_dict(self) -> dict[str, object]:
        return {"t": self.t, "trigger": self.trigger, "basis": self.basis,
                "solve_s": self.solve_s, "sides": dict(self.sides),
                "switched": [{"vessel": v, "from": a, "to": b, "why": w}
                             for v, a, b, w in self.switched], "note": self.note}


def committed_sides(run: PlanResult, after: float = -math.inf) -> dict[str, str]:
    """The side (port | starboard) each vessel the plan passes is passed on, of those whose
    closest approach is still to come after ``after`` s (one passed commits nothing)."""
    if run.traffic is None:
        return {}
    return {p.vessel.name: p.verdict.passed for p in run.traffic.passages
            if p.clearance_time > after}


def replan(run: PlanResult, t: float, state: ArrayLike,
           traffic: tuple[TrafficVessel, ...] | None = None, world: World | None = None,
           sides: dict[str, str] | None = None, trigger: str = "asked"
           ) -> tuple[PlanResult, ReplanInfo]:
    """A new plan from ``state`` (x, y, psi, u, v, r: the boat's, velocity through the water)
    at ``t`` s of ``run``'s clock, among ``traffic`` (the vessels as now observed; None: as
    ``run`` predicted them), keeping the ``sides`` committed (None: those ``run`` passes
    each vessel on); see the module docstring. The result's status says whether a safe plan
    was found (``traffic_conflict`` where none keeps every vessel's domain)."""
    started = time.perf_counter()
    x = np.asarray(state, dtype=float).reshape(6)
    scenario = run.scenario
    vessels = scenario.traffic if traffic is None else tuple(traffic)
    here = replace(scenario, start=Pose(float(x[0]), float(x[1]), float(x[2])),
                   start_velocity=(float(x[3]), float(x[4]), float(x[5])), start_time=float(t),
                   traffic=vessels)
    world = world or build_world(here)
    ahead = committed_sides(run, t)
    kept = ahead if sides is None else {v: side for v, side in sides.items() if v in ahead}
    result, note = None, None
    if run.ok and run.problem is not None and run.front is not None:
        try:
            result = _warm(run, here, world, x, float(t))
        except (SolveFailed, PlanningFailed, ValueError) as exc:
            note = f"the rest of the plan could not be solved again: {exc}"
        if result is not None and not result.ok:
            note, result = f"the rest of the plan failed its checks: {result.reason}", None
        if result is not None and _switches(result, kept, float(t)):
            note, result = "the rest of the plan would change sides", None
    basis = "warm"
    if result is None:
        basis = "whole"
        (result,) = plan_all(here, (run.objective,), seed=run.seed, mode=run.mode,
                             world=world, workers=1)
    passed = committed_sides(result, t)
    switched = tuple((v, kept[v], side, note or "the committed side no longer keeps its "
                      "domain") for v, side in passed.items() if v in kept and kept[v] != side)
    info = ReplanInfo(float(t), trigger, basis, time.perf_counter() - started,
                      tuple(sorted({**kept, **passed}.items())), switched, note)
    return result, info


def _switches(result: PlanResult, kept: dict[str, str], t: float) -> bool:
    return any(kept.get(v) not in (None, side) for v, side in
               committed_sides(result, t).items())


def _warm(run: PlanResult, here: Scenario, world: World, x: Array, t: float) -> PlanResult:
    """The rest of ``run`` solved again from state ``x`` at ``t`` (see the module
    docstring); raises where it cannot be set up."""
    problem, front, old = run.problem, run.front, run.trajectory
    assert problem is not None and front is not None and old is not None
    if not old.t_start - 1e-9 <= t < old.t_end:
        raise ValueError(f"t = {t:.1f} s is outside the plan [{old.t_start:.1f}, "
                         f"{old.t_end:.1f}] s")
    ends = np.array([s.t[-1] for s in old.segments])
    j = int(np.searchsorted(ends, t, side="right"))
    j = min(j, len(old.segments) - 1)
    seg = old.segments[j]
    plan_j = problem.segments[j]
    corridor = _holding(plan_j.corridor, x[:2], world, front.safety_radius)
    share = (seg.t[-1] - t) / max(seg.t[-1] - seg.t[0], 1e-9)
    n_old = problem.intervals_of(j)
    n = max(MIN_INTERVALS, n_old if share > 0.5 else math.ceil(n_old * share))
    segments = (replace(plan_j, corridor=corridor, intervals=n), *problem.segments[j + 1:])
    path = _remaining_path(problem.path, x[:2])
    # the old trajectory from t on, as the warm start (the boat's segment cut at t)
    times = np.linspace(t, seg.t[-1], n + 1)
    xs, fs, taus = seg.sample(times)
    xs[0] = x
    first = SegmentTrajectory(times, xs, fs, np.zeros_like(xs), taus)
    warm = Trajectory((first, *old.segments[j + 1:]))
    names = {v.name: v for v in here.traffic}
    known = {v.name: d for v, d in zip(problem.traffic, problem.domains or (), strict=False)}
    zones = tuple(replace(z, vessel=names[z.name]) for z in problem.zones if z.name in names)
    cruise = problem.cruise_speed
    t_nom = t + arc_lengths(path) / max(cruise, 1e-3)
    domains = tuple(known.get(v.name) or nominal_domain(here.colregs, here.vessel, v, t_nom,
                                                        path) for v in here.traffic)
    new = replace(problem, start=here.start, start_velocity=here.start_velocity,
                  start_thrust=(float(fs[0][0]), float(fs[0][1])), start_time=t,
                  segments=segments, route=path, traffic=here.traffic, domains=domains,
                  zones=zones, actions=tuple(a for a in problem.actions if a.t >= t),
                  schedule=schedule_from(problem, path, t), replanning=True)
    back = solve_joint(new, warm=warm, settings=REPLAN_SETTINGS, refined=False, warm_only=True)
    traffic_plan = front.traffic
    if traffic_plan is not None:
        heading = math.atan2(*(path[min(1, len(path) - 1)] - path[0])[::-1])
        encounters = tuple(
            next((e for e in traffic_plan.encounters if e.name == v.name), None) or
            classify(v, t_nom, path, heading, d.least, here.vessel.length, t)
            for v, d in zip(here.traffic, domains, strict=True))
        traffic_plan = replace(traffic_plan, encounters=encounters, domains=domains,
                               zones=zones)
    new_front = replace(front, route=path, segments=segments, traffic=traffic_plan,
                        departure=None)
    checked = check(back, new, here, world, new_front, False)
    backend_s = back.build_s + back.solve_s
    return answered(here, run.objective, run.mode, run.seed, new_front, new, back, checked,
                    {"frontend_s": 0.0, "backend_s": backend_s}, backend_s)


def _holding(corridor: Box, point: Array, world: World, radius: float) -> Box:
    """``corridor``, grown to hold ``point`` where the boat strayed out of it, if the grown
    box is clear of the obstacles for the planner's disc; raises where it is not."""
    if corridor.contains(point, 1e-6):
        return corridor
    grown = Box(min(corridor.x_min, float(point[0])), max(corridor.x_max, float(point[0])),
                min(corridor.y_min, float(point[1])), max(corridor.y_max, float(point[1])))
    if not world.box_free(grown, radius):
        raise ValueError("the boat is out of its corridor, and the water does not let it "
                         "grow to hold the boat")
    return grown


def _remaining_path(path: Array, point: Array) -> Array:
    """The polyline from ``point`` to the end of ``path``: on from the vertex after the leg
    nearest ``point``."""
    legs, _, _, _ = nearest_leg(point[None, :], path)
    return np.vstack([point, np.asarray(path, dtype=float)[int(legs[0]) + 1:]])


def replan_failed(run: PlanResult) -> bool:
    """Whether a re-plan found no safe plan (``traffic_conflict`` or any other failure)."""
    return run.status is not Status.OK
