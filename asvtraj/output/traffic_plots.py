"""The other vessels in the figures: their predicted tracks on ``map.png``, with time ticks
at the same instants as own ship's (same colour a vessel, the tick's time written beside
both), both hulls at each closest approach, and ``traffic.png``: hull-to-hull distance
against time for every vessel, with the safety distance as a line.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from asvtraj.geometry.hull import hull_corners
from asvtraj.output.style import SEGMENT_COLOURS
from asvtraj.pipeline import PlanResult
from asvtraj.scenario.tracks import footprints, positions
from asvtraj.traffic.clearance import hull_to_hull

TICKS = 6  # time ticks along the plan, matched on every vessel's track


def traffic_colour(i: int) -> str:
    return SEGMENT_COLOURS[(i + 3) % len(SEGMENT_COLOURS)]


def _outline(ax: plt.Axes, corners: np.ndarray, colour: str, **kw: object) -> None:
    ring = np.vstack([corners, corners[:1]])
    ax.fill(ring[:, 0], ring[:, 1], facecolor=colour, edgecolor=colour, alpha=0.35, **kw)


def draw_traffic(ax: plt.Axes, result: PlanResult) -> None:
    """The vessels on the map (see the module docstring)."""
    s = result.scenario
    if not s.traffic:
        return
    end = result.verification.total_time if result.verification is not None else 60.0
    t = np.linspace(0.0, end, 200)
    ticks = np.linspace(0.0, end, TICKS)
    if result.back is not None:
        own, _, _ = result.back.trajectory.sample(ticks)
        ax.plot(own[:, 0], own[:, 1], "o", color="black", markersize=3, zorder=8,
                label=f"own ship every {ticks[1]:.0f} s")
        for tk, p in zip(ticks, own, strict=True):
            ax.annotate(f"{tk:.0f}", (p[0], p[1]), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
    for i, v in enumerate(s.traffic):
        colour = traffic_colour(i)
        xy = positions(v, t)
        ax.plot(xy[:, 0], xy[:, 1], "--", color=colour, linewidth=1.2,
                label=f"{v.name} (predicted)")
        at = positions(v, ticks)
        ax.plot(at[:, 0], at[:, 1], "o", color=colour, markersize=3)
        for tk, p in zip(ticks, at, strict=True):
            ax.annotate(f"{tk:.0f}", (p[0], p[1]), fontsize=6, color=colour, xytext=(3, -8),
                        textcoords="offset points")
        _outline(ax, footprints(v, [0.0])[0], colour, linewidth=0.8)
    if result.traffic is not None and result.back is not None:
        for i, p in enumerate(result.traffic.passages):
            x, _, _ = result.back.trajectory.sample(np.array([p.clearance_time]))
            _outline(ax, hull_corners(x[:, :3], s.vessel.length, s.vessel.width)[0], "black",
                     linewidth=0.8, zorder=9)
            _outline(ax, footprints(p.vessel, [p.clearance_time])[0], traffic_colour(i),
                     linewidth=1.2, zorder=9)
            ax.annotate(f"{p.clearance:.1f} m at {p.clearance_time:.0f} s",
                        tuple(x[0, :2]), fontsize=7, xytext=(6, 6),
                        textcoords="offset points", zorder=10)


def traffic_figure(result: PlanResult) -> plt.Figure:
    """``traffic.png``: hull-to-hull distance against time, a line a vessel, the safety
    distance dashed."""
    s = result.scenario
    fig, ax = plt.subplots(figsize=(8.0, 3.5))
    t, x, _, _ = result.back.trajectory.dense(4)
    for i, v in enumerate(s.traffic):
        d = hull_to_hull(x[:, :3], t, s.vessel.length, s.vessel.width, v)
        ax.plot(t, d, color=traffic_colour(i), label=v.name)
    if result.traffic is not None:
        ax.axhline(result.traffic.safety_distance, color="#d7191c", linestyle="--",
                   linewidth=1.0, label=f"safety distance {result.traffic.safety_distance:.2f} m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("hull to hull [m]")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.legend(fontsize=8)
    ax.set_title(f"{s.name} - {result.objective}: distance to other vessels", fontsize=10)
    fig.tight_layout()
    return fig
