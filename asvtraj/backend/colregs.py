"""The other vessels in the back-end: the front-end's timing (its schedule) as a clock on the
route, where the knots of a window are guessed to be by it, and what the window holds from
it: the knots near each vessel (its clearance rows), the half-planes of the side each vessel
is passed on (:func:`asvtraj.traffic.sides.rule_rows`, each rule's own rows,
:mod:`asvtraj.traffic.rulebook`), the states held for a readily apparent action
(:mod:`asvtraj.traffic.actions`), and a re-plan's numbers (every zone at every knot, the
slack of its first seconds).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import shapely
from numpy.typing import NDArray

from asvtraj.backend.guesses import unwrap_near
from asvtraj.frontend.spacetime import Schedule
from asvtraj.geometry.shapes import Box, arc_lengths
from asvtraj.scenario.tracks import positions
from asvtraj.traffic.actions import HELD_DEG, PlannedAction
from asvtraj.traffic.fairways import FairwayRow, fairway_rows, frames
from asvtraj.traffic.rules import nearest_leg
from asvtraj.traffic.sides import RuleRow, rule_rows

if TYPE_CHECKING:
    from asvtraj.backend.problem import RouteProblem

Array = NDArray[np.float64]


def window_knots(problem: RouteProblem, first: int, take: int, clock: tuple[Array, Array],
                 ends: Array) -> tuple[Array, Array]:
    """The guessed time and position of every knot of the window over segments ``first`` ..
    ``first + take - 1``: spread evenly in arc length within each segment (as the route
    guess spreads them), timed by ``clock`` (arc lengths, times)."""
    cum_path = arc_lengths(problem.path)
    arcs: list[Array] = []
    for s in range(first, first + take):
        begin = ends[s - 1] if s > 0 else 0.0
        n = problem.intervals_of(s)
        arcs.append(np.linspace(begin, ends[s], n + 1)[(1 if arcs else 0):])
    arc = np.concatenate(arcs)
    times = np.interp(arc, *clock)
    path = problem.path
    points = np.column_stack([np.interp(arc, cum_path, path[:, 0]),
                              np.interp(arc, cum_path, path[:, 1])])
    return times, points


def near_knots(problem: RouteProblem, first: int, take: int
               ) -> tuple[tuple[int, ...], ...] | None:
    """Per other vessel, the window's knots that need its clearance rows: those of the
    segments whose corridor (which bounds the knots' positions) comes within reach of the
    vessel's path over the longest the window's plan may last (every segment at
    ``limits.segment_time_max``) plus its stadium's half length. Rows elsewhere could never
    be active, and each costs the NLP's build and every iteration. None without traffic."""
    terms = problem.traffic_terms
    if not terms:
        return None
    horizon = problem.start_time + problem.count * problem.limits.segment_time_max
    offsets = np.concatenate([[0], np.cumsum([problem.intervals_of(s)
                                              for s in range(first, first + take)])])
    boxes = [shapely.box(b.x_min, b.y_min, b.x_max, b.y_max)
             for b in (problem.segments[s].corridor for s in range(first, first + take))]
    out = []
    for vessel, term in zip(problem.traffic, terms, strict=True):
        t0 = problem.start_time
        times = sorted({t0, horizon, *(k[0] for k in vessel.track if t0 < k[0] < horizon)})
        path = positions(vessel, times)
        swept = shapely.LineString(path) if len(path) > 1 else shapely.Point(path[0])
        reach = term.reach + term.half_length
        knots: set[int] = set()
        for j, box in enumerate(boxes):
            if shapely.distance(box, swept) <= reach:
                knots.update(range(int(offsets[j]), int(offsets[j + 1]) + 1))
        out.append(tuple(sorted(knots)))
    return tuple(out)


def window_rules(problem: RouteProblem, first: int, take: int) -> tuple[RuleRow, ...]:
    """The COLREGs rows of the window (asvtraj.backend.colregs): the side of each vessel the
    front-end's timing kept; none without traffic rules or a schedule."""
    clock = schedule_clock(problem) if problem.zones and problem.traffic else None
    if clock is None:
        return ()
    times, points = window_knots(problem, first, take, clock, segment_arcs(problem))
    if problem.start_time:  # the clock runs from the start: the vessels', from the departure
        times = times + problem.start_time
    rows = rule_rows(problem.zones, times, points, problem.safety_distance)
    # A moving start is where the boat is (as sailed, a few centimetres off its plan): its
    # knot is fixed, so a side it already breaks there is no row (it would be infeasible).
    return tuple(r for r in rows if r.knot > 0) if problem.moving else rows


def window_fairways(problem: RouteProblem, first: int, take: int) -> tuple[FairwayRow, ...]:
    """Rule 9's rows of the window: the knots whose guess (spread along the problem's path,
    as the route guess spreads them) lies in a fairway's starboard half for the course of
    the path there (:func:`asvtraj.traffic.fairways.fairway_rows`); none without fairways."""
    if not problem.fairways:
        return ()
    cum = arc_lengths(problem.path)
    _, points = window_knots(problem, first, take, (cum, cum), segment_arcs(problem))
    _, _, d, _ = nearest_leg(points, problem.path)
    return fairway_rows(frames(problem.fairways), points, np.arctan2(d[:, 1], d[:, 0]),
                        problem.vessel.width)


def window_actions(problem: RouteProblem, first: int, take: int
                   ) -> tuple[tuple[int, int, float, float], ...]:
    """The headings the window holds for the problem's apparent course alterations
    (:mod:`asvtraj.traffic.actions`), at the knot whose guess lies nearest the middle of the
    alteration's leg: at least :data:`~asvtraj.traffic.actions.HELD_DEG` round from the
    nominal course to the alteration's side (the course unwrapped as the guess's heading
    there is). None without actions or a schedule; a knot held twice keeps the stricter
    bounds. A slowing is held by rows instead (:func:`slowing_values`)."""
    clock = schedule_clock(problem) if problem.actions else None
    if clock is None:
        return ()
    times, points = window_knots(problem, first, take, clock, segment_arcs(problem))
    headings = path_headings(problem)
    path = problem.path
    held: dict[tuple[int, int], tuple[float, float]] = {}
    for action in problem.actions:
        if action.speed is not None:
            continue
        k = int(np.argmin(np.hypot(*(points - np.asarray(action.middle)).T)))
        if float(np.hypot(*(points[k] - np.asarray(action.middle)))) > \
                0.5 * float(np.hypot(*np.subtract(action.end, action.start))):
            continue  # the knot is not on the alteration: the window does not hold it
        leg, _, _, _ = nearest_leg(points[k:k + 1], path)
        course = unwrap_near(action.course, headings[int(leg[0])])
        turn = math.radians(HELD_DEG)
        bounds = (course + turn, math.inf) if action.side > 0 else (-math.inf, course - turn)
        if (2, k) in held:
            bounds = (max(bounds[0], held[2, k][0]), min(bounds[1], held[2, k][1]))
        held[2, k] = bounds
    return tuple((state, k, lo, hi) for (state, k), (lo, hi) in sorted(held.items(),
                                                                       key=lambda i: i[0][1]))


# Of a slowing's stretch (asvtraj.traffic.actions.PlannedAction, start to end): the part held
# slow, from a share of it in (at most SLOWED_IN m: the boat's way off) to a share of it, and
# how far either side of it (a share of its length, at least own length).
SLOWED_SPAN = (0.1, 0.75)
SLOWED_IN = 1.0
SLOWED_SIDE = 0.25


def slowings(problem: RouteProblem) -> tuple[PlannedAction, ...]:
    """The problem's planned slowings (its actions with a speed): each held by the
    *apparent slowing* rows (:mod:`asvtraj.backend.families`)."""
    return tuple(a for a in problem.actions if a.speed is not None)


def slowing_knots(problem: RouteProblem, first: int, take: int
                  ) -> tuple[tuple[int, ...], ...] | None:
    """Per slowing, the window's knots (but its first) whose segment's corridor meets the
    slowed stretch's box (its span along, and aside): the only knots its row can bind at, as
    a corridor bounds where its knots may be. None for a re-plan (every knot: its slowings'
    numbers change, the NLP is shared)."""
    if problem.replanning:
        return None
    out = []
    for action in slowings(problem):
        ax, ay, dx, dy, s0, s1, aside, _ = _slowed_stretch(problem, action)
        region = Box.around([[ax + dx * s0, ay + dy * s0],
                             [ax + dx * s1, ay + dy * s1]]).shrunk(-aside)
        knots: list[int] = []
        start = 0
        for s in range(first, first + take):
            n = problem.intervals_of(s)
            if not problem.segments[s].corridor.intersect(region).is_empty:
                knots += range(max(start, 1), start + n + 1)
            start += n
        out.append(tuple(sorted(set(knots))))
    return tuple(out)


def slowing_values(problem: RouteProblem) -> tuple[float, ...]:
    """The *apparent slowing* rows' numbers (:data:`~asvtraj.backend.families.SLOWING_NUMBERS`
    per slowing, :func:`_slowed_stretch`), one slowing after another. Held where the boat
    is, not at given knots: with free segment times and junctions, knots held by index are
    moved together into a few metres and the boat slows for a moment
    (``scenarios/quickstart.yaml``: knots 69-86, meant for 10 m, sailed within 2 m)."""
    return tuple(x for action in slowings(problem) for x in _slowed_stretch(problem, action))


def _slowed_stretch(problem: RouteProblem, action: PlannedAction) -> tuple[float, ...]:
    """A slowing's numbers: where its stretch begins (x, y), its unit direction, the arc
    lengths along it between which the surge is held at most the slowing's speed, how far
    to either side of it, and that speed."""
    assert action.speed is not None  # (a slowing)
    a, b = np.asarray(action.start, dtype=float), np.asarray(action.end, dtype=float)
    length = max(float(np.hypot(*(b - a))), 1e-9)
    d = (b - a) / length
    # A plan that starts on the stretch (a re-plan, under way) is given its way off too.
    begun = float((np.asarray(problem.start.xy) - a) @ d) if problem.moving else -np.inf
    return (float(a[0]), float(a[1]), float(d[0]), float(d[1]),
            max(min(SLOWED_SPAN[0] * length, SLOWED_IN), begun + SLOWED_IN),
            SLOWED_SPAN[1] * length, max(SLOWED_SIDE * length, problem.vessel.length),
            action.speed)


def path_headings(problem: RouteProblem) -> list[float]:
    """The unwrapped direction of each leg of the problem's path, followed from the start's
    heading (as the route guess turns)."""
    heading, out = float(problem.start.heading), []
    path = problem.path
    for a, b in zip(path[:-1], path[1:], strict=True):
        if np.linalg.norm(b - a) > 1e-9:
            heading = unwrap_near(math.atan2(b[1] - a[1], b[0] - a[0]), heading)
        out.append(heading)
    return out


def schedule_from(problem: RouteProblem, path: Array, t: float) -> Schedule | None:
    """The problem's timing (its clock) carried onto ``path``: a polyline from a point on
    the problem's path on along its vertices (a re-plan's rest of the route), passed from
    ``t`` s (the first point) at the times the old clock gives the vertices it shares."""
    clock = schedule_clock(problem)
    if clock is None or problem.schedule is None:
        return None
    _, times = clock
    old = problem.path
    # the clock runs from the path's first vertex; the schedule says when one of them is
    anchor = np.nonzero(np.hypot(*(old - problem.schedule.points[0]).T) < 1e-6)[0]
    offset = float(problem.schedule.times[0]) - float(times[anchor[0]] if anchor.size else 0.0)
    out = [t]
    for p in path[1:]:
        hit = np.nonzero(np.hypot(*(old - p).T) < 1e-6)[0]
        out.append(offset + float(times[hit[-1]]) if hit.size else out[-1])
    return Schedule(np.asarray(path, dtype=float),
                    np.maximum.accumulate(np.maximum(np.asarray(out), t)))


def schedule_clock(problem: RouteProblem) -> tuple[Array, Array] | None:
    """The front-end's timing (its schedule) as arc lengths along the problem's path and the
    times the boat passes them; the path's vertices the schedule does not hold (berth legs,
    a final approach) at the cruise speed from their neighbours. None without a schedule."""
    if problem.schedule is None:
        return None
    path = problem.path
    cum = arc_lengths(path)
    times = np.full(len(path), np.nan)
    for p, t in zip(problem.schedule.points, problem.schedule.times, strict=True):
        hit = np.nonzero(np.hypot(*(path - p).T) < 1e-6)[0]
        if hit.size:
            times[hit[0]] = t
    known = np.nonzero(np.isfinite(times))[0]
    if known.size == 0:
        return None
    cruise = max(problem.cruise_speed, 1e-3)
    first, last = known[0], known[-1]
    times[:first] = times[first] - (cum[first] - cum[:first]) / cruise
    times[last + 1:] = times[last] + (cum[last + 1:] - cum[last]) / cruise
    inner = np.isnan(times)
    times[inner] = np.interp(cum[inner], cum[~inner], times[~inner])
    return cum, np.maximum.accumulate(times - times[0])


def segment_arcs(problem: RouteProblem) -> Array:
    """Arc length along the problem's path at which each segment ends (its end point lies on
    the path, in order)."""
    path = problem.path
    cum = arc_lengths(path)
    out: list[float] = []
    leg = 0
    for seg in problem.segments:
        best = (math.inf, 0.0, leg)
        for i in range(leg, len(path) - 1):
            a, b = path[i], path[i + 1]
            d = b - a
            w = 0.0 if not d @ d else float(np.clip((seg.end - a) @ d / (d @ d), 0.0, 1.0))
            gap = float(np.linalg.norm(a + w * d - seg.end))
            if gap < best[0] - 1e-12:
                best = (gap, float(cum[i] + w * (cum[i + 1] - cum[i])), i)
            if gap < 1e-9:
                break
        out.append(max(best[1], out[-1] if out else 0.0))
        leg = best[2]
    return np.array(out)


RELAX_S = 2.0  # s: a re-plan's first seconds, in which the traffic clearance may fall short
RELAX_M = 1.5  # m: by this at the start, nothing at RELAX_S


def start_slack(problem: RouteProblem, first: int, take: int) -> tuple[float, ...]:
    """A re-plan's traffic slack per knot (Window.traffic_slack): falling from RELAX_M at
    the start to none at RELAX_S (by the knots' guessed times); none for a plan."""
    if not problem.replanning or not problem.traffic:
        return ()
    clock = schedule_clock(problem)
    knots = sum(problem.intervals_of(s) for s in range(first, first + take)) + 1
    if clock is None:
        return (0.0,) * knots
    times, _ = window_knots(problem, first, take, clock, segment_arcs(problem))
    return tuple((RELAX_M * np.clip(1.0 - times / RELAX_S, 0.0, 1.0)).tolist())


def replan_rules(problem: RouteProblem, first: int, take: int) -> dict[str, tuple[float, ...]]:
    """A re-plan's COLREGs rows as the window's numbers (Shape.rule_zones): every zone at
    every knot, the bound inf where the zone holds no side there."""
    if not (problem.replanning and problem.zones and problem.traffic):
        return {}
    knots = sum(problem.intervals_of(s) for s in range(first, first + take)) + 1
    values = np.zeros((len(problem.zones), knots, 7))
    values[:, :, 0] = 1.0
    bounds = np.full((len(problem.zones), knots), np.inf)
    clock = schedule_clock(problem)
    if clock is not None:
        times, points = window_knots(problem, first, take, clock, segment_arcs(problem))
        times = times + problem.start_time
        for z, zone in enumerate(problem.zones):
            for row in rule_rows((zone,), times, points, problem.safety_distance):
                values[z, row.knot] = (*row.normal, *row.q, *row.w, row.t_ref)
                bounds[z, row.knot] = row.bound
        bounds[:, 0] = np.inf  # the boat's state as observed: fixed (see window_rules)
    return {"rule_values": tuple(values.ravel().tolist()),
            "rule_bounds": tuple(bounds.ravel().tolist())}
