"""Trapezoidal direct collocation of the segments, solved by Ipopt through CasADi.

The paper's back-end (Sec. IV, Algorithm 2), after Betts (2010, Sec. 4.6) and Kelly (2017):

* **What** (:class:`SegmentSpec`, :class:`RouteSpec`): plain data -- the route, one corridor per
  segment, the limits, the objective, the time weight lambda.
* **How** (:func:`_build`, memoised per problem *shape*): each segment has N intervals and N + 1
  knots; the decision variables are the state x_k = [x y psi u v r] and the thrusts
  F_k = [F1 F2] at every knot, and the segment time t_i in (0, T]. Consecutive segments share
  their junction knot, so states, thrusts and therefore accelerations (nu_dot = f(x, F)) are
  continuous across junctions, as the paper requires; the paper keeps nu_dot as extra state,
  we compute it from the dynamics at each knot, which is equivalent and keeps the NLP small.
  The dynamics enter as trapezoidal defects

      x_{k+1} - x_k - (h / 2) (f(x_k, F_k) + f(x_{k+1}, F_{k+1})) = 0,   h = t_i / N.

  Objectives, by the trapezoid rule over the knots (weights h/2, h, ..., h, h/2):

      min_control:      integral (tau_u^2 + tau_r^2) dt + lambda_1 t_i^3 / 3
      min_acceleration: integral (u_dot^2 + v_dot^2 + r_dot^2) dt + lambda_2 t_i^3 / 3

  (the paper's integrands; integral_0^t lambda s^2 ds = lambda t^3 / 3). Bounds: u, v, r
  (``limits``), optional accelerations, thrust per thruster, the corridor on the centre at
  every knot, the whole hull inside the area (its four corners), the waypoint position at
  each segment's end, and the full goal state (position, heading modulo 2 pi, at rest with
  zero thrust) at the last knot. The heading is never wrapped inside the NLP. A berth leg
  (:mod:`asvtraj.berth`) adds heading bounds and, along a turned obstacle, a turned strip
  for the centre (its axis enters as parameters, so the NLP is still built once).

Everything that changes between segments and runs (start state, waypoint, corridor, area,
limits, goal) enters through Ipopt's variable and constraint bounds, and lambda through a
parameter, so one NLP is built per shape (hydrodynamics, model, objective, N, number of
segments) and reused for every segment and run in the process.

Modes: ``sequential`` is the paper's Algorithm 2 (each segment from the previous one's end
state, greedy); ``joint`` optimises all segments in one NLP, warm-started from the sequential
answer, so its cost can only be lower.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from functools import lru_cache
from types import MappingProxyType

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.dynamics import Hydro, dynamics_function
from asvtraj.errors import Status
from asvtraj.geometry import Box, Strip
from asvtraj.scenario import Limits
from asvtraj.tolerances import HULL_AREA_ALLOWANCE
from asvtraj.trajectory import SegmentTrajectory, Trajectory
from asvtraj.vessel import Vessel

DEFAULT_INTERVALS = 40
# Time weights lambda, fitted so that paper_fixed.yaml (sequential, fossen) takes the paper's
# total times: 49.21 s (min_control) and 48.12 s (min_acceleration). Recompute with
# `python -m asvtraj.calibration`; see asvtraj/calibration.py.
DEFAULT_TIME_WEIGHT = {"min_control": 0.791188, "min_acceleration": 3.35627e-05}
MIN_SEGMENT_TIME = 0.05  # s
CRUISE_SHARE = 0.3  # initial guess: sail at this share of the surge limit
SHORT_LEG = 1.0  # hull lengths: a shorter leg is solved with the one before it
_CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
IPOPT_OPTIONS: Mapping[str, object] = MappingProxyType({
    "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
    "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-5, "ipopt.acceptable_iter": 10,
    "ipopt.mu_strategy": "adaptive", "ipopt.max_wall_time": 60.0, "error_on_fail": False,
    # MUMPS' default column permutation (MC64) makes hard segments pathological: once Ipopt
    # regularises the KKT matrix heavily, the permuted factorisation runs out of workspace and
    # every later one allocates many times the memory (seconds per solve). Without it the
    # answers agree to 1e-8, and the slowest of 302 segment solves collected from random maps
    # fell from 13.4 s to 1.3 s (all 302: 77 s to 33 s); bench/backend.py measures it.
    "ipopt.mumps_permuting_scaling": 0,
})

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RouteSpec:
    """What the back-end is asked: sail ``points`` (start, waypoints..., goal) in order."""

    points: Array  # (S + 1, 2)
    corridors: tuple[Box, ...]  # S
    area: Box
    start_heading: float
    goal_heading: float
    limits: Limits
    vessel: Vessel
    model: str = "fossen"
    objective: str = "min_control"
    time_weight: float | None = None
    intervals: int = DEFAULT_INTERVALS
    # A berth leg (asvtraj.berth) holds its segment's heading within this much (rad) of the
    # start's (first segment) or the goal's (last segment); None: the heading is free.
    departure_heading_tol: float | None = None
    arrival_heading_tol: float | None = None
    # Per segment, a turned strip the centre must also keep to (a berth leg along a turned
    # obstacle, asvtraj.berth); empty or None: the corridor alone.
    lanes: tuple[Strip | None, ...] = ()

    @property
    def segments(self) -> int:
        return len(self.points) - 1

    @property
    def weight(self) -> float:
        return DEFAULT_TIME_WEIGHT[self.objective] if self.time_weight is None \
            else self.time_weight


@dataclass(frozen=True)
class SegmentSolution:
    """How one segment's (or, in joint mode, the whole route's) solve went."""

    index: int  # segment number from 1 (0: the joint NLP)
    status: Status  # ok or infeasible
    solver_status: str  # Ipopt's return status
    iterations: int
    solve_s: float
    attempts: int
    cost: float


@dataclass(frozen=True)
class BackEnd:
    """The back-end's answer: the trajectory, the objective value, and how the solves went."""

    mode: str
    objective: str
    model: str
    time_weight: float
    intervals: int
    trajectory: Trajectory
    cost: float
    solves: tuple[SegmentSolution, ...]
    build_s: float
    solve_s: float
    fallback: str | None = None  # why a sequential request was answered jointly


@dataclass(frozen=True)
class Violation:
    """The worst-violated constraint group of a failed solve."""

    group: str
    knot: int
    amount: float

    def describe(self) -> str:
        return f"{self.group} at knot {self.knot} (violated by {self.amount:.3g})"


class SolveFailed(Exception):
    """Raised by the solvers; the pipeline turns it into PlanningFailed."""

    def __init__(self, status: Status, segment: int, reason: str):
        super().__init__(reason)
        self.status, self.segment, self.reason = Status(status), segment, reason


# --------------------------------------------------------------------------------------------
# The NLP, built once per shape
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Shape:
    hydro: Hydro
    model: str
    objective: str
    intervals: int
    segments: int
    hull: tuple[float, float]  # length, width
    accel_bounds: bool
    lanes: bool = False  # rows for turned strips (and their angles as parameters)


@dataclass
class _Nlp:
    shape: _Shape
    solver: ca.Function
    x_scale: Array  # (6,)
    f_scale: Array  # (2,)
    t_scale: float
    functions: ca.Function  # (z, lambda) -> (f, g), for diagnosis and tests
    groups: list[tuple[str, int, int, int]] = field(default_factory=list)  # name, first row,
    # end row, rows per knot
    build_s: float = 0.0

    @property
    def knots(self) -> int:
        return self.shape.segments * self.shape.intervals + 1

    def pack(self, X: Array, F: Array, T: Array) -> Array:  # noqa: N803
        return np.concatenate([(X / self.x_scale).ravel(), (F / self.f_scale).ravel(),
                               np.asarray(T, float) / self.t_scale])

    def unpack(self, z: Array) -> tuple[Array, Array, Array]:
        K, S = self.knots, self.shape.segments  # noqa: N806
        X = z[:6 * K].reshape(K, 6) * self.x_scale  # noqa: N806
        F = z[6 * K:8 * K].reshape(K, 2) * self.f_scale  # noqa: N806
        T = z[8 * K:8 * K + S] * self.t_scale  # noqa: N806
        return X, F, T


def _scales(vessel: Vessel, area: Box) -> tuple[Array, Array, float]:
    size = max(area.width, area.height, 1.0)
    return (np.array([size / 2, size / 2, math.pi, 1.0, 1.0, 1.0]),
            np.full(2, max(abs(vessel.thrust_min), vessel.thrust_max)), 10.0)


@lru_cache(maxsize=32)
def _build(shape: _Shape, x_scale: tuple[float, ...], f_scale: tuple[float, ...],
           t_scale: float) -> _Nlp:
    """Transcribe one problem shape into an Ipopt solver (memoised: pure in its arguments)."""
    started = time.perf_counter()
    h, N, S = shape.hydro, shape.intervals, shape.segments  # noqa: N806
    K = S * N + 1  # noqa: N806
    xs, fs = np.array(x_scale), np.array(f_scale)
    Z = ca.SX.sym("z", 8 * K + S)  # noqa: N806
    X = ca.reshape(Z[:6 * K], 6, K).T * ca.repmat(ca.DM(xs).T, K, 1)  # noqa: N806
    F = ca.reshape(Z[6 * K:8 * K], 2, K).T * ca.repmat(ca.DM(fs).T, K, 1)  # noqa: N806
    T = Z[8 * K:] * t_scale  # noqa: N806
    # Parameters: lambda, then (with lanes) cos and sin of each segment's strip angle.
    params = ca.SX.sym("p", 1 + (2 * S if shape.lanes else 0))
    lam = params[0]
    dyn = dynamics_function(h, shape.model)

    xdot, nu_dot, tau = [], [], []
    for k in range(K):
        fk, ak, tk = dyn(X[k, :].T, F[k, :].T)
        xdot.append(fk)
        nu_dot.append(ak)
        tau.append(tk)

    g, groups = [], []

    def group(name: str, rows: list[ca.SX], per: int) -> None:
        start = sum(int(r.numel()) for r in g)
        g.extend(rows)
        groups.append((name, start, start + sum(int(r.numel()) for r in rows), per))

    defects = []
    for s in range(S):
        dt = T[s] / N
        for j in range(N):
            k = s * N + j
            d = X[k + 1, :].T - X[k, :].T - 0.5 * dt * (xdot[k] + xdot[k + 1])
            defects.append(d / ca.DM(xs))
    group("dynamics defect", defects, 6)
    # Between knots the states follow the trapezoid's quadratic (asvtraj.trajectory). A
    # quadratic on an interval lies in the convex hull of its three Bezier control points:
    # the two knot values and P1 = x_k + (h / 2) f_k (= x_{k+1} - (h / 2) f_{k+1} once the
    # defect holds). Holding P1 to the corridor and the speed limits, as the knots are held,
    # keeps the whole interpolated trajectory inside them, not just its knots.
    between = []
    for s in range(S):
        dt = T[s] / N
        for j in range(N):
            k = s * N + j
            p1 = X[k, :].T + 0.5 * dt * xdot[k]
            between.append(ca.vertcat(p1[0], p1[1], p1[3], p1[4], p1[5]))
    group("bound between knots", between, 5)
    length, width = shape.hull
    corners = [(sx * length / 2, sy * width / 2) for sx in (1, -1) for sy in (1, -1)]

    def hull_rows(x, y, psi) -> ca.SX:
        c, s_ = ca.cos(psi), ca.sin(psi)
        return ca.vertcat(*[v for cx, cy in corners
                            for v in (x + c * cx - s_ * cy, y + s_ * cx + c * cy)])

    # The hull's corners are not polynomial in time, so no control-point argument bounds them
    # between knots; they are held at the knots against an area shrunk by
    # HULL_AREA_ALLOWANCE, which covers their bulge between knots in practice, and the
    # verification samples them densely (a plan that still pokes out is not a success).
    group("hull inside the area", [hull_rows(X[k, 0], X[k, 1], X[k, 2]) for k in range(K)], 8)
    if shape.accel_bounds:
        group("acceleration bound", nu_dot, 3)
    if shape.lanes:
        # Each segment's knots and middle control points on the strip's two axes (linear in
        # x, y, so the strip holds between knots as the corridor does).
        rows = []
        for s in range(S):
            c, sn = params[1 + 2 * s], params[2 + 2 * s]
            dt = T[s] / N
            points = [(X[s * N + j, 0], X[s * N + j, 1]) for j in range(N + 1)]
            points += [(X[s * N + j, 0] + 0.5 * dt * xdot[s * N + j][0],
                        X[s * N + j, 1] + 0.5 * dt * xdot[s * N + j][1]) for j in range(N)]
            rows += [ca.vertcat(c * x + sn * y, -sn * x + c * y) for x, y in points]
        group("berth lane", rows, 2)

    weights = np.ones(N + 1)
    weights[[0, -1]] = 0.5
    cost = 0
    for s in range(S):
        dt = T[s] / N
        integral = 0
        for j in range(N + 1):
            k = s * N + j
            if shape.objective == "min_control":
                running = tau[k][0] ** 2 + tau[k][1] ** 2
            else:
                running = ca.sumsqr(nu_dot[k])
            integral += weights[j] * running
        cost += dt * integral + lam * T[s] ** 3 / 3.0
    nlp = {"x": Z, "p": params, "f": cost, "g": ca.vertcat(*g)}
    # Of 302 solves collected from random maps, single segments that converged took at most
    # 193 iterations (99th percentile 116) and multi-segment ones at most 155; past these
    # limits a solve is cheaper to give up on (the caller falls back on a joint solve, or
    # on a warm start from the other objective, asvtraj.pipeline).
    options = {**IPOPT_OPTIONS, "ipopt.max_iter": 200 if S == 1 else 400}
    solver = ca.nlpsol("segments", "ipopt", nlp, options)
    functions = ca.Function("nlp_fg", [Z, params], [cost, nlp["g"]], ["z", "p"], ["f", "g"])
    return _Nlp(shape=shape, solver=solver, x_scale=xs, f_scale=fs, t_scale=t_scale,
                functions=functions, groups=groups, build_s=time.perf_counter() - started)


def _nlp_for(spec: RouteSpec, segments: int) -> tuple[_Nlp, float]:
    """The (possibly cached) NLP for ``segments`` segments of ``spec`` and its build time
    in this call (0 when it came from the cache)."""
    lim = spec.limits
    accel = any(a is not None for a in (lim.surge_accel, lim.sway_accel, lim.yaw_accel))
    shape = _Shape(Hydro.of(spec.vessel), spec.model, spec.objective, spec.intervals, segments,
                   (spec.vessel.length, spec.vessel.width), accel,
                   any(lane is not None for lane in spec.lanes))
    xs, fs, ts = _scales(spec.vessel, spec.area)
    before = _build.cache_info().misses
    nlp = _build(shape, tuple(xs), tuple(fs), ts)
    return nlp, (nlp.build_s if _build.cache_info().misses > before else 0.0)


# --------------------------------------------------------------------------------------------
# Bounds, guesses, solving
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Ends:
    """Fixed values of one NLP: the first knot, the junction/segment-end positions, the goal."""

    start_state: Array  # (6,)
    start_thrust: Array  # (2,)
    ends: Array  # (S, 2): position at each segment's last knot
    goal_heading: float | None  # unwrapped; None if the last segment is not the route's last
    corridors: tuple[Box, ...]
    headings: tuple[tuple[float, float] | None, ...] = ()  # per segment: heading bounds
    lanes: tuple[Strip | None, ...] = ()  # per segment: turned strips


def _bounds(nlp: _Nlp, spec: RouteSpec, e: _Ends) -> tuple[Array, ...]:
    N, S, K = nlp.shape.intervals, nlp.shape.segments, nlp.knots  # noqa: N806
    lim, v = spec.limits, spec.vessel
    lo_x = np.tile([-np.inf, -np.inf, -np.inf, lim.surge[0], lim.sway[0], lim.yaw_rate[0]],
                   (K, 1))
    hi_x = np.tile([np.inf, np.inf, np.inf, lim.surge[1], lim.sway[1], lim.yaw_rate[1]], (K, 1))
    for s, box in enumerate(e.corridors):
        ks = slice(s * N, (s + 1) * N + 1)
        lo_x[ks, 0] = np.maximum(lo_x[ks, 0], box.x_min)
        hi_x[ks, 0] = np.minimum(hi_x[ks, 0], box.x_max)
        lo_x[ks, 1] = np.maximum(lo_x[ks, 1], box.y_min)
        hi_x[ks, 1] = np.minimum(hi_x[ks, 1], box.y_max)
    for s, bounds in enumerate(e.headings):
        if bounds is not None:
            ks = slice(s * N, (s + 1) * N + 1)
            lo_x[ks, 2], hi_x[ks, 2] = bounds
    lo_f = np.full((K, 2), v.thrust_min)
    hi_f = np.full((K, 2), v.thrust_max)
    lo_x[0] = hi_x[0] = e.start_state
    lo_f[0] = hi_f[0] = e.start_thrust
    for s in range(S):
        k = (s + 1) * N
        lo_x[k, :2] = hi_x[k, :2] = e.ends[s]
    if e.goal_heading is not None:
        lo_x[-1, 2] = hi_x[-1, 2] = e.goal_heading
        lo_x[-1, 3:] = hi_x[-1, 3:] = 0.0
        lo_f[-1] = hi_f[-1] = 0.0
    lo_t = np.full(S, MIN_SEGMENT_TIME)
    hi_t = np.full(S, lim.segment_time_max)
    lbx = nlp.pack(lo_x, lo_f, lo_t)
    ubx = nlp.pack(hi_x, hi_f, hi_t)
    # Constraint rows: defects (= 0), bounds between knots, hull corners (inside the area),
    # accelerations.
    a = spec.area
    lbg, ubg = [np.zeros(6 * S * N)], [np.zeros(6 * S * N)]
    for box in e.corridors:
        lo = [box.x_min, box.y_min, lim.surge[0], lim.sway[0], lim.yaw_rate[0]]
        hi = [box.x_max, box.y_max, lim.surge[1], lim.sway[1], lim.yaw_rate[1]]
        lbg.append(np.tile(lo, N))
        ubg.append(np.tile(hi, N))
    a = a.shrunk(HULL_AREA_ALLOWANCE)
    lbg.append(np.tile([a.x_min, a.y_min], 4 * K))
    ubg.append(np.tile([a.x_max, a.y_max], 4 * K))
    if nlp.shape.accel_bounds:
        big = 1e19
        pairs = [lim.surge_accel, lim.sway_accel, lim.yaw_accel]
        lo = [p[0] if p else -big for p in pairs]
        hi = [p[1] if p else big for p in pairs]
        lbg.append(np.tile(lo, K))
        ubg.append(np.tile(hi, K))
    if nlp.shape.lanes:
        for s in range(S):
            lane = e.lanes[s] if s < len(e.lanes) else None
            lo = [-np.inf, -np.inf] if lane is None else [lane.along[0], lane.across[0]]
            hi = [np.inf, np.inf] if lane is None else [lane.along[1], lane.across[1]]
            lbg.append(np.tile(lo, 2 * N + 1))
            ubg.append(np.tile(hi, 2 * N + 1))
    return lbx, ubx, np.concatenate(lbg), np.concatenate(ubg)


def _parameters(nlp: _Nlp, spec: RouteSpec, e: _Ends) -> Array:
    """The NLP's parameter vector: lambda, and each segment's strip axis (with lanes)."""
    out = [spec.weight]
    if nlp.shape.lanes:
        for s in range(nlp.shape.segments):
            lane = e.lanes[s] if s < len(e.lanes) else None
            out += [1.0, 0.0] if lane is None else list(lane.axes[0])
    return np.array(out)


def _unwrap_near(angle: float, reference: float) -> float:
    return angle + 2.0 * math.pi * round((reference - angle) / (2.0 * math.pi))


def _straight_guess(nlp: _Nlp, spec: RouteSpec, e: _Ends, speed_share: float) -> Array:
    """Straight lines at cruise speed along each segment (the initial guess)."""
    N, S = nlp.shape.intervals, nlp.shape.segments  # noqa: N806
    v, lim = spec.vessel, spec.limits
    cruise = max(0.05, speed_share * lim.surge[1])
    X = np.zeros((nlp.knots, 6))  # noqa: N806
    F = np.zeros((nlp.knots, 2))  # noqa: N806
    T = np.zeros(S)  # noqa: N806
    here = e.start_state[:2]
    heading = float(e.start_state[2])
    X[0] = e.start_state
    F[0] = e.start_thrust
    for s in range(S):
        end = e.ends[s]
        d = end - here
        dist = float(np.hypot(*d))
        if dist > 1e-9:
            heading = _unwrap_near(math.atan2(d[1], d[0]), heading)
        surge = lim.surge[1]
        held = e.headings[s] if s < len(e.headings) else None
        if held is not None:  # a berth leg: the held heading (astern if the leg is behind it)
            heading = 0.5 * (held[0] + held[1])
            if dist > 1e-9 and d @ (math.cos(heading), math.sin(heading)) < 0.0:
                surge = lim.surge[0]
        speed = max(0.05, min(cruise, abs(surge)))
        T[s] = float(np.clip(dist / speed + 1.0, 1.0, lim.segment_time_max))
        for j in range(1, N + 1):
            w = j / N
            X[s * N + j, :2] = here + w * d
            X[s * N + j, 2] = heading
            X[s * N + j, 3] = math.copysign(min(dist / T[s], abs(surge)), surge)
            F[s * N + j] = 0.5 * v.damping[0] * X[s * N + j, 3]
        here = end
    if e.goal_heading is not None:
        X[-1, 2] = e.goal_heading
        X[-1, 3:] = 0.0
        F[-1] = 0.0
    return nlp.pack(X, F, T)


def _worst_violation(nlp: _Nlp, z: Array, g: Array, lbx: Array, ubx: Array, lbg: Array,
                     ubg: Array) -> Violation:
    """The most violated constraint group at ``z`` (constraints scaled as Ipopt sees them)."""
    best = Violation("none", 0, 0.0)
    viol_g = np.maximum(lbg - g, 0.0) + np.maximum(g - ubg, 0.0)
    for name, start, end, per in nlp.groups:
        if end > start:
            i = int(np.argmax(viol_g[start:end]))
            if viol_g[start + i] > best.amount:
                best = Violation(name, i // per, float(viol_g[start + i]))
    viol_x = np.maximum(lbx - z, 0.0) + np.maximum(z - ubx, 0.0)
    K = nlp.knots  # noqa: N806
    names = {0: "corridor (x)", 1: "corridor (y)", 2: "heading", 3: "surge bound",
             4: "sway bound", 5: "yaw-rate bound"}
    i = int(np.argmax(viol_x))
    if viol_x[i] > best.amount:
        if i < 6 * K:
            best = Violation(names[i % 6], i // 6, float(viol_x[i]))
        elif i < 8 * K:
            best = Violation("thrust limit", (i - 6 * K) // 2, float(viol_x[i]))
        else:
            best = Violation("segment time", i - 8 * K, float(viol_x[i]))
    return best


def _solve(nlp: _Nlp, spec: RouteSpec, e: _Ends, guesses: list[Array], label: int,
           give_up_on: tuple[str, ...] = ()) -> tuple[Array, SegmentSolution]:
    """Solve from each guess in turn until one converges; a status in ``give_up_on`` ends
    the attempts at once (another guess cannot cure it)."""
    lbx, ubx, lbg, ubg = _bounds(nlp, spec, e)
    started = time.perf_counter()
    iterations, status, last, tried = 0, "not run", None, 0
    for attempt, z0 in enumerate(guesses, start=1):
        tried = attempt
        z0 = np.clip(z0, lbx, ubx)
        sol = nlp.solver(x0=z0, p=_parameters(nlp, spec, e), lbx=lbx, ubx=ubx, lbg=lbg,
                         ubg=ubg)
        stats = nlp.solver.stats()
        status = stats.get("return_status", "unknown")
        iterations += int(stats.get("iter_count", 0))
        z = np.asarray(sol["x"]).ravel()
        last = (z, np.asarray(sol["g"]).ravel())
        if status in _CONVERGED:
            return z, SegmentSolution(label, Status.OK, status, iterations,
                                      time.perf_counter() - started, attempt,
                                      float(sol["f"]))
        if status in give_up_on:
            break
    z, g = last
    worst = _worst_violation(nlp, z, g, lbx, ubx, lbg, ubg)
    raise SolveFailed(
        Status.INFEASIBLE, label,
        f"Ipopt ended with {status} after {tried} initial guess{'es' if tried > 1 else ''} "
        f"and {iterations} iterations; the most violated constraint group is "
        f"{worst.describe()}")


def _guesses(nlp: _Nlp, spec: RouteSpec, e: _Ends, warm: Array | None = None) -> list[Array]:
    guesses = [] if warm is None else [warm]
    guesses += [_straight_guess(nlp, spec, e, CRUISE_SHARE),
                _straight_guess(nlp, spec, e, 0.5 * CRUISE_SHARE)]
    return guesses


def _segment_trajectory(nlp: _Nlp, spec: RouteSpec, X: Array, F: Array, T: Array,  # noqa: N803
                        t0: float) -> list[SegmentTrajectory]:
    dyn = dynamics_function(nlp.shape.hydro, nlp.shape.model)
    N = nlp.shape.intervals  # noqa: N806
    out = []
    for s, duration in enumerate(T):
        ks = slice(s * N, (s + 1) * N + 1)
        xs, fs = X[ks], F[ks]
        xdot, _, tau = dyn(xs.T, fs.T)
        out.append(SegmentTrajectory(t=t0 + np.linspace(0.0, duration, N + 1), x=xs.copy(),
                                     F=fs.copy(), xdot=np.asarray(xdot).T,
                                     tau=np.asarray(tau).T))
        t0 += float(duration)
    return out


def time_lower_bound(distance: float, limits: Limits) -> float:
    """No boat keeping |u| and |v| within ``limits`` covers ``distance`` faster (s)."""
    speed = math.hypot(max(abs(limits.surge[0]), abs(limits.surge[1])),
                       max(abs(limits.sway[0]), abs(limits.sway[1])))
    return distance / speed if speed > 0 else math.inf


def _check_reachable(spec: RouteSpec) -> None:
    for i, (a, b) in enumerate(zip(spec.points[:-1], spec.points[1:], strict=True), start=1):
        distance = float(np.hypot(*(b - a)))
        least = time_lower_bound(distance, spec.limits)
        if least > spec.limits.segment_time_max:
            raise SolveFailed(
                Status.TIME_LIMIT, i,
                f"the segment is {distance:.2f} m long; within the speed limits (|u| <= "
                f"{max(map(abs, spec.limits.surge)):g}, |v| <= "
                f"{max(map(abs, spec.limits.sway)):g} m/s) it takes at least {least:.2f} s, "
                f"more than limits.segment_time_max = {spec.limits.segment_time_max:g} s; "
                "raise the limit or add waypoints")


def _start_state(spec: RouteSpec) -> Array:
    p = spec.points[0]
    return np.array([p[0], p[1], spec.start_heading, 0.0, 0.0, 0.0])


def _goal_heading(spec: RouteSpec, arriving: float) -> float:
    return _unwrap_near(spec.goal_heading, arriving)


def _heading_bounds(spec: RouteSpec, segments: range,
                    goal: float | None) -> tuple[tuple[float, float] | None, ...]:
    """Heading bounds of route ``segments`` (one NLP's): around the start's heading on a
    departure leg, around the (unwrapped) ``goal`` heading on an arrival leg."""
    out: list[tuple[float, float] | None] = []
    for s in segments:
        bounds = None
        if s == spec.segments - 1 and spec.arrival_heading_tol is not None \
                and goal is not None:
            bounds = (goal - spec.arrival_heading_tol, goal + spec.arrival_heading_tol)
        if s == 0 and spec.departure_heading_tol is not None:
            tol, psi = spec.departure_heading_tol, spec.start_heading
            bounds = (psi - tol, psi + tol) if bounds is None else \
                (max(bounds[0], psi - tol), min(bounds[1], psi + tol))
        out.append(bounds)
    return tuple(out)


def _steps(spec: RouteSpec) -> list[int]:
    """How many segments each sequential solve takes: one, or two when the next leg is
    shorter than :data:`SHORT_LEG` hull lengths (a corner step of the route) or is an arrival
    leg that holds the heading (the leg before must arrive turned)."""
    legs = np.linalg.norm(np.diff(spec.points, axis=0), axis=1)
    short = SHORT_LEG * spec.vessel.length
    arrival = spec.segments - 1 if spec.arrival_heading_tol is not None else -1
    steps, i = [], 0
    while i < spec.segments:
        take = 2 if i + 1 < spec.segments and (legs[i + 1] < short or i + 1 == arrival) \
            else 1
        steps.append(take)
        i += take
    return steps


@dataclass(frozen=True)
class _Step:
    """One solve of sequential mode: route segments ``first`` .. ``first + take - 1`` from
    ``start`` (state, thrust, time), and what came of it."""

    first: int
    take: int
    start: tuple[Array, Array, float]
    segments: tuple[SegmentTrajectory, ...]
    info: SegmentSolution
    end: tuple[Array, Array, float]
    merged: bool


def _solve_step(spec: RouteSpec, nlp: _Nlp, first: int, start: tuple[Array, Array, float],
                merged: bool) -> _Step:
    """Solve the NLP's segments from route segment ``first`` on, from ``start``; the last
    segment of the route ends at the full goal state, any other only at its waypoint."""
    state, thrust, t0 = start
    take = nlp.shape.segments
    last = first + take == spec.segments
    a, b = spec.points[first + take - 1], spec.points[first + take]
    heading_in = _unwrap_near(math.atan2(b[1] - a[1], b[0] - a[0]), float(state[2]))
    goal = _goal_heading(spec, heading_in) if last else None
    window = range(first, first + take)
    e = _Ends(state, thrust, spec.points[first + 1:first + 1 + take], goal,
              tuple(spec.corridors[first:first + take]), _heading_bounds(spec, window, goal),
              tuple(spec.lanes[first:first + take]))
    # After the first segment the start state is inherited: if Ipopt proves the segment
    # infeasible from it, no other guess will help (the caller backtracks).
    give_up = ("Infeasible_Problem_Detected",) if first > 0 else ()
    z, info = _solve(nlp, spec, e, _guesses(nlp, spec, e), first + 1, give_up)
    X, F, T = nlp.unpack(z)  # noqa: N806
    N = spec.intervals  # noqa: N806
    return _Step(first, take, start, tuple(_segment_trajectory(nlp, spec, X, F, T, t0)), info,
                 (X[take * N].copy(), F[take * N].copy(), t0 + float(T.sum())), merged)


def solve_sequential(spec: RouteSpec) -> BackEnd:
    """The paper's Algorithm 2: segment after segment, each from the previous end state.

    Greedy as it is, a segment left free at its end may arrive where the next one cannot go
    on; that happens above all before a very short leg. So a leg shorter than SHORT_LEG hull
    lengths is solved together with the one before it (both waypoints held), and when a
    segment cannot be sailed from where the one before it ended, the two are solved again
    together, once, from where the earlier one began (the earlier waypoint still held). These
    are the changes to the paper's algorithm; on its own waypoints neither happens.
    """
    _check_reachable(spec)
    N = spec.intervals  # noqa: N806
    plan = _steps(spec)
    done: list[_Step] = []
    start = (_start_state(spec), np.zeros(2), 0.0)
    first, k, merged, build_s = 0, 0, False, 0.0
    while k < len(plan):
        nlp, built = _nlp_for(spec, plan[k])
        build_s += built  # counted even when the solve then fails
        try:
            step = _solve_step(spec, nlp, first, start, merged)
        except SolveFailed:
            if not done or merged or done[-1].merged:
                raise
            before = done.pop()  # backtrack: solve it again with this one
            plan[k - 1:k + 1] = [before.take + plan[k]]
            k, first, start, merged = k - 1, before.first, before.start, True
            continue
        done.append(step)
        first, start, merged = first + step.take, step.end, False
        k += 1
    solves = tuple(replace(s.info, index=s.first + 1 + j) for s in done for j in range(s.take))
    return BackEnd("sequential", spec.objective, spec.model, spec.weight, N,
                   Trajectory(tuple(seg for s in done for seg in s.segments)),
                   sum(s.info.cost for s in done), solves, build_s,
                   sum(s.info.solve_s for s in done))


def solve_joint(spec: RouteSpec, warm: BackEnd | None = None) -> BackEnd:
    """All segments in one NLP, the waypoints as interior constraints. Warm-started from
    ``warm`` (a sequential answer) when given, which it can then only improve on."""
    _check_reachable(spec)
    nlp, build_s = _nlp_for(spec, spec.segments)
    N = spec.intervals  # noqa: N806
    heading_in = float(spec.start_heading)
    for a, b in zip(spec.points[:-1], spec.points[1:], strict=True):
        heading_in = _unwrap_near(math.atan2(b[1] - a[1], b[0] - a[0]), heading_in)
    goal = _goal_heading(spec, heading_in)
    z_warm = None
    if warm is not None:
        segs = warm.trajectory.segments
        X = np.vstack([segs[0].x] + [s.x[1:] for s in segs[1:]])  # noqa: N806
        F = np.vstack([segs[0].F] + [s.F[1:] for s in segs[1:]])  # noqa: N806
        goal = float(X[-1, 2])
        z_warm = nlp.pack(X, F, np.array(warm.trajectory.segment_times))
    e = _Ends(_start_state(spec), np.zeros(2), spec.points[1:], goal, spec.corridors,
              _heading_bounds(spec, range(spec.segments), goal), spec.lanes)
    z, info = _solve(nlp, spec, e, _guesses(nlp, spec, e, z_warm), 0)
    X, F, T = nlp.unpack(z)  # noqa: N806
    return BackEnd("joint", spec.objective, spec.model, spec.weight, N,
                   Trajectory(tuple(_segment_trajectory(nlp, spec, X, F, T, 0.0))), info.cost,
                   (info,), build_s, info.solve_s)


def objective_value(trajectory: Trajectory, objective: str, weight: float) -> float:
    """The objective of a trajectory, recomputed from its knots (trapezoid rule)."""
    total = 0.0
    for seg in trajectory.segments:
        running = (seg.tau ** 2).sum(axis=1) if objective == "min_control" \
            else (seg.nu_dot ** 2).sum(axis=1)
        total += float(np.trapezoid(running, seg.t)) + weight * seg.duration ** 3 / 3.0
    return total

