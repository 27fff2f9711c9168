"""Sailing a plan on the simulated boat, closed loop (the tracking controller) or replaying
its thrusts, and what each run measured (:class:`RunMetrics`); the experiment and the trials
(:mod:`asvtraj.simulate.experiment`, :mod:`asvtraj.simulate.trials`) sail through it. The boat,
the controller and the runs are described in :mod:`asvtraj.simulate.experiment`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, fields
from typing import cast

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from asvtraj.backend.dynamics import earth_to_body
from asvtraj.backend.trajectory import Trajectory
from asvtraj.check.quality import thrust_share
from asvtraj.geometry.hull import hull_area_margin
from asvtraj.geometry.shapes import wrap_angle
from asvtraj.scenario.records import Scenario
from asvtraj.simulate.boat import SimBoat, boat_derivative
from asvtraj.simulate.tracker import DEFAULT_MPC, MpcSettings, Tracker
from asvtraj.traffic.clearance import hull_to_domain, hull_to_hull
from asvtraj.traffic.domains import ShipDomain
from asvtraj.world.collision import World

Array = NDArray[np.float64]

LATE_SHARE = 0.5  # of the plan's duration a late closed-loop boat may sail on for


@dataclass(frozen=True)
class Run:
    """One sailed run, sampled every controller step. ``state`` is [x y psi u v r] with u, v
    the velocity over ground in the body frame (what a GPS/INS measures)."""

    mode: str  # closed_loop | open_loop
    t: Array
    state: Array
    thrust_cmd: Array
    thrust: Array
    reference: Array  # [x y psi] of the plan at t
    cross_track: Array  # distance to the planned path (m)
    tracking_error: Array  # distance to the plan's position at the same time (m)
    heading_error: Array  # rad, wrapped
    hull_clearance: Array  # m, FCL (inf with no obstacles)
    area_margin: Array  # m, how far the hull stays inside the area
    metrics: RunMetrics


@dataclass(frozen=True)
class ControllerStats:
    """How the tracking controller went on a closed-loop run."""

    solves: int
    failed_solves: int
    max_schedule_slip_s: float


@dataclass(frozen=True)
class TrafficStats:
    """A sailed run against the other vessels, each on its track as sailed: the least
    hull-to-hull distance, the vessel, whether it came within the safety distance, and the
    first touch (when, where, how deep; None: none)."""

    min_traffic_clearance: float
    nearest_vessel: str | None
    within_safety_distance: bool
    traffic_contact: dict[str, object] | None


@dataclass(frozen=True)
class RunMetrics:
    """What one sailed run measured (``summary.json`` ``experiment.closed_loop`` and
    ``open_loop``): m, s and degrees as named."""

    max_cross_track: float
    mean_cross_track: float
    max_tracking_error: float
    max_along_track_error: float
    final_position_error: float
    final_heading_error_deg: float
    position_error_at_plan_end: float
    min_hull_clearance: float | None  # None: no obstacles
    min_area_margin: float
    max_thrust_share: float  # the most of a thruster's limit the controller commanded
    collided: bool
    contact: Mapping[str, object] | None  # the first touch of an obstacle: when, where, depth
    left_area: Mapping[str, object] | None
    duration_s: float
    controller: ControllerStats | None = None  # closed loop only
    traffic: TrafficStats | None = None  # with traffic only

    def as_dict(self) -> dict[str, object]:
        out: dict[str, object] = {f.name: getattr(self, f.name) for f in fields(self)
                                  if f.name not in ("controller", "traffic")}
        if self.controller is not None:
            out |= {"controller_solves": self.controller.solves,
                    "controller_failed_solves": self.controller.failed_solves,
                    "max_schedule_slip_s": self.controller.max_schedule_slip_s}
        if self.traffic is not None:
            out |= asdict(self.traffic)
        return out


def _path_distance(points: Array, path: Array, tree: cKDTree) -> Array:
    """Exact distance from each point to the polyline ``path``. A leg nearer than the
    nearest vertex (at d) has both ends within d + its length, so only the legs of the
    vertices within d + the longest leg are searched."""
    a_all, b_all = path[:-1], path[1:]
    longest = float(np.max(np.linalg.norm(b_all - a_all, axis=1))) if len(path) > 1 else 0.0
    d0, _ = tree.query(points)
    best = np.empty(len(points))
    for n, (p, reach) in enumerate(zip(points, d0 + longest + 1e-12, strict=True)):
        near = np.asarray(tree.query_ball_point(p, reach), dtype=int)
        legs = np.unique(np.clip(np.concatenate([near - 1, near]), 0, len(path) - 2))
        a, ab = a_all[legs], b_all[legs] - a_all[legs]
        denom = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18)
        w = np.clip(np.einsum("ij,ij->i", p - a, ab) / denom, 0.0, 1.0)
        best[n] = float(np.min(np.hypot(*(p - (a + w[:, None] * ab)).T)))
    return best


Hook = Callable[[float, Array, Tracker], None]


def sail(plan: Trajectory, scenario: Scenario, world: World, boat: SimBoat,
         closed_loop: bool = True, settings_mpc: MpcSettings = DEFAULT_MPC,
         start_error: tuple[float, float, float] = (0.0, 0.0, 0.0),
         domains: tuple[ShipDomain, ...] = (), hook: Hook | None = None,
         horizon_s: float | None = None, reference: Callable[[], Trajectory] | None = None
         ) -> Run:
    """Sail ``plan`` on ``boat``, closed loop or replaying the planned thrusts, from the
    plan's first pose displaced by ``start_error`` (x, y m, heading rad), at rest over
    ground; among traffic, each vessel's domain in ``domains`` (none: the scenario's round
    safety distance) is what the run is judged to keep.

    With a ``hook`` (closed loop: a re-planner, :mod:`asvtraj.replanning.closed_loop`), it is
    called every step with the time, the boat's state (x, y, psi, u, v, r, its velocity
    through the water) and the tracker, whose plan it may change
    (:meth:`~asvtraj.simulate.tracker.Tracker.follow`); the run then ends when the boat has
    sailed the plan it follows, or after ``horizon_s``, and is measured against
    ``reference()`` (the plans as they were followed)."""
    v, settings = scenario.vessel, scenario.simulation
    dt = settings.dt
    steps = int(math.ceil((plan.duration + settings.settle_s) / dt))
    # A boat that fell behind the schedule (see Tracker) sails on until it has caught up
    # with the plan's end, for at most half as long again.
    most = steps + (int(math.ceil(LATE_SHARE * plan.duration / dt)) if closed_loop else 0)
    if hook is not None and horizon_s is not None:
        most = int(math.ceil(horizon_s / dt))
    start, thrust = plan.segments[0].x[0], plan.segments[0].F[0]
    if np.any(np.abs(start[3:6]) > 1e-9) and np.any(np.abs(thrust) > 1e-9):
        # A moving start (a plan made under way): the plan's velocity through the water and
        # its thrusts.
        s = np.concatenate([start[:3] + np.asarray(start_error), start[3:6], thrust])
    else:
        s = np.concatenate([start[:3] + np.asarray(start_error), [0.0, 0.0, 0.0], [0.0, 0.0]])
        # Relative velocity: the boat starts at rest over ground, so it moves against the
        # water.
        s[3], s[4] = earth_to_body(s[2], -boat.current[0], -boat.current[1])
    known = scenario.environment
    tracker = Tracker(plan, v, settings_mpc, current=known.current, wind=known.wind) \
        if closed_loop else None
    t_all = plan.t_start + dt * np.arange(most + 1)
    states = np.empty((most + 1, 6))
    commands = np.empty((most + 1, 2))
    thrusts = np.empty((most + 1, 2))

    def measure(state: Array) -> Array:
        over_u, over_v = earth_to_body(state[2], *boat.current)
        return np.array([state[0], state[1], state[2], state[3] + over_u, state[4] + over_v,
                         state[5]])

    for k in range(most + 1):
        t = t_all[k]
        meas = measure(s)
        if hook is not None and tracker is not None:
            hook(float(t), s[:6].copy(), tracker)
        if tracker is not None:
            cmd = tracker.command(t, meas, dt)
        else:
            cmd = np.zeros(2) if t > plan.t_end else plan.sample([t])[1][0]
            cmd = np.clip(cmd, v.thrust_min, v.thrust_max)
        states[k], commands[k] = meas, cmd
        if boat.thruster_time_constant <= 0.0:
            s[6:] = cmd
        thrusts[k] = s[6:]
        if hook is not None and tracker is not None:
            if k == most or (t >= tracker.plan.t_end + settings.settle_s and not tracker.late):
                break
        elif k == most or (k >= steps and (tracker is None or not tracker.late)):
            break
        k1 = boat_derivative(boat, s, cmd, t)
        k2 = boat_derivative(boat, s + 0.5 * dt * k1, cmd, t + 0.5 * dt)
        k3 = boat_derivative(boat, s + 0.5 * dt * k2, cmd, t + 0.5 * dt)
        k4 = boat_derivative(boat, s + dt * k3, cmd, t + dt)
        s = s + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if boat.thruster_time_constant <= 0.0:
            s[6:] = cmd
    controller = None if tracker is None else ControllerStats(tracker.solves,
                                                               tracker.failures,
                                                               tracker.max_slip_s)
    n = k + 1
    return _measure_run("closed_loop" if closed_loop else "open_loop", t_all[:n], states[:n],
                        commands[:n], thrusts[:n], plan if reference is None else reference(),
                        scenario, world, controller, domains)


def _path_arc(points: Array, path: Array) -> Array:
    """Arc length along the polyline ``path`` of the point of it nearest each of
    ``points``."""
    a, b = path[:-1], path[1:]
    d = b - a
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(d, axis=1))])
    denom = np.maximum(np.einsum("ij,ij->i", d, d), 1e-18)
    out = np.empty(len(points))
    for i, p in enumerate(points):
        w = np.clip(np.einsum("ij,ij->i", p - a, d) / denom, 0.0, 1.0)
        k = int(np.argmin(np.linalg.norm(a + w[:, None] * d - p, axis=1)))
        out[i] = cum[k] + w[k] * math.sqrt(denom[k])
    return out


def _first(mask: NDArray[np.bool_], t: Array, states: Array,
           depth: Array) -> dict[str, float] | None:
    """When, where and how deep the first spell of ``mask`` went (None: never)."""
    if not mask.any():
        return None
    k = int(np.argmax(mask))
    spell = mask.copy()
    spell[:k] = False
    end = k + int(np.argmax(~spell[k:])) if (~spell[k:]).any() else len(mask)
    worst = k + int(np.argmax(depth[k:end]))
    return {"t": float(t[k]), "x": float(states[k, 0]), "y": float(states[k, 1]),
            "depth_m": float(depth[worst]), "duration_s": float(t[end - 1] - t[k])}


def _measure_run(mode: str, t: Array, states: Array, commands: Array, thrusts: Array,
                 plan: Trajectory, scenario: Scenario, world: World,
                 controller: ControllerStats | None,
                 domains: tuple[ShipDomain, ...] = ()) -> Run:
    _, dense, _, _ = plan.dense(20)
    path = dense[:, :2]
    ref, _, _ = plan.sample(np.clip(t, plan.t_start, plan.t_end))
    cross = _path_distance(states[:, :2], path, cKDTree(path))
    tracking = np.hypot(*(states[:, :2] - ref[:, :2]).T)
    heading = wrap_angle(states[:, 2] - ref[:, 2])
    v = scenario.vessel
    if world.obstacles:
        hull = world.hull_clearances(states[:, :3], v.length, v.width)
    else:
        hull = np.full(len(t), math.inf)
    area = hull_area_margin(states[:, :3], v.length, v.width, world.area)
    end = plan.segments[-1].x[-1]  # where and how the plan ends (into a current: turned)
    on_time = int(np.searchsorted(t, plan.t_end - 1e-9))
    # Along-track: how far ahead (+) or behind (-) the boat is of the plan, along the path.
    step = max(1, len(t) // 400)
    along = _path_arc(states[::step, :2], path) - _path_arc(ref[::step, :2], path)
    min_hull = float(hull.min())
    contact = _first(hull < 0.0, t, states, -hull)
    if contact is not None:
        contact["obstacle"] = world.hull_nearest(states[int(np.searchsorted(
            t, contact["t"])), :3], v.length, v.width)[0]
    # the other vessels sail their predicted tracks meanwhile
    traffic = _traffic_metrics(t, states, scenario, domains) if scenario.traffic else None
    metrics = RunMetrics(
        max_cross_track=float(cross.max()),
        mean_cross_track=float(cross.mean()),
        max_tracking_error=float(tracking[:on_time + 1].max()),
        max_along_track_error=float(np.abs(along).max()),
        final_position_error=float(math.hypot(states[-1, 0] - end[0], states[-1, 1] - end[1])),
        final_heading_error_deg=float(abs(math.degrees(wrap_angle(states[-1, 2] - end[2])))),
        position_error_at_plan_end=float(math.hypot(states[on_time, 0] - end[0],
                                                    states[on_time, 1] - end[1])),
        min_hull_clearance=min_hull if math.isfinite(min_hull) else None,
        min_area_margin=float(area.min()),
        # (the plan keeps a reserve of each thruster's range for the controller)
        max_thrust_share=thrust_share(commands, scenario.vessel),
        collided=bool(min_hull < 0.0 or area.min() < 0.0
                      or (traffic is not None and traffic.traffic_contact is not None)),
        contact=contact,
        left_area=_first(area < 0.0, t, states, -area),
        duration_s=float(t[-1] - t[0]),
        controller=controller, traffic=traffic)
    return Run(mode, t, states, commands, thrusts, ref[:, :3], cross, tracking, heading, hull,
               area, metrics)


def _traffic_metrics(t: Array, states: Array, scenario: Scenario,
                     domains: tuple[ShipDomain, ...]) -> TrafficStats:
    """The sailed run against the other vessels, each on its track: the least hull-to-hull
    distance, whether it came inside a vessel's domain (the safety distance), and the first
    touch."""
    v, distance = scenario.vessel, scenario.colregs.distance(scenario.vessel.length)
    least, contact, closest, inside = math.inf, None, None, False
    for i, other in enumerate(scenario.traffic):
        d = hull_to_hull(states[:, :3], t, v.length, v.width, other)
        if d.min() < least:
            least, closest = float(d.min()), other.name
        touch = _first(d < 0.0, t, states, -d)
        if touch is not None and (contact is None or
                                  touch["t"] < cast(float, contact["t"])):  # _first's float
            contact = {**touch, "vessel": other.name}
        if i < len(domains) and domains[i].model != "round":
            inside |= bool(hull_to_domain(states[:, :3], t, v.length, v.width, other,
                                          domains[i]).min() < 0.0)
        else:
            inside |= bool(d.min() < (domains[i].least if i < len(domains) else distance))
    return TrafficStats(least, closest, inside, contact)


def unsafe(run: Run) -> str | None:
    """What was unsafe about a sailed run, in words (None: nothing): the first touch of an
    obstacle and where the hull left the area."""
    m = run.metrics
    parts = []
    if m.contact:
        c = m.contact
        parts.append(f"the hull touches obstacles[{c['obstacle']}] at t = {c['t']:.1f} s near "
                     f"({c['x']:.2f}, {c['y']:.2f}), {c['depth_m']:.3f} m deep, for "
                     f"{c['duration_s']:.1f} s")
    if m.left_area:
        a = m.left_area
        parts.append(f"the hull leaves the area at t = {a['t']:.1f} s near ({a['x']:.2f}, "
                     f"{a['y']:.2f}), by up to {a['depth_m']:.3f} m")
    if m.traffic is not None and m.traffic.traffic_contact:
        c = m.traffic.traffic_contact
        parts.append(f"the hull touches {c['vessel']} at t = {c['t']:.1f} s near "
                     f"({c['x']:.2f}, {c['y']:.2f}), {c['depth_m']:.3f} m deep")
    return "; ".join(parts) or None


