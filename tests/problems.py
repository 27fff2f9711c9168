"""The tests' scenarios, built in one place (rockit's ``tests/problems.py``): each a mapping
of scenario keys that ``asvtraj.load`` accepts, so a test names the problem it needs and
changes only what it is about (``scenario_mapping("open_water", goal={...})``)."""

from __future__ import annotations

import copy
from typing import Any

PROBLEMS: dict[str, dict[str, Any]] = {
    # 40 x 20 m of open water, a straight run east: the simplest plan there is.
    "open_water": {
        "name": "open_water", "area": {"x": [0, 40], "y": [0, 20]},
        "start": {"x": 4, "y": 10, "heading_deg": 0},
        "goal": {"x": 36, "y": 10, "heading_deg": 0},
    },
    # The paper's map (Wen et al., Sec. V): two cuboids and a cylinder on 20 x 20 m.
    "paper": {
        "name": "paper", "area": {"x": [0, 20], "y": [0, 20]},
        "start": {"x": 2, "y": 15, "heading_deg": 0},
        "goal": {"x": 18, "y": 1, "heading_deg": 0},
        "obstacles": [{"type": "cuboid", "center": [4.7, 8], "size": [5, 4]},
                      {"type": "cuboid", "center": [15, 6], "size": [5, 4]},
                      {"type": "cylinder", "center": [13, 12], "radius": 2}],
    },
    # Open water with a vessel coming head-on down the route and one crossing from
    # starboard (scenarios/traffic.yaml's encounters).
    "two_vessels": {
        "name": "two_vessels", "area": {"x": [0, 60], "y": [0, 30]},
        "start": {"x": 5, "y": 15, "heading_deg": 0},
        "goal": {"x": 55, "y": 15, "heading_deg": 0},
        "traffic": [{"name": "ferry", "x": 50, "y": 15, "heading_deg": 180, "speed": 0.5,
                     "length": 6, "width": 2.5},
                    {"name": "launch", "length": 4, "width": 1.8,
                     "track": [{"t": 0, "x": 30, "y": 2}, {"t": 60, "x": 30, "y": 28}]}],
    },
}


def scenario_mapping(name: str, **changes: Any) -> dict[str, Any]:
    """A fresh copy of problem ``name`` with the top-level keys in ``changes`` replaced."""
    out = copy.deepcopy(PROBLEMS[name])
    out.update(copy.deepcopy(changes))
    return out


PROBLEMS["port_crossing"] = {
    # A launch crossing own ship's straight run from port (north), on a collision course at
    # the cruise speed: own ship stands on (Rule 17).
    "name": "port_crossing", "area": {"x": [0, 60], "y": [0, 45]},
    "start": {"x": 5, "y": 15, "heading_deg": 0},
    "goal": {"x": 55, "y": 15, "heading_deg": 0},
    "traffic": [{"name": "launch", "x": 30, "y": 40, "heading_deg": -90, "speed": 0.7,
                 "length": 4, "width": 1.6}],
}


PROBLEMS["fast_ferry"] = {
    # A 15 x 5 m ferry at 6 m/s crossing own ship's run from starboard, on a collision
    # course: own ship gives way and must keep out of its (large) domain.
    "name": "fast_ferry", "area": {"x": [0, 160], "y": [-70, 70]},
    "start": {"x": 10, "y": 0, "heading_deg": 0},
    "goal": {"x": 150, "y": 0, "heading_deg": 0},
    "traffic": [{"name": "ferry", "x": 80, "y": -560, "heading_deg": 90, "speed": 6.0,
                 "length": 15, "width": 5}],
}
