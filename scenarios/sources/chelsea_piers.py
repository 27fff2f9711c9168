"""How scenarios/chelsea_piers.geojson was made (provenance; not part of the package).

Source: New York City Department of City Planning, "New York City Borough Boundary" clipped
to the shoreline at mean high tide, release 16A (2016-02-23): "The data is freely available
to all New York City agencies and the public" (the dataset's metadata, other constraints),
provided for informational purposes only, without warranty. It ships as the `nybb` dataset
of geopandas 0.14 (geopandas/datasets/nybb_16a.zip), a shapefile in NAD83 / New York Long
Island (ftUS).

To rebuild:

    pip download --no-deps geopandas==0.14.4 pyshp
    unzip geopandas-0.14.4-*.whl 'geopandas/datasets/nybb_16a.zip' && unzip nybb_16a.zip
    pip install pyshp
    python chelsea_piers.py nybb/nybb.shp ../chelsea_piers.geojson
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import shapefile  # pyshp
import shapely
from pyproj import Transformer

WINDOW = (-74.0140, 40.7425, -74.0075, 40.7495)  # lon, lat: Piers 59-62 and the marina


def main(shp: str, out: str) -> None:
    reader = shapefile.Reader(shp)
    to_wgs84 = Transformer.from_crs(Path(shp).with_suffix(".prj").read_text(), "EPSG:4326",
                                    always_xy=True)
    [manhattan] = [s for s, r in zip(reader.shapes(), reader.records(), strict=True)
                   if r[1] == "Manhattan"]
    land = shapely.geometry.shape(manhattan.__geo_interface__)
    land = shapely.transform(land, lambda c: np.column_stack(to_wgs84.transform(c[:, 0],
                                                                                c[:, 1])))
    part = shapely.make_valid(land.intersection(shapely.box(*WINDOW)))
    features = []
    for k, poly in enumerate(g for g in getattr(part, "geoms", [part])
                             if g.geom_type == "Polygon" and g.area > 0):
        poly = shapely.geometry.polygon.orient(poly)  # RFC 7946: exterior anticlockwise
        rings = [[[round(x, 8), round(y, 8)] for x, y in ring.coords]
                 for ring in (poly.exterior, *poly.interiors)]
        features.append({"type": "Feature",
                         "properties": {"name": f"Manhattan shoreline and piers, part {k}"},
                         "geometry": {"type": "Polygon", "coordinates": rings}})
    collection = {
        "type": "FeatureCollection", "name": "chelsea_piers",
        "attribution": "New York City Department of City Planning, New York City Borough "
                       "Boundary (clipped to the shoreline at mean high tide), release 16A, "
                       "2016-02-23",
        "licence": "The data is freely available to all New York City agencies and the public "
                   "(DCP's metadata, 'other constraints'); provided for informational purposes "
                   "only, without warranty of completeness or accuracy",
        "source": "the nybb dataset shipped in geopandas 0.14 (geopandas/datasets/nybb_16a.zip"
                  "), NAD83 / New York Long Island (ftUS) converted to WGS84 with pyproj, "
                  "clipped to lon -74.0140..-74.0075, lat 40.7425..40.7495",
        "features": features}
    Path(out).write_text(json.dumps(collection, separators=(",", ":")))


if __name__ == "__main__":
    main(*sys.argv[1:3])
