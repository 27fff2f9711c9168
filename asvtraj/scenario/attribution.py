"""Who to credit for the data a scenario read. The licences ask for it: Kartverket's free data
is CC BY 4.0 ("© Kartverket"), OpenStreetMap's is ODbL ("© OpenStreetMap contributors"), and
NOAA's charts, works of the US Government, say "Produced by NOAA". Every map-like figure
carries these as a credit line and ``summary.json`` as ``attribution``.

The credit comes from what the reader knows of the file: the chart's kind (the GDAL driver's
layers, :func:`asvtraj.scenario.charts.read_charts`), an S-57 cell's producing agency
(``DSID_AGEN``, IHO S-62 codes, and its ``DSID_COMT``), or a GeoJSON file's own
``attribution`` member (or a known producer named in its ``source``). A file of unknown origin
gets none: the tool never guesses a licence.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

NOAA = "Chart data: NOAA"
KARTVERKET = "© Kartverket, CC BY 4.0"
OPENSTREETMAP = "© OpenStreetMap contributors, ODbL"
# Producers recognised when free text names them (a GeoJSON file's ``source``).
PRODUCERS = (("openstreetmap", OPENSTREETMAP), ("kartverket", KARTVERKET), ("noaa", NOAA))
S57_AGENCIES = {550: NOAA}  # IHO S-62 producer codes (DSID_AGEN) -> credit


def chart_credit(kind: str, agency: int | None = None, comment: str | None = None) -> str | None:
    """The credit for a chart of ``kind`` (S-57, Kartverket, OpenStreetMap, vector); for an
    S-57 cell, from its producing ``agency`` code or else its DSID ``comment``
    ("Produced by ...")."""
    if kind == "Kartverket":
        return KARTVERKET
    if kind == "OpenStreetMap":
        return OPENSTREETMAP
    if kind == "S-57":
        if agency in S57_AGENCIES:
            return S57_AGENCIES[agency]
        text = (comment or "").strip()
        if text:
            return f"Chart data: {text.removeprefix('Produced by ').strip()}"
    return None


def geojson_credit(data: object) -> str | None:
    """The credit a GeoJSON object asks for: its ``attribution`` member (top level or in its
    ``properties``), else a known producer named in its ``source``."""
    if not isinstance(data, Mapping):
        return None
    props = data.get("properties")
    props = props if isinstance(props, Mapping) else {}
    for holder in (data, props):
        text = holder.get("attribution")
        if isinstance(text, str) and text.strip():
            return text.strip()
    sources = " ".join(t for t in (data.get("source"), props.get("source"))
                       if isinstance(t, str)).lower()
    return next((credit for name, credit in PRODUCERS if name in sources), None)


def unique_credits(credits: Iterable[str | None]) -> tuple[str, ...]:
    """The credits once each, in the order read, without the missing."""
    return tuple(dict.fromkeys(c for c in credits if c))
