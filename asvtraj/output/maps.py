"""``map.png``, in the spirit of the paper's Figs. 3, 6 and 8: the obstacles and charts, the
front-end's search and corridors, the trajectory, the sailed runs, the other vessels. It only
reads results.

A map is a list of **layers** (:data:`MAP_LAYERS`): functions ``layer(ax, view)`` that each
draw one kind of thing from the run (:class:`MapView`), give the artist that stands for it a
label, and ask for any text they want on the map through ``view.labels`` (placed at the end
so that none overlaps another, :mod:`asvtraj.output.labels`). The legend is built from what
was drawn (:func:`asvtraj.output.style.drawn_entries`): a layer that draws nothing adds no
entry. Adding something to the map is one function and its place in the list; the
charts' layers are :mod:`asvtraj.output.chart_preview`'s, the other vessels'
:mod:`asvtraj.output.traffic_plots`', and ``trials.png`` and the animation
(:mod:`asvtraj.output.trials_plots`, :mod:`asvtraj.output.animation`) draw their own lists of
the same layers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import matplotlib.transforms
import numpy as np
import shapely
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch, PathPatch, Polygon

from asvtraj.geometry.obstacles import Cuboid
from asvtraj.geometry.obstacles import Polygon as ObstaclePolygon
from asvtraj.geometry.shapes import Box
from asvtraj.output import traffic_plots as tp
from asvtraj.output.chart_preview import (
    chart_features,
    depth_areas,
    depth_bar,
    uncharted_water,
)
from asvtraj.output.labels import LabelBoard
from asvtraj.output.style import (
    CORRIDOR,
    GOAL,
    OBSTACLE,
    OBSTACLE_EDGE,
    OPEN_LOOP,
    PLANNED,
    SAILED,
    START,
    box_size,
    casing,
    credit,
    drawn_entries,
    fit_to_aspect,
    frame_area,
    freeze_layout,
    legend_below,
    plt,
    polygon_path,
    styled,
)
from asvtraj.pipeline import PlanResult
from asvtraj.world.margins import grow

BOAT_SHARE = 0.012  # boat outlines are drawn at least this share of the map's size long
TREE_EDGES_DRAWN = 3000  # a larger tree is thinned to about this many edges
DETAILED_UP_TO = 40  # segments: a plan with more is drawn without its search (detail "auto")
DETAILS = ("auto", "full", "plan", "clean")  # what map.png shows, see map_figure
MAP_LONG_SIDE_IN = 6.6  # the map's longer side, inches


@dataclass(frozen=True)
class MapView:
    """What every layer reads: the run, what to show (``detail``: full, plan or clean), how
    many times their size own ship's outlines are drawn, and the labels asked for."""

    result: PlanResult
    detail: str = "full"
    enlarge: float = 1.0
    labels: LabelBoard = field(default_factory=LabelBoard)

    @property
    def scenario(self):  # noqa: ANN201 (asvtraj.scenario.records.Scenario)
        return self.result.scenario

    @property
    def boat(self) -> tuple[float, float]:
        """Own ship's outline as drawn: (length, width), m."""
        v = self.scenario.vessel
        return v.length * self.enlarge, v.width * self.enlarge

    @property
    def end_s(self) -> float:
        """The plan's end, s (a minute without a plan)."""
        ver = self.result.verification
        return ver.total_time if ver is not None else 60.0


Layer = Callable[[plt.Axes, MapView], None]


def boat_outline(x: float, y: float, psi: float, length: float, width: float) -> np.ndarray:
    """(5, 2) outline of a boat with a pointed bow, for drawing."""
    hx, hy = length / 2.0, width / 2.0
    local = np.array([[hx, 0.0], [0.45 * hx, hy], [-hx, hy], [-hx, -hy], [0.45 * hx, -hy]])
    c, s = math.cos(psi), math.sin(psi)
    return np.array([x, y]) + local @ np.array([[c, s], [-s, c]])


def enlargement(scenario) -> float:  # noqa: ANN001
    """How many times its size own ship is drawn: on a large map a true-size hull is a dot."""
    area = scenario.area
    return max(1.0, round(BOAT_SHARE * max(area.width, area.height) / scenario.vessel.length))


# --- the layers -----------------------------------------------------------------------------

def obstacles(ax: plt.Axes, view: MapView) -> None:
    """The obstacles, and (with a front-end) dotted, the region the planner keeps its centre
    out of: each obstacle grown by its margin (asvtraj.world.margins), then by the safety
    radius. Charted ones are drawn as a chart does (:func:`chart_features`)."""
    s, front = view.scenario, view.result.front
    margins = front.margins if front is not None else None
    grown = None if front is None else front.safety_radius
    label = "kept out of by the centre: margin + hull's disc"
    grey = {"facecolor": OBSTACLE, "edgecolor": OBSTACLE_EDGE, "zorder": 3, "linewidth": 0.6}
    dotted = {"fill": False, "edgecolor": "#707070", "linestyle": ":", "linewidth": 0.8,
              "zorder": 2}
    for i, o in enumerate(s.obstacles):
        extra = margins.obstacles[i] if margins is not None and margins.adaptive else 0.0
        outline = grow(o, extra) if margins is not None else o
        charted = isinstance(o, ObstaclePolygon) and o.label == "chart"
        halo = None
        if isinstance(o, Cuboid):
            ax.add_patch(Polygon(o.corners, closed=True, **grey))
            if grown:  # the grown rectangle: a rounded box, in the obstacle's own frame
                sx, sy = outline.size
                halo = FancyBboxPatch((-sx / 2, -sy / 2), sx, sy, boxstyle=f"round,pad={grown}",
                                      **dotted)
                halo.set_transform(matplotlib.transforms.Affine2D().rotate(o.yaw)
                                   .translate(*o.center) + ax.transData)
        elif o.disc is not None:
            (centre, radius), (_, grown_radius) = o.disc, outline.disc or o.disc
            ax.add_patch(Circle(centre, radius, **grey))
            if grown:
                halo = Circle(centre, grown_radius + grown, **dotted)
        else:  # a polygon, or a shape of a user's own: its footprint
            if not charted:
                ax.add_patch(PathPatch(polygon_path(o.footprint()), **grey))
            if grown:
                halo = PathPatch(polygon_path(outline.footprint().buffer(grown)), **dotted)
        if halo is not None:
            halo.set_label(label)
            label = "_"  # the first outline carries the legend entry
            ax.add_patch(halo)


def search(ax: plt.Axes, view: MapView) -> None:
    """With ``detail`` full: the RRT* tree (thinned past :data:`TREE_EDGES_DRAWN` edges) and
    its path; a tree that is only its path is not drawn twice."""
    front = view.result.front
    if view.detail != "full" or front is None or front.rrt is None or \
            len(front.rrt.nodes) < 2:
        return
    edges, path = front.rrt.edges, front.rrt.path
    if len(edges) >= len(path):
        step = max(1, math.ceil(len(edges) / TREE_EDGES_DRAWN))
        label = "RRT* tree" if step == 1 else f"RRT* tree (every {step}th edge)"
        ax.add_collection(LineCollection(edges[::step], colors="#a0a0a0", linewidths=0.3,
                                         alpha=0.6 if step == 1 else 0.35, zorder=1,
                                         label=label))
    ax.plot(*path.T, color="#8c510a", linewidth=0.9, linestyle="--", zorder=4,
            label="RRT* path")


def corridors(ax: plt.Axes, view: MapView) -> None:
    """Unless ``detail`` is clean: the sailing corridors as the water they cover together
    (one outline, one colour, the legend's: a chain of boxes drawn one by one was a
    rainbow, and hundreds of them a solid mass), faintly filled where no chart is under."""
    front = view.result.front
    if view.detail == "clean" or front is None or not front.corridors:
        return
    covered = corridor_union(front.corridors)
    n = len(front.corridors)
    if view.scenario.charts is None:  # a faint fill; never over a chart's depth colours
        ax.add_patch(PathPatch(polygon_path(covered), facecolor=CORRIDOR, alpha=0.08,
                               edgecolor="none", zorder=1))
    ax.add_patch(PathPatch(polygon_path(covered), fill=False, edgecolor=CORRIDOR,
                           linewidth=0.9, zorder=1.1,
                           label=f"sailing corridors ({n} box{'es' if n > 1 else ''}, "
                           "together)"))


def corridor_union(boxes: Sequence[Box]) -> shapely.Geometry:
    """The water the corridor ``boxes`` cover together."""
    return shapely.union_all([shapely.box(b.x_min, b.y_min, b.x_max, b.y_max) for b in boxes])


def berth_lanes(ax: plt.Axes, view: MapView) -> None:
    """Unless ``detail`` is clean: the straight strips of a berth departure or arrival, where
    they are large enough to see beside the boats."""
    front = view.result.front
    if view.detail == "clean" or front is None:
        return
    seen = 2.0 * view.boat[0]
    named: set[str] = set()
    for leg in (front.departure, front.arrival):
        for lane in () if leg is None else leg.lanes:
            corners = np.asarray(lane.corners())
            if np.ptp(corners, axis=0).max() < seen:
                continue  # hidden under the start or goal boat: not drawn, not listed
            name = "berth strip" if leg.kind == "berth" else "final approach (strips)"
            ax.add_patch(Polygon(corners, closed=True, fill=False, edgecolor="#1b7837",
                                 linewidth=1.0, linestyle="-." if leg.kind == "berth" else "--",
                                 zorder=4.5, label="_" if name in named else name))
            named.add(name)


def waypoints(ax: plt.Axes, view: MapView) -> None:
    """Unless ``detail`` is clean: the given waypoints, or the route's vertices (where the
    front-end turned; the corridors are built round its legs)."""
    s, front = view.scenario, view.result.front
    if view.detail == "clean" or front is None or not len(front.waypoints):
        return
    given = s.waypoints is not None
    ax.plot(*front.waypoints.T, "o", markersize=4.5 if given else 3.5,
            markerfacecolor="white", markeredgecolor="#c51b7d", markeredgewidth=1.2, zorder=7,
            linestyle="none", label="given waypoints" if given else "route vertices "
            "(front-end)")


def planned_track(ax: plt.Axes, view: MapView) -> None:
    """The planned trajectory, broad and light, cased in white (it reads on deep water);
    a sailed run drawn over it stays visible, and so does the plan."""
    back = view.result.back
    if back is None:
        return
    _, x, _, _ = back.trajectory.dense(8)
    ax.plot(x[:, 0], x[:, 1], color=PLANNED, linewidth=2.6, alpha=0.9, solid_capstyle="round",
            zorder=5, path_effects=casing(2.6),
            label="planned trajectory" if view.result.ok else "rejected trajectory")


def planned_boats(ax: plt.Axes, view: MapView) -> None:
    """Own ship's outline along the plan, about 25 of them (at least every 0.5 s)."""
    back = view.result.back
    if back is None:
        return
    traj = back.trajectory
    every = max(traj.duration / 25.0, 0.5)
    poses, _, _ = traj.sample(np.arange(traj.t_start, traj.t_end, every))
    _boats(ax, poses[:, :3], view.boat, PLANNED, zorder=5.5)


def _boats(ax: plt.Axes, poses: np.ndarray, size: tuple[float, float], colour: str,
           zorder: float, **kw: object) -> None:
    outlines = [boat_outline(*p, *size) for p in poses]
    ax.add_collection(PolyCollection(outlines, facecolors="none", edgecolors=colour,
                                     linewidths=0.8, zorder=zorder, **kw))


def sailed_runs(ax: plt.Axes, view: MapView) -> None:
    """With an experiment: the open-loop replay (grey, dashed) and the closed-loop run
    (blue, with outlines) over the plan, as in the paper's Figs. 6 and 8."""
    e = view.result.experiment
    if e is None:
        return
    ax.plot(e.open.state[:, 0], e.open.state[:, 1], color=OPEN_LOOP, linewidth=1.0,
            linestyle="--", zorder=6, label="open-loop replay (simulated)")
    ax.plot(e.closed.state[:, 0], e.closed.state[:, 1], color=SAILED, linewidth=1.0,
            zorder=6, path_effects=casing(1.0),
            label=f"sailed, closed loop ({e.boat.name} model)")
    t = e.closed.t
    every = max((t[-1] - t[0]) / 25.0, 0.5)
    k = np.searchsorted(t, np.arange(t[0], t[-1], every))
    _boats(ax, e.closed.state[k, :3], view.boat, SAILED, zorder=5.6, alpha=0.8)


def replanned(ax: plt.Axes, view: MapView) -> None:
    """After ``simulate --replan``: each plan as re-made (thin, faint), from when the boat
    began to follow it; the sailed path is :func:`sailed_runs`'."""
    e = view.result.experiment
    if e is None or len(e.plans) < 2:
        return
    label = f"the plan as re-made ({len(e.plans) - 1} times)"
    for plan, t0 in zip(e.plans[1:], e.plans_from_s[1:], strict=True):
        if t0 >= plan.t_end:
            continue
        t = np.linspace(max(t0, plan.t_start), plan.t_end, 120)
        x, _, _ = plan.sample(t)
        ax.plot(x[:, 0], x[:, 1], color=PLANNED, linewidth=0.6, alpha=0.35, zorder=5.2,
                label=label)
        label = "_"  # one legend entry


def endpoints(ax: plt.Axes, view: MapView) -> None:
    """Start (vermilion) and goal (black) boats, filled; the legend says how much larger
    than life boats are drawn."""
    s = view.scenario
    size = "" if view.enlarge == 1 else f" (boats drawn {view.enlarge:g}x size)"
    for pose, colour, name in ((s.start, START, "start" + size), (s.goal, GOAL, "goal")):
        ax.add_patch(Polygon(boat_outline(pose.x, pose.y, pose.heading, *view.boat),
                             closed=True, facecolor=colour, edgecolor=colour, zorder=7,
                             label=name))


def flows(ax: plt.Axes, view: MapView) -> None:
    """The current and the wind the plan allows for, as arrows in the map's lower left,
    their length in proportion (a current of 0.2 m/s a tenth of the map's size)."""
    area, env = view.scenario.area, view.scenario.environment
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
        ax.add_patch(FancyArrowPatch(tuple(start), tuple(start + d), arrowstyle="-|>",
                                     mutation_scale=12, color=colour, linewidth=1.6, zorder=8,
                                     label=f"{name} {magnitude:.2g} {unit} (planned for)"))


MAP_LAYERS: tuple[Layer, ...] = (
    uncharted_water, depth_areas, depth_bar, obstacles, chart_features, tp.fairways, search,
    corridors, berth_lanes, planned_track, planned_boats, replanned, sailed_runs, waypoints,
    endpoints, flows,
    tp.traffic_tracks, tp.traffic_at_departure, tp.time_ticks, tp.closest_approaches,
    tp.blocked)


# --- the figure -----------------------------------------------------------------------------

def _title(result: PlanResult) -> str:
    s = result.scenario
    mode = result.mode
    if result.back is not None and result.back.fallback:
        mode = f"{result.back.mode}, after sequential failed"
    title = f"{s.name} - {result.objective} ({mode}, {result.model})"
    ver = result.verification
    if ver is not None:
        title += f"\ntotal {ver.total_time:.2f} s, {ver.avg_speed:.3f} m/s"
        if ver.min_hull_clearance is not None:
            title += f", hull clearance >= {ver.min_hull_clearance:.2f} m"
        if result.traffic is not None and result.traffic.min_clearance is not None:
            title += f", traffic >= {result.traffic.min_clearance:.2f} m"
    if not result.ok:
        title += f"\n{result.status}"
    return title


def finish_map(fig: plt.Figure, ax: plt.Axes, credits: Sequence[str],
               labels: LabelBoard | None = None, columns: int = 3,
               long_side_in: float = MAP_LONG_SIDE_IN) -> None:
    """The common end of every map: the credit line, the legend of what was drawn under the
    axes (as many columns as fit the map's width and its labels), the figure sized to hold
    the map ``long_side_in`` on its longer side, the layout frozen and the labels placed."""
    width_in = box_size(ax, long_side_in)[0]
    credit(ax, credits, width_in)
    handles, names = drawn_entries([ax])
    renderer = fig.canvas.get_renderer()
    room = (width_in + 1.0) * fig.dpi  # the figure is at least the map and its labels wide
    for n in range(min(columns, max(1, len(names))), 0, -1):
        legend = legend_below(fig, handles, names, n)  # (its width is its own, layout or not)
        if legend is None or n == 1 or legend.get_window_extent(renderer).width <= room:
            break
        legend.remove()
    fit_to_aspect(fig, ax, long_side_in)
    freeze_layout(fig)
    if labels is not None:
        labels.place(ax)


@styled
def map_figure(result: PlanResult, detail: str = "auto",
               layers: Sequence[Layer] = MAP_LAYERS) -> plt.Figure:
    """The map: each of ``layers`` drawn in turn (:data:`MAP_LAYERS`: depths, obstacles with
    their grown outline dotted, the RRT* tree and path, corridors, the trajectory with a boat
    outline every few seconds, the sailed runs, start (vermilion) and goal (black), current
    and wind, the other vessels), lat/lon beside x/y with an origin, the data's credit.

    ``detail``: ``full`` (all of it), ``plan`` (no RRT* tree and path), ``clean`` (neither
    search nor corridors: obstacles and trajectory), or ``auto``: ``full`` for a plan of up
    to :data:`DETAILED_UP_TO` segments, ``plan`` above (on a harbour-sized map the search
    buries the plan)."""
    if detail not in DETAILS:
        raise ValueError(f"detail {detail!r} is not one of {', '.join(DETAILS)}")
    s = result.scenario
    if detail == "auto":
        many = result.front is not None and len(result.front.segments) > DETAILED_UP_TO
        detail = "plan" if many else "full"
    view = MapView(result, detail, enlargement(s))
    fig = plt.figure(layout="constrained")
    ax = fig.add_subplot()
    for layer in layers:
        layer(ax, view)
    frame_area(ax, s.area, s.origin)
    ax.set_title(_title(result))
    finish_map(fig, ax, s.attribution, view.labels)
    return fig
