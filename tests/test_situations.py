"""DNV's 55 structured encounter situations (ship-traffic-generator, MIT; where
``../shared/data/dnv_situations`` is present), as bench/situations.py scales them to our
boat: each is a valid scenario, keeps what DNV asked of each target (relative bearing, speed
ratio, meeting times, a collision course), and asvtraj's own classifier gives every target
the encounter type DNV declares for it (issue 35)."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import asvtraj
from asvtraj.frontend.timing import NOMINAL_DT, nominal_passage
from asvtraj.scenario.geo import LocalFrame
from asvtraj.traffic.encounters import classify

ROOT = Path(__file__).resolve().parents[1]
# bench/ is not a package: load its module by path (registered, as dataclasses need).
_SPEC = importlib.util.spec_from_file_location("situations", ROOT / "bench" / "situations.py")
situations = importlib.util.module_from_spec(_SPEC)
sys.modules.setdefault("situations", situations)
_SPEC.loader.exec_module(situations)

DNV = ROOT.parent / "shared" / "data" / "dnv_situations"
pytestmark = pytest.mark.skipif(not (DNV / "generated").is_dir(),
                                reason=f"DNV's situations are not in {DNV}")
# (case, target) where asvtraj's sectors (13 deg head-on, 22.5 deg ahead, 112.5 deg stern)
# legitimately classify otherwise than DNV's (5 deg head-on in bearing and aspect, 112.5 deg,
# 67.5 deg for "coming up with"): our kind and why. None of the 55 differs today; the
# nearest are dnv39 and dnv38 target1 (crossing give-way from 9-10 deg on the starboard bow,
# 15.9 and 16.5 deg from reciprocal: 2.9 and 3.5 deg outside our head-on sector) and dnv32
# target2 (crossing stand-on from 110 deg to port, 2.5 deg short of our stern sector).
DIFFERENT: dict[tuple[str, str], tuple[str, str]] = {}


def _json(path: Path) -> dict:
    return json.loads(path.read_text())


@pytest.fixture(scope="module")
def cases() -> dict[str, tuple[dict, asvtraj.Scenario, dict]]:
    """name: (the converted mapping, the scenario it loads to, DNV's input file)."""
    cruise = situations.default_cruise()
    out = {}
    for name, mapping in situations.dnv_cases(DNV, cruise).items():
        asked = sorted((DNV / "input").glob(f"baseline_situation_{name[3:]}_*_ts.json"))
        assert len(asked) == 1, name
        out[name] = (mapping, asvtraj.load(mapping), _json(asked[0]))
    return out


def _nominal(scenario):
    """Own ship's nominal passage as the traffic stage classifies on it: the straight route
    at cruise from t = 0 (frontend/timing.py)."""
    route = np.array([[scenario.start.x, scenario.start.y], [scenario.goal.x, scenario.goal.y]])
    t, xy = nominal_passage(route, scenario.optimizer.cruise(scenario.vessel))
    return t, xy, math.atan2(*(route[1] - route[0])[::-1])


def _closest(mapping: dict, target: dict, cruise: float) -> tuple[float, float]:
    """Centre distance (m) and time (s) of the unmanoeuvred closest approach, continuous,
    from the mapping's numbers alone (own ship at cruise from its start to its goal)."""
    s, g = mapping["start"], mapping["goal"]
    course = math.atan2(g["y"] - s["y"], g["x"] - s["x"])
    h = math.radians(target["heading_deg"])
    r = np.array([target["x"] - s["x"], target["y"] - s["y"]])
    w = target["speed"] * np.array([math.cos(h), math.sin(h)]) - \
        cruise * np.array([math.cos(course), math.sin(course)])
    t = -float(r @ w) / float(w @ w)
    return float(np.hypot(*(r + t * w))), t


def test_all_55_situations_convert_and_load() -> None:
    cases = situations.dnv_cases(DNV, 0.74)
    assert list(cases) == [f"dnv{n:02d}" for n in range(1, 56)]
    counts = [len(asvtraj.load(m).traffic) for m in cases.values()]
    assert (counts.count(1), counts.count(2), counts.count(3)) == (5, 15, 35)


def test_every_target_is_classified_as_dnv_declares(cases) -> None:
    """asvtraj's classifier, called as the traffic stage calls it, against DNV's
    ``desiredEncounterType`` (their names mapped onto ours), target by target."""
    seen = set()
    for name, (_, scenario, asked) in cases.items():
        t, xy, heading = _nominal(scenario)
        own = scenario.vessel
        distance = scenario.colregs.distance(own.length)
        encounters = asked["encounters"]
        assert len(scenario.traffic) == len(encounters), name
        for vessel, encounter in zip(scenario.traffic, encounters, strict=True):
            kind = classify(vessel, t, xy, heading, distance, own.length).kind
            declared = situations.OURS[encounter["desiredEncounterType"]]
            seen.add(declared)
            if (name, vessel.name) in DIFFERENT:
                assert kind == DIFFERENT[name, vessel.name][0] != declared, (name, vessel.name)
            else:
                assert kind == declared, (name, vessel.name, kind, declared)
    assert seen == set(situations.OURS.values())


def test_the_scaled_geometry_is_what_dnv_asked(cases) -> None:
    """Against the *input* files (what DNV asked, not the generated file the converter read):
    each target's relative bearing (``beta``, clockwise from own course) to the generator's
    own tolerance (0.01 rad), its speed ratio (``relativeSpeed``, unless capped at that
    ship's maximum SOG; DNV rounds SOG to 0.1 m/s), its meeting time (``vectorTime``, to the
    10 s by which the generated starts depart from it, on DNV's clock) and a collision course
    (``maxMeetingDistance`` 0): the closest approach within 0.5 % of own ship's run to it
    (the generated starts' departure from an exact collision course, at most 0.41 %). The
    classifier's sampled closest approach agrees with the continuous one, and the first
    meeting is R = 40 m ahead of own ship."""
    settings = _json(DNV / "settings" / "encounter_settings.json")
    assert settings["maxMeetingDistance"] == 0.0
    top = {float(_json(f)["dimensions"]["length"]): _json(f)["sogMax"]
           for f in (DNV / "target_ships").glob("*.json")}
    own_sog = {_json(f)["ownShip"]["initial"]["sog"] for f in (DNV / "input").glob("*.json")}
    assert own_sog == {10.0}
    for name, (mapping, scenario, asked) in cases.items():
        generated = _json(DNV / "generated" / f"traffic_situation_{name[3:]}.json")
        cruise = scenario.optimizer.cruise(scenario.vessel)
        t, xy, heading = _nominal(scenario)
        closest = [_closest(mapping, target, cruise) for target in mapping["traffic"]]
        first = min(when for _, when in closest)
        assert first * cruise == pytest.approx(situations.R, rel=1e-6), name
        vector = [e["vectorTime"] for e in asked["encounters"]]
        scale = situations.read_situation(name, DNV).scale
        for target, vessel, encounter, ship, (cpa, tcpa), minutes in zip(
                mapping["traffic"], scenario.traffic, asked["encounters"],
                generated["targetShips"], closest, vector, strict=True):
            where = (name, target["name"])
            bearing = math.atan2(target["y"] - mapping["start"]["y"],
                                 target["x"] - mapping["start"]["x"])
            beta = math.degrees(heading - bearing)  # clockwise from own course
            assert (beta - encounter["beta"] + 180.0) % 360.0 - 180.0 == \
                pytest.approx(0.0, abs=math.degrees(0.01)), where
            ratio = min(encounter["relativeSpeed"],
                        top[ship["static"]["dimensions"]["length"]] / 10.0)
            assert target["speed"] / cruise == pytest.approx(ratio, abs=0.015), where
            dnv_s = tcpa * cruise / (scale * 10.0 * situations.KNOT)  # on DNV's clock
            assert dnv_s == pytest.approx(60.0 * minutes, abs=15.0), where
            assert cpa <= 0.005 * cruise * tcpa, where
            e = classify(vessel, t, xy, heading, scenario.colregs.distance(
                scenario.vessel.length), scenario.vessel.length)
            closing = math.hypot(*(np.diff(xy[:2], axis=0)[0] / NOMINAL_DT)) + target["speed"]
            assert e.cpa_m == pytest.approx(cpa, abs=closing * NOMINAL_DT / 2 + 1e-6), where
            assert e.tcpa_s == pytest.approx(tcpa, abs=NOMINAL_DT), where


def test_the_positions_are_dnvs_own_metres(cases) -> None:
    """DNV placed every ship on whole metres of its flat-earth frame (origin own ship's
    start): the converted positions, unscaled, are those integers (the projection is DNV's
    exactly), and agree with asvtraj's own ENU frame (pyproj) to its difference from a flat
    earth (under 0.5 % at these 1-15 km). Dimensions are DNV's scaled, or the floor."""
    for name, (mapping, scenario, _) in cases.items():
        generated = _json(DNV / "generated" / f"traffic_situation_{name[3:]}.json")
        start = generated["ownShip"]["waypoints"][0]["position"]
        frame = LocalFrame(start["lat"], start["lon"])
        scale = situations.read_situation(name, DNV).scale
        assert (mapping["start"]["x"], mapping["start"]["y"]) == (0.0, 0.0)
        for target, ship in zip(mapping["traffic"], generated["targetShips"], strict=True):
            here = np.array([target["x"], target["y"]]) / scale
            assert np.abs(here - np.round(here)).max() < 1e-3, (name, here)
            enu = np.array(frame.point(ship["waypoints"][0]["position"]["lat"],
                                       ship["waypoints"][0]["position"]["lon"]))
            assert np.hypot(*(here - enu)) < 0.005 * np.hypot(*enu), name
            size = ship["static"]["dimensions"]
            assert target["length"] == max(scale * size["length"], situations.SIZE_FLOOR[0])
            assert target["width"] == max(scale * size["width"], situations.SIZE_FLOOR[1])
        area = scenario.area
        for x, y in [(0.0, 0.0), (mapping["goal"]["x"], mapping["goal"]["y"])] + \
                [(v["x"], v["y"]) for v in mapping["traffic"]]:
            assert area.x_min + situations.MARGIN - 1e-9 <= x <= area.x_max - \
                situations.MARGIN + 1e-9, name
            assert area.y_min + situations.MARGIN - 1e-9 <= y <= area.y_max - \
                situations.MARGIN + 1e-9, name


def test_a_situation_is_found_by_number_name_or_either_file() -> None:
    by_number = situations.dnv_case(7, 0.74, DNV)
    assert situations.dnv_case("dnv07", 0.74, DNV) == by_number
    assert situations.dnv_case(DNV / "generated" / "traffic_situation_07.json", 0.74) == \
        by_number
    assert situations.dnv_case(DNV / "input" / "baseline_situation_07_2_ts.json", 0.74) == \
        by_number
    assert by_number["traffic"][1]["speed"] == pytest.approx(0.8 * 0.74, abs=0.015)
