"""The "experiment": sail the plan on a boat that is not the planner's, and measure how well it
follows.

The paper sails its trajectories in Gazebo with the usv_gazebo_plugins Kingfisher and plots the
expected path (green) against the sailed one (blue). The question that answers is whether a
real boat, whose model differs from the planner's, can follow the plan. Here:

**The boat** (:class:`SimBoat`), deliberately richer than the planner's:

* added mass X_udot = Y_vdot = 5 kg, N_rdot = 1 kg m^2 on top of the rigid body, as the
  usv_gazebo_plugins Kingfisher configuration has it (bsb808/usv_gazebo_plugins,
  ``urdf/usv_gazebo_dynamics_plugin.xacro``: xDotU = yDotV = 5, nDotR = 1), with its Coriolis
  terms: for diagonal M_A, C_RB + C_A is Fossen's skew-symmetric form with
  m11 = m + X_udot, m22 = m + Y_vdot (Fossen 2011, Sec. 6.4);
* the vessel's quadratic damping (the real Kingfisher was measured at X_u|u| = 16.9
  N s^2/m^2 and N_r|r| = 139 N m s^2, bsb808/pub_usv_modeling), or another through
  ``simulation.quadratic_damping``;
* first-order thruster lag, T = 0.05 s (the Heron's Gazebo thrusters, heron/heron
  ``heron_description/urdf/snippets.xacro``), and thrust saturation at the vessel's limits;
* a current, modelled through the velocity relative to the water, nu_r = nu - nu_c:
  M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r = tau, eta_dot = R(psi) nu_r + V_c (Fossen 2011,
  Sec. 10.3, a constant irrotational current), and a wind as a constant force.

``simulation.model: planner`` gives the planner's own model instead (no added mass, no lag), to
check the controller and the integrator against the plan itself.

**The controller** (:class:`Tracker`) is a short-horizon nonlinear MPC built on the planner's
own equations: it uses only what a boat measures (position, heading, velocity over ground,
yaw rate), never the current, which it estimates from its own mispredictions.

**The runs**: closed loop, and open-loop replay of the planned thrusts, on the same boat.
Integration is fixed-step RK4 at ``simulation.dt`` (0.01 s), the controller running each step.
A closed-loop boat that fell behind the schedule sails on past the plan's end until it
arrives (at most :data:`LATE_SHARE` of the plan's duration longer).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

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
from asvtraj.traffic.clearance import hull_to_hull
from asvtraj.world.collision import World

if TYPE_CHECKING:  # the trials sail through this module's sail()
    from asvtraj.simulate.trials import Trials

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
    metrics: dict[str, float | bool | None] = field(default_factory=dict)


@dataclass(frozen=True)
class Experiment:
    """The plan sailed on the simulated boat: closed loop, open loop, and (``--trials``) the
    Monte-Carlo trials."""

    boat: SimBoat
    closed: Run
    open: Run
    trials: Trials | None = None

    def as_dict(self) -> dict[str, object]:
        out = {"boat": self.boat.as_dict(),
               "controller": "nonlinear MPC on the plan, with a current estimate",
               "closed_loop": self.closed.metrics, "open_loop": self.open.metrics}
        if self.trials is not None:
            out["trials"] = self.trials.as_dict()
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


def sail(plan: Trajectory, scenario: Scenario, world: World, boat: SimBoat,
         closed_loop: bool = True, settings_mpc: MpcSettings = DEFAULT_MPC,
         start_error: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Run:
    """Sail ``plan`` on ``boat``, closed loop or replaying the planned thrusts, from the
    plan's first pose displaced by ``start_error`` (x, y m, heading rad), at rest over
    ground."""
    v, settings = scenario.vessel, scenario.simulation
    dt = settings.dt
    steps = int(math.ceil((plan.duration + settings.settle_s) / dt))
    # A boat that fell behind the schedule (see Tracker) sails on until it has caught up
    # with the plan's end, for at most half as long again.
    most = steps + (int(math.ceil(LATE_SHARE * plan.duration / dt)) if closed_loop else 0)
    start = plan.segments[0].x[0]
    s = np.concatenate([start[:3] + np.asarray(start_error), [0.0, 0.0, 0.0], [0.0, 0.0]])
    # Relative velocity: the boat starts at rest over ground, so it moves against the water.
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
        if tracker is not None:
            cmd = tracker.command(t, meas, dt)
        else:
            cmd = np.zeros(2) if t > plan.t_end else plan.sample([t])[1][0]
            cmd = np.clip(cmd, v.thrust_min, v.thrust_max)
        states[k], commands[k] = meas, cmd
        if boat.thruster_time_constant <= 0.0:
            s[6:] = cmd
        thrusts[k] = s[6:]
        if k == most or (k >= steps and (tracker is None or not tracker.late)):
            break
        k1 = boat_derivative(boat, s, cmd, t)
        k2 = boat_derivative(boat, s + 0.5 * dt * k1, cmd, t + 0.5 * dt)
        k3 = boat_derivative(boat, s + 0.5 * dt * k2, cmd, t + 0.5 * dt)
        k4 = boat_derivative(boat, s + dt * k3, cmd, t + dt)
        s = s + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if boat.thruster_time_constant <= 0.0:
            s[6:] = cmd
    extra = {} if tracker is None else {"controller_solves": tracker.solves,
                                        "controller_failed_solves": tracker.failures,
                                        "max_schedule_slip_s": tracker.max_slip_s}
    n = k + 1
    return _measure_run("closed_loop" if closed_loop else "open_loop", t_all[:n], states[:n],
                        commands[:n], thrusts[:n], plan, scenario, world, extra)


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


def _first(mask: Array, t: Array, states: Array, depth: Array) -> dict[str, float] | None:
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
                 extra: dict[str, object]) -> Run:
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
    if scenario.traffic:  # the other vessels sail their predicted tracks meanwhile
        extra = {**extra, **_traffic_metrics(t, states, scenario)}
    metrics: dict[str, object] = {
        "max_cross_track": float(cross.max()),
        "mean_cross_track": float(cross.mean()),
        "max_tracking_error": float(tracking[:on_time + 1].max()),
        "max_along_track_error": float(np.abs(along).max()),
        "final_position_error": float(math.hypot(states[-1, 0] - end[0],
                                                 states[-1, 1] - end[1])),
        "final_heading_error_deg": float(abs(math.degrees(wrap_angle(states[-1, 2]
                                                                     - end[2])))),
        "position_error_at_plan_end": float(math.hypot(states[on_time, 0] - end[0],
                                                       states[on_time, 1] - end[1])),
        "min_hull_clearance": min_hull if math.isfinite(min_hull) else None,
        "min_area_margin": float(area.min()),
        # the most of a thruster's limit the controller commanded (the plan keeps a reserve)
        "max_thrust_share": thrust_share(commands, scenario.vessel),
        "collided": bool(min_hull < 0.0 or area.min() < 0.0
                         or extra.get("traffic_contact") is not None),
        "contact": contact,  # the first touch of an obstacle: when, where, how deep
        "left_area": _first(area < 0.0, t, states, -area),
        "duration_s": float(t[-1] - t[0]),
        **extra,
    }
    return Run(mode, t, states, commands, thrusts, ref[:, :3], cross, tracking, heading, hull,
               area, metrics)


def run_experiment(plan: Trajectory, scenario: Scenario, world: World,
                   settings_mpc: MpcSettings = DEFAULT_MPC) -> Experiment:
    """Closed-loop tracking and open-loop replay of ``plan`` on the scenario's boat."""
    boat = SimBoat.of(scenario.vessel, scenario.simulation, scenario.environment)
    return Experiment(boat, sail(plan, scenario, world, boat, True, settings_mpc),
                      sail(plan, scenario, world, boat, False, settings_mpc))


def _traffic_metrics(t: Array, states: Array, scenario: Scenario) -> dict[str, object]:
    """The sailed run against the other vessels, each on its predicted track: the least
    hull-to-hull distance, whether it came within the safety distance, and the first touch."""
    v, distance = scenario.vessel, scenario.colregs.distance(scenario.vessel.length)
    least, contact, closest = math.inf, None, None
    for other in scenario.traffic:
        d = hull_to_hull(states[:, :3], t, v.length, v.width, other)
        if d.min() < least:
            least, closest = float(d.min()), other.name
        touch = _first(d < 0.0, t, states, -d)
        if touch is not None and (contact is None or touch["t"] < contact["t"]):
            contact = {**touch, "vessel": other.name}
    return {"min_traffic_clearance": least, "nearest_vessel": closest,
            "within_safety_distance": bool(least < distance), "traffic_contact": contact}


def unsafe(run: Run) -> str | None:
    """What was unsafe about a sailed run, in words (None: nothing): the first touch of an
    obstacle and where the hull left the area."""
    m = run.metrics
    parts = []
    if m.get("contact"):
        c = m["contact"]
        parts.append(f"the hull touches obstacles[{c['obstacle']}] at t = {c['t']:.1f} s near "
                     f"({c['x']:.2f}, {c['y']:.2f}), {c['depth_m']:.3f} m deep, for "
                     f"{c['duration_s']:.1f} s")
    if m.get("left_area"):
        a = m["left_area"]
        parts.append(f"the hull leaves the area at t = {a['t']:.1f} s near ({a['x']:.2f}, "
                     f"{a['y']:.2f}), by up to {a['depth_m']:.3f} m")
    if m.get("traffic_contact"):
        c = m["traffic_contact"]
        parts.append(f"the hull touches {c['vessel']} at t = {c['t']:.1f} s near "
                     f"({c['x']:.2f}, {c['y']:.2f}), {c['depth_m']:.3f} m deep")
    return "; ".join(parts) or None


