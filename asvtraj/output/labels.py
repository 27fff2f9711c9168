"""Labels on a map that never overlap: each is asked for at a point (a time tick, a closest
approach), and placed, once the figure's layout is final, at the first of a ring of
positions around it whose box meets no other label, no fixed text and no other label's point,
inside the axes; further out it gets a leader line back to its point. A label with no free
place is left out (its mark stays), the most important placed first: the least a reader
loses is a time tick's number, never a closest approach.

Placement works in display space, so it needs the layout frozen
(:func:`asvtraj.output.style.freeze_layout`) and the axes' limits final.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from matplotlib import patheffects
from matplotlib.axes import Axes
from matplotlib.backend_bases import RendererBase
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import Bbox, offset_copy
from numpy.typing import NDArray

from asvtraj.geometry.shapes import PointLike
from asvtraj.output.style import LABEL_PT

RINGS_PT = (3.0, 8.0, 14.0, 22.0, 32.0, 46.0)  # distances tried, points from the anchor
LEADER_FROM_PT = 10.0  # a label this far out or more gets a leader line
# Directions tried at each distance: up-right first (the reading habit), then round.
DIRECTIONS = ((1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (-1, 0), (0, 1), (0, -1))
PAD_PX = 1.5  # kept between boxes
HALO = [patheffects.withStroke(linewidth=2.0, foreground="white", alpha=0.85)]  # reads on ink


@dataclass(frozen=True)
class Label:
    """A label wanted at ``xy`` (data coordinates)."""

    xy: tuple[float, float]
    text: str
    colour: str = "black"
    priority: int = 0  # higher is placed first and tried further out
    fontsize: float = LABEL_PT
    weight: str = "normal"


@dataclass
class LabelBoard:
    """The labels one map asks for, placed together by :meth:`place`."""

    labels: list[Label] = field(default_factory=list)

    def add(self, xy: PointLike, text: str, colour: str = "black", priority: int = 0,
            fontsize: float = LABEL_PT, weight: str = "normal") -> None:
        self.labels.append(Label((float(xy[0]), float(xy[1])), text, colour, priority,
                                 fontsize, weight))

    def place(self, ax: Axes, avoid: list[Bbox] | None = None) -> list[Text]:
        """Place every label on ``ax`` (see the module docstring); return the texts drawn."""
        if not self.labels:
            return []
        fig = ax.figure.figure  # the root figure (a subfigure's too)
        renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]  # Agg's, as saved
        frame = ax.get_window_extent(renderer)
        taken = list(avoid or []) + [t.get_window_extent(renderer) for t in ax.texts
                                     if t.get_visible() and t.get_text()]
        anchors = ax.transData.transform(np.array([lb.xy for lb in self.labels]))
        points = [Bbox.from_bounds(x - 2, y - 2, 4, 4) for x, y in anchors]
        order = sorted(range(len(self.labels)), key=lambda i: -self.labels[i].priority)
        placed = []
        for i in order:
            label = self.labels[i]
            if not frame.contains(*anchors[i]):
                continue
            text = ax.text(*label.xy, label.text, fontsize=label.fontsize, color=label.colour,
                           weight=label.weight, zorder=20, clip_on=False,
                           path_effects=HALO)
            others = [p for k, p in enumerate(points) if k != i]
            rings = RINGS_PT if label.priority > 0 else RINGS_PT[:4]
            spot = _free_spot(text, label, fig, ax, renderer, frame, taken + others, rings)
            if spot is None:
                text.remove()
                continue
            box, distance = spot
            taken.append(box)
            if distance >= LEADER_FROM_PT:
                _leader(ax, anchors[i], box, label.colour)
            placed.append(text)
        return placed


def _free_spot(text: Text, label: Label, fig: Figure, ax: Axes,
               renderer: RendererBase, frame: Bbox, taken: list[Bbox],
               rings: tuple[float, ...]) -> tuple[Bbox, float] | None:
    for distance in rings:
        for dx, dy in DIRECTIONS:
            norm = math.hypot(dx, dy)
            text.set_transform(offset_copy(ax.transData, fig, x=distance * dx / norm,
                                           y=distance * dy / norm, units="points"))
            text.set_horizontalalignment("left" if dx > 0 else "right" if dx < 0 else "center")
            text.set_verticalalignment("bottom" if dy > 0 else "top" if dy < 0 else "center")
            box = Text.get_window_extent(text, renderer)
            padded = box.padded(PAD_PX)
            if frame.contains(box.x0, box.y0) and frame.contains(box.x1, box.y1) and \
                    not any(padded.overlaps(b) for b in taken):
                return box, distance
    return None


def _leader(ax: Axes, anchor: NDArray[np.float64], box: Bbox, colour: str) -> None:
    """A thin line from ``anchor`` (display) to the nearest point of the label's ``box``."""
    end = np.array([min(max(anchor[0], box.x0), box.x1), min(max(anchor[1], box.y0), box.y1)])
    xy = ax.transData.inverted().transform(np.vstack([anchor, end]))
    ax.plot(xy[:, 0], xy[:, 1], color=colour, linewidth=0.5, alpha=0.8, zorder=19,
            label="_leader")
