"""OpenStreetMap extracts (``.osm.pbf``, ``.osm``) as charts: where the water is.

OSM draws no depths and no land polygons at sea: the sea is what lies on the right of a
``natural=coastline`` way (OSM's convention: land on the left), and lakes, bays and basins are
``natural=water`` (or ``waterway=riverbank``) areas. So here the water is mapped and the rest
is land: the area is cut along the coastline, each piece is land or sea by the side of the
coastline it lies on, mapped water areas are added, and what is left is an obstacle. Piers,
breakwaters, groynes and quays (``man_made``) are obstacles over the water, lines buffered by
``charts.line_width``. Bridges are not: OSM's ``man_made=bridge`` is the deck's outline, its
piers are seldom mapped, and a small boat passes under most; check the clearance yourself.
An area whose coastline ends inside it (an extract cut there) is refused: the side of a
coastline that does not cross the area cannot be told.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from numpy.typing import NDArray

from asvtraj.errors import ScenarioError
from asvtraj.scenario.gdal_layers import read_layer

OSM_LAYERS = ("points", "lines", "multilinestrings", "multipolygons", "other_relations")
STRUCTURES = ("pier", "breakwater", "groyne", "quay")
# (lat, lon) in degrees of local (x, y) in metres (asvtraj.scenario.geo.LocalFrame.to_geodetic)
ToGeodetic = Callable[[float, float], tuple[float | NDArray[np.float64],
                                            float | NDArray[np.float64]]]
WATER_TAGS = ('"natural"=>"water"', '"waterway"=>"riverbank"', '"natural"=>"bay"')


@dataclass(frozen=True)
class OsmWater:
    """What an OSM extract gave inside the area (local metres)."""

    land: shapely.Geometry
    structures: tuple[shapely.Geometry, ...]
    counts: dict[str, dict[str, int]]  # summary.json's per-layer record


def is_osm(layers: list[str]) -> bool:
    return set(OSM_LAYERS) <= set(layers)


def _tags(other: object) -> str:
    return other if isinstance(other, str) else ""


def sea_faces(coast: list[shapely.Geometry], clip: shapely.Geometry, file: str,
              to_geodetic: ToGeodetic) -> shapely.Geometry:
    """The pieces of ``clip`` on the water side (right) of the coastline ways."""
    lines = [part for c in coast for part in shapely.get_parts(shapely.intersection(c, clip))
             if shapely.get_type_id(part) == 1 and part.length > 0]
    if not lines:
        return shapely.Polygon()
    edge = clip.boundary
    for line in lines:
        for end in (line.coords[0], line.coords[-1]):
            if line.is_closed:
                break
            if edge.distance(shapely.Point(end)) > 1e-6:
                lat, lon = to_geodetic(*end)
                raise ScenarioError.one(file, "", f"a coastline ends inside the area at lat "
                                        f"{lat:.5f}, lon {lon:.5f} (the extract is cut "
                                        "there): choose an area inside the extract, or "
                                        "an extract that covers the area")
    faces = shapely.get_parts(shapely.polygonize([shapely.union_all(lines + [edge])]))
    # Beside the middle of every coastline segment, a point a little to its left (land) and
    # one to its right (sea): a face is sea when more of the right points fall in it.
    coords = [np.asarray(line.coords)[:, :2] for line in lines]
    middle = np.concatenate([(c[:-1] + c[1:]) / 2 for c in coords])
    step = np.concatenate([c[1:] - c[:-1] for c in coords])
    length = np.hypot(step[:, 0], step[:, 1])
    ok = length > 1e-9
    normal = np.column_stack([-step[ok, 1], step[ok, 0]]) / length[ok, None]
    offset = np.minimum(0.25, 0.25 * length[ok])[:, None] * normal
    left, right = middle[ok] + offset, middle[ok] - offset
    sea = [f for f in faces
           if shapely.contains_xy(f, right[:, 0], right[:, 1]).sum() >
           shapely.contains_xy(f, left[:, 0], left[:, 1]).sum()]
    return shapely.union_all(sea) if sea else shapely.Polygon()


def read_osm(path: Path, bbox: tuple[float, float, float, float],
             to_local: Callable[[shapely.Geometry], shapely.Geometry],
             clip: shapely.Geometry, line_width: float, to_geodetic: ToGeodetic) -> OsmWater:
    """Land (the area less the mapped water) and the structures over the water."""
    file = str(path)
    lines, (man_made, other) = read_layer(path, "lines", ["man_made", "other_tags"], bbox)
    coast = [to_local(g) for g, o in zip(lines, other, strict=True)
             if '"natural"=>"coastline"' in _tags(o)]
    built = [to_local(g) for g, m in zip(lines, man_made, strict=True) if m in STRUCTURES]
    areas, (area_made, natural, area_other) = read_layer(
        path, "multipolygons", ["man_made", "natural", "other_tags"], bbox)
    water = [shapely.make_valid(to_local(g))
             for g, n, o in zip(areas, natural, area_other, strict=True)
             if n == "water" or any(tag in _tags(o) for tag in WATER_TAGS)]
    built_areas = [shapely.make_valid(to_local(g))
                   for g, m in zip(areas, area_made, strict=True) if m in STRUCTURES]
    sea = sea_faces(coast, clip, file, to_geodetic)
    wet = shapely.intersection(shapely.union_all([sea, *water]), clip)
    if wet.is_empty:
        raise ScenarioError.one(file, "", "no water is mapped in the area (no coastline "
                                "crosses it and no natural=water area lies in it): check "
                                "the origin and the area (asvtraj chart FILE shows the bounds)")
    land = shapely.difference(clip, wet)
    structures = tuple(
        shapely.buffer(g, 0.5 * line_width, cap_style="flat", join_style="mitre",
                       mitre_limit=2.0) for g in built) + tuple(built_areas)
    structures = tuple(s for s in structures if shapely.intersects(s, wet))
    counts = {"lines": {"read": int(len(lines)), "coastline": len(coast),
                        "obstacles": sum(1 for s in built if shapely.intersects(s, wet))},
              "multipolygons": {"read": int(len(areas)), "water": len(water),
                                "obstacles": sum(1 for s in built_areas
                                                 if shapely.intersects(s, wet))}}
    return OsmWater(land, structures, counts)
