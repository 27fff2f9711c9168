"""Exact signed distances between points, obstacles and convex footprints (positive apart,
negative overlapping: minus the penetration depth).

Closed form for cuboids and cylinders, the separating-axis theorem for convex polygons,
shapely (GEOS) for polygons (whose penetration depth is a lower bound; the sign is exact).
:mod:`asvtraj.world.collision` answers the same questions with FCL, and the tests hold the
two to 1e-6 of each other.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
import shapely.ops
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.shapes import Cuboid, Cylinder, Obstacle, Polygon, rotation

Array = NDArray[np.float64]


def point_signed_distance(obstacle: Obstacle, points: ArrayLike) -> Array:
    """Exact signed distance from each of ``points`` ((N, 2)) to the obstacle's boundary."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if isinstance(obstacle, Polygon):
        d = shapely.distance(obstacle._boundary, shapely.points(p))
        return np.where(shapely.contains_xy(obstacle.shape, p[:, 0], p[:, 1]), -d, d)
    c = np.asarray(obstacle.center, dtype=float)
    if isinstance(obstacle, Cylinder):
        return np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]) - obstacle.radius
    local = (p - c) @ rotation(obstacle.yaw)  # earth -> obstacle frame: R^T (p - c)
    q = np.abs(local) - 0.5 * np.asarray(obstacle.size, dtype=float)
    outside = np.hypot(np.maximum(q[:, 0], 0.0), np.maximum(q[:, 1], 0.0))
    inside = np.minimum(np.maximum(q[:, 0], q[:, 1]), 0.0)
    return outside + inside


def point_segment_distance(points: ArrayLike, a: ArrayLike, b: ArrayLike) -> Array:
    """Distance from each of ``points`` ((N, 2)) to the segment ``a``-``b``."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    a = np.asarray(a, dtype=float)
    ab = np.asarray(b, dtype=float) - a
    denom = float(ab @ ab)
    t = np.zeros(len(p)) if denom == 0.0 else np.clip((p - a) @ ab / denom, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)


def _polygon_edges_distance(poly_a: Array, poly_b: Array) -> float:
    """Smallest vertex-to-edge distance between two disjoint convex polygons."""
    best = math.inf
    for src, dst in ((poly_a, poly_b), (poly_b, poly_a)):
        for i in range(len(dst)):
            d = point_segment_distance(src, dst[i], dst[(i + 1) % len(dst)])
            best = min(best, float(d.min()))
    return best


def _sat_overlap(poly_a: Array, poly_b: Array) -> float:
    """Smallest overlap over the edge normals of two convex polygons (<= 0: separated)."""
    overlap = math.inf
    for poly in (poly_a, poly_b):
        edges = np.roll(poly, -1, axis=0) - poly
        lengths = np.linalg.norm(edges, axis=1)
        keep = lengths > 1e-12  # a point or a segment has no normal along a zero edge
        normals = np.stack([edges[keep, 1], -edges[keep, 0]], axis=1) / lengths[keep, None]
        for n in normals:
            pa, pb = poly_a @ n, poly_b @ n
            overlap = min(overlap, min(pa.max() - pb.min(), pb.max() - pa.min()))
    return float(overlap)


def convex_signed_distance(poly_a: ArrayLike, poly_b: ArrayLike) -> float:
    """Exact signed distance between two convex polygons ((K, 2) vertices, either order).

    Separated: the smallest vertex-edge distance. Overlapping: minus the penetration depth, the
    smallest overlap over all edge normals (the separating-axis theorem).
    """
    a, b = np.asarray(poly_a, dtype=float), np.asarray(poly_b, dtype=float)
    overlap = _sat_overlap(a, b)
    return _polygon_edges_distance(a, b) if overlap <= 0.0 else -overlap


def footprint_signed_distance(obstacle: Obstacle, corners: ArrayLike) -> float:
    """Exact signed distance between a convex footprint (e.g. the hull) and an obstacle."""
    poly = np.asarray(corners, dtype=float)
    if isinstance(obstacle, Cuboid):
        return convex_signed_distance(poly, obstacle.corners)
    if isinstance(obstacle, Polygon):  # the hull of the corners: a point, a segment or a polygon
        return obstacle.signed_distance_to(shapely.convex_hull(shapely.multipoints(poly)), poly)
    center = np.asarray(obstacle.center, dtype=float)
    # Signed distance from the disc centre to the polygon, minus the radius.
    outside = _polygon_edges_distance(center[None, :], poly)
    edges = np.roll(poly, -1, axis=0) - poly
    cross = edges[:, 0] * (center[1] - poly[:, 1]) - edges[:, 1] * (center[0] - poly[:, 0])
    nxt = np.roll(poly, -1, axis=0)
    area2 = float(np.sum(poly[:, 0] * nxt[:, 1] - nxt[:, 0] * poly[:, 1]))
    inside = abs(area2) > 1e-18 and bool(np.all(cross >= 0.0) or np.all(cross <= 0.0))
    return (-outside if inside else outside) - obstacle.radius


def obstacles_signed_distance(a: Obstacle, b: Obstacle) -> float:
    """Signed distance between two obstacles' footprints (the width of water between them)."""
    if isinstance(b, Polygon) and not isinstance(a, Polygon):
        a, b = b, a
    if isinstance(a, Polygon):
        if isinstance(b, Cylinder):
            return float(point_signed_distance(a, [b.center])[0]) - b.radius
        return a.signed_distance_to(b.shape if isinstance(b, Polygon) else
                                    shapely.Polygon(b.corners), b.corners)
    if isinstance(a, Cylinder) and isinstance(b, Cylinder):
        return math.dist(a.center, b.center) - a.radius - b.radius
    if isinstance(a, Cylinder):
        return footprint_signed_distance(a, b.corners)
    return footprint_signed_distance(b, a.corners)
