"""``colregs.fairways``: narrow channels and fairways (COLREGs Rule 9) as
:class:`~asvtraj.scenario.records.Fairway` records.

A fairway is an outline of its own (``polygon``: [x, y] or {lat, lon} vertices, a simple
polygon) or every polygon of a layer of the scenario's charts (``chart_layer``, S-57
``FAIRWY`` and the like, read through GDAL by :func:`asvtraj.scenario.charts.chart_areas`).
Either is clipped to the area. Its axis is ``direction_deg`` where given, else a chart
feature's ``ORIENT``, else the long axis of its minimum rotated rectangle; a one-way fairway
(``one_way``, or a chart's ``TRAFIC`` 3 with an ``ORIENT``) needs the direction. Problems
are collected as (key path, message), the loader's way.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import shapely

from asvtraj.geometry.obstacles import polygon_problem
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.charts import chart_areas
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.records import Fairway
from asvtraj.scenario.schema import FairwaySpec, LatLonSpec

Problems = list[tuple[str, str]]
Position = Callable[[tuple[float, float] | LatLonSpec, str], tuple[float, float]]
ONE_WAY_TRAFFIC = 3  # S-57 TRAFIC: one-way


def long_axis(polygon: shapely.Polygon) -> float:
    """The direction (rad, in (-pi/2, pi/2]) of the long side of ``polygon``'s minimum
    rotated rectangle: a channel's axis when none is given."""
    box = shapely.minimum_rotated_rectangle(polygon)
    corners = list(box.exterior.coords) if shapely.get_type_id(box) == 3 else \
        list(shapely.get_coordinates(polygon))
    if len(corners) < 3:
        return 0.0
    (x0, y0), (x1, y1), (x2, y2) = corners[0], corners[1], corners[2]
    a, b = (x1 - x0, y1 - y0), (x2 - x1, y2 - y1)
    dx, dy = a if math.hypot(*a) >= math.hypot(*b) else b
    angle = math.atan2(dy, dx)
    if angle <= -math.pi / 2:
        angle += math.pi
    elif angle > math.pi / 2:
        angle -= math.pi
    return angle


def _parts(polygon: shapely.Geometry, area: Box) -> list[shapely.Polygon]:
    clip = shapely.box(area.x_min, area.y_min, area.x_max, area.y_max)
    inside = shapely.intersection(polygon, clip)
    return [shapely.Polygon(p.exterior) for p in shapely.get_parts(inside)
            if shapely.get_type_id(p) == 3 and p.area > 0.0]


def _record(name: str, polygon: shapely.Polygon, direction_deg: float | None,
            one_way: bool, source: str) -> Fairway:
    oriented = shapely.geometry.polygon.orient(polygon)  # anticlockwise, for the records
    points = tuple((float(x), float(y)) for x, y in list(oriented.exterior.coords)[:-1])
    axis = long_axis(polygon) if direction_deg is None else math.radians(direction_deg)
    return Fairway(name, points, axis, one_way, direction_deg is not None, source)


def read_fairways(specs: tuple[FairwaySpec, ...], position: Position, area: Box,
                  frame: LocalFrame | None, charts: list[Path] | None,
                  problems: Problems) -> tuple[Fairway, ...]:
    """The fairways of ``colregs.fairways``; ``position`` turns a vertex into local metres
    (lat/lon with the origin), ``charts`` are the scenario's chart files (None: it has none;
    [] when they were not read for other problems). Problems go to ``problems``."""
    out: list[Fairway] = []
    for i, spec in enumerate(specs):
        key = f"colregs.fairways[{i}]"
        if (spec.polygon is None) == (spec.chart_layer is None):
            problems.append((key, "give the fairway as polygon: [[x, y], ...] or as "
                             "chart_layer: NAME (a layer of charts_from, e.g. FAIRWY), one "
                             "of the two"))
            continue
        if spec.one_way and spec.direction_deg is None and spec.chart_layer is None:
            problems.append((f"{key}.one_way", "a one-way fairway needs its direction: add "
                             "direction_deg (where its traffic sails to, deg anticlockwise "
                             "from east)"))
            continue
        if spec.polygon is not None:
            points = [position(p, f"{key}.polygon[{k}]") for k, p in enumerate(spec.polygon)]
            if any(math.isnan(p[0]) for p in points):
                continue
            problem = polygon_problem(points)
            if problem:
                problems.append((f"{key}.polygon", problem))
                continue
            parts = _parts(shapely.Polygon(points), area)
            if not parts:
                problems.append((f"{key}.polygon", "lies wholly outside the area: move it "
                                 "or widen the area"))
                continue
            name = spec.name or f"fairways[{i}]"
            out += [_record(name if len(parts) == 1 else f"{name} part {k + 1}", part,
                            spec.direction_deg, spec.one_way, "scenario")
                    for k, part in enumerate(parts)]
            continue
        layer = spec.chart_layer
        assert layer is not None  # one of the two, checked above
        if charts is None:
            problems.append((f"{key}.chart_layer", f"reads the layer {layer!r} of the "
                             "scenario's charts, and it has none: add charts_from: [FILE] "
                             "(an S-57 cell, ...) or give the fairway as polygon: [[x, y], "
                             "...]"))
            continue
        if not charts or frame is None:
            continue  # the charts were not read (other problems are reported)
        areas, layers = chart_areas(charts, layer, frame, area)
        if layer not in layers:
            shown = ", ".join(layers[:30]) + (", ..." if len(layers) > 30 else "")
            problems.append((f"{key}.chart_layer", f"no chart of charts_from has a layer "
                             f"{layer!r}; its layers are: {shown}"))
            continue
        if not areas:
            problems.append((f"{key}.chart_layer", f"the layer {layer!r} has no polygon in "
                             "the area: check the layer, the origin and the area"))
            continue
        for k, found in enumerate(areas):
            direction = spec.direction_deg
            if direction is None and found.orient_deg is not None:
                direction = 90.0 - found.orient_deg  # a compass bearing to our angle
            one_way = spec.one_way or (found.traffic == ONE_WAY_TRAFFIC and
                                       found.orient_deg is not None)
            if one_way and direction is None:
                problems.append((f"{key}.one_way", f"{layer} polygon {k} has no ORIENT: "
                                 "give direction_deg for a one-way fairway"))
                continue
            base = spec.name or found.name or f"{layer} {k}"
            name = f"{base} {k}" if spec.name and len(areas) > 1 else base
            out.append(_record(name, found.polygon, direction, one_way,
                               f"chart layer {layer} ({Path(found.file).name})"))
    names: dict[str, int] = {}
    for f in out:
        names[f.name] = names.get(f.name, 0) + 1
    seen: dict[str, int] = {}
    unique = []
    for f in out:  # names stay unique, for the reports
        if names[f.name] > 1:
            seen[f.name] = seen.get(f.name, 0) + 1
            f = replace(f, name=f"{f.name} #{seen[f.name]}")
        unique.append(f)
    return tuple(unique)
