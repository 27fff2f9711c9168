"""The simple passages tried before the search in space and time
(asvtraj.frontend.sidesteps): their shape, and a slow vessel ahead overtaken rather than
followed, the time lost small against the same map without it; in a narrow channel, the
same overtaking for every seed (a lane held abeam of the vessel's domain)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from asvtraj.frontend.sidesteps import ABEAM_MARGIN, passed_abeam, sidestepped
from asvtraj.pipeline import plan
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.scenario.records import TrafficVessel
from asvtraj.traffic.clearance import hull_to_hull, in_vessel_frame
from asvtraj.traffic.domains import ShipDomain

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def test_a_sidestep_leaves_before_the_stretch_and_rejoins_after_it() -> None:
    route = np.array([[0.0, 0.0], [100.0, 0.0]])
    left = sidestepped(route, (40.0, 60.0), 5.0)
    assert np.allclose(left, [[0, 0], [32.5, 0], [40, 5], [60, 5], [67.5, 0], [100, 0]])
    right = sidestepped(route, (40.0, 60.0), -5.0, longer=1.0)
    assert np.allclose(right, [[0, 0], [25, 0], [32.5, -5], [67.5, -5], [75, 0], [100, 0]])
    # At the far end only as much longer as there is room for; none without room to rejoin.
    short = np.array([[0.0, 0.0], [65.0, 0.0]])
    assert np.allclose(sidestepped(short, (40.0, 60.0), 5.0, longer=1.0),
                       [[0, 0], [25, 0], [32.5, 5], [57.5, 5], [65, 0]])
    assert sidestepped(np.array([[0.0, 0.0], [45.0, 0.0]]), (40.0, 60.0), 5.0) is None


def test_a_bent_route_is_sidestepped_along_each_leg() -> None:
    route = np.array([[0.0, 0.0], [50.0, 0.0], [50.0, 50.0]])
    path = sidestepped(route, (30.0, 70.0), 2.0)
    assert path is not None
    assert np.allclose(path, [[0, 0], [27, 0], [30, 2], [48, 0], [48, 20], [50, 23],
                              [50, 50]])


def _overtaking(traffic: list[dict]) -> object:
    return parse_scenario({"name": "overtaking", "area": {"x": [0, 80], "y": [-15, 15]},
                           "start": {"x": 3, "y": 0, "heading_deg": 0},
                           "goal": {"x": 77, "y": 0, "heading_deg": 0}, "traffic": traffic})


def test_a_slow_vessel_ahead_is_overtaken_not_followed() -> None:
    """A launch at half own speed 10 m ahead on the route: following it would cost over a
    third more time; the plan passes it instead, at the safety distance, losing under
    15 % against the empty map."""
    (empty,) = plan(_overtaking([]))
    launch = {"name": "launch", "x": 14, "y": 0, "heading_deg": 0, "speed": 0.37,
              "length": 4, "width": 1.6}
    scenario = _overtaking([launch])
    (r,) = plan(scenario)
    assert r.ok, r.reason
    (passage,) = r.traffic.passages
    assert passage.encounter.kind == "overtaking" and passage.verdict.broken is None
    t, x, _, _ = r.back.trajectory.dense(20)
    gap = hull_to_hull(x[:, :3], t, scenario.vessel.length, scenario.vessel.width,
                       scenario.traffic[0])
    assert gap.min() >= scenario.colregs.distance(scenario.vessel.length) - 1e-3
    ahead = x[-1, 0] - (14 + 0.37 * t[-1])
    assert ahead > 0, "own ship should arrive ahead of the launch"
    assert r.verification.total_time <= 1.15 * empty.verification.total_time


def test_two_vessels_met_far_apart_are_each_slowed_for_on_their_own() -> None:
    """A launch crosses the route early, a barge late: one slowing from the first
    meeting to the last (what a single stretch gives) sails the whole way between them
    slowly; the staged slowing slows before each and cruises between, clear of both in
    space and time, and arrives sooner than any single slowing that is free."""
    from asvtraj.frontend.sidesteps import (
        SLOW_LEADS,
        SLOW_SHARES,
        met_stretch,
        met_stretches,
        slowed,
        staged_slowing,
    )
    from asvtraj.frontend.spacetime import Schedule, TrafficSpace
    from asvtraj.geometry.shapes import arc_lengths
    from asvtraj.scenario.records import TrafficVessel
    from asvtraj.traffic.domains import ShipDomain

    cruise = 0.74
    route = np.array([[0.0, 0.0], [400.0, 0.0]])
    launch = TrafficVessel("launch", 10.0, 3.0, ((0.0, 100.0, -135.0), (135.0, 100.0, 0.0)))
    barge = TrafficVessel("barge", 10.0, 3.0, ((0.0, 300.0, -168.0), (420.0, 300.0, 0.0)))
    traffic = TrafficSpace((launch, barge), 0.9, (), (ShipDomain.round(2.35),) * 2)
    cruising = Schedule(route, arc_lengths(route) / cruise)
    meetings = met_stretches(cruising, cruise, traffic, traffic.clearance)
    assert len(meetings) == 2  # at cruise the route meets both, far apart
    staged = staged_slowing(route, 0.0, cruise, traffic)
    assert staged is not None and traffic.schedule_conflict(staged) is None
    speeds = np.diff(arc_lengths(staged.points)) / np.diff(staged.times)
    middle = 0.5 * (staged.points[:-1, 0] + staged.points[1:, 0])
    slow = speeds < 0.99 * cruise
    assert slow.any() and np.all(speeds >= 0.33 * cruise - 1e-9)
    # it slows before the launch and before the barge, and cruises in between
    assert slow[middle < 110.0].any() and slow[(middle > 150.0) & (middle < 310.0)].any()
    assert not slow[(middle > 120.0) & (middle < 150.0)].any()
    single = [slowed(route, met_stretch(route, cruise, 0.0, traffic), lead * traffic.clearance,
                     share, cruise, 0.0) for share in SLOW_SHARES for lead in SLOW_LEADS]
    free = [s.times[-1] for s in single if traffic.schedule_conflict(s) is None]
    assert free and staged.times[-1] < min(free)


def test_a_pass_abeam_holds_a_lane_beside_the_vessel_not_beside_the_route() -> None:
    """A route that climbs diagonally across a slow vessel's track: while own ship is
    abeam of the vessel's domain it keeps the domain's port distance (and the disc) from the
    footprint's side, however near the route itself runs; where the route is already that
    far out it is not moved; and a route clear of the vessel gives no pass at all."""
    vessel = TrafficVessel("workboat", 6.0, 2.5, ((0.0, 16.0, 10.0), (300.0, 106.0, 10.0)))
    domain = ShipDomain(9.9, 6.7, 2.35, 2.35)
    radius, cruise = 0.9, 0.74
    route = np.array([[4.0, 10.0], [72.0, 17.0], [110.0, 27.0]])
    reach = 1.25 + 2.35 + radius + ABEAM_MARGIN
    passed = passed_abeam(route, (1.0, 40.0), vessel, domain, radius, 1.0, cruise,
                          0.33 * cruise, 0.0)
    assert passed is not None
    assert np.allclose(passed.points[[0, -1]], route[[0, -1]])  # the ends do not move
    s = np.linspace(0.0, 1.0, 50)
    pts = np.vstack([a + s[:, None] * (b - a) for a, b in
                     zip(passed.points[:-1], passed.points[1:], strict=True)])
    ts = np.concatenate([ta + s * (tb - ta) for ta, tb in
                         zip(passed.times[:-1], passed.times[1:], strict=True)])
    local = in_vessel_frame(pts, ts, vessel)
    abeam = np.abs(local[:, 0]) <= 3.0  # alongside the hull itself
    assert abeam.any() and np.all(local[abeam, 1] >= reach - 0.06)  # (the kept shape's 5 cm)
    # slowly on the way out, at the given speed once out
    speeds = np.hypot(*np.diff(passed.points, axis=0).T) / np.diff(passed.times)
    assert np.isclose(speeds[0], 0.33 * cruise) and np.isclose(speeds[-1], cruise)
    # the route's last leg, already 6 m and more to port, is not moved
    assert np.allclose(passed.points[-2:], route[-2:])
    far = np.array([[4.0, 30.0], [110.0, 30.0]])
    assert passed_abeam(far, (1.0, 40.0), vessel, domain, radius, 1.0, cruise, cruise,
                        0.0) is None


def test_overtaking_in_a_narrow_channel_does_not_depend_on_the_seed() -> None:
    """scenarios/channel.yaml: a slow workboat just ahead in a 14 m channel. Every seed
    overtakes it on the same side, at the same time within 0.5 %, keeping its domain, and
    sooner than following it would (229 s, the front-end's search without the pass abeam):
    the decision is the timing's, not the RRT*'s."""
    scenario = load_scenario(SCENARIOS / "channel.yaml")
    runs = [plan(scenario, seed=seed)[0] for seed in (0, 1, 2)]
    for r in runs:
        assert r.ok, r.reason
        (passage,) = r.traffic.passages
        assert passage.encounter.kind == "overtaking"
        assert passage.domain_clearance >= -1e-3  # outside the workboat's domain
        assert passage.action is not None and passage.action.apparent
        assert r.verification.total_time < 200.0
    assert len({r.traffic.passages[0].verdict.passed for r in runs}) == 1
    totals = [r.verification.total_time for r in runs]
    assert max(totals) <= 1.005 * min(totals)
