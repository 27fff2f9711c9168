"""Signed distances of many points, or many hull poses, to a world's obstacles at once: the
dense checks of a trajectory (the verification, the margin kept, the simulated runs).

:class:`~asvtraj.world.collision.World` answers one point or pose at a time through FCL
(a Python call, a transform and a mesh query per pose: seconds for a long harbour route);
here every query of a trajectory goes to GEOS in one call. The obstacles are cut into
*pieces*, held in one shapely ``STRtree``:

* a shape whose exact distances are those of its footprint polygon (polygons, holes and all;
  cuboids; a new shape that answers from its footprint) gives the segments of its
  footprint's boundary, so a chart's polygon of thousands of vertices costs a query a
  logarithm, not a scan;
* a disc (a cylinder) gives its centre and its radius.

The signed distance of a query (a point, or a hull rectangle) to a piece is GEOS's distance
to it less the piece's radius (0 for a segment), exact; the nearest piece is found by the
tree's nearest-neighbour search (and, with discs of several radii, every piece within reach
of it is measured). A query whose distance to the boundaries is positive lies wholly
outside or wholly inside each footprint, and the footprint that holds its centre tells
which. Where the answer is a touch or an overlap (at most :data:`EXACT_BELOW`), or a centre
lies inside an obstacle, or the world holds a shape this module does not know, the query is
answered by the world's own per-pose method, so penetration depths are measured exactly as
they are one pose at a time. Apart, the two agree to rounding (the tests hold them to 1e-9 m).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.obstacles import Obstacle

Array = NDArray[np.float64]
# m: an answer at or below this (a touch, an overlap, or within FCL's tolerance of one) is
# settled by the per-pose method, which measures penetration depth as the shapes define it.
EXACT_BELOW = 1e-6
_FROM_FOOTPRINT = ("point_distance", "footprint_distance", "hull_distance", "region_distance")


def _answers_from_footprint(obstacle: Obstacle) -> bool:
    """Whether the obstacle's exact distances are its footprint polygon's: a convex polygon
    (a cuboid's closed forms are its rectangle's), or a shape that keeps the base class's
    answers (which ask the footprint)."""
    if obstacle.convex_corners is not None:
        return True
    cls = type(obstacle)
    return all(getattr(cls, name) is getattr(Obstacle, name) for name in _FROM_FOOTPRINT)


def _segments(obstacle: Obstacle) -> NDArray[np.float64]:
    """(K, 2, 2) the segments of the obstacle's footprint boundary (every ring)."""
    corners = obstacle.convex_corners
    if corners is not None:
        rings = [np.vstack([corners, corners[:1]])]
    else:
        region = obstacle.footprint()
        rings = [np.asarray(ring.coords, dtype=float)
                 for part in getattr(region, "geoms", [region])
                 for ring in (part.exterior, *part.interiors)]
    return np.concatenate([np.stack([r[:-1], r[1:]], axis=1) for r in rings])


class Clearances:
    """The obstacles as pieces in one STRtree (see the module docstring). ``exact_one``
    answers one query the slow, exact way: ``(obstacle index, signed distance)`` of a point
    ((2,)) or a pose ((3,)) with the hull's length and width."""

    def __init__(self, obstacles: Sequence[Obstacle]):
        self.known = all(o.disc is not None or _answers_from_footprint(o) for o in obstacles)
        pieces: list[NDArray[Any]] = []  # each obstacle's pieces, owners and disc radii
        owner: list[NDArray[Any]] = []
        radius: list[NDArray[Any]] = []
        regions: list[shapely.Geometry] = []
        region_owner: list[int] = []
        for index, obstacle in enumerate(obstacles if self.known else ()):
            if obstacle.disc is not None:
                centre, r = obstacle.disc
                pieces.append(shapely.points([centre]))
                owner.append(np.array([index]))
                radius.append(np.array([float(r)]))
                continue
            segments = _segments(obstacle)
            pieces.append(shapely.linestrings(segments))
            owner.append(np.full(len(segments), index))
            radius.append(np.zeros(len(segments)))
            regions.append(obstacle.footprint())
            region_owner.append(index)
        self._pieces = np.concatenate(pieces) if pieces else np.empty(0, dtype=object)
        self._owner = np.concatenate(owner).astype(np.int64) if owner else \
            np.empty(0, np.int64)
        self._radius = np.concatenate(radius) if radius else np.empty(0)
        self._tree = shapely.STRtree(self._pieces)
        self._regions = shapely.STRtree(regions)
        self._region_owner = np.asarray(region_owner, dtype=np.int64)
        self._max_radius = float(self._radius.max()) if len(self._radius) else 0.0

    def points(self, points: ArrayLike,
               exact_one: Callable[[Array], tuple[int, float]]) -> tuple[NDArray[np.int64],
                                                                         Array]:
        """(nearest obstacle (N,), signed distance (N,)) of each of ``points`` ((N, 2))."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        queries = shapely.points(p)
        return self._nearest(queries, lambda: queries, p, exact_one)

    def hulls(self, poses: ArrayLike, length: float, width: float,
              exact_one: Callable[[Array], tuple[int, float]]) -> tuple[NDArray[np.int64],
                                                                        Array]:
        """(nearest obstacle (N,), signed distance (N,)) of the ``length`` x ``width`` hull at
        each of ``poses`` ((N, 3) of x, y, psi)."""
        p = np.asarray(poses, dtype=float).reshape(-1, 3)
        corners = hull_corners(p, length, width)
        return self._nearest(shapely.polygons(corners), lambda: shapely.points(p[:, :2]), p,
                             exact_one)

    def _nearest(self, queries: NDArray[np.object_],
                 centres: Callable[[], NDArray[np.object_]], rows: Array,
                 exact_one: Callable[[Array], tuple[int, float]]
                 ) -> tuple[NDArray[np.int64], Array]:
        n = len(queries)
        index, distance = np.full(n, -1, dtype=np.int64), np.full(n, np.inf)
        if not self.known:  # a shape of its own: every query its own way
            for k in range(n):
                index[k], distance[k] = exact_one(rows[k])
            return index, distance
        if n == 0 or len(self._pieces) == 0:
            return index, distance
        (qi, pi), raw = self._tree.query_nearest(queries, return_distance=True,
                                                 all_matches=False)
        index[qi] = self._owner[pi]
        distance[qi] = raw - self._radius[pi]
        if self._max_radius > 0.0:  # discs: any piece within reach of the nearest may win
            qi, pi = self._tree.query(queries, predicate="dwithin",
                                      distance=np.maximum(distance, 0.0) + self._max_radius + 1e-9)
            d = shapely.distance(queries[qi], self._pieces[pi]) - self._radius[pi]
            order = np.lexsort((d, qi))  # by query, nearest first
            first = order[np.r_[True, qi[order][1:] != qi[order][:-1]]]
            better = d[first] < distance[qi[first]]
            index[qi[first][better]] = self._owner[pi[first][better]]
            distance[qi[first][better]] = d[first][better]
        inside = np.zeros(n, dtype=bool)
        if len(self._region_owner):
            held, _ = self._regions.query(centres(), predicate="intersects")
            inside[held] = True
        for j in np.nonzero(inside | (distance <= EXACT_BELOW))[0]:
            index[j], distance[j] = exact_one(rows[j])
        return index, distance
