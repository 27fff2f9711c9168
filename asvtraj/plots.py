"""The figures, in the spirit of the paper's Figs. 3, 6 and 8: ``map.png`` and ``states.png``.

Matplotlib with the Agg backend (no screen needed); the figures only read results.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle, FancyBboxPatch, PathPatch, Polygon, Rectangle  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402

from asvtraj.geometry import Cuboid, hull_corners  # noqa: E402
from asvtraj.geometry import Polygon as ObstaclePolygon  # noqa: E402
from asvtraj.margins import grow  # noqa: E402
from asvtraj.pipeline import FrontEnd, PlanResult  # noqa: E402
from asvtraj.scenario import Scenario  # noqa: E402
from asvtraj.trajectory import Trajectory  # noqa: E402

SEGMENT_COLOURS = plt.get_cmap("tab10").colors
BOAT_SHARE = 0.012  # boat outlines are drawn at least this share of the map's size long
MIN_HEADING_SPAN_DEG = 10.0  # the heading axis spans at least this much
PLANNED = "#1a9850"  # green: the expected trajectory, as in the paper
SAILED = "#2166ac"  # blue: the sailed (simulated) one


def boat_outline(x: float, y: float, psi: float, length: float, width: float) -> np.ndarray:
    """(5, 2) outline of a boat with a pointed bow, for drawing."""
    hx, hy = length / 2.0, width / 2.0
    local = np.array([[hx, 0.0], [0.45 * hx, hy], [-hx, hy], [-hx, -hy], [0.45 * hx, -hy]])
    c, s = math.cos(psi), math.sin(psi)
    return np.array([x, y]) + local @ np.array([[c, s], [-s, c]])


def _draw_obstacles(ax: plt.Axes, scenario: Scenario, front: FrontEnd | None) -> None:
    """The obstacles, and (with ``front``) dotted, the region the planner keeps its centre
    out of: each obstacle grown by its margin (asvtraj.margins), then by the safety radius."""
    margins = front.margins if front is not None and front.margins is not None else None
    for i, o in enumerate(scenario.obstacles):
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
                                       zorder=2)
                t = matplotlib.transforms.Affine2D().rotate(o.yaw).translate(*o.center)
                patch.set_transform(t + ax.transData)
                ax.add_patch(patch)
        elif isinstance(o, ObstaclePolygon):
            ax.add_patch(PathPatch(_polygon_path(o.shape), facecolor="#8c8c8c",
                                   edgecolor="#404040", zorder=3))
            if grown:
                ax.add_patch(PathPatch(_polygon_path(outline.shape.buffer(grown)), fill=False,
                                       edgecolor="#808080", linestyle=":", linewidth=0.8,
                                       zorder=2))
        else:
            ax.add_patch(Circle(o.center, o.radius, facecolor="#8c8c8c", edgecolor="#404040",
                                zorder=3))
            if grown:
                ax.add_patch(Circle(o.center, outline.radius + grown, fill=False,
                                    edgecolor="#808080", linestyle=":", linewidth=0.8,
                                    zorder=2))


def _polygon_path(shape) -> MplPath:
    """A matplotlib path of a shapely (Multi)Polygon, holes and all."""
    vertices, codes = [], []
    for poly in getattr(shape, "geoms", [shape]):
        for ring in (poly.exterior, *poly.interiors):
            xy = np.asarray(ring.coords)
            vertices.extend(xy)
            codes.extend([MplPath.MOVETO] + [MplPath.LINETO] * (len(xy) - 2)
                         + [MplPath.CLOSEPOLY])
    return MplPath(np.asarray(vertices), codes)


TREE_EDGES_DRAWN = 3000  # a larger tree is thinned to about this many edges
CORRIDORS_FILLED = 40  # with more corridors than this, only their outlines are drawn


def _draw_front(ax: plt.Axes, front: FrontEnd) -> None:
    if front.rrt is not None and len(front.rrt.nodes) > 1:
        edges = front.rrt.edges
        step = max(1, math.ceil(len(edges) / TREE_EDGES_DRAWN))
        label = "RRT* tree" if step == 1 else f"RRT* tree (every {step}th edge)"
        ax.add_collection(LineCollection(edges[::step], colors="#b0b0b0", linewidths=0.3,
                                         alpha=0.6 if step == 1 else 0.35, zorder=1,
                                         label=label))
        ax.plot(*front.rrt.path.T, color="#7f3b08", linewidth=1.0, linestyle="--", zorder=4,
                label="RRT* path")
    many = len(front.corridors) > CORRIDORS_FILLED  # then outlines only, or they drown the map
    for i, box in enumerate(front.corridors):
        colour = SEGMENT_COLOURS[i % len(SEGMENT_COLOURS)]
        ax.add_patch(Rectangle((box.x_min, box.y_min), box.width, box.height,
                               facecolor="none" if many else colour, alpha=0.3 if many else 0.10,
                               edgecolor=colour, linewidth=0.4 if many else 0.8, zorder=1,
                               label="sailing corridors" if i == 0 else None))
    lanes = [b.lane for b in (front.departure, front.arrival) if b is not None and b.lane]
    for i, lane in enumerate(lanes):
        ax.add_patch(Polygon(lane.corners(), closed=True, fill=False, edgecolor="#1b9e77",
                             linewidth=1.0, linestyle="-.", zorder=3,
                             label="berth strip" if i == 0 else None))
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
    ax.plot(x[:, 0], x[:, 1], color=colour, linewidth=1.6, zorder=5, label=label)
    marks = np.arange(trajectory.t_start, trajectory.t_end, every_s)
    poses, _, _ = trajectory.sample(marks)
    for p in poses:
        _draw_boat(ax, p[:3], length, width, colour, linewidth=0.9, zorder=5, alpha=0.9)


def _draw_run(ax: plt.Axes, t: np.ndarray, states: np.ndarray, length: float, width: float,
              colour: str, label: str, every_s: float, outlines: bool = True,
              style: str = "-") -> None:
    ax.plot(states[:, 0], states[:, 1], color=colour, linewidth=1.3, linestyle=style,
            zorder=5, label=label)
    if outlines:
        for time_s in np.arange(t[0], t[-1], every_s):
            k = int(np.searchsorted(t, time_s))
            _draw_boat(ax, states[k, :3], length, width, colour, linewidth=0.8, zorder=5,
                       alpha=0.8)


def _frame_area(ax: plt.Axes, area) -> None:
    """The area's edge, the axes fitted to it at equal scale, labelled in the earth frame."""
    ax.add_patch(Rectangle((area.x_min, area.y_min), area.width, area.height, fill=False,
                           edgecolor="black", linewidth=1.2))
    pad = 0.02 * max(area.width, area.height)
    ax.set_xlim(area.x_min - pad, area.x_max + pad)
    ax.set_ylim(area.y_min - pad, area.y_max + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (east), m")
    ax.set_ylabel("y (north), m")


def map_figure(result: PlanResult) -> plt.Figure:
    """The map: obstacles (grown outline dotted), corridors, RRT* tree and path, waypoints,
    start (red) and goal (black) boats, and the trajectory with a boat outline every few
    seconds. With an experiment, the sailed run (blue, closed loop) and the open-loop replay
    (grey, dashed) are drawn beside the planned one (green), as in the paper's Figs. 6 and 8."""
    s = result.scenario
    v = s.vessel
    # On a large map a true-size hull is a dot: outlines are enlarged to stay visible.
    enlarge = max(1.0, round(BOAT_SHARE * max(s.area.width, s.area.height) / v.length))
    v = replace(v, length=v.length * enlarge, width=v.width * enlarge)
    aspect = min(max(s.area.height / s.area.width, 0.5), 2.0)
    fig, ax = plt.subplots(figsize=(10.0, 7.5 * aspect))
    front = result.front
    _draw_obstacles(ax, s, front)
    if front is not None:
        _draw_front(ax, front)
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
    _frame_area(ax, s.area)
    mode = result.mode
    if result.back is not None and result.back.fallback:
        mode = f"{result.back.mode}, after sequential failed"
    title = f"{s.name} - {result.objective} ({mode}, {result.model})"
    if result.verification is not None:
        ver = result.verification
        title += f"\ntotal {ver.total_time:.2f} s, {ver.avg_speed:.3f} m/s"
        if ver.min_hull_clearance is not None:
            title += f", hull clearance >= {ver.min_hull_clearance:.2f} m"
    elif not result.ok:
        title += f"\n{result.status}"
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, framealpha=0.9)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    fig.tight_layout()
    return fig


def states_figure(result: PlanResult) -> plt.Figure:
    """psi; u, v, r; accelerations; tau_u, tau_r; F1, F2 against time, with segment boundaries
    (dotted) and bounds (dashed)."""
    s = result.scenario
    traj = result.back.trajectory
    lim, v = s.limits, s.vessel
    t, x, F, tau = traj.dense(8)  # noqa: N806
    seg, tk, xk, Fk, xdot, tauk = traj.knots()  # noqa: N806
    fig, axes = plt.subplots(5, 1, figsize=(8.5, 11.0), sharex=True)
    ax = axes[0]
    heading = np.degrees(x[:, 2])
    ax.plot(t, heading, color="#762a83")
    ax.set_ylabel("heading psi, deg")
    ax.ticklabel_format(axis="y", useOffset=False)  # no "+1e-13" that makes noise look big
    middle, span = 0.5 * (heading.max() + heading.min()), heading.max() - heading.min()
    if span < MIN_HEADING_SPAN_DEG:
        ax.set_ylim(middle - MIN_HEADING_SPAN_DEG / 2, middle + MIN_HEADING_SPAN_DEG / 2)
    ax = axes[1]
    ax.plot(t, x[:, 3], label="u (surge)")
    ax.plot(t, x[:, 4], label="v (sway)")
    for bound in (*lim.surge, *lim.sway):
        ax.axhline(bound, color="grey", linestyle="--", linewidth=0.7)
    ax.set_ylabel("velocity, m/s")
    twin = ax.twinx()
    twin.plot(t, np.degrees(x[:, 5]), color="#d95f02", label="r (yaw rate)")
    twin.set_ylabel("r, deg/s", color="#d95f02")
    for bound in lim.yaw_rate:
        twin.axhline(math.degrees(bound), color="#d95f02", linestyle="--", linewidth=0.6,
                     alpha=0.6)
    lines = ax.get_lines()[:2] + twin.get_lines()[:1]
    ax.legend(lines, [ln.get_label() for ln in lines], fontsize=7, loc="upper right")
    ax = axes[2]
    ax.plot(tk, xdot[:, 3], label="u_dot, m/s^2")
    ax.plot(tk, xdot[:, 4], label="v_dot, m/s^2")
    ax.plot(tk, np.degrees(xdot[:, 5]) / 10.0, label="r_dot / 10, deg/s^2")
    ax.set_ylabel("acceleration")
    ax.legend(fontsize=7, loc="upper right")
    ax = axes[3]
    ax.plot(t, tau[:, 0], label="tau_u, N")
    ax.plot(t, tau[:, 1], label="tau_r, N m")
    ax.set_ylabel("control input")
    ax.legend(fontsize=7, loc="upper right")
    ax = axes[4]
    ax.plot(t, F[:, 0], label="F1 (starboard)")
    ax.plot(t, F[:, 1], label="F2 (port)")
    for bound in (v.thrust_min, v.thrust_max):
        ax.axhline(bound, color="grey", linestyle="--", linewidth=0.7)
    ax.set_ylabel("thrust, N")
    ax.set_xlabel("time, s")
    ax.legend(fontsize=7, loc="upper right")
    boundaries = [sg.t[0] for sg in traj.segments[1:]]
    for a in axes:  # one collection per axis, not a line per boundary: many segments draw fast
        a.vlines(boundaries, 0.0, 1.0, transform=a.get_xaxis_transform(), colors="black",
                 linestyles=":", linewidth=0.8)
        a.grid(True, linewidth=0.3, alpha=0.5)
    axes[0].set_title(f"{s.name} - {result.objective}: states and inputs "
                      f"({len(traj.segments)} segments, dotted lines)", fontsize=10)
    fig.tight_layout()
    return fig


def save(fig: plt.Figure, path: Path, dpi: int = 110) -> None:
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def bar_chart(entries: list[dict], title: str) -> plt.Figure:
    """The comparison chart: one bar per run (or per scenario across seeds: the mean, with
    the standard deviation as an error bar) for each headline metric; quoted rows hatched;
    failed runs named in place of their bars."""
    metrics = (("avg_speed", "average speed, m/s"),
               ("min_obstacle_distance", "min obstacle distance, m"),
               ("min_hull_clearance", "min hull clearance, m"),
               ("avg_control_input", "average control input"), ("total_time", "total time, s"))
    labels = [e["label"] for e in entries]
    fig, axes = plt.subplots(1, len(metrics), figsize=(17.0, 0.45 * len(entries) + 2.2),
                             sharey=True)
    y = np.arange(len(entries))
    colours = {"min_control": "#1a9850", "min_acceleration": "#2166ac"}
    for ax, (key, name) in zip(axes, metrics, strict=True):
        for i, entry in enumerate(entries):
            value = entry.get(key)
            if entry.get("failed"):
                ax.text(0.0, i, f" {entry['failed']}", va="center", fontsize=7,
                        color="#b2182b")
                continue
            if value is None:
                continue
            colour = "#bdbdbd" if entry.get("quoted") else colours.get(entry.get("objective"),
                                                                       "#737373")
            sd = entry.get(key + "_sd")
            ax.barh(i, float(value), color=colour, hatch="//" if entry.get("quoted") else None,
                    edgecolor="black", linewidth=0.4, xerr=sd, capsize=2 if sd else 0)
            text = f" {float(value):.3g}" + (f" ± {sd:.2g}" if sd else "")
            ax.text(float(value) + (sd or 0.0), i, text, va="center", fontsize=7)
        ax.set_title(name, fontsize=9)
        ax.grid(True, axis="x", linewidth=0.3, alpha=0.5)
        ax.margins(x=0.3)
    axes[0].set_yticks(y, labels, fontsize=7)
    axes[0].invert_yaxis()
    shown = {e.get("objective") for e in entries if not e.get("quoted")}
    handles, names = [], []
    if any(e.get("quoted") for e in entries):
        handles.append(Rectangle((0, 0), 1, 1, facecolor="#bdbdbd", hatch="//",
                                 edgecolor="black"))
        names.append("quoted from the papers")
    for objective, colour in colours.items():
        if objective in shown:
            handles.append(Rectangle((0, 0), 1, 1, facecolor=colour))
            names.append(objective)
    if handles:
        axes[-1].legend(handles, names, fontsize=7, loc="lower right")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def tracking_figure(result: PlanResult) -> plt.Figure:
    """Errors of the simulated runs against time: distance to the planned path (cross-track),
    to the plan's position at the same time, heading error, and the thrusts commanded."""
    e = result.experiment
    fig, axes = plt.subplots(4, 1, figsize=(8.5, 9.5), sharex=True)
    for run, colour, label in ((e.closed, SAILED, "closed loop"),
                               (e.open, "#737373", "open-loop replay")):
        axes[0].plot(run.t, run.cross_track, color=colour, label=label)
        axes[1].plot(run.t, run.tracking_error, color=colour, label=label)
        axes[2].plot(run.t, np.degrees(run.heading_error), color=colour, label=label)
    axes[3].plot(e.closed.t, e.closed.thrust[:, 0], color=SAILED, label="F1 sailed")
    axes[3].plot(e.closed.t, e.closed.thrust[:, 1], color="#67a9cf", label="F2 sailed")
    _, planned_f, _ = result.back.trajectory.sample(np.clip(e.closed.t,
                                                            result.back.trajectory.t_start,
                                                            result.back.trajectory.t_end))
    axes[3].plot(e.closed.t, planned_f[:, 0], color=PLANNED, linestyle="--", linewidth=0.8,
                 label="F1 planned")
    axes[3].plot(e.closed.t, planned_f[:, 1], color="#a6d96a", linestyle="--", linewidth=0.8,
                 label="F2 planned")
    names = ("cross-track error, m", "error to the planned position, m",
             "heading error, deg", "thrust, N")
    for ax, name in zip(axes, names, strict=True):
        ax.set_ylabel(name, fontsize=8)
        ax.grid(True, linewidth=0.3, alpha=0.5)
        ax.legend(fontsize=7, loc="upper right")
    axes[0].set_yscale("symlog", linthresh=0.01)
    axes[1].set_yscale("symlog", linthresh=0.01)
    axes[-1].set_xlabel("time, s")
    m = e.closed.metrics
    env = e.boat.current
    axes[0].set_title(f"{result.scenario.name} - {result.objective}: tracking on the "
                      f"{e.boat.name} model, current ({env[0]:.2f}, {env[1]:.2f}) m/s\n"
                      f"closed loop: max cross-track {m['max_cross_track']:.3f} m, final "
                      f"error {m['final_position_error']:.3f} m; open loop: max "
                      f"{e.open.metrics['max_cross_track']:.2f} m", fontsize=9)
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
    ax.add_patch(PathPatch(_polygon_path(envelope), facecolor=SAILED, alpha=0.25,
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
