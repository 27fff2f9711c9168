"""One NLP's structure (Betts 2010, Sec. 4.6): its :class:`Shape` (what fixes it), the
:class:`Layout` of the decision vector z = [X, F, T], the :class:`Window` of values that fill
it, its named :class:`ConstraintGroup` s, and the transcribed :class:`Nlp` itself
(:mod:`asvtraj.backend.transcription` builds it).

This module is longer than 400 lines: it is every record that fixes or fills one NLP, and a
reader of one needs the others beside it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from asvtraj.backend.dynamics import Hydro
from asvtraj.geometry.shapes import Box, Strip
from asvtraj.scenario.records import Limits
from asvtraj.scenario.vessel import Vessel
from asvtraj.traffic.fairways import FairwayRow
from asvtraj.traffic.sides import RuleRow

if TYPE_CHECKING:
    from asvtraj.backend.transcript import Transcript

Array = NDArray[np.float64]

STATE_BOUND_NAMES = ("corridor (x)", "corridor (y)", "heading", "surge bound", "sway bound",
                     "yaw-rate bound")


@dataclass(frozen=True)
class TrafficTerm:
    """One other vessel as the NLP holds it (``RouteProblem.traffic_terms``): its track's
    knots (t, x, y) and the footprint's direction (cos, sin) on each leg; its domain covered
    by a stadium, the points within ``reach`` less own ship's circumscribed radius of a
    segment ``half_length`` m either side of its centre along the vessel's direction, that
    centre ``offset`` (ahead, to port; m) from the vessel's; ``reach``, the least distance (m)
    own ship's centre keeps from that segment (own circumscribed radius + the stadium's
    radius + the domain's least distance); ``speed``, its fastest (m/s), for the allowance
    between knots."""

    knots: tuple[tuple[float, float, float], ...]
    directions: tuple[tuple[float, float], ...]  # one per leg (len(knots) - 1)
    half_length: float
    reach: float
    speed: float
    offset: tuple[float, float] = (0.0, 0.0)
    # A vessel at constant velocity: its track, direction and speed are parameters
    # (Window.traffic_values) rather than numbers in the NLP (knots and directions empty).
    parametric: bool = False


@dataclass(frozen=True, kw_only=True)
class Shape:
    """What fixes the NLP's structure; everything else is bounds and parameters. Built by
    keyword (:func:`asvtraj.backend.windows.nlp_for`); hashable, so one transcription serves
    every solve of the same shape in a process."""

    hydro: Hydro
    model: str
    objective: str
    intervals: tuple[int, ...]  # per segment
    hull: tuple[float, float]  # length, width
    accel_bounds: bool = False
    lanes: bool = False  # rows for turned strips (and their angles as parameters)
    formulation: str = "paper"  # paper | asvtraj: the objective's form (asvtraj.backend.problem)
    # Per segment: whether its corridor comes near enough to the area's edge for the hull's
    # corners to need holding inside (None: every segment's).
    near_edge: tuple[bool, ...] | None = None
    environment: bool = False  # a current or wind (its four numbers as parameters)
    # Per segment: whether its surge may not rise from knot to knot (a final approach); None:
    # no segment's.
    slowing: tuple[bool, ...] | None = None
    traffic: tuple[TrafficTerm, ...] = ()  # other vessels (the window's start time a parameter)
    own_speed: float = 0.0  # m/s over ground at most: the allowance between knots with traffic
    rules: tuple[RuleRow, ...] = ()  # the COLREGs side kept at given knots (with traffic)
    # Rule 9: knots held in a fairway's starboard half (asvtraj.traffic.fairways)
    fairway_rows: tuple[FairwayRow, ...] = ()
    # Per traffic term, the knots that get its clearance rows: those whose corridor comes
    # within reach of the vessel's path (asvtraj.backend.colregs.near_knots); None: all.
    traffic_knots: tuple[tuple[int, ...], ...] | None = None
    # A re-plan's COLREGs rows: this many zones, each a row at every knot whose numbers are
    # parameters (asvtraj.backend.families), so that re-plans share one NLP.
    rule_zones: int = 0
    # Readily apparent slowings (Rule 8): this many, each a row at its knots (slowing_knots)
    # whose numbers are parameters (asvtraj.backend.families, *apparent slowing*).
    apparent_slowings: int = 0
    # Per slowing, the knots that get its row (asvtraj.backend.colregs.slowing_knots); None:
    # every knot but the first.
    slowing_knots: tuple[tuple[int, ...], ...] | None = None
    # Constraint families beyond the built-in ones (asvtraj.backend.families), transcribed
    # after them: how a user adds a constraint without editing the package.
    extra_constraints: tuple[ConstraintFamily, ...] = ()

    @property
    def segments(self) -> int:
        return len(self.intervals)


@dataclass(frozen=True)
class Weights:
    """The objective's numbers (asvtraj.backend.problem): lambda; for the asvtraj formulation the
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
    start_time: float = 0.0  # s from the departure: when the first knot is
    # Per segment, its time held fixed (s; a local refinement between the states of an
    # answer, asvtraj.backend.refinement); None: free, up to limits.segment_time_max.
    durations: tuple[float, ...] | None = None
    # Per traffic term read from parameters (a vessel at constant velocity): x0, y0, t0 (a
    # position and when), vx, vy, cos and sin of its heading, and its speed (m/s).
    traffic_values: tuple[tuple[float, ...], ...] = ()
    # (state, knot, least, most): a state held at a knot (a readily apparent action, Rule 8:
    # 2 the heading, rad unwrapped; 3 the surge, m/s).
    held: tuple[tuple[int, int, float, float], ...] = ()
    # A re-plan's COLREGs rows, every zone at every knot (Shape.rule_zones): per zone and
    # knot the normal, q and w (2 each) and t_ref; and the bound (inf where none is held).
    rule_values: tuple[float, ...] = ()
    rule_bounds: tuple[float, ...] = ()
    # The apparent slowings' numbers (Shape.apparent_slowings;
    # asvtraj.backend.colregs.slowing_values).
    slowing_values: tuple[float, ...] = ()
    # A re-plan's first seconds: per knot, how far (m) the traffic clearance may fall short
    # (the boat may already be nearer a vessel, as now observed, than its domain; empty: 0)
    traffic_slack: tuple[float, ...] = ()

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
    """Where each variable sits in z, and its scale. With ``clocks`` (an NLP among
    traffic) z ends in each segment's start time after the first, from the window's start:
    knot times then depend on two variables each, not on every earlier segment time, and
    the clearance rows' derivatives stay sparse."""

    intervals: tuple[int, ...]  # per segment
    x_scale: Array  # (6,)
    f_scale: Array  # (2,)
    t_scale: float
    clocks: bool = False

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

    @property
    def clock_scale(self) -> float:
        """The clocks' scale: the segment time's, times the number of segments."""
        return self.t_scale * self.segments

    def pack(self, X: Array, F: Array, T: Array) -> Array:  # noqa: N803
        """z from states, thrusts and segment times (the clocks, with them, the times'
        running sums; for bounds, the sums of the segment times' bounds, which bound them)."""
        T = np.asarray(T, float)  # noqa: N806
        parts = [(X / self.x_scale).ravel(), (F / self.f_scale).ravel(), T / self.t_scale]
        if self.clocks:
            parts.append(np.cumsum(T)[:-1] / self.clock_scale)
        return np.concatenate(parts)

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
        if i < 8 * K + self.segments:
            return "segment time", i - 8 * K
        return "segment clock", i - 8 * K - self.segments + 1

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
        if e.durations is not None:
            lo_t = hi_t = np.asarray(e.durations, dtype=float)
        for state, knot, lo, hi in e.held:  # a readily apparent action (Rule 8)
            if lo_x[knot, state] == hi_x[knot, state]:
                continue  # a fixed state (the start, or where a window ends): as it is
            lo_x[knot, state] = max(lo_x[knot, state], lo)
            hi_x[knot, state] = min(hi_x[knot, state], hi)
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
class Rows:
    """What a constraint family adds to g: ``rows`` (an SX matrix, read column by column:
    ``per`` rows a knot or interval), their ``bounds`` for a window, and the NLP's knot of
    each column (None: column n is knot n). Named for the diagnosis of a failed solve."""

    name: str
    rows: ca.SX
    per: int
    bounds: Bounds
    knots: tuple[int, ...] | None = None


@dataclass(frozen=True)
class Parameter:
    """One named block of the NLP's parameter vector p (rockit's ``stage.parameter()``):
    its ``size`` and the numbers a solve fills it with, from the window and the weights."""

    name: str
    size: int
    values: Callable[[Window, Weights], Sequence[float]]


class ConstraintFamily(Protocol):
    """A kind of constraint the transcription adds (Drake's constraint objects added to a
    program): the parameters it needs, declared from the problem's shape, and its rows,
    built from the variables of :class:`~asvtraj.backend.transcript.Transcript`. A family
    that does not apply to a shape declares nothing and returns no rows. Families must be
    hashable (a frozen dataclass, or a module-level instance), as shapes are."""

    @property
    def name(self) -> str: ...  # read-only: a frozen dataclass's field satisfies it

    def parameters(self, shape: Shape) -> Sequence[Parameter]: ...

    def rows(self, nlp: Transcript) -> Sequence[Rows]: ...


@dataclass(frozen=True)
class ParameterLayout:
    """Where each named parameter sits in p: the blocks in order. Every consumer reads p by
    name (:meth:`of` for the symbols, :meth:`values` for a solve's numbers)."""

    blocks: tuple[Parameter, ...]

    @property
    def size(self) -> int:
        return sum(b.size for b in self.blocks)

    def slices(self) -> Mapping[str, slice]:
        out, start = {}, 0
        for b in self.blocks:
            out[b.name] = slice(start, start + b.size)
            start += b.size
        return out

    def of(self, p: ca.SX) -> dict[str, ca.SX]:
        """The blocks of the symbolic ``p``, by name."""
        return {name: p[where] for name, where in self.slices().items()}

    def values(self, window: Window, weights: Weights) -> Array:
        """The numbers of one solve, block after block."""
        out: list[float] = []
        for b in self.blocks:
            numbers = list(b.values(window, weights))
            if len(numbers) != b.size:
                raise ValueError(f"parameter {b.name!r} has {b.size} numbers, got "
                                 f"{len(numbers)}")
            out += numbers
        return np.array(out, dtype=float)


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
    parameter_layout: ParameterLayout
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
        """The parameter vector of one solve (:class:`ParameterLayout`)."""
        return self.parameter_layout.values(window, weights)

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
