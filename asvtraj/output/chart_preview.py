"""The preview ``asvtraj chart`` draws: the chart in lat/lon, depth areas shaded by their
least depth (darker is deeper), land in a land colour, shoreline structures and dangers."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import shapely
from matplotlib.colors import Normalize
from matplotlib.patches import PathPatch

from asvtraj.output.style import polygon_path
from asvtraj.scenario.charts import LayerInfo, transformer_to_wgs84
from asvtraj.scenario.gdal_layers import layer_info, read_layer

LAND = "#e8d8a8"
DEPTH_MAP = "Blues"
AREAS = ("DEPARE", "DRGARE", "dybdeareal")
LANDS = ("LNDARE", "landareal", "torrfall")


def _rings(geom: shapely.Geometry):
    for part in getattr(geom, "geoms", [geom]):
        if part.geom_type == "Polygon":
            yield np.asarray(part.exterior.coords)
        elif part.geom_type in ("LineString", "LinearRing") or part.geom_type == "Point":
            yield np.asarray(part.coords)


def chart_figure(path: Path, layers: tuple[LayerInfo, ...]) -> plt.Figure:
    """The preview of the chart at ``path`` (its ``layers`` from ``chart_layers``)."""
    fig, ax = plt.subplots(figsize=(9.0, 8.0))
    deepest = max((layer.depth_range[1] for layer in layers
                   if layer.name in AREAS and layer.depth_range), default=10.0)
    shade = Normalize(vmin=0.0, vmax=max(deepest, 1.0))
    cmap = plt.get_cmap(DEPTH_MAP)
    for layer in layers:
        if not layer.features or layer.geometry is None:
            continue
        info = layer_info(path, layer.name)
        columns = [layer.depth_field] if layer.depth_field and layer.name in AREAS else []
        geoms, values = read_layer(path, layer.name, columns)
        to_wgs = transformer_to_wgs84(info["crs"], str(path))

        def lonlat(c: np.ndarray, t=to_wgs) -> np.ndarray:
            return np.column_stack(t.transform(c[:, 0], c[:, 1]))

        for i, g in enumerate(geoms):
            if g is None or g.is_empty:
                continue
            g = shapely.transform(g, lonlat)
            for ring in _rings(g):
                if layer.name in AREAS and columns and g.geom_type.endswith("Polygon"):
                    try:
                        depth = float(values[0][i])
                    except (TypeError, ValueError):
                        depth = 0.0
                    ax.fill(ring[:, 0], ring[:, 1], color=cmap(shade(max(depth, 0.0))),
                            linewidth=0)
                elif layer.name in LANDS and g.geom_type.endswith("Polygon"):
                    ax.fill(ring[:, 0], ring[:, 1], color=LAND, linewidth=0.3,
                            edgecolor="#8c7b50")
                elif len(ring) == 1:
                    ax.plot(ring[:, 0], ring[:, 1], ".", color="#b2182b", markersize=2)
                elif g.geom_type.endswith("LineString") and layer.name not in AREAS:
                    ax.plot(ring[:, 0], ring[:, 1], color="#444444", linewidth=0.6)
    sm = plt.cm.ScalarMappable(norm=shade, cmap=cmap)
    fig.colorbar(sm, ax=ax, label="least depth below chart datum [m]", shrink=0.7)
    ax.set_xlabel("longitude [deg]")
    ax.set_ylabel("latitude [deg]")
    ax.set_aspect(1.0 / max(np.cos(np.radians(np.mean(ax.get_ylim()))), 0.1))
    ax.set_title(f"{path.name}: depth areas (blue, darker deeper), land (sand), lines and "
                 "dangers", fontsize=9)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    fig.tight_layout()
    return fig


def draw_depths(ax: plt.Axes, depths: tuple, rule: str | None) -> None:
    """On ``map.png``: the charts' depth areas (local metres) shaded by their least depth,
    as a chart does (lighter is shallower), under the obstacles; the depth rule in the
    legend."""
    if not depths:
        return
    finite = [d for _, d in depths if np.isfinite(d)]
    shade = Normalize(vmin=0.0, vmax=max(max(finite, default=10.0), 1.0))
    cmap = plt.get_cmap(DEPTH_MAP)
    for geom, depth in depths:
        for ring in _rings(geom):
            if len(ring) > 2:
                ax.fill(ring[:, 0], ring[:, 1], color=cmap(shade(max(depth, 0.0)) * 0.8
                                                            if np.isfinite(depth) else 0.0),
                        linewidth=0, zorder=0)
    ax.fill([], [], color=cmap(0.5), label="charted depth, darker deeper" +
            (f"\n({rule})" if rule else ""))


def draw_chart_obstacles(ax: plt.Axes, obstacles: list[shapely.Geometry],
                         land: shapely.Geometry | None) -> None:
    """On ``map.png``, over the obstacles the charts gave: land in a land colour, and the
    rest (shallow water, rocks, wrecks, piers, marks) hatched, as a chart marks danger."""
    if not obstacles:
        return
    unsafe = shapely.union_all(obstacles)
    if land is not None and not land.is_empty:
        ground = shapely.intersection(land, unsafe)
        unsafe = shapely.difference(unsafe, land)
        for part in _areas(ground):
            ax.add_patch(PathPatch(polygon_path(part), facecolor=LAND, linewidth=0,
                                   zorder=3.5))
        ax.fill([], [], color=LAND, label="land (charts)")
    parts = _areas(unsafe)
    for part in parts:
        ax.add_patch(PathPatch(polygon_path(part), facecolor="#bdbdbd", edgecolor="#525252",
                               hatch="////", linewidth=0, zorder=3.5))
    if parts:
        ax.fill([], [], facecolor="#bdbdbd", edgecolor="#525252", hatch="////",
                label="unsafe water (charts)")


def _areas(geom: shapely.Geometry) -> list[shapely.Geometry]:
    return [p for p in shapely.get_parts(geom) if shapely.get_type_id(p) == 3 and p.area > 0]
