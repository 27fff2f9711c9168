"""The constraint families of the collocation NLP, each a small builder that returns its
named rows (:class:`~asvtraj.backend.layout.Rows`), registered in one list,
:data:`CONSTRAINT_FAMILIES`, whose order is the order of g (Betts 2010, Sec. 4.6; Kelly 2017).

* *dynamics defect*: x_{k+1} - x_k - (h / 2) (f(x_k, F_k) + f(x_{k+1}, F_{k+1})) = 0, h = t_i / N;
* *bound between knots*: between knots the states follow the trapezoid's quadratic
  (:mod:`asvtraj.backend.trajectory`), which lies in the convex hull of its three Bezier control
  points, the two knot values and P1 = x_k + (h / 2) f_k; holding P1 to the corridor and the
  speed limits keeps the whole interpolated trajectory inside them, not just its knots;
* *ahead over ground* (in a current): sailing ahead is held over ground;
* *hull inside the area*: the hull's four corners at every knot of a segment whose corridor
  comes within the hull's reach of the area's edge (elsewhere the corridor holds it);
* *slowing on the final approach*: the surge may not rise from knot to knot on the straight
  approach into the goal (:func:`asvtraj.frontend.berth.find_approach`);
* *acceleration bound* (when the limits give one);
* *berth lane*: a berth leg's turned strip (:mod:`asvtraj.frontend.berth`), its axis a parameter;
* *segment clock* and *traffic clearance* (among other vessels): each segment's start time, and
  own ship's distance from every vessel at every knot near it;
* *COLREGs side*: the side of each vessel the front-end's timing kept
  (:mod:`asvtraj.backend.colregs`); a re-plan's, every zone at every knot, their numbers
  parameters, so re-plans share one NLP;
* *apparent slowing* (Rule 8): the surge at most a planned slowing's speed wherever the
  boat is on the slowed stretch, a row at each knot whose corridor meets it (a re-plan's:
  every knot), the stretch's numbers parameters
  (:func:`asvtraj.backend.colregs.slowing_values`);
* *fairway starboard side* and *fairway crossing* (Rule 9): the knots whose guess lies in a
  fairway's starboard half held there by the hull's half beam, and those whose guess crosses
  a fairway square held near the guess along its axis (:mod:`asvtraj.traffic.fairways`).

Bounds on the variables themselves (speeds, thrusts, the corridor on the centre at every
knot, a berth leg's heading, the fixed start, segment ends and goal) are Ipopt's variable
bounds (:meth:`asvtraj.backend.layout.Layout.bounds`).

**Adding a family**: a hashable object with a ``name``, ``parameters(shape)`` (the
parameter blocks it reads, :class:`~asvtraj.backend.layout.Parameter`) and ``rows(nlp)``
(its rows from a :class:`~asvtraj.backend.transcript.Transcript`); register it in
:data:`CONSTRAINT_FAMILIES`, or, from outside the package, pass it in
``RouteProblem.extra_constraints``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.clearance import traffic_clearance
from asvtraj.backend.layout import Parameter, Rows, Shape, Weights, Window
from asvtraj.backend.transcript import Transcript
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.records import Limits
from asvtraj.tolerances import HULL_AREA_ALLOWANCE

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Family:
    """A built-in constraint family: its name, its rows, and the parameters it reads."""

    name: str
    build: Callable[[Transcript], Sequence[Rows]]
    declare: Callable[[Shape], Sequence[Parameter]] | None = None

    def parameters(self, shape: Shape) -> Sequence[Parameter]:
        return () if self.declare is None else self.declare(shape)

    def rows(self, nlp: Transcript) -> Sequence[Rows]:
        return self.build(nlp)


def _equal_to_zero(count: int) -> Callable[[Window, Limits, Box], tuple[Array, Array]]:
    return lambda e, lim, area: (np.zeros(count), np.zeros(count))


def _defects(nlp: Transcript) -> Sequence[Rows]:
    X, xdot, xs = nlp.X, nlp.xdot, nlp.layout.x_scale  # noqa: N806
    total = sum(nlp.shape.intervals)
    defects = (X[:, 1:] - X[:, :-1] - nlp.half_steps() * (xdot[:, :-1] + xdot[:, 1:])) \
        / ca.repmat(ca.DM(xs), 1, total)
    return (Rows("dynamics defect", defects, 6, _equal_to_zero(6 * total)),)


def _between_knots(nlp: Transcript) -> Sequence[Rows]:
    middle = nlp.X[:, :-1] + nlp.half_steps() * nlp.xdot[:, :-1]  # each interval's P1
    intervals = nlp.shape.intervals

    def bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
        lo = [np.tile([box.x_min, box.y_min, e.surge_min(s, lim), lim.sway[0],
                       lim.yaw_rate[0]], n)
              for s, (box, n) in enumerate(zip(e.corridors, intervals, strict=True))]
        hi = [np.tile([box.x_max, box.y_max, lim.surge[1], lim.sway[1], lim.yaw_rate[1]], n)
              for box, n in zip(e.corridors, intervals, strict=True)]
        return np.concatenate(lo), np.concatenate(hi)

    return (Rows("bound between knots", middle[[0, 1, 3, 4, 5], :], 5, bounds),)


def _ahead_over_ground(nlp: Transcript) -> Sequence[Rows]:
    """Sailing ahead, over ground: the surge through the water plus the current's component
    along the heading (Window.surge_min)."""
    if not nlp.shape.environment:
        return ()
    X, cur = nlp.X, nlp.p["environment"][0:2]  # noqa: N806
    over = X[3, :] + cur[0] * ca.cos(X[2, :]) + cur[1] * ca.sin(X[2, :])
    K, first, S = nlp.knots, nlp.first, nlp.shape.segments  # noqa: N806

    def bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
        lo = np.full(K, -np.inf)
        for s in range(S):
            if e.is_ahead(s):
                lo[first[s]:first[s + 1] + 1] = 0.0
        return lo, np.full(K, np.inf)

    return (Rows("ahead over ground", over, 1, bounds),)


def _hull_in_area(nlp: Transcript) -> Sequence[Rows]:
    shape, first = nlp.shape, nlp.first
    edge = sorted({k for s in range(shape.segments)
                   if shape.near_edge is None or shape.near_edge[s]
                   for k in range(first[s], first[s + 1] + 1)})

    def bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
        # The corners are not polynomial in time, so no control-point argument bounds them
        # between knots; HULL_AREA_ALLOWANCE covers their bulge in practice, and the
        # verification samples them densely.
        a = area.shrunk(HULL_AREA_ALLOWANCE)
        return (np.tile([a.x_min, a.y_min], 4 * len(edge)),
                np.tile([a.x_max, a.y_max], 4 * len(edge)))

    return (Rows("hull inside the area", hull_corners(nlp.X[:, edge], shape.hull), 8, bounds,
                 None if len(edge) == nlp.knots else tuple(edge)),)


def _slowing(nlp: Transcript) -> Sequence[Rows]:
    """A final approach: the surge falls (or holds) from each knot to the next."""
    shape = nlp.shape
    if shape.slowing is None:
        return ()
    steps = [k for s in range(shape.segments) if shape.slowing[s]
             for k in nlp.interval_starts(s)]
    rises = nlp.X[3, [k + 1 for k in steps]] - nlp.X[3, steps]
    return (Rows("slowing on the final approach", rises, 1,
                 lambda e, lim, area: (np.full(len(steps), -np.inf), np.zeros(len(steps))),
                 tuple(steps)),)


def _acceleration(nlp: Transcript) -> Sequence[Rows]:
    if not nlp.shape.accel_bounds:
        return ()
    K = nlp.knots  # noqa: N806

    def bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
        big = 1e19
        pairs = [lim.surge_accel, lim.sway_accel, lim.yaw_accel]
        return (np.tile([p[0] if p else -big for p in pairs], K),
                np.tile([p[1] if p else big for p in pairs], K))

    return (Rows("acceleration bound", nlp.nu_dot, 3, bounds),)


def _lane_axes(shape: Shape) -> Sequence[Parameter]:
    """cos and sin of each segment's strip angle (1, 0 where it has none)."""
    if not shape.lanes:
        return ()

    def values(window: Window, weights: object) -> list[float]:
        out: list[float] = []
        for s in range(shape.segments):
            lane = window.lane(s)
            out += [1.0, 0.0] if lane is None else list(lane.axes[0])
        return out

    return (Parameter("lane_axes", 2 * shape.segments, values),)


def _berth_lane(nlp: Transcript) -> Sequence[Rows]:
    """Each segment's knots and middle control points on the strip's two axes (linear in
    x, y, so the strip holds between knots as the corridor does)."""
    shape = nlp.shape
    if not shape.lanes:
        return ()
    X, xdot, first, axes = nlp.X, nlp.xdot, nlp.first, nlp.p["lane_axes"]  # noqa: N806
    intervals, S = shape.intervals, shape.segments  # noqa: N806
    rows = []
    for s in range(S):
        c, sn = axes[2 * s], axes[2 * s + 1]
        ks, mid = range(first[s], first[s + 1] + 1), nlp.interval_starts(s)
        x, y = (ca.horzcat(X[i, ks], X[i, mid] + nlp.half_steps(s, 1) * xdot[i, mid])
                for i in (0, 1))
        rows.append(ca.vertcat(c * x + sn * y, -sn * x + c * y))

    def bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
        lo, hi = [], []
        for s in range(S):
            lane = e.lane(s)
            lo.append(np.tile([-np.inf, -np.inf] if lane is None
                              else [lane.along[0], lane.across[0]], 2 * intervals[s] + 1))
            hi.append(np.tile([np.inf, np.inf] if lane is None
                              else [lane.along[1], lane.across[1]], 2 * intervals[s] + 1))
        return np.concatenate(lo), np.concatenate(hi)

    return (Rows("berth lane", ca.horzcat(*rows), 2, bounds),)


def _start_time(shape: Shape) -> Sequence[Parameter]:
    """Among traffic, the time (s from the departure) of the window's first knot."""
    if not shape.traffic:
        return ()
    return (Parameter("start_time", 1, lambda window, weights: [window.start_time]),)


def _segment_clock(nlp: Transcript) -> Sequence[Rows]:
    """Segment s + 1 starts when segment s ends (rows in units of t_scale)."""
    if not nlp.shape.traffic:
        return ()
    S, C, T = nlp.shape.segments, nlp.C, nlp.T  # noqa: N806
    ticks = [C[s] - (C[s - 1] if s > 0 else 0.0) - T[s] for s in range(S - 1)]
    return (Rows("segment clock",
                 ca.horzcat(*ticks) / nlp.layout.t_scale if ticks else ca.SX(1, 0), 1,
                 _equal_to_zero(S - 1), tuple(nlp.first[1:S])),)


def _vessel_values(i: int) -> Callable[[Window, Weights], Sequence[float]]:
    """The numbers of the ``i``-th vessel's block (its position, time, velocity, heading and
    speed, Window.traffic_values)."""
    def values(window: Window, weights: Weights) -> Sequence[float]:
        return window.traffic_values[i]
    return values


def _traffic_parameters(shape: Shape) -> Sequence[Parameter]:
    """A vessel at constant velocity: its numbers (Window.traffic_values), a block each."""
    return tuple(Parameter(f"vessel_{i}", 8, _vessel_values(i))
                 for i, term in enumerate(shape.traffic) if term.parametric)


def _traffic(nlp: Transcript) -> Sequence[Rows]:
    if not nlp.shape.traffic:
        return ()
    tk, hk = nlp.knot_times()
    rows, at = traffic_clearance(nlp.shape, nlp.X, tk, hk, nlp.p, nlp.junction_steps())
    knots = np.asarray(at, dtype=int)

    def bounds(e: Window, lim: Limits, area: Box) -> tuple[Array, Array]:
        low = -np.asarray(e.traffic_slack)[knots] if e.traffic_slack else \
            np.zeros(rows.numel())
        return low, np.full(rows.numel(), np.inf)

    return (Rows("traffic clearance", rows, 1, bounds, at),)


def _colregs_side(nlp: Transcript) -> Sequence[Rows]:
    """The side of each vessel kept: normal . (own centre - (q + w (t_knot - t_ref))) <= bound
    at the rule's knot."""
    rules = nlp.shape.rules
    if not rules:
        return ()
    X = nlp.X  # noqa: N806
    tk, _ = nlp.knot_times()
    sides = ca.vertcat(*[
        rule.normal[0] * (X[0, rule.knot] - rule.q[0] - rule.w[0] * (tk[rule.knot] -
                                                                   rule.t_ref)) +
        rule.normal[1] * (X[1, rule.knot] - rule.q[1] - rule.w[1] * (tk[rule.knot] -
                                                                   rule.t_ref)) -
        rule.bound for rule in rules])
    return (Rows("COLREGs side", sides.T, 1,
                 lambda e, lim, area: (np.full(sides.numel(), -np.inf),
                                       np.zeros(sides.numel())),
                 tuple(rule.knot for rule in rules)),)


def _fairway_rows(name: str, kind: str) -> Callable[[Transcript], Sequence[Rows]]:
    """Rule 9's rows of one ``kind`` (:func:`asvtraj.traffic.fairways.fairway_rows`):
    ``normal . (centre - q) <= bound`` at each knot the window holds: own centre in a
    fairway's starboard half (``starboard``), or a crossing held square (``square``)."""
    def build(nlp: Transcript) -> Sequence[Rows]:
        held = [row for row in nlp.shape.fairway_rows if row.kind == kind]
        if not held:
            return ()
        X = nlp.X  # noqa: N806
        sides = ca.vertcat(*[row.normal[0] * (X[0, row.knot] - row.q[0]) +
                             row.normal[1] * (X[1, row.knot] - row.q[1]) - row.bound
                             for row in held])
        return (Rows(name, sides.T, 1,
                     lambda e, lim, area: (np.full(sides.numel(), -np.inf),
                                           np.zeros(sides.numel())),
                     tuple(row.knot for row in held)),)
    return build


RULE_NUMBERS = 7  # per zone and knot: normal (2), q (2), w (2), t_ref


def _rule_parameters(shape: Shape) -> Sequence[Parameter]:
    if not shape.rule_zones:
        return ()
    size = shape.rule_zones * (sum(shape.intervals) + 1) * RULE_NUMBERS
    return (Parameter("rule_rows", size, lambda window, weights: window.rule_values),)


def _replan_sides(nlp: Transcript) -> Sequence[Rows]:
    """A re-plan's COLREGs rows: every zone at every knot,
    normal . (own centre - (q + w (t_knot - t_ref))) <= bound, the numbers parameters and the
    bound the window's (inf where the zone holds no side at the knot)."""
    zones = nlp.shape.rule_zones
    if not zones:
        return ()
    K, X = nlp.knots, nlp.X  # noqa: N806
    tk, _ = nlp.knot_times()
    values = ca.reshape(nlp.p["rule_rows"], RULE_NUMBERS, zones * K)
    rows = []
    for z in range(zones):
        v = values[:, z * K:(z + 1) * K]
        dx = X[0, :] - v[2, :] - v[4, :] * (tk - v[6, :])
        dy = X[1, :] - v[3, :] - v[5, :] * (tk - v[6, :])
        rows.append(v[0, :] * dx + v[1, :] * dy)
    return (Rows("COLREGs side (re-plan)", ca.horzcat(*rows), 1,
                 lambda e, lim, area: (np.full(zones * K, -np.inf),
                                       np.asarray(e.rule_bounds, dtype=float)),
                 tuple(k for _ in range(zones) for k in range(K))),)


SLOWING_NUMBERS = 8  # per slowing: start (2), direction (2), from, to, aside, speed
SLOWING_GRADE = 1.0  # m/s more surge a knot may have per metre it lies outside a slowing


def _slowing_parameters(shape: Shape) -> Sequence[Parameter]:
    if not shape.apparent_slowings:
        return ()
    return (Parameter("slowings", shape.apparent_slowings * SLOWING_NUMBERS,
                      lambda window, weights: window.slowing_values),)


def _apparent_slowings(nlp: Transcript) -> Sequence[Rows]:
    """A readily apparent slowing (Rule 8, :mod:`asvtraj.traffic.actions`): at each of its
    knots (``Shape.slowing_knots``; every knot but the first, fixed, for a re-plan),
    surge - speed - G * (how far the centre lies outside the slowed stretch, along it and
    aside) <= 0, the stretch and the speed parameters
    (:func:`asvtraj.backend.colregs.slowing_values`). Wherever the boat is on the stretch it
    sails it slowly; elsewhere the row is slack."""
    n = nlp.shape.apparent_slowings
    if not n:
        return ()
    K, X = nlp.knots, nlp.X  # noqa: N806
    v = ca.reshape(nlp.p["slowings"], SLOWING_NUMBERS, n)
    every = tuple(range(1, K))
    rows, at = [], []
    for j in range(n):
        near = list(every if nlp.shape.slowing_knots is None else nlp.shape.slowing_knots[j])
        if not near:
            continue
        ax, ay, dx, dy, s0, s1, aside, speed = (v[i, j] for i in range(SLOWING_NUMBERS))
        rx, ry = X[0, near] - ax, X[1, near] - ay
        along, off = rx * dx + ry * dy, ry * dx - rx * dy
        outside = ca.fmax(s0 - along, 0.0) + ca.fmax(along - s1, 0.0) + \
            ca.fmax(ca.fabs(off) - aside, 0.0)
        rows.append(X[3, near] - speed - SLOWING_GRADE * outside)
        at += near
    if not rows:
        return ()
    m = len(at)
    return (Rows("apparent slowing", ca.horzcat(*rows), 1,
                 lambda e, lim, area: (np.full(m, -np.inf), np.zeros(m)), tuple(at)),)


def hull_corners(x: ca.SX, hull: tuple[float, float]) -> ca.SX:
    """(8, n): the hull's four corners (x, y in turn) at each column of states ``x``."""
    length, width = hull
    c, s = ca.cos(x[2, :]), ca.sin(x[2, :])
    rows = []
    for cx, cy in [(sx * length / 2, sy * width / 2) for sx in (1, -1) for sy in (1, -1)]:
        rows += [x[0, :] + c * cx - s * cy, x[1, :] + s * cx + c * cy]
    return ca.vertcat(*rows)


# The order of g: a new built-in family goes here (see the module docstring).
CONSTRAINT_FAMILIES: tuple[Family, ...] = (
    Family("dynamics defect", _defects),
    Family("bound between knots", _between_knots),
    Family("ahead over ground", _ahead_over_ground),
    Family("hull inside the area", _hull_in_area),
    Family("slowing on the final approach", _slowing),
    Family("acceleration bound", _acceleration),
    Family("berth lane", _berth_lane, _lane_axes),
    Family("segment clock", _segment_clock, _start_time),
    Family("traffic clearance", _traffic, _traffic_parameters),
    Family("COLREGs side", _colregs_side),
    Family("COLREGs side (re-plan)", _replan_sides, _rule_parameters),
    Family("apparent slowing", _apparent_slowings, _slowing_parameters),
    Family("fairway starboard side", _fairway_rows("fairway starboard side", "starboard")),
    Family("fairway crossing", _fairway_rows("fairway crossing", "square")),
)
