"""Trapezoidal direct collocation: how the segments become one NLP (Betts 2010, Sec. 4.6;
Kelly 2017). The problem itself is :mod:`asvtraj.backend.problem`; solving is
:mod:`asvtraj.backend.solve`.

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
  (:mod:`asvtraj.backend.trajectory`), which lies in the convex hull of its three Bezier control
  points, the two knot values and P1 = x_k + (h / 2) f_k; holding P1 to the corridor and the
  speed limits keeps the whole interpolated trajectory inside them, not just its knots;
* *hull inside the area*: the hull's four corners at every knot of a segment whose corridor
  comes within the hull's reach of the area's edge (elsewhere the corridor holds it);
* *acceleration bound* (when the limits give one);
* *berth lane*: a berth leg's turned strip (:mod:`asvtraj.frontend.berth`), its axis a parameter.
* *slowing on the final approach*: the surge may not rise from knot to knot on the straight
  approach into the goal (:func:`asvtraj.frontend.berth.find_approach`).

Bounds on the variables themselves (speeds, thrusts, the corridor on the centre at every
knot, a berth leg's heading, the fixed start, segment ends and goal) are Ipopt's variable
bounds. Everything that changes between segments and runs enters through those bounds and
the parameters (lambda, strip axes), so one NLP is built per *shape* (hydrodynamics, model,
objective, N, number of segments) and reused for every segment and run in the process.
"""

from __future__ import annotations

import time
from functools import lru_cache

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.dynamics import dynamics_function
from asvtraj.backend.layout import Bounds, ConstraintGroup, Layout, Nlp, Shape, Window
from asvtraj.backend.trajectory import SegmentTrajectory
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.records import Limits
from asvtraj.tolerances import HULL_AREA_ALLOWANCE

Array = NDArray[np.float64]


@lru_cache(maxsize=32)
def transcribe(shape: Shape, x_scale: tuple[float, ...], f_scale: tuple[float, ...],
               t_scale: float) -> Nlp:
    """Transcribe one problem shape (memoised: pure in its arguments)."""
    started = time.perf_counter()
    h, S = shape.hydro, shape.segments  # noqa: N806
    layout = Layout(shape.intervals, np.array(x_scale), np.array(f_scale), t_scale,
                    bool(shape.traffic))
    K, first = layout.knots, layout.offsets  # noqa: N806
    intervals = shape.intervals
    xs, fs = layout.x_scale, layout.f_scale
    Z = ca.SX.sym("z", 8 * K + S + (S - 1 if layout.clocks else 0))  # noqa: N806
    # States and thrusts as (6, K) and (2, K) matrices, one column per knot: every row group
    # below is one matrix expression over all knots (one call into CasADi, not one per knot).
    X = ca.reshape(Z[:6 * K], 6, K) * ca.repmat(ca.DM(xs), 1, K)  # noqa: N806
    F = ca.reshape(Z[6 * K:8 * K], 2, K) * ca.repmat(ca.DM(fs), 1, K)  # noqa: N806
    T = Z[8 * K:8 * K + S] * t_scale  # noqa: N806
    C = Z[8 * K + S:] * layout.clock_scale  # noqa: N806  (each segment's start, after the first)
    # Parameters: lambda, (asvtraj's min_acceleration) the thrust weight, then (with lanes)
    # cos and sin of each segment's strip angle.
    params = ca.SX.sym("p", shape.parameters)
    lam = params[0]
    lanes_at = shape.weights + (4 if shape.environment else 0)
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
    if shape.slowing is not None:
        # A final approach: the surge falls (or holds) from each knot to the next.
        steps = [k for s in range(S) if shape.slowing[s] for k in knots(s)]
        rises = X[3, [k + 1 for k in steps]] - X[3, steps]
        group("slowing on the final approach", rises, 1,
              lambda e, lim, area: (np.full(len(steps), -np.inf), np.zeros(len(steps))),
              tuple(steps))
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
    if shape.traffic:
        # The clocks: segment s + 1 starts when segment s ends (rows in units of t_scale).
        ticks = [C[s] - (C[s - 1] if s > 0 else 0.0) - T[s] for s in range(S - 1)]
        group("segment clock", ca.horzcat(*ticks) / t_scale if ticks else ca.SX(1, 0), 1,
              lambda e, lim, area: (np.zeros(S - 1), np.zeros(S - 1)), tuple(first[1:S]))
        tk, hk = _knot_times(shape, T, C, params[shape.parameters - 1])
        rows, at = _traffic_clearance(shape, X, tk, hk)
        group("traffic clearance", rows, 1,
              lambda e, lim, area: (np.zeros(rows.numel()), np.full(rows.numel(), np.inf)),
              at)
    if shape.rules:
        sides = ca.vertcat(*[
            rule.normal[0] * (X[0, rule.knot] - rule.q[0] - rule.w[0] * (tk[rule.knot] -
                                                                       rule.t_ref)) +
            rule.normal[1] * (X[1, rule.knot] - rule.q[1] - rule.w[1] * (tk[rule.knot] -
                                                                       rule.t_ref)) -
            rule.bound for rule in shape.rules])
        group("COLREGs side", sides.T, 1,
              lambda e, lim, area: (np.full(sides.numel(), -np.inf), np.zeros(sides.numel())),
              tuple(rule.knot for rule in shape.rules))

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


def _knot_times(shape: Shape, T: ca.SX, C: ca.SX, t_start: ca.SX  # noqa: N803
                ) -> tuple[ca.SX, ca.SX]:
    """(1, K) each: every knot's time (from the window's start, following the free segment
    times: segment s's clock ``C[s - 1]`` plus its elapsed share of ``T[s]``) and the longer
    of the intervals beside it."""
    S, n = shape.segments, shape.intervals  # noqa: N806
    times, steps = [], []
    for s in range(S):
        clock = t_start + (C[s - 1] if s > 0 else 0.0)
        h = T[s] / n[s]
        for j in range(n[s]):
            times.append(clock + h * j)
            steps.append(ca.fmax(h, T[s - 1] / n[s - 1]) if j == 0 and s > 0 else h)
    times.append(t_start + (C[S - 2] if S > 1 else 0.0) + T[S - 1])
    steps.append(T[S - 1] / n[S - 1])
    return ca.horzcat(*times), ca.horzcat(*steps)


def _traffic_clearance(shape: Shape, X: ca.SX, tk: ca.SX, hk: ca.SX  # noqa: N803
                       ) -> tuple[ca.SX, tuple[int, ...]]:
    """(1, rows) and each row's knot: at every knot near a vessel (all knots, or
    ``shape.traffic_knots``), own centre's distance to the centre line of the stadium
    covering each vessel's footprint at the knot's time (one row: the distance to a segment
    is smooth outside it), less the term's reach and half the most the two can close
    in the longer of the knot's intervals, (own speed + the vessel's) h / 2: then the
    distance holds between knots too, since it changes no faster than that
    (:class:`~asvtraj.backend.layout.TrafficTerm`). Knot times follow the segment times, so
    the boat may pass later or sooner; a track's position is piecewise linear in time, written
    as ramps (exact, continuous), its direction changing at the track's knots."""
    rows, at = [], []
    for i, term in enumerate(shape.traffic):
        near = list(range(X.size2())) if shape.traffic_knots is None else \
            list(shape.traffic_knots[i])
        if not near:
            continue
        k = np.asarray(term.knots, dtype=float)
        legs = np.diff(k[:, 1:], axis=0) / np.diff(k[:, 0])[:, None]
        px = k[0, 1] + legs[0, 0] * (tk - k[0, 0])
        py = k[0, 2] + legs[0, 1] * (tk - k[0, 0])
        cx, cy = term.directions[0]
        for j in range(1, len(legs)):
            ramp = ca.fmax(tk - k[j, 0], 0.0)
            px, py = px + (legs[j, 0] - legs[j - 1, 0]) * ramp, \
                py + (legs[j, 1] - legs[j - 1, 1]) * ramp
            after = tk >= k[j, 0]
            cx = ca.if_else(after, term.directions[j][0], cx)
            cy = ca.if_else(after, term.directions[j][1], cy)
        allowance = 0.5 * hk * (shape.own_speed + term.speed)
        cx, cy = (c[near] if isinstance(c, ca.SX) else c for c in (cx, cy))
        rx, ry = X[0, near] - px[near], X[1, near] - py[near]
        along = ca.fmin(ca.fmax(rx * cx + ry * cy, -term.half_length), term.half_length)
        dx, dy = rx - along * cx, ry - along * cy
        rows.append(ca.sqrt(dx * dx + dy * dy + 1e-6) - term.reach - allowance[near])
        at += near
    return (ca.horzcat(*rows) if rows else ca.SX(1, 0)), tuple(at)


TURN_SMOOTHING = 0.01  # rad/s: |r| is taken as sqrt(r^2 + e^2) - e, smooth for Ipopt


def _running_cost(shape: Shape, r: ca.SX, tau: ca.SX, nu_dot: ca.SX, params: ca.SX) -> ca.SX:
    """The objective's integrand at every knot, a row (asvtraj.backend.problem gives the forms):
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
