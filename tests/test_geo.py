"""Real places: the local ENU frame, lat/lon positions, polygon obstacles (non-convex, with
holes), obstacles from GeoJSON, and the six exports read back by the libraries their users
use (pymavlink, gpxpy, a GeoJSON validator, a YAML reader)."""

from __future__ import annotations

import json
import math
import re
import shutil
from pathlib import Path

import geojson as geojson_lib
import gpxpy
import numpy as np
import pytest
import shapely
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink import mavwp
from pyproj import Geod

from asvtraj.geometry.hull import hull_corners
from asvtraj.geometry.obstacles import Cylinder, Polygon, polygon_obstacles
from asvtraj.geometry.shapes import Box
from asvtraj.output.exports.mavlink import SPEED_FLOOR, SPEED_STEP
from asvtraj.output.exports.missions import ACCEPTANCE_RADIUS, path_samples
from asvtraj.output.exports.runs import RunFiles, read_trajectory
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.loader import load_scenario
from asvtraj.world.collision import World
from tests.helpers import dense_from_csv, read_csv

ROOT = Path(__file__).resolve().parents[1]
MARINA = ROOT / "scenarios" / "geo_marina.yaml"
FORMAT_FILES = ("mission.waypoints", "mission.plan", "route.gpx", "trajectory.geojson",
                "path.yaml", "moos.bhv")


# -- the frame ----------------------------------------------------------------------------


def test_local_frame_is_east_north_up_and_round_trips() -> None:
    frame = LocalFrame(63.4305, 10.3951)
    geod = Geod(ellps="WGS84")
    for dlat, dlon in ((0.004, 0.0), (0.0, 0.009), (-0.003, 0.006)):
        x, y = frame.point(63.4305 + dlat, 10.3951 + dlon)
        azimuth, _, distance = geod.inv(10.3951, 63.4305, 10.3951 + dlon, 63.4305 + dlat)
        assert math.hypot(x, y) == pytest.approx(distance, abs=2e-3)  # 0.5 km: mm
        # x east, y north: the compass bearing is 90 deg - atan2(y, x)
        bearing = math.degrees(math.atan2(x, y)) % 360
        assert bearing == pytest.approx(azimuth % 360, abs=1e-3)
        lat, lon = frame.to_geodetic(x, y)
        assert float(lat) == pytest.approx(63.4305 + dlat, abs=1e-10)
        assert float(lon) == pytest.approx(10.3951 + dlon, abs=1e-10)


# -- polygons in the world ------------------------------------------------------------------

L_PIER = [(2, 2), (8, 2), (8, 4), (4, 4), (4, 8), (2, 8)]
U_BASIN = [(10, 10), (16, 10), (16, 16), (15, 16), (15, 11), (11, 11), (11, 16), (10, 16)]


@settings(max_examples=200, deadline=None, derandomize=True)
@given(x=st.floats(0, 20), y=st.floats(0, 20), psi=st.floats(-4, 4), r=st.floats(0.05, 2))
def test_the_world_answers_polygons_as_shapely_does(x, y, psi, r) -> None:
    """Clearances of a point and of the hull, and disc checks, on an L-shaped pier and a
    U-shaped basin, held to shapely's exact answers (signs exactly, distances to 1e-6)."""
    obstacles = [polygon_obstacles(shapely.Polygon(p))[0] for p in (L_PIER, U_BASIN)]
    world = World(obstacles, Box(0, 20, 0, 20))
    shapes = [o.shape for o in obstacles]
    point = shapely.Point(x, y)
    exact = min(s.distance(point) for s in shapes)
    inside = any(s.contains(point) for s in shapes)
    if not inside:
        assert world.clearance((x, y)) == pytest.approx(exact, abs=1e-6)
    assert (world.clearance((x, y)) < 0) == inside or exact < 1e-9
    if abs(exact - r) > 1e-6:
        assert world.disc_free((x, y), r) == (not inside and exact > r)
    hull = shapely.Polygon(hull_corners([(x, y, psi)], 1.35, 0.98)[0])
    gap = min(s.distance(hull) for s in shapes)
    clearance = world.hull_clearance((x, y, psi), 1.35, 0.98)
    if gap > 1e-9:
        assert clearance == pytest.approx(gap, abs=1e-6)
    else:
        assert clearance <= 1e-9


def test_a_polygon_with_a_hole_leaves_its_water_free() -> None:
    ring = [(0, 0), (10, 0), (10, 10), (0, 10)]
    hole = [(3, 3), (7, 3), (7, 7), (3, 7)]
    lake = polygon_obstacles(shapely.Polygon(ring, [hole]))[0]
    world = World([lake], Box(-5, 15, -5, 15))
    assert world.clearance((5, 5)) == pytest.approx(2.0)
    assert world.disc_free((5, 5), 1.9) and not world.disc_free((5, 5), 2.1)
    assert world.clearance((1, 1)) < 0


# -- planning on polygons -----------------------------------------------------------------


def _hull_clear_of_shapes(folder: Path, scenario, current=(0.0, 0.0)) -> float:
    """The least clearance of the hull along the written trajectory from every obstacle,
    by shapely alone (polygons exactly, cylinders as discs)."""
    _, data = read_csv(folder / "trajectory.csv")
    _, x, _ = dense_from_csv(data, per=4, current=current)
    hulls = shapely.polygons(hull_corners(x[:, :3], scenario.vessel.length,
                                          scenario.vessel.width))
    least = math.inf
    for o in scenario.obstacles:
        shape = shapely.Point(o.center).buffer(o.radius, 256) if isinstance(o, Cylinder) \
            else (o.shape if isinstance(o, Polygon) else shapely.Polygon(o.corners))
        least = min(least, float(shapely.distance(shape, hulls).min()))
    return least


POLYGON_MAP = """\
name: polygons
area: {x: [0, 40], y: [0, 30]}
start: {x: 24, y: 15, heading_deg: 90}
goal: {x: 6, y: 26, heading_deg: 180}
obstacles:
  # an L-shaped pier
  - {type: polygon, points: [[4, 4], [20, 4], [20, 8], [9, 8], [9, 22], [4, 22]]}
  # a U-shaped basin open to the north; the boat starts in it
  - type: polygon
    points: [[19, 9], [29, 9], [29, 20], [26, 20], [26, 12], [22, 12], [22, 20], [19, 20]]
  - {type: cylinder, center: [14, 24], radius: 1.5}
"""


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_plans_leave_a_u_basin_and_round_an_l_pier(write, cli, tmp_path, objective) -> None:
    path = write(POLYGON_MAP, "polygons.yaml")
    result = cli("simulate", path, "--objective", objective, "--out", tmp_path / "out",
                 "--no-figures")
    assert result.exit_code == 0, result.output + result.stderr
    folder = tmp_path / "out" / "polygons" / objective
    scenario = load_scenario(path)
    assert _hull_clear_of_shapes(folder, scenario) > 0.0
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["verification"]["passed"]
    assert summary["experiment"]["closed_loop"]["collided"] is False
    assert [o["type"] for o in summary["obstacles"]] == ["polygon", "polygon", "cylinder"]


def test_a_boat_moored_along_an_l_pier_leaves_by_a_berth_leg(write, cli, tmp_path) -> None:
    """Alongside the pier's inner arm, nearer than the planner's disc: a straight leg out."""
    text = POLYGON_MAP.replace("start: {x: 24, y: 15, heading_deg: 90}",
                               "start: {x: 9.62, y: 14, heading_deg: 90}")
    path = write(text, "moored.yaml")
    result = cli("plan", path, "--objective", "min_control", "--out", tmp_path / "out",
                 "--no-figures")
    assert result.exit_code == 0, result.output + result.stderr
    summary = json.loads((tmp_path / "out" / "polygons" / "min_control" /
                          "summary.json").read_text())
    assert summary["frontend"]["departure"] is not None
    assert _hull_clear_of_shapes(tmp_path / "out" / "polygons" / "min_control",
                                 load_scenario(path)) > 0.0


# -- bad polygons and bad GeoJSON ---------------------------------------------------------

BASE = """\
name: bad
area: {x: [0, 20], y: [0, 20]}
start: {x: 2, y: 15, heading_deg: 0}
goal: {x: 18, y: 1, heading_deg: 0}
"""


@pytest.mark.parametrize("points, expected", [
    ("[[5, 5], [8, 8], [8, 5], [5, 8]]", r"obstacles\[0\]\.points: the edge from vertex 0 "
     r"\(5, 5\) crosses the edge from vertex 2 \(8, 5\)"),
    ("[[5, 5], [8, 5], [8, 5], [5, 8]]", r"obstacles\[0\]\.points: vertex 2 \(8, 5\) repeats "
     r"vertex 1"),
    ("[[5, 5], [6, 6], [7, 7]]", r"obstacles\[0\]\.points: the vertices enclose no area"),
    ("[[5, 5], [6, 6]]", r"obstacles\[0\]\.points: expected 3 values, got 2"),
    ("[{lat: 60, lon: 5}, [6, 6], [7, 5]]", r"obstacles\[0\]\.points\[0\]: lat/lon needs the "
     r"scenario's origin"),
])
def test_bad_polygons_are_refused_with_the_vertex(write, cli, points, expected) -> None:
    path = write(BASE + f"obstacles:\n  - {{type: polygon, points: {points}}}\n")
    for command in ("validate", "plan"):
        result = cli(command, path)
        assert result.exit_code == 2, result.output
        assert re.search(expected, result.stderr), result.stderr
        assert "Traceback" not in result.stderr


GEO_BASE = """\
name: geo
origin: {lat: 60.0, lon: 5.0}
area: {x: [0, 40], y: [0, 40]}
start: {x: 2, y: 35, heading_deg: 0}
goal: {x: 38, y: 2, heading_deg: 0}
obstacles_from: [chart.geojson]
"""


def _lonlat(frame: LocalFrame, points) -> list[list[float]]:
    lat, lon = frame.to_geodetic([p[0] for p in points], [p[1] for p in points])
    return [[float(b), float(a)] for a, b in zip(lat, lon, strict=True)]


@pytest.mark.parametrize("chart, expected", [
    ("{not json", r"chart\.geojson:1: not valid JSON"),
    ('{"type": "Topology"}', r"chart\.geojson: type: unknown GeoJSON type 'Topology'"),
    ('{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, '
     '"geometry": {"type": "Point", "coordinates": [5.0001, 60.0001]}}, {"type": "Feature", '
     '"properties": {"width": -1}, "geometry": {"type": "LineString", "coordinates": '
     '[[5.0001, 60.0001], [5.0002, 60.0002]]}}]}',
     r"chart\.geojson: features\[1\]: property 'width' must be a positive number"),
    ('{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, '
     '"geometry": {"type": "Polygon", "coordinates": [[[5.0001, 60.0001], [5.0003, 60.0003], '
     '[5.0003, 60.0001], [5.0001, 60.0003], [5.0001, 60.0001]]]}}]}',
     r"chart\.geojson: features\[0\]: invalid Polygon: Self-intersection"),
    ('{"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": '
     '[60.0, 95.0]}}', r"features\[0\]: coordinates outside"),
    ('{"type": "Feature", "properties": {}, "geometry": {"type": "Circle"}}',
     r"features\[0\]: geometry type 'Circle' is not supported"),
])
def test_bad_geojson_is_refused_with_the_feature(write, cli, chart, expected) -> None:
    write(chart, "chart.geojson")
    path = write(GEO_BASE)
    result = cli("validate", path)
    assert result.exit_code == 2, result.output
    assert re.search(expected, result.stderr), result.stderr
    assert "Traceback" not in result.stderr


def test_obstacles_from_needs_an_origin_and_a_file(write, cli) -> None:
    path = write(GEO_BASE.replace("origin: {lat: 60.0, lon: 5.0}\n", ""))
    result = cli("validate", path)
    assert result.exit_code == 2 and "obstacles_from: GeoJSON is in lat/lon" in result.stderr
    path = write(GEO_BASE)
    result = cli("validate", path)
    assert result.exit_code == 2 and "chart.geojson: no such file" in result.stderr


def test_geojson_features_are_clipped_to_the_area_or_dropped(write) -> None:
    frame = LocalFrame(60.0, 5.0)
    quay = [(-10, -10), (30, -10), (30, 5), (-10, 5)]  # crosses two edges
    features = [
        {"type": "Feature", "properties": {},
         "geometry": {"type": "Polygon", "coordinates": [_lonlat(frame, quay + quay[:1])]}},
        {"type": "Feature", "properties": {"width": 2},
         "geometry": {"type": "LineString", "coordinates": _lonlat(frame, [(20, 15),
                                                                           (20, 30)])}},
        {"type": "Feature", "properties": {"radius": 1.5},
         "geometry": {"type": "Point", "coordinates": _lonlat(frame, [(30, 30)])[0]}},
        {"type": "Feature", "properties": {"radius": 1},
         "geometry": {"type": "Point", "coordinates": _lonlat(frame, [(100, 100)])[0]}},
        {"type": "Feature", "properties": {},
         "geometry": {"type": "Polygon", "coordinates": [_lonlat(frame, [
             (60, 60), (70, 60), (70, 70), (60, 60)])]}},
    ]
    write(json.dumps({"type": "FeatureCollection", "features": features}), "chart.geojson")
    s = load_scenario(write(GEO_BASE.replace("start: {x: 2, y: 35", "start: {x: 2, y: 38")))
    assert len(s.obstacles) == 3  # the two outside the area are dropped
    clipped, jetty, buoy = s.obstacles
    box = Box.around(clipped.corners)
    assert (box.x_min, box.y_min) == pytest.approx((0.0, 0.0), abs=1e-6)
    assert (box.x_max, box.y_max) == pytest.approx((30.0, 5.0), abs=1e-3)
    assert jetty.area == pytest.approx(2 * 15, rel=1e-3)  # 2 m wide, flat ends
    assert isinstance(buoy, Cylinder) and buoy.radius == 1.5


# -- the geographic scenario and its six exports -----------------------------------------


CHELSEA = ROOT / "scenarios" / "chelsea_piers.yaml"  # real: NYC's shoreline and piers


@pytest.fixture(scope="module", params=[
    MARINA, pytest.param(CHELSEA, marks=pytest.mark.slow)], ids=["geo_marina", "chelsea_piers"])
def geo_run(request, tmp_path_factory) -> tuple[Path, Path]:
    """(the scenario, its planned objective's folder with every export)."""
    from typer.testing import CliRunner

    from asvtraj.cli import app

    path: Path = request.param
    out = tmp_path_factory.mktemp(path.stem)
    scenario = out / path.name
    shutil.copy(path, scenario)
    shutil.copy(path.with_suffix(".geojson"), out / path.with_suffix(".geojson").name)
    result = CliRunner().invoke(app, ["plan", str(scenario), "--objective", "min_control",
                                      "--out", str(out / "out"), "--export", "all", "--dt",
                                      "0.5", "--hold", "5", "--no-figures"],
                                catch_exceptions=False)
    assert result.exit_code == 0, result.output + result.stderr
    return path, out / "out" / path.stem / "min_control"


@pytest.fixture
def marina_run(geo_run) -> Path:
    return geo_run[1]


def _goal_latlon(path: Path) -> tuple[float, float]:
    m = re.search(r"goal: \{lat: ([-\d.]+), lon: ([-\d.]+)", path.read_text())
    return float(m.group(1)), float(m.group(2))


def test_the_geographic_scenario_plans_verifies_and_keeps_clear(geo_run, marina_run) -> None:
    s = load_scenario(geo_run[0])
    summary = json.loads((marina_run / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["verification"]["passed"]
    assert summary["origin"] == {"lat": s.origin.lat, "lon": s.origin.lon}
    assert _hull_clear_of_shapes(marina_run, s, s.environment.current) > 0.0
    assert any(o["type"] == "polygon" for o in summary["obstacles"])


def test_trajectory_csv_gains_lat_lon_beside_the_core_columns(geo_run, marina_run) -> None:
    header, data = read_csv(marina_run / "trajectory.csv")
    assert header[:15] == ["segment", "t", "x", "y", "psi", "u", "v", "r", "u_dot", "v_dot",
                           "r_dot", "tau_u", "tau_r", "F1", "F2"]
    assert header[15:] == ["lat", "lon"]
    lat, lon = load_scenario(geo_run[0]).origin.to_geodetic(data[:, 2], data[:, 3])
    assert np.abs(data[:, 15] - lat).max() < 1e-8 and np.abs(data[:, 16] - lon).max() < 1e-8
    goal = _goal_latlon(geo_run[0])
    assert data[-1, 15] == pytest.approx(goal[0], abs=1e-6)
    assert data[-1, 16] == pytest.approx(goal[1], abs=1e-6)


def test_every_export_is_written_and_ends_at_the_goal(geo_run, marina_run) -> None:
    for name in FORMAT_FILES:
        assert (marina_run / name).is_file(), name
    lat, lon = _goal_latlon(geo_run[0])
    # ArduPilot / QGC WPL 110, read by pymavlink
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(marina_run / "mission.waypoints"))
    items = [loader.wp(i) for i in range(count)]
    assert items[0].command == 16 and items[0].frame == 0  # home
    assert items[1].command == 178  # the first leg's speed
    # A speed change wherever the plan's speed changes: every leg sailed at the speed
    # commanded last, which is the leg's planned speed within SPEED_STEP.
    _, speeds = RunFiles.read(marina_run).mission
    commanded, leg = None, 0
    for w in items[1:]:
        if w.command == 178:
            commanded = w.param2
        else:
            leg += 1
            want = max(speeds[leg], SPEED_FLOOR)
            assert abs(commanded - want) <= max(SPEED_STEP * commanded, SPEED_FLOOR) + 1e-3
    assert leg == len(speeds) - 1
    navs = [w for w in items[2:] if w.command == 16]
    assert navs and all(w.frame == 3 for w in navs)
    assert navs[-1].x == pytest.approx(lat, abs=1e-6)
    assert navs[-1].y == pytest.approx(lon, abs=1e-6)
    end = read_csv(marina_run / "trajectory.csv")[1][-1]  # the plan's own end, to 1e-7 deg
    assert (navs[-1].x, navs[-1].y) == (pytest.approx(end[15], abs=1e-7),
                                        pytest.approx(end[16], abs=1e-7))
    assert navs[-1].param1 == 5  # --hold 5
    # QGroundControl plan
    plan = json.loads((marina_run / "mission.plan").read_text())
    assert plan["fileType"] == "Plan" and plan["mission"]["vehicleType"] == 11
    last = plan["mission"]["items"][-1]["params"]
    assert (last[4], last[5]) == (pytest.approx(lat, abs=1e-6), pytest.approx(lon, abs=1e-6))
    fences = plan["geoFence"]
    assert fences["polygons"][0]["inclusion"] is True  # the area
    summary = json.loads((marina_run / "summary.json").read_text())
    obstacles = summary["obstacles"]
    assert len(fences["polygons"]) - 1 + len(fences["circles"]) == len(obstacles)
    assert all(not f["inclusion"] for f in fences["polygons"][1:] + fences["circles"])
    # GPX, read by gpxpy
    gpx = gpxpy.parse((marina_run / "route.gpx").read_text())
    route, track = gpx.routes[0].points, gpx.tracks[0].segments[0].points
    assert route[-1].latitude == pytest.approx(lat, abs=1e-6)
    assert route[-1].longitude == pytest.approx(lon, abs=1e-6)
    assert track[-1].latitude == pytest.approx(lat, abs=1e-6)
    elapsed = (track[-1].time - track[0].time).total_seconds()
    assert elapsed == pytest.approx(summary["total_time"], abs=1e-3)
    # GeoJSON, validated
    collection = geojson_lib.loads((marina_run / "trajectory.geojson").read_text())
    assert collection.is_valid, collection.errors()
    kinds = [f["properties"]["kind"] for f in collection["features"]]
    assert kinds.count("trajectory") == 1 and kinds.count("obstacle") == len(obstacles)
    assert kinds.count("corridor") == len(summary["corridors"])
    line = collection["features"][0]
    assert line["geometry"]["coordinates"][-1] == [pytest.approx(lon, abs=1e-6),
                                                   pytest.approx(lat, abs=1e-6)]
    assert len(line["properties"]["times_s"]) == len(line["geometry"]["coordinates"])
    for f in collection["features"]:
        if f["geometry"]["type"] == "Polygon":  # RFC 7946: exteriors anticlockwise
            assert shapely.LinearRing(f["geometry"]["coordinates"][0]).is_ccw
    # ROS 2 nav_msgs/Path
    path = yaml.safe_load((marina_run / "path.yaml").read_text())
    assert path["header"]["frame_id"] == "map" and set(path["header"]["stamp"]) == {"sec",
                                                                                    "nanosec"}
    end = path["poses"][-1]["pose"]
    goal = load_scenario(geo_run[0]).goal
    assert (end["position"]["x"], end["position"]["y"]) == (pytest.approx(goal.x, abs=1e-5),
                                                            pytest.approx(goal.y, abs=1e-5))
    q = end["orientation"]
    assert q["x"] == q["y"] == 0.0 and q["z"] ** 2 + q["w"] ** 2 == pytest.approx(1.0)
    psi_end = read_csv(marina_run / "trajectory.csv")[1][-1, 4]  # into the current, at rest
    assert math.cos(2 * math.atan2(q["z"], q["w"]) - psi_end) == pytest.approx(1.0)
    stamps = [p["header"]["stamp"]["sec"] + 1e-9 * p["header"]["stamp"]["nanosec"]
              for p in path["poses"]]
    assert np.all(np.diff(stamps) > 0)
    # MOOS-IvP waypoint behaviour
    text = (marina_run / "moos.bhv").read_text()
    points = re.search(r"points\s*=\s*(\S+)", text).group(1).split(":")
    x, y = (float(v) for v in points[-1].split(","))
    assert (x, y) == (pytest.approx(goal.x, abs=0.01), pytest.approx(goal.y, abs=0.01))
    assert re.search(r"Behavior = BHV_Waypoint", text) and re.search(r"speed\s*=\s*[\d.]+", text)


def test_mission_waypoints_keep_to_the_planned_path(geo_run, marina_run) -> None:
    """Straight legs between the mission's waypoints stay within the run's tolerance of the
    planned centre path (outside the acceptance circles, where the autopilot counts a
    waypoint reached, and the sampling's step beyond them), and no two waypoints lie within
    one acceptance radius: an autopilot would skip the second (geo_marina's last three did)."""
    run = RunFiles.read(marina_run)
    points, speeds = run.mission
    _, x, _, _ = run.trajectory.dense(40)
    step = path_samples(run.trajectory)[3]
    legs = shapely.LineString(points)
    away = np.min(np.linalg.norm(x[:, None, :2] - points[None], axis=2), axis=1) > \
        ACCEPTANCE_RADIUS + step
    assert float(shapely.distance(legs, shapely.points(x[away, :2])).max()) <= \
        run.tolerance + 1e-9
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert steps.min() >= ACCEPTANCE_RADIUS
    assert np.allclose(points[-1], x[-1, :2], atol=1e-9)
    assert np.all(speeds > 0) and speeds.max() <= 1.7


def test_the_resampled_trajectory_has_a_fixed_step(geo_run, marina_run) -> None:
    header, data = read_csv(marina_run / "trajectory_resampled.csv")
    assert header[:15] == read_csv(marina_run / "trajectory.csv")[0][:15]
    steps = np.diff(data[:, 1])
    assert np.allclose(steps[:-1], 0.5, atol=1e-9) and 0 < steps[-1] <= 0.5 + 1e-9
    trajectory = read_trajectory(marina_run / "trajectory.csv",
                                 load_scenario(geo_run[0]).environment.current)
    x, F, _ = trajectory.sample(data[:, 1])  # noqa: N806
    assert np.abs(data[:, 2:8] - x).max() < 1e-6 and np.abs(data[:, 13:15] - F).max() < 1e-6


def test_export_command_rewrites_the_same_files(marina_run, cli, tmp_path) -> None:
    copy = tmp_path / "run"
    shutil.copytree(marina_run, copy)
    for name in FORMAT_FILES:
        (copy / name).unlink()
    result = cli("export", copy, "--format", "all", "--hold", "5")
    assert result.exit_code == 0, result.stderr
    for name in FORMAT_FILES:
        assert (copy / name).read_text() == (marina_run / name).read_text(), name


def test_geographic_exports_need_an_origin(cli, tmp_path) -> None:
    out = tmp_path / "out"
    result = cli("plan", ROOT / "scenarios" / "paper_fixed.yaml", "--export", "gpx,ros2",
                 "--out", out)
    assert result.exit_code == 2
    assert "gpx needs the scenario's origin" in result.stderr and not out.exists()
    result = cli("plan", ROOT / "scenarios" / "paper_fixed.yaml", "--export", "ros2,moos",
                 "--objective", "min_control", "--out", out, "--no-figures")
    assert result.exit_code == 0, result.stderr
    folder = out / "paper_fixed" / "min_control"
    assert (folder / "path.yaml").is_file() and (folder / "moos.bhv").is_file()
    result = cli("export", folder, "--format", "qgc")
    assert result.exit_code == 2 and "qgc needs the scenario's origin" in result.stderr
    # No --format: every format this run allows, the skipped ones named; --dt works too.
    for name in ("path.yaml", "moos.bhv"):
        (folder / name).unlink()
    result = cli("export", folder, "--dt", "0.5")
    assert result.exit_code == 0, result.stderr
    assert "skipped ardupilot, qgc, gpx, geojson" in result.stderr
    assert {p.name for p in folder.iterdir()} >= {"path.yaml", "moos.bhv",
                                                  "trajectory_resampled.csv"}
    assert not (folder / "route.gpx").exists() and not (folder / "mission.plan").exists()
    result = cli("export", folder, "--format", "kml")
    assert result.exit_code == 2 and "unknown export format kml" in result.stderr


def test_a_failed_run_has_nothing_to_export(cli, tmp_path, write) -> None:
    walled = write(BASE + "obstacles:\n  - {type: cuboid, center: [18, 3], size: [30, 0.5]}\n"
                   "  - {type: cuboid, center: [10, 3], size: [0.5, 6.5]}\n"
                   "planner: {iterations: 300}\n")
    cli("plan", walled, "--out", tmp_path / "out", "--no-figures")
    folder = tmp_path / "out" / "bad" / "min_control"
    assert (folder / "summary.json").is_file() and not (folder / "trajectory.csv").exists()
    result = cli("export", folder, "--format", "ros2")
    assert result.exit_code == 2 and "nothing to export" in result.stderr
