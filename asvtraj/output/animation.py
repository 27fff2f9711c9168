"""``animation.gif`` (``plan --animate``): the plan sailed in time over the map, own hull and
every other vessel's moving together, so a reader sees at a glance who passes whom, where
and when. Beside the map, a zoom around own ship shows every hull to scale (on a harbour map
a true-size boat is a dot, and an enlarged one misleads: a ferry drawn 7x covers own ship
while the readout says 6 m), and a readout gives the clock and each vessel's distance.

Rendered with matplotlib's Pillow writer, the map drawn once and each frame only what moves
on it, the zoom and the readout (:class:`MovingWriter`); a progress bar on the terminal
while it renders. The map is :mod:`asvtraj.output.maps`' layers (:data:`ANIMATION_LAYERS`):
no time ticks or closest approaches, which the moving hulls show.

After ``simulate --replan`` own ship moves as it sailed closed loop, and a dashed line shows
the plan it was following at that moment, re-made as the vessels were observed."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.patches import Polygon
from PIL import Image

from asvtraj.geometry.hull import hull_corners
from asvtraj.output import chart_preview as charts
from asvtraj.output import maps
from asvtraj.output import traffic_plots as tp
from asvtraj.output.style import (
    OWN,
    PLANNED,
    RC,
    credit,
    drawn_entries,
    fit_to_aspect,
    frame_area,
    freeze_layout,
    legend_below,
    plt,
)
from asvtraj.pipeline import PlanResult
from asvtraj.scenario.tracks import footprints
from asvtraj.traffic.clearance import hull_to_hull

FRAMES = 120  # at most; fewer for a short plan (a frame every MIN_STEP_S at least)
MIN_STEP_S = 0.25
FPS = 10
DPI = 90
SIZE_IN = (10.0, 5.6)  # the frame at most, inches (900 x 504 pixels at DPI)
ZOOM_IN, READOUT_IN = 3.0, 0.9  # the zoom's side and the readout's height, inches
ZOOM_SPAN = 8.0  # the zoom is this many times own length (or the safety distance) across
READOUT_VESSELS = 5  # the nearest this many vessels' distances in the readout
ANIMATION_LAYERS: tuple[maps.Layer, ...] = (
    charts.uncharted_water, charts.depth_areas, maps.obstacles, charts.chart_features,
    maps.planned_track, maps.endpoints, maps.flows, tp.traffic_tracks)
ZOOM_LAYERS: tuple[maps.Layer, ...] = (maps.obstacles, charts.chart_features,
                                       maps.planned_track, tp.traffic_tracks)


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
    """Matplotlib's Pillow writer for a figure of which only ``moving`` changes (artists, or
    whole axes such as a zoom that follows own ship): the rest (the map, its legend and
    labels, most of the ink) is drawn once and each frame restores it and draws the moving
    ones on top, in their z-order. A full redraw a frame, as ``FuncAnimation.save`` does
    (three in fact), cost 0.6 s a frame on a map with traffic."""

    def __init__(self, moving: list[Artist], fps: int = FPS) -> None:
        super().__init__(fps=fps)
        self._moving = sorted(moving, key=lambda a: a.get_zorder())
        self._background = None
        self._palette: Image.Image | None = None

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
            if isinstance(a, Axes):
                self.fig.draw_artist(a)
            else:
                a.axes.draw_artist(a)
        width, height = canvas.get_width_height()
        frame = Image.frombuffer("RGBA", (width, height), canvas.buffer_rgba(), "raw", "RGBA",
                                 0, 1).convert("RGB")
        # One palette for the whole GIF, from the first frame (the map holds nearly every
        # colour; the moving hulls' are in its legend): mapping a frame to a given palette is
        # several times faster than Pillow's median cut of every frame on saving.
        if self._palette is None:
            self._palette = frame.quantize(255)
        self._frames.append(frame.quantize(palette=self._palette, dither=Image.Dither.NONE))


def frame_times(duration: float) -> np.ndarray:
    """The instants drawn: evenly from the start to the arrival, both included."""
    count = int(min(FRAMES, max(2, np.floor(duration / MIN_STEP_S) + 1)))
    return np.linspace(0.0, duration, count)


def _layout(result: PlanResult) -> tuple[plt.Figure, Axes, Axes, Axes, tuple[float, float]]:
    """The frame: the map on the left, the readout over the zoom on the right, the legend
    under both; and the map's size (inches) the figure is fitted to."""
    area = result.scenario.area
    aspect = area.height / area.width
    width = SIZE_IN[0] - ZOOM_IN - 1.2
    height = min(width * aspect, SIZE_IN[1])
    width = height / aspect
    fig = plt.figure(figsize=(width + ZOOM_IN + 1.2, max(height, ZOOM_IN + READOUT_IN) + 1.5),
                     dpi=DPI, layout="constrained")
    outer = fig.add_gridspec(1, 2, width_ratios=[width, ZOOM_IN], wspace=0.06)
    ax = fig.add_subplot(outer[0])
    right = outer[1].subgridspec(2, 1, height_ratios=[READOUT_IN, ZOOM_IN])
    readout, zoom = fig.add_subplot(right[0]), fig.add_subplot(right[1])
    readout.set_axis_off()
    zoom.set_box_aspect(1.0)
    zoom.set_anchor("N")  # under the readout, whatever the map's height
    zoom.set_xticks([])
    zoom.set_yticks([])
    return fig, ax, readout, zoom, (width, height)


def _hull(ax: Axes, corners: np.ndarray, colour: str, zorder: float = 12) -> Polygon:
    return ax.add_patch(Polygon(corners, closed=True, facecolor=colour, edgecolor="black",
                                linewidth=0.8, zorder=zorder))


def write_animation(result: PlanResult, path: Path,
                    progress: Callable[[int, int], None] | None = None) -> int:
    """Write ``animation.gif`` of ``result`` (which has a trajectory) to ``path``; return the
    number of frames."""
    with plt.rc_context(RC):
        return _write(result, path, progress)


def _sailed(run_t: np.ndarray, state: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(N, 3) a sailed run's x, y, psi at ``times``, interpolated (psi unwrapped)."""
    psi = np.unwrap(state[:, 2])
    return np.column_stack([np.interp(times, run_t, state[:, 0]),
                            np.interp(times, run_t, state[:, 1]), np.interp(times, run_t, psi)])


def _write(result: PlanResult, path: Path, progress: Callable[[int, int], None] | None) -> int:
    s, trajectory = result.scenario, result.back.trajectory
    e = result.experiment
    replanned = e is not None and len(e.plans) > 1
    if e is not None and replanned:  # own ship as it sailed, re-planning
        run = e.closed
        times = run.t[0] + frame_times(float(run.t[-1] - run.t[0]))
        states = _sailed(run.t, run.state, times)
        speeds = np.hypot(np.interp(times, run.t, run.state[:, 3]),
                          np.interp(times, run.t, run.state[:, 4]))
    else:
        times = trajectory.t_start + frame_times(trajectory.duration)
        states, _, _ = trajectory.sample(times)
        speeds = np.hypot(states[:, 3], states[:, 4])
    fig, ax, readout, zoom, size_in = _layout(result)
    # Hulls at their true size; only the start and goal marks are enlarged (and say so).
    view = maps.MapView(result, "clean", maps.enlargement(s))
    for layer in ANIMATION_LAYERS:
        layer(ax, view)
    for layer in ZOOM_LAYERS:
        layer(zoom, view)
    frame_area(ax, s.area, s.origin)
    own = hull_corners(states[:, :3], s.vessel.length, s.vessel.width)
    moving: list[Artist] = []
    mine = _hull(ax, own[0], OWN)
    dot, = ax.plot(*states[0, :2], "o", color=OWN, markersize=5, markeredgecolor="white",
                   markeredgewidth=0.8, zorder=12.5, label="own ship (to scale in the zoom)")
    wake, = ax.plot([], [], color=OWN, linewidth=1.5, zorder=11)
    moving += [mine, dot, wake]
    ahead, = ax.plot([], [], color=PLANNED, linewidth=1.4, linestyle="--", zorder=11.5,
                     label="the plan being followed (re-made as vessels are observed)"
                     if replanned else "_")
    if e is not None and replanned:
        moving.append(ahead)
        first, _, _ = e.plans[0].sample(np.linspace(times[0], e.plans[0].t_end, 60))
        ahead.set_data(first[:, 0], first[:, 1])  # drawn from the first frame (and legended)
    others = []
    for i, v in enumerate(s.traffic):
        colour = tp.traffic_colour(i)
        prints = footprints(v, times)
        gap = hull_to_hull(states[:, :3], times, s.vessel.length, s.vessel.width, v)
        patch = _hull(ax, prints[0], colour)
        marker, = ax.plot(*prints[0].mean(axis=0), "o", color=colour, markersize=4,
                          markeredgecolor="black", markeredgewidth=0.5, zorder=12.4)
        others.append((v.name, prints, gap, patch, marker, _hull(zoom, prints[0], colour)))
        moving += [patch, marker]
    zoomed = _hull(zoom, own[0], OWN, zorder=13)
    half = 0.5 * ZOOM_SPAN * max(s.vessel.length, s.colregs.distance(s.vessel.length))
    readout.text(0.5, 0.0, f"around own ship, to scale ({2 * half:.0f} m across)",
                 transform=readout.transAxes, ha="center", va="bottom", fontsize=7.5)
    clock = readout.text(0.0, 1.0, "", transform=readout.transAxes, va="top", ha="left",
                         fontsize=7.5, family="monospace")
    moving += [clock, zoom]
    what = "sailed closed loop, re-planning" if replanned else "the plan in time"
    fig.suptitle(f"{s.name} - {result.objective}: {what}", fontsize=9)
    credit(ax, s.attribution)
    handles, names = drawn_entries([ax])
    legend_below(fig, handles, names, 4)
    fit_to_aspect(fig, ax, max(size_in))
    freeze_layout(fig)

    def draw(k: int) -> None:
        mine.set_xy(own[k])
        zoomed.set_xy(own[k])
        dot.set_data([states[k, 0]], [states[k, 1]])
        wake.set_data(states[:k + 1, 0], states[:k + 1, 1])
        x, y = states[k, :2]
        zoom.set_xlim(x - half, x + half)
        zoom.set_ylim(y - half, y + half)
        if e is not None and replanned:
            plan = e.plan_at(float(times[k]))
            if plan is not None and times[k] < plan.t_end:
                rest, _, _ = plan.sample(np.linspace(max(times[k], plan.t_start), plan.t_end,
                                                     60))
                ahead.set_data(rest[:, 0], rest[:, 1])
            else:  # sailed on past the plan's end (settling at the goal)
                ahead.set_data([], [])
        lines = [f"t = {times[k]:7.1f} s   {speeds[k]:.2f} m/s"]
        for _, prints, _, patch, marker, near in others:
            patch.set_xy(prints[k])
            near.set_xy(prints[k])
            marker.set_data(*([c] for c in prints[k].mean(axis=0)))
        nearest = sorted(others, key=lambda o: o[2][k])[:READOUT_VESSELS]
        lines += [f"{name[:18]:<18} {gap[k]:7.1f} m hull to hull"
                  for name, _, gap, *_ in nearest]
        clock.set_text("\n".join(lines))

    writer = MovingWriter(moving)
    with writer.saving(fig, path, DPI):
        for k in range(len(times)):
            draw(k)
            writer.grab_frame()
            if progress is not None:
                progress(k, len(times))
    plt.close(fig)
    return len(times)
