"""The presets (Kingfisher, Heron, Otter), their sources and the derived envelope figures."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from asvtraj.scenario.vessel import KINGFISHER, KINGFISHER_PAPER, PRESETS, vessel_from

ROOT = Path(__file__).resolve().parents[1]


def test_kingfisher_has_the_papers_model_and_the_measured_drag() -> None:
    paper, real = PRESETS["kingfisher_paper"], PRESETS["kingfisher"]
    for v in (paper, real):
        assert (v.mass, v.inertia_z, v.damping) == (29.0, 2.8, (20.0, 20.0, 20.0))
        assert (v.length, v.width) == (1.35, 0.98)
        assert v.thrust_min < 0.0 < v.thrust_max
    assert paper.quadratic_damping == (0.0, 0.0, 0.0)
    assert real.quadratic_damping == (16.9, 0.0, 139.0)  # bsb808/pub_usv_modeling


def test_derived_envelope() -> None:
    v = KINGFISHER_PAPER
    assert math.isclose(v.circumscribed_radius, math.hypot(0.675, 0.49))
    assert math.isclose(v.steady_surge_max, 2 * v.thrust_max / 20.0)
    # The paper's model reaches the paper's limits: 1.7 m/s and 30 deg/s; the real boat,
    # with its drag, neither (the thrust bounds bind before the limits).
    assert v.steady_surge_max >= 1.7
    assert v.steady_yaw_rate_max >= math.radians(30)
    assert KINGFISHER.steady_surge_max == pytest.approx(1.057, abs=1e-3)
    assert KINGFISHER.steady_yaw_rate_max < math.radians(15)


def test_overrides_leave_the_preset_alone() -> None:
    v = vessel_from("kingfisher", mass=40.0)
    assert v.mass == 40.0 and KINGFISHER.mass == 29.0
    assert v.as_dict()["damping"] == [20.0, 20.0, 20.0]


def test_heron_and_otter_presets_hold_their_sources() -> None:
    heron, otter = PRESETS["heron"], PRESETS["otter"]
    assert (heron.mass, heron.damping, heron.half_beam_b) == (28.0, (16.45, 15.80, 6.0), 0.3777)
    assert heron.quadratic_damping == (2.942, 2.762, 5.0)  # its URDF's UUV-simulator terms
    assert (otter.mass, otter.length, otter.width, otter.half_beam_b) == (80.0, 2.0, 1.08, 0.395)
    # Fossen's Otter: full thrust holds the 6 kn top speed (Xu = 24.4 g / Umax; no surge
    # quadratic term in the file).
    assert otter.steady_surge_max == pytest.approx(6 * 0.5144, rel=2e-3)
    # Its cross-flow drag, 0.5 rho T Cd_2D L in sway (draft and Cd from the file's numbers),
    # and 10 D66 + 0.5 rho T Cd L^4 / 32 in yaw.
    rho, draft, cd = 1026.0, 80.0 / 1026.0 / (2 * 0.4 * 0.25 * 2.0), 1.0036
    assert otter.quadratic_damping[1] == pytest.approx(0.5 * rho * draft * cd * 2.0, rel=1e-3)
    assert otter.quadratic_damping[2] == pytest.approx(
        10 * 41.4 + 0.5 * rho * draft * cd * 2.0 ** 4 / 32, rel=1e-3)
    assert heron.steady_surge_max >= 1.7 and heron.steady_yaw_rate_max >= math.radians(30)
    assert otter.steady_surge_max >= 1.7


@pytest.mark.parametrize("preset, sim", [
    ("heron", ""),
    # the Otter's added mass (Fossen's best-practice ratios) and propeller lag
    ("otter", "simulation: {added_mass: [5.5, 82.5, 25.1], thruster_time_constant: 0.1}\n"),
])
def test_each_boat_plans_verifies_and_is_tracked(write, cli, tmp_path, preset, sim) -> None:
    """Each preset on the paper map, sailed on a simulated boat with that preset's own drag
    (the planner's model, plus added mass and thruster lag): tracked within 0.1 m."""
    text = (ROOT / "scenarios" / "paper.yaml").read_text()
    text = re.sub(r"(?m)^name: .*$", f"name: {preset}", text)
    text = re.sub(r"(?m)^vessel: .*\n", "", text) + f"vessel: {preset}\n" + sim
    path = write(text, f"{preset}.yaml")
    result = cli("simulate", path, "--objective", "both", "--out", tmp_path, "--no-figures")
    assert result.exit_code == 0, result.output + result.stderr
    for objective in ("min_control", "min_acceleration"):
        summary = json.loads((tmp_path / preset / objective / "summary.json").read_text())
        assert summary["vessel"]["name"] == preset and summary["verification"]["passed"]
        assert summary["experiment"]["boat"]["quadratic_damping"] == \
            list(PRESETS[preset].quadratic_damping)
        closed = summary["experiment"]["closed_loop"]
        assert closed["collided"] is False and closed["max_cross_track"] <= 0.1, objective
