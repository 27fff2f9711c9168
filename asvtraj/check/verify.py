"""Independent checks of a planned trajectory, and the contract's metrics.

Nothing here trusts the optimiser:

* **Forward simulation.** Each segment is integrated from its first knot under the thrust
  spline (linear between knots, as the transcription implies) with SUNDIALS' CVODES
  (variable-order Adams, tight tolerances; :mod:`asvtraj.backend.integrate`) -- the same equations
  (:func:`asvtraj.backend.dynamics.dynamics_function`), a different discretisation. The largest
  position gap to the planned knots is the *drift*; trapezoidal collocation is second order, so
  halving the step quarters it.
* **Dense sampling.** The trajectory is sampled ``per_interval`` times per interval (not only
  at knots, with the interpolation of :mod:`asvtraj.backend.trajectory`) for the centre's distance
  to every obstacle and for the hull footprint's clearance (both FCL), the speed and thrust
  bounds, the corridors and the area, and a berth leg's heading bound and strip, all read
  from the front-end's :class:`~asvtraj.frontend.stages.SegmentPlan` records.
* **Metrics** (docs/formats.md): path length (arc length of the centre), average speed,
  minimum obstacle distance (centre), minimum hull clearance, average control input (time
  average of sqrt(tau_u^2 + tau_r^2)).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from asvtraj.backend.dynamics import Hydro
from asvtraj.backend.integrate import simulator
from asvtraj.backend.trajectory import Trajectory
from asvtraj.frontend.segments import SegmentPlan
from asvtraj.geometry.hull import hull_area_margin
from asvtraj.geometry.shapes import wrap_angle
from asvtraj.scenario.records import Limits, Pose
from asvtraj.scenario.vessel import Vessel
from asvtraj.tolerances import BOUND_TOL, CORRIDOR_TOL, DRIFT_LIMIT, GOAL_TOL, HEADING_TOL
from asvtraj.world.collision import World


@dataclass(frozen=True)
class Verification:
    """What the checks found. ``passed`` is False when any of ``problems`` is set."""

    passed: bool
    problems: tuple[str, ...]
    drift_m: tuple[float, ...]  # per segment, forward simulation vs the knots
    samples: int
    total_time: float
    path_length: float
    avg_speed: float
    min_obstacle_distance: float | None  # None: no obstacles
    min_hull_clearance: float | None
    nearest_obstacle: int | None
    min_hull_clearance_t: float | None
    avg_control_input: float
    max_excess: dict[str, float]  # bound name -> largest excess found (<= 0: none)
    goal_position_error: float
    goal_heading_error: float

    @property
    def max_drift_m(self) -> float:
        return max(self.drift_m) if self.drift_m else 0.0

    def as_dict(self) -> dict[str, object]:
        out = asdict(self)
        out["drift_m"] = list(self.drift_m)
        out["problems"] = list(self.problems)
        out["max_drift_m"] = self.max_drift_m
        return out


def metrics_from_samples(t: np.ndarray, x: np.ndarray, tau: np.ndarray) -> dict[str, float]:
    """path_length, avg_speed, avg_control_input and total_time from dense samples."""
    total = float(t[-1] - t[0])
    length = float(np.hypot(*np.diff(x[:, :2], axis=0).T).sum())
    effort = np.hypot(tau[:, 0], tau[:, 1])
    avg_control = float(np.trapezoid(effort, t) / total) if total > 0 else 0.0
    return {"total_time": total, "path_length": length,
            "avg_speed": length / total if total > 0 else 0.0,
            "avg_control_input": avg_control}


def verify(trajectory: Trajectory, world: World, vessel: Vessel, limits: Limits,
           segments: Sequence[SegmentPlan], goal: Pose, model: str = "fossen",
           environment: tuple[float, float, float, float] | None = None,
           per_interval: int = 10) -> Verification:
    """Run every check on ``trajectory`` against the front-end's ``segments`` (their
    corridors, and a berth leg's heading bound and strip; see the module docstring)."""
    simulate = simulator(Hydro.of(vessel), model, environment)
    problems: list[str] = []
    drifts = []
    for i, seg in enumerate(trajectory.segments, start=1):
        drift, _ = simulate(seg)
        drifts.append(drift)
        if not drift <= DRIFT_LIMIT:
            problems.append(f"segment {i}: forward simulation drifts {drift:.3f} m from the "
                            f"plan (limit {DRIFT_LIMIT} m); use more optimizer.intervals")

    excess = {"surge": -math.inf, "sway": -math.inf, "yaw_rate": -math.inf, "thrust": -math.inf,
              "corridor": -math.inf, "area": -math.inf}
    if any(s.heading is not None or s.lane is not None for s in segments):
        excess.update({"berth heading": -math.inf, "berth lane": -math.inf})
    surge = limits.surge
    if environment is not None:  # through the water (transcription.Window.surge_min)
        surge = (min(surge[0], -math.hypot(environment[0], environment[1])), surge[1])
    psi_first = float(trajectory.segments[0].x[0, 2])
    psi_last = float(trajectory.segments[-1].x[-1, 2])
    times, states, taus = [], [], []
    for i, seg in enumerate(trajectory.segments):
        ts = seg.dense_times(per_interval)
        x, F, tau = seg.sample(ts)  # noqa: N806
        times.append(ts)
        states.append(x)
        taus.append(tau)
        for name, col, (lo, hi) in (("surge", 3, surge), ("sway", 4, limits.sway),
                                     ("yaw_rate", 5, limits.yaw_rate)):
            excess[name] = max(excess[name], float(np.max(np.maximum(lo - x[:, col],
                                                                      x[:, col] - hi))))
        excess["thrust"] = max(excess["thrust"], float(np.max(np.maximum(
            vessel.thrust_min - seg.F, seg.F - vessel.thrust_max))))
        plan = segments[i] if i < len(segments) else None
        if plan is not None:
            box = plan.corridor
            excess["corridor"] = max(excess["corridor"], float(np.max(np.maximum.reduce([
                box.x_min - x[:, 0], x[:, 0] - box.x_max, box.y_min - x[:, 1],
                x[:, 1] - box.y_max]))))
        if plan is not None and plan.heading is not None:
            reference = psi_first if plan.heading.at_start else psi_last
            excess["berth heading"] = max(excess["berth heading"], float(
                np.max(np.abs(x[:, 2] - reference))) - plan.heading.tol)
        if plan is not None and plan.lane is not None:
            lane = plan.lane
            (ax, ay), (nx, ny) = lane.axes
            along, across = x[:, 0] * ax + x[:, 1] * ay, x[:, 0] * nx + x[:, 1] * ny
            excess["berth lane"] = max(excess["berth lane"], float(np.max(np.maximum.reduce([
                lane.along[0] - along, along - lane.along[1],
                lane.across[0] - across, across - lane.across[1]]))))
        excess["area"] = max(excess["area"], -float(np.min(hull_area_margin(
            x[:, :3], vessel.length, vessel.width, world.area))))
    t = np.concatenate(times)
    x = np.concatenate(states)
    tau = np.concatenate(taus)
    for name, tol in (("surge", BOUND_TOL), ("sway", BOUND_TOL), ("yaw_rate", BOUND_TOL),
                      ("thrust", BOUND_TOL), ("corridor", CORRIDOR_TOL), ("area", BOUND_TOL),
                      ("berth heading", HEADING_TOL), ("berth lane", CORRIDOR_TOL)):
        if excess.get(name, -math.inf) > tol:
            problems.append(f"{name} bound exceeded by {excess[name]:.4g}")

    centre = hull = nearest = hull_t = None
    if world.obstacles:
        clear = world.clearances(x[:, :2])
        centre = float(clear.min())
        hull_clear = world.hull_clearances(x[:, :3], vessel.length, vessel.width)
        k = int(np.argmin(hull_clear))
        hull, hull_t = float(hull_clear[k]), float(t[k])
        nearest = world.hull_nearest(x[k, :3], vessel.length, vessel.width)[0]
        if hull < 0.0:
            problems.append(f"the hull meets obstacles[{nearest}] at t = {hull_t:.2f} s "
                            f"(overlap {-hull:.3f} m)")

    end = trajectory.segments[-1].x[-1]
    goal_err = float(math.hypot(end[0] - goal.x, end[1] - goal.y))
    heading_err = float(abs(wrap_angle(end[2] - goal.heading)))
    if goal_err > GOAL_TOL or heading_err > GOAL_TOL:
        problems.append(f"ends {goal_err:.3g} m and {math.degrees(heading_err):.3g} deg from "
                        "the goal")
    m = metrics_from_samples(t, x, tau)
    return Verification(
        passed=not problems, problems=tuple(problems), drift_m=tuple(drifts), samples=len(t),
        total_time=m["total_time"], path_length=m["path_length"], avg_speed=m["avg_speed"],
        min_obstacle_distance=centre, min_hull_clearance=hull, nearest_obstacle=nearest,
        min_hull_clearance_t=hull_t, avg_control_input=m["avg_control_input"],
        max_excess={k: float(v) for k, v in excess.items()},
        goal_position_error=goal_err, goal_heading_error=heading_err)
