"""The figures in plan view, in the spirit of the paper's Figs. 3, 6 and 8: ``map.png`` (the
obstacles, the front-end's search and corridors, the trajectory, the sailed runs) and
``trials.png`` (the Monte-Carlo envelope). They only read results.
"""

from __future__ import annotations

import math
from dataclasses import replace

import matplotlib.transforms
import numpy as np
import shapely
from matplotlib.collections import LineCollection
from matplotlib.patches import Circle, FancyBboxPatch, PathPatch, Polygon, Rectangle

from asvtraj.backend.trajectory import Trajectory
from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.obstacles import Cuboid
from asvtraj.geometry.obstacles import Polygon as ObstaclePolygon
from asvtraj.output.chart_preview import draw_chart_obstacles, draw_depths
from asvtraj.output.style import PLANNED, SAILED, SEGMENT_COLOURS, plt, polygon_path
from asvtraj.output.traffic_plots import draw_traffic
from asvtraj.pipeline import FrontEnd, PlanResult
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.records import Scenario
from asvtraj.world.margins import grow

BOAT_SHARE = 0.012  # boat outlines are drawn at least this share of the map's size long


def boat_outline(x: float, y: float, psi: float, length: float, width: float) -> np.ndarray:
    """(5, 2) outline of a boat with a pointed bow, for drawing."""
    hx, hy = length / 2.0, width / 2.0
    local = np.array([[hx, 0.0], [0.45 * hx, hy], [-hx, hy], [-hx, -hy], [0.45 * hx, -hy]])
    c, s = math.cos(psi), math.sin(psi)
    return np.array([x, y]) + local @ np.array([[c, s], [-s, c]])


def _draw_obstacles(ax: plt.Axes, scenario: Scenario, front: FrontEnd | None) -> None:
    """The obstacles, and (with ``front``) dotted, the region the planner keeps its centre
    out of: each obstacle grown by its margin (asvtraj.world.margins), then by the safety radius."""
    margins = front.margins if front is not None and front.margins is not None else None
    label = None if front is None else "kept out of by the centre: margin + hull's disc"
    for i, o in enumerate(scenario.obstacles):
        grown_label, label = label, None  # the first outline carries the legend entry
        grown = None if front is None else front.safety_radius
        if margins is not None and grown is not None:
            extra = margins.obstacles[i] if margins.adaptive else 0.0
            outline = grow(o, extra)
        else:
            outline = o
        if isinstance(o, Cuboid):
            ax.add_patch(Polygon(o.corners, closed=True, facecolor="#8c8c8c",
                                 edgecolor="#404040", zorder=3))
            if grown:
                # The grown rectangle: a rounded box, drawn in the obstacle's own frame.
                sx, sy = outline.size
                patch = FancyBboxPatch((-sx / 2, -sy / 2), sx, sy,
                                       boxstyle=f"round,pad={grown}", fill=False,
                                       edgecolor="#808080", linestyle=":", linewidth=0.8,
                                       zorder=2, label=grown_label)
                t = matplotlib.transforms.Affine2D().rotate(o.yaw).translate(*o.center)
                patch.set_transform(t + ax.transData)
                ax.add_patch(patch)
        elif isinstance(o, ObstaclePolygon):
            ax.add_patch(PathPatch(polygon_path(o.shape), facecolor="#8c8c8c",
                                   edgecolor="#404040", zorder=3))
            if grown:
                ax.add_patch(PathPatch(polygon_path(outline.shape.buffer(grown)), fill=False,
                                       edgecolor="#808080", linestyle=":", linewidth=0.8,
                                       zorder=2, label=grown_label))
        else:
            ax.add_patch(Circle(o.center, o.radius, facecolor="#8c8c8c", edgecolor="#404040",
                                zorder=3))
            if grown:
                ax.add_patch(Circle(o.center, outline.radius + grown, fill=False,
                                    edgecolor="#808080", linestyle=":", linewidth=0.8,
                                    zorder=2, label=grown_label))


TREE_EDGES_DRAWN = 3000  # a larger tree is thinned to about this many edges
DETAILED_UP_TO = 40  # segments: a plan with more is drawn without its search (detail "auto")
DETAILS = ("auto", "full", "plan", "clean")  # what map.png shows, see map_figure


def _draw_front(ax: plt.Axes, front: FrontEnd, search: bool = True,
                corridors: bool = True) -> None:
    """The front-end's answer: with ``search``, the RRT* tree and path; with ``corridors``,
    each corridor's outline (outlines only: overlapping fills blend into colours that no
    legend entry has), one colour per segment, fainter where there are many; berth strips
    and waypoints."""
    if search and front.rrt is not None and len(front.rrt.nodes) > 1:
        edges = front.rrt.edges
        step = max(1, math.ceil(len(edges) / TREE_EDGES_DRAWN))
        label = "RRT* tree" if step == 1 else f"RRT* tree (every {step}th edge)"
        ax.add_collection(LineCollection(edges[::step], colors="#b0b0b0", linewidths=0.3,
                                         alpha=0.6 if step == 1 else 0.35, zorder=1,
                                         label=label))
        ax.plot(*front.rrt.path.T, color="#7f3b08", linewidth=1.0, linestyle="--", zorder=4,
                label="RRT* path")
    many = len(front.corridors) > DETAILED_UP_TO
    for i, box in enumerate(front.corridors if corridors else ()):
        colour = SEGMENT_COLOURS[i % len(SEGMENT_COLOURS)]
        ax.add_patch(Rectangle((box.x_min, box.y_min), box.width, box.height, fill=False,
                               edgecolor=colour, alpha=0.35 if many else 0.8,
                               linewidth=0.4 if many else 0.8, zorder=1,
                               label="sailing corridors (outlines)" if i == 0 else None))
    named: set[str] = set()
    for leg in (front.departure, front.arrival):
        for lane in () if leg is None else leg.lanes:
            name = "berth strip" if leg.kind == "berth" else "final approach (strips)"
            ax.add_patch(Polygon(lane.corners(), closed=True, fill=False, edgecolor="#1b9e77",
                                 linewidth=1.0, linestyle="-." if leg.kind == "berth" else "--",
                                 zorder=3, label=None if name in named else name))
            named.add(name)
    if len(front.waypoints):
        ax.plot(*front.waypoints.T, "o", color="#e7298a", markersize=6, zorder=6,
                label="waypoints")


def _draw_boat(ax: plt.Axes, pose, length: float, width: float, colour: str,
               fill: bool = False, **kw) -> None:
    ax.add_patch(Polygon(boat_outline(*pose, length, width), closed=True, fill=fill,
                         facecolor=colour if fill else "none", edgecolor=colour, **kw))


def _draw_trajectory(ax: plt.Axes, trajectory: Trajectory, length: float, width: float,
                     colour: str, label: str, every_s: float) -> None:
    ts, x, _, _ = trajectory.dense(8)
    # Broad and light: a sailed run drawn over it stays visible, and so does the plan.
    ax.plot(x[:, 0], x[:, 1], color=colour, linewidth=3.0, alpha=0.55,
            solid_capstyle="round", zorder=5, label=label)
    marks = np.arange(trajectory.t_start, trajectory.t_end, every_s)
    poses, _, _ = trajectory.sample(marks)
    for p in poses:
        _draw_boat(ax, p[:3], length, width, colour, linewidth=0.9, zorder=5, alpha=0.9)


def _draw_run(ax: plt.Axes, t: np.ndarray, states: np.ndarray, length: float, width: float,
              colour: str, label: str, every_s: float, outlines: bool = True,
              style: str = "-") -> None:
    ax.plot(states[:, 0], states[:, 1], color=colour, linewidth=1.0, linestyle=style,
            zorder=6, label=label)
    if outlines:
        for time_s in np.arange(t[0], t[-1], every_s):
            k = int(np.searchsorted(t, time_s))
            _draw_boat(ax, states[k, :3], length, width, colour, linewidth=0.8, zorder=5,
                       alpha=0.8)


def _frame_area(ax: plt.Axes, area, frame: LocalFrame | None = None) -> None:
    """The area's edge, the axes fitted to it at equal scale, labelled in the earth frame;
    with a geographic ``frame``, longitude and latitude on the top and right axes."""
    ax.add_patch(Rectangle((area.x_min, area.y_min), area.width, area.height, fill=False,
                           edgecolor="black", linewidth=1.2))
    pad = 0.02 * max(area.width, area.height)
    ax.set_xlim(area.x_min - pad, area.x_max + pad)
    ax.set_ylim(area.y_min - pad, area.y_max + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (east), m")
    ax.set_ylabel("y (north), m")
    if frame is not None:
        x_mid, y_mid = area.center

        def lon_of(x):
            return np.asarray(frame.to_geodetic(np.asarray(x, float),
                                                np.full(np.shape(x), y_mid))[1])

        def x_of(lon):
            lat_mid = float(frame.to_geodetic([x_mid], [y_mid])[0][0])
            return np.asarray(frame.to_local(np.full(np.shape(lon), lat_mid),
                                             np.asarray(lon, float))[0])

        def lat_of(y):
            return np.asarray(frame.to_geodetic(np.full(np.shape(y), x_mid),
                                                np.asarray(y, float))[0])

        def y_of(lat):
            lon_mid = float(frame.to_geodetic([x_mid], [y_mid])[1][0])
            return np.asarray(frame.to_local(np.asarray(lat, float),
                                             np.full(np.shape(lat), lon_mid))[1])

        top = ax.secondary_xaxis("top", functions=(lon_of, x_of))
        right = ax.secondary_yaxis("right", functions=(lat_of, y_of))
        for axis, name in ((top, "longitude, deg E"), (right, "latitude, deg N")):
            axis.set_xlabel(name, fontsize=8) if axis is top else axis.set_ylabel(name,
                                                                                   fontsize=8)
            axis.tick_params(labelsize=7)
            axis.ticklabel_format(useOffset=False, style="plain")


def _draw_flows(ax: plt.Axes, scenario: Scenario) -> None:
    """The current and the wind the plan allows for, as arrows in the map's lower left,
    their length in proportion (a current of 0.2 m/s a tenth of the map's size)."""
    area, env = scenario.area, scenario.environment
    size = max(area.width, area.height)
    base = np.array([area.x_min + 0.12 * size, area.y_min + 0.12 * size])  # arrows' middle
    for k, (vector, unit, scale, colour, name) in enumerate((
            (env.current, "m/s", 0.5, "#2c7fb8", "current"),
            (env.wind, "N", 0.02, "#7a0177", "wind"))):
        magnitude = math.hypot(*vector)
        if magnitude == 0.0:
            continue
        d = np.asarray(vector) / magnitude * min(0.15, max(0.04, scale * magnitude)) * size
        start = base + np.array([0.17 * size * k, 0.0]) - d / 2
        ax.annotate("", xy=start + d, xytext=start, zorder=8,
                    arrowprops={"arrowstyle": "-|>", "color": colour, "linewidth": 1.6})
        ax.plot([], [], color=colour, linewidth=1.6, marker=">",
                label=f"{name} {magnitude:.2g} {unit} (planned for)")


def map_figure(result: PlanResult, detail: str = "auto") -> plt.Figure:
    """The map: obstacles (grown outline dotted), corridors, RRT* tree and path, waypoints,
    start (red) and goal (black) boats, and the trajectory with a boat outline every few
    seconds; the current and wind as arrows; lat/lon beside x/y with an origin. With an
    experiment, the sailed run (blue, closed loop) and the open-loop replay (grey, dashed)
    are drawn over the planned one (broad, green), as in the paper's Figs. 6 and 8.

    ``detail``: ``full`` (all of it), ``plan`` (no RRT* tree and path), ``clean`` (neither
    search nor corridors: obstacles and trajectory), or ``auto``: ``full`` for a plan of up
    to :data:`DETAILED_UP_TO` segments, ``plan`` above (on a harbour-sized map the search
    buries the plan)."""
    if detail not in DETAILS:
        raise ValueError(f"detail {detail!r} is not one of {', '.join(DETAILS)}")
    s = result.scenario
    v = s.vessel
    # On a large map a true-size hull is a dot: outlines are enlarged to stay visible.
    enlarge = max(1.0, round(BOAT_SHARE * max(s.area.width, s.area.height) / v.length))
    v = replace(v, length=v.length * enlarge, width=v.width * enlarge)
    aspect = min(max(s.area.height / s.area.width, 0.5), 2.0)
    fig, ax = plt.subplots(figsize=(10.0, 7.5 * aspect))
    front = result.front
    if s.charts is not None:
        need = s.charts["draught"] + s.charts["under_keel_clearance"]
        draw_depths(ax, s.chart_depths, f"grey where < {need:g} m (draught + under-keel "
                    f"clearance, water level {s.charts['water_level']:g} m)")
    _draw_obstacles(ax, s, front)
    if s.charts is not None:
        draw_chart_obstacles(ax, [o.shape for o in s.obstacles
                                  if isinstance(o, ObstaclePolygon) and o.label == "chart"],
                             s.chart_land)
    if front is not None:
        if detail == "auto":
            detail = "full" if len(front.segments) <= DETAILED_UP_TO else "plan"
        _draw_front(ax, front, search=detail == "full", corridors=detail != "clean")
    if result.back is not None:
        traj = result.back.trajectory
        every = max(traj.duration / 25.0, 0.5)
        _draw_trajectory(ax, traj, v.length, v.width, PLANNED, "planned trajectory", every)
    if result.experiment is not None:
        e = result.experiment
        every = max((e.closed.t[-1] - e.closed.t[0]) / 25.0, 0.5)
        _draw_run(ax, e.open.t, e.open.state, v.length, v.width, "#737373",
                  "open-loop replay (simulated)", every, outlines=False, style="--")
        _draw_run(ax, e.closed.t, e.closed.state, v.length, v.width, SAILED,
                  f"sailed, closed loop ({e.boat.name} model)", every)
    size = "" if enlarge == 1 else f" (boats drawn {enlarge:g}x size)"
    _draw_boat(ax, (s.start.x, s.start.y, s.start.heading), v.length, v.width, "#d7191c",
               fill=True, zorder=7, label="start" + size)
    _draw_boat(ax, (s.goal.x, s.goal.y, s.goal.heading), v.length, v.width, "black",
               fill=True, zorder=7, label="goal")
    _draw_flows(ax, s)
    draw_traffic(ax, result)
    _frame_area(ax, s.area, s.origin)
    mode = result.mode
    if result.back is not None and result.back.fallback:
        mode = f"{result.back.mode}, after sequential failed"
    title = f"{s.name} - {result.objective} ({mode}, {result.model})"
    if result.verification is not None:
        ver = result.verification
        title += f"\ntotal {ver.total_time:.2f} s, {ver.avg_speed:.3f} m/s"
        if ver.min_hull_clearance is not None:
            title += f", hull clearance >= {ver.min_hull_clearance:.2f} m"
        if result.traffic is not None and result.traffic.min_clearance is not None:
            title += f", traffic >= {result.traffic.min_clearance:.2f} m"
    elif not result.ok:
        title += f"\n{result.status}"
    ax.set_title(title, fontsize=10)
    beside = 1.16 if s.origin is not None else 1.02  # clear of the latitude axis
    ax.legend(loc="upper left", bbox_to_anchor=(beside, 1.0), fontsize=8, framealpha=0.9)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    fig.tight_layout()
    return fig


def trials_figure(result: PlanResult) -> plt.Figure:
    """The Monte-Carlo trials: on the map, the envelope of the sailed hulls (every footprint
    of every trial, shaded) and paths, the planned trajectory, collided trials in red; beside
    it, every trial's cross-track error against time, with the margin the plan wanted."""
    s, e = result.scenario, result.experiment
    v = s.vessel
    aspect = min(max(s.area.height / s.area.width, 0.5), 2.0)
    fig, (ax, err) = plt.subplots(1, 2, figsize=(15.0, 6.5 * aspect),
                                  gridspec_kw={"width_ratios": [1.6, 1.0]})
    _draw_obstacles(ax, s, result.front)
    footprints = [hull_corners(run.path, v.length, v.width) for run in e.trials.runs]
    envelope = shapely.union_all(shapely.polygons(np.concatenate(footprints)))
    ax.add_patch(PathPatch(polygon_path(envelope), facecolor=SAILED, alpha=0.25,
                           edgecolor=SAILED, linewidth=0.5, zorder=4,
                           label="sailed hulls, every trial"))
    for i, run in enumerate(e.trials.runs):
        bad = run.unsafe is not None
        ax.plot(run.path[:, 0], run.path[:, 1], color="#d7191c" if bad else SAILED,
                linewidth=0.9 if bad else 0.4, alpha=0.9 if bad else 0.5, zorder=4,
                label=("collided" if bad else "sailed paths") if i == 0 or bad else None)
        err.plot(run.t, run.cross_track, color="#d7191c" if bad else SAILED,
                 linewidth=0.9 if bad else 0.6, alpha=0.9 if bad else 0.5)
    traj = result.back.trajectory
    _, x, _, _ = traj.dense(8)
    ax.plot(x[:, 0], x[:, 1], color=PLANNED, linewidth=1.2, zorder=5,
            label="planned trajectory")
    _frame_area(ax, s.area)
    d = e.trials.as_dict()
    cross, hull = d["max_cross_track_m"], d["min_hull_clearance_m"]
    least = "-" if hull["min"] is None else f"{hull['min']:.2f}"
    ax.set_title(f"{s.name} - {result.objective}: {d['runs']} Monte-Carlo trials (seed "
                 f"{e.trials.seed}), {d['collided']} collided\nmax cross-track p95 "
                 f"{cross['p95']:.2f} m, max {cross['max']:.2f} m; least hull clearance "
                 f"{least} m", fontsize=10)
    ax.legend(loc="best", fontsize=8, framealpha=0.9)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    margins = None if result.front is None else result.front.margins
    if margins is not None and margins.wanted:
        err.axhline(margins.wanted, color="#404040", linestyle="--", linewidth=0.8,
                    label=f"margin wanted, {margins.wanted:.2f} m")
        err.legend(fontsize=8, loc="upper right")
    err.set_xlabel("time, s")
    err.set_ylabel("cross-track error, m")
    err.set_title("every trial's distance from the planned path", fontsize=10)
    err.grid(True, linewidth=0.3, alpha=0.5)
    fig.tight_layout()
    return fig
