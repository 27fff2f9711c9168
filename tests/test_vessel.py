"""The Kingfisher preset and the derived envelope figures."""

from __future__ import annotations

import math

from asvtraj.vessel import KINGFISHER, PRESETS, vessel_from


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
