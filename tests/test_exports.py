"""The exports a user hands on: times that start at the scenario's ``departure`` (read back
by gpxpy, the geojson package and a YAML reader), whether the plan or ``asvtraj export``
wrote them; missions of the fewest waypoints whose legs keep within a tolerance of the plan
(checked both ways with shapely), with the speed of each leg."""

from __future__ import annotations

import json
import re
import shutil
from datetime import UTC, datetime, timedelta
from pathlib import Path

import geojson as geojson_lib
import gpxpy
import numpy as np
import pytest
import shapely
import yaml
from pymavlink import mavwp

from asvtraj.output.exports.missions import ACCEPTANCE_RADIUS, path_samples
from asvtraj.output.exports.runs import RunFiles
from tests.helpers import dense_from_csv, read_csv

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


# -- the mission an autopilot sails -----------------------------------------------------


def _nav_waypoints(path: Path) -> list:
    """The NAV_WAYPOINT items of a mission.waypoints, read by pymavlink."""
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(path))
    return [w for w in (loader.wp(i) for i in range(1, count)) if w.command == 16]


def _strays(folder: Path, tolerance: float) -> tuple[float, float]:
    """How far the path strays from the mission's legs, and the legs from the path (m), away
    from the acceptance circles (and the sampling's step beyond them), recomputed with
    shapely on trajectory.csv sampled 100 times a knot interval."""
    run = RunFiles.read(folder, tolerance)
    points, _ = run.mission
    data = read_csv(folder / "trajectory.csv")[1]
    summary = json.loads((folder / "summary.json").read_text())
    current = summary["environment"]["current_vector"]
    _, x, _ = dense_from_csv(data, per=100, current=current)
    reach = ACCEPTANCE_RADIUS + path_samples(run.trajectory)[3]

    def away(p: np.ndarray) -> np.ndarray:
        return np.min(np.linalg.norm(p[:, None, :] - points[None], axis=2), axis=1) > reach

    along = [a + (b - a) * w for a, b in zip(points[:-1], points[1:], strict=True)
             for w in np.linspace(0.0, 1.0, max(2, int(np.hypot(*(b - a)) / 0.005)))]
    on_legs = np.array(along)
    off_path = _farthest(points, x[away(x[:, :2]), :2])
    off_legs = _farthest(x[:, :2], on_legs[away(on_legs)])
    return off_path, off_legs


def _farthest(polyline: np.ndarray, points: np.ndarray) -> float:
    """The largest distance of ``points`` from the ``polyline`` (shapely's exact distance
    to the nearest of its pieces, found through an R-tree)."""
    pieces = shapely.linestrings(np.stack([polyline[:-1], polyline[1:]], axis=1))
    _, distance = shapely.STRtree(pieces).query_nearest(shapely.points(points),
                                                        return_distance=True)
    return float(distance.max())


@pytest.mark.parametrize("tolerance", [None, 0.05])
def test_mission_legs_keep_within_the_tolerance_of_the_plan(departed, tolerance) -> None:
    """Both ways: the planned path within the tolerance of the legs, and the legs within it
    of the path (to 1 mm, what a polyline of 100 points a knot interval leaves)."""
    run = RunFiles.read(departed, tolerance)
    summary = run.summary
    if tolerance is None:  # half what the plan keeps beyond the hull, up to the margin
        margin = summary["frontend"]["margins"]["wanted"]
        want = max(0.5 * min(margin, summary["min_hull_clearance"]),
                   0.02 * summary["vessel"]["width"])
        assert run.tolerance == pytest.approx(want) and run.tolerance == pytest.approx(0.15)
    off_path, off_legs = _strays(departed, run.tolerance)
    assert off_path <= run.tolerance + 1e-9
    assert off_legs <= run.tolerance + 1e-3
    points, speeds = run.mission
    assert np.linalg.norm(np.diff(points, axis=0), axis=1).min() >= ACCEPTANCE_RADIUS
    # Each leg's speed sails it in the plan's time: the mission takes the plan's total time.
    legs = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert float(np.sum(legs / speeds[1:])) == pytest.approx(summary["total_time"], rel=1e-9)


def test_a_tighter_tolerance_keeps_at_least_the_waypoints(departed, cli, tmp_path) -> None:
    """Through ``asvtraj export --mission-tolerance``: each tighter tolerance writes at least
    as many NAV_WAYPOINTs as a looser one, and more than the default at 0.02 m."""
    copy = tmp_path / "run"
    shutil.copytree(departed, copy)
    counts = []
    for tolerance in ("1.0", "0.3", "0.15", "0.05", "0.02"):
        result = cli("export", copy, "--format", "ardupilot", "--mission-tolerance", tolerance)
        assert result.exit_code == 0, result.stderr
        counts.append(len(_nav_waypoints(copy / "mission.waypoints")))
    assert counts == sorted(counts) and counts[-1] > counts[2], counts
    assert counts[2] == len(_nav_waypoints(departed / "mission.waypoints"))  # the default
    result = cli("export", copy, "--format", "ardupilot", "--mission-tolerance", "0")
    assert result.exit_code == 2 and "--mission-tolerance" in result.stderr


STRAIGHT = """\
name: straight
origin: {lat: 60.0, lon: 5.0}
area: {x: [0, 220], y: [0, 30]}
start: {x: 5, y: 15, heading_deg: 0}
goal: {x: 215, y: 15, heading_deg: 0}
"""


def test_a_long_straight_run_is_a_few_waypoints(cli, write, tmp_path) -> None:
    """210 m in open water: a handful of waypoints (the mission split it every 10 m, 22
    waypoints), the speed commanded before the first leg, every leg within the tolerance."""
    scenario = write(STRAIGHT)
    result = cli("plan", scenario, "--objective", "min_control", "--out", tmp_path / "out",
                 "--export", "ardupilot,qgc,moos", "--mission-tolerance", "0.1",
                 "--no-figures")
    assert result.exit_code == 0, result.stderr
    folder = tmp_path / "out" / "straight" / "min_control"
    navs = _nav_waypoints(folder / "mission.waypoints")
    assert 1 <= len(navs) <= 4, len(navs)
    plan = json.loads((folder / "mission.plan").read_text())
    assert sum(item["command"] == 16 for item in plan["mission"]["items"]) == len(navs)
    assert plan["mission"]["items"][0]["command"] == 178  # DO_CHANGE_SPEED first
    points = re.search(r"points\s*=\s*(\S+)", (folder / "moos.bhv").read_text()).group(1)
    assert len(points.split(":")) == len(navs)
    off_path, off_legs = _strays(folder, 0.1)
    assert off_path <= 0.1 + 1e-9 and off_legs <= 0.1 + 1e-3
