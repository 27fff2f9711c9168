"""One look for every figure: the Agg backend (no screen needed; the figure modules take
``plt`` from here, so it is chosen before pyplot first loads), the sizes and fonts
(:data:`RC`, applied while a figure is built and saved, so a user's own matplotlib settings
are left alone), a colour-blind-safe palette (Okabe and Ito's eight colours, with Tol's muted
ones for more vessels), legends from what was drawn, the data's credit line, a map's frame
(x/y and lat/lon) and its size (a map fills its cell at its own aspect), and saving.

Colours by role: the planned trajectory green (as in the paper) and the sailed run blue,
both with a white casing so they read on deep water as on white; start vermilion, goal black;
other vessels from :data:`TRAFFIC_COLOURS`, never a role's colour.
"""

from __future__ import annotations

import functools
import textwrap
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import ParamSpec, TypeVar

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import patheffects  # noqa: E402
from matplotlib.artist import Artist  # noqa: E402
from matplotlib.collections import Collection  # noqa: E402
from matplotlib.legend_handler import HandlerPatch  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import FancyArrow, FancyArrowPatch, Patch, Rectangle  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from asvtraj.geometry.shapes import Box  # noqa: E402
from asvtraj.scenario.geo import LocalFrame  # noqa: E402

# Okabe & Ito (2008), "Color universal design": told apart with every common colour deficiency.
BLACK, ORANGE, SKY, GREEN, YELLOW, BLUE, VERMILION, PURPLE = (
    "#000000", "#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7")
GREY = "#7f7f7f"

PLANNED = GREEN  # the expected trajectory, green as in the paper
SAILED = BLUE  # the sailed (simulated) run
OPEN_LOOP = GREY  # the open-loop replay
START, GOAL = VERMILION, BLACK
CORRIDOR = PURPLE  # the sailing corridors
OWN = "#08306b"  # own hull in the animation: navy, apart from every other colour here
OBSTACLE, OBSTACLE_EDGE = "#8c8c8c", "#404040"
# Other vessels: Okabe-Ito's remaining colours, then Tol's muted scheme (also colour-blind safe).
TRAFFIC_COLOURS = (ORANGE, SKY, "#882255", "#DDCC77", "#117733", "#44AA99", "#AA4499",
                   "#999933")
PALETTE = (BLUE, VERMILION, GREEN, ORANGE, PURPLE, SKY, YELLOW, BLACK)  # lines by default

DPI = 110
FONT_PT = 8.0
CREDIT_PT = 6.0
LABEL_PT = 6.5  # labels placed on a map (times, closest approaches)
RC = {
    "font.size": FONT_PT, "axes.titlesize": 9.0, "axes.labelsize": FONT_PT,
    "xtick.labelsize": 7.0, "ytick.labelsize": 7.0, "legend.fontsize": 7.0,
    "legend.title_fontsize": 7.0, "figure.titlesize": 10.0, "legend.framealpha": 0.92,
    "legend.handlelength": 1.8, "figure.dpi": DPI, "savefig.dpi": DPI,
    "axes.prop_cycle": matplotlib.cycler(color=PALETTE), "image.cmap": "viridis",
    "figure.constrained_layout.h_pad": 0.04, "figure.constrained_layout.w_pad": 0.04,
}


def casing(width: float) -> list:
    """A white casing under a line ``width`` pt wide: the line reads on any background."""
    return [patheffects.withStroke(linewidth=width + 1.8, foreground="white", alpha=0.85)]


P = ParamSpec("P")
R = TypeVar("R")


def styled(build: Callable[P, R]) -> Callable[P, R]:
    """Build a figure under :data:`RC` (fonts and sizes are read as artists are made)."""
    @functools.wraps(build)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        with plt.rc_context(RC):
            return build(*args, **kwargs)
    return wrapper


def save(fig: plt.Figure, path: Path, dpi: int = DPI) -> None:
    """Write ``fig`` as it is laid out (every figure here fits its canvas: nothing is
    cropped or cut) and close it."""
    with plt.rc_context(RC):
        fig.savefig(path, dpi=dpi)
    plt.close(fig)


def polygon_path(shape) -> MplPath:
    """A matplotlib path of a shapely (Multi)Polygon, holes and all."""
    vertices, codes = [], []
    for poly in getattr(shape, "geoms", [shape]):
        for ring in (poly.exterior, *poly.interiors):
            xy = np.asarray(ring.coords)
            vertices.extend(xy)
            codes.extend([MplPath.MOVETO] + [MplPath.LINETO] * (len(xy) - 2)
                         + [MplPath.CLOSEPOLY])
    return MplPath(np.asarray(vertices).reshape(-1, 2), codes)


# --- legends: from what was drawn ---------------------------------------------------------

def has_data(artist: Artist) -> bool:
    """Whether ``artist`` puts ink on its axes: a line with points, a patch with a path, a
    collection with paths or offsets."""
    if not artist.get_visible():
        return False
    if isinstance(artist, Line2D):
        return len(artist.get_xdata()) > 0
    if isinstance(artist, Patch):
        return len(artist.get_path().vertices) > 0
    if isinstance(artist, Collection):
        return len(artist.get_paths()) > 0 or len(artist.get_offsets()) > 0
    return True


def drawn_entries(axes: Iterable[plt.Axes]) -> tuple[list[Artist], list[str]]:
    """The legend of ``axes``: every labelled artist that has data, in the order drawn, one
    entry a label (the first artist that carries it)."""
    handles, labels = [], []
    for ax in axes:
        for artist in ax.get_children():
            if not isinstance(artist, (Line2D, Patch, Collection)):
                continue
            label = artist.get_label()
            if not label or label.startswith("_") or label in labels or not has_data(artist):
                continue
            handles.append(artist)
            labels.append(label)
    return handles, labels


def _arrow_handle(legend, orig_handle, xdescent, ydescent, width, height, fontsize):  # noqa: ANN001
    return FancyArrow(-xdescent, height / 2 - ydescent, width, 0.0, width=height * 0.18,
                      head_width=height * 0.75, head_length=height * 0.7,
                      length_includes_head=True)


HANDLERS = {FancyArrowPatch: HandlerPatch(patch_func=_arrow_handle)}  # arrows as arrows


def legend_below(fig: plt.Figure, handles: list[Artist], labels: list[str],
                 columns: int) -> matplotlib.legend.Legend | None:
    """The figure's legend under its axes, in ``columns`` columns (constrained layout keeps
    it inside the canvas)."""
    if not handles:
        return None
    return fig.legend(handles, labels, loc="outside lower center", ncols=max(1, columns),
                      handler_map=HANDLERS, frameon=False, borderaxespad=0.3,
                      columnspacing=1.4, handletextpad=0.5)


# --- the data's credit ----------------------------------------------------------------------

def credit(ax: plt.Axes, credits: Iterable[str], width_in: float | None = None) -> Artist | None:
    """The credit line the data's licences ask for, small, under the map ``ax``'s x label at
    its right edge (clear of the map; constrained layout makes room for it), wrapped to
    ``width_in`` (default: the axes' width)."""
    text = "; ".join(credits)
    if not text:
        return None
    if width_in is None:
        width_in = ax.get_position().width * ax.figure.get_figwidth()
    chars = max(30, int(width_in * 72.0 / (0.52 * CREDIT_PT)))
    return ax.annotate("\n".join(textwrap.wrap(text, chars)), xy=(1.0, 0.0),
                       xycoords=("axes fraction", ax.xaxis.label), xytext=(0.0, -1.5),
                       textcoords="offset points", ha="right", va="top", fontsize=CREDIT_PT,
                       color="#444444", annotation_clip=False)


# --- the map's frame -----------------------------------------------------------------------

def frame_area(ax: plt.Axes, area: Box, frame: LocalFrame | None = None) -> None:
    """The area's edge, the axes fitted to it at equal scale, labelled in the earth frame;
    with a geographic ``frame``, longitude and latitude on the top and right axes."""
    ax.add_patch(Rectangle((area.x_min, area.y_min), area.width, area.height, fill=False,
                           edgecolor="black", linewidth=1.0, zorder=9))
    pad = 0.02 * max(area.width, area.height)
    ax.set_xlim(area.x_min - pad, area.x_max + pad)
    ax.set_ylim(area.y_min - pad, area.y_max + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (east), m")
    ax.set_ylabel("y (north), m")
    ax.grid(True, linewidth=0.3, alpha=0.5)
    if frame is None:
        return
    x_mid, y_mid = area.center
    lat_mid = float(frame.to_geodetic([x_mid], [y_mid])[0][0])
    lon_mid = float(frame.to_geodetic([x_mid], [y_mid])[1][0])

    def lon_of(x):
        return np.asarray(frame.to_geodetic(np.asarray(x, float), np.full(np.shape(x), y_mid))[1])

    def x_of(lon):
        return np.asarray(frame.to_local(np.full(np.shape(lon), lat_mid),
                                         np.asarray(lon, float))[0])

    def lat_of(y):
        return np.asarray(frame.to_geodetic(np.full(np.shape(y), x_mid), np.asarray(y, float))[0])

    def y_of(lat):
        return np.asarray(frame.to_local(np.asarray(lat, float),
                                         np.full(np.shape(lat), lon_mid))[1])

    top = ax.secondary_xaxis("top", functions=(lon_of, x_of))
    right = ax.secondary_yaxis("right", functions=(lat_of, y_of))
    top.set_xlabel("longitude, deg E")
    right.set_ylabel("latitude, deg N")
    for axis in (top, right):
        axis.ticklabel_format(useOffset=False, style="plain")
    top.xaxis.set_major_locator(MaxNLocator(5))


# --- layout ---------------------------------------------------------------------------------

def freeze_layout(fig: plt.Figure) -> None:
    """Lay ``fig`` out once (its layout engine) and keep it so: labels placed afterwards in
    display space stay where they were put, and saving does not move anything."""
    engine = fig.get_layout_engine()
    if engine is not None:  # measured without fixed aspects, as fit_to_aspect sized them
        aspects = [(ax, ax.get_aspect()) for ax in fig.axes]
        for ax, _ in aspects:
            ax.set_aspect("auto")
        engine.execute(fig)
        for ax, aspect in aspects:
            ax.set_aspect(aspect)
    for ax in fig.axes:
        ax.apply_aspect()
    fig.set_layout_engine("none")


def box_size(ax: plt.Axes, long_side_in: float) -> tuple[float, float]:
    """The size (inches) at which fixed-aspect ``ax`` shows its limits: ``long_side_in`` on
    its longer side."""
    aspect = ax.get_aspect()
    ratio = ax.get_data_ratio() * (1.0 if aspect == "auto" else float(aspect))
    return (long_side_in, long_side_in * ratio) if ratio <= 1.0 else \
        (long_side_in / ratio, long_side_in)


def fit_to_aspect(fig: plt.Figure, ax: plt.Axes, long_side_in: float) -> None:
    """Size ``fig`` so that fixed-aspect ``ax`` (a map) is ``long_side_in`` on its longer
    side and fills the cell constrained layout gives it (no slack beside it), whatever room
    the titles, labels, colour bar and legend take.

    While it measures, ``ax`` has no fixed aspect: constrained layout measures margins from
    the shrunk box otherwise, and the sizes stop adding up. One round is enough where the
    room the rest takes does not depend on the figure's size (:func:`freeze_layout` is the
    check); beside a colour bar (its width a share of its axes') or other axes, it measures
    again."""
    width_in, height_in = box_size(ax, long_side_in)
    aspect = ax.get_aspect()
    ax.set_aspect("auto")
    engine = fig.get_layout_engine()
    rounds = 1 if len(fig.axes) == 1 else 3
    for _ in range(rounds):
        engine.execute(fig)
        cell = ax.get_position(original=True)
        w, h = fig.get_size_inches()
        dw, dh = width_in - cell.width * w, height_in - cell.height * h
        if max(abs(dw), abs(dh)) < 0.02:
            break
        fig.set_size_inches(w + dw, h + dh)
    ax.set_aspect(aspect)
