"""The hull footprint: its corners at any pose, how far it keeps inside a box, and the region
it sweeps at one heading (:mod:`asvtraj.geometry.shapes` defines the terms).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull

from asvtraj.geometry.shapes import Box, box_corners

Array = NDArray[np.float64]


def hull_corners(poses: ArrayLike, length: float, width: float) -> Array:
    """Hull footprint corners for poses ``(N, 3)`` of ``(x, y, psi)``: ``(N, 4, 2)``."""
    p = np.asarray(poses, dtype=float).reshape(-1, 3)
    hx, hy = 0.5 * length, 0.5 * width
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    c, s = np.cos(p[:, 2]), np.sin(p[:, 2])
    x = p[:, None, 0] + c[:, None] * local[None, :, 0] - s[:, None] * local[None, :, 1]
    y = p[:, None, 1] + s[:, None] * local[None, :, 0] + c[:, None] * local[None, :, 1]
    return np.stack([x, y], axis=-1)


def hull_area_margin(poses: ArrayLike, length: float, width: float, area: Box) -> Array:
    """How far (m) the hull footprint at each of ``poses`` ((N, 3)) stays inside ``area``:
    shape (N,), negative where a corner is outside."""
    corners = hull_corners(poses, length, width)
    margin: Array = np.minimum.reduce([corners[..., 0].min(axis=1) - area.x_min,
                              area.x_max - corners[..., 0].max(axis=1),
                              corners[..., 1].min(axis=1) - area.y_min,
                              area.y_max - corners[..., 1].max(axis=1)])
    return margin


def swept_hull(region: Box | ArrayLike, psi: float, length: float, width: float) -> Array:
    """The hull footprints at heading ``psi`` for every centre in ``region`` (a box, or a
    convex polygon's corners), as one convex polygon: their union is the Minkowski sum of the
    region and the turned rectangle."""
    corners = box_corners(region) if isinstance(region, Box) else \
        np.asarray(region, dtype=float).reshape(-1, 2)
    hull = hull_corners([(0.0, 0.0, psi)], length, width)[0]
    points = (corners[:, None, :] + hull[None, :, :]).reshape(-1, 2)
    outline: Array = points[ConvexHull(points).vertices]  # anticlockwise in 2-D
    return outline
