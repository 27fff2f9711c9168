"""Scenario loading: what a good file becomes, and the units settled at the boundary."""

from __future__ import annotations

import dataclasses
import math

import pytest

from asvtraj.errors import ScenarioError
from asvtraj.geometry.obstacles import Cuboid, Cylinder
from asvtraj.geometry.shapes import Box
from asvtraj.scenario.loader import load_scenario, parse_scenario
from asvtraj.scenario.vessel import KINGFISHER, KINGFISHER_PAPER

from .conftest import BASE, PAPER, PAPER_FIXED


def test_paper_scenario_loads_with_paper_values() -> None:
    s = load_scenario(PAPER)
    assert s.name == "paper"
    assert s.area == Box(0, 20, 0, 20)
    assert s.start.xy == (2, 15) and s.goal.xy == (18, 1)
    assert s.obstacles == (Cuboid((4.7, 8), (5, 4), 0.0), Cuboid((15, 6), (5, 4), 0.0),
                           Cylinder((13, 12), 2))
    assert s.limits.surge == (-0.1, 1.7) and s.limits.sway == (-1.0, 1.0)
    assert s.limits.yaw_rate == pytest.approx((-math.pi / 6, math.pi / 6))
    assert s.limits.segment_time_max == 35
    assert s.vessel == KINGFISHER_PAPER  # the paper's scenarios name the paper's model
    assert s.waypoints is None and s.corridors is None


def test_paper_fixed_corridors_fill_missing_sides_from_area() -> None:
    s = load_scenario(PAPER_FIXED)
    assert s.waypoints == ((8, 10), (10, 5), (12, 3))
    assert s.corridors == (Box(0, 11, 10, 20), Box(7.2, 12.5, 0, 20), Box(7.2, 12.5, 0, 20),
                           Box(0, 20, 0, 4))


def test_degrees_become_radians_only_at_load(write) -> None:
    s = load_scenario(write(BASE.replace("heading_deg: 0}", "heading_deg: 90}", 1) + """
obstacles: [{type: cuboid, center: [10, 8], size: [2, 1], yaw_deg: 45}]
limits: {yaw_rate_deg: [-10, 20], yaw_accel_deg: [-5, 5]}
"""))
    assert s.start.heading == pytest.approx(math.pi / 2)
    assert s.obstacles[0].yaw == pytest.approx(math.pi / 4)
    assert s.limits.yaw_rate == pytest.approx((math.radians(-10), math.radians(20)))
    assert s.limits.yaw_accel == pytest.approx((math.radians(-5), math.radians(5)))


def test_exponent_numbers_are_numbers(write) -> None:
    # PyYAML (YAML 1.1) reads 1e1 as the string "1e1"; we read it as YAML 1.2 does.
    s = load_scenario(write(BASE.replace("x: 18", "x: 1.8e1")))
    assert s.goal.x == 18.0


def test_vessel_overrides_replace_preset_fields(write) -> None:
    text = BASE + "vessel: {preset: kingfisher, length: 1.5, damping: [25, 30, 5]}\n"
    s = load_scenario(write(text))
    assert s.vessel == dataclasses.replace(KINGFISHER, length=1.5, damping=(25.0, 30.0, 5.0))


def test_result_is_frozen() -> None:
    s = load_scenario(PAPER)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.name = "other"  # type: ignore[misc]


def test_parse_scenario_accepts_plain_python() -> None:
    s = parse_scenario({"name": "p", "area": {"x": [0, 5], "y": [0, 5]},
                        "start": {"x": 1, "y": 1}, "goal": {"x": 4, "y": 4}})
    assert s.goal.heading == 0.0 and s.obstacles == ()


def test_every_problem_is_reported_with_its_line(write) -> None:
    path = write(BASE + """obstacles:
  - {type: cylinder, center: [5, 5], radius: -1}
  - {type: cuboid, center: [5, 5], size: [0, 2]}
""")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    found = {(p.key, p.line) for p in info.value.problems}
    assert ("obstacles[0].radius", 6) in found
    assert ("obstacles[1].size[0]", 7) in found


@pytest.mark.parametrize("limits, key", [
    ("{surge: [0.2, 1.7]}", "limits.surge"),
    ("{sway: [1, -1]}", "limits.sway"),
    ("{yaw_rate_deg: [5, 30]}", "limits.yaw_rate_deg"),
])
def test_limits_must_allow_rest(write, limits: str, key: str) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(write(BASE + f"limits: {limits}\n"))
    assert info.value.key == key


def test_corridors_must_match_segments_and_hold_their_ends(write) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(write(BASE + "waypoints: [[8, 10]]\ncorridors: [{x_max: 11}]\n"))
    assert info.value.key == "corridors" and "2 segments" in str(info.value)
    with pytest.raises(ScenarioError) as info:
        load_scenario(write(BASE + "waypoints: [[8, 10]]\ncorridors: [{x_max: 5}, {}]\n"))
    assert info.value.key == "corridors[0]"
