"""Geographic tracks for chartplotters and GIS: GPX 1.1 (``route.gpx``: a route of the
mission's waypoints and a timed track) and RFC 7946 GeoJSON (``trajectory.geojson``).

Times start at the departure: the scenario's ``departure`` (``summary.json`` keeps it) or
the one the caller gives; without either, GPX counts from :data:`DEFAULT_DEPARTURE` and
GeoJSON carries the seconds since the start alone.
"""

from __future__ import annotations

import json
import math
from datetime import datetime, timedelta
from xml.sax.saxutils import escape

import numpy as np
import shapely
from numpy.typing import NDArray

from asvtraj.output.exports.runs import (
    DEFAULT_DEPARTURE,
    RunFiles,
    area_ring,
    departure_time,
    obstacle_rings,
)


def _iso(departure: datetime, t: float) -> str:
    return (departure + timedelta(seconds=float(t))).strftime("%Y-%m-%dT%H:%M:%S.%f")[:-3] + "Z"


def gpx(run: RunFiles, departure: str | None = None) -> str:
    """GPX 1.1 (topografix.com/GPX/1/1): ``rte`` of the mission, ``trk`` of the knots, timed
    from ``departure`` (None: :data:`DEFAULT_DEPARTURE`)."""
    when = departure_time(departure or DEFAULT_DEPARTURE)
    points, _ = run.mission
    lat, lon = run.geographic(points[:, 0], points[:, 1])
    t, x = run.knots
    tlat, tlon = run.geographic(x[:, 0], x[:, 1])
    name = escape(run.name)
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           '<gpx version="1.1" creator="asvtraj" xmlns="http://www.topografix.com/GPX/1/1">',
           f"  <metadata><name>{name}</name><time>{_iso(when, 0.0)}</time></metadata>",
           f"  <rte><name>{name}</name>"]
    out += [f'    <rtept lat="{a:.9f}" lon="{b:.9f}"><name>WP{k}</name></rtept>'
            for k, (a, b) in enumerate(zip(lat, lon, strict=True))]
    out += ["  </rte>", f"  <trk><name>{name}</name><trkseg>"]
    out += [f'    <trkpt lat="{a:.9f}" lon="{b:.9f}"><time>{_iso(when, tk)}</time></trkpt>'
            for a, b, tk in zip(tlat, tlon, t, strict=True)]
    out += ["  </trkseg></trk>", "</gpx>"]
    return "\n".join(out) + "\n"


def geojson(run: RunFiles, departure: str | None = None) -> str:
    """An RFC 7946 FeatureCollection (lon, lat order; exterior rings anticlockwise). With a
    ``departure``, the trajectory's properties add it and ``times``, each point's UTC time
    (ISO 8601, ms; the ``coordTimes`` of GPX converters), beside ``times_s``."""
    t, x = run.knots
    timed = {}
    if departure is not None:
        when = departure_time(departure)
        timed = {"departure": _iso(when, 0.0), "times": [_iso(when, tk) for tk in t]}

    def coords(xy: NDArray[np.float64]) -> list[list[float]]:
        la, lo = run.geographic(xy[:, 0], xy[:, 1])
        return [[round(float(b), 9), round(float(a), 9)] for a, b in zip(la, lo, strict=True)]

    def polygon(rings: list[NDArray[np.float64]]) -> dict[str, object]:
        out = []
        for k, ring in enumerate(rings):
            oriented = shapely.LinearRing(ring)
            if oriented.is_ccw != (k == 0):  # exterior anticlockwise, holes clockwise
                ring = ring[::-1]
            closed = coords(ring)
            out.append(closed + closed[:1])
        return {"type": "Polygon", "coordinates": out}

    def feature(geometry: dict[str, object], **properties: object) -> dict[str, object]:
        return {"type": "Feature", "geometry": geometry, "properties": properties}

    speed = np.hypot(x[:, 3], x[:, 4])
    features = [feature({"type": "LineString", "coordinates": coords(x[:, :2])},
                        kind="trajectory", scenario=run.summary["scenario"],
                        objective=run.summary["objective"],
                        times_s=[round(float(v), 4) for v in t],
                        speeds_m_s=[round(float(v), 4) for v in speed],
                        headings_deg=[round(math.degrees(float(v)), 3) for v in x[:, 2]],
                        **timed)]
    points, speeds = run.mission
    for k, (p, v) in enumerate(zip(points, speeds, strict=True)):
        features.append(feature({"type": "Point", "coordinates": coords(p[None, :])[0]},
                                kind="mission_waypoint", index=k, speed_m_s=round(float(v), 4)))
    for k, p in enumerate(run.summary.get("waypoints", [])):
        features.append(feature({"type": "Point", "coordinates":
                                 coords(np.array([p], dtype=float))[0]}, kind="junction",
                                index=k))
    for k, c in enumerate(run.summary.get("corridors", [])):
        features.append(feature(polygon([area_ring(c)]), kind="corridor", segment=k + 1))
    for k, o in enumerate(run.summary.get("obstacles", [])):
        extra = {"radius": o["radius"]} if o["type"] == "cylinder" else {}
        features.append(feature(polygon(obstacle_rings(o)), kind="obstacle", index=k,
                                shape=o["type"], **extra))
    features.append(feature(polygon([area_ring(run.summary["area"])]), kind="area"))
    return json.dumps({"type": "FeatureCollection", "features": features}) + "\n"
