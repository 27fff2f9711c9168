"""What the front-end hands on about each segment (:class:`SegmentPlan`: its corridor, its
end, its intervals, a berth leg's extra bounds) and how a route is cut into segments.

What the back-end and the verification need to know about a segment travels in one frozen
record (OMPL's ``ProblemDefinition`` carries start, goal and objective to every planner in
the same way), so a new per-segment bound touches one producer and its consumers: its
corridor, where it ends on the route and whether the trajectory must pass exactly there (a
given waypoint, the goal) or may cross into the next box anywhere in their overlap (every
junction the front-end chose), its collocation intervals, and the extra bounds of a berth
leg or a final approach (a turned strip for the centre, a heading held near the moored or
arrival heading, a surge that may not rise).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from asvtraj.frontend.berth import Approach, Berth
from asvtraj.frontend.corridors import Link, Polyline
from asvtraj.frontend.route import split_evenly
from asvtraj.geometry.shapes import Box, Strip
from asvtraj.scenario.records import Scenario

Array = NDArray[np.float64]

INTERVAL_SPACING = 0.5  # m of route per collocation interval in a segment the front-end made,
MIN_INTERVALS = 4  # at least this many intervals, and at most optimizer.intervals. It is a
# first guess: the back-end refines any segment whose intervals come out too long
# (asvtraj.backend.strategies.refine).
INTERVAL_GUESS_S = 0.5  # s per interval where a segment's duration can be foreseen
# The first and the last segment get the intervals to turn on the spot between the start's
# heading and the route's, or the route's and the goal's: at half the yaw-rate limit, plus
# this long to start and stop turning.
PIVOT_EXTRA_S = 4.0


@dataclass(frozen=True)
class HeadingHold:
    """A segment whose heading stays within ``tol`` (rad) of the start's heading
    (``at_start``) or of the heading the route arrives at the goal with (a berth leg)."""

    at_start: bool
    tol: float


@dataclass(frozen=True)
class SegmentPlan:
    """What the front-end decided about one segment.

    ``end`` is where the segment ends on the route ((2,) m); with ``end_fixed`` the trajectory
    must pass exactly there (a given waypoint, the goal), otherwise only somewhere in the
    overlap of this corridor and the next. A segment cut from a longer one in the same box
    (for the time limit) ends on a *gate* instead: the line through ``end`` on which the
    coordinate ``gate`` (0: x, 1: y) is held, across the route; else the junction could slide
    along the route with nothing to choose between its places, and Ipopt would wander.
    ``intervals`` is its number of collocation intervals (None: the optimizer's setting).
    ``lane`` is a turned strip the centre must keep to as well as the ``corridor``;
    ``heading`` a heading bound (both for berth legs, :mod:`asvtraj.frontend.berth`).
    """

    corridor: Box
    end: Array
    end_fixed: bool = True
    gate: int | None = None  # the coordinate held at ``end`` when it is not fixed
    lane: Strip | None = None
    heading: HeadingHold | None = None
    intervals: int | None = None
    astern: bool = False  # a berth leg sailed astern
    slowing: bool = False  # the surge may not rise in it (a final approach, coming in slowing)

    def as_dict(self) -> dict[str, object]:
        """The segment as ``summary.json`` records it (so anyone can re-solve the problem)."""
        lane = None if self.lane is None else self.lane.as_dict()
        heading = None if self.heading is None else {
            "at_start": self.heading.at_start, "tol_deg": math.degrees(self.heading.tol)}
        return {"corridor": self.corridor.as_dict(), "end": [float(v) for v in self.end],
                "end_fixed": self.end_fixed, "gate": self.gate,
                "intervals": self.intervals, "astern": self.astern,
                "slowing": self.slowing, "lane": lane,
                "heading": heading}


def given_segments(route: Array, corridors: tuple[Box, ...]) -> tuple[SegmentPlan, ...]:
    """One segment per leg of ``route``, each ending at its fixed route point."""
    return tuple(SegmentPlan(box, np.asarray(end, dtype=float)) for box, end in
                 zip(corridors, route[1:], strict=True))


def intervals_for(length: float, cap: int, duration: float = 0.0) -> int:
    """Collocation intervals of a front-end segment holding ``length`` m of route that takes
    at least ``duration`` s (the first guess, see :data:`INTERVAL_SPACING`)."""
    by_time = math.ceil(duration / INTERVAL_GUESS_S)
    return int(min(max(cap, by_time),
                   max(MIN_INTERVALS, math.ceil(length / INTERVAL_SPACING), by_time)))


def chain_segments(links: Sequence[Link], route: Array, leg_time: Callable[[float], float],
                   time_max: float, cap: int, last_fixed: bool,
                   scheduled: tuple[Callable[[float, float], float], float] | None = None
                   ) -> list[SegmentPlan]:
    """The segments of a corridor chain along ``route``: one per box, or several in a row
    where a box holds more route than the boat sails within ``time_max`` (``leg_time(d)`` is
    the time it takes to sail d m) or, with ``scheduled`` (``(time, most)``: ``time(a, b)``
    the s a timing among traffic takes from arc length a to b), than that timing passes in
    ``most`` s: a slowing for another vessel is then cut as finely as its speed needs, so the
    back-end can hold it within the segments' time limit. Each
    junction is free, placed in the middle of the overlap; the last segment ends at the
    route's end (fixed when ``last_fixed``)."""
    line = Polyline(route)
    out: list[SegmentPlan] = []
    for i, link in enumerate(links):
        # Where this box's segments begin and end on the route: the junction before it (or
        # the route's start), the junction after it (or the route's end).
        begin = 0.0 if i == 0 else 0.5 * (link.start + links[i - 1].end)
        finish = line.length if i == len(links) - 1 else 0.5 * (links[i + 1].start + link.end)
        pieces = split_evenly(finish - begin, leg_time, time_max)
        if scheduled is not None:
            pieces = split_scheduled(begin, finish, pieces, *scheduled)
        for k in range(1, pieces + 1):
            s = begin + (finish - begin) * k / pieces
            last = i == len(links) - 1 and k == pieces
            out.append(SegmentPlan(link.box, line.at(s), end_fixed=last and last_fixed,
                                   gate=_gate(line, s) if k < pieces else None,
                                   intervals=intervals_for((finish - begin) / pieces, cap)))
    return out


def split_scheduled(begin: float, finish: float, pieces: int,
                     time: Callable[[float, float], float], most: float) -> int:
    """At least ``pieces`` equal pieces of the route from arc length ``begin`` to ``finish``,
    and as many more as it takes for each to be passed within ``most`` s by ``time``."""
    def longest(n: int) -> float:
        cuts = np.linspace(begin, finish, n + 1)
        return max(time(float(a), float(b)) for a, b in zip(cuts[:-1], cuts[1:], strict=True))

    while pieces < 10_000 and longest(pieces) > most:
        pieces += 1
    return pieces


def _gate(line: Polyline, s: float) -> int:
    """The coordinate to hold across the route at arc length ``s``: x where the route runs
    more east-west, y where it runs more north-south."""
    d = line.at(min(s + 1e-3, line.length)) - line.at(max(s - 1e-3, 0.0))
    return 0 if abs(d[0]) >= abs(d[1]) else 1


def with_pivots(segments: list[SegmentPlan], route: Array, scenario: Scenario,
                 cap: int) -> list[SegmentPlan]:
    """``segments`` with the first and the last given the time to turn on the spot at the
    start and at the goal (see :data:`PIVOT_EXTRA_S`)."""
    rate = 0.5 * min(abs(scenario.limits.yaw_rate[0]), abs(scenario.limits.yaw_rate[1]))

    def turn(heading: float, a: Array, b: Array) -> float:
        d = math.atan2(b[1] - a[1], b[0] - a[0])
        return abs((d - heading + math.pi) % (2.0 * math.pi) - math.pi)

    out = list(segments)
    for index, angle in ((0, turn(scenario.start.heading, route[0], route[1])),
                         (-1, turn(scenario.goal.heading + math.pi, route[-1], route[-2]))):
        seg = out[index]
        if seg.intervals is None or seg.heading is not None:
            continue
        need = angle / max(rate, 1e-9) + PIVOT_EXTRA_S
        out[index] = replace(seg, intervals=max(seg.intervals,
                                                math.ceil(need / INTERVAL_GUESS_S)))
    return out


def berth_segments(berth: Berth, leg_time: Callable[[float], float], time_max: float,
                    cap: int) -> list[SegmentPlan]:
    """The berth leg as segments: split where it is longer than the boat sails within
    ``time_max`` (slowly astern), each holding the heading and keeping to the leg's strip."""
    here, there = np.array(berth.pose.xy), berth.point
    a, b = (here, there) if berth.end == "start" else (there, here)
    length = float(np.linalg.norm(b - a))
    pieces = split_evenly(length, leg_time, time_max)
    hold = HeadingHold(berth.end == "start", berth.heading_tol)
    gate = 0 if abs(b[0] - a[0]) >= abs(b[1] - a[1]) else 1
    least = leg_time(length / pieces) + PIVOT_EXTRA_S  # slow, astern
    return [SegmentPlan(berth.corridor, a + (b - a) * k / pieces, end_fixed=False,
                        gate=gate if k < pieces else None, lane=berth.lane, heading=hold,
                        astern=berth.astern, intervals=intervals_for(length / pieces, cap, least))
            for k in range(1, pieces + 1)]


def approach_segments(approach: Approach, leg_time: Callable[[float], float],
                      cap: int) -> list[SegmentPlan]:
    """The two segments of a final approach (:class:`~asvtraj.frontend.berth.Approach`):
    the outer part, joined anywhere on its strip (its end gated across the line at the inner
    point), and the inner part, into the goal; each holds the heading near the arrival
    heading and the centre on its strip, and its surge never rises: the boat comes in
    slowing down, never speeding up again after the turn onto the line."""
    goal = np.array(approach.pose.xy)
    d = goal - approach.inner
    gate = 0 if abs(d[0]) >= abs(d[1]) else 1
    parts = []
    for lane, start, end, tol, fixed in (
            (approach.outer_lane, approach.outer, approach.inner, approach.outer_tol, False),
            (approach.inner_lane, approach.inner, goal, approach.inner_tol, True)):
        length = float(np.linalg.norm(end - start))
        parts.append(SegmentPlan(Box.around(lane.corners()), np.array(end, dtype=float),
                                 end_fixed=fixed, gate=None if fixed else gate, lane=lane,
                                 heading=HeadingHold(False, tol), slowing=True,
                                 intervals=intervals_for(length, cap, leg_time(length))))
    return parts
