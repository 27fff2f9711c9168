"""What every figure shares: the Agg backend (no screen needed; the figure modules take
``plt`` from here, so it is chosen before pyplot first loads), the colours (the paper's green
plan, blue sailed run), and saving a figure.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402

SEGMENT_COLOURS = plt.get_cmap("tab10").colors
PLANNED = "#1a9850"  # green: the expected trajectory, as in the paper
SAILED = "#2166ac"  # blue: the sailed (simulated) one


def save(fig: plt.Figure, path: Path, dpi: int = 110) -> None:
    fig.savefig(path, dpi=dpi, bbox_inches="tight")  # legends beside the axes stay whole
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
    return MplPath(np.asarray(vertices), codes)
