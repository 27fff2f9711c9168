"""Obstacles from chart files: RFC 7946 GeoJSON in WGS84 (``obstacles_from`` in a scenario).

Every feature (or bare geometry) becomes obstacles in the scenario's local frame
(:mod:`asvtraj.scenario.geo`):

* ``Polygon`` / ``MultiPolygon``: polygons (holes kept: water inside land is water);
* ``LineString`` / ``MultiLineString`` (quays, jetties, breakwaters are often mapped as
  lines): the line buffered by half its ``width`` property either side, flat at its ends and
  mitred at its bends; :data:`DEFAULT_LINE_WIDTH` when the property is absent;
* ``Point`` / ``MultiPoint`` (buoys, piles, rocks): cylinders of the ``radius`` property,
  :data:`DEFAULT_POINT_RADIUS` when absent.

Features wholly outside the area are dropped; polygons crossing its edge are clipped to it
(a cylinder is kept whole: the part outside the area cannot be reached anyway). A bad file is
refused like a bad scenario: the file, the feature's index and what is wrong. The credit the
file asks for (its ``attribution`` member) comes with the obstacles
(:func:`asvtraj.scenario.attribution.geojson_credit`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import shape as to_shape

from asvtraj.errors import Problem, ScenarioError
from asvtraj.geometry.obstacles import Cylinder, Obstacle, polygon_obstacles
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.attribution import geojson_credit
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.paths import tidy

DEFAULT_LINE_WIDTH = 2.0  # m, a line feature without a `width` property
DEFAULT_POINT_RADIUS = 1.0  # m, a point feature without a `radius` property
_TYPES = ("Polygon", "MultiPolygon", "LineString", "MultiLineString", "Point", "MultiPoint")


@dataclass(frozen=True)
class GeoJsonObstacles:
    """What one GeoJSON file gave: its obstacles and the credit it asks for (None: none)."""

    obstacles: list[Obstacle]
    attribution: str | None


def read_obstacles(path: Path, frame: LocalFrame, area: Box) -> list[Obstacle]:
    """The obstacles of one GeoJSON file, clipped to ``area`` (see the module docstring)."""
    return read_geojson(path, frame, area).obstacles


def read_geojson(path: Path, frame: LocalFrame, area: Box) -> GeoJsonObstacles:
    """The obstacles of one GeoJSON file, clipped to ``area``, and its credit."""
    path = tidy(path)
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError.one(file, "", "no such file (paths in obstacles_from are "
                                "relative to the scenario file)") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError.one(file, "", f"not UTF-8 text (byte {exc.start}); GeoJSON is "
                                "UTF-8 JSON") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ScenarioError.one(file, "", f"not valid JSON: {exc.msg} (column {exc.colno})",
                                exc.lineno) from None
    features = _features(data, file)
    clip = shapely.box(area.x_min, area.y_min, area.x_max, area.y_max)
    out: list[Obstacle] = []
    problems: list[Problem] = []
    for index, feature in enumerate(features):
        key = f"features[{index}]"
        try:
            out.extend(_obstacles(feature, frame, clip, f"{path.name} {key}"))
        except ValueError as exc:
            problems.append(Problem(key, str(exc)))
    if problems:
        raise ScenarioError(file, problems)
    return GeoJsonObstacles(out, geojson_credit(data))


def _features(data: Any, file: str) -> list[dict[str, Any]]:  # GeoJSON objects
    if not isinstance(data, dict) or "type" not in data:
        raise ScenarioError.one(file, "", "expected a GeoJSON object with a 'type' "
                                "(FeatureCollection, Feature or a geometry)")
    kind = data["type"]
    if kind == "FeatureCollection":
        features = data.get("features")
        if not isinstance(features, list):
            raise ScenarioError.one(file, "features", "a FeatureCollection needs a list of "
                                    "features")
        return features
    if kind == "Feature":
        return [data]
    if kind in _TYPES or kind == "GeometryCollection":
        return [{"type": "Feature", "geometry": data, "properties": {}}]
    raise ScenarioError.one(file, "type", f"unknown GeoJSON type {kind!r}; use "
                            "FeatureCollection, Feature or a geometry")


def _number(props: dict[str, Any], name: str, default: float) -> float:
    value = props.get(name, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value) or value <= 0:
        raise ValueError(f"property {name!r} must be a positive number of metres, "
                         f"got {value!r}")
    return float(value)


def _to_local(geometry: shapely.Geometry, frame: LocalFrame) -> shapely.Geometry:
    """``geometry`` from (lon, lat) degrees to local metres."""
    def convert(coords: NDArray[np.float64]) -> NDArray[np.float64]:
        lon, lat = coords[:, 0], coords[:, 1]
        if (abs(lat) > 90).any() or (abs(lon) > 180).any():
            raise ValueError("coordinates outside [-180, 180] x [-90, 90]; GeoJSON is "
                             "(longitude, latitude) in degrees, WGS84")
        x, y = frame.to_local(lat, lon)
        return np.column_stack([x, y])
    return shapely.transform(geometry, convert)


def _obstacles(feature: Any, frame: LocalFrame, clip: shapely.Geometry,
               label: str) -> Sequence[Obstacle]:
    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        raise ValueError("expected a Feature object")
    geometry = feature.get("geometry")
    props = feature.get("properties") or {}
    if not isinstance(props, dict):
        raise ValueError("'properties' must be an object or null")
    if geometry is None:
        return []  # RFC 7946 allows unlocated features
    kind = geometry.get("type") if isinstance(geometry, dict) else None
    if kind not in _TYPES:
        raise ValueError(f"geometry type {kind!r} is not supported; use one of "
                         f"{', '.join(_TYPES)}")
    try:
        shape = to_shape(geometry)
    except Exception as exc:  # shapely's messages name the coordinate problem
        raise ValueError(f"bad {kind} coordinates: {exc}") from None
    if shape.is_empty:
        raise ValueError(f"empty {kind}")
    local = _to_local(shape, frame)
    if kind in ("Point", "MultiPoint"):
        radius = _number(props, "radius", DEFAULT_POINT_RADIUS)
        points = [local] if kind == "Point" else list(local.geoms)
        return [Cylinder((float(p.x), float(p.y)), radius) for p in points
                if p.buffer(radius).intersects(clip)]
    if kind in ("LineString", "MultiLineString"):
        width = _number(props, "width", DEFAULT_LINE_WIDTH)
        local = local.buffer(0.5 * width, cap_style="flat", join_style="mitre",
                             mitre_limit=2.0)
    elif not local.is_valid:
        raise ValueError(f"invalid {kind}: {shapely.is_valid_reason(local)} (in local "
                         "metres); a polygon must not cross itself")
    return polygon_obstacles(local.intersection(clip), label)
