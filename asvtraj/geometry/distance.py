"""Exact signed distances between points, segments, convex footprints and obstacles
(positive apart, negative overlapping: minus the penetration depth).

The primitives here are closed forms: a point to a segment or a box, the separating-axis
theorem for convex polygons. Each obstacle shape answers its own distances
(:class:`asvtraj.geometry.obstacles.Obstacle`: closed forms for cuboids and cylinders, shapely
(GEOS) for polygons, whose penetration depth is a lower bound; the sign is exact); the
functions at the end ask them. :mod:`asvtraj.world.collision` answers the same questions with
FCL, and the tests hold the two to 1e-6 of each other.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from asvtraj.geometry.obstacles import Obstacle
    from asvtraj.geometry.shapes import Box

Array = NDArray[np.float64]


def point_segment_distance(points: ArrayLike, a: ArrayLike, b: ArrayLike) -> Array:
    """Distance from each of ``points`` ((N, 2)) to the segment ``a``-``b``."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    a = np.asarray(a, dtype=float)
    ab = np.asarray(b, dtype=float) - a
    denom = float(ab @ ab)
    t = np.zeros(len(p)) if denom == 0.0 else np.clip((p - a) @ ab / denom, 0.0, 1.0)
    distance: Array = np.linalg.norm(p - (a + t[:, None] * ab), axis=1)
    return distance


def segment_point_distance(ax: float, ay: float, bx: float, by: float, px: float,
                           py: float) -> float:
    """Distance from (px, py) to the segment a-b (scalar arithmetic, for the hot path)."""
    dx, dy = bx - ax, by - ay
    denom = dx * dx + dy * dy
    t = 0.0 if denom == 0.0 else min(1.0, max(0.0, ((px - ax) * dx + (py - ay) * dy) / denom))
    return math.hypot(px - ax - t * dx, py - ay - t * dy)


def box_point_distance(box: Box, px: float, py: float) -> float:
    """Signed distance from (px, py) to an axis-aligned box (negative inside)."""
    qx = max(box.x_min - px, px - box.x_max)
    qy = max(box.y_min - py, py - box.y_max)
    return math.hypot(max(qx, 0.0), max(qy, 0.0)) + min(max(qx, qy), 0.0)


def polygon_edges_distance(poly_a: Array, poly_b: Array) -> float:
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
    return polygon_edges_distance(a, b) if overlap <= 0.0 else -overlap


def point_signed_distance(obstacle: Obstacle, points: ArrayLike) -> Array:
    """Exact signed distance from each of ``points`` ((N, 2)) to the obstacle's boundary."""
    return obstacle.point_distance(points)


def footprint_signed_distance(obstacle: Obstacle, corners: ArrayLike) -> float:
    """Exact signed distance between a convex footprint (e.g. the hull) and an obstacle."""
    return obstacle.footprint_distance(corners)


def obstacles_signed_distance(a: Obstacle, b: Obstacle) -> float:
    """Signed distance between two obstacles' footprints (the width of water between them):
    two discs by their centres; a shape given by its region (a polygon, or a shape of its
    own) against a disc by the disc's centre, against anything else by the other's region;
    otherwise (convex polygons and discs) one against the other's convex corners."""
    if a.disc is not None and b.disc is not None:
        return math.dist(a.disc[0], b.disc[0]) - a.disc[1] - b.disc[1]
    regional = [o for o in (a, b) if o.disc is None and o.convex_corners is None]
    if regional:
        region = regional[0]
        other = b if region is a else a
        if other.disc is not None:
            return float(region.point_distance([other.disc[0]])[0]) - other.disc[1]
        return region.region_distance(other.footprint(), other.outline())
    if a.convex_corners is not None:
        return b.footprint_distance(a.convex_corners)
    corners = b.convex_corners
    assert corners is not None, "a is a disc here, so b is not"
    return a.footprint_distance(corners)
