"""Leaving a berth and arriving at one: a start or goal nearer an obstacle than the planner's
disc.

The planner and the corridors keep the centre a :func:`~asvtraj.world.space.safety_radius` (the
hull's circumscribed radius plus the margin) from every obstacle, so that the hull may turn
freely anywhere on the route. A boat moored alongside a pier is nearer than that: its hull is
clear at its own heading only. For such an end the route gets one straight leg along that
heading (ahead, or astern when ahead is blocked), from the pose out to the nearest point the
planner can start from (or in from the point where it ends), and the segment that sails it
holds the heading within ``heading_tol`` of the moored heading. That leg's corridor is grown,
as the others are (:func:`asvtraj.frontend.corridors.grow`), but with a different test: the hull at
any heading in the range and any centre in the box must keep the margin from every obstacle. The
test is exact for a fixed heading (the union of the footprints over the box is one convex
polygon, :func:`~asvtraj.geometry.hull.swept_hull`) and headings are sampled every
:data:`HEADING_STEP`; between two samples a hull point moves at most R * step / 2 along its
arc (R the circumscribed radius), which the test adds to the clearance, so the guarantee
covers the whole range. The range tested is also ``tolerances.BERTH_HEADING_SLACK`` wider
than the bound the back-end imposes at the knots, for the heading's bulge between them.

**Approaches.** A goal in open water gets legs of the same kind (:func:`find_approach`): the
boat joins a straight approach line :data:`APPROACH_HULLS` hull lengths out (anywhere on its
outer part, on a wider strip, so it can round the turn onto it) and sails the inner part on
a narrow strip with its heading held near the arrival heading, so it turns for the goal
early and comes in straight and slowing, as a boat coming alongside does, instead of turning
in the last metres. Where the water behind the goal holds none (down to two hull lengths),
the goal keeps a plain arrival.

Corridors are axis-aligned (as the paper's), so along a turned obstacle the box of a diagonal
leg reaches into it. Then the centre is held, besides, to a strip a few centimetres either
side of the leg (:class:`~asvtraj.geometry.shapes.Strip`, two linear bounds per knot in the
back-end), and the test runs over that strip instead of the box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np
from numpy.typing import NDArray

from asvtraj.frontend.corridors import grow
from asvtraj.geometry.hull import swept_hull
from asvtraj.geometry.shapes import Box, Strip, segment_box
from asvtraj.scenario.records import Pose
from asvtraj.scenario.vessel import Vessel
from asvtraj.tolerances import BERTH_AREA_ALLOWANCE, BERTH_HEADING_SLACK, DISCRETISATION_ALLOWANCE
from asvtraj.world.collision import World
from asvtraj.world.space import DiscSpace

HEADING_TOLS_DEG = (15.0, 5.0, 1.0)  # tried in turn: the widest that fits is kept
HEADING_STEP = math.radians(2.5)  # heading samples of the corridor test
# Hull lengths: the longest straight departure (or arrival), ahead or astern. A leg longer than
# the boat sails within a segment's time limit is split into several segments
# (asvtraj.frontend.stages).
AHEAD_MAX = 8.0
ASTERN_MAX = AHEAD_MAX
SEARCH_STEP = 0.05  # m, the steps in which the leg is lengthened
ROOM = 0.3  # m beyond the first free point, so that the planner does not start on its edge
LANE_WIDTHS = (0.1, 0.03)  # m either side of a leg held to a strip, tried in turn
# The straight final approach, in hull lengths from the goal: its outer end, where the route
# may join it, and its inner end, from where it is sailed on a narrow strip; the longest that
# fits is taken.
APPROACH_HULLS = ((5.0, 2.5), (3.0, 1.5), (2.0, 1.0))
# Its outer part: the centre's strip either side of the line (beams) and the heading's bound
# from the arrival heading (deg), the widest that fits; and its inner part's.
APPROACH_OUTER = ((1.0, 45.0), (0.5, 30.0), (0.2, 15.0))
APPROACH_INNER = ((0.25, 15.0), (0.1, 5.0))


@dataclass(frozen=True)
class Berth:
    """The straight leg at one end of the route.

    ``point`` is where the planner starts (departure) or ends (arrival); the leg runs from the
    pose to it (departure) or from it to the pose (arrival). ``heading_tol`` (rad) bounds the
    heading of that leg's segment around the pose's heading.
    """

    end: str  # "start" or "goal"
    pose: Pose
    point: NDArray[np.float64]
    corridor: Box
    heading_tol: float
    astern: bool
    lane: Strip | None = None  # the turned strip the centre keeps to as well, if any

    kind = "berth"  # the end is nearer an obstacle than the planner's disc

    @property
    def lanes(self) -> tuple[Strip, ...]:
        return () if self.lane is None else (self.lane,)

    def as_dict(self) -> dict[str, object]:
        lane = None if self.lane is None else self.lane.as_dict()
        return {"kind": self.kind, "point": [float(v) for v in self.point],
                "corridor": self.corridor.as_dict(),
                "heading_tol_deg": math.degrees(self.heading_tol), "astern": self.astern,
                "lane": lane}


def holds_hull(world: World, region: Box | NDArray[np.float64], heading: float,
               heading_tol: float, vessel: Vessel, margin: float) -> bool:
    """True when the hull clears every obstacle by more than ``margin``, and stays
    ``BERTH_AREA_ALLOWANCE`` inside the area, for every centre in ``region`` (a box, or a
    convex polygon's corners) and every heading within ``heading_tol`` (+
    ``BERTH_HEADING_SLACK``, both in :mod:`asvtraj.tolerances`) of ``heading`` (see the module
    docstring)."""
    span = heading_tol + BERTH_HEADING_SLACK
    samples = max(2, math.ceil(2.0 * span / HEADING_STEP) + 1)
    step = 2.0 * span / (samples - 1)
    allowance = vessel.circumscribed_radius * step / 2.0
    inside = world.area.shrunk(BERTH_AREA_ALLOWANCE + allowance)
    for psi in np.linspace(heading - span, heading + span, samples):
        swept = swept_hull(region, psi, vessel.length, vessel.width)
        if not (inside.contains(swept) and world.polygon_free(swept, margin + allowance)):
            return False
    return True


def _region(here: NDArray[np.float64], point: NDArray[np.float64],
            lane_width: float | None) -> Box | NDArray[np.float64]:
    """Where the centre may be on the leg: its bounding box, or a strip of ``lane_width``
    either side of it."""
    if lane_width is None:
        return segment_box(here, point)
    return Strip.around(here, point, lane_width).corners()


def _leg(space: DiscSpace, world: World, pose: Pose, direction: float, heading_tol: float,
         vessel: Vessel, margin: float, reach: float,
         lane_width: float | None) -> NDArray[np.float64] | None:
    """The nearest point along ``direction`` (+1 ahead, -1 astern) that the planner can use,
    with the leg's region holding the hull, or None within ``reach``."""
    here = np.array(pose.xy)
    along = direction * np.array([math.cos(pose.heading), math.sin(pose.heading)])

    def holds(point: NDArray[np.float64]) -> bool:
        return holds_hull(world, _region(here, point, lane_width), pose.heading, heading_tol,
                          vessel, margin)

    for k in range(1, int(reach / SEARCH_STEP) + 1):
        point = here + k * SEARCH_STEP * along
        if not holds(point):
            return None  # the leg runs into something: longer ones will too
        if space.is_free(point):
            roomy: NDArray[np.float64] = point + ROOM * along
            return roomy if space.is_free(roomy) and holds(roomy) else point
    return None


def find_berth(end: str, pose: Pose, space: DiscSpace, world: World, vessel: Vessel,
               margin: float, astern: bool = True) -> Berth | None:
    """The straight leg that links ``pose`` (the scenario's ``end``: "start" or "goal") with
    the planner's free space, or None when none exists (see the module docstring).

    Ahead is preferred to astern (tried only when ``astern``: the surge limits allow it), and
    a wider heading tolerance to a narrower one. A departure sails ahead along the heading;
    an arrival ends sailing ahead into the pose, so its leg starts behind the pose (and ahead
    of it when it arrives astern). When no leg's axis-aligned box holds the hull (a diagonal
    leg along a turned obstacle), the centre is also held to a strip of :data:`LANE_WIDTHS`
    either side of the leg, which the back-end imposes as two extra linear bounds.
    """
    sign = 1.0 if end == "start" else -1.0
    margin += DISCRETISATION_ALLOWANCE  # as the other corridors keep (world.safety_radius)
    here = np.array(pose.xy)
    for lane_width in (None, *LANE_WIDTHS):
        for heading_tol in (math.radians(t) for t in HEADING_TOLS_DEG):
            for backwards, reach in ((False, AHEAD_MAX), (True, ASTERN_MAX))[:1 + astern]:
                direction = -sign if backwards else sign
                point = _leg(space, world, pose, direction, heading_tol, vessel, margin,
                             reach * vessel.length, lane_width)
                if point is None:
                    continue
                if lane_width is None:
                    box = grow(segment_box(here, point), world.area,
                               partial(holds_hull, world, heading=pose.heading,
                                       heading_tol=heading_tol, vessel=vessel, margin=margin))
                    return Berth(end, pose, point, box, heading_tol, backwards)
                lane = Strip.around(here, point, lane_width)
                return Berth(end, pose, point, Box.around(lane.corners()), heading_tol,
                             backwards, lane)
    return None


@dataclass(frozen=True)
class Approach:
    """The straight final approach into the goal ``pose`` (see the module docstring): the
    route ends anywhere on the outer part of the line (from ``outer`` to ``inner``, the
    centre within its wider strip, the heading within ``outer_tol``), and the inner part,
    from ``inner`` to the goal, is sailed on the narrow strip, the heading within
    ``inner_tol``: the boat turns onto the line early and rounds the turn as it joins it."""

    pose: Pose
    outer: NDArray[np.float64]
    inner: NDArray[np.float64]
    outer_lane: Strip
    inner_lane: Strip
    outer_tol: float
    inner_tol: float

    end = "goal"
    kind = "approach"

    @property
    def point(self) -> NDArray[np.float64]:
        """Where the route ends (its last junction may slide inwards, to ``inner``)."""
        return self.outer

    @property
    def lanes(self) -> tuple[Strip, ...]:
        return (self.outer_lane, self.inner_lane)

    def as_dict(self) -> dict[str, object]:
        return {"kind": self.kind, "point": [float(v) for v in self.outer],
                "inner": [float(v) for v in self.inner],
                "lanes": [self.outer_lane.as_dict(), self.inner_lane.as_dict()],
                "heading_tol_deg": [math.degrees(self.outer_tol),
                                    math.degrees(self.inner_tol)]}


def find_approach(pose: Pose, space: DiscSpace, world: World, vessel: Vessel,
                  margin: float) -> Approach | None:
    """The straight final approach into ``pose`` (the goal at its arrival heading), the
    longest of :data:`APPROACH_HULLS` that fits: the outer point where the planner can end,
    both strips holding the hull at their headings; None when the water behind the goal
    holds none (see the module docstring)."""
    margin += DISCRETISATION_ALLOWANCE
    here = np.array(pose.xy)
    behind = -np.array([math.cos(pose.heading), math.sin(pose.heading)])

    def strip(a: NDArray[np.float64], b: NDArray[np.float64],
              options: tuple[tuple[float, float], ...]) -> tuple[Strip, float] | None:
        """The widest strip of ``options`` from ``a`` to ``b`` that holds the hull and keeps
        the centre where the planner keeps it (the margin from the area's edges)."""
        for beams, tol_deg in options:
            lane, tol = Strip.around(a, b, beams * vessel.width), math.radians(tol_deg)
            if space.bounds.contains(lane.corners()) and \
                    holds_hull(world, lane.corners(), pose.heading, tol, vessel, margin):
                return lane, tol
        return None

    for outer_hulls, inner_hulls in APPROACH_HULLS:
        outer = here + outer_hulls * vessel.length * behind
        inner = here + inner_hulls * vessel.length * behind
        # The route joins the line where the hull may turn freely: its whole disc clear,
        # of the area's edges too (along an edge, the turn onto the line would be made
        # with the hull's corners at the margin).
        if not (space.is_free(outer) and space.world.area.shrunk(space.radius).contains(outer)):
            continue
        inner_part = strip(inner, here, APPROACH_INNER)
        outer_part = strip(outer, inner, APPROACH_OUTER) if inner_part else None
        if outer_part is not None:
            assert inner_part is not None  # the outer part is looked for beside an inner one
            return Approach(pose, outer, inner, outer_part[0], inner_part[0], outer_part[1],
                            inner_part[1])
    return None
