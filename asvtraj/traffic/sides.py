"""The side of each vessel the front-end's timing kept, as half-planes at the NLP's knots,
so the optimiser cannot trade a rule for a shorter passage (without them, a plan for a
vessel crossing from port turns to port to pass astern of it, against Rule 17(c)).

Each zone (:class:`asvtraj.traffic.rules.Zone`) becomes, at a knot whose initial guess (the
front-end's schedule) lies near it and on its allowed side, the plane of that side; which
planes is the rule's own ``sides`` (:mod:`asvtraj.traffic.rulebook`):

* :func:`port_side` (head-on, Rule 14): own centre on the vessel's port side (its lateral
  coordinate >= 0), while the guess is alongside it (from a safety distance abaft its stern
  to one ahead of its bow, widened by :data:`REACH`);
* :func:`clear_of_the_bow` (crossing, give way, Rule 15): own centre abaft the vessel's bow
  while the guess is within the zone's width of its track (widened by :data:`REACH`), or
  clear ahead of the zone if the guess is; and beside the zone, on the guess's side, while
  the guess is abreast of it;
* :func:`not_to_port` (crossing, stand-on, Rule 17(c)): own centre no more than
  ``PORT_TOLERANCE`` (less :data:`BETWEEN_KNOTS`) to port of the nominal route's leg nearest
  the guess, until the vessel is past.

The vessel's plane moves with it (its velocity at the guess's time), so the row holds at the
knot's own time, which the NLP is free to move.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from asvtraj.scenario.tracks import headings, positions, velocities
from asvtraj.traffic.rules import PORT_TOLERANCE, Zone, nearest_leg

Array = NDArray[np.float64]
REACH = 2.0  # m beyond a zone (and at least one safety distance) where its side is held
# m: the stand-on rows hold this much inside the verdict's PORT_TOLERANCE, for the curve
# between knots (held to exactly 1 m at the knots, a plan strayed 1.5 um past it between)
BETWEEN_KNOTS = 0.05


@dataclass(frozen=True)
class RuleRow:
    """One COLREGs row of the NLP: at knot ``knot`` of the window,
    ``normal . (own centre - (q + w (t_knot - t_ref))) <= bound``, a half-plane that moves
    with the vessel (``w`` its velocity) or stands still (``w`` = 0: own ship's nominal
    route), on the side of it the front-end's timing kept."""

    knot: int
    normal: tuple[float, float]
    q: tuple[float, float]
    w: tuple[float, float]
    t_ref: float
    bound: float
    rule: str  # the zone's words, for the NLP's diagnostics


def rule_rows(zones: tuple[Zone, ...], knot_times: Array, knot_points: Array,
              safety_distance: float) -> tuple[RuleRow, ...]:
    """The rows of every zone for one NLP window, from its knots' guessed times ((K,) s)
    and positions ((K, 2)), each by its rule's own ``sides``, within the zone's vessel's
    least domain distance (``safety_distance`` for a zone without a domain)."""
    rows: list[RuleRow] = []
    for zone in zones:
        if zone.rule.sides is not None:
            distance = safety_distance if zone.domain is None else zone.domain.least
            rows += zone.rule.sides(zone, knot_times, knot_points, distance)
    return tuple(rows)


def _vessel_frame(zone: Zone, knot_times: Array, knot_points: Array
                  ) -> tuple[Array, Array, Array, Array, Array, Array]:
    """The vessel's centre, velocity, cos and sin of its heading at each knot's time, and
    each guessed knot's coordinates along and to port in its frame."""
    v = zone.vessel
    centre, psi = positions(v, knot_times), headings(v, knot_times)
    speed = velocities(v, knot_times)
    c, s = np.cos(psi), np.sin(psi)
    dx, dy = knot_points[:, 0] - centre[:, 0], knot_points[:, 1] - centre[:, 1]
    return centre, speed, c, s, c * dx + s * dy, -s * dx + c * dy


def _moving_rows(zone: Zone, knot_times: Array, planes: list[tuple[int, tuple[float, float],
                                                                   float]],
                 centre: Array, speed: Array) -> list[RuleRow]:
    return [RuleRow(k, normal, (float(centre[k, 0]), float(centre[k, 1])),
                    (float(speed[k, 0]), float(speed[k, 1])),
                    float(knot_times[k]), bound, zone.describe())
            for k, normal, bound in planes]


def port_side(zone: Zone, knot_times: Array, knot_points: Array,
              safety_distance: float) -> list[RuleRow]:
    """Head-on: on the vessel's port side while the guess is alongside it, there."""
    margin = max(REACH, safety_distance)
    centre, speed, c, s, along, port = _vessel_frame(zone, knot_times, knot_points)
    assert zone.box is not None  # head-on zones have one
    a0, a1, _, _ = zone.box
    planes = [(k, (float(s[k]), float(-c[k])), 0.0)  # -port <= 0
              for k in range(len(knot_times))
              if a0 - margin <= along[k] <= a1 + margin and port[k] >= 0.0]
    return _moving_rows(zone, knot_times, planes, centre, speed)


def clear_of_the_bow(zone: Zone, knot_times: Array, knot_points: Array,
                     safety_distance: float) -> list[RuleRow]:
    """Give way: abaft (or clear ahead of) the zone while the guess is across its track,
    beside it on the guess's side while abreast."""
    margin = max(REACH, safety_distance)
    centre, speed, c, s, along, port = _vessel_frame(zone, knot_times, knot_points)
    assert zone.box is not None  # give-way zones have one
    a0, a1, p0, p1 = zone.box
    planes = []
    for k in range(len(knot_times)):
        normal, bound = None, 0.0
        if p0 - margin <= port[k] <= p1 + margin:
            if along[k] <= a0:
                normal, bound = (float(c[k]), float(s[k])), a0  # along <= a0
            elif along[k] >= a1:
                normal, bound = (float(-c[k]), float(-s[k])), -a1  # along >= a1
        elif a0 - margin <= along[k] <= a1 + margin:  # beside the zone: stay beside it
            if port[k] >= p1:
                normal, bound = (float(s[k]), float(-c[k])), -p1  # port >= p1
            else:
                normal, bound = (float(-s[k]), float(c[k])), p0  # port <= p0
        if normal is not None:
            planes.append((k, normal, bound))
    return _moving_rows(zone, knot_times, planes, centre, speed)


def not_to_port(zone: Zone, knot_times: Array, knot_points: Array,
                safety_distance: float) -> list[RuleRow]:
    """Rule 17(c) rows until the vessel is past: at every knot whose guess lies on a leg of
    the nominal route up to the one where the guess comes closest to the vessel, and at the
    knots within a few safety distances beyond that point. Held by place, not time: the
    NLP keeps its knots near where the guess put them but may pass them much later
    (slowing for the vessel)."""
    v = zone.vessel
    assert zone.route is not None  # stand-on zones keep the nominal route
    legs, _, d, rel = nearest_leg(knot_points, zone.route)
    length = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)
    normal = np.column_stack([-d[:, 1], d[:, 0]]) / length[:, None]  # to port of the leg
    offset = np.einsum("ij,ij->i", normal, rel)  # signed_offsets, by the same leg
    starts = np.asarray(zone.route, dtype=float)[legs]
    gap = np.hypot(*(knot_points - positions(v, knot_times)).T)
    closest = int(np.argmin(gap))
    beyond = np.hypot(*(knot_points - knot_points[closest]).T)
    near = (legs <= legs[closest]) | (knot_times <= zone.until) | \
        (beyond <= v.length + 3.0 * safety_distance + REACH)
    out = []
    for k in np.nonzero(near & (offset <= PORT_TOLERANCE))[0]:
        out.append(RuleRow(int(k), (float(normal[k, 0]), float(normal[k, 1])),
                           (float(starts[k, 0]), float(starts[k, 1])), (0.0, 0.0),
                           float(knot_times[k]), PORT_TOLERANCE - BETWEEN_KNOTS,
                           zone.describe()))
    return out
