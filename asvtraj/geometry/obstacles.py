"""The obstacles: what every obstacle shape answers for itself (:class:`Obstacle`), and the
three the scenario file knows (cuboids, cylinders, polygons).

Terms (:mod:`asvtraj.geometry.shapes`): every obstacle is a vertical prism; only its
footprint in the water plane matters; a *signed distance* is positive outside a shape and
negative inside (minus the penetration depth).

This module is longer than 400 lines: it is the protocol every shape answers and the three
shapes that answer it in closed form, each beside its own definition.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import ClassVar

import numpy as np
import shapely
import shapely.ops
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.distance import (
    box_point_distance,
    convex_signed_distance,
    point_segment_distance,
    polygon_edges_distance,
)
from asvtraj.geometry.distance import segment_point_distance as _segment_point_distance
from asvtraj.geometry.shapes import Box, box_corners, rectangle_corners, rotation

Array = NDArray[np.float64]


class Obstacle(ABC):
    """What every obstacle shape answers for itself: its region in the water plane, its
    outline in the collision mesh, its exact distances, itself grown by a margin, and its
    words for messages and records. The world, the front-end, the verification and the
    figures ask only these; none of them knows the kinds of shape.

    A new shape subclasses this (a frozen dataclass) and gives at least ``center``,
    :meth:`footprint`, :meth:`describe` and :meth:`as_dict`: every other answer then comes
    from its footprint polygon (shapely, exact for that polygon). Shapes with a closed form
    (:class:`Cuboid`, :class:`Cylinder`) override them with it.
    """

    #: Whether :meth:`outline` is the shape exactly (so the mesh settles a question about
    #: it); otherwise the outline holds the shape and the world asks :meth:`meets_disc`,
    #: :meth:`meets_capsule` and :meth:`meets_box` for an exact answer.
    exact_outline: ClassVar[bool] = True
    #: Whether the outline is convex (a fan of triangles); otherwise its footprint is
    #: triangulated, holes and all.
    convex: ClassVar[bool] = False

    center: tuple[float, float]  # a point inside the shape (a field, or a property)

    @abstractmethod
    def footprint(self) -> shapely.Geometry:
        """The region it covers in the water plane, as a shapely polygon."""

    @abstractmethod
    def describe(self) -> str:
        """A few words naming it for a message (``cuboid 5 x 4 m at (4.7, 8)``)."""

    @abstractmethod
    def as_dict(self) -> dict[str, object]:
        """Its record in ``summary.json`` (the scenario's keys where it has them)."""

    # -- answers from the footprint (a shape with a closed form overrides them) -------------

    @property
    def area(self) -> float:
        return float(self.footprint().area)

    @property
    def disc(self) -> tuple[tuple[float, float], float] | None:
        """(centre, radius) when the shape is a disc, else None."""
        return None

    @property
    def convex_corners(self) -> Array | None:
        """(K, 2) anticlockwise corners when the shape is a convex polygon, else None."""
        return None

    def outline(self) -> Array:
        """(K, 2) anticlockwise outline in the collision mesh: the shape's (exact) or one
        that holds it (see :attr:`exact_outline`)."""
        return np.asarray(self._region().exterior.coords, dtype=float)[:-1]

    def bounds(self) -> tuple[float, float, float, float]:
        """x_min, x_max, y_min, y_max of the shape."""
        x0, y0, x1, y1 = self._region().bounds
        return (float(x0), float(x1), float(y0), float(y1))

    def reach(self) -> float:
        """The farthest the shape reaches from :attr:`center` (m)."""
        c = np.asarray(self.center, dtype=float)
        return float(np.hypot(*(self.outline() - c).T).max())

    def outline_slack(self) -> float:
        """How much farther than the shape its mesh outline may reach (m)."""
        return 0.0

    def _region(self) -> shapely.Polygon:
        """The footprint as one polygon (the largest part of a multi-part one)."""
        region = self.footprint()
        parts = getattr(region, "geoms", [region])
        return max(parts, key=lambda g: g.area)

    def _boundary(self) -> shapely.Geometry:
        return self.footprint().boundary

    def point_distance(self, points: ArrayLike) -> Array:
        """(N,) exact signed distance from each of ``points`` ((N, 2)) to the boundary."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        d = shapely.distance(self._boundary(), shapely.points(p))
        out: Array = np.where(shapely.contains_xy(self.footprint(), p[:, 0], p[:, 1]), -d, d)
        return out

    def region_distance(self, geometry: shapely.Geometry, vertices: Array) -> float:
        """Signed distance to ``geometry`` (whose vertices are ``vertices``): exact when
        apart; when they overlap, minus the deepest vertex of either inside the other (a
        lower bound of the penetration depth; the sign is exact)."""
        region = self.footprint()
        if not region.intersects(geometry):
            return float(region.distance(geometry))
        inside = shapely.contains_xy(region, vertices[:, 0], vertices[:, 1])
        depth = float(shapely.distance(self._boundary(),
                                       shapely.points(vertices[inside])).max()) \
            if inside.any() else 0.0
        mine = self.outline()
        theirs = shapely.contains_xy(geometry, mine[:, 0], mine[:, 1])
        if theirs.any():
            depth = max(depth, float(shapely.distance(geometry.boundary,
                                                      shapely.points(mine[theirs])).max()))
        return -depth

    def footprint_distance(self, corners: ArrayLike) -> float:
        """Exact signed distance to a convex footprint (e.g. the hull), ``corners`` (K, 2)
        in order (a point or a segment will do)."""
        poly = np.asarray(corners, dtype=float).reshape(-1, 2)
        return self.region_distance(shapely.convex_hull(shapely.multipoints(poly)), poly)

    def segment_distance(self, a: ArrayLike, b: ArrayLike) -> float:
        """Signed distance to the segment ``a``-``b``."""
        return self.footprint_distance(np.vstack([a, b]))

    def hull_distance(self, x: float, y: float, psi: float, length: float, width: float,
                      corners: Array) -> float:
        """Signed distance to the ``length`` x ``width`` hull at (x, y, psi), whose corners
        are ``corners``."""
        return self.footprint_distance(corners)

    def meets_disc(self, x: float, y: float, radius: float) -> bool:
        """Whether a disc of ``radius`` at (x, y) meets it (touching counts)."""
        return float(self.point_distance([(x, y)])[0]) <= radius

    def meets_capsule(self, a: tuple[float, float], b: tuple[float, float],
                      radius: float) -> bool:
        """Whether a disc of ``radius`` swept along ``a``-``b`` meets it."""
        return self.segment_distance(a, b) <= radius

    def meets_box(self, box: Box, radius: float) -> bool:
        """Whether a disc of ``radius`` anywhere in ``box`` meets it."""
        return self.footprint_distance(box_corners(box)) <= radius

    def grown(self, margin: float) -> Obstacle:
        """The shape grown by ``margin`` on every side. A polygon's mitred offset holds every
        point within the margin (a bevel cuts a corner sharper than 2 x the margin's reach,
        never nearer than the margin); holes shrink."""
        if margin <= 0.0:
            return self
        grown = self.footprint().buffer(margin, join_style="mitre", mitre_limit=2.0)
        return polygon_obstacles(grown, getattr(self, "label", ""))[0]

    def circles(self, rho: float) -> list[tuple[Array, float]]:
        """The circles a shortest path among the obstacles bends round, kept ``rho`` clear
        (:mod:`asvtraj.frontend.reference`): the outline's corners."""
        return [(np.asarray(c, dtype=float), rho) for c in self.outline()]


@dataclass(frozen=True)
class Cuboid(Obstacle):
    """A ``size = (x-extent, y-extent)`` rectangle centred on ``center``, turned by ``yaw``."""

    center: tuple[float, float]
    size: tuple[float, float]
    yaw: float = 0.0
    convex: ClassVar[bool] = True

    @property
    def corners(self) -> Array:
        """(4, 2) corners, anticlockwise."""
        return rectangle_corners(self.center, self.size, self.yaw)

    @property
    def convex_corners(self) -> Array:
        return self.corners

    @property
    def area(self) -> float:
        return self.size[0] * self.size[1]

    def footprint(self) -> shapely.Geometry:
        return shapely.Polygon(self.corners)

    def outline(self) -> Array:
        return self.corners

    def bounds(self) -> tuple[float, float, float, float]:
        c = self.corners
        return (c[:, 0].min(), c[:, 0].max(), c[:, 1].min(), c[:, 1].max())

    def point_distance(self, points: ArrayLike) -> Array:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        c = np.asarray(self.center, dtype=float)
        local = (p - c) @ rotation(self.yaw)  # earth -> obstacle frame: R^T (p - c)
        q = np.abs(local) - 0.5 * np.asarray(self.size, dtype=float)
        outside = np.hypot(np.maximum(q[:, 0], 0.0), np.maximum(q[:, 1], 0.0))
        inside = np.minimum(np.maximum(q[:, 0], q[:, 1]), 0.0)
        out: Array = outside + inside
        return out

    def footprint_distance(self, corners: ArrayLike) -> float:
        return convex_signed_distance(np.asarray(corners, dtype=float), self.corners)

    def segment_distance(self, a: ArrayLike, b: ArrayLike) -> float:
        return convex_signed_distance(np.vstack([a, b]), self.corners)

    def grown(self, margin: float) -> Obstacle:
        """Grown by ``margin`` on every side, the corners kept square (a little more than
        the margin there)."""
        if margin <= 0.0:
            return self
        return replace(self, size=(self.size[0] + 2 * margin, self.size[1] + 2 * margin))

    def as_dict(self) -> dict[str, object]:
        return {"type": "cuboid", "center": list(self.center), "size": list(self.size),
                "yaw_deg": math.degrees(self.yaw)}

    def describe(self) -> str:
        yaw = f", yaw {math.degrees(self.yaw):g} deg" if self.yaw else ""
        return (f"cuboid {self.size[0]:g} x {self.size[1]:g} m at "
                f"({self.center[0]:g}, {self.center[1]:g}){yaw}")


CIRCLE_SIDES = 32  # sides of the polygon that stands for a cylinder in the collision mesh


@dataclass(frozen=True)
class Cylinder(Obstacle):
    """A disc of ``radius`` centred on ``center``. Its outline in the collision mesh is the
    circumscribed regular polygon of :data:`CIRCLE_SIDES` sides, slightly larger than the
    disc, so the disc's own formulas settle what the mesh finds near it."""

    center: tuple[float, float]
    radius: float
    exact_outline: ClassVar[bool] = False
    convex: ClassVar[bool] = True

    @property
    def area(self) -> float:
        return math.pi * self.radius**2

    @property
    def disc(self) -> tuple[tuple[float, float], float]:
        return self.center, self.radius

    def footprint(self) -> shapely.Geometry:
        return shapely.Point(self.center).buffer(self.radius, quad_segs=16)

    def outline(self) -> Array:
        k = np.arange(CIRCLE_SIDES)
        r = self.radius / math.cos(math.pi / CIRCLE_SIDES)
        theta = 2.0 * math.pi * k / CIRCLE_SIDES
        out: Array = np.asarray(self.center) + r * np.column_stack([np.cos(theta), np.sin(theta)])
        return out

    def bounds(self) -> tuple[float, float, float, float]:
        (cx, cy), r = self.center, self.radius
        return (cx - r, cx + r, cy - r, cy + r)

    def reach(self) -> float:
        return self.radius

    def outline_slack(self) -> float:
        return self.radius * (1.0 / math.cos(math.pi / CIRCLE_SIDES) - 1.0)

    def point_distance(self, points: ArrayLike) -> Array:
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        c = np.asarray(self.center, dtype=float)
        out: Array = np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]) - self.radius
        return out

    def footprint_distance(self, corners: ArrayLike) -> float:
        """The signed distance from the disc's centre to the polygon, less the radius."""
        poly = np.asarray(corners, dtype=float)
        center = np.asarray(self.center, dtype=float)
        outside = polygon_edges_distance(center[None, :], poly)
        edges = np.roll(poly, -1, axis=0) - poly
        cross = edges[:, 0] * (center[1] - poly[:, 1]) - edges[:, 1] * (center[0] - poly[:, 0])
        nxt = np.roll(poly, -1, axis=0)
        area2 = float(np.sum(poly[:, 0] * nxt[:, 1] - nxt[:, 0] * poly[:, 1]))
        inside = abs(area2) > 1e-18 and bool(np.all(cross >= 0.0) or np.all(cross <= 0.0))
        return (-outside if inside else outside) - self.radius

    def segment_distance(self, a: ArrayLike, b: ArrayLike) -> float:
        return float(point_segment_distance([self.center], a, b)[0]) - self.radius

    def hull_distance(self, x: float, y: float, psi: float, length: float, width: float,
                      corners: Array) -> float:
        """The disc's centre in the hull's frame, against the hull's box."""
        c, s = math.cos(psi), math.sin(psi)
        dx, dy = self.center[0] - x, self.center[1] - y
        hull = Box(-0.5 * length, 0.5 * length, -0.5 * width, 0.5 * width)
        return box_point_distance(hull, c * dx + s * dy, -s * dx + c * dy) - self.radius

    def meets_disc(self, x: float, y: float, radius: float) -> bool:
        return math.hypot(x - self.center[0], y - self.center[1]) <= self.radius + radius

    def meets_capsule(self, a: tuple[float, float], b: tuple[float, float],
                      radius: float) -> bool:
        return _segment_point_distance(a[0], a[1], b[0], b[1], *self.center) <= \
            self.radius + radius

    def meets_box(self, box: Box, radius: float) -> bool:
        return box_point_distance(box, *self.center) <= self.radius + radius

    def grown(self, margin: float) -> Obstacle:
        if margin <= 0.0:
            return self
        return replace(self, radius=self.radius + margin)

    def circles(self, rho: float) -> list[tuple[Array, float]]:
        return [(np.asarray(self.center, dtype=float), self.radius + rho)]

    def as_dict(self) -> dict[str, object]:
        return {"type": "cylinder", "center": list(self.center), "radius": self.radius}

    def describe(self) -> str:
        return f"cylinder r = {self.radius:g} m at ({self.center[0]:g}, {self.center[1]:g})"


@dataclass(frozen=True)
class Polygon(Obstacle):
    """A simple polygon (convex or not) with optional holes: ``points`` is its outline,
    anticlockwise, each hole clockwise, no vertex repeated (the loader normalises both).
    Exact distances come from shapely (GEOS)."""

    points: tuple[tuple[float, float], ...]
    holes: tuple[tuple[tuple[float, float], ...], ...] = ()
    label: str = field(default="", compare=False)  # where it came from, for messages

    @cached_property
    def shape(self) -> shapely.Polygon:
        return shapely.Polygon(self.points, self.holes)

    @cached_property
    def _boundary_cached(self) -> shapely.Geometry:
        return self.shape.boundary

    def _boundary(self) -> shapely.Geometry:
        return self._boundary_cached

    def footprint(self) -> shapely.Geometry:
        return self.shape

    @cached_property
    def center(self) -> tuple[float, float]:  # type: ignore[override]  # derived
        """A point inside the polygon (its pole of inaccessibility, roughly its middle)."""
        p = shapely.ops.polylabel(self.shape, tolerance=1e-3) if self.shape.area > 0 else \
            self.shape.representative_point()
        return (float(p.x), float(p.y))

    @property
    def corners(self) -> Array:
        """(K, 2) outline, anticlockwise."""
        return np.asarray(self.points, dtype=float)

    def outline(self) -> Array:
        return self.corners

    @property
    def area(self) -> float:
        return float(self.shape.area)

    def describe(self) -> str:
        where = f" ({self.label})" if self.label else ""
        x, y = self.center
        holes = f", {len(self.holes)} holes" if self.holes else ""
        return f"polygon of {len(self.points)} vertices{holes} around ({x:.4g}, {y:.4g}){where}"

    def as_dict(self) -> dict[str, object]:
        out: dict[str, object] = {"type": "polygon", "points": [list(p) for p in self.points]}
        if self.holes:
            out["holes"] = [[list(p) for p in h] for h in self.holes]
        return out

    def signed_distance_to(self, geometry: shapely.Geometry, vertices: Array) -> float:
        """:meth:`Obstacle.region_distance` (kept under its older name)."""
        return self.region_distance(geometry, vertices)


def polygon_problem(points: ArrayLike) -> str | None:
    """Why ``points`` ((K, 2), the outline in either order, not closed) is not a simple
    polygon, naming the offending vertex; None when it is one."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) >= 2 and np.array_equal(p[0], p[-1]):
        p = p[:-1]  # a closing vertex repeating the first is allowed
    if len(p) < 3:
        return f"a polygon needs at least 3 vertices, got {len(p)}"
    for k in range(len(p)):
        if np.array_equal(p[k], p[k - 1]):
            return f"vertex {k} ({p[k, 0]:g}, {p[k, 1]:g}) repeats vertex {(k - 1) % len(p)}"
    if np.linalg.matrix_rank(p - p[0], tol=1e-9) < 2:
        return "the vertices enclose no area (all on one line)"
    nxt = np.roll(p, -1, axis=0)
    n = len(p)
    edges = [shapely.LineString([p[k], nxt[k]]) for k in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):  # neighbours share a vertex
                touch = edges[i].intersection(edges[j])
                if touch.geom_type == "Point":
                    continue
            elif not edges[i].intersects(edges[j]):
                continue
            where = edges[i].intersection(edges[j]).representative_point()
            return (f"the edge from vertex {i} ({p[i, 0]:g}, {p[i, 1]:g}) crosses the edge "
                    f"from vertex {j} ({p[j, 0]:g}, {p[j, 1]:g}) at ({where.x:.4g}, "
                    f"{where.y:.4g}); a polygon must not cross or touch itself")
    return None


def _ring(coords: ArrayLike, anticlockwise: bool) -> tuple[tuple[float, float], ...]:
    ring = shapely.LinearRing(coords)
    c = np.asarray(ring.coords)[:-1]
    if ring.is_ccw != anticlockwise:
        c = c[::-1]
    return tuple((float(x), float(y)) for x, y in c)


def polygon_obstacles(geometry: shapely.Geometry, label: str = "") -> list[Polygon]:
    """The polygons of a shapely geometry (a clip's result may be several, or lines and
    points where it only touched: those are dropped), outlines anticlockwise."""
    parts = [g for g in getattr(geometry, "geoms", [geometry])
             if g.geom_type in ("Polygon", "MultiPolygon")]
    out = []
    for part in parts:
        for poly in getattr(part, "geoms", [part]):
            poly = shapely.normalize(poly.simplify(0.0))
            if poly.is_empty or poly.area < 1e-9:
                continue
            out.append(Polygon(_ring(poly.exterior.coords, True),
                               tuple(_ring(h.coords, False) for h in poly.interiors), label))
    return out


