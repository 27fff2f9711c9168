"""Plans the real boat can follow (issue 25): the Kingfisher's measured quadratic drag is in
the planner's model, so a simulated boat with that drag follows the plan within 0.1 m; a
planner without it (the paper's linear model) leaves the same boat far off its plan."""

from __future__ import annotations

import re

import pytest
import yaml

from asvtraj import api
from asvtraj.scenario.vessel import KINGFISHER

from .conftest import PAPER


def _paper_map(vessel: str, extra: str = "") -> dict:
    """The paper's map with another vessel model (as a mapping of the YAML keys)."""
    text = re.sub(r"(?m)^vessel: .*$", f"vessel: {vessel}", PAPER.read_text()) + extra
    return yaml.safe_load(text)


@pytest.fixture(scope="module")
def real():
    """The paper's map sailed by the real Kingfisher (its drag known to the planner)."""
    return api.plan(api.load(_paper_map("kingfisher")), objective="both", simulate=True)


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_the_real_boat_follows_a_plan_made_with_its_drag(real, objective) -> None:
    r = real[objective]
    assert r.ok, r.reason
    boat = r.summary["experiment"]["boat"]
    assert boat["quadratic_damping"] == list(KINGFISHER.quadratic_damping)  # the real one
    closed = r.summary["experiment"]["closed_loop"]
    assert closed["max_cross_track"] <= 0.1 and not closed["collided"]


def test_plans_keep_the_thrust_reserve_the_controller_uses(real) -> None:
    """The plan never asks more than 80 % of a thruster's limit; the controller, correcting
    the rich boat's differences, may use what the plan left."""
    for r in real.values():
        q = r.summary["quality"]
        assert r.summary["objective_function"]["thrust_reserve"] == 0.2
        assert q["thrust_share_max"] <= 0.8 + 1e-6
        assert r.summary["experiment"]["closed_loop"]["max_thrust_share"] <= 1.0


def test_a_planner_without_the_quadratic_drag_leaves_the_real_boat_off_its_plan() -> None:
    """The same map and boat, planned on the paper's linear model: the boat falls behind,
    cuts the last turn and strays by more than the 0.3 m margin (the README's old row)."""
    data = _paper_map("kingfisher_paper",
                      "simulation: {quadratic_damping: [16.9, 0, 139]}\n")
    r = api.plan(api.load(data), objective="min_control", simulate=True)
    assert r.summary["experiment"]["boat"]["quadratic_damping"] == [16.9, 0.0, 139.0]
    assert r.summary["experiment"]["closed_loop"]["max_cross_track"] > 0.3
