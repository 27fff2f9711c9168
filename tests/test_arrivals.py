"""Arrivals a skipper would sail (issue 24): the boat turns onto a straight final approach
early and comes in straight and slowing down, instead of turning in the last metres.

Hold-outs of the two shapes a newcomer met (maps drawn from seeds the approach was not tuned
on): a harbour entrance between breakwaters with the goal's heading 55 deg off the line in,
and a field of 25 buoys. Before the final approach, the first turned 50-65 deg in the last
2.7 m and stopped with up to 4 thrust reversals; the second swung its heading and slowed in
two steps.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from asvtraj import api
from asvtraj.check.quality import ARRIVAL_HULLS
from asvtraj.world.generate import buoy_field_scenario_data, entrance_scenario_data

HOLD_OUTS = [pytest.param(entrance_scenario_data(np.random.default_rng(seed), 55.0),
                          id=f"entrance-{seed}") for seed in (7, 8)] + \
    [pytest.param(buoy_field_scenario_data(np.random.default_rng(seed)), id=f"buoys-{seed}")
     for seed in (9, 10)]


@pytest.mark.parametrize("data", HOLD_OUTS)
def test_the_final_approach_is_straight_and_slowing(data) -> None:
    scenario = api.load(data)
    for objective, r in api.plan(scenario, objective="both").items():
        assert r.ok, (objective, r.reason)
        q = r.summary["quality"]
        arrival = r.summary["frontend"]["arrival"]
        assert arrival is not None and arrival["kind"] == "approach", objective
        assert q["arrival_turn_deg"] <= 20.0, (objective, q)
        assert q["arrival_heading_spread_deg"] <= 16.0, (objective, q)
        assert q["arrival_speed_steps"] == 0, (objective, q)
        assert q["arrival_thrust_reversals"] <= 2, (objective, q)  # a brake, at most
        # The approach is sailed from well out: the last ARRIVAL_HULLS hull lengths lie on
        # the line through the goal along the arrival heading, within the outer strip.
        t = r.trajectory
        heading = scenario.goal.heading
        along = np.array([math.cos(heading), math.sin(heading)])
        offset = np.column_stack([t.x - scenario.goal.x, t.y - scenario.goal.y])
        behind = -(offset @ along)
        near = behind <= ARRIVAL_HULLS * scenario.vessel.length
        across = np.abs(offset[near] @ np.array([-along[1], along[0]]))
        assert across.max() <= scenario.vessel.width, (objective, across.max())


def test_the_measure_sees_a_late_turn() -> None:
    """The figures that judge an arrival read a late turn where there is one: the same map
    without room for an approach (the goal faces the wall it lies against) turns late."""
    data = entrance_scenario_data(np.random.default_rng(7), 55.0)
    # A wall right behind the goal, across its heading: no straight approach fits.
    heading = math.radians(data["goal"]["heading_deg"])
    gx, gy = data["goal"]["x"], data["goal"]["y"]
    back = (gx - 1.6 * math.cos(heading), gy - 1.6 * math.sin(heading))
    data["obstacles"].append({"type": "cuboid", "center": [round(back[0], 3), round(back[1], 3)],
                              "size": [0.4, 6.0], "yaw_deg": round(math.degrees(heading), 2)})
    r = api.plan(api.load(data), objective="min_acceleration")
    assert r.ok, r.reason
    assert r.summary["frontend"]["arrival"] is None or \
        r.summary["frontend"]["arrival"]["kind"] == "berth"
    assert r.summary["quality"]["arrival_turn_deg"] > 20.0
