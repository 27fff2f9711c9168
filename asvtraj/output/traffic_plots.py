"""The other vessels in the figures, as map layers (:mod:`asvtraj.output.maps`): their
predicted tracks, their hulls at the departure, time ticks at the same instants as own
ship's (the tick's time written beside both), both hulls at each closest approach with its
distance, and where a ``traffic_conflict`` search was blocked; on ``trials.png`` each trial's
closest approach. And ``traffic.png``: hull-to-hull distance against time for every vessel,
with the safety distance as a line.

A layer is ``layer(ax, view)`` with ``view`` a :class:`asvtraj.output.maps.MapView`; text goes
through ``view.labels``, which places it clear of every other label.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import shapely
from matplotlib.patches import PathPatch, Polygon

from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.shapes import rotation
from asvtraj.output.style import START, TRAFFIC_COLOURS, plt, polygon_path, styled
from asvtraj.pipeline import PlanResult
from asvtraj.scenario.tracks import footprints, poses, positions
from asvtraj.traffic.clearance import hull_to_hull
from asvtraj.traffic.domains import ShipDomain

if TYPE_CHECKING:
    from asvtraj.output.maps import MapView

TICKS = 6  # time ticks along the plan, matched on every vessel's track
TICK_MERGE_SHARE = 0.012  # ticks of one vessel closer than this share of the map: one label
CONFLICT = START  # closest approaches inside the safety distance, and where it was blocked


def traffic_colour(i: int) -> str:
    return TRAFFIC_COLOURS[i % len(TRAFFIC_COLOURS)]


def _hull(ax: plt.Axes, corners: np.ndarray, colour: str, label: str = "_", alpha: float = 0.45,
          **kw: object) -> None:
    kw.setdefault("edgecolor", colour)
    ax.add_patch(Polygon(corners, closed=True, facecolor=colour, alpha=alpha, label=label,
                         **kw))


def traffic_tracks(ax: plt.Axes, view: MapView) -> None:
    """Each vessel's predicted track over the plan, dashed in its colour."""
    t = np.linspace(0.0, view.end_s, 200)
    for i, v in enumerate(view.scenario.traffic):
        xy = positions(v, t)
        ax.plot(xy[:, 0], xy[:, 1], "--", color=traffic_colour(i), linewidth=1.2, zorder=4.6,
                label=f"{v.name} (predicted)")


def traffic_at_departure(ax: plt.Axes, view: MapView) -> None:
    """Each vessel's hull where it is at the departure (t = 0), to scale."""
    for i, v in enumerate(view.scenario.traffic):
        _hull(ax, footprints(v, [0.0])[0], traffic_colour(i), linewidth=0.8, zorder=4.7,
              label="other vessels at t = 0 (to scale)" if i == 0 else "_")


def _tick_label(ax: plt.Axes, view: MapView, ticks: np.ndarray, at: np.ndarray, colour: str,
                priority: int) -> None:
    """One label a tick, or one for a run of ticks that lie on top of each other (a vessel
    that hardly moves): ``0-515``."""
    area = view.scenario.area
    near = TICK_MERGE_SHARE * max(area.width, area.height)
    start = 0
    for k in range(1, len(ticks) + 1):
        if k < len(ticks) and np.hypot(*(at[k] - at[start])) < near:
            continue
        text = f"{ticks[start]:.0f}" if k - 1 == start else \
            f"{ticks[start]:.0f}-{ticks[k - 1]:.0f}"
        view.labels.add(at[start], text, colour, priority)
        start = k


def time_ticks(ax: plt.Axes, view: MapView) -> None:
    """Own ship and every vessel at the same :data:`TICKS` instants, each tick's time
    beside it."""
    s, back = view.scenario, view.result.back
    if not s.traffic:
        return
    ticks = np.linspace(0.0, view.end_s, TICKS)
    if back is not None:
        own, _, _ = back.trajectory.sample(ticks)
        ax.plot(own[:, 0], own[:, 1], "o", color="black", markersize=3, zorder=8,
                label=f"own ship every {ticks[1]:.0f} s (s beside)")
        _tick_label(ax, view, ticks, own[:, :2], "black", 1)
    for i, v in enumerate(s.traffic):
        at = positions(v, ticks)
        ax.plot(at[:, 0], at[:, 1], "o", color=traffic_colour(i), markersize=3, zorder=8,
                markeredgecolor="black", markeredgewidth=0.3, label="_")
        _tick_label(ax, view, ticks, at, traffic_colour(i), 0)


FAIRWAY = "#3b75af"  # the fairways' outline and faint fill (Rule 9)


def fairways(ax: plt.Axes, view: MapView) -> None:
    """The fairways (``colregs.fairways``), faintly: a light fill, a dashed outline."""
    for k, f in enumerate(view.scenario.colregs.fairways):
        shape = shapely.Polygon(f.polygon)
        ax.add_patch(PathPatch(polygon_path(shape), facecolor=FAIRWAY, alpha=0.07,
                               edgecolor="none", zorder=0.9))
        ax.add_patch(PathPatch(polygon_path(shape), fill=False, edgecolor=FAIRWAY,
                               linestyle="--", linewidth=0.8, alpha=0.7, zorder=0.95,
                               label="fairway (Rule 9)" if k == 0 else None))


def domain_at(domain: ShipDomain, pose: np.ndarray, length: float, width: float
              ) -> np.ndarray:
    """(K, 2) ``domain``'s boundary around a vessel of ``length`` x ``width`` at ``pose``
    (x, y, heading), in the map's frame."""
    return pose[:2] + domain.outline(length, width) @ rotation(pose[2]).T


def closest_approaches(ax: plt.Axes, view: MapView) -> None:
    """Both hulls, to scale, at each vessel's closest approach, the vessel's ship domain
    then (dashed), and the distance and time (in red, with the safety distance, where it
    is less)."""
    r, s = view.result, view.scenario
    if r.traffic is None or r.back is None:
        return
    safety = r.traffic.safety_distance
    for k, p in enumerate(r.traffic.passages):
        x, _, _ = r.back.trajectory.sample(np.array([p.clearance_time]))
        own = hull_corners(x[:, :3], s.vessel.length, s.vessel.width)[0]
        theirs = footprints(p.vessel, [p.clearance_time])[0]
        i = next(j for j, v in enumerate(s.traffic) if v.name == p.vessel.name)
        _hull(ax, own, "white", alpha=0.9, edgecolor="black", linewidth=0.8, zorder=9,
              label="own hull at each closest approach (to scale)" if k == 0 else "_")
        _hull(ax, theirs, traffic_colour(i), linewidth=1.0, zorder=9)
        ax.add_patch(Polygon(domain_at(p.domain, poses(p.vessel, [p.clearance_time])[0],
                                       p.vessel.length, p.vessel.width),
                             closed=True, fill=False, edgecolor=traffic_colour(i),
                             linestyle="--", linewidth=0.7, alpha=0.8, zorder=8.9,
                             label="its ship domain then (own hull keeps out)" if k == 0
                             else "_"))
        inside = p.clearance < safety
        colour = CONFLICT if inside else "black"
        ends = np.vstack([own.mean(axis=0), theirs.mean(axis=0)])
        ax.plot(*ends.T, ":", color=colour, linewidth=0.9, zorder=9,
                label="closest approach (centre to centre)" if k == 0 else "_")
        text = f"{p.vessel.name}: {p.clearance:.1f} m at {p.clearance_time:.0f} s" + \
            (f" (< {safety:.1f} m)" if inside else "")
        view.labels.add(ends.mean(axis=0), text, colour, 3,
                        weight="bold" if inside else "normal")


def blocked(ax: plt.Axes, view: MapView) -> None:
    """For a search among traffic that found no way (``traffic_conflict`` from the
    front-end): the vessel that blocked it most often, where it was then."""
    where = getattr(view.result, "blocked", None)
    if where is None:
        return
    name, t = where  # a vessel's name, or a rule's zone: "<rule> for <name>"
    vessel = next((v for v in view.scenario.traffic
                   if name == v.name or name.endswith(f" for {v.name}")), None)
    if vessel is None or not np.isfinite(t):
        return
    hull = footprints(vessel, [t])[0]
    ax.add_patch(Polygon(hull, closed=True, fill=False, edgecolor=CONFLICT, linewidth=2.0,
                         zorder=10, label="where the search was blocked"))
    s = view.scenario
    kept = shapely.Polygon(hull).buffer(s.colregs.distance(s.vessel.length))
    ax.add_patch(PathPatch(polygon_path(kept), fill=False, edgecolor=CONFLICT, linestyle=":",
                           linewidth=1.0, zorder=10, label="the safety distance round it"))
    centre = hull.mean(axis=0)
    ax.plot(*centre, "x", color=CONFLICT, markersize=9, markeredgewidth=2.0, zorder=10)
    view.labels.add(centre, f"blocked by {name} at t = {t:.1f} s", CONFLICT, 4, weight="bold")


def trial_approaches(ax: plt.Axes, view: MapView) -> None:
    """On ``trials.png``: where each trial came closest to a vessel (the vessels as that
    trial had them sail, :mod:`asvtraj.simulate.deviations`), red inside the safety
    distance, with its distance."""
    from asvtraj.simulate.deviations import deviated
    from asvtraj.simulate.trials import draw_trials

    r, s = view.result, view.scenario
    if not s.traffic or r.experiment is None or r.experiment.trials is None:
        return
    trials, plan = r.experiment.trials, r.back.trajectory
    safety = s.colregs.distance(s.vessel.length)
    draws = draw_trials(len(trials.runs), trials.seed, plan.duration, len(s.traffic))
    inside_named = outside_named = False
    for run, draw in zip(trials.runs, draws, strict=True):
        best = None
        for v, d in zip(s.traffic, draw.vessels, strict=True):
            sailed = deviated(v, d, plan.t_end)
            gap = hull_to_hull(run.path, run.t, s.vessel.length, s.vessel.width, sailed)
            k = int(np.argmin(gap))
            if best is None or gap[k] < best[0]:
                best = (float(gap[k]), k, sailed)
        if best is None:
            continue
        gap, k, sailed = best
        inside = gap < safety
        theirs = footprints(sailed, [run.t[k]])[0]
        label = "_"
        if inside and not inside_named:
            label, inside_named = f"closest approach inside {safety:.2f} m", True
        elif not inside and not outside_named:
            label, outside_named = "each trial's closest approach", True
        colour = CONFLICT if inside else "#404040"
        _hull(ax, theirs, colour, alpha=0.5, linewidth=0.6, zorder=8, label=label)
        ax.plot([run.path[k, 0], theirs[:, 0].mean()], [run.path[k, 1], theirs[:, 1].mean()],
                color=colour, linewidth=0.6, zorder=8)
        if inside:
            view.labels.add(run.path[k, :2], f"{gap:.1f} m", CONFLICT, 2)


@styled
def traffic_figure(result: PlanResult) -> plt.Figure:
    """``traffic.png``: hull-to-hull distance against time, a line a vessel, the safety
    distance dashed; the legend beside the plot."""
    s = result.scenario
    fig, ax = plt.subplots(figsize=(8.0, 3.4), layout="constrained")
    t, x, _, _ = result.back.trajectory.dense(4)
    for i, v in enumerate(s.traffic):
        d = hull_to_hull(x[:, :3], t, s.vessel.length, s.vessel.width, v)
        ax.plot(t, d, color=traffic_colour(i), label=v.name)
    if result.traffic is not None:
        ax.axhline(result.traffic.safety_distance, color=CONFLICT, linestyle="--",
                   linewidth=1.0, label=f"safety distance {result.traffic.safety_distance:.2f} m")
    ax.set_xlabel("time, s")
    ax.set_ylabel("hull to hull, m")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.set_title(f"{s.name} - {result.objective}: distance to other vessels")
    return fig
