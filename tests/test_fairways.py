"""Narrow channels and fairways (``colregs.fairways``, COLREGs Rule 9): the key is read and
refused where bad; a plan along a fairway keeps to its starboard half (recomputed from the
trajectory's own positions); a crossing's angle is measured and squared where the water is
free; a larger vessel in a fairway is given way to; scenarios without fairways are as they
were."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import asvtraj
from asvtraj.errors import ScenarioError
from asvtraj.scenario.fairway_reader import long_axis
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.traffic.encounters import EncounterKind

from .conftest import ROOT, SCENARIOS

CHANNEL = """\
name: channel
area: {x: [0, 60], y: [0, 30]}
start: {x: START_X, y: 15, heading_deg: HEADING}
goal: {x: GOAL_X, y: 15, heading_deg: HEADING}
obstacles:
  - {type: cuboid, center: [30, 2], size: [60, 4]}
  - {type: cuboid, center: [30, 28], size: [60, 4]}
colregs:
  fairways: [{name: channel, polygon: [[0, 7], [60, 7], [60, 23], [0, 23]]}]
"""


def _channel(write, east: bool) -> asvtraj.Scenario:
    text = CHANNEL.replace("START_X", "4" if east else "56").replace(
        "GOAL_X", "56" if east else "4").replace("HEADING", "0" if east else "180")
    return asvtraj.load(write(text))


def _base(colregs: str, extra: str = "") -> dict:
    import yaml
    return yaml.safe_load("name: t\narea: {x: [0, 40], y: [0, 40]}\n"
                          "start: {x: 5, y: 20, heading_deg: 0}\n"
                          "goal: {x: 35, y: 20, heading_deg: 0}\n" + extra +
                          f"colregs: {colregs}\n")


# --- the key ------------------------------------------------------------------------------

def test_fairways_are_read_with_their_axis_and_lat_lon_points() -> None:
    s = parse_scenario(_base("{fairways: [{polygon: [[0, 15], [40, 25], [40, 30], [0, 20]]},"
                             " {name: cut, polygon: [[10, 0], [14, 0], [14, 40], [10, 40]],"
                             " direction_deg: 90, one_way: true}]}"))
    first, cut = s.colregs.fairways
    assert first.name == "fairways[0]" and not first.axis_given
    # the long axis of a parallelogram leaning 10 m in 40 m
    assert math.degrees(first.axis) == pytest.approx(math.degrees(math.atan2(10, 40)), abs=2)
    assert cut.one_way and cut.axis_given and math.degrees(cut.axis) == pytest.approx(90.0)
    geo = parse_scenario(_base("{fairways: [{polygon: [{lat: 63.4400, lon: 10.4000}, "
                               "{lat: 63.4400, lon: 10.4006}, {lat: 63.4402, lon: 10.4006}, "
                               "{lat: 63.4402, lon: 10.4000}]}]}",
                               "origin: {lat: 63.4400, lon: 10.4000}\n"))
    xs, ys = zip(*geo.colregs.fairways[0].polygon, strict=True)
    assert max(xs) == pytest.approx(30.0, abs=0.3) and max(ys) == pytest.approx(22.3, abs=0.3)


@pytest.mark.parametrize(("colregs", "key", "words"), [
    ("{fairways: [{name: x}]}", "colregs.fairways[0]", "polygon"),
    ("{fairways: [{polygon: [[0, 0], [1, 0], [1, 1]], chart_layer: FAIRWY}]}",
     "colregs.fairways[0]", "one of the two"),
    ("{fairways: [{chart_layer: FAIRWY}]}", "colregs.fairways[0].chart_layer", "charts_from"),
    ("{fairways: [{polygon: [[0, 0], [10, 10], [10, 0], [0, 10]]}]}",
     "colregs.fairways[0].polygon", "crosses"),
    ("{fairways: [{polygon: [[0, 0], [10, 0], [10, 5]], one_way: true}]}",
     "colregs.fairways[0].one_way", "direction_deg"),
    ("{fairways: [{polygon: [[100, 100], [110, 100], [110, 110]]}]}",
     "colregs.fairways[0].polygon", "outside the area"),
    ("{fairways: [{polygon: [{lat: 1, lon: 1}, {lat: 1, lon: 2}, {lat: 2, lon: 2}]}]}",
     "colregs.fairways[0].polygon[0]", "origin"),
    ("{fairways: [{polygon: [[0, 0], [10, 0], [10, 5]], widht: 3}]}",
     "colregs.fairways[0].widht", ""),
    ("{fairways: [{polygon: [[0, 0], [10, 0]]}]}", "colregs.fairways[0].polygon", ""),
])
def test_bad_fairways_are_refused_naming_the_key(colregs, key, words) -> None:
    with pytest.raises(ScenarioError) as caught:
        parse_scenario(_base(colregs), "s.yaml")
    keys = [p.key for p in caught.value.problems]
    assert key in keys, keys
    assert words in str(caught.value)


def test_a_bad_fairway_names_file_line_and_key(write, cli) -> None:
    path = write("name: t\narea: {x: [0, 40], y: [0, 40]}\nstart: {x: 5, y: 20}\n"
                 "goal: {x: 35, y: 20}\ncolregs:\n  fairways:\n"
                 "    - {chart_layer: FAIRWY}\n")
    result = cli("validate", str(path))
    assert result.exit_code == 2
    assert f"{path}:7: colregs.fairways[0].chart_layer" in result.stderr + result.stdout


def test_a_chart_layer_is_read_as_fairways_not_obstacles(tmp_path) -> None:
    gpd = pytest.importorskip("geopandas")
    shapely = pytest.importorskip("shapely")
    chart = tmp_path / "chart.gpkg"
    lat0, lon0 = 63.44, 10.40
    dlat, dlon = 1.0 / 111_300, 1.0 / (111_300 * math.cos(math.radians(lat0)))

    def box(x0, y0, x1, y1):
        return shapely.box(lon0 + x0 * dlon, lat0 + y0 * dlat, lon0 + x1 * dlon, lat0 + y1 * dlat)

    gpd.GeoDataFrame({"name": ["pier"]}, geometry=[box(18, 0, 22, 8)], crs="EPSG:4326").to_file(
        chart, layer="land")
    gpd.GeoDataFrame({"OBJNAM": ["Lead"]}, geometry=[box(0, 12, 40, 28)],
                     crs="EPSG:4326").to_file(chart, layer="FAIRWY")
    text = ("name: t\norigin: {lat: 63.44, lon: 10.40}\narea: {x: [0, 40], y: [0, 40]}\n"
            "start: {x: 5, y: 20}\ngoal: {x: 35, y: 20}\ncharts_from: [chart.gpkg]\n"
            "colregs: {fairways: [{chart_layer: FAIRWY}]}\n")
    (tmp_path / "s.yaml").write_text(text)
    s = load_scenario(tmp_path / "s.yaml")
    (f,) = s.colregs.fairways
    assert f.name == "Lead" and "FAIRWY" in f.source
    assert math.degrees(f.axis) == pytest.approx(0.0, abs=1.0)
    assert len(s.obstacles) == 1  # the pier; the fairway is no obstacle
    (tmp_path / "s.yaml").write_text(text.replace("chart_layer: FAIRWY", "chart_layer: DWRTCL"))
    with pytest.raises(ScenarioError, match="FAIRWY"):  # the layers it has
        load_scenario(tmp_path / "s.yaml")


def test_long_axis() -> None:
    import shapely
    assert math.degrees(long_axis(shapely.box(0, 0, 3, 30))) == pytest.approx(90.0)
    assert math.degrees(long_axis(shapely.box(0, 0, 30, 3))) == pytest.approx(0.0, abs=1e-9)


# --- acting on it -------------------------------------------------------------------------

@pytest.mark.parametrize("east", [True, False])
def test_a_plan_along_a_fairway_keeps_to_its_starboard_half(write, east) -> None:
    result = asvtraj.plan(_channel(write, east), "min_control")
    assert result.ok, result.reason
    tr = result.trajectory
    x, y, psi = np.asarray(tr.x), np.asarray(tr.y), np.asarray(tr.psi)
    inside = (y > 7) & (y < 23) & (np.abs(np.cos(psi)) > math.cos(math.radians(45)))
    # the centreline is y = 15; the starboard side is south sailing east, north sailing west
    into = (15.0 - y) if east else (y - 15.0)
    assert inside.mean() > 0.9
    assert (into[inside] >= -1e-3).all()
    middle = inside & (x > 15) & (x < 45)  # away from the ends on the centreline
    beam = result.run.scenario.vessel.width
    assert (into[middle] >= 0.5 * beam - 0.02).all(), into[middle].min()
    (record,) = result.summary["colregs"]["fairways"]
    assert record["relation"] == "along" and record["starboard_share"] == pytest.approx(1.0)
    assert "starboard side" in record["verdict"]
    assert record["frontend"]["moved_to_starboard"] == 1


def test_too_narrow_a_starboard_half_is_not_held_and_the_verdict_says_so(write) -> None:
    text = CHANNEL.replace("START_X", "4").replace("GOAL_X", "40").replace("HEADING", "0")
    text = text.replace("[[0, 7], [60, 7], [60, 23], [0, 23]]",
                        "[[0, 14.2], [60, 14.2], [60, 15.8], [0, 15.8]]")
    result = asvtraj.plan(asvtraj.load(write(text)), "min_control")
    assert result.ok, result.reason
    (record,) = result.summary["colregs"]["fairways"]
    assert record["narrow_s"] > 0 and "narrower than the hull" in record["verdict"]
    assert result.run.problem is not None
    from asvtraj.backend.colregs import window_fairways
    assert window_fairways(result.run.problem, 0, result.run.problem.count) == ()


CROSSING = """\
name: crossing
area: {x: [0, 40], y: [0, 40]}
start: {x: SX, y: 4, heading_deg: 90}
goal: {x: GX, y: 36, heading_deg: 90}
colregs:
  fairways: [{name: lead, polygon: [[0, 15], [40, 15], [40, 25], [0, 25]]}]
"""


def test_an_oblique_crossing_is_squared_and_its_angle_measured(write) -> None:
    s = asvtraj.load(write(CROSSING.replace("SX", "8").replace("GX", "32")))
    result = asvtraj.plan(s, "min_control")
    assert result.ok, result.reason
    (record,) = result.summary["colregs"]["fairways"]
    assert record["relation"] == "crossing"
    # the straight line crosses at atan(32 / 24) = 53 deg; the plan much squarer
    assert record["least_crossing_angle_deg"] >= 75.0
    assert record["frontend"]["crossings_squared"] == 1
    # recomputed: the course made good between the samples either side of the fairway
    tr = result.trajectory
    y = np.asarray(tr.y)
    i, j = np.argmax(y > 15), np.argmax(y > 25)
    d = np.array([tr.x[j] - tr.x[i - 1], tr.y[j] - tr.y[i - 1]])
    angle = math.degrees(math.atan2(abs(d[1]), abs(d[0])))
    assert angle == pytest.approx(record["least_crossing_angle_deg"], abs=5.0)


def test_a_larger_vessel_in_a_fairway_is_given_way_to(write) -> None:
    """Crossing a fairway with a larger vessel coming along it from port: by Rules 15 and
    17 own ship would stand on; by Rule 9(b) it gives way, and passes astern."""
    text = CROSSING.replace("SX", "20").replace("GX", "20") + (
        "traffic:\n  - {name: ship, x: 4, y: 20, heading_deg: 0, speed: 0.6, length: 8, "
        "width: 2.5}\n")
    result = asvtraj.plan(asvtraj.load(write(text)), "min_control")
    assert result.ok, result.reason
    (vessel,) = result.summary["traffic"]
    assert vessel["encounter"] == EncounterKind.CROSSING_GIVE_WAY
    assert vessel["encounter_by_rules_13_17"] == EncounterKind.CROSSING_STAND_ON
    assert vessel["fairway"] == "lead" and "Rule 9(b)" in vessel["rule_9"]
    assert vessel["rules"]["compliant"]
    # astern of it: own ship crosses its track (y = 20) after the ship has passed x = 20
    tr = result.trajectory
    k = int(np.argmax(np.asarray(tr.y) >= 20.0))
    ship_x = 4 + 0.6 * tr.t[k]
    assert ship_x - 0.5 * 8 > tr.x[k]
    (record,) = result.summary["colregs"]["fairways"]
    assert record["larger_vessels"] == [{"name": "ship", "not_impeded": True, "broken": None}]
    assert "Rule 9(b)" in record["verdict"]
    # the same vessel, shorter than own ship: stand on as Rule 17 says
    small = text.replace("length: 8, width: 2.5", "length: 1.2, width: 0.5")
    plans = asvtraj.load(write(small, "small.yaml"))
    from asvtraj.frontend.timing import encounters_before_planning
    from asvtraj.world.collision import build_world
    found = encounters_before_planning(plans, build_world(plans))
    assert found is not None and found[1][0].kind is EncounterKind.CROSSING_STAND_ON


def test_the_shipped_fairway_scenario_plans_on_the_starboard_side(tmp_path, cli) -> None:
    result = cli("plan", str(SCENARIOS / "fairway.yaml"), "--out", str(tmp_path))
    assert result.exit_code == 0, result.stdout
    assert "fairways: channel: along it" in result.stdout
    summary = json.loads((tmp_path / "fairway" / "min_control" / "summary.json").read_text())
    (record,) = summary["colregs"]["fairways"]
    assert record["starboard_share"] == pytest.approx(1.0)
    assert summary["traffic"][0]["rules"]["compliant"]
    out = cli("validate", str(SCENARIOS / "fairway.yaml"))
    assert "fairway   channel:" in out.stdout


def test_without_fairways_nothing_is_added() -> None:
    s = load_scenario(ROOT / "scenarios" / "paper.yaml")
    assert s.colregs.fairways == ()
