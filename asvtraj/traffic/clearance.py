"""How far own ship keeps from another vessel, at the same instant: exact hull to hull (for
the verification and the reports), and a disc's centre to a footprint (for the search).

Both hulls are rectangles (own: ``length`` x ``width`` turned by psi; the vessel's along its
velocity, :mod:`asvtraj.scenario.tracks`); their distance is shapely's (GEOS), exact; where
they overlap it is minus the penetration depth (the separating-axis theorem,
:func:`asvtraj.geometry.distance.convex_signed_distance`).
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import ArrayLike, NDArray

from asvtraj.geometry.distance import convex_signed_distance
from asvtraj.geometry.hull import hull_corners
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import footprints, poses

Array = NDArray[np.float64]


def hull_to_hull(own: ArrayLike, t: ArrayLike, length: float, width: float,
                 vessel: TrafficVessel) -> Array:
    """(N,) m: the signed distance between own hull at poses ``own`` ((N, 3): x, y, psi) and
    ``vessel``'s footprint at the same times ``t`` ((N,) s); negative where they overlap."""
    mine = hull_corners(own, length, width)
    theirs = footprints(vessel, t)
    d = shapely.distance(shapely.polygons(mine), shapely.polygons(theirs))
    touching = np.nonzero(d <= 0.0)[0]
    for i in touching:  # rare: the penetration depth, exactly
        d[i] = convex_signed_distance(mine[i], theirs[i])
    return np.asarray(d, dtype=float)


def point_to_footprint(points: ArrayLike, t: ArrayLike, vessel: TrafficVessel,
                       stretch: float = 0.0) -> Array:
    """(N,) m: the distance from each of ``points`` ((N, 2)) to the vessel's footprint at
    the same times ``t``, the footprint lengthened by ``stretch`` at bow and stern (where it
    will be, and was, ``stretch / speed`` s either side); negative inside."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    t = np.asarray(t, dtype=float).reshape(-1)
    q = poses(vessel, t)
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    dx, dy = p[:, 0] - q[:, 0], p[:, 1] - q[:, 1]
    along, across = c * dx + s * dy, -s * dx + c * dy
    qa = np.abs(along) - (0.5 * vessel.length + stretch)
    qc = np.abs(across) - 0.5 * vessel.width
    outside = np.hypot(np.maximum(qa, 0.0), np.maximum(qc, 0.0))
    return outside + np.minimum(np.maximum(qa, qc), 0.0)


def in_vessel_frame(points: ArrayLike, t: ArrayLike, vessel: TrafficVessel) -> Array:
    """(N, 2): each of ``points`` as (ahead of, to port of) the vessel's centre, in its own
    frame, at the same times ``t``: where own ship is as the other vessel sees it."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    q = poses(vessel, t)
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    dx, dy = p[:, 0] - q[:, 0], p[:, 1] - q[:, 1]
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy])
