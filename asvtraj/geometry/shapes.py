"""The shapes: boxes, obstacles (cuboids, cylinders, polygons), strips, and their frames.

Terms used across the package:

* *obstacle*: a :class:`Cuboid` (a rectangle in plan, turned by ``yaw``), a :class:`Cylinder`
  (a disc in plan) or a :class:`Polygon` (any simple polygon, convex or not, with holes if
  need be). All are vertical prisms: only their footprint in the water plane matters.
* *box*: an axis-aligned rectangle, :class:`Box`. The navigable area and every sailing corridor
  are boxes.
* *hull footprint*: the vessel's ``length`` x ``width`` rectangle centred on its position and
  turned by its heading ``psi`` (anticlockwise from +x).
* *signed distance*: positive outside a shape, negative inside (minus the penetration depth).

The hull's footprint is :mod:`asvtraj.geometry.hull`; the exact distances between all of
these are :mod:`asvtraj.geometry.distance`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TypeAlias

import numpy as np
import shapely
import shapely.ops
from numpy.typing import ArrayLike, NDArray

Array: TypeAlias = NDArray[np.float64]


@dataclass(frozen=True)
class Box:
    """Axis-aligned rectangle ``[x_min, x_max] x [y_min, y_max]`` (m). May be degenerate."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    @staticmethod
    def around(points: ArrayLike) -> Box:
        """The smallest box holding ``points`` ((N, 2))."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return Box(float(p[:, 0].min()), float(p[:, 0].max()), float(p[:, 1].min()),
                   float(p[:, 1].max()))

    @property
    def width(self) -> float:
        return self.x_max - self.x_min

    @property
    def height(self) -> float:
        return self.y_max - self.y_min

    @property
    def center(self) -> tuple[float, float]:
        return (0.5 * (self.x_min + self.x_max), 0.5 * (self.y_min + self.y_max))

    def contains(self, points: ArrayLike, tol: float = 1e-9) -> bool:
        """True when every point of ``points`` ((2,) or (N, 2)) is inside, within ``tol``."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return bool(np.all((p[:, 0] >= self.x_min - tol) & (p[:, 0] <= self.x_max + tol)
                           & (p[:, 1] >= self.y_min - tol) & (p[:, 1] <= self.y_max + tol)))

    def contains_box(self, other: Box, tol: float = 1e-9) -> bool:
        return (other.x_min >= self.x_min - tol and other.x_max <= self.x_max + tol
                and other.y_min >= self.y_min - tol and other.y_max <= self.y_max + tol)

    def shrunk(self, margin: float) -> Box:
        """The box moved inwards by ``margin`` on every side (may come out empty)."""
        return Box(self.x_min + margin, self.x_max - margin, self.y_min + margin,
                   self.y_max - margin)

    @property
    def is_empty(self) -> bool:
        return self.x_min > self.x_max or self.y_min > self.y_max

    def intersect(self, other: Box) -> Box:
        return Box(max(self.x_min, other.x_min), min(self.x_max, other.x_max),
                   max(self.y_min, other.y_min), min(self.y_max, other.y_max))

    def as_dict(self) -> dict[str, float]:
        return {"x_min": self.x_min, "x_max": self.x_max, "y_min": self.y_min,
                "y_max": self.y_max}


@dataclass(frozen=True)
class Cuboid:
    """A ``size = (x-extent, y-extent)`` rectangle centred on ``center``, turned by ``yaw``."""

    center: tuple[float, float]
    size: tuple[float, float]
    yaw: float = 0.0

    @property
    def corners(self) -> Array:
        """(4, 2) corners, anticlockwise."""
        return rectangle_corners(self.center, self.size, self.yaw)

    @property
    def area(self) -> float:
        return self.size[0] * self.size[1]

    def as_dict(self) -> dict[str, object]:
        return {"type": "cuboid", "center": list(self.center), "size": list(self.size),
                "yaw_deg": math.degrees(self.yaw)}

    def describe(self) -> str:
        yaw = f", yaw {math.degrees(self.yaw):g} deg" if self.yaw else ""
        return (f"cuboid {self.size[0]:g} x {self.size[1]:g} m at "
                f"({self.center[0]:g}, {self.center[1]:g}){yaw}")


@dataclass(frozen=True)
class Cylinder:
    """A disc of ``radius`` centred on ``center``."""

    center: tuple[float, float]
    radius: float

    @property
    def area(self) -> float:
        return math.pi * self.radius**2

    def as_dict(self) -> dict[str, object]:
        return {"type": "cylinder", "center": list(self.center), "radius": self.radius}

    def describe(self) -> str:
        return f"cylinder r = {self.radius:g} m at ({self.center[0]:g}, {self.center[1]:g})"


@dataclass(frozen=True)
class Polygon:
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
    def _boundary(self) -> shapely.Geometry:
        return self.shape.boundary

    @cached_property
    def center(self) -> tuple[float, float]:
        """A point inside the polygon (its pole of inaccessibility, roughly its middle)."""
        p = shapely.ops.polylabel(self.shape, tolerance=1e-3) if self.shape.area > 0 else \
            self.shape.representative_point()
        return (float(p.x), float(p.y))

    @property
    def corners(self) -> Array:
        """(K, 2) outline, anticlockwise."""
        return np.asarray(self.points, dtype=float)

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
        """Signed distance to ``geometry`` (whose vertices are ``vertices``): exact when
        apart; when they overlap, minus the deepest vertex of either inside the other (a
        lower bound of the penetration depth; the sign is exact)."""
        if not self.shape.intersects(geometry):
            return float(self.shape.distance(geometry))
        inside = shapely.contains_xy(self.shape, vertices[:, 0], vertices[:, 1])
        depth = float(shapely.distance(self._boundary,
                                       shapely.points(vertices[inside])).max()) \
            if inside.any() else 0.0
        mine = self.corners
        theirs = shapely.contains_xy(geometry, mine[:, 0], mine[:, 1])
        if theirs.any():
            depth = max(depth, float(shapely.distance(geometry.boundary,
                                                      shapely.points(mine[theirs])).max()))
        return -depth


Obstacle: TypeAlias = Cuboid | Cylinder | Polygon


def rotation(psi: float) -> Array:
    """2-D rotation matrix R(psi), body to earth (the paper's R(psi), upper-left block)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s], [s, c]])


def rectangle_corners(center: ArrayLike, size: ArrayLike, yaw: float) -> Array:
    """(4, 2) corners of a ``size`` rectangle centred on ``center`` and turned by ``yaw``."""
    hx, hy = 0.5 * np.asarray(size, dtype=float)
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    return np.asarray(center, dtype=float) + local @ rotation(yaw).T


def wrap_angle(angle: ArrayLike) -> Array:
    """Angles mapped to ``[-pi, pi)``."""
    a = np.asarray(angle, dtype=float)
    return (a + np.pi) % (2.0 * np.pi) - np.pi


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


def box_corners(box: Box) -> Array:
    """(4, 2) corners of an axis-aligned box, anticlockwise."""
    return rectangle_corners(box.center, (box.width, box.height), 0.0)


@dataclass(frozen=True)
class Strip:
    """A turned rectangle for the centre: ``along`` and ``across`` bound its coordinates on
    the axes (cos angle, sin angle) and (-sin angle, cos angle)."""

    angle: float
    along: tuple[float, float]
    across: tuple[float, float]

    @property
    def axes(self) -> tuple[tuple[float, float], tuple[float, float]]:
        c, s = math.cos(self.angle), math.sin(self.angle)
        return (c, s), (-s, c)

    def corners(self) -> Array:
        """(4, 2) corners, anticlockwise."""
        (ax, ay), (nx, ny) = self.axes
        a, n = 0.5 * sum(self.along), 0.5 * sum(self.across)
        return rectangle_corners((a * ax + n * nx, a * ay + n * ny),
                                 (self.along[1] - self.along[0],
                                  self.across[1] - self.across[0]), self.angle)

    def as_dict(self) -> dict[str, object]:
        return {"angle_deg": math.degrees(self.angle), "along": list(self.along),
                "across": list(self.across)}

    @staticmethod
    def around(a: ArrayLike, b: ArrayLike, half_width: float) -> Strip:
        """The strip of ``half_width`` either side of the segment ``a``-``b``, end to end."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        angle = math.atan2(b[1] - a[1], b[0] - a[0])
        c, s = math.cos(angle), math.sin(angle)
        along = sorted((c * a[0] + s * a[1], c * b[0] + s * b[1]))
        across = -s * a[0] + c * a[1]
        return Strip(angle, (along[0], along[1]), (across - half_width, across + half_width))


def segment_box(a: ArrayLike, b: ArrayLike) -> Box:
    """The bounding box of the segment ``a``-``b``."""
    ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
    return Box(min(ax, bx), max(ax, bx), min(ay, by), max(ay, by))


def arc_lengths(points: ArrayLike) -> Array:
    """(N,) m: the arc length along a polyline ((N, 2)) at each of its vertices, from 0."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])


def polyline_length(points: ArrayLike) -> float:
    """Arc length of a polyline ((N, 2))."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
