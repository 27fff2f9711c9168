"""The simple passages tried before the search in space and time
(asvtraj.frontend.sidesteps): their shape, and a slow vessel ahead overtaken rather than
followed, the time lost small against the same map without it."""

from __future__ import annotations

import numpy as np

from asvtraj.frontend.sidesteps import sidestepped
from asvtraj.pipeline import plan
from asvtraj.scenario.loader import parse_scenario
from asvtraj.traffic.clearance import hull_to_hull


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
