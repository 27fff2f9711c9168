"""The free water of a map, as triangles: uniform samples in it for the RRT*, and the channel
from the start to the goal through it (a route of its own when the RRT* finds none).

Terms: the *free water* is where the centre of the planner's disc may be (the bounds less
every obstacle grown by the disc's radius, :func:`asvtraj.world.space.free_water`); a
*pocket* is one connected part of it, and the RRT*'s tree can only ever grow in the start's.
Its constrained Delaunay triangulation (GEOS) covers the pocket exactly, so a triangle drawn
in proportion to its area and a point drawn uniformly in that triangle (Osada et al. 2002,
"Shape distributions", eq. 1) is a uniform sample of the pocket. A *portal* is an edge two
triangles share. The *channel* is the chain of triangles from the start's to the goal's that
a shortest walk between triangles crosses (Dijkstra, each step from a triangle's centroid
through the portal's midpoint to the next centroid), and its *route* the shortest polyline
inside that chain: the funnel algorithm (Lee & Preparata 1984, as Mononen's "simple stupid
funnel" writes it), whose corners are the chain's corners.

The channel is found in the free water kept :data:`CHANNEL_PAD` further from every obstacle
(a coarser polygon, its pad grown by the chords' error), so its route, whose corners touch
that water's edge, stays clear of the real one; it is checked move by move through the
planner's own space all the same.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from asvtraj.frontend.corridors import Polyline
from asvtraj.frontend.route import route_free
from asvtraj.geometry.shapes import PointLike
from asvtraj.world.space import DiscSpace, free_water

Array = NDArray[np.float64]

# The RRT* samples the free water instead of its bounds where the free water is less than this
# share of the bounds (most of the rectangle is obstacle: land, shallows). Above it, uniform
# samples of the rectangle fall in the water often enough, and every map that plans today
# keeps its samples: the paper map 0.67, the random maps 0.67-1, the harbour scenarios 0.6-0.75,
# scenarios/helsinki.yaml 0.38 (results/bench/frontend_water.md).
FREE_SHARE_MAX = 1.0 / 3.0
# Before the first path, this share of the samples falls in the channel (the rest uniform in
# the free water), as the goal bias draws the goal: the tree is drawn along the way the
# connectivity check found, and every part of the water keeps its chance.
CHANNEL_SHARE = 0.2
CHANNEL_PAD = 0.05  # m: the channel keeps this much further off the obstacles than the disc
_ON = 1e-6  # m: a point this near a pocket is in it
_QUAD_SEGS = 4  # chords a quarter circle in the channel's water (few vertices to triangulate)


@dataclass(frozen=True)
class Triangles:
    """A region as triangles, for uniform samples of it: ``corners`` (T, 3, 2), ``cdf`` (T,)
    the cumulative share of the area, ``area`` (m^2)."""

    corners: Array
    cdf: Array
    area: float

    @staticmethod
    def of(corners: Array) -> Triangles:
        a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
        areas = 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                             - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
        total = float(areas.sum())
        return Triangles(corners, np.cumsum(areas) / max(total, 1e-300), total)

    def point(self, u: Array) -> Array:
        """The point of three uniform numbers ``u`` in [0, 1): a triangle by the first (in
        proportion to its area), a point in it by the other two (P = (1 - sqrt u1) A +
        sqrt u1 (1 - u2) B + sqrt u1 u2 C)."""
        k = min(int(np.searchsorted(self.cdf, u[0], side="right")), len(self.corners) - 1)
        a, b, c = self.corners[k]
        r = math.sqrt(u[1])
        p: Array = (1.0 - r) * a + r * (1.0 - u[2]) * b + r * u[2] * c
        return p

    def holding(self, point: PointLike) -> int | None:
        """The triangle that holds ``point`` (on its edge counts), or None."""
        p = np.asarray(point, dtype=float)[:2]
        a, b, c = self.corners[:, 0], self.corners[:, 1], self.corners[:, 2]

        def side(u: Array, v: Array) -> Array:
            s: Array = ((v[:, 0] - u[:, 0]) * (p[1] - u[:, 1])
                        - (v[:, 1] - u[:, 1]) * (p[0] - u[:, 0]))
            return s

        s1, s2, s3 = side(a, b), side(b, c), side(c, a)
        tol = 1e-9 * max(1.0, float(np.abs(p).max()))
        inside = ((s1 >= -tol) & (s2 >= -tol) & (s3 >= -tol)) | \
            ((s1 <= tol) & (s2 <= tol) & (s3 <= tol))
        found = np.nonzero(inside)[0]
        return int(found[0]) if len(found) else None


@dataclass(frozen=True)
class Along:
    """Points along a polyline, uniform by arc length (what the channel's samples are)."""

    line: Polyline

    def point(self, u: Array) -> Array:
        """The point at the share ``u[0]`` of the length."""
        return self.line.at(float(u[0]) * self.line.length)


def _triangles(region: shapely.Geometry) -> Triangles:
    parts = shapely.get_parts(shapely.constrained_delaunay_triangles(region))
    corners = shapely.get_coordinates(parts).reshape(len(parts), 4, 2)[:, :3]
    return Triangles.of(np.ascontiguousarray(corners))


@dataclass(frozen=True)
class Water:
    """The start's pocket of free water (``region``, a shapely polygon with holes, and its
    ``triangles``), the share of the bounds that is free water, and the channel's route to
    the goal (None where the padded water does not join the two)."""

    region: shapely.Geometry
    share: float
    route: Array | None  # (K, 2) start -> goal through the channel, every move free

    @cached_property
    def triangles(self) -> Triangles:
        """The pocket's triangles (made on first use: a fallback needs only the route)."""
        return _triangles(self.region)

    @cached_property
    def channel(self) -> Along | None:
        """The channel's route, to sample along (None: no channel)."""
        return None if self.route is None else Along(Polyline(self.route))

    @property
    def area(self) -> float:
        return self.triangles.area

    def point(self, u: Array) -> Array:
        return self.triangles.point(u)

    def contains(self, point: PointLike) -> bool:
        return bool(shapely.contains_xy(self.region, float(point[0]), float(point[1])))


def mostly_obstacles(space: DiscSpace, share: float = FREE_SHARE_MAX) -> bool:
    """Whether less than ``share`` of the bounds is free water. The obstacles grown by the
    disc cover at most their area + perimeter x radius + pi radius^2 each (Steiner's formula,
    an upper bound for any shape): where that leaves ``share`` free, the union is not built."""
    b, r = space.bounds, space.radius
    total = b.width * b.height
    if total <= 0.0:
        return False
    covered = sum(o.area + o.footprint().length * r + math.pi * r * r
                  for o in space.world.obstacles)
    if covered <= (1.0 - share) * total:
        return False
    return bool(space.water.area < share * total)


def _pocket(free: shapely.Geometry, point: PointLike) -> shapely.Geometry | None:
    p = shapely.Point(float(point[0]), float(point[1]))
    near = [(part.distance(p), k) for k, part in enumerate(shapely.get_parts(free))]
    if not near or min(near)[0] > _ON:
        return None
    return shapely.get_parts(free)[min(near)[1]]


def find_water(space: DiscSpace, start: PointLike, goal: PointLike) -> Water | None:
    """The start's pocket of free water and the channel through it to ``goal`` (None when
    the start is in no pocket: then it is not free)."""
    free = space.water
    pocket = _pocket(free, start)
    if pocket is None:
        return None
    b = space.bounds
    share = float(free.area) / max(b.width * b.height, 1e-300)
    shapely.prepare(pocket)
    route = _channel(space, np.asarray(start, dtype=float)[:2],
                     np.asarray(goal, dtype=float)[:2])
    return Water(pocket, share, route)


def _channel(space: DiscSpace, start: Array, goal: Array) -> Array | None:
    """The channel's route, start -> goal, found in the water kept :data:`CHANNEL_PAD`
    further off (None where that water does not join them, or the route is not free for the
    disc)."""
    # The obstacles grown by the disc and a pad that keeps the chords of a coarse buffer
    # (4 a quarter circle: chords at cos(pi / 16) of its radius) CHANNEL_PAD off the disc.
    pad = (space.radius + CHANNEL_PAD) / math.cos(math.pi / (4 * _QUAD_SEGS)) - space.radius
    grown = [shapely.Point(o.disc[0]).buffer(o.disc[1] + space.radius + pad,
                                             quad_segs=_QUAD_SEGS) if o.disc is not None
             else o.footprint().buffer(space.radius + pad, quad_segs=_QUAD_SEGS)
             for o in space.world.obstacles]
    padded = free_water(space, pad, grown=grown)
    if padded.is_empty:
        return None
    # the ends themselves, or their nearest points of the padded water
    ends = [np.asarray(shapely.shortest_line(padded, shapely.Point(*p)).coords[0], dtype=float)
            for p in (start, goal)]
    inner = taut_route(padded, ends[0], ends[1])
    if inner is None:
        return None
    route = _distinct(np.vstack([start, inner, goal]))
    return route if route_free(route, space) else None


def _distinct(points: Array) -> Array:
    """``points`` without a point that repeats the one before it."""
    return points[np.r_[True, np.any(np.diff(points, axis=0) != 0.0, axis=1)]]


def taut_route(region: shapely.Geometry, start: ArrayLike, goal: ArrayLike) -> Array | None:
    """The shortest polyline from ``start`` to ``goal`` inside the chain of ``region``'s
    triangles that a shortest walk between them crosses (see the module docstring): (K, 2),
    start -> goal. None when they lie in different pockets of ``region``."""
    s, g = np.asarray(start, dtype=float)[:2], np.asarray(goal, dtype=float)[:2]
    pocket = _pocket(region, s)
    if pocket is None or pocket.distance(shapely.Point(*g)) > _ON:
        return None
    triangles = _triangles(pocket)
    chain = _chain(triangles, s, g)
    if chain is None:
        return None
    return _distinct(np.array(_funnel(_portals(triangles.corners, chain, s, g))))


def _chain(triangles: Triangles, start: Array, goal: Array) -> list[int] | None:
    """The triangles (indices) a shortest walk from the start's to the goal's crosses."""
    first, last = triangles.holding(start), triangles.holding(goal)
    if first is None or last is None:
        return None
    corners = triangles.corners
    count = len(corners)
    flat = corners.reshape(-1, 2)
    _, vertex = np.unique(flat, axis=0, return_inverse=True)
    vertex = vertex.reshape(count, 3)
    sides = np.stack([vertex[:, [0, 1]], vertex[:, [1, 2]], vertex[:, [2, 0]]], axis=1)
    sides = np.sort(sides, axis=2).reshape(-1, 2)  # (3 T, 2) vertex pairs
    _, edge = np.unique(sides, axis=0, return_inverse=True)
    owner = np.repeat(np.arange(count), 3)
    order = np.argsort(edge, kind="stable")
    e, t = edge[order], owner[order]
    shared = np.nonzero(e[1:] == e[:-1])[0]  # portals: an edge in two triangles
    a, b = t[shared], t[shared + 1]
    side = order[shared]  # (triangle a's) side index into the flat sides
    i, j = side // 3, side % 3
    middle = 0.5 * (corners[i, j] + corners[i, (j + 1) % 3])
    centroid = corners.mean(axis=1)
    weight = (np.hypot(*(middle - centroid[a]).T) + np.hypot(*(middle - centroid[b]).T)
              + 1e-12)
    graph = coo_matrix((np.r_[weight, weight], (np.r_[a, b], np.r_[b, a])),
                       shape=(count, count)).tocsr()
    _, before = dijkstra(graph, indices=first, return_predecessors=True)
    if last != first and before[last] < 0:
        return None
    chain = [last]
    while chain[-1] != first:
        chain.append(int(before[chain[-1]]))
    return chain[::-1]


def _cross(o: Array, a: Array, b: Array) -> float:
    """> 0 when ``b`` lies left of the ray from ``o`` through ``a``."""
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def _portals(corners: Array, chain: list[int], start: Array, goal: Array
             ) -> list[tuple[Array, Array]]:
    """(left, right) of each portal the chain crosses, as seen crossing it, between the
    start's and the goal's degenerate portals."""
    out = [(start, start)]
    for here, there in zip(chain[:-1], chain[1:], strict=True):
        mine, theirs = corners[here], corners[there]
        common = [p for p in mine if any(np.array_equal(p, q) for q in theirs)]
        apart = next(p for p in mine if not any(np.array_equal(p, q) for q in theirs))
        a, b = common[0], common[1]
        ahead = 0.5 * (a + b) - apart  # from the triangle's far corner across the portal
        left = a if ahead[0] * (a[1] - apart[1]) - ahead[1] * (a[0] - apart[0]) > 0 else b
        out.append((left, b if left is a else a))
    out.append((goal, goal))
    return out


def _funnel(portals: list[tuple[Array, Array]]) -> list[Array]:
    """The shortest polyline through ``portals`` (the simple stupid funnel algorithm): the
    apex, and the funnel's two sides narrowed portal by portal; when one side would cross the
    other, that other side's point is a corner of the route and the new apex."""
    apex = left = right = portals[0][0]
    apex_i = left_i = right_i = 0
    path = [apex]
    i = 1
    while i < len(portals):
        new_left, new_right = portals[i]
        if _cross(apex, right, new_right) >= 0.0:  # narrows the funnel from the right
            if np.array_equal(apex, right) or _cross(apex, left, new_right) < 0.0:
                right, right_i = new_right, i
            else:  # crosses the left side: its point is a corner
                path.append(left)
                apex, apex_i = left, left_i
                left = right = apex
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        if _cross(apex, left, new_left) <= 0.0:  # narrows it from the left
            if np.array_equal(apex, left) or _cross(apex, right, new_left) > 0.0:
                left, left_i = new_left, i
            else:  # crosses the right side
                path.append(right)
                apex, apex_i = right, right_i
                left = right = apex
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        i += 1
    end = portals[-1][0]
    if not np.array_equal(path[-1], end):
        path.append(end)
    return path
