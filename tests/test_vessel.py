"""The presets (Kingfisher, Heron, Otter), their sources and the derived envelope figures."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from asvtraj.scenario.vessel import KINGFISHER, PRESETS, vessel_from

ROOT = Path(__file__).resolve().parents[1]


def test_kingfisher_has_the_papers_model() -> None:
    v = PRESETS["kingfisher"]
    assert (v.mass, v.inertia_z, v.damping) == (29.0, 2.8, (20.0, 20.0, 20.0))
    assert (v.length, v.width) == (1.35, 0.98)
    assert v.thrust_min < 0.0 < v.thrust_max


def test_derived_envelope() -> None:
    v = KINGFISHER
    assert math.isclose(v.circumscribed_radius, math.hypot(0.675, 0.49))
    assert math.isclose(v.steady_surge_max, 2 * v.thrust_max / 20.0)
    # The envelope must cover the paper's limits: 1.7 m/s and 30 deg/s.
    assert v.steady_surge_max >= 1.7
    assert v.steady_yaw_rate_max >= math.radians(30)


def test_overrides_leave_the_preset_alone() -> None:
    v = vessel_from("kingfisher", mass=40.0)
    assert v.mass == 40.0 and KINGFISHER.mass == 29.0
    assert v.as_dict()["damping"] == [20.0, 20.0, 20.0]


def test_heron_and_otter_presets_hold_their_sources() -> None:
    heron, otter = PRESETS["heron"], PRESETS["otter"]
    assert (heron.mass, heron.damping, heron.half_beam_b) == (28.0, (16.45, 15.80, 6.0), 0.3777)
    assert (otter.mass, otter.length, otter.width, otter.half_beam_b) == (80.0, 2.0, 1.08, 0.395)
    # Fossen's Otter: full thrust holds the 6 kn top speed (Xu = 24.4 g / Umax).
    assert otter.steady_surge_max == pytest.approx(6 * 0.5144, rel=2e-3)
    for v in (heron, otter):  # the default limits (1.7 m/s, 30 deg/s) are within reach
        assert v.steady_surge_max >= 1.7 and v.steady_yaw_rate_max >= math.radians(30)


@pytest.mark.parametrize("preset, sim", [
    ("heron", ""),
    # the Otter's added mass (Fossen's best-practice ratios) and propeller lag
    ("otter", "simulation: {added_mass: [5.5, 82.5, 25.1], thruster_time_constant: 0.1}\n"),
])
def test_each_boat_plans_verifies_and_is_tracked(write, cli, tmp_path, preset, sim) -> None:
    text = (ROOT / "scenarios" / "paper.yaml").read_text()
    text = re.sub(r"(?m)^name: .*$", f"name: {preset}", text)
    text = re.sub(r"(?m)^vessel: .*\n", "", text) + f"vessel: {preset}\n" + sim
    path = write(text, f"{preset}.yaml")
    result = cli("simulate", path, "--objective", "min_control", "--out", tmp_path,
                 "--no-figures")
    assert result.exit_code == 0, result.output + result.stderr
    summary = json.loads((tmp_path / preset / "min_control" / "summary.json").read_text())
    assert summary["vessel"]["name"] == preset and summary["verification"]["passed"]
    closed = summary["experiment"]["closed_loop"]
    assert closed["collided"] is False and closed["max_cross_track"] < 0.35
