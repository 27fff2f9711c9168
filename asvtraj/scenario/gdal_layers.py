"""Reading a layer of a vector file through pyogrio (GDAL), the one way every chart reader
and the chart preview do it: broken geometries dropped, not fatal (a clipped OSM extract
holds rings of two points), GDAL's warnings about them kept off the user's screen."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from asvtraj.errors import ScenarioError


def layer_names(path: Path) -> list[str]:
    """The file's layers; a file GDAL cannot read names the file."""
    import pyogrio
    try:
        return [str(name) for name, _ in pyogrio.list_layers(path)]
    except Exception as exc:  # noqa: BLE001 - GDAL's errors are many; the message says it
        raise ScenarioError.one(str(path), "", f"GDAL cannot read it as a vector chart ({exc})"
                                ) from None


def layer_info(path: Path, layer: str, count: bool = False) -> dict[str, Any]:
    """pyogrio's ``read_info`` of ``layer``: its CRS, fields, feature count... (mixed)."""
    import pyogrio
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        info: dict[str, Any] = pyogrio.read_info(path, layer=layer, force_feature_count=count)
        return info


def read_layer(path: Path, layer: str, columns: Sequence[str] = (),
               bbox: tuple[float, float, float, float] | None = None
               ) -> tuple[np.ndarray, list[np.ndarray]]:
    """The layer's geometries (in its own CRS) and the ``columns``' values, for the features
    that have a readable, non-empty geometry."""
    import pyogrio
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        _, _, wkb, values = pyogrio.raw.read(path, layer=layer, bbox=bbox,
                                             columns=list(columns))
    geoms = shapely.from_wkb(wkb, on_invalid="ignore")
    keep = ~shapely.is_missing(geoms) & ~shapely.is_empty(geoms)
    return geoms[keep], [np.asarray(v)[keep] for v in values]


def read_fields(path: Path, layer: str, columns: Sequence[str]) -> list[np.ndarray]:
    """The ``columns``' values of every feature of ``layer``, geometry or not (an S-57
    cell's ``DSID`` record has none)."""
    import pyogrio
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        _, _, _, values = pyogrio.raw.read(path, layer=layer, read_geometry=False,
                                           columns=list(columns))
    return [np.asarray(v) for v in values]
