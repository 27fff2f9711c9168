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
* optional quadratic damping (``simulation.quadratic_damping``; the real Kingfisher was
  measured at X_u|u| = 16.9 N s^2/m^2 and N_r|r| = 139 N m s^2, bsb808/pub_usv_modeling);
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
"""

from __future__ import annotations

import math
from concurrent.futures import Executor
from dataclasses import dataclass, field
from functools import lru_cache
from itertools import repeat

import casadi as ca
import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from asvtraj.dynamics import Hydro, earth_to_body, state_derivative
from asvtraj.geometry import hull_area_margin, wrap_angle
from asvtraj.scenario import Environment, Scenario, SimulationSettings
from asvtraj.trajectory import Trajectory
from asvtraj.vessel import Vessel
from asvtraj.world import World

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SimBoat:
    """The simulated boat and its environment."""

    name: str
    hydro: Hydro
    thruster_time_constant: float
    thrust_min: float
    thrust_max: float
    current: tuple[float, float] = (0.0, 0.0)
    wind: tuple[float, float] = (0.0, 0.0)
    # Gusts on top of the wind: (t, east, north) knots of a force (N), linear in between.
    gusts: tuple[tuple[float, float, float], ...] = ()

    def wind_at(self, t: float) -> tuple[float, float]:
        """The wind force (N, east and north) at time ``t``."""
        if not self.gusts:
            return self.wind
        g = np.asarray(self.gusts)
        return (self.wind[0] + float(np.interp(t, g[:, 0], g[:, 1])),
                self.wind[1] + float(np.interp(t, g[:, 0], g[:, 2])))

    @staticmethod
    def of(vessel: Vessel, settings: SimulationSettings, environment: Environment) -> SimBoat:
        base = Hydro.of(vessel)
        if settings.model == "planner":
            return SimBoat("planner", base, 0.0, vessel.thrust_min, vessel.thrust_max,
                           environment.current, environment.wind)
        xa, ya, na = settings.added_mass
        qu, qv, qr = settings.quadratic_damping
        hydro = Hydro(base.m11 + xa, base.m22 + ya, base.m33 + na, base.d11, base.d22,
                      base.d33, base.b, qu, qv, qr)
        return SimBoat("rich", hydro, settings.thruster_time_constant, vessel.thrust_min,
                       vessel.thrust_max, environment.current, environment.wind)

    def as_dict(self) -> dict[str, object]:
        h = self.hydro
        return {"name": self.name, "m11": h.m11, "m22": h.m22, "m33": h.m33,
                "damping": [h.d11, h.d22, h.d33],
                "quadratic_damping": [h.d11_quad, h.d22_quad, h.d33_quad],
                "thruster_time_constant": self.thruster_time_constant,
                "current": list(self.current), "wind": list(self.wind)}


CRAB_SPEED = 0.05  # m/s through the water below which the heading reference is not turned


@dataclass(frozen=True)
class MpcSettings:
    """The tracking controller's settings. Weights follow Bryson's rule: the error (or thrust
    change) one accepts, SI units."""

    horizon_s: float = 3.0
    steps: int = 15  # so the controller re-plans every horizon_s / steps = 0.2 s
    position: float = 0.05  # m
    heading: float = 0.15  # rad, underway (it fades as the plan slows, see Tracker)
    thrust: float = 6.0  # N from the plan's thrust
    thrust_step: float = 6.0  # N from one control period to the next
    current_gain: float = 0.3  # share of a position misprediction blamed on the current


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


def _derivative(boat: SimBoat, s: Array, command: Array, t: float) -> Array:
    """d/dt of [x y psi u_r v_r r F1 F2] (u_r, v_r: velocity relative to the water): the
    planner's equations (:func:`asvtraj.dynamics.state_derivative`) on the boat's own numbers,
    in its current and wind, and first-order thruster lag."""
    wind = boat.wind_at(t)
    env = (boat.current[0], boat.current[1], wind[0], wind[1])
    xdot = state_derivative(boat.hydro, "fossen", s[:6], s[6:], env)
    lag = boat.thruster_time_constant
    df = (0.0, 0.0) if lag <= 0.0 else ((command[0] - s[6]) / lag, (command[1] - s[7]) / lag)
    return np.array([*xdot, *df])


class Tracker:
    """Short-horizon nonlinear MPC that tracks the plan (CasADi + Ipopt, built once per shape).

    Every ``horizon_s / steps`` seconds it solves, from the measured state, a multiple-shooting
    problem over the next ``horizon_s``: the planner's equations (RK4 per step) with an
    estimated current, minimising the distance to the plan's positions, the heading error (its
    weight fading as the plan slows, so that at rest the boat may turn into a current rather
    than be set sideways), and the thrust's departure from the plan's and from the previous
    command, within the thrust limits. The first thrust is applied, plus the plan's own thrust
    change since the solve, until the next solve.

    The current is never measured: whatever part of the position the last solve mispredicted is
    blamed, with ``current_gain``, on a current (an offset-free MPC disturbance estimate), and
    the model's velocities are taken relative to that water.
    """

    def __init__(self, plan: Trajectory, vessel: Vessel, settings: MpcSettings = MpcSettings(),
                 model: str = "fossen", current: tuple[float, float] = (0.0, 0.0),
                 wind: tuple[float, float] = (0.0, 0.0)):
        self.plan, self.vessel, self.settings = plan, vessel, settings
        self.period = settings.horizon_s / settings.steps
        self.nlp = _mpc_solver(Hydro.of(vessel), model, settings.steps, self.period,
                               vessel.thrust_min, vessel.thrust_max)
        self.known = np.array(current, dtype=float)  # what the plan was made for
        self.current = self.known.copy()  # what it knows, then learns
        self.wind = np.array(wind, dtype=float)  # known: the scenario's
        self.next_solve = -math.inf
        self.held = np.zeros(2)
        self.held_ref = np.zeros(2)
        self.predicted: Array | None = None
        self.warm: Array | None = None
        self.solves = 0
        self.failures = 0

    def _references(self, t0: float) -> tuple[Array, Array, Array]:
        """The plan over the horizon: states (its heading turned for the current the tracker
        estimates, see below), thrusts, and the heading weight's fade.

        The plan's velocity through the water (u, v: relative to the current it was planned
        for) is turned into the one that makes the same velocity over ground in the current
        now estimated, and the heading reference turned with it: the boat crabs as the plan
        would have, instead of being set sideways while it holds the planned heading."""
        times = t0 + self.period * np.arange(1, self.settings.steps + 1)
        x, f, _ = self.plan.sample(np.clip(times, self.plan.t_start, self.plan.t_end))
        f[times > self.plan.t_end] = 0.0
        c, s = np.cos(x[:, 2]), np.sin(x[:, 2])
        wx, wy = c * x[:, 3] - s * x[:, 4], s * x[:, 3] + c * x[:, 4]
        shift = self.known - self.current
        nx, ny = wx + shift[0], wy + shift[1]
        planned, needed = np.hypot(wx, wy), np.hypot(nx, ny)
        moving = (planned > CRAB_SPEED) & (needed > CRAB_SPEED)
        x[:, 2] += np.where(moving, wrap_angle(np.arctan2(ny, nx) - np.arctan2(wy, wx)), 0.0)
        fade = np.clip(np.minimum(planned, needed) / 0.2, 0.05, 1.0)
        return x, f, fade

    def command(self, t: float, meas: Array, dt: float) -> Array:
        plan, v, st = self.plan, self.vessel, self.settings
        f_now = plan.sample([min(max(t, plan.t_start), plan.t_end)])[1][0] \
            if t <= plan.t_end else np.zeros(2)
        if t + 1e-9 >= self.next_solve:
            if self.predicted is not None:  # the disturbance estimate
                miss = meas[:2] - self.predicted
                self.current = np.clip(self.current + st.current_gain * miss / self.period,
                                       -1.0, 1.0)
            c, s = math.cos(meas[2]), math.sin(meas[2])
            water = meas.copy()  # velocity through the water = over ground - current
            water[3] -= c * self.current[0] + s * self.current[1]
            water[4] -= -s * self.current[0] + c * self.current[1]
            ref, f_ref, fade = self._references(t)
            params = np.concatenate([water, self.current, self.wind, ref[:, 0], ref[:, 1],
                                     ref[:, 2],
                                     fade, f_ref[:, 0], f_ref[:, 1], self.held,
                                     [1.0 / st.position ** 2, 1.0 / st.heading ** 2,
                                      1.0 / st.thrust ** 2, 1.0 / st.thrust_step ** 2]])
            z0 = self.warm if self.warm is not None else self.nlp.guess(water, f_ref)
            sol = self.nlp.solver(x0=z0, p=params, lbx=self.nlp.lbx, ubx=self.nlp.ubx,
                                  lbg=0.0, ubg=0.0)
            self.solves += 1
            ok = self.nlp.solver.stats().get("success", False)
            z = np.asarray(sol["x"]).ravel()
            if not ok:
                self.failures += 1
            states, thrusts = self.nlp.unpack(z)
            self.held = thrusts[0] if ok or self.warm is None else self.held
            self.held_ref = f_now
            self.predicted = states[1, :2]
            self.warm = self.nlp.shift(z)
            self.next_solve = t + self.period - 1e-9
        return np.clip(self.held + (f_now - self.held_ref), v.thrust_min, v.thrust_max)


@dataclass
class _Mpc:
    solver: ca.Function
    lbx: Array
    ubx: Array
    steps: int

    def unpack(self, z: Array) -> tuple[Array, Array]:
        m = self.steps
        return z[:6 * (m + 1)].reshape(m + 1, 6), z[6 * (m + 1):].reshape(m, 2)

    def shift(self, z: Array) -> Array:
        states, thrusts = self.unpack(z)
        states = np.vstack([states[1:], states[-1:]])
        thrusts = np.vstack([thrusts[1:], thrusts[-1:]])
        return np.concatenate([states.ravel(), thrusts.ravel()])

    def guess(self, x0: Array, f_ref: Array) -> Array:
        return np.concatenate([np.tile(x0, self.steps + 1), f_ref.ravel()])


@lru_cache(maxsize=8)
def _mpc_solver(hydro: Hydro, model: str, steps: int, period: float, thrust_min: float,
                thrust_max: float) -> _Mpc:
    """The tracking NLP (multiple shooting, RK4), built once per shape."""
    m = steps
    xs = ca.SX.sym("X", 6, m + 1)
    us = ca.SX.sym("U", 2, m)
    x0, cur, wind = ca.SX.sym("x0", 6), ca.SX.sym("current", 2), ca.SX.sym("wind", 2)
    rx, ry, rpsi, fade = (ca.SX.sym(n, m) for n in ("rx", "ry", "rpsi", "fade"))
    f1, f2 = ca.SX.sym("f1", m), ca.SX.sym("f2", m)
    held = ca.SX.sym("held", 2)
    w = ca.SX.sym("w", 4)

    def rhs(x, u):
        return ca.vertcat(*state_derivative(hydro, model, [x[i] for i in range(6)],
                                            [u[0], u[1]], [cur[0], cur[1], wind[0], wind[1]]))

    g = [xs[:, 0] - x0]
    cost = 0
    previous = held
    for j in range(m):
        x, u = xs[:, j], us[:, j]
        k1 = rhs(x, u)
        k2 = rhs(x + 0.5 * period * k1, u)
        k3 = rhs(x + 0.5 * period * k2, u)
        k4 = rhs(x + period * k3, u)
        g.append(xs[:, j + 1] - (x + period / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)))
        nxt = xs[:, j + 1]
        cost += w[0] * ((nxt[0] - rx[j]) ** 2 + (nxt[1] - ry[j]) ** 2)
        cost += w[1] * fade[j] * 2.0 * (1.0 - ca.cos(nxt[2] - rpsi[j]))
        cost += w[2] * ((u[0] - f1[j]) ** 2 + (u[1] - f2[j]) ** 2)
        cost += w[3] * ca.sumsqr(u - previous)
        previous = u
    # Pack states knot by knot ([x y psi u v r] per row), then thrusts step by step.
    z = ca.vertcat(*[xs[:, j] for j in range(m + 1)], *[us[:, j] for j in range(m)])
    p = ca.vertcat(x0, cur, wind, rx, ry, rpsi, fade, f1, f2, held, w)
    solver = ca.nlpsol("tracker", "ipopt", {"x": z, "p": p, "f": cost, "g": ca.vertcat(*g)},
                       {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                        "ipopt.max_iter": 60, "ipopt.tol": 1e-6,
                        "ipopt.warm_start_init_point": "yes", "error_on_fail": False})
    n = 6 * (m + 1)
    lbx = np.concatenate([np.full(n, -np.inf), np.full(2 * m, thrust_min)])
    ubx = np.concatenate([np.full(n, np.inf), np.full(2 * m, thrust_max)])
    return _Mpc(solver, lbx, ubx, m)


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
         closed_loop: bool = True, settings_mpc: MpcSettings = MpcSettings(),
         start_error: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Run:
    """Sail ``plan`` on ``boat``, closed loop or replaying the planned thrusts, from the
    plan's first pose displaced by ``start_error`` (x, y m, heading rad), at rest over
    ground."""
    v, settings = scenario.vessel, scenario.simulation
    dt = settings.dt
    steps = int(math.ceil((plan.duration + settings.settle_s) / dt))
    start = plan.segments[0].x[0]
    s = np.concatenate([start[:3] + np.asarray(start_error), [0.0, 0.0, 0.0], [0.0, 0.0]])
    # Relative velocity: the boat starts at rest over ground, so it moves against the water.
    s[3], s[4] = earth_to_body(s[2], -boat.current[0], -boat.current[1])
    known = scenario.environment
    tracker = Tracker(plan, v, settings_mpc, current=known.current, wind=known.wind) \
        if closed_loop else None
    t_all = plan.t_start + dt * np.arange(steps + 1)
    states = np.empty((steps + 1, 6))
    commands = np.empty((steps + 1, 2))
    thrusts = np.empty((steps + 1, 2))

    def measure(state: Array) -> Array:
        over_u, over_v = earth_to_body(state[2], *boat.current)
        return np.array([state[0], state[1], state[2], state[3] + over_u, state[4] + over_v,
                         state[5]])

    for k in range(steps + 1):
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
        if k == steps:
            break
        k1 = _derivative(boat, s, cmd, t)
        k2 = _derivative(boat, s + 0.5 * dt * k1, cmd, t + 0.5 * dt)
        k3 = _derivative(boat, s + 0.5 * dt * k2, cmd, t + 0.5 * dt)
        k4 = _derivative(boat, s + dt * k3, cmd, t + dt)
        s = s + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if boat.thruster_time_constant <= 0.0:
            s[6:] = cmd
    extra = {} if tracker is None else {"controller_solves": tracker.solves,
                                        "controller_failed_solves": tracker.failures}
    return _measure_run("closed_loop" if closed_loop else "open_loop", t_all, states,
                        commands, thrusts, plan, scenario, world, extra)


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
        "collided": bool(min_hull < 0.0 or area.min() < 0.0),
        "contact": contact,  # the first touch of an obstacle: when, where, how deep
        "left_area": _first(area < 0.0, t, states, -area),
        "duration_s": float(t[-1] - t[0]),
        **extra,
    }
    return Run(mode, t, states, commands, thrusts, ref[:, :3], cross, tracking, heading, hull,
               area, metrics)


def run_experiment(plan: Trajectory, scenario: Scenario, world: World,
                   settings_mpc: MpcSettings = MpcSettings()) -> Experiment:
    """Closed-loop tracking and open-loop replay of ``plan`` on the scenario's boat."""
    boat = SimBoat.of(scenario.vessel, scenario.simulation, scenario.environment)
    return Experiment(boat, sail(plan, scenario, world, boat, True, settings_mpc),
                      sail(plan, scenario, world, boat, False, settings_mpc))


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
    return "; ".join(parts) or None


# -- Monte-Carlo trials ---------------------------------------------------------------------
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


def draw_trials(count: int, seed: int, duration: float) -> list[Trial]:
    """``count`` trials of a plan lasting ``duration`` s, each from its own stream of the
    seed (so trial k is the same whatever the count)."""
    def polar(rng: np.random.Generator, most: float) -> tuple[float, float]:
        size, angle = rng.uniform(0.0, most), rng.uniform(-math.pi, math.pi)
        return (size * math.cos(angle), size * math.sin(angle))

    trials = []
    for k, stream in enumerate(np.random.SeedSequence(seed).spawn(count)):
        rng = np.random.default_rng(stream)
        current, wind = polar(rng, TRIAL_CURRENT), polar(rng, TRIAL_WIND)
        times = np.arange(0.0, duration + 2 * GUST_PERIOD, GUST_PERIOD)
        gusts = tuple((float(t), *map(float, rng.normal(0.0, TRIAL_GUST, 2))) for t in times)
        trials.append(Trial(
            k, current, wind, gusts, float(rng.uniform(1 - TRIAL_MASS, 1 + TRIAL_MASS)),
            tuple(float(f) for f in rng.uniform(1 - TRIAL_DAMPING, 1 + TRIAL_DAMPING, 3)),
            (float(rng.normal(0, TRIAL_POSITION)), float(rng.normal(0, TRIAL_POSITION)),
             float(rng.normal(0, TRIAL_HEADING)))))
    return trials


@dataclass(frozen=True)
class TrialRun:
    """What became of one trial: its row of trials.csv and its path (for the envelope)."""

    row: dict[str, object]
    path: Array  # (n, 3) x, y, psi, subsampled
    unsafe: str | None
    t: Array  # (n,) s, the times of ``path``
    cross_track: Array  # (n,) m, the distance from the planned path there


def sail_trial(plan: Trajectory, scenario: Scenario, world: World, trial: Trial) -> TrialRun:
    """Sail ``plan`` closed loop on the scenario's boat as ``trial`` perturbs it (a worker's
    task: every argument pickles)."""
    base = SimBoat.of(scenario.vessel, scenario.simulation, scenario.environment)
    run = sail(plan, scenario, world, trial.boat(base), True, start_error=trial.start_error)
    m = run.metrics
    row = {**trial.row(), "max_cross_track": m["max_cross_track"],
           "max_along_track_error": m["max_along_track_error"],
           "final_error": m["final_position_error"],
           "min_hull_clearance": m["min_hull_clearance"],
           "min_area_margin": m["min_area_margin"], "collided": m["collided"]}
    step = max(1, len(run.t) // 600)
    return TrialRun(row, run.state[::step, :3].copy(), unsafe(run), run.t[::step].copy(),
                    run.cross_track[::step].copy())


def _spread(values: list[float]) -> dict[str, float | None]:
    finite = [v for v in values if v is not None and math.isfinite(v)]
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
                           if r.unsafe]}


def run_trials(plan: Trajectory, scenario: Scenario, world: World, count: int, seed: int,
               executor: Executor | None = None) -> Trials:
    """``count`` Monte-Carlo trials of ``plan`` (:func:`draw_trials` from ``seed``), on the
    processes of ``executor`` when given: the trials are independent."""
    draws = draw_trials(count, seed, plan.duration)
    if executor is None:
        runs = [sail_trial(plan, scenario, world, t) for t in draws]
    else:
        runs = list(executor.map(sail_trial, repeat(plan), repeat(scenario), repeat(world),
                                 draws))
    return Trials(seed, tuple(runs))
