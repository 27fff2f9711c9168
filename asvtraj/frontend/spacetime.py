"""Planning in space and time: a route and a timing that keep clear of every predicted hull.

With other vessels about, where the boat is matters only together with when. The search
grows a tree of states (x, y, t) from the start at t = 0; a move from a state sails a
straight line at one of a few speeds the boat can make (:func:`speed_choices`, from a third
of the cruise speed to a little over it), so its end time follows from its length. A move
is valid when the static world lets the planner's disc sweep it (the same capsule test the
RRT* makes) and the other vessels let it too (:class:`TrafficSpace`: the disc's centre keeps
the safety distance, and more, from every predicted footprint at the same instant, and stays
out of every COLREGs zone, :mod:`asvtraj.traffic.rules`). Each new state takes the parent
and speed that reach it cheapest, by the back-end's own steady cost of sailing a metre at a
speed (:func:`edge_cost`, least at the cruise speed), so the tree prefers cruising, slows
down where it must and speeds up a little where that lets it pass ahead. The tree is not
rewired (a state's time depends on its parent: moving it would move the times of all below
it); the answer is shortened afterwards, every shortcut checked in space and time.

Terms: a *state* is a tree vertex (x, y, t); a *schedule* is the answer, the route's vertices
and the time the boat passes each (:class:`Schedule`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asvtraj.errors import Status
from asvtraj.frontend.sampling import NeighbourIndex, Sampler
from asvtraj.geometry.shapes import arc_lengths
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import speed
from asvtraj.traffic.clearance import in_vessel_frame
from asvtraj.traffic.domains import ShipDomain
from asvtraj.traffic.rules import Zone
from asvtraj.world.space import DiscSpace

Array = NDArray[np.float64]
SPEED_SHARES = (1.25, 1.0, 0.75, 0.45, 0.33)  # of the cruise speed: the moves' speeds
SAMPLE_GAP = 0.25  # m of relative motion (own and the vessel's) between two checks of a move
TIMING_SLACK_S = 2.0  # s: each footprint is also held where it will be, and was, this long
GOAL_TRIES = 0.1  # share of the samples drawn at the goal
NEAR = 6  # candidates for a new state's parent, nearest first


@dataclass(frozen=True)
class TrafficSpace:
    """What the other vessels let own ship's centre do: keep the planner's disc (``radius``)
    out of each one's domain (:class:`~asvtraj.traffic.domains.ShipDomain`, one a vessel;
    none: its bare footprint), that domain stretched by :data:`TIMING_SLACK_S` of the
    vessel's way at bow and stern (so a plan a little early or late still keeps clear), and
    stay out of every rule's zone."""

    vessels: tuple[TrafficVessel, ...]
    radius: float
    zones: tuple[Zone, ...] = ()
    domains: tuple[ShipDomain, ...] = ()

    @cached_property
    def vessel_domains(self) -> tuple[ShipDomain, ...]:
        """Each vessel's domain (its bare footprint's where none is given)."""
        return self.domains or tuple(ShipDomain.round(0.0) for _ in self.vessels)

    @property
    def clearance(self) -> float:
        """m from a vessel's footprint abeam that the disc's centre keeps, at the most: how
        far aside a passage steps (:mod:`asvtraj.frontend.sidesteps`)."""
        return self.radius + max((max(d.port, d.starboard) for d in self.vessel_domains),
                                 default=0.0)

    @cached_property
    def _speeds(self) -> tuple[float, ...]:
        """m/s, each vessel's (read once: every move the search tries asks)."""
        return tuple(speed(v) for v in self.vessels)

    @cached_property
    def _zone_names(self) -> tuple[str, ...]:
        """Each zone's description (made once: :meth:`meets` names every zone per move)."""
        return tuple(z.describe() for z in self.zones)

    def samples(self, a: Array, ta: float, b: Array, tb: float) -> tuple[Array, Array]:
        fastest = max(self._speeds, default=0.0)
        travel = float(np.hypot(*(b - a))) + fastest * (tb - ta)
        n = max(2, math.ceil(travel / SAMPLE_GAP) + 1)
        s = np.linspace(0.0, 1.0, n)
        return a + s[:, None] * (b - a), ta + s * (tb - ta)

    def meets(self, pts: Array, ts: Array) -> Iterator[tuple[str, NDArray[np.bool_]]]:
        """Each vessel (by name) and rule (described) with where, among own centre's
        positions ``pts`` ((N, 2)) at times ``ts`` ((N,)), it is met: within the clearance of
        the stretched footprint, or inside the zone. Each vessel's frame is computed once, for
        its footprint and its rules alike."""
        frames: dict[int, Array] = {}
        for v, u, dom in zip(self.vessels, self._speeds, self.vessel_domains, strict=True):
            frames[id(v)] = local = in_vessel_frame(pts, ts, v)
            yield v.name, dom.distance(local, v.length, v.width, u * TIMING_SLACK_S) < \
                self.radius + dom.least
        for z, name in zip(self.zones, self._zone_names, strict=True):
            yield name, z.inside(pts, ts, frames.get(id(z.vessel)))

    def first_conflict(self, a: ArrayLike, ta: float, b: ArrayLike, tb: float
                       ) -> tuple[str, float] | None:
        """The first vessel or rule a straight move from ``a`` at ``ta`` to ``b`` at ``tb``
        meets, and when: (name, t); None when it meets none."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        pts, ts = self.samples(a, ta, b, tb)
        found: tuple[str, float] | None = None
        for name, met in self.meets(pts, ts):
            if met.any() and (found is None or ts[met][0] < found[1]):
                found = (name, float(ts[met][0]))
        return found

    def move_free(self, a: ArrayLike, ta: float, b: ArrayLike, tb: float) -> bool:
        return self.first_conflict(a, ta, b, tb) is None

    def schedule_conflict(self, schedule: Schedule) -> tuple[str, float] | None:
        """The first vessel or rule a schedule's moves meet, and when (None: none)."""
        p, t = schedule.points, schedule.times
        for i in range(len(p) - 1):
            hit = self.first_conflict(p[i], t[i], p[i + 1], t[i + 1])
            if hit is not None:
                return hit
        return None

    def schedule_free(self, schedule: Schedule, space: DiscSpace) -> bool:
        """Whether the static ``space`` lets the planner's disc sweep the schedule's route
        and the other vessels let it sail it at its times."""
        p = schedule.points
        return all(space.segment_free(a, b) for a, b in zip(p[:-1], p[1:], strict=True)) \
            and self.schedule_conflict(schedule) is None


def speed_choices(cruise: float, top: float) -> tuple[float, ...]:
    """The speeds (m/s) a move may sail at: shares of the cruise speed, at most ``top``."""
    return tuple(sorted({min(share * cruise, top) for share in SPEED_SHARES}, reverse=True))


def edge_cost(length: float, v: float, cruise: float,
              drag: Callable[[float], float] | None = None) -> float:
    """The steady cost of sailing ``length`` m at ``v`` m/s, in metres at cruise: per metre
    the thrust's square over the time it takes (``drag(v)^2 / v``) plus the time term, its
    weight the one that makes the sum least at the cruise speed (as the back-end's objective
    in straight running), normalised to 1 there. With linear drag (``drag`` None, or the
    paper's boat) that is (v / c + c / v) / 2; the real boat's quadratic drag makes sailing
    off the cruise speed dearer."""
    if drag is None:
        return length * 0.5 * (v / cruise + cruise / v)

    def effort(s: float) -> float:
        return drag(s) ** 2 / s

    h = 1e-4 * cruise
    weight = cruise ** 2 * (effort(cruise + h) - effort(cruise - h)) / (2.0 * h)
    return length * (effort(v) + weight / v) / (effort(cruise) + weight / cruise)


@dataclass(frozen=True)
class Schedule:
    """A route and its timing: the boat passes ``points[i]`` ((N, 2)) at ``times[i]`` s."""

    points: Array
    times: Array

    def time_at(self, arc: Array) -> Array:
        """The time (s) the boat passes each arc length ``arc`` along the route."""
        return np.interp(arc, arc_lengths(self.points), self.times)

    def as_dict(self) -> dict[str, object]:
        return {"points": self.points.tolist(), "times": self.times.tolist()}


@dataclass(frozen=True)
class TimedResult:
    """How the search in space and time ended: ``status`` ok (``schedule`` is the answer) or
    ``traffic_conflict`` (``conflict`` names the vessel or rule that most often blocked it,
    and the time), with the search's size."""

    status: Status
    schedule: Schedule | None
    iterations: int
    states: int
    elapsed_s: float
    conflict: tuple[str, float] | None = None


def plan_timed(space: DiscSpace, traffic: TrafficSpace, start: ArrayLike, goal: ArrayLike,
               speeds: tuple[float, ...], cruise: float, rng: np.random.Generator,
               step: float, iterations: int = 4000,
               time_budget_s: float | None = None, t0: float = 0.0,
               drag: Callable[[float], float] | None = None) -> TimedResult:
    """A schedule from ``start`` (at ``t0`` s) to ``goal`` that the static ``space`` and the
    ``traffic`` both allow (see the module docstring); the tree grows by moves of at most
    ``step`` m, samples from ``rng``. It runs until a first answer, then as many iterations
    again (at least 300) for a cheaper one, within ``iterations`` and the time budget."""
    started = time.perf_counter()
    start, goal = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    points = np.empty((iterations + 1, 2))  # the states' positions, a prefix in use
    points[0] = start
    n_states = 1
    times, costs, parents = [t0], [0.0], [-1]
    index = NeighbourIndex(points)
    sampler = Sampler(space.bounds, start, goal, rng)
    blocked: dict[str, list[float]] = {}
    best: tuple[float, int, float] | None = None  # cost, parent state, arrival time
    settle_at = iterations
    per_metre = {v: edge_cost(1.0, v, cruise, drag) for v in speeds}  # (linear in length)

    def valid(i: int, b: Array, tb: float) -> bool:
        if not space.segment_free(points[i], b):
            return False
        conflict = traffic.first_conflict(points[i], times[i], b, tb)
        if conflict is not None:
            blocked.setdefault(conflict[0], []).append(conflict[1])
        return conflict is None

    def try_goal(i: int) -> None:
        nonlocal best, settle_at
        d = float(np.hypot(*(goal - points[i])))
        if d > step:
            return
        for v in speeds:
            cost = costs[i] + d * per_metre[v]
            if best is not None and cost >= best[0]:
                continue
            if valid(i, goal, times[i] + d / v):
                if best is None:
                    settle_at = min(iterations, 2 * it + 300)
                best = (cost, i, times[i] + d / v)

    it = 0
    try_goal(0)
    while it < min(iterations, settle_at):
        if time_budget_s is not None and time.perf_counter() - started > time_budget_s:
            break
        it += 1
        bias, q = sampler.uniform()
        q = goal if bias < GOAL_TRIES else q
        n = index.nearest(q, n_states)
        d = float(np.hypot(*(q - points[n])))
        if d < 1e-9:
            continue
        new = points[n] + (q - points[n]) * min(1.0, step / d)
        if not space.is_free(new):
            continue
        near = index.within(new, 1.5 * step, n_states)
        candidates = sorted(near, key=lambda j: float(np.hypot(*(new - points[j]))))[:NEAR]
        options = []
        for j in candidates:
            length = float(np.hypot(*(new - points[j])))
            options += [(costs[j] + length * per_metre[v], j,
                         times[j] + length / v)
                        for v in speeds]
        chosen = next((o for o in sorted(options) if valid(o[1], new, o[2])), None)
        if chosen is None:
            continue
        points[n_states] = new
        n_states += 1
        costs.append(chosen[0])
        times.append(chosen[2])
        parents.append(chosen[1])
        try_goal(n_states - 1)
    elapsed = time.perf_counter() - started
    if best is None:
        worst = max(blocked.items(), key=lambda kv: len(kv[1]), default=None)
        conflict = None if worst is None else (worst[0], float(np.median(worst[1])))
        return TimedResult(Status.TRAFFIC_CONFLICT, None, it, n_states, elapsed, conflict)
    chain, k = [], best[1]
    while k >= 0:
        chain.append(k)
        k = parents[k]
    chain.reverse()
    route = np.array([points[k] for k in chain] + [goal])
    stamps = np.array([times[k] for k in chain] + [best[2]])
    schedule = shortcut(Schedule(route, stamps), space, traffic, speeds)
    return TimedResult(Status.OK, schedule, it, n_states, time.perf_counter() - started)


def shortcut(schedule: Schedule, space: DiscSpace, traffic: TrafficSpace,
             speeds: tuple[float, ...]) -> Schedule:
    """``schedule`` with each vertex joined straight to the farthest later one it can reach at
    a speed within ``speeds``' range, passing it at the same time, the move free in space and
    time: fewer corners, the same timing where it mattered."""
    p, t = schedule.points, schedule.times
    slowest, fastest = min(speeds), max(speeds)
    keep, i = [0], 0
    while i < len(p) - 1:
        j = len(p) - 1
        while j > i + 1:
            length, duration = float(np.hypot(*(p[j] - p[i]))), float(t[j] - t[i])
            v = length / duration if duration > 0 else math.inf
            if slowest * 0.99 <= v <= fastest * 1.01 and space.segment_free(p[i], p[j]) \
                    and traffic.move_free(p[i], t[i], p[j], t[j]):
                break
            j -= 1
        keep.append(j)
        i = j
    return Schedule(p[keep], t[keep])

