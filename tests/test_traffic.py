"""Other vessels: the plan keeps the safety distance from every predicted hull at every
instant (measured independently, hull to hull), the COLREGs are kept and judged, a plan
that breaks them is caught, AIS recordings (real ones, where ``../shared/data/ais`` is
present) are read and survive bad lines, and a blocked passage is ``traffic_conflict``."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace
from datetime import UTC, datetime

import numpy as np
import pytest

from asvtraj.backend.colregs import window_rules
from asvtraj.backend.strategies import solve_joint
from asvtraj.backend.windows import (
    arrival_heading,
    nlp_bounds,
    nlp_for,
    start_state,
    window_for,
)
from asvtraj.check.traffic import check_traffic
from asvtraj.output.console import traffic_line
from asvtraj.pipeline import plan, route_problem
from asvtraj.scenario.ais import KNOT, read, vessels_at
from asvtraj.scenario.geo import LocalFrame
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.scenario.records import TrafficVessel
from asvtraj.scenario.tracks import footprints, positions, velocities
from asvtraj.simulate.deviations import Deviation, deviated, draw_deviation
from asvtraj.traffic.clearance import hull_to_hull, in_vessel_frame
from asvtraj.traffic.encounters import EncounterKind
from asvtraj.traffic.rulebook import RULES
from asvtraj.world.collision import build_world

from .conftest import ROOT

AIS = ROOT.parent / "shared" / "data" / "ais"
needs_ais = pytest.mark.skipif(not AIS.is_dir(), reason=f"{AIS} is absent (real AIS data)")


def _scenario(traffic: list[dict], **extra: object) -> object:
    data = {"name": "traffic", "area": {"x": [0, 60], "y": [-15, 15]},
            "start": {"x": 3, "y": 0, "heading_deg": 0},
            "goal": {"x": 57, "y": 0, "heading_deg": 0}, "traffic": traffic, **extra}
    return parse_scenario(data)


HEAD_ON = {"name": "ferry", "x": 50, "y": 0, "heading_deg": 180, "speed": 0.5, "length": 6,
           "width": 2.5}
GIVE_WAY = {"name": "tug", "x": 30, "y": -13, "heading_deg": 90, "speed": 0.3, "length": 5,
            "width": 2}


def _dense_clearance(result, vessel) -> float:
    t, x, _, _ = result.back.trajectory.dense(20)
    s = result.scenario
    return float(hull_to_hull(x[:, :3], t, s.vessel.length, s.vessel.width, vessel).min())


def test_a_head_on_vessel_is_passed_port_to_port_at_the_safety_distance() -> None:
    """The ferry comes down own ship's straight route: the plan alters to starboard, passes it
    on its port side, and keeps the safety distance at every instant (measured here again,
    20 samples an interval)."""
    scenario = _scenario([HEAD_ON])
    for r in plan(scenario, ("min_control", "min_acceleration")):
        assert r.ok, r.reason
        (p,) = r.traffic.passages
        assert p.encounter.kind == "head_on"
        assert p.verdict.passed == "port" and p.verdict.compliant
        d = scenario.colregs.distance(scenario.vessel.length)
        assert _dense_clearance(r, scenario.traffic[0]) >= d - 1e-3
        # it went round to starboard (south, heading east), not to port
        _, x, _, _ = r.back.trajectory.dense(4)
        assert x[:, 1].min() < -1.0 and x[:, 1].max() < 0.5
        # Rule 8: the alteration is readily apparent (the front-end's sidestep, held by the
        # back-end), early, and recorded as the vessel's action
        assert p.action is not None and p.action.apparent and p.action.early
        assert p.action.course_change_deg == p.verdict.course_change_deg >= 30.0
        assert "Rule 8" not in traffic_line(r)
        # the line names a give-way action too small to be readily apparent, only such a
        # one, and only where own ship had to act (not for a stand-on vessel)
        small = replace(p, verdict=replace(p.verdict, apparent=False, course_change_deg=8.0),
                        action=replace(p.action, apparent=False))
        seen = replace(p, verdict=replace(p.verdict, apparent=True))
        stand_on = EncounterKind.CROSSING_STAND_ON
        standing = replace(small, encounter=replace(p.encounter, kind=stand_on),
                           rule=RULES[stand_on], action=None)
        for passages, named in (((small,), True), ((seen,), False), ((standing,), False)):
            line = traffic_line(replace(r, traffic=replace(r.traffic, passages=passages)))
            assert ("Rule 8" in line and "ferry (8 deg" in line) == named, line


def test_a_give_way_crossing_passes_astern_and_the_verdict_catches_crossing_ahead() -> None:
    """A tug crossing from starboard: own ship gives way and passes astern (the tug is on its
    port side at the closest approach). The same map planned as if the tug were not there
    crosses ahead of it: the independent check measures the conflict and the judge names
    Rule 15."""
    scenario = _scenario([GIVE_WAY])
    (r,) = plan(scenario)
    assert r.ok, r.reason
    (p,) = r.traffic.passages
    assert p.encounter.kind == "crossing_give_way" and p.verdict.compliant
    # Blind: plan without the tug, then judge it against the tug.
    (blind,) = plan(replace(scenario, traffic=()))
    plan_ = r.front.traffic
    check = check_traffic(blind.back.trajectory, scenario.vessel, scenario.traffic,
                          plan_.encounters, plan_.domains, plan_.nominal_route,
                          r.problem.cruise_speed)
    assert not check.passed and "tug" in check.problems[0]
    assert check.passages[0].verdict.broken.startswith("Rule 15")


def test_a_vessel_crossing_from_port_is_never_met_by_a_turn_to_port(monkeypatch) -> None:
    """Stand-on (Rule 17(c)): a yacht crossing from port on a collision course. Passing
    astern of it by a turn to port is the shortest way round, and forbidden: the front-end's
    timing keeps to starboard of the route until the yacht is past, and the NLP's COLREGs
    rows hold that side. Drop the rows and the optimiser turns to port: the test fails if
    the constraint is lost."""
    data = {"name": "stand-on", "area": {"x": [0, 60], "y": [0, 30]},
            "start": {"x": 5, "y": 15, "heading_deg": 0},
            "goal": {"x": 55, "y": 15, "heading_deg": 0},
            "traffic": [{"name": "yacht", "x": 30, "y": 24, "heading_deg": -90, "speed": 0.4,
                         "length": 5, "width": 2}]}
    for objective in ("min_control", "min_acceleration"):
        (r,) = plan(parse_scenario(data), (objective,))
        assert r.ok, r.reason
        (p,) = r.traffic.passages
        assert p.encounter.kind == "crossing_stand_on"
        assert p.verdict.compliant, p.verdict.broken
        rows = window_rules(r.problem, 0, r.problem.count)
        assert rows and all("Rule 17(c)" in row.rule for row in rows)
    monkeypatch.setattr("asvtraj.backend.windows.window_rules", lambda problem, first, take: ())
    (blind,) = plan(parse_scenario(data), ("min_control",))
    assert blind.ok, blind.reason
    assert blind.traffic.passages[0].verdict.broken.startswith("Rule 17(c)")


def test_a_give_way_vessel_on_the_starboard_bow_is_passed_astern_not_ahead() -> None:
    """Imazu case 18's first target, scaled (bench/traffic.py): it comes from 22.5 deg on the
    starboard bow, 135 deg off own course. Crossing its track well ahead of its bow is still
    crossing ahead (Rule 15): the give-way zone runs its whole way to the closest approach
    and beyond, and own ship passes astern of it."""
    data = {"name": "imazu18", "area": {"x": [-55, 55], "y": [-45, 45]},
            "start": {"x": -40, "y": 0, "heading_deg": 0},
            "goal": {"x": 40, "y": 0, "heading_deg": 0},
            "traffic": [{"name": "target", "x": 40 * math.cos(math.radians(-45)),
                         "y": 40 * math.sin(math.radians(-45)), "heading_deg": 135,
                         "speed": 0.74, "length": 4, "width": 1.6}]}
    (r,) = plan(parse_scenario(data))
    assert r.ok, r.reason
    (p,) = r.traffic.passages
    assert p.encounter.kind == "crossing_give_way" and p.verdict.compliant, p.verdict.broken
    t, x, _, _ = r.back.trajectory.dense(10)
    local = in_vessel_frame(x[:, :2], t, r.scenario.traffic[0])
    crossing = np.nonzero(np.sign(local[1:, 1]) * np.sign(local[:-1, 1]) < 0)[0]
    assert crossing.size and (local[crossing, 0] < 0.0).all()  # astern of it


def test_the_back_end_holds_the_distance_where_the_front_end_does_not_search() -> None:
    """With given waypoints nothing is searched: the route crosses the launch's track and only
    the NLP's clearance rows (its knot times free) can keep the boat clear, by timing. Drop
    the rows and the same problem collides: the test fails if the constraint is lost."""
    scenario = _scenario([{"name": "launch", "x": 30, "y": -12, "heading_deg": 90,
                           "speed": 0.45, "length": 4, "width": 1.8}],
                         waypoints=[[30, 0]])
    (r,) = plan(scenario)
    assert r.ok, r.reason
    assert not r.front.traffic.searched
    d = scenario.colregs.distance(scenario.vessel.length)
    assert _dense_clearance(r, scenario.traffic[0]) >= d - 1e-3
    world = build_world(scenario)
    problem = route_problem(scenario, r.front, "min_control")
    blind = solve_joint(replace(problem, traffic=(), domains=()))
    t, x, _, _ = blind.trajectory.dense(20)
    gap = hull_to_hull(x[:, :3], t, scenario.vessel.length, scenario.vessel.width,
                       scenario.traffic[0])
    assert gap.min() < d, "the route without the rows should come too close"
    assert world.area.contains(r.back.trajectory.segments[-1].x[-1, :2])


def test_a_vessel_across_the_whole_passage_is_a_traffic_conflict(tmp_path, cli) -> None:
    """A barge moored across the channel from edge to edge: no plan keeps the distance; the
    run ends traffic_conflict (exit 1), naming the vessel and the time, and writes its
    summary with the predicted track."""
    text = ("name: blocked\narea: {x: [0, 40], y: [0, 20]}\n"
            "start: {x: 3, y: 10, heading_deg: 0}\ngoal: {x: 37, y: 10, heading_deg: 0}\n"
            "traffic:\n  - {name: barge, x: 20, y: 10, heading_deg: 90, speed: 0, "
            "length: 40, width: 4}\n")
    path = tmp_path / "blocked.yaml"
    path.write_text(text)
    result = cli("plan", path, "--out", tmp_path / "out", "--no-figures")
    assert result.exit_code == 1, result.output
    assert "traffic_conflict" in result.stderr and "barge" in result.stderr
    summary = json.loads((tmp_path / "out" / "blocked" / "min_control" /
                          "summary.json").read_text())
    assert summary["status"] == "traffic_conflict"
    assert summary["traffic"][0]["name"] == "barge" and summary["traffic"][0]["track"]
    assert summary["colregs"]["safety_distance"] == pytest.approx(2.35)


def test_summary_records_follow_the_contract(tmp_path, cli) -> None:
    """summary.json with traffic: min_traffic_clearance is the least of the vessels' own
    clearances, each vessel's predicted track covers [0, total_time] and lies where the
    vessel is predicted, the encounter and side passed use the contract's words; the map
    and traffic.png are drawn."""
    path = tmp_path / "headon.yaml"
    path.write_text("name: headon\narea: {x: [0, 60], y: [-15, 15]}\n"
                    "start: {x: 3, y: 0, heading_deg: 0}\ngoal: {x: 57, y: 0, heading_deg: 0}\n"
                    "traffic:\n  - {name: ferry, x: 50, y: 0, heading_deg: 180, speed: 0.5, "
                    "length: 6, width: 2.5}\ncolregs: {safety_distance: 3}\n")
    result = cli("plan", path, "--out", tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert "least clearance" in result.output and "COLREGs kept" in result.output
    run = tmp_path / "out" / "headon" / "min_control"
    s = json.loads((run / "summary.json").read_text())
    assert (run / "map.png").is_file() and (run / "traffic.png").is_file()
    v = s["traffic"][0]
    assert s["min_traffic_clearance"] == pytest.approx(v["clearance"])
    assert v["clearance"] >= 3.0 - 1e-3 and s["colregs"]["safety_distance"] == 3.0
    assert v["encounter"] == "head_on" and v["passed"] in ("port", "starboard")
    track = np.array(v["track"])
    assert track[0, 0] == 0.0 and track[-1, 0] == pytest.approx(s["total_time"])
    assert np.allclose(track[:, 1], 50.0 - 0.5 * track[:, 0], atol=1e-6)


def test_predicted_tracks_are_piecewise_linear_and_footprints_turn_with_the_course() -> None:
    scenario = _scenario([{"name": "launch", "length": 4, "width": 2, "track": [
        {"t": 0, "x": 10, "y": -10}, {"t": 10, "x": 10, "y": 0}, {"t": 20, "x": 20, "y": 0}]}])
    v = scenario.traffic[0]
    assert np.allclose(positions(v, [-5, 5, 15, 30]), [[10, -15], [10, -5], [15, 0], [30, 0]])
    assert np.allclose(velocities(v, [5, 15]), [[0, 1], [1, 0]])
    corners = footprints(v, [5.0, 15.0])
    assert np.ptp(corners[0][:, 1]) == pytest.approx(4.0)  # along y while heading north
    assert np.ptp(corners[1][:, 0]) == pytest.approx(4.0)  # along x after the turn


def test_rules_false_plans_for_safety_alone() -> None:
    scenario = _scenario([HEAD_ON], colregs={"rules": False})
    (r,) = plan(scenario)
    assert r.ok and r.front.traffic.zones == ()
    assert "not planned for" in traffic_line(r)


# --- AIS recordings --------------------------------------------------------------------


def test_ais_csv_in_marinecadastre_columns_with_bad_lines(tmp_path) -> None:
    """MarineCadastre CSV: knots and compass degrees become m/s in x east, y north; a moored
    vessel is still; bad rows are counted and reported, never a crash."""
    frame = LocalFrame(42.36, -71.05)
    rows = ["MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,VesselName,Length,Width,Status",
            "367000001,2023-05-01T12:00:00,42.3600,-71.0500,10.0,90.0,90.0,FERRY ONE,30,8,0",
            "367000001,2023-05-01T12:00:10,42.3600,-71.0487,10.0,90.0,90.0,FERRY ONE,30,8,0",
            "367000002,2023-05-01T11:59:00,42.3610,-71.0510,0.0,0.0,45.0,MOORED,12,4,5",
            "not,a,row", "367000003,2023-05-01T12:00:00,abc,-71.05,1,1,1,X,1,1,0"]
    path = tmp_path / "ais.csv"
    path.write_text("\n".join(rows) + "\n")
    rec = read(path)
    assert rec.malformed == 2
    departure = datetime(2023, 5, 1, 12, 0, 20, tzinfo=UTC)
    taken = vessels_at([rec], departure, frame, (-500, 500, -500, 500))
    by_name = {v.name: v for v in taken.vessels}
    ferry, moored = by_name["FERRY ONE"], by_name["MOORED"]
    assert velocities(ferry, [0.0])[0] == pytest.approx([10 * KNOT, 0.0], abs=1e-6)
    assert (ferry.length, ferry.width) == (30, 8)
    # last report 10 s before the departure: predicted 10 s on
    x_report = frame.point(42.36, -71.0487)[0]
    assert positions(ferry, [0.0])[0, 0] == pytest.approx(x_report + 100 * KNOT, abs=0.05)
    assert np.allclose(velocities(moored, [0.0]), 0.0)
    assert moored.heading == pytest.approx(math.radians(45.0))
    assert any("malformed" in n for n in taken.notes)


@needs_ais
def test_real_nmea_logs_decode_with_their_clocks() -> None:
    """The three real NMEA recordings: RMC clocks (Baltic yacht, 5 hours), tag blocks
    (Kystverket), ZDA with a two-digit year (Harlingen); static data sizes the hulls."""
    baltic = read(AIS / "nmea-20130630.log")
    assert len(baltic.reports) > 10_000 and len(baltic.statics) > 50
    times = [r.time for r in baltic.reports]
    assert min(times).date().isoformat() == "2013-06-30"
    assert (max(times) - min(times)).total_seconds() > 4 * 3600
    assert baltic.malformed >= 1  # its first line is the logger's banner
    tagged = read(AIS / "Ais1000Lines.nm4")
    assert all(r.time.year == 2019 for r in tagged.reports) and len(tagged.reports) > 500
    harlingen = read(AIS / "gofree-merrimac.log")
    assert all(r.time.year == 2014 for r in harlingen.reports)
    sized = [s for s in baltic.statics.values() if s.size]
    assert all(0 < s.size[0] < 500 and 0 < s.size[1] < 80 for s in sized)


@needs_ais
def test_a_real_moment_in_trondheim_harbour_plans_round_the_ships(tmp_path) -> None:
    """Trondheim, 2020-01-02 08:40 UTC, from the decoded ';' tracks: the vessels near the
    harbour at that moment, moored ones still, stale reports warned; a plan across the
    window keeps the safety distance from all of them."""
    text = ("name: trondheim\norigin: {lat: 63.4385, lon: 10.4000}\n"
            "area: {x: [-150, 150], y: [-150, 150]}\n"
            "start: {x: -120, y: -120, heading_deg: 45}\ngoal: {x: 120, y: 120, "
            "heading_deg: 45}\ndeparture: 2020-01-02T08:40:00Z\n"
            f"traffic_from: ['{AIS / 'trondheim_case_C43BO.csv'}']\n")
    path = tmp_path / "trondheim.yaml"
    path.write_text(text)
    scenario = load_scenario(path)
    assert len(scenario.traffic) >= 5
    assert any("stale" in n for n in scenario.notes)
    assert all(not np.any(velocities(v, [0.0])) for v in scenario.traffic
               if "257161700" in v.source)
    (r,) = plan(scenario)
    assert r.ok, r.reason
    for v in scenario.traffic:
        assert _dense_clearance(r, v) >= scenario.colregs.distance(scenario.vessel.length) - 1e-3


def test_simulate_sails_the_other_vessels_too() -> None:
    """``simulate``: the vessels sail their predicted tracks while the simulated boat tracks
    the plan; the sailed run keeps clear of them and says how close it came."""
    (r,) = plan(_scenario([HEAD_ON]), simulate=True)
    assert r.ok, r.reason
    closed = r.experiment.closed.metrics
    assert closed.traffic.nearest_vessel == "ferry" and closed.traffic.traffic_contact is None
    assert closed.traffic.min_traffic_clearance > 0.5 * r.traffic.safety_distance
    assert not closed.traffic.within_safety_distance


def test_the_paper_s_sequential_mode_keeps_the_distance_too() -> None:
    """Segment after segment, each NLP's knots take their times from where the one before
    ended (the window's start time is a parameter): the distance holds as in joint mode."""
    scenario = load_scenario(ROOT / "scenarios" / "traffic.yaml")
    (r,) = plan(scenario, mode="sequential")
    assert r.ok and r.mode == "sequential", r.reason
    for v in scenario.traffic:
        assert _dense_clearance(r, v) >= r.traffic.safety_distance - 1e-3


def test_deviated_tracks_follow_their_draw() -> None:
    """A trial's vessel: no deviation is its prediction; a speed factor is a faster clock; a
    course error turns the track about its start; a late turn turns the rest about where it
    is then; the AIS error shifts it all."""
    (v,) = _scenario([HEAD_ON]).traffic
    t = np.arange(0.0, 60.0, 0.5)
    same = deviated(v, Deviation(0.0, 1.0, None, 0.0, (0.0, 0.0)), 60.0)
    assert np.allclose(positions(same, t), positions(v, t))
    fast = deviated(v, Deviation(0.0, 1.1, None, 0.0, (0.0, 0.0)), 60.0)
    assert np.allclose(positions(fast, t), positions(v, 1.1 * t))
    turned = deviated(v, Deviation(math.radians(10), 1.0, 30.0, math.radians(-20),
                                   (0.3, -0.2)), 60.0)
    start = positions(v, [0.0])[0]
    p = positions(turned, t) - (0.3, -0.2)
    before, after = t <= 30.0, t >= 31.0
    def off(angle: np.ndarray, want_deg: float) -> float:  # the largest angle error, deg
        return float(np.abs(np.degrees(np.angle(np.exp(1j * (angle - np.radians(want_deg))))))
                     .max())

    first = p[before][-1] - start
    assert off(np.arctan2(first[1], first[0]), 180.0 + 10.0) < 1e-6  # the course error
    leg = np.diff(p[after], axis=0)
    assert off(np.arctan2(leg[:, 1], leg[:, 0]), 180.0 + 10.0 - 20.0) < 1e-6  # the late turn
    rng = np.random.default_rng(3)
    draws = [draw_deviation(rng, 60.0) for _ in range(400)]
    assert 0.15 < np.mean([d.turn_at is not None for d in draws]) < 0.35
    assert all(0.9 <= d.speed_factor <= 1.1 for d in draws)


@pytest.mark.slow
def test_trials_sail_among_deviating_vessels(tmp_path, cli) -> None:
    """``simulate --trials``: the vessels deviate per trial (course, speed, a late turn, AIS
    noise); trials.csv says how close each came, and summary.json counts the trials within
    the safety distance, as recomputed here from the rows."""
    result = cli("simulate", ROOT / "scenarios" / "traffic.yaml", "--objective",
                 "min_control", "--trials", "6", "--out", tmp_path, "--no-figures")
    assert result.exit_code in (0, 1), result.output
    folder = tmp_path / "traffic" / "min_control"
    with (folder / "trials.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    trials = json.loads((folder / "summary.json").read_text())["experiment"]["trials"]
    # Each vessel's domain keeps at least the least safety distance: a trial nearer than that
    # is inside a domain; one farther may still be (a domain reaches further ahead).
    distance = json.loads((folder / "summary.json").read_text())["colregs"]["safety_distance"]
    inside = [r["within_safety_distance"].lower() in ("true", "1") for r in rows]
    assert trials["within_safety_distance"] == sum(inside)
    for r, flagged in zip(rows, inside, strict=True):
        if float(r["min_traffic_clearance"]) < distance:
            assert flagged, r
    assert trials["min_traffic_clearance_m"]["min"] == pytest.approx(
        min(float(r["min_traffic_clearance"]) for r in rows), abs=1e-6)
    assert len({r["vessel_deviations"] for r in rows}) == len(rows)
    assert "within the safety distance of a vessel" in result.output


@pytest.mark.parametrize(("length", "width"), [(4.0, 1.6), (40.0, 10.0), (1.0, 3.0)])
def test_the_nlp_s_stadium_covers_the_footprint_and_hugs_its_sides(length: float,
                                                                    width: float) -> None:
    """The clearance rows hold own centre ``reach`` from the vessel's centre line segment:
    every point of the footprint lies inside the stadium (reach less own radius and the
    safety distance), and water 0.07 W beyond the sides' middles lies outside it."""
    (r,) = plan(_scenario([]))
    vessel = TrafficVessel("boat", length, width, ((0.0, 30.0, 12.0), (10.0, 38.66, 17.0)))
    problem = replace(r.problem, traffic=(vessel,))
    term, values = problem.traffic_terms[0], problem.traffic_values[0]
    radius = term.reach - problem.vessel.circumscribed_radius - problem.safety_distance
    # a vessel at constant velocity: its numbers are the NLP's parameters
    assert term.parametric and values[2] == 0.0
    (c, s), centre = values[5:7], np.asarray(values[:2])

    def to_segment(p: np.ndarray) -> np.ndarray:
        rel = p - centre
        along = np.clip(rel @ [c, s], -term.half_length, term.half_length)
        return np.hypot(*(rel - along[:, None] * [c, s]).T)

    corners = footprints(vessel, [0.0])[0]
    edges = np.concatenate([a + np.linspace(0, 1, 50)[:, None] * (b - a)
                            for a, b in zip(corners, np.roll(corners, -1, axis=0),
                                            strict=True)])
    assert to_segment(edges).max() <= radius + 1e-9
    abeam = centre + np.array([[-s, c], [s, -c]]) * (0.5 + 0.07) * width
    assert to_segment(abeam).min() > radius


def test_a_vessel_at_constant_velocity_is_where_its_velocity_takes_it() -> None:
    """The two-knot track (the usual case, read without a search for its leg) extrapolates
    both ways and agrees with the same line held by three knots."""
    two = TrafficVessel("ferry", 6.0, 2.0, ((10.0, 5.0, -2.0), (20.0, 8.0, 2.0)))
    three = replace(two, track=((10.0, 5.0, -2.0), (15.0, 6.5, 0.0), (20.0, 8.0, 2.0)))
    t = np.array([-5.0, 10.0, 12.5, 20.0, 40.0])
    expected = np.array([5.0, -2.0]) + np.outer(t - 10.0, [0.3, 0.4])
    assert np.allclose(positions(two, t), expected)
    assert np.allclose(positions(three, t), expected)
    speeds = velocities(two, t)
    assert speeds.shape == (5, 2) and np.allclose(speeds, [0.3, 0.4])
    speeds[0] = 0.0  # the caller's own array
    assert np.allclose(velocities(two, [0.0]), [[0.3, 0.4]])


def test_the_clearance_rows_are_measured_at_the_knots_own_times() -> None:
    """The NLP's clearance rows, evaluated at a solution, equal the distance recomputed
    here from the knots' times (the running sum of the segment times), the vessel's
    predicted position then and the stadium: the segment clocks carry the time right."""
    scenario = _scenario([{"name": "launch", "x": 30, "y": -12, "heading_deg": 90,
                           "speed": 0.45, "length": 4, "width": 1.8}],
                         waypoints=[[20, 0], [30, 0], [40, 0]])
    (r,) = plan(scenario)
    assert r.ok, r.reason
    problem = r.problem
    back = solve_joint(problem, refined=False)
    nlp, _ = nlp_for(problem, 0, problem.count)
    window = window_for(problem, 0, problem.count, (start_state(problem), np.zeros(2), 0.0),
                        arrival_heading(problem), free_junctions=True)
    params = nlp.parameters(window, nlp_bounds(problem, window).weights)
    segs = back.trajectory.segments
    X = np.vstack([segs[0].x] + [s.x[1:] for s in segs[1:]])  # noqa: N806
    F = np.vstack([segs[0].F] + [s.F[1:] for s in segs[1:]])  # noqa: N806
    t = np.concatenate([segs[0].t] + [s.t[1:] for s in segs[1:]])
    h = np.concatenate([np.diff(segs[0].t)] + [np.diff(s.t) for s in segs[1:]])
    _, g = nlp.functions(nlp.pack(X, F, np.array(back.trajectory.segment_times)), params)
    g = np.asarray(g).ravel()
    groups = {group.name: group for group in nlp.groups}
    clock = groups["segment clock"]
    assert len(segs) > 2 and np.allclose(g[clock.start:clock.stop], 0.0, atol=1e-9)
    rows = groups["traffic clearance"]
    knots = np.array(rows.knots)
    term, vessel = problem.traffic_terms[0], problem.traffic[0]
    values = problem.traffic_values[0]
    first = np.cumsum([0] + [len(s.t) - 1 for s in segs])
    # Each knot's row holds the interval after it (the last knot's, the one before); a
    # junction's second row, after the knots' rows, the interval before it.
    after = np.append(h, h[-1])
    seen: set[int] = set()
    step = []
    for k in knots:
        step.append(h[k - 1] if k in seen else after[k])
        seen.add(int(k))
    step = np.array(step)
    held, counts = np.unique(knots, return_counts=True)
    assert list(held[counts == 2]) == list(first[1:-1]) and counts.max() == 2
    (c, s) = values[5:7]  # constant velocity: its direction is a parameter
    ox, oy = term.offset  # the domain's stadium: ahead of and to port of the vessel
    rel = X[knots, :2] - positions(vessel, t[knots]) - [ox * c - oy * s, ox * s + oy * c]
    along = np.clip(rel @ [c, s], -term.half_length, term.half_length)
    distance = np.hypot(*(rel - along[:, None] * [c, s]).T) - term.reach
    expected = distance - 0.5 * step * (problem.own_speed_max + values[7])
    assert np.allclose(g[rows.start:rows.stop], expected, atol=1e-5)
    assert expected.min() > -1e-5  # and the solution keeps them
    # Together a junction's two rows hold the longer of its two intervals.
    got = g[rows.start:rows.stop]
    for k in first[1:-1]:
        pair = np.nonzero(knots == k)[0]
        longer = distance[pair[0]] - 0.5 * max(h[k - 1], h[k]) * (problem.own_speed_max
                                                                   + values[7])
        assert min(got[pair]) == pytest.approx(longer, abs=1e-5)


def test_a_vessel_s_stadium_turns_with_its_track_continuously_and_conservatively() -> None:
    """A vessel on a timed track turns at a knot of it, and its domain's stadium with it (the
    verification's model). The NLP's row (asvtraj.backend.clearance.turned_clearance) is the
    distance to the stadium of the leg in force, exactly, more than TURN_BLEND_S from the
    turn; never more than that distance (so never more lenient than the verification);
    and continuous in time across the turn, where the leg's distance jumps by metres."""
    import casadi as ca

    from asvtraj.backend.clearance import TURN_BLEND_S, turned_clearance
    from asvtraj.backend.problem import RouteProblem
    from asvtraj.traffic.domains import ShipDomain

    # Chelsea Piers' tug and its domain there
    tug = TrafficVessel("tug", 25.0, 8.0, ((0.0, 170.0, 620.0), (250.0, 170.0, 245.0),
                                           (322.0, 130.0, 145.0)))
    domain = ShipDomain(64.3, 39.5, 21.9, 17.2, "auto")
    s = _scenario([])
    problem = RouteProblem(start=s.start, goal=s.goal, segments=(), area=s.area,
                           limits=s.limits, vessel=s.vessel, traffic=(tug,),
                           domains=(domain,))
    (term,) = problem.traffic_terms
    assert len(set(term.directions)) == 2
    x, y, tk, px, py = (ca.SX.sym(name) for name in ("x", "y", "t", "px", "py"))
    row = ca.Function("row", [x, y, px, py, tk], [turned_clearance(term, x, y, px, py, tk)])
    here = np.array([203.3, 286.8])  # where the Chelsea plan passes the tug's stern
    ts = np.linspace(250.0 - 2.0 * TURN_BLEND_S, 250.0 + 2.0 * TURN_BLEND_S, 4001)
    centre = positions(tug, ts)
    got = np.array([float(row(*here, *c, t)) for c, t in zip(centre, ts, strict=True)])
    # the distance to the stadium of the leg in force (the verification's), by numpy
    ox, oy = term.offset
    legs = np.where(ts < 250.0, 0, 1)
    d = np.array(term.directions)[legs]
    mid = centre + np.column_stack([ox * d[:, 0] - oy * d[:, 1], ox * d[:, 1] + oy * d[:, 0]])
    rel = here - mid
    along = np.clip((rel * d).sum(axis=1), -term.half_length, term.half_length)
    exact = np.hypot(*(rel - along[:, None] * d).T)
    far = np.abs(ts - 250.0) > TURN_BLEND_S
    assert np.allclose(got[far], exact[far], atol=1e-3)
    assert np.all(got <= exact + 1e-3)
    assert np.abs(np.diff(exact)).max() > 5.0  # the leg's distance jumps at the turn
    assert np.abs(np.diff(got)).max() < 0.2  # the row does not


CHELSEA = ROOT / "scenarios" / "chelsea_traffic.yaml"


def test_a_harbour_timing_waits_for_each_vessel_not_the_whole_way() -> None:
    """scenarios/chelsea_traffic.yaml's front-end: at the cruise speed the route meets the
    tug at the slip's mouth and, 200 m on, the ferry crossing the river to its slip. Its
    timing slows for the tug and cruises on (the ferry is then past), arriving within a
    quarter of the nominal passage's time; one slowing over the whole stretch from the tug to
    the ferry sailed 800 s slowly and took 55 % longer, a guess the joint NLP ran out of time
    from (issue 36's domains)."""
    from asvtraj.frontend.spacetime import TrafficSpace
    from asvtraj.frontend.stages import front_end
    from asvtraj.geometry.shapes import arc_lengths

    scenario = load_scenario(CHELSEA)
    front = front_end(scenario, build_world(scenario))
    plan_ = front.traffic
    assert plan_ is not None and plan_.schedule is not None and plan_.nominal_route is not None
    schedule = plan_.schedule
    cruise = scenario.optimizer.cruise(scenario.vessel)
    nominal = float(arc_lengths(plan_.nominal_route)[-1]) / cruise
    assert schedule.times[-1] - schedule.times[0] < 1.25 * nominal
    legs = np.diff(arc_lengths(schedule.points))
    speeds = legs / np.diff(schedule.times)
    assert legs[speeds < 0.9 * cruise].sum() < 0.3 * legs.sum()
    traffic = TrafficSpace(scenario.traffic, front.route_radius, plan_.zones, plan_.domains)
    assert traffic.schedule_conflict(schedule) is None


@pytest.mark.slow
def test_a_real_harbour_with_a_ferry_and_a_tug_keeps_clear_and_the_rules() -> None:
    """scenarios/chelsea_traffic.yaml (the bench's harbour case): a harbour route among a
    ferry crossing it and a tug coming down the river, both real encounters in the water;
    the plan keeps out of both vessels' domains (issue 36: the ferry's reaches 94 m ahead,
    the tug's 64 m), measured hull to domain on the dense trajectory, and gives way to both
    by the rules. The joint NLP (233 segments, 1,690 intervals) converges on its own, well
    within its iteration limit: with a junction's longer interval as a maximum, a turning
    tug's stadium that jumped and one slowing from the tug to the ferry it ran out of its
    CPU minute at 200 iterations (and sailed segment by segment it was infeasible)."""
    from asvtraj.backend.solve import DEFAULT_SETTINGS
    from asvtraj.traffic.clearance import hull_to_domain

    scenario = load_scenario(CHELSEA)
    (r,) = plan(scenario)
    assert r.ok, r.reason
    assert r.back.mode == "joint" and r.back.fallback is None
    first = r.back.solves[0]
    assert first.iterations < 0.75 * DEFAULT_SETTINGS.max_iter_multi
    passages = {p.vessel.name: p for p in r.traffic.passages}
    assert {p.encounter.kind for p in passages.values()} == {"crossing_give_way"}
    assert all(p.verdict.broken is None for p in passages.values())
    t, x, _, _ = r.back.trajectory.dense(20)
    least = []
    for vessel, domain in zip(scenario.traffic, r.front.traffic.domains, strict=True):
        assert domain.model == "auto" and domain.ahead > 60.0
        gap = hull_to_domain(x[:, :3], t, scenario.vessel.length, scenario.vessel.width,
                             vessel, domain)
        assert gap.min() >= -1e-3
        least.append(gap.min())
    assert min(least) < 1.0  # a domain binds: real encounters


def test_the_search_s_check_agrees_with_each_footprint_and_zone_checked_alone() -> None:
    """TrafficSpace.meets computes each vessel's frame once for its footprint and its rules:
    the masks it gives must be those of the stretched footprint (by shapely, from the
    vessel's position and velocity) and of each zone's box (in a frame made here), for a
    straight vessel, one that turns, and one lying still on its heading."""
    import shapely

    from asvtraj.frontend.spacetime import TIMING_SLACK_S, TrafficSpace
    from asvtraj.traffic.rules import Zone

    straight = TrafficVessel("ferry", 6.0, 2.0, ((0.0, 0.0, 0.0), (10.0, 5.0, 0.0)))
    turning = TrafficVessel("launch", 4.0, 1.5, ((0.0, 10.0, -10.0), (10.0, 10.0, 0.0),
                                                 (20.0, 20.0, 0.0)))
    still = TrafficVessel("barge", 8.0, 3.0, ((0.0, -5.0, 8.0), (1.0, -5.0, 8.0)), heading=0.7)
    vessels = (straight, turning, still)
    zones = (Zone("ferry", RULES[EncounterKind.HEAD_ON], straight, (-4.0, 4.0, -50.0, 0.0)),
             Zone("launch", RULES[EncounterKind.CROSSING_GIVE_WAY], turning,
                  (0.0, 12.0, -3.0, 3.0)))
    space = TrafficSpace(vessels, 1.5, zones)
    rng = np.random.default_rng(7)
    pts = rng.uniform(-15.0, 25.0, (400, 2))
    ts = rng.uniform(-2.0, 22.0, 400)
    masks = dict(space.meets(pts, ts))
    for v in vessels:
        w = velocities(v, ts)
        moving = np.hypot(w[:, 0], w[:, 1]) > 1e-9
        psi = np.where(moving, np.arctan2(w[:, 1], w[:, 0]), v.heading)
        # The footprint stretched at bow and stern by TIMING_SLACK_S of its way (its speed
        # at the departure)
        half_l = 0.5 * v.length + float(np.hypot(*velocities(v, [0.0])[0])) * TIMING_SLACK_S
        centre = positions(v, ts)
        expected = []
        for p, c, a in zip(pts, centre, psi, strict=True):
            u, n = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
            box = [c + sa * half_l * u + sc * 0.5 * v.width * n
                   for sa, sc in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
            expected.append(shapely.Polygon(box).distance(shapely.Point(p)) < 1.5)
        assert np.array_equal(masks[v.name], expected), v.name
        assert 0 < np.count_nonzero(expected) < len(pts)  # the draw tests both answers
    for z in zones:
        w = velocities(z.vessel, ts)
        a = np.arctan2(w[:, 1], w[:, 0])
        d = pts - positions(z.vessel, ts)
        along = np.cos(a) * d[:, 0] + np.sin(a) * d[:, 1]
        port = -np.sin(a) * d[:, 0] + np.cos(a) * d[:, 1]
        a0, a1, p0, p1 = z.box
        expected = (along >= a0) & (along <= a1) & (port >= p0) & (port <= p1)
        assert np.array_equal(masks[z.describe()], expected)
        assert 0 < np.count_nonzero(expected) < len(pts)
