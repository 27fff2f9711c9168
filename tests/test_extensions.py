"""The package's open parts, extended from outside as a user would: a constraint family of
one's own in the back-end, a new obstacle shape (an ellipse) planned around, and a COLREGs
rule of one's own (one record) planned and judged by."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
import shapely
import shapely.affinity

import asvtraj
from asvtraj.backend.layout import Rows
from asvtraj.geometry.obstacles import Obstacle
from asvtraj.traffic.encounters import EncounterKind
from asvtraj.traffic.rulebook import RULES, bow_zone
from asvtraj.traffic.rules import Judged, crossed_ahead
from asvtraj.traffic.sides import clear_of_the_bow

from .problems import scenario_mapping

SURGE_CAP = 0.5  # m/s


@dataclass(frozen=True)
class SurgeCap:
    """A toy constraint family: the surge at every knot at most ``cap``."""

    cap: float = SURGE_CAP
    name: str = "surge cap"

    def parameters(self, shape):
        return ()

    def rows(self, nlp):
        knots = nlp.knots
        return (Rows(self.name, nlp.X[3, :], 1,
                     lambda e, lim, area: (np.full(knots, -np.inf), np.full(knots, self.cap))),)


def test_a_constraint_family_added_from_outside_is_held() -> None:
    scenario = asvtraj.load(scenario_mapping("open_water"))
    free = asvtraj.plan(scenario, "min_control")
    capped = asvtraj.plan(scenario, "min_control", constraints=[SurgeCap()])
    assert free.ok and capped.ok, (free.reason, capped.reason)
    assert free.trajectory.u.max() > SURGE_CAP + 0.1  # without it the boat sails faster
    assert capped.trajectory.u.max() <= SURGE_CAP + 1e-6
    # and the slower plan takes longer, by about the ratio of the speeds
    assert capped.summary["total_time"] > free.summary["total_time"] * 1.2


@dataclass(frozen=True)
class Ellipse(Obstacle):
    """An ellipse with semi-axes ``axes`` turned by ``yaw``: the shape is its footprint
    polygon (128 vertices on the ellipse), every other answer the base class's."""

    center: tuple[float, float]
    axes: tuple[float, float]
    yaw: float = 0.0

    def footprint(self) -> shapely.Geometry:
        disc = shapely.Point(0.0, 0.0).buffer(1.0, quad_segs=32)
        scaled = shapely.affinity.scale(disc, self.axes[0], self.axes[1], origin=(0, 0))
        turned = shapely.affinity.rotate(scaled, self.yaw, origin=(0, 0), use_radians=True)
        return shapely.affinity.translate(turned, *self.center)

    def describe(self) -> str:
        return f"ellipse {self.axes[0]:g} x {self.axes[1]:g} m at {self.center}"

    def as_dict(self) -> dict[str, object]:
        return {"type": "ellipse", "center": list(self.center), "axes": list(self.axes),
                "points": self.outline().tolist()}


def test_a_new_shape_is_planned_around(tmp_path) -> None:
    """An ellipse across the straight line from start to goal: the plan goes round it, the
    dense trajectory's hull clear of its footprint (measured here with shapely), the
    summary names it, and the run's files and figures are written."""
    ellipse = Ellipse((20.0, 10.0), (5.0, 2.0), math.radians(80.0))
    scenario = replace(asvtraj.load(scenario_mapping("open_water")), obstacles=(ellipse,))
    result = asvtraj.plan(scenario, "min_control")
    assert result.ok, result.reason
    t = result.trajectory
    assert result.summary["obstacles"][0]["type"] == "ellipse"
    region = ellipse.footprint()
    length, width = scenario.vessel.length, scenario.vessel.width
    dense = result.trajectory.sample(np.linspace(t.t[0], t.t[-1], 2000))
    hulls = [shapely.affinity.translate(shapely.affinity.rotate(
        shapely.box(-length / 2, -width / 2, length / 2, width / 2), psi, origin=(0, 0),
        use_radians=True), x, y) for x, y, psi in zip(dense.x, dense.y, dense.psi, strict=True)]
    least = min(region.distance(h) for h in hulls)
    assert least > 0.0
    assert result.summary["min_hull_clearance"] == pytest.approx(least, abs=0.05)
    # the straight line from start to goal would have crossed it
    assert shapely.LineString([(t.x[0], t.y[0]), (t.x[-1], t.y[-1])]).intersects(region)
    folder = asvtraj.write_run(result, tmp_path)
    assert (folder / "map.png").stat().st_size > 0 and (folder / "trajectory.csv").is_file()


def test_a_shape_missing_an_answer_cannot_be_made() -> None:
    """No silent fall-through: a shape that gives no footprint is refused at once."""

    @dataclass(frozen=True)
    class Blob(Obstacle):
        center: tuple[float, float]

        def describe(self) -> str:
            return "blob"

        def as_dict(self) -> dict[str, object]:
            return {"type": "blob"}

    with pytest.raises(TypeError, match="footprint"):
        Blob((0.0, 0.0))  # type: ignore[abstract]


def _ahead(p: Judged) -> str | None:
    return "Rule 17, cautious: crossed ahead" if crossed_ahead(p.xy, p.t, p.vessel) else None


def test_a_rule_of_ones_own_is_planned_and_judged_by() -> None:
    """A launch crosses from port: by the rulebook own ship stands on, and its plan crosses
    ahead of the launch (the launch is on its port side at the closest approach). A cautious
    record for the same encounter, which keeps clear of the launch's bow as a give-way vessel
    would, makes the plan pass astern of it; the same record without its zone and rows only
    judges, and names the crossing ahead as broken, in its own words."""
    scenario = asvtraj.load(scenario_mapping("port_crossing", colregs={"safety_distance": 2.35}))
    kind = EncounterKind.CROSSING_STAND_ON
    cautious = replace(RULES[kind], title="Rule 17, cautious (pass astern)", own_ship_acts=True,
                       zone=bow_zone, broken=_ahead, sides=clear_of_the_bow)
    default = asvtraj.plan(scenario, "min_control")
    kept = asvtraj.plan(scenario, "min_control", rules=RULES.with_rule(cautious))
    judged = asvtraj.plan(scenario, "min_control",
                          rules=RULES.with_rule(replace(cautious, zone=None, sides=None)))
    for r in (default, kept, judged):
        assert r.ok, r.reason
        assert r.summary["traffic"][0]["encounter"] == kind
    assert default.summary["traffic"][0]["passed"] == "port"  # crossed ahead
    assert kept.summary["traffic"][0]["passed"] == "starboard"  # passed astern
    assert kept.summary["colregs"]["broken"] == []
    assert judged.summary["colregs"]["broken"] == ["launch: Rule 17, cautious: crossed ahead"]
