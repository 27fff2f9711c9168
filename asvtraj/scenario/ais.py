"""Other vessels from real AIS recordings (``traffic_from``): NMEA 0183 logs and CSV tracks.

Read here, with the scenario's other files, so a bad recording is bad input like any other
(exit 2, naming the file); what the planner does with the vessels is :mod:`asvtraj.traffic`.
A little longer than most modules: both formats' readers share one record of a vessel.

* **NMEA 0183** (``!AIVDM``/``!AIVDO``, also ``!BSVDM`` and the like), decoded by pyais:
  position reports of types 1, 2, 3 (class A) and 18, 19 (class B); static data of types 5
  and 24 for the name, the dimensions to bow, stern, port and starboard (the hull is
  ``to_bow + to_stern`` by ``to_port + to_starboard``, and its centre lies off the antenna by
  half their differences) and type 5's draught. Multi-sentence messages are joined by their
  sequence id. A line's time is its NMEA 4.10 tag block's ``c:`` (Unix seconds), or the
  receiver's own clock: the last ``$..RMC`` or ``$..ZDA`` sentence before it. Lines that do
  not decode are counted, skipped and reported; a log with no clock at all is refused.
* **CSV**, with the MarineCadastre columns ``MMSI, BaseDateTime, LAT, LON, SOG, COG, Heading,
  Length, Width`` (and ``Draft`` where present; comma-separated), or the decoded Norwegian
  tracks that NTNU's colav-simulator ships (``;``-separated: ``mmsi;date_time_utc;sog;cog;
  true_heading;nav_status;...;lon;lat``), chosen by the header.

Each vessel is its last report at or before the ``departure`` (UTC), predicted at constant
velocity over ground to it and beyond: SOG (knots) and COG (degrees clockwise from north)
become a velocity in the local frame (x east, y north). A vessel reporting less than
:data:`STILL_KNOTS`, or moored or at anchor, is kept still, on its heading. A report older
than :data:`STALE_S` at the departure is kept and warned about: a class A vessel at anchor
reports every 3 minutes, one underway every 2 to 10 s, a class B one every 30 s.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

from asvtraj.errors import Problem, ScenarioError
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.records import TrafficVessel

KNOT = 1852.0 / 3600.0  # m/s
STILL_KNOTS = 0.3  # kn: slower than this a vessel is taken as still
STALE_S = 180.0  # s: a report older than this at the departure is warned about
DEFAULT_SIZE = (15.0, 5.0)  # m, length and width of a vessel that sent no dimensions
REACH_S = 3600.0  # s: vessels whose predicted track comes nowhere near the area in this long
REACH_M = 200.0  # m (beyond the area) are dropped
POSITION_TYPES = {1, 2, 3, 18, 19}
STILL_STATUS = {1, 5}  # at anchor, moored


@dataclass(frozen=True)
class Report:
    """One position report: when (UTC), where (degrees), how fast and which way."""

    mmsi: int
    time: datetime
    lat: float
    lon: float
    sog_kn: float | None  # None: not available
    cog_deg: float | None  # clockwise from north; None: not available
    heading_deg: float | None  # true heading; None: not available
    status: int | None = None  # navigation status (class A)


@dataclass(frozen=True)
class Static:
    """A vessel's static data: its name, the antenna's distances to bow, stern, port and
    starboard (m) and its draught (m; None: not sent)."""

    mmsi: int
    name: str | None = None
    to_bow: float = 0.0
    to_stern: float = 0.0
    to_port: float = 0.0
    to_starboard: float = 0.0
    draught: float | None = None

    @property
    def size(self) -> tuple[float, float] | None:
        length, width = self.to_bow + self.to_stern, self.to_port + self.to_starboard
        return (length, width) if length > 0 and width > 0 else None


@dataclass
class Recording:
    """What one file held: its reports and static data, and what could not be read."""

    file: str
    reports: list[Report] = field(default_factory=list)
    statics: dict[int, Static] = field(default_factory=dict)
    lines: int = 0
    malformed: int = 0
    other_types: int = 0  # AIS messages of types that carry no vessel position or size
    first_bad: str | None = None  # the first line that did not decode, for the message

    def describe(self) -> str:
        vessels = len({r.mmsi for r in self.reports})
        text = (f"{self.file}: {self.lines} lines, {len(self.reports)} position reports of "
                f"{vessels} vessels, {len(self.statics)} with static data")
        if self.malformed:
            text += f"; {self.malformed} malformed lines skipped (the first: {self.first_bad!r})"
        return text


def _checksum_ok(sentence: str) -> bool:
    body, _, given = sentence.partition("*")
    total = 0
    for ch in body[1:]:
        total ^= ord(ch)
    return given[:2].upper() == f"{total:02X}"


def _clock(sentence: str, last: datetime | None) -> datetime | None:
    """The UTC time a receiver's ``$..RMC`` (hhmmss, ddmmyy) or ``$..ZDA`` (hhmmss, dd, mm,
    yyyy) sentence gives; ``last`` when it gives none."""
    if not _checksum_ok(sentence):
        return last
    fields = sentence.split("*")[0].split(",")
    kind = fields[0][3:]
    try:
        if kind == "RMC" and len(fields) > 9 and fields[1] and fields[9]:
            hms, dmy = fields[1], fields[9]
            return datetime(2000 + int(dmy[4:6]), int(dmy[2:4]), int(dmy[0:2]),
                            int(hms[0:2]), int(hms[2:4]), int(float(hms[4:])), tzinfo=UTC)
        if kind == "ZDA" and len(fields) > 4 and all(fields[1:5]):
            hms = fields[1]
            year = int(fields[4])
            year += 2000 if year < 100 else 0  # some receivers write two digits
            return datetime(year, int(fields[3]), int(fields[2]), int(hms[0:2]),
                            int(hms[2:4]), int(float(hms[4:])), tzinfo=UTC)
    except ValueError:
        return last
    return last


def _none_if(value: float | None, unavailable: float) -> float | None:
    return None if value is None or value >= unavailable else float(value)


def read_nmea(path: Path) -> Recording:
    """The reports and static data of an NMEA 0183 log (see the module docstring)."""
    from pyais.exceptions import AISBaseException
    from pyais.messages import AISSentence, NMEASentenceFactory

    rec = Recording(str(path))
    pending: dict[tuple[object, str], list[AISSentence]] = {}
    clock: datetime | None = None
    clocked = False
    with Path(path).open("rb") as fh:
        for raw in fh:
            rec.lines += 1
            text = raw.decode("ascii", errors="replace").strip()
            if not text:
                continue
            start = text.find("$")
            if text.find("!") < 0 and start >= 0:
                clock = _clock(text[start:], clock)
                continue
            try:
                sentence = NMEASentenceFactory.produce(raw.strip())
                if not isinstance(sentence, AISSentence) or not sentence.is_valid:
                    raise ValueError("not a valid AIS sentence")
                when = clock
                if sentence.tag_block is not None:
                    sentence.tag_block.init()
                    stamp = sentence.tag_block.receiver_timestamp
                    if stamp:
                        when = datetime.fromtimestamp(int(stamp), UTC)
                if sentence.frag_cnt > 1:
                    key = (sentence.seq_id, sentence.channel)
                    parts = pending.setdefault(key, [])
                    parts.append(sentence)
                    if len(parts) < sentence.frag_cnt:
                        continue
                    del pending[key]
                    sentence = AISSentence.assemble_from_iterable(
                        sorted(parts, key=lambda s: s.frag_num))
                message = sentence.decode()
            except (AISBaseException, ValueError, IndexError, KeyError, TypeError) as exc:
                rec.malformed += 1
                rec.first_bad = rec.first_bad or f"line {rec.lines}: {text[:60]} ({exc})"
                continue
            clocked = clocked or when is not None
            _take(rec, message, when)
    if rec.reports and not clocked:
        raise ScenarioError.one(str(path), "", "no receive times: the log has neither NMEA "
                                "4.10 tag blocks (\\c:...\\) nor the receiver's $..RMC or "
                                "$..ZDA sentences, so no report can be placed in time")
    return rec


def _take(rec: Recording, message: object, when: datetime | None) -> None:
    kind = getattr(message, "msg_type", None)
    mmsi = int(getattr(message, "mmsi", 0) or 0)
    if kind in POSITION_TYPES:
        lat, lon = getattr(message, "lat", 91.0), getattr(message, "lon", 181.0)
        if when is None or lat is None or lon is None or abs(lat) > 90 or abs(lon) > 180:
            return
        status = getattr(message, "status", None)
        rec.reports.append(Report(
            mmsi, when, float(lat), float(lon), _none_if(getattr(message, "speed", None), 102.2),
            _none_if(getattr(message, "course", None), 360.0),
            _none_if(getattr(message, "heading", None), 360.0),
            None if status is None else int(status)))
        if kind == 19:  # class B extended: dimensions too
            _static(rec, message, mmsi)
    elif kind in (5, 24):
        _static(rec, message, mmsi)
    else:
        rec.other_types += 1


def _static(rec: Recording, message: object, mmsi: int) -> None:
    old = rec.statics.get(mmsi, Static(mmsi))
    name = getattr(message, "shipname", None) or old.name
    dims: list[Any] = [getattr(message, k, None)  # pyais's messages are untyped
                       for k in ("to_bow", "to_stern", "to_port", "to_starboard")]
    if all(d is not None for d in dims) and sum(dims) > 0:
        bow, stern, port, starboard = (float(d) for d in dims)
        old = Static(mmsi, old.name, bow, stern, port, starboard, old.draught)
    draught = getattr(message, "draught", None) or old.draught  # type 5 only; 0: not sent
    rec.statics[mmsi] = Static(mmsi, (name or "").strip() or None, old.to_bow, old.to_stern,
                               old.to_port, old.to_starboard, draught)


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def read_csv(path: Path) -> Recording:
    """The reports of a CSV of tracks: MarineCadastre's columns, or the ``;``-separated
    Norwegian ones (see the module docstring)."""
    rec = Recording(str(path))
    with Path(path).open(encoding="utf-8", errors="replace", newline="") as fh:
        head = fh.readline()
        delimiter = ";" if head.count(";") > head.count(",") else ","
        fh.seek(0)
        reader = csv.DictReader(fh, delimiter=delimiter)
        columns = {c.strip().lower(): c for c in reader.fieldnames or ()}
        names = {"mmsi": ("mmsi",), "time": ("basedatetime", "date_time_utc"), "lat": ("lat",),
                 "lon": ("lon",), "sog": ("sog",), "cog": ("cog",), "length": ("length",),
                 "heading": ("heading", "true_heading"), "status": ("status", "nav_status"),
                 "width": ("width",), "name": ("vesselname",), "draught": ("draft", "draught")}
        found = {k: next((columns[c] for c in options if c in columns), None)
                 for k, options in names.items()}
        missing = [k for k in ("mmsi", "time", "lat", "lon", "sog", "cog") if not found[k]]
        if missing:
            raise ScenarioError.one(str(path), "", f"not an AIS track CSV: no {', '.join(missing)} "
                                    "column (MarineCadastre's MMSI, BaseDateTime, LAT, LON, SOG, "
                                    "COG, Heading, Length, Width, or mmsi;date_time_utc;sog;cog;"
                                    "...;lon;lat)", 1)
        for row in reader:
            rec.lines += 1
            try:
                when = datetime.fromisoformat(row[found["time"]].strip().replace("Z", "+00:00"))
                when = when.replace(tzinfo=UTC) if when.tzinfo is None else when.astimezone(UTC)
                mmsi = int(float(row[found["mmsi"]]))
                lat, lon = float(row[found["lat"]]), float(row[found["lon"]])
                if abs(lat) > 90 or abs(lon) > 180:
                    raise ValueError("position out of range")
            except (KeyError, TypeError, ValueError) as exc:
                rec.malformed += 1
                rec.first_bad = rec.first_bad or f"row {rec.lines + 1}: {exc}"
                continue
            heading = _number(row.get(found["heading"] or "", ""))
            status = _number(row.get(found["status"] or "", ""))
            rec.reports.append(Report(
                mmsi, when, lat, lon, _none_if(_number(row[found["sog"]]), 102.2),
                _none_if(_number(row[found["cog"]]), 360.0),
                None if heading is None or heading >= 360 else heading,
                None if status is None else int(status)))
            length = _number(row.get(found["length"] or "", ""))
            width = _number(row.get(found["width"] or "", ""))
            name = (row.get(found["name"] or "") or "").strip() or None
            draught = _number(row.get(found["draught"] or "", "")) or None  # 0: not given
            if length and width and length > 0 and width > 0:
                rec.statics[mmsi] = Static(mmsi, name, length / 2, length / 2, width / 2,
                                           width / 2, draught)
            elif (name or draught) and mmsi not in rec.statics:
                rec.statics[mmsi] = Static(mmsi, name, draught=draught)
    return rec


def read(path: Path) -> Recording:
    """A recording by its content: CSV when its first line is a header of columns, NMEA
    otherwise."""
    with Path(path).open("rb") as fh:
        first = fh.readline()
    if first.lstrip()[:1] in (b"!", b"$", b"\\") or b"VDM" in first or b"VDO" in first:
        return read_nmea(path)
    if b"," in first or b";" in first:
        return read_csv(path)
    return read_nmea(path)


@dataclass(frozen=True)
class Traffic:
    """The vessels of some recordings at the departure, and what was said of them."""

    vessels: tuple[TrafficVessel, ...]
    notes: tuple[str, ...]
    summary: tuple[dict[str, object], ...]  # per file: what it held and what was taken


def vessels_at(recordings: Iterable[Recording], departure: datetime, frame: LocalFrame,
               area: tuple[float, float, float, float]) -> Traffic:
    """Each vessel's last report at or before ``departure``, predicted at constant velocity
    (see the module docstring), in ``frame``'s local metres; those whose track comes nowhere
    near ``area`` (x_min, x_max, y_min, y_max) in :data:`REACH_S` dropped."""
    vessels: list[TrafficVessel] = []
    notes: list[str] = []
    summary: list[dict[str, object]] = []
    taken: set[int] = set()
    for rec in recordings:
        latest: dict[int, Report] = {}
        for r in rec.reports:
            if r.time <= departure and (r.mmsi not in latest or r.time >= latest[r.mmsi].time):
                latest[r.mmsi] = r
        kept = stale = far = 0
        for mmsi, r in sorted(latest.items()):
            if mmsi in taken:
                continue
            vessel, age = _vessel(r, rec.statics.get(mmsi), departure, frame, rec.file)
            if not _near(vessel, area):
                far += 1
                continue
            taken.add(mmsi)
            vessels.append(vessel)
            kept += 1
            if age > STALE_S:
                stale += 1
                notes.append(f"{rec.file}: {vessel.name}'s last report before the departure is "
                             f"{age:.0f} s old (stale beyond {STALE_S:.0f} s): it is predicted "
                             "at its last reported velocity")
        if rec.malformed:
            notes.append(f"{rec.file}: {rec.malformed} malformed lines skipped (the first: "
                         f"{rec.first_bad})")
        summary.append({"file": rec.file, "lines": rec.lines, "reports": len(rec.reports),
                        "malformed": rec.malformed, "vessels_in_file":
                        len({r.mmsi for r in rec.reports}),
                        "reported_before_departure": len(latest), "kept": kept,
                        "dropped_far": far, "stale": stale})
    return Traffic(tuple(vessels), tuple(notes), tuple(summary))


def _vessel(r: Report, static: Static | None, departure: datetime, frame: LocalFrame,
            file: str) -> tuple[TrafficVessel, float]:
    """The report as a vessel at the departure, and the report's age (s)."""
    age = (departure - r.time).total_seconds()
    x, y = (float(a[0]) for a in frame.to_local([r.lat], [r.lon]))
    sog = r.sog_kn or 0.0
    still = sog < STILL_KNOTS or r.status in STILL_STATUS or r.cog_deg is None
    compass = r.heading_deg if r.heading_deg is not None else (r.cog_deg or 0.0)
    heading = math.radians(90.0 - compass)
    size = static.size if static is not None and static.size else None
    length, width = size or DEFAULT_SIZE
    if static is not None and size:  # the hull's centre, off the antenna
        ahead = 0.5 * (static.to_bow - static.to_stern)
        port = 0.5 * (static.to_port - static.to_starboard)
        x += math.cos(heading) * ahead - math.sin(heading) * port
        y += math.sin(heading) * ahead + math.cos(heading) * port
    if still:
        vx = vy = 0.0
    else:
        assert r.cog_deg is not None  # a report without a course is still
        course = math.radians(90.0 - r.cog_deg)
        vx, vy = sog * KNOT * math.cos(course), sog * KNOT * math.sin(course)
    x0, y0 = x + vx * age, y + vy * age
    name = (static.name if static is not None and static.name else None) or f"mmsi {r.mmsi}"
    vessel = TrafficVessel(name=name, length=length, width=width,
                           track=((0.0, x0, y0), (1.0, x0 + vx, y0 + vy)), heading=heading,
                           source=f"{Path(file).name}: MMSI {r.mmsi}, reported "
                           f"{r.time.isoformat()}", mmsi=r.mmsi, report_age_s=age,
                           sized=size is not None, draught=static.draught if static else None)
    return vessel, age


def _near(vessel: TrafficVessel, area: tuple[float, float, float, float]) -> bool:
    """Whether the vessel's track over :data:`REACH_S` comes within :data:`REACH_M` of the
    area (a segment against a box, by sampling it)."""
    (_, x0, y0), (_, x1, y1) = vessel.track[0], vessel.track[-1]
    vx, vy = x1 - x0, y1 - y0
    x_min, x_max, y_min, y_max = area
    steps = 200
    for k in range(steps + 1):
        s = REACH_S * k / steps
        x, y = x0 + vx * s, y0 + vy * s
        if x_min - REACH_M <= x <= x_max + REACH_M and y_min - REACH_M <= y <= y_max + REACH_M:
            return True
        if vx == 0.0 and vy == 0.0:
            break
    return False


def departure_time(text: str, file: str, key: str = "departure",
                   line: int | None = None) -> datetime:
    """``departure`` (ISO 8601, UTC) as a timezone-aware datetime; bad input names the key."""
    try:
        when = datetime.fromisoformat(str(text).strip().replace("Z", "+00:00"))
    except ValueError:
        raise ScenarioError(file, Problem(key, f"not an ISO 8601 time: {text!r} (write it as "
                                          "2020-01-02T08:30:00Z, UTC)", line)) from None
    if when.tzinfo is None:
        return when.replace(tzinfo=UTC)
    return when.astimezone(UTC)


def offset(when: datetime, seconds: float) -> datetime:
    return when + timedelta(seconds=seconds)
