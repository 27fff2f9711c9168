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
from asvtraj.scenario.tracks import axes, footprints
from asvtraj.traffic.domains import ShipDomain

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


def hull_to_domain(own: ArrayLike, t: ArrayLike, length: float, width: float,
                   vessel: TrafficVessel, domain: ShipDomain) -> Array:
    """(N,) m: how far own hull at poses ``own`` ((N, 3)) keeps outside ``vessel``'s
    domain at the same times ``t``: its distance to the domain's inner rectangle
    (:meth:`~asvtraj.traffic.domains.ShipDomain.inner`) less the domain's least distance;
    negative inside the domain. A round domain's is :func:`hull_to_hull` less its distance."""
    if domain.inner(vessel.length, vessel.width) == (-0.5 * vessel.length,
                                                      0.5 * vessel.length,
                                                      -0.5 * vessel.width, 0.5 * vessel.width):
        return hull_to_hull(own, t, length, width, vessel) - domain.least
    centre, c, s = axes(vessel, t)
    local = domain.corners(vessel.length, vessel.width)  # (4, 2)
    c, s = np.broadcast_to(c, (len(centre),)), np.broadcast_to(s, (len(centre),))
    x = centre[:, None, 0] + c[:, None] * local[None, :, 0] - s[:, None] * local[None, :, 1]
    y = centre[:, None, 1] + s[:, None] * local[None, :, 0] + c[:, None] * local[None, :, 1]
    inner = np.stack([x, y], axis=2)
    mine = hull_corners(own, length, width)
    d = shapely.distance(shapely.polygons(mine), shapely.polygons(inner))
    for i in np.nonzero(d <= 0.0)[0]:  # rare: the penetration depth, exactly
        d[i] = convex_signed_distance(mine[i], inner[i])
    out: Array = np.asarray(d, dtype=float) - domain.least
    return out


def point_to_footprint(points: ArrayLike, t: ArrayLike, vessel: TrafficVessel,
                       stretch: float = 0.0) -> Array:
    """(N,) m: the distance from each of ``points`` ((N, 2)) to the vessel's footprint at
    the same times ``t``, the footprint lengthened by ``stretch`` at bow and stern (where it
    will be, and was, ``stretch / speed`` s either side); negative inside."""
    return footprint_distance(in_vessel_frame(points, t, vessel), vessel, stretch)


def footprint_distance(local: Array, vessel: TrafficVessel, stretch: float = 0.0) -> Array:
    """(N,) m: :func:`point_to_footprint` of points already in the vessel's frame ((N, 2),
    :func:`in_vessel_frame`), so that a caller who needs the frame anyway computes it once."""
    qa = np.abs(local[:, 0]) - (0.5 * vessel.length + stretch)
    qc = np.abs(local[:, 1]) - 0.5 * vessel.width
    outside = np.hypot(np.maximum(qa, 0.0), np.maximum(qc, 0.0))
    return outside + np.minimum(np.maximum(qa, qc), 0.0)


def in_vessel_frame(points: ArrayLike, t: ArrayLike, vessel: TrafficVessel) -> Array:
    """(N, 2): each of ``points`` as (ahead of, to port of) the vessel's centre, in its own
    frame, at the same times ``t``: where own ship is as the other vessel sees it."""
    centre, c, s = axes(vessel, t)
    d = np.asarray(points, dtype=float).reshape(-1, 2) - centre
    return np.column_stack([c * d[:, 0] + s * d[:, 1], c * d[:, 1] - s * d[:, 0]])
