"""Traffic that stays in the water: a vessel whose predicted hull runs over a pier is warned
about with the interval (checked against the interval worked out by hand from the
geometry) and recorded in ``summary.json``; one in open water records ``[]``; water too
shallow for a vessel's draught counts, water deep enough for it does not; an AIS vessel
heading for a quay is stopped where it would ground, and the plan keeps clear of it there;
and every shipped scenario's traffic is in the water."""

from __future__ import annotations

import json
import re
from datetime import UTC, datetime

import numpy as np
import pytest
import shapely

from asvtraj.api import load, plan
from asvtraj.frontend.stages import front_end
from asvtraj.geometry.obstacles import Polygon, polygon_obstacles
from asvtraj.scenario.ais import KNOT, read, vessels_at
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.grounding import (
    REFINE_S,
    SAMPLE_S,
    ChartWater,
    keep_afloat,
)
from asvtraj.scenario.records import DRAUGHT_PER_LENGTH, TrafficVessel
from asvtraj.scenario.tracks import footprints, positions
from asvtraj.traffic.clearance import hull_to_hull
from asvtraj.world.collision import build_world

from .conftest import ROOT, SCENARIOS

AIS = ROOT.parent / "shared" / "data" / "ais"

# A cuboid pier across a ferry's course, and a launch well clear of it; own ship's short
# run along the south edge meets neither.
PIER = """\
name: pier
area: {x: [0, 100], y: [-30, 30]}
start: {x: 5, y: -25, heading_deg: 0}
goal: {x: 25, y: -25, heading_deg: 0}
obstacles: [{type: cuboid, center: [50, 10], size: [4, 30]}]
traffic:
  - {name: ferry, x: 10, y: 10, heading_deg: 0, speed: 2, length: 6, width: 2}
  - {name: launch, x: 10, y: -10, heading_deg: 0, speed: 0.5, length: 4, width: 1.6}
"""


def _by_hand() -> tuple[float, float]:
    """When the ferry's 6 x 2 m hull, sailing east along y = 10 from x = 10 at 2 m/s, overlaps
    the 4 x 30 m pier centred on (50, 10): while its centre is within (6 + 4) / 2 of x = 50."""
    return (50 - 5 - 10) / 2.0, (50 + 5 - 10) / 2.0  # 17.5 s, 22.5 s


def _same(intervals: object, expected: object) -> bool:
    """Whether ``intervals`` ([[t0, t1], ...]) are ``expected``'s, to the bisection's
    :data:`REFINE_S`."""
    got, want = np.array(intervals, dtype=float), np.array(expected, dtype=float)
    return got.shape == want.shape and bool(np.allclose(got, want, atol=REFINE_S))


def _interval(note: str) -> tuple[float, float]:
    found = re.search(r"from t = ([\d.]+) s to ([\d.]+) s", note)
    assert found, note
    return float(found[1]), float(found[2])


def test_a_vessel_through_a_pier_is_warned_with_the_interval_and_recorded(write, cli,
                                                                          tmp_path) -> None:
    path = write(PIER, "pier.yaml")
    t0, t1 = _by_hand()
    scenario = load(path)
    ferry, launch = scenario.traffic
    assert _same(ferry.on_obstacles, [(t0, t1)])
    assert launch.on_obstacles == ()
    (note,) = scenario.notes
    assert note.startswith("traffic[0] 'ferry' is on obstacles[0] from t = ")
    assert _interval(note) == pytest.approx((t0, t1), abs=0.05)

    checked = cli("validate", path)
    assert checked.exit_code == 0, checked.stderr
    assert f"warning: {path}: traffic[0] 'ferry' is on obstacles[0] from t = 17.5 s to " \
           "22.5 s" in checked.stderr
    assert "launch" not in checked.stderr

    planned = cli("plan", path, "--out", tmp_path / "out", "--objective", "min_control")
    assert planned.exit_code == 0, planned.stderr
    assert "traffic[0] 'ferry' is on obstacles[0] from t = 17.5 s" in planned.stderr
    summary = json.loads((tmp_path / "out" / "pier" / "min_control" /
                          "summary.json").read_text())
    records = {v["name"]: v for v in summary["traffic"]}
    assert _same(records["ferry"]["on_obstacles"], [[t0, t1]])
    assert records["launch"]["on_obstacles"] == []
    assert records["ferry"]["draught"] == pytest.approx(6 * DRAUGHT_PER_LENGTH)
    assert records["ferry"]["prediction"] == "as given"


def test_a_failed_run_records_where_the_vessels_are_on_obstacles_too(write) -> None:
    """No plan (the goal walled in against the area's edge): summary.json still has each
    vessel's on_obstacles, within the predicted tracks it records."""
    walls = ("obstacles: [{type: cuboid, center: [50, 10], size: [4, 30]}, "
             "{type: cuboid, center: [25, -19], size: [10, 2]}, "
             "{type: cuboid, center: [19, -25], size: [2, 10]}, "
             "{type: cuboid, center: [31, -25], size: [2, 10]}]")
    text = re.sub(r"obstacles: \[.*\]", walls, PIER)
    result = plan(load(write(text, "walled.yaml")), "min_control")
    assert not result.ok
    records = {v["name"]: v for v in result.summary["traffic"]}
    assert records["launch"]["on_obstacles"] == []
    assert _same(records["ferry"]["on_obstacles"], [list(_by_hand())])


def test_a_one_second_crossing_is_found() -> None:
    """A vessel that clips a pier for about a second (a 1 m post, a 1 m hull at 2 m/s) is on
    it: the samples every SAMPLE_S s cannot step over it."""
    post = polygon_obstacles(shapely.box(49.5, -0.5, 50.5, 0.5))
    boat = TrafficVessel("skiff", 1.0, 0.5, ((0.0, 10.0, 0.0), (1.0, 12.0, 0.0)))
    ((checked,), _) = keep_afloat((boat,), tuple(post), None)
    ((t0, t1),) = checked.on_obstacles
    assert (t0, t1) == pytest.approx(((49.5 - 0.5 - 10) / 2, (50.5 + 0.5 - 10) / 2), abs=REFINE_S)
    assert t1 - t0 == pytest.approx(1.0, abs=2 * REFINE_S) and SAMPLE_S < 1.0


def _shallow(depth: float, own_need: float) -> ChartWater:
    return ChartWater(None, ((shapely.box(40, -20, 60, 20), depth),), own_need, 0.3, 1.0)


def test_water_too_shallow_for_a_vessel_s_draught_counts_and_deep_enough_water_does_not() -> None:
    """A 2 m patch (deep enough for own ship, no obstacle of the scenario) under a 30 m vessel:
    it draws 3 m by its length (needs 3.3 m with the under-keel clearance): on shallow water,
    named by its depth; the same vessel drawing 1.5 m (AIS's draught) is clear."""
    track = ((0.0, 0.0, 0.0), (1.0, 2.0, 0.0))
    deep = TrafficVessel("ship", 30.0, 8.0, track)
    light = TrafficVessel("ship", 30.0, 8.0, track, draught=1.5)
    (on, clear), notes = keep_afloat((deep, light), (), _shallow(2.0, 0.45))
    ((t0, t1),) = on.on_obstacles
    assert (t0, t1) == pytest.approx(((40 - 15) / 2, (60 + 15) / 2), abs=REFINE_S)
    assert clear.on_obstacles == ()
    assert notes == ("traffic[0] 'ship' is on shallow water (charted depth 2 m, needs 3.3 m) "
                     "from t = 12.5 s to 37.5 s",)


def test_a_chart_obstacle_deep_enough_for_a_shallower_vessel_is_not_in_its_way() -> None:
    """Own ship (needing 1.3 m) keeps out of a 0.8 m patch, a chart obstacle; a 3 m launch
    (draught 0.3 m, needing 0.6 m) sails over it."""
    patch = Polygon(((40, -20), (60, -20), (60, 20), (40, 20)), label="chart")
    launch = TrafficVessel("launch", 3.0, 1.2, ((0.0, 0.0, 0.0), (1.0, 2.0, 0.0)))
    barge = TrafficVessel("barge", 10.0, 4.0, ((0.0, 0.0, 0.0), (1.0, 2.0, 0.0)))
    (light, heavy), _ = keep_afloat((launch, barge), (patch,), _shallow(0.8, 1.3))
    assert light.on_obstacles == ()
    assert _same(heavy.on_obstacles, [((40 - 5) / 2, (60 + 5) / 2)])


# --- AIS: cut where it would ground ------------------------------------------------------

FRAME = LocalFrame(42.36, -71.05)


def _quay_scenario(tmp_path) -> object:
    """A 12 x 4 m vessel reported at (10, 10) at the departure, 4 kn due east, straight at a
    quay (a cuboid whose face is at x = 55); own ship crosses its line further west."""
    lat, lon = FRAME.to_geodetic(np.array([10.0]), np.array([10.0]))
    (tmp_path / "ais.csv").write_text(
        "MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,VesselName,Length,Width,Draft,Status\n"
        f"367000009,2023-05-01T12:00:00,{lat[0]:.8f},{lon[0]:.8f},4.0,90.0,90.0,"
        "WORKBOAT,12,4,1.2,0\n")
    (tmp_path / "quay.yaml").write_text(
        "name: quay\norigin: {lat: 42.36, lon: -71.05}\n"
        "area: {x: [0, 80], y: [-25, 40]}\n"
        "start: {x: 30, y: -20, heading_deg: 90}\ngoal: {x: 30, y: 35, heading_deg: 90}\n"
        "obstacles: [{type: cuboid, center: [60, 10], size: [10, 40]}]\n"
        "departure: 2023-05-01T12:00:00Z\ntraffic_from: [ais.csv]\n")
    return load(tmp_path / "quay.yaml")


def test_an_ais_vessel_heading_for_a_quay_stops_where_it_would_ground(tmp_path) -> None:
    scenario = _quay_scenario(tmp_path)
    (boat,) = scenario.traffic
    speed = 4.0 * KNOT
    t_ground = (55 - 6 - 10) / speed  # its bow (6 m ahead of the centre) at the quay's face
    t_stop = float(boat.track[1][0])
    assert t_stop == pytest.approx(t_ground, abs=2 * REFINE_S) and t_stop < t_ground
    stop = re.fullmatch(r"stops at t = ([\d.]+) s, where it would ground on obstacles\[0\]",
                        boat.prediction)
    assert stop and float(stop[1]) == pytest.approx(t_stop, abs=0.05), boat.prediction
    assert boat.on_obstacles == () and boat.draught == 1.2
    held = positions(boat, [t_stop, 100.0, 1000.0])
    assert np.allclose(held, [[49.0, 10.0]] * 3, atol=speed * 2 * REFINE_S)
    quay = scenario.obstacles[0].footprint()
    later = footprints(boat, np.linspace(0.0, 600.0, 601))
    assert not any(quay.intersects(shapely.Polygon(c)) for c in later)
    (note,) = scenario.notes
    said = re.fullmatch(r"traffic\[0\] 'WORKBOAT': at its reported course and speed it would "
                        r"ground on obstacles\[0\] at t = ([\d.]+) s; it is assumed to stop "
                        r"there, at \(49, 10\) m, and to hold its position", note)
    assert said and float(said[1]) == pytest.approx(t_ground, abs=0.05), note
    departure = datetime(2023, 5, 1, 12, 0, 0, tzinfo=UTC)
    (uncut,) = vessels_at([read(tmp_path / "ais.csv")], departure, FRAME,
                          (0, 80, -25, 40)).vessels
    assert quay.intersects(shapely.Polygon(footprints(uncut, [25.0])[0]))  # sails on over it


def test_the_plan_keeps_clear_of_the_stopped_vessel_where_it_stopped(tmp_path) -> None:
    scenario = _quay_scenario(tmp_path)
    (boat,) = scenario.traffic
    result = plan(scenario, "min_control")
    assert result.ok, result.reason
    t, x, _, _ = result.run.back.trajectory.dense(20)
    s = scenario.vessel
    d = hull_to_hull(x[:, :3], t, s.length, s.width, boat)
    assert d.min() >= scenario.colregs.distance(s.length) - 1e-3
    (record,) = result.summary["traffic"]
    assert record["prediction"].startswith("stops at t = ")
    assert record["on_obstacles"] == []
    track = np.array(record["track"])
    late = track[track[:, 0] > float(boat.track[1][0]) + 1.0]
    assert np.allclose(late[:, 1:], [49.0, 10.0], atol=0.05)  # held where it stopped


@pytest.mark.skipif(not AIS.is_dir(), reason=f"{AIS} is absent (real AIS data)")
def test_ais_static_data_gives_the_draught() -> None:
    """Type 5 messages of the real Baltic log carry draughts (metres, tenths)."""
    statics = read(AIS / "nmea-20130630.log").statics.values()
    drawn = [s.draught for s in statics if s.draught is not None]
    assert len(drawn) > 10 and all(0.0 < d < 26.0 for d in drawn)


# --- every shipped scenario ------------------------------------------------------------

@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_scenario_s_traffic_is_in_the_water(path) -> None:
    try:
        scenario = load(path)
    except Exception as exc:  # a chart from a package not installed here
        if "is not installed" in str(exc):
            pytest.skip(str(exc))
        raise
    assert not [v.name for v in scenario.traffic if v.on_obstacles]
    assert not [n for n in scenario.notes if re.match(r"traffic\[\d+\] .* is on ", n)]


def test_the_chelsea_vessels_are_give_way_crossings_in_the_water() -> None:
    """scenarios/chelsea_traffic.yaml: both vessels' hulls clear of the piers at every
    instant of their tracks (checked here by shapely against the piers, every 0.5 s), and
    each still a give-way crossing for own ship, as the front-end classifies them."""
    scenario = load(SCENARIOS / "chelsea_traffic.yaml")
    piers = shapely.union_all([o.footprint() for o in scenario.obstacles])
    t = np.arange(0.0, 1500.0, 0.5)
    for v in scenario.traffic:
        assert not shapely.intersects(piers, shapely.polygons(footprints(v, t))).any(), v.name
    front = front_end(scenario, build_world(scenario), 0)
    assert {e.name: e.kind for e in front.traffic.encounters} == {
        "ferry": "crossing_give_way", "tug": "crossing_give_way"}
