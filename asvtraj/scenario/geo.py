"""Geographic positions: the local east-north-up frame of a scenario with an ``origin``.

A scenario with ``origin: {lat, lon}`` (WGS84) plans in the east-north-up (ENU) tangent
plane at the origin: x east, y north, metres, the origin at (0, 0). The conversion is
pyproj's geodetic -> geocentric -> topocentric pipeline on the WGS84 ellipsoid (heights
taken as 0), exact to the millimetre over any harbour, and its inverse. Headings keep the
package's convention (anticlockwise from east, i.e. from +x); a compass course is
``90 - heading_deg``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from pyproj import Transformer


@dataclass(frozen=True)
class LocalFrame:
    """The ENU tangent plane at (``lat``, ``lon``), degrees WGS84."""

    lat: float
    lon: float

    @cached_property
    def _transformer(self) -> Transformer:
        from pyproj import Transformer  # here: scenarios without an origin never need it

        pipeline = ("+proj=pipeline +step +proj=cart +ellps=WGS84 "
                    f"+step +proj=topocentric +ellps=WGS84 +lat_0={self.lat!r} "
                    f"+lon_0={self.lon!r} +h_0=0")
        return Transformer.from_pipeline(pipeline)

    def __reduce__(self) -> tuple[type[LocalFrame], tuple[float, float]]:
        # the transformer is rebuilt where it is unpickled
        return LocalFrame, (self.lat, self.lon)

    def to_local(self, lat: ArrayLike, lon: ArrayLike) -> tuple[NDArray[np.float64],
                                                                NDArray[np.float64]]:
        """(x east, y north) in metres of WGS84 (``lat``, ``lon``) in degrees."""
        lat_a = np.asarray(lat, dtype=float)
        lon_a = np.asarray(lon, dtype=float)
        x, y, _ = self._transformer.transform(lon_a, lat_a, np.zeros_like(lat_a))
        return np.asarray(x, dtype=float), np.asarray(y, dtype=float)

    def to_geodetic(self, x: ArrayLike, y: ArrayLike) -> tuple[NDArray[np.float64],
                                                               NDArray[np.float64]]:
        """(lat, lon) in degrees of local (``x``, ``y``) in metres (on the water plane)."""
        x_a = np.asarray(x, dtype=float)
        y_a = np.asarray(y, dtype=float)
        lon, lat, _ = self._transformer.transform(x_a, y_a, np.zeros_like(x_a),
                                                  direction="INVERSE")
        return np.asarray(lat, dtype=float), np.asarray(lon, dtype=float)

    def point(self, lat: float, lon: float) -> tuple[float, float]:
        """One position: (x, y) in metres."""
        x, y = self.to_local(lat, lon)
        return float(x), float(y)

    def as_dict(self) -> dict[str, float]:
        return {"lat": self.lat, "lon": self.lon}
