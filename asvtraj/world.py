"""The collision world: every FCL object lives here, and only plain floats and bools leave.

Obstacles are vertical prisms, so the world is modelled in 3-D with every query shape (a
point, the hull, a capsule, a box) lying in the water plane z = 0. Cuboids are FCL boxes of
height :data:`PRISM_HEIGHT` standing on that plane, tall so that FCL's penetration depth is
always found sideways, never through the top; cylinders are spheres on the plane (see
:func:`_disc`).

Queries (all exact up to FCL's tolerances; the tests hold them to 1e-6 of
:mod:`asvtraj.geometry`):

* :meth:`World.clearance` -- signed distance from a point to the nearest obstacle surface;
* :meth:`World.hull_clearance` -- the same for the hull footprint at a pose;
* :meth:`World.disc_free`, :meth:`World.capsule_free`, :meth:`World.box_free` -- whether a disc
  of a given radius, placed at a point / swept along a segment / swept over a box, is clear.

:class:`DiscSpace` and :class:`BoxSpace` wrap a world and a radius into the small
``FreeSpace`` interface the RRT* planner asks its questions through.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property

import fcl
import numpy as np
from numpy.typing import ArrayLike

from asvtraj.geometry import (
    Box,
    Cylinder,
    Obstacle,
    footprint_signed_distance,
    hull_area_margin,
    hull_corners,
    point_signed_distance,
    segment_box,
)
from asvtraj.scenario import Scenario
from asvtraj.tolerances import DISCRETISATION_ALLOWANCE
from asvtraj.vessel import Vessel

PRISM_HEIGHT = 1000.0  # m
_DIRECT_LIMIT = 64  # objects: below this, bounding boxes in Python beat FCL's broad phase
_POINT_RADIUS = 1e-9  # m; FCL has no point shape, a tiny sphere is one (radius added back)
_MIN_EXTENT = 1e-9  # m; FCL boxes may not be flat


def _transform(x: float, y: float, yaw: float = 0.0) -> fcl.Transform:
    if yaw == 0.0:  # the common case (discs, corridor boxes): a translation only
        return fcl.Transform(np.array((x, y, 0.0)))
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return fcl.Transform(rot, np.array([x, y, 0.0]))


Bounds = tuple[float, float, float, float]  # x_min, x_max, y_min, y_max


def _box_bounds(cx: float, cy: float, sx: float, sy: float, yaw: float) -> Bounds:
    hx = 0.5 * (abs(math.cos(yaw)) * sx + abs(math.sin(yaw)) * sy)
    hy = 0.5 * (abs(math.sin(yaw)) * sx + abs(math.cos(yaw)) * sy)
    return (cx - hx, cx + hx, cy - hy, cy + hy)


def _shapes(obstacle: Obstacle, inflation: float) -> list[tuple[fcl.CollisionGeometry,
                                                                fcl.Transform, Bounds]]:
    """FCL shapes whose union is ``obstacle`` grown by ``inflation`` (its Minkowski sum with
    a disc), each with its bounding box in the plane. A grown rectangle is exactly two crossed
    boxes plus a disc at each corner."""
    cx, cy = obstacle.center
    if isinstance(obstacle, Cylinder):
        r = obstacle.radius + inflation
        return [(_disc(r), _transform(cx, cy), (cx - r, cx + r, cy - r, cy + r))]
    sx, sy = obstacle.size
    yaw = obstacle.yaw
    if inflation <= 0.0:
        return [(fcl.Box(sx, sy, PRISM_HEIGHT), _transform(cx, cy, yaw),
                 _box_bounds(cx, cy, sx, sy, yaw))]
    grown = 2 * inflation
    parts = [
        (fcl.Box(sx + grown, sy, PRISM_HEIGHT), _transform(cx, cy, yaw),
         _box_bounds(cx, cy, sx + grown, sy, yaw)),
        (fcl.Box(sx, sy + grown, PRISM_HEIGHT), _transform(cx, cy, yaw),
         _box_bounds(cx, cy, sx, sy + grown, yaw)),
    ]
    for x, y in obstacle.corners:
        x, y = float(x), float(y)
        parts.append((_disc(inflation), _transform(x, y),
                      (x - inflation, x + inflation, y - inflation, y + inflation)))
    return parts


def _disc(radius: float) -> fcl.CollisionGeometry:
    """A disc in the water plane, as FCL's sphere on the same centre.

    Every query shape lies in the plane z = 0, where the sphere's cross-section is the disc,
    so distances and contacts are the disc's. FCL's sphere-box and sphere-sphere routines are
    closed-form, where its cylinder goes through GJK (errors of a few 1e-6 m)."""
    return fcl.Sphere(radius)


class _Layer:
    """One broad-phase manager over a set of FCL objects, each tagged with its obstacle."""

    def __init__(self, obstacles: Sequence[Obstacle], inflation: float):
        self.objects: list[fcl.CollisionObject] = []
        self.bounds: list[Bounds] = []
        self.owner: dict[int, int] = {}  # id(geometry) -> obstacle index (FCL hands back
        # the very Python geometry object in its results)
        self._geometries: list[fcl.CollisionGeometry] = []  # keeps the ids above alive
        for index, obstacle in enumerate(obstacles):
            for geom, tf, bounds in _shapes(obstacle, inflation):
                self.owner[id(geom)] = index
                self._geometries.append(geom)
                self.objects.append(fcl.CollisionObject(geom, tf))
                self.bounds.append(bounds)
        self.manager = fcl.DynamicAABBTreeCollisionManager()
        if self.objects:
            self.manager.registerObjects(self.objects)
        self.manager.setup()
        self._request = fcl.CollisionRequest()

    def collides(self, query: fcl.CollisionObject, bounds: Bounds | None = None) -> bool:
        """Whether ``query`` overlaps any object. With the query's plane ``bounds`` and a
        small layer, candidates are filtered by bounding box and tested pair by pair: the
        broad-phase manager calls back into Python for every candidate pair, which costs more
        than it saves below about :data:`_DIRECT_LIMIT` objects."""
        if not self.objects:
            return False
        if bounds is not None and len(self.objects) <= _DIRECT_LIMIT:
            x0, x1, y0, y1 = bounds
            for obj, (a0, a1, b0, b1) in zip(self.objects, self.bounds, strict=True):
                if a0 <= x1 and x0 <= a1 and b0 <= y1 and y0 <= b1:
                    result = fcl.CollisionResult()
                    fcl.collide(query, obj, self._request, result)
                    if result.is_collision:
                        return True
            return False
        data = fcl.CollisionData()
        self.manager.collide(query, data, fcl.defaultCollisionCallback)
        return bool(data.result.is_collision)

    def hits(self, query: fcl.CollisionObject) -> list[int]:
        """Indices of the obstacles ``query`` overlaps, sorted."""
        if not self.objects:
            return []
        data = fcl.CollisionData(request=fcl.CollisionRequest(num_max_contacts=100_000))
        self.manager.collide(query, data, fcl.defaultCollisionCallback)
        found = set()
        for contact in data.result.contacts:
            for geom in (contact.o1, contact.o2):
                if id(geom) in self.owner:
                    found.add(self.owner[id(geom)])
        return sorted(found)

    def distance(self, query: fcl.CollisionObject) -> tuple[float, int]:
        """Unsigned distance to the nearest object (<= 0 when overlapping) and its obstacle."""
        data = fcl.DistanceData()
        self.manager.distance(query, data, fcl.defaultDistanceCallback)
        result = data.result
        index = self.owner.get(id(result.o1), self.owner.get(id(result.o2), -1))
        return float(result.min_distance), index


class World:
    """FCL collision world for a set of obstacles inside an area.

    The area is not an obstacle: queries about it are plain box arithmetic (:attr:`area`).
    """

    def __init__(self, obstacles: Sequence[Obstacle], area: Box):
        self.obstacles: tuple[Obstacle, ...] = tuple(obstacles)
        self.area = area
        self._exact = _Layer(self.obstacles, 0.0)
        self._grown: dict[float, _Layer] = {}

    def _layer(self, inflation: float) -> _Layer:
        if inflation <= 0.0:
            return self._exact
        if inflation not in self._grown:
            self._grown[inflation] = _Layer(self.obstacles, inflation)
        return self._grown[inflation]

    # -- signed distances ---------------------------------------------------------------------
    # FCL finds the nearest obstacle and the distance when apart. When the query overlaps an
    # obstacle, the depth comes from the exact formulas in `geometry`: FCL's EPA answers
    # sphere-in-box with the sphere's radius instead of the depth, and can fail to return for
    # concentric spheres.

    def _signed(self, query: fcl.CollisionObject,
                depth: Callable[[Obstacle], float]) -> tuple[int, float]:
        if not self.obstacles:
            return -1, math.inf
        distance, index = self._exact.distance(query)
        if distance > 0.0:
            return index, distance
        best, best_index = 0.0, index
        for hit in self._exact.hits(query):
            d = depth(self.obstacles[hit])
            if d < best:
                best, best_index = d, hit
        return best_index, best

    def clearance(self, point: ArrayLike) -> float:
        """Signed distance (m) from ``point`` to the nearest obstacle surface; inf if none."""
        return self.nearest(point)[1]

    def nearest(self, point: ArrayLike) -> tuple[int, float]:
        """``(obstacle index, signed distance)`` of the obstacle nearest ``point``."""
        x, y = (float(v) for v in np.asarray(point, dtype=float)[:2])
        query = fcl.CollisionObject(fcl.Sphere(_POINT_RADIUS), _transform(x, y))
        index, distance = self._signed(
            query, lambda o: float(point_signed_distance(o, [(x, y)])[0]))
        return index, distance + (_POINT_RADIUS if distance > 0.0 else 0.0)

    def clearances(self, points: ArrayLike) -> np.ndarray:
        """:meth:`clearance` of each of ``points`` ((N, 2)): shape (N,)."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.array([self.clearance(q) for q in p])

    def hull_clearance(self, pose: ArrayLike, length: float, width: float) -> float:
        """Signed distance (m) from the hull footprint at ``pose`` (x, y, psi) to the obstacles."""
        return self.hull_nearest(pose, length, width)[1]

    def hull_nearest(self, pose: ArrayLike, length: float, width: float) -> tuple[int, float]:
        """``(obstacle index, signed distance)`` of the obstacle nearest the hull at ``pose``."""
        x, y, psi = (float(v) for v in np.asarray(pose, dtype=float)[:3])
        query = fcl.CollisionObject(fcl.Box(length, width, _MIN_EXTENT), _transform(x, y, psi))
        corners = hull_corners([(x, y, psi)], length, width)[0]
        return self._signed(query, lambda o: footprint_signed_distance(o, corners))

    def hull_clearances(self, poses: ArrayLike, length: float, width: float) -> np.ndarray:
        """:meth:`hull_clearance` of each of ``poses`` ((N, 3)): shape (N,)."""
        p = np.asarray(poses, dtype=float).reshape(-1, 3)
        return np.array([self.hull_clearance(q, length, width) for q in p])

    def hull_in_area(self, pose: ArrayLike, length: float, width: float) -> float:
        """Signed margin (m) by which the hull at ``pose`` stays inside the area."""
        return float(hull_area_margin(np.asarray(pose, dtype=float)[:3], length, width,
                                      self.area)[0])

    # -- swept discs ---------------------------------------------------------------------------

    def disc_free(self, point: ArrayLike, radius: float) -> bool:
        """True when a disc of ``radius`` at ``point`` meets no obstacle (touching is not)."""
        x, y, r = float(point[0]), float(point[1]), max(radius, _POINT_RADIUS)
        query = fcl.CollisionObject(fcl.Sphere(r), _transform(x, y))
        return not self._exact.collides(query, (x - r, x + r, y - r, y + r))

    def capsule_free(self, a: ArrayLike, b: ArrayLike, radius: float) -> bool:
        """True when a disc of ``radius`` swept along the segment ``a``-``b`` meets nothing.

        The swept disc is an FCL capsule lying in the water plane: its axis, FCL's local z, is
        turned onto the segment by the rotation with columns (-dy, dx, 0), (0, 0, 1), (dx, dy, 0).
        """
        ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
        length = math.hypot(bx - ax, by - ay)
        if length < 1e-12:
            return self.disc_free((ax, ay), radius)
        dx, dy = (bx - ax) / length, (by - ay) / length
        r = max(radius, _POINT_RADIUS)
        tf = fcl.Transform(np.array(((-dy, 0.0, dx), (dx, 0.0, dy), (0.0, 1.0, 0.0))),
                           np.array((0.5 * (ax + bx), 0.5 * (ay + by), 0.0)))
        query = fcl.CollisionObject(fcl.Capsule(r, length), tf)
        bounds = (min(ax, bx) - r, max(ax, bx) + r, min(ay, by) - r, max(ay, by) + r)
        return not self._exact.collides(query, bounds)

    def box_free(self, box: Box, radius: float) -> bool:
        """True when a disc of ``radius`` anywhere in ``box`` meets no obstacle.

        Checked as the box against the obstacles grown by ``radius`` (exact Minkowski sums).
        """
        return not self._layer(radius).collides(self._box_object(box),
                                                (box.x_min, box.x_max, box.y_min, box.y_max))

    def box_hits(self, box: Box, radius: float) -> list[int]:
        """Obstacles (indices) that a disc of ``radius`` somewhere in ``box`` would meet."""
        return self._layer(radius).hits(self._box_object(box))

    @staticmethod
    def _box_object(box: Box) -> fcl.CollisionObject:
        cx, cy = box.center
        geom = fcl.Box(max(box.width, _MIN_EXTENT), max(box.height, _MIN_EXTENT), _MIN_EXTENT)
        return fcl.CollisionObject(geom, _transform(cx, cy))

    def polygon_free(self, corners: ArrayLike, clearance: float) -> bool:
        """True when the convex polygon ``corners`` ((K, 2), in order) keeps more than
        ``clearance`` (> 0) from every obstacle: FCL's broad phase finds the obstacles near
        its bounding box, :func:`~asvtraj.geometry.footprint_signed_distance` settles each."""
        c = np.asarray(corners, dtype=float).reshape(-1, 2)
        return all(footprint_signed_distance(self.obstacles[i], c) > clearance
                   for i in self.box_hits(Box.around(c), clearance))

    def hull_hits(self, pose: ArrayLike, length: float, width: float) -> list[int]:
        """Obstacles (indices) the hull footprint at ``pose`` overlaps or touches."""
        x, y, psi = (float(v) for v in np.asarray(pose, dtype=float)[:3])
        query = fcl.CollisionObject(fcl.Box(length, width, _MIN_EXTENT), _transform(x, y, psi))
        return self._exact.hits(query)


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

    @cached_property
    def bounds(self) -> Box:
        return self.world.area.shrunk(self.radius if self.edge is None else self.edge)

    def _inside(self, point: ArrayLike) -> bool:
        b = self.bounds
        x, y = float(point[0]), float(point[1])
        return b.x_min <= x <= b.x_max and b.y_min <= y <= b.y_max

    def is_free(self, point: ArrayLike) -> bool:
        return self._inside(point) and self.world.disc_free(point, self.radius)

    def segment_free(self, a: ArrayLike, b: ArrayLike) -> bool:
        return (self._inside(a) and self._inside(b)
                and self.world.capsule_free(a, b, self.radius))


@dataclass(frozen=True)
class BoxSpace(DiscSpace):
    """Free space where a move is valid only if the disc is clear anywhere in the move's
    bounding box: exactly the condition for a sailing corridor to hold the move."""

    def segment_free(self, a: ArrayLike, b: ArrayLike) -> bool:
        if not (self._inside(a) and self._inside(b)):
            return False
        return self.world.box_free(segment_box(a, b), self.radius)


def build_world(scenario: Scenario) -> World:
    """The collision world of a scenario."""
    return World(scenario.obstacles, scenario.area)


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
                                 f"({scenario.obstacles[index].describe()}), overlapping by "
                                 f"{max(depth, 0.0):.3g} m; move it clear")
