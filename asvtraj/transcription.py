"""Trapezoidal direct collocation: how the segments become one NLP (Betts 2010, Sec. 4.6;
Kelly 2017). The problem itself is :mod:`asvtraj.problem`; solving is :mod:`asvtraj.solve`.

Terms: a *segment* has N *intervals* and N + 1 *knots*; consecutive segments of one NLP share
their junction knot, so states, thrusts and therefore accelerations (nu_dot = f(x, F)) are
continuous across junctions, as the paper requires (the paper keeps nu_dot as extra state; we
compute it from the dynamics at each knot, which is equivalent and keeps the NLP small).

**The layout** (:class:`Layout`): the decision vector is z = [X, F, T], the state
x_k = [x y psi u v r] and the thrusts F_k = [F1 F2] at every knot (knot by knot) and the
segment times t_i in (0, T], each divided by its scale so that Ipopt sees numbers near one.

**The constraints** come in named groups (:class:`ConstraintGroup`) that know their rows, their
bounds and their label, so that the row order is written once and a failed solve is
diagnosed by iterating the same groups:

* *dynamics defect*: x_{k+1} - x_k - (h / 2) (f(x_k, F_k) + f(x_{k+1}, F_{k+1})) = 0, h = t_i / N;
* *bound between knots*: between knots the states follow the trapezoid's quadratic
  (:mod:`asvtraj.trajectory`), which lies in the convex hull of its three Bezier control
  points, the two knot values and P1 = x_k + (h / 2) f_k; holding P1 to the corridor and the
  speed limits keeps the whole interpolated trajectory inside them, not just its knots;
* *hull inside the area*: the hull's four corners at every knot of a segment whose corridor
  comes within the hull's reach of the area's edge (elsewhere the corridor holds it);
* *acceleration bound* (when the limits give one);
* *berth lane*: a berth leg's turned strip (:mod:`asvtraj.berth`), its axis a parameter.

Bounds on the variables themselves (speeds, thrusts, the corridor on the centre at every
knot, a berth leg's heading, the fixed start, segment ends and goal) are Ipopt's variable
bounds. Everything that changes between segments and runs enters through those bounds and
the parameters (lambda, strip axes), so one NLP is built per *shape* (hydrodynamics, model,
objective, N, number of segments) and reused for every segment and run in the process.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.dynamics import Hydro, dynamics_function
from asvtraj.geometry import Box, Strip
from asvtraj.scenario import Limits
from asvtraj.tolerances import HULL_AREA_ALLOWANCE
from asvtraj.trajectory import SegmentTrajectory
from asvtraj.vessel import Vessel

Array = NDArray[np.float64]
STATE_BOUND_NAMES = ("corridor (x)", "corridor (y)", "heading", "surge bound", "sway bound",
                     "yaw-rate bound")


@dataclass(frozen=True)
class Shape:
    """What fixes the NLP's structure; everything else is bounds and parameters."""

    hydro: Hydro
    model: str
    objective: str
    intervals: tuple[int, ...]  # per segment
    hull: tuple[float, float]  # length, width
    accel_bounds: bool
    lanes: bool = False  # rows for turned strips (and their angles as parameters)
    formulation: str = "paper"  # paper | asvtraj: the objective's form (asvtraj.problem)
    # Per segment: whether its corridor comes near enough to the area's edge for the hull's
    # corners to need holding inside (None: every segment's).
    near_edge: tuple[bool, ...] | None = None
    environment: bool = False  # a current or wind (its four numbers as parameters)

    @property
    def segments(self) -> int:
        return len(self.intervals)

    @property
    def weights(self) -> int:
        """How many numbers of :class:`Weights` the parameters hold (lambda alone for the
        paper's formulation)."""
        return len(Weights.__dataclass_fields__) if self.formulation == "asvtraj" else 1

    @property
    def parameters(self) -> int:
        """The objective's weights, then the environment's four numbers (with one), then two
        per strip."""
        return self.weights + (4 if self.environment else 0) + \
            (2 * self.segments if self.lanes else 0)


@dataclass(frozen=True)
class Weights:
    """The objective's numbers (asvtraj.problem): lambda; for the asvtraj formulation the
    thrust weight of minimum acceleration, the seconds a radian of turning costs and those
    a (N/s)^2 s of thrust rate costs, and ``scale``, what the objective is divided by for
    Ipopt (its tolerances are absolute; an objective of 3e5 would never meet them)."""

    weight: float
    thrust_weight: float = 0.0
    turn_s: float = 0.0
    rate_s: float = 0.0
    scale: float = 1.0


@dataclass(frozen=True)
class Window:
    """The values that fill one NLP: the first knot, each segment's end position, the goal,
    and each segment's corridor, heading bound and strip."""

    start_state: Array  # (6,)
    start_thrust: Array  # (2,)
    ends: tuple[Array, ...]  # per segment: its last knot's position (NaN where free)
    goal_heading: float | None  # unwrapped; None if the last segment is not the route's last
    corridors: tuple[Box, ...]
    headings: tuple[tuple[float, float] | None, ...] = ()  # per segment: heading bounds
    lanes: tuple[Strip | None, ...] = ()  # per segment: turned strips
    ahead: tuple[bool, ...] = ()  # per segment: sail ahead only (surge >= 0)
    # At the goal: the velocity through the water and the thrusts (at rest over ground); the
    # calm-water default is rest and zero thrust.
    goal_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    goal_thrust: tuple[float, float] = (0.0, 0.0)
    environment: tuple[float, float, float, float] | None = None  # current, wind (east, north)

    def is_ahead(self, s: int) -> bool:
        return s < len(self.ahead) and self.ahead[s]

    def surge_min(self, s: int, limits: Limits) -> float:
        """The least surge through the water of segment ``s``: the limit, or 0 when it sails
        ahead only. In a current it is lowered to minus the current's speed: a boat at rest
        over ground with the current from astern moves astern through the water without
        sailing astern (its sailing ahead is then held over ground, see ``transcribe``)."""
        low = max(limits.surge[0], 0.0) if self.is_ahead(s) else limits.surge[0]
        if self.environment is not None:
            low = min(low, -math.hypot(self.environment[0], self.environment[1]))
        return low

    def lane(self, s: int) -> Strip | None:
        return self.lanes[s] if s < len(self.lanes) else None


@dataclass(frozen=True)
class Layout:
    """Where each variable sits in z, and its scale."""

    intervals: tuple[int, ...]  # per segment
    x_scale: Array  # (6,)
    f_scale: Array  # (2,)
    t_scale: float

    @property
    def segments(self) -> int:
        return len(self.intervals)

    @property
    def offsets(self) -> tuple[int, ...]:
        """The first knot of each segment, then the last knot."""
        out = [0]
        for n in self.intervals:
            out.append(out[-1] + n)
        return tuple(out)

    @property
    def knots(self) -> int:
        return sum(self.intervals) + 1

    def pack(self, X: Array, F: Array, T: Array) -> Array:  # noqa: N803
        return np.concatenate([(X / self.x_scale).ravel(), (F / self.f_scale).ravel(),
                               np.asarray(T, float) / self.t_scale])

    def unpack(self, z: Array) -> tuple[Array, Array, Array]:
        K, S = self.knots, self.segments  # noqa: N806
        X = z[:6 * K].reshape(K, 6) * self.x_scale  # noqa: N806
        F = z[6 * K:8 * K].reshape(K, 2) * self.f_scale  # noqa: N806
        T = z[8 * K:8 * K + S] * self.t_scale  # noqa: N806
        return X, F, T

    def segment_knots(self, s: int) -> slice:
        """Knots of segment ``s`` (both ends included)."""
        first = self.offsets[s]
        return slice(first, first + self.intervals[s] + 1)

    def describe(self, i: int) -> tuple[str, int]:
        """(name, knot or segment) of variable ``i``, for the diagnosis of a failed solve."""
        K = self.knots  # noqa: N806
        if i < 6 * K:
            return STATE_BOUND_NAMES[i % 6], i // 6
        if i < 8 * K:
            return "thrust limit", (i - 6 * K) // 2
        return "segment time", i - 8 * K

    def bounds(self, window: Window, limits: Limits, vessel: Vessel,
               min_segment_time: float) -> tuple[Array, Array]:
        """Ipopt's variable bounds: speeds, thrusts, corridors, heading bounds, the fixed
        start, segment ends and goal, and the segment times."""
        S, K = self.segments, self.knots  # noqa: N806
        lim, e = limits, window
        lo_x = np.tile([-np.inf, -np.inf, -np.inf, lim.surge[0], lim.sway[0], lim.yaw_rate[0]],
                       (K, 1))
        hi_x = np.tile([np.inf, np.inf, np.inf, lim.surge[1], lim.sway[1], lim.yaw_rate[1]],
                       (K, 1))
        for s, box in enumerate(e.corridors):
            ks = self.segment_knots(s)
            lo_x[ks, 3] = np.maximum(lo_x[ks, 3], e.surge_min(s, lim))
            lo_x[ks, 0] = np.maximum(lo_x[ks, 0], box.x_min)
            hi_x[ks, 0] = np.minimum(hi_x[ks, 0], box.x_max)
            lo_x[ks, 1] = np.maximum(lo_x[ks, 1], box.y_min)
            hi_x[ks, 1] = np.minimum(hi_x[ks, 1], box.y_max)
        for s, heading in enumerate(e.headings):
            if heading is not None:
                ks = self.segment_knots(s)
                lo_x[ks, 2], hi_x[ks, 2] = heading
        lo_f = np.full((K, 2), vessel.thrust_min)
        hi_f = np.full((K, 2), vessel.thrust_max)
        lo_x[0] = hi_x[0] = e.start_state
        lo_f[0] = hi_f[0] = e.start_thrust
        for s in range(S):
            k = self.offsets[s + 1]
            for axis in (0, 1):
                if np.isfinite(e.ends[s][axis]):
                    lo_x[k, axis] = hi_x[k, axis] = e.ends[s][axis]
        if e.goal_heading is not None:
            lo_x[-1, 2] = hi_x[-1, 2] = e.goal_heading
            lo_x[-1, 3:] = hi_x[-1, 3:] = e.goal_velocity
            lo_f[-1] = hi_f[-1] = e.goal_thrust
        lo_t = np.full(S, min_segment_time)
        hi_t = np.full(S, lim.segment_time_max)
        return self.pack(lo_x, lo_f, lo_t), self.pack(hi_x, hi_f, hi_t)


Bounds = Callable[[Window, Limits, Box], tuple[Array, Array]]


@dataclass(frozen=True)
class ConstraintGroup:
    """Rows ``start`` .. ``stop`` of g, ``per`` rows per knot (or interval), named ``name``,
    with their bounds for a window; ``knots`` maps the group's n-th knot to the NLP's (None:
    the same)."""

    name: str
    start: int
    stop: int
    per: int
    bounds: Bounds
    knots: tuple[int, ...] | None = None

    def knot(self, row: int) -> int:
        """The knot (or interval) that row ``row`` of the group belongs to."""
        n = row // self.per
        return n if self.knots is None else self.knots[n]


@dataclass(frozen=True)
class Violation:
    """The worst-violated constraint group of a failed solve."""

    group: str
    knot: int
    amount: float

    def describe(self) -> str:
        return f"{self.group} at knot {self.knot} (violated by {self.amount:.3g})"


@dataclass
class Nlp:
    """One transcribed shape: the symbolic problem, its layout and its constraint groups."""

    shape: Shape
    layout: Layout
    problem: dict[str, ca.SX]  # x, p, f, g: what ca.nlpsol takes
    functions: ca.Function  # (z, p) -> (f, g), for diagnosis and tests
    groups: tuple[ConstraintGroup, ...]
    build_s: float = 0.0
    solvers: dict[object, ca.Function] = field(default_factory=dict)  # per solver settings

    @property
    def knots(self) -> int:
        return self.layout.knots

    def pack(self, X: Array, F: Array, T: Array) -> Array:  # noqa: N803
        return self.layout.pack(X, F, T)

    def unpack(self, z: Array) -> tuple[Array, Array, Array]:
        return self.layout.unpack(z)

    def constraint_bounds(self, window: Window, limits: Limits,
                          area: Box) -> tuple[Array, Array]:
        lo, hi = zip(*(group.bounds(window, limits, area) for group in self.groups),
                     strict=True)
        return np.concatenate(lo), np.concatenate(hi)

    def parameters(self, window: Window, weights: Weights) -> Array:
        """The parameter vector (see :attr:`Shape.parameters`)."""
        out = [weights.weight]
        if self.shape.formulation == "asvtraj":
            out += [weights.thrust_weight, weights.turn_s, weights.rate_s, 1.0 / weights.scale]
        if self.shape.environment:
            out += list(window.environment or (0.0, 0.0, 0.0, 0.0))
        if self.shape.lanes:
            for s in range(self.shape.segments):
                lane = window.lane(s)
                out += [1.0, 0.0] if lane is None else list(lane.axes[0])
        return np.array(out)

    def worst_violation(self, z: Array, g: Array, lbx: Array, ubx: Array, lbg: Array,
                        ubg: Array) -> Violation:
        """The most violated constraint group at ``z`` (constraints scaled as Ipopt sees
        them)."""
        best = Violation("none", 0, 0.0)
        viol_g = np.maximum(lbg - g, 0.0) + np.maximum(g - ubg, 0.0)
        for group in self.groups:
            if group.stop > group.start:
                i = int(np.argmax(viol_g[group.start:group.stop]))
                if viol_g[group.start + i] > best.amount:
                    best = Violation(group.name, group.knot(i), float(viol_g[group.start + i]))
        viol_x = np.maximum(lbx - z, 0.0) + np.maximum(z - ubx, 0.0)
        i = int(np.argmax(viol_x))
        if viol_x[i] > best.amount:
            name, where = self.layout.describe(i)
            best = Violation(name, where, float(viol_x[i]))
        return best


def scales(vessel: Vessel, area: Box) -> tuple[Array, Array, float]:
    """Variable scales: positions by half the area's size, angles by pi, speeds by 1,
    thrusts by the largest thrust, times by 10 s."""
    size = max(area.width, area.height, 1.0)
    return (np.array([size / 2, size / 2, math.pi, 1.0, 1.0, 1.0]),
            np.full(2, max(abs(vessel.thrust_min), vessel.thrust_max)), 10.0)


@lru_cache(maxsize=32)
def transcribe(shape: Shape, x_scale: tuple[float, ...], f_scale: tuple[float, ...],
               t_scale: float) -> Nlp:
    """Transcribe one problem shape (memoised: pure in its arguments)."""
    started = time.perf_counter()
    h, S = shape.hydro, shape.segments  # noqa: N806
    layout = Layout(shape.intervals, np.array(x_scale), np.array(f_scale), t_scale)
    K, first = layout.knots, layout.offsets  # noqa: N806
    intervals = shape.intervals
    xs, fs = layout.x_scale, layout.f_scale
    Z = ca.SX.sym("z", 8 * K + S)  # noqa: N806
    # States and thrusts as (6, K) and (2, K) matrices, one column per knot: every row group
    # below is one matrix expression over all knots (one call into CasADi, not one per knot).
    X = ca.reshape(Z[:6 * K], 6, K) * ca.repmat(ca.DM(xs), 1, K)  # noqa: N806
    F = ca.reshape(Z[6 * K:8 * K], 2, K) * ca.repmat(ca.DM(fs), 1, K)  # noqa: N806
    T = Z[8 * K:] * t_scale  # noqa: N806
    # Parameters: lambda, (asvtraj's min_acceleration) the thrust weight, then (with lanes)
    # cos and sin of each segment's strip angle.
    params = ca.SX.sym("p", shape.parameters)
    lam = params[0]
    lanes_at = shape.parameters - 2 * S if shape.lanes else shape.parameters
    dyn = dynamics_function(h, shape.model, shape.environment)
    env = [ca.repmat(params[shape.weights:shape.weights + 4], 1, K)] if shape.environment \
        else []
    xdot, nu_dot, tau = dyn.map(K)(X, F, *env)

    def half_steps(segment: int | None = None, rows: int = 6) -> ca.SX:
        """(rows, intervals): half of each interval's length, h / 2 = T[s] / (2 N), a column
        per interval of ``segment`` (None: of every segment). Fresh nodes per interval and per
        use, as a loop over the intervals makes them: the derivatives then sum in the same
        order as they always did, and the answers keep their last digits."""
        return ca.horzcat(*[ca.repmat(0.5 * dt, rows, 1)
                            for s in (range(S) if segment is None else [segment])
                            for dt in [T[s] / intervals[s]] for _ in range(intervals[s])])

    def knots(s: int) -> range:  # the knots that start the intervals of segment s
        return range(first[s], first[s] + intervals[s])

    g: list[ca.SX] = []
    groups: list[ConstraintGroup] = []

    def group(name: str, rows: ca.SX, per: int, bounds: Bounds,
              where: tuple[int, ...] | None = None) -> None:
        start = sum(int(r.numel()) for r in g)
        g.append(ca.vec(rows))
        groups.append(ConstraintGroup(name, start, start + int(rows.numel()), per, bounds,
                                      where))

    total = sum(intervals)
    defects = (X[:, 1:] - X[:, :-1] - half_steps() * (xdot[:, :-1] + xdot[:, 1:])) \
        / ca.repmat(ca.DM(xs), 1, total)
    group("dynamics defect", defects, 6,
          lambda e, lim, area: (np.zeros(6 * total), np.zeros(6 * total)))

    middle = X[:, :-1] + half_steps() * xdot[:, :-1]  # each interval's control point P1
    group("bound between knots", middle[[0, 1, 3, 4, 5], :], 5, _between_bounds(intervals))
    if shape.environment:
        # Sailing ahead, over ground: the surge through the water plus the current's
        # component along the heading (Window.surge_min).
        cur = params[shape.weights:shape.weights + 2]
        over = X[3, :] + cur[0] * ca.cos(X[2, :]) + cur[1] * ca.sin(X[2, :])

        def over_ground_bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
            lo = np.full(K, -np.inf)
            for s in range(S):
                if e.is_ahead(s):
                    lo[first[s]:first[s + 1] + 1] = 0.0
            return lo, np.full(K, np.inf)

        group("ahead over ground", over, 1, over_ground_bounds)

    edge = sorted({k for s in range(S) if shape.near_edge is None or shape.near_edge[s]
                   for k in range(first[s], first[s + 1] + 1)})

    def area_bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
        # The corners are not polynomial in time, so no control-point argument bounds them
        # between knots; HULL_AREA_ALLOWANCE covers their bulge in practice, and the
        # verification samples them densely.
        a = area.shrunk(HULL_AREA_ALLOWANCE)
        return (np.tile([a.x_min, a.y_min], 4 * len(edge)),
                np.tile([a.x_max, a.y_max], 4 * len(edge)))

    group("hull inside the area", _hull_corners(X[:, edge], shape.hull), 8, area_bounds,
          None if len(edge) == K else tuple(edge))
    if shape.accel_bounds:
        def accel_bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
            big = 1e19
            pairs = [lim.surge_accel, lim.sway_accel, lim.yaw_accel]
            return (np.tile([p[0] if p else -big for p in pairs], K),
                    np.tile([p[1] if p else big for p in pairs], K))

        group("acceleration bound", nu_dot, 3, accel_bounds)
    if shape.lanes:
        # Each segment's knots and middle control points on the strip's two axes (linear in
        # x, y, so the strip holds between knots as the corridor does).
        rows = []
        for s in range(S):
            c, sn = params[lanes_at + 2 * s], params[lanes_at + 2 * s + 1]
            ks, mid = range(first[s], first[s + 1] + 1), knots(s)
            x, y = (ca.horzcat(X[i, ks], X[i, mid] + half_steps(s, 1) * xdot[i, mid])
                    for i in (0, 1))
            rows.append(ca.vertcat(c * x + sn * y, -sn * x + c * y))

        def lane_bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
            lo, hi = [], []
            for s in range(S):
                lane = e.lane(s)
                lo.append(np.tile([-np.inf, -np.inf] if lane is None
                                  else [lane.along[0], lane.across[0]], 2 * intervals[s] + 1))
                hi.append(np.tile([np.inf, np.inf] if lane is None
                                  else [lane.along[1], lane.across[1]], 2 * intervals[s] + 1))
            return np.concatenate(lo), np.concatenate(hi)

        group("berth lane", ca.horzcat(*rows), 2, lane_bounds)

    cost = 0
    for s in range(S):
        n = intervals[s]
        dt = T[s] / n
        weights = np.ones(n + 1)
        weights[[0, -1]] = 0.5
        ks = slice(first[s], first[s + 1] + 1)  # (a junction's integrand counts in each)
        running = _running_cost(shape, X[5, ks], tau[:, ks], nu_dot[:, ks], params)
        integral = ca.mtimes(running, ca.DM(weights))
        if shape.formulation == "paper":
            cost += dt * integral + lam * T[s] ** 3 / 3.0
            continue
        # asvtraj: lambda times (time + the thrust rate's cost), the rate by finite
        # differences, integral F_dot^2 dt = sum (dF)^2 / h.
        step = F[:, first[s] + 1:first[s + 1] + 1] - F[:, first[s]:first[s + 1]]
        rate = ca.sum2(ca.sum1(step * step)) / dt
        cost += dt * integral + lam * (T[s] + rate * params[3])
    if shape.formulation == "asvtraj":
        cost = cost * params[4]
    problem = {"x": Z, "p": params, "f": cost, "g": ca.vertcat(*g)}
    functions = ca.Function("nlp_fg", [Z, params], [cost, problem["g"]], ["z", "p"],
                            ["f", "g"])
    return Nlp(shape=shape, layout=layout, problem=problem, functions=functions,
               groups=tuple(groups), build_s=time.perf_counter() - started)


TURN_SMOOTHING = 0.01  # rad/s: |r| is taken as sqrt(r^2 + e^2) - e, smooth for Ipopt


def _running_cost(shape: Shape, r: ca.SX, tau: ca.SX, nu_dot: ca.SX, params: ca.SX) -> ca.SX:
    """The objective's integrand at every knot, a row (asvtraj.problem gives the forms):
    ``r`` (1, K), ``tau`` (2, K), ``nu_dot`` (3, K)."""
    effort = tau[0, :] ** 2 + tau[1, :] ** 2
    accel = ca.sum1(nu_dot * nu_dot)
    if shape.formulation == "paper":
        return effort if shape.objective == "min_control" else accel
    running = effort if shape.objective == "min_control" else accel + params[1] * effort
    turning = ca.sqrt(r * r + TURN_SMOOTHING ** 2) - TURN_SMOOTHING
    return running + params[0] * params[2] * turning


def _hull_corners(x: ca.SX, hull: tuple[float, float]) -> ca.SX:
    """(8, n): the hull's four corners (x, y in turn) at each column of states ``x``."""
    length, width = hull
    c, s = ca.cos(x[2, :]), ca.sin(x[2, :])
    rows = []
    for cx, cy in [(sx * length / 2, sy * width / 2) for sx in (1, -1) for sy in (1, -1)]:
        rows += [x[0, :] + c * cx - s * cy, x[1, :] + s * cx + c * cy]
    return ca.vertcat(*rows)


def _between_bounds(intervals: tuple[int, ...]) -> Bounds:
    """The bounds of the middle control points (x, y, u, v, r), interval by interval: the
    segment's corridor and the speed limits."""
    def between_bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
        lo = [np.tile([box.x_min, box.y_min, e.surge_min(s, lim), lim.sway[0],
                       lim.yaw_rate[0]], n)
              for s, (box, n) in enumerate(zip(e.corridors, intervals, strict=True))]
        hi = [np.tile([box.x_max, box.y_max, lim.surge[1], lim.sway[1], lim.yaw_rate[1]], n)
              for box, n in zip(e.corridors, intervals, strict=True)]
        return np.concatenate(lo), np.concatenate(hi)

    return between_bounds


def unwrap_near(angle: float, reference: float) -> float:
    """``angle`` plus the multiple of 2 pi that brings it nearest ``reference``."""
    return angle + 2.0 * math.pi * round((reference - angle) / (2.0 * math.pi))


def straight_guess(nlp: Nlp, window: Window, waypoints: Array, limits: Limits,
                   vessel: Vessel, speed_share: float) -> Array:
    """Straight lines at ``speed_share`` of the surge limit from each segment's start to its
    end on the route (``waypoints``, (S, 2)): the initial guess."""
    S = nlp.shape.segments  # noqa: N806
    v, lim, e = vessel, limits, window
    cruise = max(0.05, speed_share * lim.surge[1])
    X = np.zeros((nlp.knots, 6))  # noqa: N806
    F = np.zeros((nlp.knots, 2))  # noqa: N806
    T = np.zeros(S)  # noqa: N806
    here = e.start_state[:2]
    heading = float(e.start_state[2])
    X[0] = e.start_state
    F[0] = e.start_thrust
    first = nlp.layout.offsets
    for s in range(S):
        n = nlp.shape.intervals[s]
        end = waypoints[s]
        d = end - here
        dist = float(np.hypot(*d))
        if dist > 1e-9:
            heading = unwrap_near(math.atan2(d[1], d[0]), heading)
        surge = lim.surge[1]
        held = e.headings[s] if s < len(e.headings) else None
        if held is not None:  # a berth leg: the held heading (astern if the leg is behind it)
            heading = 0.5 * (held[0] + held[1])
            if dist > 1e-9 and d @ (math.cos(heading), math.sin(heading)) < 0.0:
                surge = lim.surge[0]
        speed = max(0.05, min(cruise, abs(surge)))
        T[s] = float(np.clip(dist / speed + 1.0, 1.0, lim.segment_time_max))
        for j in range(1, n + 1):
            k = first[s] + j
            X[k, :2] = here + (j / n) * d
            X[k, 2] = heading
            X[k, 3] = math.copysign(min(dist / T[s], abs(surge)), surge)
            F[k] = 0.5 * v.damping[0] * X[k, 3]
        here = end
    if e.goal_heading is not None:
        X[-1, 2] = e.goal_heading
        X[-1, 3:] = e.goal_velocity
        F[-1] = e.goal_thrust
    return nlp.pack(X, F, T)


GUESS_ACCEL = 0.2  # m/s^2: the route-following guess speeds up and slows down at this rate
GUESS_BLEND = 1.0  # m: over this distance the guess turns from the start heading to the route's


def route_guess(nlp: Nlp, window: Window, path: Array, ends: Array, limits: Limits,
                vessel: Vessel, speed: float, at_rest_end: bool) -> Array:
    """An initial guess that follows the route: positions along the polyline ``path`` ((M, 2),
    from the window's start), each segment ending at arc length ``ends[s]``; the heading along
    the route (smoothed over corners, blended from the start's heading and into the goal's);
    a speed that rises from the start state's at :data:`GUESS_ACCEL` to ``speed`` and, with
    ``at_rest_end``, falls to rest at the end; yaw rate and thrusts from that motion."""
    p = np.asarray(path, dtype=float)
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    total = float(cum[-1])

    def at(s: Array) -> Array:
        s = np.clip(s, 0.0, total)
        return np.column_stack([np.interp(s, cum, p[:, 0]), np.interp(s, cum, p[:, 1])])

    # Arc length of every knot, spread evenly within each segment.
    first = nlp.layout.offsets
    s_knot = np.zeros(nlp.knots)
    begin = 0.0
    for s in range(nlp.shape.segments):
        n = nlp.shape.intervals[s]
        s_knot[first[s]:first[s + 1] + 1] = np.linspace(begin, ends[s], n + 1)
        begin = ends[s]
    # Heading: the route's direction smoothed over +-GUESS_BLEND, unwrapped from the start's.
    ahead, behind = at(s_knot + GUESS_BLEND), at(s_knot - GUESS_BLEND)
    direction = np.arctan2(ahead[:, 1] - behind[:, 1], ahead[:, 0] - behind[:, 0])
    psi = np.unwrap(np.concatenate([[window.start_state[2]], direction]))[1:]
    # Speed along the route: from the start state's, capped, to rest at the end, and slow
    # enough round a bend to turn with it at half the yaw-rate limit.
    v0 = float(np.hypot(window.start_state[3], window.start_state[4]))
    speed = max(min(speed, limits.surge[1]), 0.05)
    ramp_in = np.sqrt(v0 * v0 + 2.0 * GUESS_ACCEL * s_knot)
    ramp_out = np.sqrt(2.0 * GUESS_ACCEL * (total - s_knot)) if at_rest_end else np.inf
    bend = np.abs(np.gradient(psi, s_knot)) if len(s_knot) > 1 else np.zeros_like(psi)
    turning = 0.5 * min(abs(limits.yaw_rate[0]), abs(limits.yaw_rate[1]))
    along = np.minimum.reduce([ramp_in, np.broadcast_to(ramp_out, s_knot.shape),
                               turning / np.maximum(bend, 1e-9), np.full_like(s_knot, speed)])
    along = np.maximum(along, 0.02)
    # Times: the arc over the mean of the speeds at an interval's ends.
    ds = np.diff(s_knot)
    dt = np.where(ds > 0.0, 2.0 * ds / (along[:-1] + along[1:]), 0.0)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    T = np.array([max(t[first[s + 1]] - t[first[s]], 0.05)  # noqa: N806
                  for s in range(nlp.shape.segments)])
    T = np.minimum(T, limits.segment_time_max)  # noqa: N806
    psi0 = float(window.start_state[2])
    psi = psi + (psi0 - psi[0]) * np.exp(-s_knot / GUESS_BLEND)
    u = along.copy()
    for s, held in enumerate(window.headings):
        if held is not None:  # a berth leg holds its heading, and may run astern
            ks = slice(first[s], first[s + 1] + 1)
            centre = 0.5 * (held[0] + held[1])
            step = at(s_knot[ks] + 1e-3) - at(s_knot[ks])
            astern = float(np.sum(step @ (math.cos(centre), math.sin(centre)))) < 0.0
            psi[ks] = centre
            u[ks] = -np.minimum(along[ks], abs(limits.surge[0])) if astern else along[ks]
    if window.goal_heading is not None:
        tail = np.exp(-(total - s_knot) / GUESS_BLEND)
        psi = psi + (window.goal_heading - psi[-1]) * tail
        u[-1] = 0.0
    r = np.gradient(psi, t) if len(t) > 1 else np.zeros_like(psi)
    r = np.clip(r, limits.yaw_rate[0], limits.yaw_rate[1])
    v = np.zeros_like(u)
    if window.environment is not None:  # the same motion over ground, through the water
        cu, cv = np.cos(psi), np.sin(psi)
        east, north = window.environment[0], window.environment[1]
        u, v = u - (cu * east + cv * north), cv * east - cu * north
    X = np.column_stack([at(s_knot), psi, u, v, r])  # noqa: N806
    X[0] = window.start_state
    accel = np.gradient(u, t) if len(t) > 1 else np.zeros_like(u)
    tau_u = vessel.damping[0] * u + vessel.mass * accel
    tau_r = vessel.damping[2] * r
    F = np.clip(np.column_stack([0.5 * (tau_u + tau_r / vessel.half_beam_b),  # noqa: N806
                                 0.5 * (tau_u - tau_r / vessel.half_beam_b)]),
                vessel.thrust_min, vessel.thrust_max)
    F[0] = window.start_thrust
    if window.goal_heading is not None:
        X[-1, 2], X[-1, 3:], F[-1] = window.goal_heading, window.goal_velocity, \
            window.goal_thrust
    return nlp.pack(X, F, T)


def segment_trajectories(nlp: Nlp, z: Array, t0: float,
                         environment: tuple[float, ...] | None = None) -> list[SegmentTrajectory]:
    """The NLP's answer ``z`` as one :class:`SegmentTrajectory` per segment, from time
    ``t0`` (in ``environment``, when the NLP has one)."""
    X, F, T = nlp.unpack(z)  # noqa: N806
    dyn = dynamics_function(nlp.shape.hydro, nlp.shape.model, nlp.shape.environment)
    env = [np.tile(np.asarray(environment or (0.0,) * 4, float).reshape(4, 1), (1, 1))] \
        if nlp.shape.environment else []
    out = []
    for s, duration in enumerate(T):
        ks = nlp.layout.segment_knots(s)
        xs, fs = X[ks], F[ks]
        xdot, _, tau = dyn(xs.T, fs.T, *[np.tile(e, (1, xs.shape[0])) for e in env])
        out.append(SegmentTrajectory(
            t=t0 + np.linspace(0.0, duration, nlp.shape.intervals[s] + 1), x=xs.copy(),
            F=fs.copy(), xdot=np.asarray(xdot).T, tau=np.asarray(tau).T))
        t0 += float(duration)
    return out
