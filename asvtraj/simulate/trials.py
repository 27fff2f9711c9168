"""Monte-Carlo trials: the plan sailed again and again on a boat perturbed by what the planner
did not know (a current, wind and gusts, mass and damping, a start error) and, with traffic,
among vessels that deviate from their prediction (:mod:`asvtraj.simulate.deviations`), each
trial drawn from its own stream of the seed, on worker processes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from itertools import repeat
from typing import cast

import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.dynamics import Hydro
from asvtraj.backend.trajectory import Trajectory
from asvtraj.scenario.records import Scenario
from asvtraj.simulate.boat import SimBoat
from asvtraj.simulate.deviations import (
    TRIAL_AIS_POSITION,
    TRIAL_COURSE_DEG,
    TRIAL_SPEED,
    TRIAL_TURN_CHANCE,
    TRIAL_TURN_DEG,
    Deviation,
    deviated,
    draw_deviation,
)
from asvtraj.simulate.sailing import sail, unsafe
from asvtraj.traffic.domains import ShipDomain
from asvtraj.world.collision import World

Array = NDArray[np.float64]

# What the planner and the controller do not know, drawn afresh for every trial.
TRIAL_CURRENT = 0.2  # m/s: an unknown current of random direction, speed up to this
TRIAL_WIND = 2.0  # N: an unknown mean wind of random direction, force up to this
TRIAL_GUST = 1.0  # N: gusts on top, each axis normal with this spread,
GUST_PERIOD = 2.0  # s: a new gust this often, the force linear in between
TRIAL_MASS = 0.10  # the inertias scaled by a factor within 1 +- this
TRIAL_DAMPING = 0.20  # each damping scaled by a factor within 1 +- this
TRIAL_POSITION = 0.03  # m: the start misplaced by a normal error of this spread, per axis
TRIAL_HEADING = math.radians(1.0)  # and turned by one of this


@dataclass(frozen=True)
class Trial:
    """One trial's draw of what the planner did not know."""

    index: int
    current: tuple[float, float]  # m/s, east and north, on top of the known one
    wind: tuple[float, float]  # N, on top of the known wind
    gusts: tuple[tuple[float, float, float], ...]  # (t, east, north), N
    mass_factor: float
    damping_factors: tuple[float, float, float]
    start_error: tuple[float, float, float]  # m, m, rad
    vessels: tuple[Deviation, ...] = ()  # one per other vessel, in the scenario's order

    def boat(self, base: SimBoat) -> SimBoat:
        """``base`` (the scenario's simulated boat) as this trial has it."""
        h, m, (du, dv, dr) = base.hydro, self.mass_factor, self.damping_factors
        hydro = Hydro(h.m11 * m, h.m22 * m, h.m33 * m, h.d11 * du, h.d22 * dv, h.d33 * dr,
                      h.b, h.d11_quad * du, h.d22_quad * dv, h.d33_quad * dr)
        return SimBoat(f"{base.name}, trial {self.index}", hydro, base.thruster_time_constant,
                       base.thrust_min, base.thrust_max,
                       (base.current[0] + self.current[0], base.current[1] + self.current[1]),
                       (base.wind[0] + self.wind[0], base.wind[1] + self.wind[1]), self.gusts)

    def row(self) -> dict[str, float]:
        """The draw, as a row of trials.csv."""
        speed, towards = math.hypot(*self.current), math.atan2(self.current[1], self.current[0])
        force, blows = math.hypot(*self.wind), math.atan2(self.wind[1], self.wind[0])
        return {"trial": self.index, "current_speed": speed,
                "current_direction_deg": math.degrees(towards), "wind_force": force,
                "wind_direction_deg": math.degrees(blows), "mass_factor": self.mass_factor,
                "damping_u_factor": self.damping_factors[0],
                "damping_v_factor": self.damping_factors[1],
                "damping_r_factor": self.damping_factors[2],
                "start_dx": self.start_error[0], "start_dy": self.start_error[1],
                "start_dpsi_deg": math.degrees(self.start_error[2])}


def draw_trials(count: int, seed: int, duration: float, vessels: int = 0) -> list[Trial]:
    """``count`` trials of a plan lasting ``duration`` s among ``vessels`` other vessels,
    each from its own stream of the seed (so trial k is the same whatever the count; the
    vessels' deviations are drawn after the rest, which they leave as without traffic)."""
    def polar(rng: np.random.Generator, most: float) -> tuple[float, float]:
        size, angle = rng.uniform(0.0, most), rng.uniform(-math.pi, math.pi)
        return (size * math.cos(angle), size * math.sin(angle))

    trials = []
    for k, stream in enumerate(np.random.SeedSequence(seed).spawn(count)):
        rng = np.random.default_rng(stream)
        current, wind = polar(rng, TRIAL_CURRENT), polar(rng, TRIAL_WIND)
        times = np.arange(0.0, duration + 2 * GUST_PERIOD, GUST_PERIOD)
        gusts = cast("tuple[tuple[float, float, float], ...]",  # (t, east, north)
                     tuple((float(t), *map(float, rng.normal(0.0, TRIAL_GUST, 2))) for t in times))
        trials.append(Trial(
            k, current, wind, gusts, float(rng.uniform(1 - TRIAL_MASS, 1 + TRIAL_MASS)),
            cast("tuple[float, float, float]",  # drawn in place: the draws' order is the seed's
                 tuple(float(f) for f in rng.uniform(1 - TRIAL_DAMPING, 1 + TRIAL_DAMPING, 3))),
            (float(rng.normal(0, TRIAL_POSITION)), float(rng.normal(0, TRIAL_POSITION)),
             float(rng.normal(0, TRIAL_HEADING))),
            tuple(draw_deviation(rng, duration) for _ in range(vessels))))
    return trials


@dataclass(frozen=True)
class TrialRun:
    """What became of one trial: its row of trials.csv and its path (for the envelope)."""

    row: dict[str, object]
    path: Array  # (n, 3) x, y, psi, subsampled
    unsafe: str | None
    t: Array  # (n,) s, the times of ``path``
    cross_track: Array  # (n,) m, the distance from the planned path there


def sail_trial(plan: Trajectory, scenario: Scenario, world: World, trial: Trial,
               domains: tuple[ShipDomain, ...] = ()) -> TrialRun:
    """Sail ``plan`` closed loop on the scenario's boat as ``trial`` perturbs it (a worker's
    task: every argument pickles)."""
    base = SimBoat.of(scenario.vessel, scenario.simulation, scenario.environment)
    if trial.vessels:  # the vessels sail as this trial has them, not as predicted
        scenario = replace(scenario, traffic=tuple(
            deviated(v, d, plan.t_end) for v, d in zip(scenario.traffic, trial.vessels,
                                                       strict=True)))
    run = sail(plan, scenario, world, trial.boat(base), True, start_error=trial.start_error,
               domains=domains)
    m = run.metrics
    row: dict[str, object] = {**trial.row(), "max_cross_track": m.max_cross_track,
                              "max_along_track_error": m.max_along_track_error,
                              "final_error": m.final_position_error,
                              "min_hull_clearance": m.min_hull_clearance,
                              "min_area_margin": m.min_area_margin, "collided": m.collided}
    if trial.vessels and m.traffic is not None:
        row |= {"min_traffic_clearance": m.traffic.min_traffic_clearance,
                "nearest_vessel": m.traffic.nearest_vessel,
                "within_safety_distance": m.traffic.within_safety_distance,
                "vessel_deviations": "; ".join(
                    f"{v.name}: course {d.course * 180 / math.pi:+.1f} deg, speed "
                    f"x{d.speed_factor:.2f}" + (f", turn {d.turn * 180 / math.pi:+.1f} deg "
                                                 f"at {d.turn_at:.0f} s" if d.turn_at is not
                                                 None else "")
                    for v, d in zip(scenario.traffic, trial.vessels, strict=True))}
    step = max(1, len(run.t) // 600)
    return TrialRun(row, run.state[::step, :3].copy(), unsafe(run), run.t[::step].copy(),
                    run.cross_track[::step].copy())


def _spread(values: Sequence[object]) -> dict[str, float | None]:
    """The spread of a trials.csv column (numbers; None where not measured)."""
    finite = [v for v in values if isinstance(v, int | float) and math.isfinite(v)]
    if not finite:
        return {"min": None, "p5": None, "p50": None, "p95": None, "max": None}
    q = np.percentile(finite, [0, 5, 50, 95, 100])
    return {"min": float(q[0]), "p5": float(q[1]), "p50": float(q[2]), "p95": float(q[3]),
            "max": float(q[4])}


@dataclass(frozen=True)
class Trials:
    """The Monte-Carlo trials of one plan (see :data:`TRIAL_CURRENT` and after)."""

    seed: int
    runs: tuple[TrialRun, ...]

    @property
    def collided(self) -> int:
        return sum(bool(r.row["collided"]) for r in self.runs)

    @property
    def within_safety_distance(self) -> int | None:
        """Trials whose hull came within the safety distance of a vessel (None: no traffic)."""
        rows = [r.row for r in self.runs if "within_safety_distance" in r.row]
        return sum(bool(r["within_safety_distance"]) for r in rows) if rows else None

    def as_dict(self) -> dict[str, object]:
        """``experiment.trials`` of summary.json."""
        rows = [r.row for r in self.runs]
        return {"runs": len(rows), "collided": self.collided, "seed": self.seed,
                "unknown": {"current_max": TRIAL_CURRENT, "wind_max": TRIAL_WIND,
                            "gust_sd": TRIAL_GUST, "gust_period_s": GUST_PERIOD,
                            "mass_spread": TRIAL_MASS, "damping_spread": TRIAL_DAMPING,
                            "start_position_sd": TRIAL_POSITION,
                            "start_heading_sd_deg": math.degrees(TRIAL_HEADING)},
                "max_cross_track_m": _spread([r["max_cross_track"] for r in rows]),
                "final_error_m": _spread([r["final_error"] for r in rows]),
                "min_hull_clearance_m": _spread([r["min_hull_clearance"] for r in rows]),
                "min_area_margin_m": _spread([r["min_area_margin"] for r in rows]),
                "max_along_track_m": _spread([r["max_along_track_error"] for r in rows]),
                "unsafe": [f"trial {r.row['trial']}: {r.unsafe}" for r in self.runs
                           if r.unsafe]} | ({} if self.within_safety_distance is None else {
                    "within_safety_distance": self.within_safety_distance,
                    "min_traffic_clearance_m": _spread([r["min_traffic_clearance"]
                                                        for r in rows]),
                    "vessels_unknown": {"course_sd_deg": TRIAL_COURSE_DEG,
                                        "speed_spread": TRIAL_SPEED,
                                        "turn_chance": TRIAL_TURN_CHANCE,
                                        "turn_max_deg": TRIAL_TURN_DEG,
                                        "position_sd": TRIAL_AIS_POSITION}})


def run_trials(plan: Trajectory, scenario: Scenario, world: World, count: int, seed: int,
               executor: Executor | None = None,
               domains: tuple[ShipDomain, ...] = ()) -> Trials:
    """``count`` Monte-Carlo trials of ``plan`` (:func:`draw_trials` from ``seed``), on the
    processes of ``executor`` when given: the trials are independent. ``domains``: each
    vessel's, which a trial is judged to keep."""
    draws = draw_trials(count, seed, plan.duration, len(scenario.traffic))
    if executor is None:
        runs = [sail_trial(plan, scenario, world, t, domains) for t in draws]
    else:
        runs = list(executor.map(sail_trial, repeat(plan), repeat(scenario), repeat(world),
                                 draws, repeat(domains)))
    return Trials(seed, tuple(runs))
