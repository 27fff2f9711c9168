"""Ship domains (colregs.safety_distance: auto) and readily apparent actions (Rule 8): the
domain's sizes against the model's formula worked by hand, a plan that keeps a fast ferry's
domain (measured here with shapely), and the action records in summary.json."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
import shapely.affinity

import asvtraj
from asvtraj.pipeline import plan
from asvtraj.scenario.loader import parse_scenario
from asvtraj.scenario.records import ColregsSettings, TrafficVessel
from asvtraj.scenario.tracks import poses
from asvtraj.traffic.domains import auto_domain, domain_for

from .problems import scenario_mapping

KINGFISHER_ROUND = 1.35 + 1.0  # own length + 1 m


def _vessel(length: float, width: float, speed: float) -> TrafficVessel:
    return TrafficVessel("v", length, width, ((0.0, 0.0, 0.0), (1.0, speed, 0.0)))


def _qsd_by_hand(length: float, knots: float) -> tuple[float, float, float, float]:
    """Wang's QSD radii, from the published formulas, written out again."""
    k_ad = 10 ** (0.3591 * math.log10(knots) + 0.0952)
    k_dt = 10 ** (0.5441 * math.log10(knots) - 0.0795)
    r = math.sqrt(k_ad ** 2 + (k_dt / 2) ** 2)
    return (length * (1 + 1.34 * r), length * (1 + 0.67 * r), length * (0.2 + k_dt),
            length * (0.2 + 0.75 * k_dt))


def test_a_fast_ferrys_domain_and_a_launchs() -> None:
    """A 15 x 5 m ferry at 6 m/s: at least 30 m astern, more ahead of its bow, more to its
    starboard than its port; the numbers are the QSD's, scaled to a harbour by Fujii's
    ratios, less the half hull, plus a second of closing. A 3 x 1.2 m launch at own ship's
    0.74 m/s: about the round distance abeam, never under it."""
    closing = math.hypot(6.0, 0.74)
    ferry = auto_domain(_vessel(15, 5, 6.0), 6.0, closing, KINGFISHER_ROUND)
    fore, aft, starb, port = _qsd_by_hand(15.0, 6.0 / (1852 / 3600))
    assert ferry.ahead == pytest.approx(15 + 0.75 * (fore - 15) - 7.5 + closing)
    assert ferry.astern == pytest.approx(15 + 0.75 * (aft - 15) - 7.5 + closing)
    assert ferry.starboard == pytest.approx(3 + 0.5 * (starb - 3) - 2.5 + closing)
    assert ferry.port == pytest.approx(3 + 0.5 * (port - 3) - 2.5 + closing)
    assert ferry.astern >= 30.0 and ferry.ahead > ferry.astern
    assert ferry.starboard > ferry.port > KINGFISHER_ROUND
    launch = auto_domain(_vessel(3, 1.2, 0.74), 0.74, 1.48, KINGFISHER_ROUND)
    assert KINGFISHER_ROUND <= launch.port <= 3.0 and KINGFISHER_ROUND <= launch.starboard <= 3.5
    still = auto_domain(_vessel(3, 1.2, 0.0), 0.0, 0.74, KINGFISHER_ROUND)
    assert still.least == KINGFISHER_ROUND
    # a given safety distance is the round domain of old
    given = domain_for(ColregsSettings(safety_distance=3.0), _own(), _vessel(15, 5, 6), 6, 7)
    assert (given.ahead, given.astern, given.starboard, given.port) == (3.0,) * 4


def _own():
    return asvtraj.load(scenario_mapping("open_water")).vessel


def _domain_region(vessel: TrafficVessel, t: float, domain: dict) -> shapely.Geometry:
    """The domain at ``t``, built here: the footprint grown by the four distances, the
    corners rounded by the least (a buffer of the inner rectangle)."""
    x, y, psi = poses(vessel, [t])[0]
    r = min(domain["ahead"], domain["astern"], domain["starboard"], domain["port"])
    half_l, half_w = 0.5 * vessel.length, 0.5 * vessel.width
    inner = shapely.box(-half_l - domain["astern"] + r, -half_w - domain["starboard"] + r,
                        half_l + domain["ahead"] - r, half_w + domain["port"] - r)
    turned = shapely.affinity.rotate(inner.buffer(r, quad_segs=64), psi, origin=(0, 0),
                                     use_radians=True)
    return shapely.affinity.translate(turned, x, y)


def test_a_plan_keeps_out_of_a_fast_ferrys_domain() -> None:
    """A 15 x 5 m ferry at 6 m/s crosses own ship's run from starboard on a collision course:
    the plan passes astern of it (give way), own hull outside the ferry's domain at every
    instant (measured here, 2,000 samples, with the domain built from summary.json's
    record), at least 30 m from its stern; the summary records the domain and the least
    distance as the vessel's safety distance."""
    scenario = asvtraj.load(scenario_mapping("fast_ferry"))
    r = asvtraj.plan(scenario, "min_control")
    assert r.ok, r.reason
    record = r.summary["traffic"][0]
    assert record["encounter"] == "crossing_give_way" and record["passed"] == "port"
    domain = record["domain"]
    assert domain["model"] == "auto" and domain["astern"] >= 30.0
    assert record["safety_distance"] == pytest.approx(min(
        domain[k] for k in ("ahead", "astern", "starboard", "port")))
    ferry = scenario.traffic[0]
    t = r.trajectory
    dense = t.sample(np.linspace(t.t[0], t.t[-1], 2000))
    own = scenario.vessel
    least = math.inf
    for time, x, y, psi in zip(dense.t, dense.x, dense.y, dense.psi, strict=True):
        hull = shapely.affinity.translate(shapely.affinity.rotate(
            shapely.box(-own.length / 2, -own.width / 2, own.length / 2, own.width / 2), psi,
            origin=(0, 0), use_radians=True), x, y)
        region = _domain_region(ferry, time, domain)
        assert not hull.intersects(region), time
        least = min(least, hull.distance(shapely.Polygon(
            shapely.affinity.translate(shapely.affinity.rotate(
                shapely.box(-7.5, -2.5, 7.5, 2.5), poses(ferry, [time])[0][2], origin=(0, 0),
                use_radians=True), *poses(ferry, [time])[0][:2]))))
    assert least >= 30.0
    assert record["clearance"] == pytest.approx(least, abs=0.05)
    assert r.summary["colregs"]["domains"] == "auto"


def test_a_give_way_action_is_recorded() -> None:
    """summary.json records own ship's action for a vessel it keeps out of the way of:
    when it began, its course and speed change, whether it was apparent and early; a
    stand-on vessel has none."""
    r = asvtraj.plan(asvtraj.load(scenario_mapping("two_vessels")), "min_control")
    assert r.ok, r.reason
    for v in r.summary["traffic"]:
        action = v["action"]
        assert action is not None  # the ferry head-on, the launch from starboard: both give way
        assert set(action) >= {"t", "course_change_deg", "speed_change", "apparent"}
        assert action["course_change_deg"] == pytest.approx(v["rules"]["course_change_deg"])
        assert action["apparent"] == (action["course_change_deg"] >= 30.0
                                      or action["slowest_speed_share"] <= 0.5
                                      or action["speed_change"] <= -0.5)
    stand_on = asvtraj.plan(asvtraj.load(scenario_mapping(
        "port_crossing", colregs={"safety_distance": 2.35})), "min_control")
    assert stand_on.summary["traffic"][0]["action"] is None


def test_the_domain_drawn_at_a_pose_is_its_boundary() -> None:
    """The map's dashed domain (traffic_plots.domain_at): every point of the outline lies on
    the domain's boundary (ShipDomain.distance == least, in the vessel's frame), ahead of
    the bow by ``ahead`` and astern by ``astern`` along the vessel's heading."""
    from asvtraj.output.traffic_plots import domain_at
    from asvtraj.traffic.domains import ShipDomain

    d = ShipDomain(ahead=30.0, astern=12.0, starboard=9.0, port=6.0, model="auto")
    length, width, pose = 15.0, 5.0, np.array([100.0, -40.0, math.radians(120.0)])
    ring = domain_at(d, pose, length, width)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    local = (ring - pose[:2]) @ np.array([[c, -s], [s, c]])  # back into the vessel's frame
    assert np.allclose(d.distance(local, length, width), d.least, atol=1e-9)
    assert local[:, 0].max() == pytest.approx(0.5 * length + d.ahead, abs=1e-6)
    assert local[:, 0].min() == pytest.approx(-0.5 * length - d.astern, abs=1e-6)
    assert local[:, 1].min() == pytest.approx(-0.5 * width - d.starboard, abs=1e-6)
    assert local[:, 1].max() == pytest.approx(0.5 * width + d.port, abs=1e-6)


def test_a_slowing_to_give_way_is_apparent_and_held_over_its_leg() -> None:
    """Imazu's case 10, own ship under way at its cruise speed: a vessel crossing from
    starboard (own ship gives way) and one from port (it stands on). The front-end slows to
    0.45 of the cruise speed for the give-way vessel; the back-end holds that slowing over
    most of its leg, not at one knot, so the boat sails it: slowed to half its speed or less,
    begun early (a plan that eased off gently and slowed for a moment after the closest
    approach was 'not readily apparent'). The slowed stretch is cut into segments short
    enough for it within the segment time limit."""
    cruise = 0.7387899950348116
    data = {"name": "imazu10", "area": {"x": [-55.0, 55.0], "y": [-45.0, 45.0]},
            "start": {"x": -40.0, "y": 0.0, "heading_deg": 0.0, "surge": cruise},
            "goal": {"x": 40.0, "y": 0.0, "heading_deg": 0.0},
            "traffic": [{"name": "target1", "x": 0.0, "y": -40.0, "heading_deg": 90.0,
                         "speed": cruise, "length": 4.0, "width": 1.6},
                        {"name": "target2", "x": -38.63703305156273, "y": 10.35276180410083,
                         "heading_deg": -15.0, "speed": cruise, "length": 4.0, "width": 1.6}]}
    (r,) = plan(parse_scenario(data))
    assert r.ok, r.reason
    give_way = {p.vessel.name: p for p in r.traffic.passages}["target1"]
    assert give_way.encounter.kind == "crossing_give_way" and give_way.verdict.compliant
    (planned,) = [a for a in r.front.traffic.actions if a.vessel == "target1"]
    assert planned.speed is not None and planned.speed <= 0.47 * cruise  # a slowing
    action = give_way.action
    assert action is not None and action.apparent and action.early
    assert action.slowest_speed_share <= 0.5
    assert all(s.t[-1] - s.t[0] <= r.scenario.limits.segment_time_max + 1e-6
               for s in r.back.trajectory.segments)
