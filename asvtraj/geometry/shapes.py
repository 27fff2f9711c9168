"""The shapes: boxes, strips, and their frames; the obstacles are :mod:`asvtraj.geometry.obstacles`.

Terms used across the package:

* *obstacle*: a :class:`~asvtraj.geometry.obstacles.Cuboid` (a rectangle in plan, turned by
  ``yaw``), a :class:`~asvtraj.geometry.obstacles.Cylinder` (a disc in plan), a
  :class:`~asvtraj.geometry.obstacles.Polygon` (any simple polygon, convex or not, with holes
  if need be), or a shape of a user's own. All are vertical prisms: only their footprint in
  the water plane matters.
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
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array: TypeAlias = NDArray[np.float64]
# One point (x, y, ...), read by its coordinates: a tuple, a list or a row of an array.
PointLike: TypeAlias = Sequence[float] | NDArray[np.float64]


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


def rotation(psi: float) -> Array:
    """2-D rotation matrix R(psi), body to earth (the paper's R(psi), upper-left block)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s], [s, c]])


def rectangle_corners(center: ArrayLike, size: ArrayLike, yaw: float) -> Array:
    """(4, 2) corners of a ``size`` rectangle centred on ``center`` and turned by ``yaw``."""
    hx, hy = 0.5 * np.asarray(size, dtype=float)
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    corners: Array = np.asarray(center, dtype=float) + local @ rotation(yaw).T
    return corners


def wrap_angle(angle: ArrayLike) -> Array:
    """Angles mapped to ``[-pi, pi)``."""
    a = np.asarray(angle, dtype=float)
    wrapped: Array = (a + np.pi) % (2.0 * np.pi) - np.pi
    return wrapped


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


def segment_box(a: PointLike, b: PointLike) -> Box:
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
