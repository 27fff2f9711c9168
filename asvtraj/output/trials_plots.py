"""``trials.png``: the Monte-Carlo trials in plan view (the envelope of every trial's sailed
hulls, their paths, collided ones in red, and with traffic where each trial came closest to
a vessel), over the same layers as ``map.png`` (:mod:`asvtraj.output.maps`), and every
trial's cross-track error against time under it.
"""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import PathPatch

from asvtraj.geometry.hull import hull_corners
from asvtraj.output import traffic_plots as tp
from asvtraj.output.chart_preview import chart_features, depth_areas, uncharted_water
from asvtraj.output.maps import (
    MAP_LONG_SIDE_IN,
    Layer,
    MapView,
    finish_map,
    obstacles,
)
from asvtraj.output.style import (
    PLANNED,
    SAILED,
    START,
    casing,
    frame_area,
    polygon_path,
    styled,
)
from asvtraj.pipeline import PlanResult
from asvtraj.simulate.trials import Trials


def _trials(result: PlanResult) -> Trials:
    """The plan's Monte-Carlo trials (the figure is drawn only where there are some)."""
    e = result.experiment
    if e is None or e.trials is None:
        raise ValueError("trials.png needs a plan simulated with trials (plan --trials N)")
    return e.trials


def trial_envelope(ax: Axes, view: MapView) -> None:
    """Every trial's sailed hulls (every footprint of every trial, shaded) and paths,
    collided trials in red."""
    s, trials = view.scenario, _trials(view.result)
    v = s.vessel
    footprints = [hull_corners(run.path, v.length, v.width) for run in trials.runs]
    envelope = shapely.union_all(shapely.polygons(np.concatenate(footprints)))
    ax.add_patch(PathPatch(polygon_path(envelope), facecolor=SAILED, alpha=0.25,
                           edgecolor=SAILED, linewidth=0.5, zorder=4,
                           label="sailed hulls, every trial"))
    for run in trials.runs:
        bad = run.unsafe is not None
        ax.plot(run.path[:, 0], run.path[:, 1], color=START if bad else SAILED,
                linewidth=0.9 if bad else 0.4, alpha=0.9 if bad else 0.5, zorder=4,
                label="collided" if bad else "sailed paths")


def planned_line(ax: Axes, view: MapView) -> None:
    """The planned trajectory as a thin line (under the trials' envelope)."""
    plan = view.result.trajectory
    if plan is None:
        return
    _, x, _, _ = plan.dense(8)
    ax.plot(x[:, 0], x[:, 1], color=PLANNED, linewidth=1.2, zorder=5,
            path_effects=casing(1.2), label="planned trajectory")


TRIAL_LAYERS: tuple[Layer, ...] = (uncharted_water, depth_areas, obstacles, chart_features,
                                   trial_envelope, planned_line, tp.traffic_tracks,
                                   tp.trial_approaches)


@styled
def trials_figure(result: PlanResult) -> Figure:
    """The Monte-Carlo trials: on the map, the envelope of the sailed hulls and paths, the
    planned trajectory, collided trials in red, and with traffic each trial's closest
    approach to a vessel (red where inside the safety distance); under it, every trial's
    cross-track error against time, with the margin the plan wanted."""
    s, trials = result.scenario, _trials(result)
    view = MapView(result, "clean", 1.0)
    area = s.area
    h = MAP_LONG_SIDE_IN * min(area.height / area.width, 1.0)
    fig = plt.figure(layout="constrained")
    ax, err = fig.subplots(2, 1, height_ratios=[h, 1.7])
    for layer in TRIAL_LAYERS:
        layer(ax, view)
    frame_area(ax, area)
    d: dict[str, Any] = trials.as_dict()
    cross, hull = d["max_cross_track_m"], d["min_hull_clearance_m"]
    title = (f"{s.name} - {result.objective}: {d['runs']} Monte-Carlo trials (seed "
             f"{trials.seed}), {d['collided']} collided\nmax cross-track p95 "
             f"{cross['p95']:.2f} m, max {cross['max']:.2f} m")
    if hull["min"] is not None:
        title += f"; least hull clearance {hull['min']:.2f} m"
    if d.get("within_safety_distance") is not None:
        title += f"; {d['within_safety_distance']} within the safety distance of a vessel"
    ax.set_title(title)
    _cross_track(err, result)
    finish_map(fig, ax, s.attribution, view.labels)
    return fig


def _cross_track(err: Axes, result: PlanResult) -> None:
    """Every trial's distance from the planned path against time, the margin wanted
    dashed; the axis holds every curve whole."""
    runs = _trials(result).runs
    top = 0.0
    for run in runs:
        bad = run.unsafe is not None
        err.plot(run.t, run.cross_track, color=START if bad else SAILED,
                 linewidth=0.9 if bad else 0.6, alpha=0.9 if bad else 0.55)
        top = max(top, float(np.nanmax(run.cross_track)))
    margins = None if result.front is None else result.front.margins
    if margins is not None and margins.wanted:
        err.axhline(margins.wanted, color="#404040", linestyle="--", linewidth=0.8,
                    label=f"margin wanted, {margins.wanted:.2f} m")
        top = max(top, margins.wanted)
        err.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), frameon=False,
                   borderaxespad=0.1)
    err.set_ylim(0.0, 1.12 * top if top > 0 else 1.0)  # every curve whole, its end too
    err.margins(x=0.01)
    err.set_xlabel("time, s")
    err.set_ylabel("cross-track error, m")
    err.set_title("every trial's distance from the planned path", loc="left")
    err.grid(True, linewidth=0.3, alpha=0.5)
