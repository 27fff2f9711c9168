"""The planner's view of the world: the disc it moves (the hull's circumscribed radius plus
the margin) and its swept capsules (:class:`DiscSpace`, the RRT*'s :class:`FreeSpace`), and
the check that the start's and goal's hulls lie inside the area and clear of every obstacle,
and which obstacles wall a goal off when no disc can reach it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import cast

import shapely

from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.shapes import Box, PointLike
from asvtraj.scenario.charts import charted_feature
from asvtraj.scenario.records import Scenario
from asvtraj.scenario.vessel import Vessel
from asvtraj.tolerances import DISCRETISATION_ALLOWANCE
from asvtraj.world.collision import World


def safety_radius(vessel: Vessel, margin: float) -> float:
    """Clearance (m) the planner and the corridors keep between the centre and any obstacle:
    the hull's circumscribed radius (so the hull is clear at every heading), the user's
    ``margin`` and :data:`DISCRETISATION_ALLOWANCE`."""
    return vessel.circumscribed_radius + margin + DISCRETISATION_ALLOWANCE


def edge_radius(vessel: Vessel, margin: float) -> float:
    """Distance (m) the centre keeps from the area's edge: half the beam plus ``margin``.

    The least any heading needs; the back-end holds the whole hull inside the area exactly.
    """
    return 0.5 * vessel.width + margin


@dataclass(frozen=True)
class DiscSpace:
    """Free space for a disc of ``radius`` whose straight moves sweep a capsule; the centre
    keeps ``edge`` (default: ``radius``) from the area's edge."""

    world: World
    radius: float
    edge: float | None = None

    @property
    def edge_distance(self) -> float:
        """Distance (m) the centre keeps from the area's edge."""
        return self.radius if self.edge is None else self.edge

    @cached_property
    def bounds(self) -> Box:
        return self.world.area.shrunk(self.edge_distance)

    def _inside(self, point: PointLike) -> bool:
        b = self.bounds
        x, y = float(point[0]), float(point[1])
        return b.x_min <= x <= b.x_max and b.y_min <= y <= b.y_max

    def is_free(self, point: PointLike) -> bool:
        return self._inside(point) and self.world.disc_free(point, self.radius)

    def segment_free(self, a: PointLike, b: PointLike) -> bool:
        return (self._inside(a) and self._inside(b)
                and self.world.capsule_free(a, b, self.radius))

    @cached_property
    def water(self) -> shapely.Geometry:
        """Where the disc's centre may be, as polygons (:func:`free_water`; made on first use)."""
        return free_water(self)


def check_endpoints(scenario: Scenario, world: World) -> None:
    """Refuse a start or goal whose hull footprint leaves the area or touches an obstacle."""
    v = scenario.vessel
    for key, pose in (("start", scenario.start), ("goal", scenario.goal)):
        p = (pose.x, pose.y, pose.heading)
        inside = world.hull_in_area(p, v.length, v.width)
        if inside < 0.0:
            raise scenario.error(key, f"the hull ({v.length:g} x {v.width:g} m at heading "
                                 f"{math.degrees(pose.heading):g} deg) reaches {-inside:.3g} m "
                                 "outside the area; move it inwards")
        hits = world.hull_hits(p, v.length, v.width)
        if hits or (world.obstacles and world.hull_clearance(p, v.length, v.width) <= 0.0):
            index = hits[0] if hits else world.hull_nearest(p, v.length, v.width)[0]
            depth = -world.hull_clearance(p, v.length, v.width)
            raise scenario.error(key, f"the hull touches obstacles[{index}] "
                                 f"({_obstacle_at(scenario, index, p)}), overlapping by "
                                 f"{max(depth, 0.0):.3g} m; move it clear")


def _obstacle_at(scenario: Scenario, index: int, pose: tuple[float, float, float]) -> str:
    """``obstacles[index]`` described; for one from the charts, what is charted there
    (land, or shallow water and its depth) first."""
    obstacle = scenario.obstacles[index]
    if scenario.charts is None or getattr(obstacle, "label", "") != "chart":
        return obstacle.describe()
    c, v = scenario.charts, scenario.vessel
    hull = shapely.Polygon(hull_corners([pose], v.length, v.width)[0])
    need = cast(float, c["draught"]) + cast(float, c["under_keel_clearance"])  # the record's
    what = charted_feature(hull, scenario.chart_land, scenario.chart_depths, need,
                           2.0 * cast(float, c["simplify"]))
    return f"{what}; {obstacle.describe()}"


@dataclass(frozen=True)
class Enclosure:
    """Why a disc cannot get from one point to another: the obstacles (indices) whose grown
    outlines bound the goal's pocket of water, and whether the area's edge closes it too."""

    obstacles: tuple[int, ...]
    edge: bool

    def describe(self, what: str = "goal") -> str:
        names = _ranges(self.obstacles)
        edge = " and the area's edge" if self.edge else ""
        return f"the {what} is not reachable: {names}{edge} close it off"


def _ranges(indices: tuple[int, ...]) -> str:
    """``obstacles[3..5], [9]`` for (3, 4, 5, 9)."""
    runs: list[list[int]] = []
    for i in indices:
        if runs and i == runs[-1][-1] + 1:
            runs[-1].append(i)
        else:
            runs.append([i])
    parts = [f"[{r[0]}]" if len(r) == 1 else f"[{r[0]}..{r[-1]}]" for r in runs]
    return "obstacles" + ", ".join(parts) if parts else "no obstacle"


def _grown(space: DiscSpace, pad: float = 0.0) -> list[shapely.Geometry]:
    return [o.footprint().buffer(space.radius + pad, quad_segs=16)
            for o in space.world.obstacles]


def free_water(space: DiscSpace, pad: float = 0.0,
               grown: list[shapely.Geometry] | None = None) -> shapely.Geometry:
    """Where the centre of the disc of ``space`` may be, kept ``pad`` further off (m): its
    bounds (shrunk by ``pad``) less every obstacle grown by the radius plus ``pad`` (shapely's
    buffer, 16 chords a quarter circle, which lie inside the exact grown shape: the polygon
    holds every free point, and reaches past the free space by at most 0.12 % of the radius
    at a rounded corner). A polygon, or several (the pockets of water), with holes."""
    grown = _grown(space, pad) if grown is None else grown
    b = space.bounds.shrunk(pad)
    water = shapely.box(b.x_min, b.y_min, b.x_max, b.y_max)
    return water.difference(shapely.union_all(grown)) if grown else water


def enclosure(space: DiscSpace, start: PointLike, goal: PointLike) -> Enclosure | None:
    """The obstacles that wall ``goal`` off from ``start`` for the disc of ``space`` (its
    radius from the obstacles, its edge from the area's edge), or None when they lie in one
    pocket of free water: the free region is the area shrunk by the edge less every
    obstacle grown by the radius (shapely's exact buffer), and a pocket is one of its parts."""
    grown = _grown(space)
    b = space.bounds
    water = shapely.box(b.x_min, b.y_min, b.x_max, b.y_max)
    free = free_water(space, grown=grown)
    pockets = list(getattr(free, "geoms", [free]))
    a, g = shapely.Point(*map(float, start[:2])), shapely.Point(*map(float, goal[:2]))

    def pocket_of(point: shapely.Point) -> int | None:
        near = [(p.distance(point), k) for k, p in enumerate(pockets)]
        return min(near)[1] if near and min(near)[0] < 1e-6 else None

    ka, kg = pocket_of(a), pocket_of(g)
    if ka is None or kg is None or ka == kg:
        return None
    rim = pockets[kg].boundary
    walls = tuple(i for i, shape in enumerate(grown) if shape.distance(rim) < 1e-6)
    edge = water.boundary.distance(rim) < 1e-6
    return Enclosure(walls, edge)
