"""``animation.gif`` (``plan --animate``): the plan sailed in time over the map, own hull and
every other vessel's moving together, with the clock and each vessel's distance, so a reader
sees at a glance who passes whom, where and when. Rendered with matplotlib's Pillow writer,
the map drawn once and each frame only what moves on it (:class:`MovingWriter`); a progress
bar on the terminal while it renders."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.artist import Artist
from PIL import Image

from asvtraj.geometry.hull import hull_corners
from asvtraj.output.maps import BOAT_SHARE, map_figure
from asvtraj.output.style import plt
from asvtraj.output.traffic_plots import traffic_colour
from asvtraj.pipeline import PlanResult
from asvtraj.scenario.tracks import footprints
from asvtraj.traffic.clearance import hull_to_hull

FRAMES = 120  # at most; fewer for a short plan (a frame every MIN_STEP_S at least)
MIN_STEP_S = 0.25
FPS = 10
DPI = 80
OWN = "#08306b"  # own hull and its wake: navy, apart from every vessel's colour and the start's red


def progress_bar(label: str) -> Callable[[int, int], None]:
    """A callback for Pillow's writer that draws ``label [#####-----] i/n frames`` on stderr:
    redrawn in place on a terminal, a line at each quarter otherwise (a log stays short)."""
    live = sys.stderr.isatty()

    def show(i: int, n: int) -> None:
        done = int(30 * (i + 1) / max(n, 1))
        bar = f"{label} [{'#' * done}{'-' * (30 - done)}] {i + 1}/{n} frames"
        if live:
            sys.stderr.write(f"\r{bar}" + ("\n" if i + 1 >= n else ""))
        elif (i + 1) * 4 // max(n, 1) > i * 4 // max(n, 1):
            sys.stderr.write(bar + "\n")
        sys.stderr.flush()
    return show


class MovingWriter(PillowWriter):
    """Matplotlib's Pillow writer for a figure of which only ``moving`` changes: the rest
    (the map, its legend and labels, most of the ink) is drawn once and each frame restores
    it and draws the moving artists on top, in their z-order. A full redraw a frame, as
    ``FuncAnimation.save`` does (three in fact), cost 0.6 s a frame on a map with traffic."""

    def __init__(self, moving: list[Artist], fps: int = FPS) -> None:
        super().__init__(fps=fps)
        self._moving = sorted(moving, key=lambda a: a.get_zorder())
        self._background = None

    def setup(self, fig, outfile, dpi=None) -> None:  # noqa: ANN001 (matplotlib's own)
        super().setup(fig, outfile, dpi)
        fig.set_dpi(self.dpi)  # the canvas then renders frames at the writer's size
        for a in self._moving:
            a.set_visible(False)
        fig.canvas.draw()
        self._background = fig.canvas.copy_from_bbox(fig.bbox)
        for a in self._moving:
            a.set_visible(True)

    def grab_frame(self, **savefig_kwargs) -> None:  # noqa: ANN003
        canvas = self.fig.canvas
        canvas.restore_region(self._background)
        for a in self._moving:
            a.axes.draw_artist(a)
        width, height = canvas.get_width_height()
        self._frames.append(Image.frombuffer("RGBA", (width, height), canvas.buffer_rgba(),
                                             "raw", "RGBA", 0, 1).convert("RGB"))


def frame_times(duration: float) -> np.ndarray:
    """The instants drawn: evenly from the start to the arrival, both included."""
    count = int(min(FRAMES, max(2, np.floor(duration / MIN_STEP_S) + 1)))
    return np.linspace(0.0, duration, count)


def write_animation(result: PlanResult, path: Path,
                    progress: Callable[[int, int], None] | None = None) -> int:
    """Write ``animation.gif`` of ``result`` (which has a trajectory) to ``path``; return the
    number of frames."""
    s, trajectory = result.scenario, result.back.trajectory
    t0 = trajectory.t_start
    times = t0 + frame_times(trajectory.duration)
    states, _, _ = trajectory.sample(times)
    fig = map_figure(result, "clean")
    ax = fig.axes[0]
    # As on the map: on a large map true-size hulls are dots, so all are enlarged alike.
    enlarge = max(1.0, round(BOAT_SHARE * max(s.area.width, s.area.height) / s.vessel.length))
    own = hull_corners(states[:, :3], enlarge * s.vessel.length, enlarge * s.vessel.width)
    mine = ax.fill(*own[0].T, facecolor=OWN, edgecolor="black", linewidth=1.0,
                   zorder=12)[0]
    wake, = ax.plot([], [], color=OWN, linewidth=1.5, zorder=11)
    others = []
    for i, v in enumerate(s.traffic):
        colour = traffic_colour(i)
        prints = footprints(v, times)
        centre = prints.mean(axis=1, keepdims=True)
        prints = centre + enlarge * (prints - centre)
        gap = hull_to_hull(states[:, :3], times, s.vessel.length, s.vessel.width, v)
        patch = ax.fill(*prints[0].T, facecolor=colour, edgecolor="black", linewidth=1.0,
                        zorder=12)[0]
        others.append((v.name, prints, gap, patch))
    clock = ax.text(0.01, 0.99, "", transform=ax.transAxes, va="top", fontsize=9, zorder=13,
                    bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "none"})

    def draw(k: int) -> list:
        mine.set_xy(own[k])
        wake.set_data(states[:k + 1, 0], states[:k + 1, 1])
        lines = [f"t = {times[k]:.1f} s, {np.hypot(states[k, 3], states[k, 4]):.2f} m/s"
                 + ("" if enlarge == 1 else f" (hulls {enlarge:g}x size)")]
        for name, prints, gap, patch in others:
            patch.set_xy(prints[k])
            lines.append(f"{name}: {gap[k]:.1f} m hull to hull")
        clock.set_text("\n".join(lines))
        return [mine, wake, clock, *(o[3] for o in others)]

    writer = MovingWriter([mine, wake, clock, *(o[3] for o in others)])
    with writer.saving(fig, path, DPI):
        for k in range(len(times)):
            draw(k)
            writer.grab_frame()
            if progress is not None:
                progress(k, len(times))
    plt.close(fig)
    return len(times)
