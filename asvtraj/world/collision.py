"""The collision world: every FCL object lives here, and only plain floats and bools leave.

Obstacles are vertical prisms standing on the water plane, and every query shape (a point, a
disc, a capsule swept by a disc, a box, the hull) lies in that plane, z = 0. What the
queries meet is therefore each prism's base, the obstacle's footprint: triangulated, every
obstacle's footprint goes into **one** FCL BVH model, so a query is one call into FCL's C++
(no Python callback per candidate pair) and its cost grows with the logarithm of the number
of obstacles. Because the footprint is a filled region, a query shape lying wholly inside an
obstacle touches it too.

Each obstacle gives its outline in the mesh (:meth:`asvtraj.geometry.obstacles.Obstacle.outline`):
cuboids and polygons exactly (trimesh's prism of a polygon, whose base is the triangulated
footprint, holes and all), a cylinder as its circumscribed regular polygon, slightly larger
than the disc. So the mesh answers only the broad question (which obstacles may matter),
conservatively: whatever it says is clear is clear. The answer for every obstacle it names
is then settled by the shape's own exact distances (the tests hold the two to 1e-9 of each
other).

The swept-disc questions (is a disc, a capsule, a box swept by a disc free?), the planner's
hot path, ask a second BVH of the exact outlines alone (one FCL call, the first contact
answers), and settle the shapes whose outline is not exact (cylinders) by their own formulas,
finding them by their centres in a KD-tree: a cylinder's polygon would answer with one
contact per triangle it touches, and collecting them cost more than the rest of the query.

Queries:

* :meth:`World.clearance`, :meth:`World.nearest` -- signed distance from a point to the
  nearest obstacle surface (negative inside);
* :meth:`World.hull_clearance` -- the same for the hull footprint at a pose;
* :meth:`World.disc_free`, :meth:`World.capsule_free`, :meth:`World.box_free`,
  :meth:`World.polygon_free` -- whether a disc of a given radius, placed at a point / swept
  along a segment / swept over a box or a convex polygon, stays clear (touching is not).

:class:`DiscSpace` wraps a world and a radius into the small ``FreeSpace`` interface the RRT*
planner asks its questions through.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import cached_property

import fcl
import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

from asvtraj.geometry.distance import (
    footprint_signed_distance,
    obstacles_signed_distance,
    point_signed_distance,
)
from asvtraj.geometry.hull import hull_area_margin, hull_corners
from asvtraj.geometry.obstacles import Obstacle
from asvtraj.geometry.shapes import Box, PointLike, box_corners
from asvtraj.scenario.records import Scenario
from asvtraj.world.clearances import Clearances

_EPS = 1e-7  # m; broad-phase queries are grown by this, so FCL's tolerance hides no contact
_POINT_RADIUS = 1e-9  # m; FCL has no point shape, a tiny sphere is one
_HEIGHT = 1.0  # m; query boxes reach this far above and below the water plane
_MAX_CONTACTS = 1_000_000


def _transform(x: float, y: float, yaw: float = 0.0) -> fcl.Transform:
    if yaw == 0.0:  # the common case (discs, corridor boxes): a translation only
        return fcl.Transform(np.array((x, y, 0.0)))
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return fcl.Transform(rot, np.array([x, y, 0.0]))


def _sphere(x: float, y: float, radius: float) -> fcl.CollisionObject:
    return fcl.CollisionObject(fcl.Sphere(max(radius, _POINT_RADIUS)), _transform(x, y))


def _capsule(a: PointLike, b: PointLike, radius: float) -> fcl.CollisionObject:
    """A disc of ``radius`` swept along ``a``-``b``: an FCL capsule lying in the water plane,
    its axis (FCL's local z) turned onto the segment by the rotation with columns
    (-dy, dx, 0), (0, 0, 1), (dx, dy, 0)."""
    ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
    length = math.hypot(bx - ax, by - ay)
    if length < 1e-12:
        return _sphere(ax, ay, radius)
    dx, dy = (bx - ax) / length, (by - ay) / length
    tf = fcl.Transform(np.array(((-dy, 0.0, dx), (dx, 0.0, dy), (0.0, 1.0, 0.0))),
                       np.array((0.5 * (ax + bx), 0.5 * (ay + by), 0.0)))
    return fcl.CollisionObject(fcl.Capsule(max(radius, _POINT_RADIUS), length), tf)


def _box(cx: float, cy: float, sx: float, sy: float, yaw: float = 0.0,
         flat: bool = False) -> fcl.CollisionObject:
    """A box in the water plane. FCL's box-triangle *collision* is reliable only for a box
    that reaches above and below the plane, its *distance* only for a flat one."""
    return fcl.CollisionObject(fcl.Box(max(sx, _POINT_RADIUS), max(sy, _POINT_RADIUS),
                                       _POINT_RADIUS if flat else _HEIGHT),
                               _transform(cx, cy, yaw))


class World:
    """The collision world of a set of obstacles inside an area (see the module docstring).

    The area is not an obstacle: queries about it are plain box arithmetic (:attr:`area`).
    """

    def __init__(self, obstacles: Sequence[Obstacle], area: Box):
        self.obstacles: tuple[Obstacle, ...] = tuple(obstacles)
        self.area = area
        vertices: list[tuple[float, float, float]] = []
        triangles: list[tuple[int, int, int]] = []
        owner: list[int] = []
        for index, obstacle in enumerate(self.obstacles):
            base = len(vertices)
            if not obstacle.convex:  # trimesh's prism; its base is the footprint
                import trimesh  # here: 0.15 s to import, and only polygons need it

                region = obstacle.footprint()
                for part in getattr(region, "geoms", [region]):
                    prism = trimesh.creation.extrude_polygon(part, _HEIGHT)
                    vertices.extend(map(tuple, prism.vertices.tolist()))
                    triangles.extend(map(tuple, (prism.faces + base).tolist()))
                    owner.extend([index] * len(prism.faces))
                    base = len(vertices)
                continue
            outline = obstacle.outline()
            vertices.extend((float(x), float(y), 0.0) for x, y in outline)
            for k in range(1, len(outline) - 1):  # a fan: these outlines are convex
                triangles.append((base, base + k, base + k + 1))
                owner.append(index)
        self._owner = np.array(owner, dtype=np.int64)
        self._mesh = _bvh(vertices, triangles)
        # The swept-disc questions (_meets) ask the exact outlines (cuboids, polygons) in a
        # mesh of their own, and the other shapes (cylinders) by their own formulas, found by
        # their centres: a cylinder's polygon would answer with a contact per triangle touched.
        self._inexact = [not o.exact_outline for o in self.obstacles]
        exact = [t for t, o in zip(triangles, owner, strict=True) if not self._inexact[o]]
        self._exact_mesh = _bvh(vertices, exact)
        self._cylinders = [i for i, inexact in enumerate(self._inexact) if inexact]
        self._cylinder_centres = cKDTree(np.array(
            [self.obstacles[i].center for i in self._cylinders], dtype=float).reshape(-1, 2))
        self._cylinder_reach = max((self.obstacles[i].reach() for i in self._cylinders),
                                   default=0.0)
        # How much further than the shape an outline may reach in the mesh (m).
        self._slack = max((o.outline_slack() for o in self.obstacles), default=0.0)
        self._request = fcl.CollisionRequest(num_max_contacts=_MAX_CONTACTS)
        self._first = fcl.CollisionRequest(num_max_contacts=1)  # "is anything there?"
        self.queries = 0  # FCL calls made, for the benchmarks

    def __reduce__(self) -> tuple[type[World], tuple[tuple[Obstacle, ...], Box]]:
        # FCL objects do not pickle: a worker process builds its own
        return World, (self.obstacles, self.area)

    # -- the broad phase ------------------------------------------------------------------

    def _touching(self, query: fcl.CollisionObject) -> list[int]:
        """Obstacles whose mesh footprint ``query`` touches, sorted."""
        if self._mesh is None:
            return []
        self.queries += 1
        result = fcl.CollisionResult()
        if not fcl.collide(query, self._mesh, self._request, result):
            return []
        return sorted({int(self._owner[c.b1]) for c in result.contacts})

    def _meets(self, queries: Sequence[fcl.CollisionObject], centre: tuple[float, float],
               reach: float, near_cylinder: Callable[[Obstacle], bool]) -> bool:
        """Whether the union of ``queries`` (shapes that hold the question's exact region,
        conservatively by no more than :data:`_EPS`) meets an obstacle. Cuboids and polygons
        are exact in their mesh, so touching one settles the question; the other shapes
        (cylinders) within ``reach`` of ``centre`` (a circle round the region) are settled by
        ``near_cylinder``, the shape's exact formula."""
        if self._exact_mesh is not None:
            for query in queries:
                self.queries += 1
                if fcl.collide(query, self._exact_mesh, self._first, fcl.CollisionResult()):
                    return True
        if not self._cylinders:
            return False
        near = self._cylinder_centres.query_ball_point(centre, reach + self._cylinder_reach)
        return any(near_cylinder(self.obstacles[self._cylinders[k]]) for k in near)

    def _mesh_distance(self, query: fcl.CollisionObject) -> tuple[float, int]:
        """The distance (m) from ``query`` to the mesh (<= 0 when it touches it), a lower
        bound on its distance to every obstacle, and the obstacle that is nearest in the mesh."""
        self.queries += 1
        result = fcl.DistanceResult()
        distance = fcl.distance(query, self._mesh, fcl.DistanceRequest(), result)
        return float(distance), int(self._owner[result.b1]) if result.b1 >= 0 else -1

    def _nearest(self, query: fcl.CollisionObject, grown: Callable[[float], fcl.CollisionObject],
                 exact_of: Callable[[Obstacle], float], offset: float = 0.0) -> tuple[int, float]:
        """(obstacle, signed distance) of the obstacle nearest ``query`` (``offset`` larger than
        the question's shape), ``grown(d)`` being the shape grown by ``d`` (conservatively) and
        ``exact_of`` its exact signed distance to one obstacle. The mesh's distance is exact
        for a cuboid it names as nearest when well apart; every other obstacle within reach of
        the nearest is settled by ``exact_of``."""
        distance, index = self._mesh_distance(query)
        distance += offset
        if distance > _EPS and not self._inexact[index]:
            # Exact for that cuboid, and every cylinder's polygon, no nearer, holds its disc.
            return index, distance
        reach = max(distance, 0.0) + self._slack + 2.0 * _EPS
        best, best_index = math.inf, -1
        for i in self._touching(grown(reach)):
            d = distance if (i == index and distance > _EPS and not self._inexact[i]) \
                else exact_of(self.obstacles[i])
            if d < best:
                best, best_index = d, i
        return best_index, best

    # -- signed distances -----------------------------------------------------------------

    def nearest(self, point: ArrayLike) -> tuple[int, float]:
        """``(obstacle index, signed distance)`` of the obstacle nearest ``point`` ((-1, inf)
        with no obstacles)."""
        if self._mesh is None:
            return -1, math.inf
        x, y = (float(v) for v in np.asarray(point, dtype=float)[:2])
        return self._nearest(_sphere(x, y, _POINT_RADIUS),
                             lambda d: _sphere(x, y, d + _POINT_RADIUS),
                             lambda o: float(point_signed_distance(o, [(x, y)])[0]),
                             _POINT_RADIUS)

    def clearance(self, point: ArrayLike) -> float:
        """Signed distance (m) from ``point`` to the nearest obstacle surface; inf if none."""
        return self.nearest(point)[1]

    @cached_property
    def _many(self) -> Clearances:
        """The obstacles in one STRtree, for the dense questions (made on first use)."""
        return Clearances(self.obstacles)

    def clearances(self, points: ArrayLike) -> np.ndarray:
        """:meth:`clearance` of each of ``points`` ((N, 2)), all at once
        (:mod:`asvtraj.world.clearances`): shape (N,)."""
        return self._many.points(points, self.nearest)[1]

    def hull_nearest(self, pose: ArrayLike, length: float, width: float) -> tuple[int, float]:
        """``(obstacle index, signed distance)`` of the obstacle nearest the hull at ``pose``."""
        if self._mesh is None:
            return -1, math.inf
        x, y, psi = (float(v) for v in np.asarray(pose, dtype=float)[:3])
        corners = hull_corners([(x, y, psi)], length, width)[0]

        def exact(o: Obstacle) -> float:
            return o.hull_distance(x, y, psi, length, width, corners)

        return self._nearest(_box(x, y, length, width, psi, flat=True),
                             lambda d: _box(x, y, length + 2 * d, width + 2 * d, psi), exact)

    def hull_clearance(self, pose: ArrayLike, length: float, width: float) -> float:
        """Signed distance (m) from the hull footprint at ``pose`` (x, y, psi) to the obstacles."""
        return self.hull_nearest(pose, length, width)[1]

    def hulls_nearest(self, poses: ArrayLike, length: float, width: float
                      ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`hull_nearest` of each of ``poses`` ((N, 3)), all at once
        (:mod:`asvtraj.world.clearances`): obstacle indices (N,) and signed distances (N,)."""
        return self._many.hulls(poses, length, width,
                                lambda pose: self.hull_nearest(pose, length, width))

    def hull_clearances(self, poses: ArrayLike, length: float, width: float) -> np.ndarray:
        """:meth:`hull_clearance` of each of ``poses`` ((N, 3)): shape (N,)."""
        return self.hulls_nearest(poses, length, width)[1]

    def hull_in_area(self, pose: ArrayLike, length: float, width: float) -> float:
        """Signed margin (m) by which the hull at ``pose`` stays inside the area."""
        return float(hull_area_margin(np.asarray(pose, dtype=float)[:3], length, width,
                                      self.area)[0])

    def hull_hits(self, pose: ArrayLike, length: float, width: float) -> list[int]:
        """Obstacles (indices) the hull footprint at ``pose`` overlaps or touches."""
        x, y, psi = (float(v) for v in np.asarray(pose, dtype=float)[:3])
        corners = hull_corners([(x, y, psi)], length, width)[0]
        candidates = self._touching(_box(x, y, length + 4 * _EPS, width + 4 * _EPS, psi))
        return [i for i in candidates
                if footprint_signed_distance(self.obstacles[i], corners) <= 0.0]

    # -- swept discs ------------------------------------------------------------------------

    def disc_free(self, point: PointLike, radius: float) -> bool:
        """True when a disc of ``radius`` at ``point`` meets no obstacle (touching is not)."""
        x, y = float(point[0]), float(point[1])
        return not self._meets([_sphere(x, y, radius + _EPS)], (x, y), radius + _EPS,
                               lambda o: o.meets_disc(x, y, radius))

    def capsule_free(self, a: PointLike, b: PointLike, radius: float) -> bool:
        """True when a disc of ``radius`` swept along the segment ``a``-``b`` meets nothing."""
        ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
        return not self._meets([_capsule((ax, ay), (bx, by), radius + _EPS)],
                               (0.5 * (ax + bx), 0.5 * (ay + by)),
                               0.5 * math.hypot(bx - ax, by - ay) + radius + _EPS,
                               lambda o: o.meets_capsule((ax, ay), (bx, by), radius))

    def box_free(self, box: Box, radius: float) -> bool:
        """True when a disc of ``radius`` anywhere in ``box`` meets no obstacle.

        The box grown by ``radius`` (its Minkowski sum with the disc) is exactly two crossed
        boxes and a disc at each corner."""
        cx, cy = box.center
        w, h, r = box.width, box.height, radius + _EPS
        parts = [_box(cx, cy, w + 2 * r, h), _box(cx, cy, w, h + 2 * r)]
        parts += [_sphere(x, y, r) for x in (box.x_min, box.x_max) for y in (box.y_min,
                                                                            box.y_max)]
        return not self._meets(parts, (cx, cy), 0.5 * math.hypot(w, h) + r,
                               lambda o: o.meets_box(box, radius))

    def _box_candidates(self, box: Box, radius: float) -> list[int]:
        cx, cy = box.center
        grow = 2.0 * (radius + _EPS)
        return self._touching(_box(cx, cy, box.width + grow, box.height + grow))

    def box_hits(self, box: Box, radius: float) -> list[int]:
        """Obstacles (indices) that a disc of ``radius`` somewhere in ``box`` would meet."""
        corners = box_corners(box)
        return [i for i in self._box_candidates(box, radius)
                if footprint_signed_distance(self.obstacles[i], corners) <= radius]

    def polygon_free(self, corners: ArrayLike, clearance: float) -> bool:
        """True when the convex polygon ``corners`` ((K, 2), in order) keeps more than
        ``clearance`` from every obstacle."""
        c = np.asarray(corners, dtype=float).reshape(-1, 2)
        return all(footprint_signed_distance(self.obstacles[i], c) > clearance
                   for i in self._box_candidates(Box.around(c), clearance))

    def gaps(self, below: float, edge_below: float | None = None) -> list[
            tuple[float, int, int, tuple[float, float]]]:
        """The gaps narrower than ``below`` (m) between two obstacles, and narrower than
        ``edge_below`` between an obstacle and the area's edge (j = -1), as (width, i, j,
        (x, y) near the gap), narrowest first. Touching or overlapping obstacles leave no gap."""
        edge_below = below if edge_below is None else edge_below
        found = []
        for i, o in enumerate(self.obstacles):
            box = Box.around(o.outline())
            for j in self._box_candidates(box, max(below, edge_below)):
                if j <= i:
                    continue
                width = obstacles_signed_distance(o, self.obstacles[j])
                if 0.0 < width < below:
                    where = tuple(0.5 * (np.asarray(o.center)
                                         + np.asarray(self.obstacles[j].center)))
                    found.append((float(width), i, j, (float(where[0]), float(where[1]))))
            a = self.area
            reach = o.bounds()
            for width, where in ((reach[0] - a.x_min, (a.x_min, o.center[1])),
                                 (a.x_max - reach[1], (a.x_max, o.center[1])),
                                 (reach[2] - a.y_min, (o.center[0], a.y_min)),
                                 (a.y_max - reach[3], (o.center[0], a.y_max))):
                if 0.0 < width < edge_below:
                    found.append((float(width), i, -1, (float(where[0]), float(where[1]))))
        return sorted(found)


def _bvh(vertices: Sequence[tuple[float, float, float]],
         triangles: Sequence[tuple[int, int, int]]) -> fcl.CollisionObject | None:
    """One FCL BVH model of ``triangles`` (None when there are none)."""
    if not triangles:
        return None
    model = fcl.BVHModel()
    model.beginModel(len(vertices), len(triangles))
    model.addSubModel(np.array(vertices), np.array(triangles))
    model.endModel()
    return fcl.CollisionObject(model, fcl.Transform())


def build_world(scenario: Scenario) -> World:
    """The collision world of a scenario."""
    return World(scenario.obstacles, scenario.area)


