"""Simple passages tried before the search in space and time: the static route sailed at the
cruise speed or faster (one of the search's speeds), straight or with one sidestep round
the stretch where it meets the other vessels, to either side; or at the cruise speed but
slowed to half of it or a third over that stretch (a readily apparent slowing, Rule 8),
from a little before it; where it meets vessels far apart, a slowing for each in turn
(:func:`staged_slowing`). A whole route sailed slowly is left to the search, which slows
where it must: a whole harbour route sailed at half speed to let one ferry by was the
cheapest "simple" passage on Chelsea Piers, and a poor guess; so was one slowing over the
whole 340 m from the tug at the slip's mouth to the ferry up the river.

After the finite set of course offsets and speed factors of scenario-based MPC (Johansen,
Perez & Cristofaro 2016), but each candidate is a whole passage to the goal, not a reactive
step. The stretch of the route a candidate steps aside from is where the route, sailed at
that candidate's speed, comes within the clearance of a predicted footprint or enters a
rule's zone (for a stand-on vessel, until it is past: rejoining the route is a turn to
port); the sidestep leaves the route before it and rejoins after, ``offset`` m to the
side, its ramps turning :data:`RAMP_SLOPE` (about 34 deg, readily apparent, Rule 8). The
candidates are checked cheapest first, by the search's own cost
(:func:`asvtraj.frontend.spacetime.edge_cost`), each move against the static world and every
vessel and zone in space and time (:class:`~asvtraj.frontend.spacetime.TrafficSpace`); the
first that is free is the answer. A slow vessel ahead is then overtaken at a little over
the cruise speed rather than followed, which the tree search, growing from the start with
moves of a few metres, seldom finds.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from asvtraj.frontend.spacetime import Schedule, TrafficSpace, edge_cost
from asvtraj.geometry.shapes import arc_lengths
from asvtraj.world.space import DiscSpace

Array = NDArray[np.float64]
OFFSET_SHARES = (1.0, 1.5, 2.0, 3.0)  # of the clearance: how far aside a sidestep goes
# A slowing: the route sailed at these shares of the cruise speed (half or less: readily
# apparent, Rule 8) over the stretch it meets the vessels, from this many clearances before
# it, at the cruise speed elsewhere.
SLOW_SHARES = (0.5, 0.33)
SLOW_LEADS = (0.0, 1.0, 2.0, 4.0)
SLOW_STAGES = 4  # vessels met one after the other that each get a slowing of their own
RAMP_SLOPE = 1.5  # m along the route per metre aside, on the way out and back
LONGER = (0.0, 1.0, 2.0)  # ramps' lengths the sidestep also covers either side of the stretch
SAMPLE_S = 0.25  # s between the samples that find the stretch a route meets the vessels


def met_stretch(route: Array, speed: float, t0: float, traffic: TrafficSpace
                ) -> tuple[float, float] | None:
    """The arc lengths (m) between which ``route``, sailed at ``speed`` from ``t0``, is within
    the clearance of a footprint or inside a zone; None where it meets nothing."""
    cum = arc_lengths(route)
    s = np.append(np.arange(0.0, cum[-1], speed * SAMPLE_S), cum[-1])
    xy = np.column_stack([np.interp(s, cum, route[:, 0]), np.interp(s, cum, route[:, 1])])
    t = t0 + s / speed
    met = np.zeros(len(s), dtype=bool)
    for _, mask in traffic.meets(xy, t):
        met |= mask
    hit = np.nonzero(met)[0]
    if hit.size == 0:
        return None
    # A stand-on vessel (Rule 17(c)): the way back to the route is a turn to port, so not
    # before the vessel is past.
    past = [z.until for z in traffic.zones if z.box is None and math.isfinite(z.until)]
    end = max([float(s[hit[-1]])] + [min(float(cum[-1]), speed * (u - t0)) for u in past])
    return float(s[hit[0]]), end


def sidestepped(route: Array, stretch: tuple[float, float], offset: float,
                longer: float = 0.0) -> Array | None:
    """``route`` moved ``offset`` m to its left (negative: right) over ``stretch`` (arc
    lengths) and ``longer`` ramps' lengths more at either end (at the far end as much as
    there is room for), ramping out before and back after; None when there is no room to
    ramp out and back within the route."""
    cum = arc_lengths(route)
    ramp = RAMP_SLOPE * abs(offset)
    a0 = max(0.0, stretch[0] - (1.0 + longer) * ramp)
    a1 = a0 + ramp
    b0 = max(min(stretch[1] + longer * ramp, cum[-1] - ramp), a1)
    b1 = b0 + ramp
    if b1 > cum[-1] + 1e-9:
        return None
    knots = np.array([a0, a1, b0, b1])
    arcs = np.union1d(cum, knots)
    shift = np.interp(arcs, knots, [0.0, offset, offset, 0.0], left=0.0, right=0.0)
    legs = np.clip(np.searchsorted(cum, arcs, side="right") - 1, 0, len(route) - 2)
    d = route[legs + 1] - route[legs]
    d /= np.maximum(np.linalg.norm(d, axis=1), 1e-12)[:, None]
    base = np.column_stack([np.interp(arcs, cum, route[:, 0]),
                            np.interp(arcs, cum, route[:, 1])])
    shifted: Array = base + shift[:, None] * np.column_stack([-d[:, 1], d[:, 0]])
    return shifted


def slowed(route: Array, stretch: tuple[float, float], lead: float, share: float,
           cruise: float, t0: float) -> Schedule:
    """``route`` at the cruise speed but at ``share`` of it from ``lead`` m before
    ``stretch`` (arc lengths) to its end: a readily apparent slowing (Rule 8)."""
    cum = arc_lengths(route)
    a, b = max(0.0, stretch[0] - lead), min(float(cum[-1]), max(stretch[1], stretch[0]))
    arcs = np.union1d(cum, [a, b])
    points = np.column_stack([np.interp(arcs, cum, route[:, 0]),
                              np.interp(arcs, cum, route[:, 1])])
    slow = (arcs[1:] > a + 1e-9) & (arcs[:-1] < b - 1e-9)
    speeds = np.where(slow, share * cruise, cruise)
    return Schedule(points, t0 + np.concatenate([[0.0], np.cumsum(np.diff(arcs) / speeds)]))


def met_stretches(schedule: Schedule, cruise: float, traffic: TrafficSpace, join: float
                  ) -> list[tuple[float, float]]:
    """The stretches (arc lengths, m, in order) over which ``schedule``'s route, sailed at its
    times, is within the clearance of a footprint or inside a zone (sampled every
    :data:`SAMPLE_S` of sailing at ``cruise``), those less than ``join`` m apart joined into
    one: each is one meeting (with one vessel, or with several at once)."""
    route = schedule.points
    cum = arc_lengths(route)
    s = np.append(np.arange(0.0, cum[-1], cruise * SAMPLE_S), cum[-1])
    xy = np.column_stack([np.interp(s, cum, route[:, 0]), np.interp(s, cum, route[:, 1])])
    met = np.zeros(len(s), dtype=bool)
    for _, mask in traffic.meets(xy, schedule.time_at(s)):
        met |= mask
    out: list[tuple[float, float]] = []
    for k in np.nonzero(met)[0]:
        if out and float(s[k]) - out[-1][1] < join:
            out[-1] = (out[-1][0], float(s[k]))
        else:
            out.append((float(s[k]), float(s[k])))
    return out


def slowed_stages(route: Array, slowings: list[tuple[float, float, float]], cruise: float,
                  t0: float) -> Schedule:
    """``route`` at the cruise speed but at ``share`` of it over each ``(a, b, share)`` of
    ``slowings`` (arc lengths; where two overlap, the slower)."""
    cum = arc_lengths(route)
    arcs = np.union1d(cum, [x for a, b, _ in slowings for x in (a, b)])
    points = np.column_stack([np.interp(arcs, cum, route[:, 0]),
                              np.interp(arcs, cum, route[:, 1])])
    speeds = np.full(len(arcs) - 1, cruise)
    for a, b, share in slowings:
        inside = (arcs[1:] > a + 1e-9) & (arcs[:-1] < b - 1e-9)
        speeds = np.where(inside, np.minimum(speeds, share * cruise), speeds)
    return Schedule(points, t0 + np.concatenate([[0.0], np.cumsum(np.diff(arcs) / speeds)]))


def staged_slowing(route: Array, t0: float, cruise: float, traffic: TrafficSpace,
                   drag: Callable[[float], float] | None = None) -> Schedule | None:
    """A readily apparent slowing (Rule 8) for each vessel the route meets, one after the
    other: where the route at the cruise speed meets two vessels far apart (a tug leaving
    the harbour, then a ferry crossing up the river), one slowing over the whole stretch
    between them sails it all slowly, for longer than either needs. Here the first meeting
    is resolved by the cheapest slowing over it (the shares and leads of
    :data:`SLOW_SHARES` and :data:`SLOW_LEADS`) after which the route is clear up to its
    end, the boat cruises on, and the next meeting, found on the new timing, is resolved the
    same way; at most :data:`SLOW_STAGES` of them. None where a meeting has no such slowing
    or more remain (the caller checks the whole schedule)."""
    slowings: list[tuple[float, float, float]] = []
    schedule = slowed_stages(route, slowings, cruise, t0)
    join = traffic.clearance
    for _ in range(SLOW_STAGES):
        stretches = met_stretches(schedule, cruise, traffic, join)
        if not stretches:
            return schedule
        a, b = stretches[0]
        options: list[tuple[float, int, list[tuple[float, float, float]], Schedule]] = []
        for share in SLOW_SHARES:
            for lead in SLOW_LEADS:
                tried = [*slowings, (max(0.0, a - lead * join), max(a, b), share)]
                candidate = slowed_stages(route, tried, cruise, t0)
                options.append((_cost(candidate, cruise, drag), len(options), tried,
                                candidate))
        for _, _, tried, candidate in sorted(options, key=lambda o: o[:2]):
            after = met_stretches(candidate, cruise, traffic, join)
            if not after or after[0][0] > b:
                slowings, schedule = tried, candidate
                break
        else:
            return None
    return schedule if not met_stretches(schedule, cruise, traffic, join) else None


def slowed_free(route: Array, t0: float, cruise: float, space: DiscSpace,
                traffic: TrafficSpace, drag: Callable[[float], float] | None = None
                ) -> Schedule | None:
    """The cheapest readily apparent slowing of ``route`` (:func:`slowed`, the shares and
    leads of :data:`SLOW_SHARES` and :data:`SLOW_LEADS`) that the static ``space`` and the
    ``traffic`` allow; None when none is free (or the route meets no vessel at cruise)."""
    options: list[tuple[float, int, Schedule]] = []
    stretch = met_stretch(route, cruise, t0, traffic)
    if stretch is None:
        return None
    for share in SLOW_SHARES:
        for lead in SLOW_LEADS:
            schedule = slowed(route, stretch, lead * traffic.clearance, share, cruise, t0)
            options.append((_cost(schedule, cruise, drag), len(options), schedule))
    for _, _, schedule in sorted(options, key=lambda o: o[:2]):
        if traffic.schedule_free(schedule, space):
            return schedule
    return None


def _cost(schedule: Schedule, cruise: float, drag: Callable[[float], float] | None) -> float:
    """The search's steady cost of sailing ``schedule``, leg by leg at its own speeds."""
    legs = np.diff(arc_lengths(schedule.points))
    return sum(edge_cost(float(d), float(d / dt), cruise, drag)
               for d, dt in zip(legs, np.diff(schedule.times), strict=True) if d > 0.0)


def first_free(route: Array, t0: float, speeds: tuple[float, ...], cruise: float,
               space: DiscSpace, traffic: TrafficSpace,
               drag: Callable[[float], float] | None = None) -> tuple[Schedule | None, int]:
    """The cheapest candidate passage (see the module docstring) that the static ``space``
    and the ``traffic`` both allow, and how many were checked; None when none is free."""
    options: list[tuple[float, int, Schedule]] = []
    for speed in (s for s in speeds if s >= cruise * (1.0 - 1e-9)):
        stretch = met_stretch(route, speed, t0, traffic)
        shapes = [route] if stretch is None else \
            [sidestepped(route, stretch, sign * share * traffic.clearance, longer)
             for share in OFFSET_SHARES for sign in (1.0, -1.0) for longer in LONGER] + \
            [route]
        for path in shapes:
            if path is not None:
                length = float(arc_lengths(path)[-1])
                options.append((edge_cost(length, speed, cruise, drag), len(options),
                                Schedule(path, t0 + arc_lengths(path) / speed)))
    stretch = met_stretch(route, cruise, t0, traffic)
    if stretch is not None:  # slowing down, readily apparent, over the stretch
        for share in SLOW_SHARES:
            for lead in SLOW_LEADS:
                schedule = slowed(route, stretch, lead * traffic.clearance, share, cruise, t0)
                options.append((_cost(schedule, cruise, drag), len(options), schedule))
        # or for each vessel met in turn, where the route meets them far apart
        cruising = Schedule(route, t0 + arc_lengths(route) / cruise)
        if len(met_stretches(cruising, cruise, traffic, traffic.clearance)) > 1:
            staged = staged_slowing(route, t0, cruise, traffic, drag)
            if staged is not None:
                options.append((_cost(staged, cruise, drag), len(options), staged))
    for checked, (_, _, schedule) in enumerate(sorted(options, key=lambda o: o[:2]),
                                               start=1):
        if traffic.schedule_free(schedule, space):
            return schedule, checked
    return None, len(options)
