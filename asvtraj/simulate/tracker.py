"""The tracking controller: a short-horizon nonlinear MPC on the planner's own equations that
measures only what a boat can (position, heading, velocity over ground, yaw rate) and
learns the current from its own mispredictions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.dynamics import Hydro, state_derivative
from asvtraj.backend.trajectory import Trajectory
from asvtraj.geometry.shapes import arc_lengths, wrap_angle
from asvtraj.scenario.vessel import Vessel

Array = NDArray[np.float64]

CRAB_SPEED = 0.05  # m/s through the water below which the heading reference is not turned
# How far (m along the path) the boat may fall behind the plan's schedule before the
# reference waits for it (see Tracker): well above the along-track error of a boat that
# keeps up (a few cm), well below a corner cut.
SCHEDULE_LEAD = 0.5
SCHEDULE_DT = 0.05  # s between the plan samples the boat's progress is measured on
PACE_MIN, PACE_GAIN = 0.3, 0.3  # a late boat's reference pace: its floor, its filter gain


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


DEFAULT_MPC = MpcSettings()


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

    A boat that cannot keep the schedule (a current or drag stronger than the plan's thrust
    reserve covers) is not chased along it: a time-indexed reference running ahead of a slow
    boat pulls it across the inside of every bend, into whatever the corridor kept it from.
    The reference is read at the tracker's own plan clock, which runs with time but waits
    while the boat is more than :data:`SCHEDULE_LEAD` metres behind along the path; the boat
    then sails the planned path late (``slip_s``) instead of cutting it.
    """

    def __init__(self, plan: Trajectory, vessel: Vessel, settings: MpcSettings = DEFAULT_MPC,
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
        self.max_slip_s = 0.0
        self.follow(plan, plan.t_start)

    def follow(self, plan: Trajectory, t: float) -> None:
        """Track ``plan`` from ``t`` on (a re-plan's: its clock at ``t``, the boat's progress
        along it from its start); the current estimate and the warm start are kept."""
        self.plan = plan
        self.clock = max(t, plan.t_start)  # s, the plan time the reference is read at
        self.slip_s = 0.0  # s the clock is behind time (the boat's lateness)
        self._arc_t = np.append(np.arange(plan.t_start, plan.t_end, SCHEDULE_DT), plan.t_end)
        self._arc_xy = plan.sample(self._arc_t)[0][:, :2]
        self._arc_s = arc_lengths(self._arc_xy)
        self._progress = float(np.interp(self.clock, self._arc_t, self._arc_s))
        self.pace = 1.0  # the share of the plan's speed the reference horizon runs at
        self._seen: tuple[float, float] | None = None  # (t, progress) at the last solve

    @property
    def late(self) -> bool:
        """Whether the boat is still on its way on a plan clock that has fallen behind."""
        return self.clock < self.plan.t_end - 1e-9 and self.slip_s > 0.0

    def _advance_clock(self, t: float, xy: Array) -> None:
        """Move the plan clock to ``t`` unless the boat is more than SCHEDULE_LEAD behind:
        then to where the plan is SCHEDULE_LEAD ahead of the boat (never backwards)."""
        arc, now = self._arc_s, float(np.interp(min(t, self.plan.t_end), self._arc_t,
                                                self._arc_s))
        # The boat's progress: the nearest plan sample in a window ahead of the last, so that
        # a path that passes near itself cannot make it jump.
        window = (arc >= self._progress - SCHEDULE_LEAD) & \
            (arc <= min(now, self._progress + 2.0) + SCHEDULE_LEAD)
        if window.any():
            k = np.flatnonzero(window)
            near = k[np.argmin(np.hypot(*(self._arc_xy[k] - xy).T))]
            self._progress = max(self._progress, float(arc[near]))
        target = self._progress + SCHEDULE_LEAD
        waits = target < now
        held = float(self._arc_t[np.searchsorted(arc, target)]) if waits else t
        self.clock = max(self.clock, min(t, held))
        self.slip_s = t - self.clock
        self.max_slip_s = max(self.max_slip_s, self.slip_s)
        # A late boat's horizon runs at the pace it is making good, so that the reference
        # ahead does not pull it off the path for speed it does not have.
        pace = 1.0
        if waits and self._seen is not None and t > self._seen[0]:
            made = (self._progress - self._seen[1]) / (t - self._seen[0])
            ahead = min(self.clock + 1.0, self.plan.t_end)
            planned = (np.interp(ahead, self._arc_t, arc) - np.interp(self.clock, self._arc_t,
                                                                      arc)) / 1.0
            pace = float(np.clip(made / planned, PACE_MIN, 1.0)) if planned > 1e-6 else 1.0
        self.pace += PACE_GAIN * (pace - self.pace)
        self._seen = (t, self._progress)

    def _references(self, t0: float, pace: float = 1.0) -> tuple[Array, Array, Array]:
        """The plan over the horizon: states (its heading turned for the current the tracker
        estimates, see below), thrusts, and the heading weight's fade.

        The plan's velocity through the water (u, v: relative to the current it was planned
        for) is turned into the one that makes the same velocity over ground in the current
        now estimated, and the heading reference turned with it: the boat crabs as the plan
        would have, instead of being set sideways while it holds the planned heading."""
        times = t0 + pace * self.period * np.arange(1, self.settings.steps + 1)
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
        solving = t + 1e-9 >= self.next_solve
        if solving:
            self._advance_clock(t, meas[:2])
        at = t - self.slip_s  # the plan time now on the tracker's clock
        f_now = plan.sample([min(max(at, plan.t_start), plan.t_end)])[1][0] \
            if at <= plan.t_end else np.zeros(2)
        if solving:
            if self.predicted is not None:  # the disturbance estimate
                miss = meas[:2] - self.predicted
                self.current = np.clip(self.current + st.current_gain * miss / self.period,
                                       -1.0, 1.0)
            c, s = math.cos(meas[2]), math.sin(meas[2])
            water = meas.copy()  # velocity through the water = over ground - current
            water[3] -= c * self.current[0] + s * self.current[1]
            water[4] -= -s * self.current[0] + c * self.current[1]
            ref, f_ref, fade = self._references(at, self.pace)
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


RK4_SAFE = 2.0  # |h lambda| kept below this (RK4's real stability bound is 2.78)
# The speeds at which the damping's slope is taken for the stiffness: m/s, m/s, rad/s.
STIFF_AT = (2.0, 1.0, 0.25)


def _stiffness(hydro: Hydro) -> float:
    """The largest rate (1/s) at which the damping pulls a speed back, d(D(nu) nu)/d nu over
    the mass, at the speeds of :data:`STIFF_AT`: what an explicit step must resolve."""
    u, v, r = STIFF_AT
    return max((hydro.d11 + 2.0 * hydro.d11_quad * u) / hydro.m11,
               (hydro.d22 + 2.0 * hydro.d22_quad * v) / hydro.m22,
               (hydro.d33 + 2.0 * hydro.d33_quad * r) / hydro.m33)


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

    def rhs(x: ca.SX, u: ca.SX) -> ca.SX:
        return ca.vertcat(*state_derivative(hydro, model, [x[i] for i in range(6)],
                                            [u[0], u[1]], [cur[0], cur[1], wind[0], wind[1]]))

    def step(x: ca.SX, u: ca.SX, h: float) -> ca.SX:
        k1 = rhs(x, u)
        k2 = rhs(x + 0.5 * h * k1, u)
        k3 = rhs(x + 0.5 * h * k2, u)
        k4 = rhs(x + h * k3, u)
        return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

    # Explicit RK4 is stable for h lambda within -2.78: a boat whose quadratic drag makes its
    # yaw stiff (the Kingfisher's N_r|r| = 139 on Iz = 2.8: lambda ~ 30 /s at its top yaw
    # rate) takes several sub-steps per control period.
    substeps = max(1, math.ceil(period * _stiffness(hydro) / RK4_SAFE))
    g = [xs[:, 0] - x0]
    cost: float | ca.SX = 0
    previous = held
    for j in range(m):
        x, u = xs[:, j], us[:, j]
        nxt = x
        for _ in range(substeps):
            nxt = step(nxt, u, period / substeps)
        g.append(xs[:, j + 1] - nxt)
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
