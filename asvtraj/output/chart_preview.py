"""The preview ``asvtraj chart`` draws, and the charts' layers of ``map.png``
(:mod:`asvtraj.output.maps`): depth areas in bands by their least depth, as a chart shades
them (shallow water darker blue, deep water nearly white, drying areas green with their
drying height), land in a land colour, shoreline structures and dangers, water the chart
gives no depth for, and the data's credit.

The bands (:data:`DEPTH_EDGES_M`) are a chart's contours, not a linear scale: a small boat
cares about 0-10 m, which a 0-500 m ramp washes into one colour.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import shapely
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import BoundaryNorm, LinearSegmentedColormap, ListedColormap, to_hex
from matplotlib.patches import PathPatch
from matplotlib.ticker import FuncFormatter

from asvtraj.geometry.obstacles import Polygon as ObstaclePolygon
from asvtraj.output.style import (
    box_size,
    credit,
    fit_to_aspect,
    freeze_layout,
    plt,
    polygon_path,
    styled,
)
from asvtraj.scenario.charts import LayerInfo, chart_attribution, transformer_to_wgs84
from asvtraj.scenario.gdal_layers import layer_info, read_layer

if TYPE_CHECKING:
    from asvtraj.output.maps import MapView

LAND = "#e8d8a8"
LAND_EDGE = "#8c7b50"
UNSAFE, UNSAFE_EDGE = "#bdbdbd", "#525252"
DRYING = "#a9c47f"  # drying areas: the chart's intertidal green
SHALLOW, DEEP = "#5b9bd0", "#f5f9fc"  # the shallowest band's blue and the deepest's
DEPTH_EDGES_M = (0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 5000.0)
PREVIEW_IN = 6.6  # the preview map's longer side, inches
UNCOVERED_SHARE = 1e-3  # water without a charted depth is drawn when it is this share of the map
AREAS = ("DEPARE", "DRGARE", "dybdeareal")
LANDS = ("LNDARE", "landareal", "torrfall")


def depth_scale(least: float, deepest: float) -> ScalarMappable:
    """The bands from ``least`` to ``deepest`` (m below chart datum; negative is a drying
    height): one drying band below 0 when anything dries, then :data:`DEPTH_EDGES_M` up to
    the first contour at or beyond ``deepest``, shallow darker; as a norm and colour map."""
    deepest = max(deepest, 1.0)
    top = next(e for e in DEPTH_EDGES_M if e >= deepest) if deepest <= DEPTH_EDGES_M[-1] \
        else deepest
    edges = [e for e in DEPTH_EDGES_M if e < top] + [top]
    ramp = LinearSegmentedColormap.from_list("depth", [SHALLOW, DEEP])
    colours = [to_hex(ramp(k / max(len(edges) - 2, 1))) for k in range(len(edges) - 1)]
    if least < 0.0:
        edges = [min(-1.0, math.floor(least))] + edges
        colours = [DRYING] + colours
    return ScalarMappable(BoundaryNorm(edges, len(colours)), ListedColormap(colours))


def _depth_tick(value: float, _pos: int) -> str:
    return f"dries {-value:g}" if value < 0 else f"{value:g}"


def depth_colourbar(fig: plt.Figure, ax: plt.Axes, scale: ScalarMappable, label: str) -> None:
    """The depth bands' colour bar beside ``ax``, one tick a contour, drying heights named."""
    bar = fig.colorbar(scale, ax=ax, shrink=0.85, pad=0.02, aspect=30, spacing="uniform",
                       ticks=scale.norm.boundaries)
    bar.ax.yaxis.set_major_formatter(FuncFormatter(_depth_tick))
    bar.ax.tick_params(labelsize=6.5)
    bar.set_label(label, fontsize=7)


def _known(depths: tuple) -> list:
    return [(g, d) for g, d in depths if np.isfinite(d) and g is not None and not g.is_empty]


def depth_scale_of(depths: tuple) -> ScalarMappable | None:
    """The bands of depth areas ((polygon, least depth m) pairs; None: no depth known)."""
    values = [d for _, d in _known(depths)]
    return depth_scale(min(values), max(values)) if values else None


def draw_depths(ax: plt.Axes, depths: tuple, zorder: float = 0.5) -> ScalarMappable | None:
    """Depth areas ((polygon, least depth m) pairs, in ``ax``'s coordinates) in bands, one
    patch a band (holes kept: an island in a depth area is not painted over); areas of
    unknown depth are left to the obstacles over them. Return the scale (None: no depth)."""
    finite = _known(depths)
    scale = depth_scale_of(depths)
    if scale is None:
        return None
    values = np.array([d for _, d in finite])
    band = np.digitize(values, scale.norm.boundaries[1:-1])
    for k, colour in enumerate(scale.cmap.colors):
        parts = [shapely.orient_polygons(p) for (g, _), b in zip(finite, band, strict=True)
                 if b == k for p in _areas(g)]
        if parts:
            ax.add_patch(PathPatch(polygon_path(shapely.MultiPolygon(parts)), facecolor=colour,
                                   edgecolor="none", linewidth=0, zorder=zorder))
    return scale


def draw_chart_obstacles(ax: plt.Axes, obstacles: list[shapely.Geometry],
                         land: shapely.Geometry | None) -> None:
    """On ``map.png``, over the obstacles the charts gave: land in a land colour, and the
    rest (shallow water, rocks, wrecks, piers, marks, uncharted water) hatched, as a chart
    marks danger; each kind one patch with its legend entry."""
    if not obstacles:
        return
    unsafe = shapely.union_all(obstacles)
    if land is not None and not land.is_empty:
        ground = _areas(shapely.intersection(land, unsafe))
        unsafe = shapely.difference(unsafe, land)
        if ground:
            ax.add_patch(PathPatch(polygon_path(shapely.MultiPolygon(ground)), facecolor=LAND,
                                   edgecolor=LAND_EDGE, linewidth=0.4, zorder=3.5,
                                   label="land (charts)"))
    parts = _areas(unsafe)
    if parts:
        ax.add_patch(PathPatch(polygon_path(shapely.MultiPolygon(parts)), facecolor=UNSAFE,
                               edgecolor=UNSAFE_EDGE, hatch="////", linewidth=0, zorder=3.5,
                               label="unsafe water (charts)"))


# --- the charts' layers of map.png --------------------------------------------------------

def uncharted_water(ax: plt.Axes, view: MapView) -> None:
    """With charts: the water they give no depth for (an OpenStreetMap extract has none),
    so that white is explained."""
    s = view.scenario
    if s.charts is None:
        return
    area = s.area
    box = shapely.box(area.x_min, area.y_min, area.x_max, area.y_max)
    known = [g for g, d in s.chart_depths if np.isfinite(d)]
    known += [o.shape for o in s.obstacles if isinstance(o, ObstaclePolygon)]
    rest = shapely.difference(box, shapely.union_all(known)) if known else box
    if rest.area < UNCOVERED_SHARE * box.area:
        return
    name = "water without a charted depth" if s.chart_depths else \
        "water (the chart gives no depths)"
    ax.add_patch(PathPatch(polygon_path(rest), facecolor="#f3f6f8", edgecolor="none",
                           zorder=0, label=name))


def depth_areas(ax: plt.Axes, view: MapView) -> None:
    """The charts' depth areas, banded as on a chart (shallow darker)."""
    s = view.scenario
    if s.charts is not None and s.chart_depths:
        draw_depths(ax, s.chart_depths)


def depth_bar(ax: plt.Axes, view: MapView) -> None:
    """The depth bands' colour bar beside the map, with the depth the boat needs."""
    s = view.scenario
    scale = depth_scale_of(s.chart_depths) if s.charts is not None else None
    if scale is not None:
        need = s.charts["draught"] + s.charts["under_keel_clearance"]
        depth_colourbar(ax.figure, ax, scale, f"charted depth, m (water level "
                        f"{s.charts['water_level']:g} m); hatched where < {need:g} m")


def chart_features(ax: plt.Axes, view: MapView) -> None:
    """The obstacles the charts gave: land in a land colour, the rest hatched."""
    s = view.scenario
    if s.charts is not None:
        draw_chart_obstacles(ax, [o.shape for o in s.obstacles
                                  if isinstance(o, ObstaclePolygon) and o.label == "chart"],
                             s.chart_land)



def _areas(geom: shapely.Geometry) -> list[shapely.Geometry]:
    return [p for p in shapely.get_parts(geom) if shapely.get_type_id(p) == 3 and p.area > 0]


def _read(path: Path, layer: LayerInfo) -> tuple[np.ndarray, np.ndarray | None]:
    """``layer``'s geometries in lon/lat, and its least depths for a depth area layer."""
    info = layer_info(path, layer.name)
    columns = [layer.depth_field] if layer.depth_field and layer.name in AREAS else []
    geoms, values = read_layer(path, layer.name, columns)
    to_wgs = transformer_to_wgs84(info["crs"], str(path))

    def lonlat(c: np.ndarray) -> np.ndarray:
        return np.column_stack(to_wgs.transform(c[:, 0], c[:, 1]))

    geoms = shapely.transform(geoms, lonlat)
    depth = None
    if columns:
        depth = np.array([_float(v) for v in values[0]])
    return geoms, depth


def _float(value: object) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


@styled
def chart_figure(path: Path, layers: tuple[LayerInfo, ...]) -> plt.Figure:
    """The preview of the chart at ``path`` (its ``layers`` from ``chart_layers``): depth
    bands under land, lines and point dangers over them, in lat/lon, with the credit."""
    fig, ax = plt.subplots(layout="constrained")
    depths, land, lines, points = [], [], [], []
    for layer in layers:
        if not layer.features or layer.geometry is None:
            continue
        geoms, depth = _read(path, layer)
        if layer.name in AREAS and depth is not None:
            depths += [(g, d) for g, d in zip(geoms, depth, strict=True)
                       if shapely.get_type_id(g) in (3, 6)]
        elif layer.name in LANDS:
            land += [g for g in geoms if shapely.get_type_id(g) in (3, 6)]
        elif layer.name not in AREAS:
            for g in geoms:
                kind = shapely.get_type_id(g)
                if kind in (0, 4):
                    points.append(shapely.get_coordinates(g))
                elif kind in (1, 2, 5):
                    lines.append(g)
    scale = draw_depths(ax, tuple(depths), zorder=0)
    if land:
        ax.add_patch(PathPatch(polygon_path(shapely.MultiPolygon(
            [p for g in land for p in _areas(g)])), facecolor=LAND, edgecolor=LAND_EDGE,
            linewidth=0.3, zorder=1))
    if lines:
        segments = [np.asarray(part.coords) for g in lines for part in shapely.get_parts(g)
                    if shapely.get_type_id(part) in (1, 2)]
        ax.add_collection(LineCollection(segments, colors="#444444", linewidths=0.5, zorder=2))
    if points:
        xy = np.concatenate(points)
        ax.plot(xy[:, 0], xy[:, 1], ".", color="#b2182b", markersize=1.5, zorder=3)
    ax.autoscale_view()
    if scale is not None:
        depth_colourbar(fig, ax, scale, "least depth below chart datum, m (bands; green: "
                        "dries, height above datum)")
    ax.set_xlabel("longitude, deg E")
    ax.set_ylabel("latitude, deg N")
    stretch = 1.0 / max(np.cos(np.radians(np.mean(ax.get_ylim()))), 0.1)  # a degree east, m
    ax.set_aspect(stretch)
    ax.set_title(f"{path.name}: depth areas (darker is shallower, as on a chart),\n"
                 "land (sand), lines (grey) and point dangers (red)")
    ax.grid(True, linewidth=0.3, alpha=0.5)
    names = [layer.name for layer in layers]
    credit(ax, [c for c in (chart_attribution(path, names),) if c],
           width_in=box_size(ax, PREVIEW_IN)[0])
    fit_to_aspect(fig, ax, PREVIEW_IN)
    freeze_layout(fig)
    return fig
