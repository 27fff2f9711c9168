"""Simple passages tried before the search in space and time: the static route sailed at the
cruise speed or faster (one of the search's speeds), straight or with one sidestep round
the stretch where it meets the other vessels, to either side; or at the cruise speed but
slowed to 0.45 of it or a third over that stretch (a readily apparent slowing, Rule 8),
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
moves of a few metres, seldom finds. Beside the fixed sidesteps, each vessel gets a pass
abeam to either side (:func:`passed_abeam`): a lane beside its track that keeps its
domain, which holds in a narrow channel where a sidestep from a diagonal route runs into
the bank; so the choice between overtaking and following is the cost's, on the route, not
the RRT*'s seed.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import shapely
from numpy.typing import NDArray

from asvtraj.frontend.spacetime import TIMING_SLACK_S, Schedule, TrafficSpace, edge_cost
from asvtraj.geometry.shapes import arc_lengths
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import axes
from asvtraj.scenario.tracks import speed as speed_of
from asvtraj.traffic.clearance import in_vessel_frame
from asvtraj.traffic.domains import ShipDomain
from asvtraj.world.space import DiscSpace

Array = NDArray[np.float64]
OFFSET_SHARES = (1.0, 1.5, 2.0, 3.0)  # of the clearance: how far aside a sidestep goes
# A slowing: the route sailed at these shares of the cruise speed (under half: readily
# apparent, Rule 8, with room for the back-end's hold, asvtraj.traffic.actions.SPEED_HELD)
# over the stretch it meets the vessels, from this many clearances before it, at the cruise
# speed elsewhere.
SLOW_SHARES = (0.45, 0.33)
SLOW_LEADS = (0.0, 1.0, 2.0, 4.0)
SLOW_STAGES = 4  # vessels met one after the other that each get a slowing of their own
RAMP_SLOPE = 1.5  # m along the route per metre aside, on the way out and back
LONGER = (0.0, 1.0, 2.0)  # ramps' lengths the sidestep also covers either side of the stretch
SAMPLE_S = 0.25  # s between the samples that find the stretch a route meets the vessels
# A pass abeam (passed_abeam): the route's samples it is shaped on (m apart), what it keeps
# beyond the vessel's domain on its side (m, for the checks' sampling), the shares of the
# cruise speed it sails the way out at, and how far (m) its shape may stray from the kept
# vertices.
ABEAM_SPACING = 0.5
ABEAM_MARGIN = 0.25
ABEAM_LEADS = (1.0, 0.45, 0.33)
ABEAM_TOLERANCE = 0.05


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


def passed_abeam(route: Array, stretch: tuple[float, float], vessel: TrafficVessel,
                 domain: ShipDomain, radius: float, side: float, speed: float,
                 lead_speed: float, t0: float) -> Schedule | None:
    """``route`` pushed out to ``side`` of ``vessel`` (+1: its port, -1: its starboard)
    wherever own ship, abeam of the vessel's domain (its length, and the timing's slack of
    :data:`~asvtraj.frontend.spacetime.TIMING_SLACK_S`), would come nearer its hull than the
    domain's distance on that side and the planner's disc of ``radius``; ramping out and
    back at :data:`RAMP_SLOPE` (steeper where the route's ends leave no room). Sailed at
    ``lead_speed`` on the way out (at least up to ``stretch``, the arc lengths where the
    route meets the vessels) and at ``speed`` from there. None where the route keeps that
    far already.

    Unlike :func:`sidestepped`, which moves the route a fixed distance from itself, this
    holds a lane beside the vessel's track: a route that runs diagonally up a channel
    while it overtakes a slow vessel keeps clear of it without being pushed into the far
    bank where it is already clear. Where the boat begins near the vessel, the slower
    ``lead_speed`` lets it move out before it closes."""
    cum = arc_lengths(route)
    arcs = np.union1d(cum, np.arange(0.0, cum[-1], ABEAM_SPACING))
    pts = np.column_stack([np.interp(arcs, cum, route[:, 0]), np.interp(arcs, cum, route[:, 1])])
    reach = 0.5 * vessel.width + (domain.port if side > 0 else domain.starboard) + radius + \
        ABEAM_MARGIN
    beyond = 0.5 * vessel.width + (domain.starboard if side > 0 else domain.port) + radius + \
        ABEAM_MARGIN  # the domain's far side: a boat beyond it is not pushed across
    slack = speed_of(vessel) * TIMING_SLACK_S + radius + ABEAM_MARGIN
    along = (-0.5 * vessel.length - domain.astern - slack,
             0.5 * vessel.length + domain.ahead + slack)
    ends = np.minimum(arcs, cum[-1] - arcs) / RAMP_SLOPE
    lead = arcs <= stretch[0]
    for _ in range(2):  # the way out sailed slowly moves the vessel on: shaped again after it
        t = t0 + np.concatenate([[0.0], np.cumsum(np.diff(arcs) / np.where(
            lead[1:], lead_speed, speed))])
        local = in_vessel_frame(pts, t, vessel)
        # abeam of the domain (its length, and the timing's slack): the lane is held there
        inside = np.nonzero((local[:, 0] >= along[0]) & (local[:, 0] <= along[1]) &
                            (side * local[:, 1] > -beyond))[0]
        if inside.size == 0:
            return None
        need = np.maximum(reach - side * local[inside, 1], 0.0)
        if not need.any():
            return None
        # The push at every sample: the most any sample of the stretch needs, less a ramp's
        # worth of its distance along the route (a cone), and no more than the ends allow.
        span = float(need.max()) * RAMP_SLOPE
        near = np.nonzero((arcs >= arcs[inside[0]] - span) &
                          (arcs <= arcs[inside[-1]] + span))[0]
        shift = np.zeros(len(arcs))
        shift[near] = np.max(need[None, :] - np.abs(arcs[near, None] - arcs[None, inside])
                             / RAMP_SLOPE, axis=1)
        shift = np.clip(shift, 0.0, ends)
        # the way out: up to where the push first stops growing
        rising = np.diff(shift) > 1e-9
        out = int(np.argmax(rising))
        out += int(np.argmin(rising[out:])) if not rising[out:].all() else len(rising) - out
        lead = arcs <= max(arcs[out], stretch[0])
    _, c, s = axes(vessel, t[np.clip(np.arange(len(arcs)), inside[0], inside[-1])])
    pushed = pts + side * shift[:, None] * np.column_stack([-s, c])
    keep = _kept_vertices(pushed)
    pushed, lead = pushed[keep], lead[keep]
    legs = np.hypot(*np.diff(pushed, axis=0).T)
    times = t0 + np.concatenate([[0.0], np.cumsum(legs / np.where(lead[1:], lead_speed,
                                                                   speed))])
    return Schedule(pushed, times)


def _kept_vertices(points: Array) -> NDArray[np.intp]:
    """Indices of the vertices of the polyline ``points`` that hold its shape within
    :data:`ABEAM_TOLERANCE` (Douglas-Peucker, shapely's: a subset of the vertices)."""
    kept = shapely.simplify(shapely.LineString(points), ABEAM_TOLERANCE,
                            preserve_topology=False)
    index = {(float(x), float(y)): i for i, (x, y) in enumerate(points)}
    return np.array(sorted({index[(float(x), float(y))]
                            for x, y in shapely.get_coordinates(kept)}), dtype=np.intp)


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
        if stretch is not None:  # or a lane abeam of each vessel met, out of its domain
            for v, domain in zip(traffic.vessels, traffic.vessel_domains, strict=True):
                for side in (1.0, -1.0):
                    for share in ABEAM_LEADS:
                        passed = passed_abeam(route, stretch, v, domain, traffic.radius, side,
                                              speed, min(speed, share * cruise), t0)
                        if passed is not None:
                            options.append((_cost(passed, cruise, drag), len(options),
                                            passed))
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
