"""The exports a user hands on: times that start at the scenario's ``departure`` (read back
by gpxpy, the geojson package and a YAML reader), whether the plan or ``asvtraj export``
wrote them."""

from __future__ import annotations

import json
import shutil
from datetime import UTC, datetime, timedelta
from pathlib import Path

import geojson as geojson_lib
import gpxpy
import pytest
import yaml

from .conftest import SCENARIOS

MARINA = SCENARIOS / "geo_marina.yaml"
DEPARTURE = datetime(2020, 1, 1, 13, 40, tzinfo=UTC)
TIMED = ("route.gpx", "trajectory.geojson", "path.yaml")


def _copy_marina(folder: Path, extra: str = "", name: str = "geo_marina") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(MARINA.with_suffix(".geojson"), folder / MARINA.with_suffix(".geojson").name)
    text = MARINA.read_text().replace("name: geo_marina", f"name: {name}")
    path = folder / f"{name}.yaml"
    path.write_text(text + extra)
    return path


@pytest.fixture(scope="module")
def departed(tmp_path_factory) -> Path:
    """geo_marina with ``departure: 2020-01-01T13:40:00Z``, planned with every export."""
    from typer.testing import CliRunner

    from asvtraj.cli import app

    root = tmp_path_factory.mktemp("departed")
    scenario = _copy_marina(root, "departure: 2020-01-01T13:40:00Z\n", "departed")
    result = CliRunner().invoke(app, ["plan", str(scenario), "--objective", "min_control",
                                      "--out", str(root / "out"), "--export", "all",
                                      "--no-figures"], catch_exceptions=False)
    assert result.exit_code == 0, result.output + result.stderr
    return root / "out" / "departed" / "min_control"


def _stamp(s: dict) -> datetime:
    return datetime.fromtimestamp(s["sec"], UTC) + timedelta(microseconds=s["nanosec"] / 1e3)


def _times(folder: Path) -> dict[str, tuple[datetime, datetime]]:
    """The first and last time of each timed export, read by its users' readers."""
    track = gpxpy.parse((folder / "route.gpx").read_text()).tracks[0].segments[0].points
    collection = geojson_lib.loads((folder / "trajectory.geojson").read_text())
    assert collection.is_valid, collection.errors()
    line = next(f for f in collection["features"] if f["properties"]["kind"] == "trajectory")
    times = line["properties"]["times"]
    assert len(times) == len(line["geometry"]["coordinates"]) == len(track)
    iso = [datetime.fromisoformat(t.replace("Z", "+00:00")) for t in (times[0], times[-1])]
    path = yaml.safe_load((folder / "path.yaml").read_text())
    assert _stamp(path["header"]["stamp"]) == _stamp(path["poses"][0]["header"]["stamp"])
    return {"route.gpx": (track[0].time, track[-1].time), "trajectory.geojson": tuple(iso),
            "path.yaml": (_stamp(path["poses"][0]["header"]["stamp"]),
                          _stamp(path["poses"][-1]["header"]["stamp"]))}


def test_every_timed_export_starts_at_the_departure(departed) -> None:
    summary = json.loads((departed / "summary.json").read_text())
    assert summary["departure"] == "2020-01-01T13:40:00Z"  # kept without traffic too
    end = DEPARTURE + timedelta(seconds=summary["total_time"])
    for name, (first, last) in _times(departed).items():
        assert first == DEPARTURE, name
        assert abs((last - end).total_seconds()) <= 1e-3, name  # GPX and GeoJSON: ms
    gpx = gpxpy.parse((departed / "route.gpx").read_text())
    assert gpx.time == DEPARTURE


def test_export_finds_the_departure_in_the_run_folder(departed, cli, tmp_path) -> None:
    """``asvtraj export RUN_DIR`` writes the same times as ``plan --export`` did, from the
    departure summary.json keeps; ``--departure`` moves them, a bad one writes nothing."""
    copy = tmp_path / "run"
    shutil.copytree(departed, copy)
    for name in TIMED:
        (copy / name).unlink()
    result = cli("export", copy, "--format", "gpx,geojson,ros2")
    assert result.exit_code == 0, result.stderr
    for name in TIMED:
        assert (copy / name).read_text() == (departed / name).read_text(), name
    result = cli("export", copy, "--format", "gpx,geojson,ros2", "--departure",
                 "2021-06-01T10:00:00+02:00")
    assert result.exit_code == 0, result.stderr
    later = datetime(2021, 6, 1, 8, 0, tzinfo=UTC)
    assert all(first == later for first, _ in _times(copy).values())
    before = {name: (copy / name).read_text() for name in TIMED}
    result = cli("export", copy, "--format", "ros2", "--departure", "soon")
    assert result.exit_code == 2 and "not an ISO 8601 time" in result.stderr
    assert {name: (copy / name).read_text() for name in TIMED} == before


def test_without_a_departure_times_count_from_the_start(cli, tmp_path) -> None:
    """No departure: GPX from 1970-01-01, GeoJSON with seconds only, ROS 2 stamps from 0."""
    scenario = _copy_marina(tmp_path)
    result = cli("plan", scenario, "--objective", "min_control", "--out", tmp_path / "out",
                 "--export", "gpx,geojson,ros2", "--no-figures")
    assert result.exit_code == 0, result.stderr
    folder = tmp_path / "out" / "geo_marina" / "min_control"
    assert "departure" not in json.loads((folder / "summary.json").read_text())
    track = gpxpy.parse((folder / "route.gpx").read_text()).tracks[0].segments[0].points
    assert track[0].time == datetime(1970, 1, 1, tzinfo=UTC)
    line = json.loads((folder / "trajectory.geojson").read_text())["features"][0]
    assert "times" not in line["properties"] and line["properties"]["times_s"][0] == 0.0
    path = yaml.safe_load((folder / "path.yaml").read_text())
    assert path["poses"][0]["header"]["stamp"] == {"sec": 0, "nanosec": 0}
