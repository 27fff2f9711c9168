"""A start or goal moored nearer an obstacle than the planner's disc: the straight berth leg,
its heading-held corridor, and whole plans out of and into berths."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from asvtraj.check.verify import verify
from asvtraj.frontend.berth import find_berth, holds_hull
from asvtraj.frontend.segments import HeadingHold
from asvtraj.frontend.stages import ROUTE_SLACK
from asvtraj.geometry.distance import footprint_signed_distance
from asvtraj.geometry.hull import hull_corners, swept_hull
from asvtraj.geometry.obstacles import Cuboid
from asvtraj.geometry.shapes import Box, Strip, box_corners
from asvtraj.pipeline import plan
from asvtraj.scenario.loader import load_scenario
from asvtraj.scenario.records import Pose
from asvtraj.scenario.vessel import KINGFISHER
from asvtraj.tolerances import BERTH_HEADING_SLACK as HEADING_SLACK
from asvtraj.world.collision import World, build_world
from asvtraj.world.space import DiscSpace, edge_radius, safety_radius

from .conftest import BASE, PAPER_FIXED
from .helpers import dense_from_csv, read_csv

PIER = Cuboid((4.7, 8.0), (5.0, 4.0), 0.0)  # the paper's left cuboid: top face at y = 10
AREA = Box(0.0, 20.0, 0.0, 20.0)


def _space(world: World) -> DiscSpace:
    """The planner's space (asvtraj.frontend.stages)."""
    return DiscSpace(world, safety_radius(KINGFISHER, 0.0) + ROUTE_SLACK,
                     edge_radius(KINGFISHER, 0.0))


def test_swept_hull_is_the_union_of_the_footprints() -> None:
    rng = np.random.default_rng(3)
    box, psi = Box(1.0, 2.5, -0.5, 0.2), 0.4
    poly = swept_hull(box, psi, KINGFISHER.length, KINGFISHER.width)
    centres = np.column_stack([rng.uniform(box.x_min, box.x_max, 200),
                               rng.uniform(box.y_min, box.y_max, 200), np.full(200, psi)])
    corners = hull_corners(centres, KINGFISHER.length, KINGFISHER.width).reshape(-1, 2)
    edges = np.roll(poly, -1, axis=0) - poly
    cross = edges[:, None, 0] * (corners[None, :, 1] - poly[:, None, 1]) \
        - edges[:, None, 1] * (corners[None, :, 0] - poly[:, None, 0])
    assert np.all(cross >= -1e-9)
    # ... and no bigger: every vertex is a hull corner of a centre at a corner of the box.
    extreme = hull_corners([(x, y, psi) for x in (box.x_min, box.x_max)
                            for y in (box.y_min, box.y_max)],
                           KINGFISHER.length, KINGFISHER.width).reshape(-1, 2)
    assert all(np.min(np.hypot(*(extreme - v).T)) < 1e-12 for v in poly)


@settings(max_examples=40, deadline=None)
@given(x=st.floats(1.0, 9.0), y=st.floats(10.3, 11.5), w=st.floats(0.0, 2.0),
       h=st.floats(0.0, 0.6), heading=st.floats(-0.6, 0.6), tol=st.sampled_from([0.0, 0.1, 0.26]))
def test_holds_hull_is_sound(x, y, w, h, heading, tol) -> None:
    """Whenever the test passes, no centre in the box and no heading in the range (sampled far
    more finely than the test does) brings the hull within the margin of the pier."""
    world = World([PIER], AREA)
    box, margin = Box(x, x + w, y, y + h), 0.05
    if not holds_hull(world, box, heading, tol, KINGFISHER, margin):
        return
    span = tol + HEADING_SLACK
    poses = [(cx, cy, psi) for cx in np.linspace(box.x_min, box.x_max, 7)
             for cy in np.linspace(box.y_min, box.y_max, 5)
             for psi in np.linspace(heading - span, heading + span, 61)]
    corners = hull_corners(poses, KINGFISHER.length, KINGFISHER.width)
    assert min(footprint_signed_distance(PIER, c) for c in corners) > margin - 1e-9


def test_holds_hull_refuses_a_box_that_reaches_the_pier() -> None:
    world = World([PIER], AREA)
    assert holds_hull(world, Box(3.0, 5.0, 10.7, 10.7), 0.0, 0.0, KINGFISHER, 0.0)
    assert not holds_hull(world, Box(3.0, 5.0, 10.3, 10.7), 0.0, 0.0, KINGFISHER, 0.0)
    # Turned by 15 degrees the hull reaches 0.66 m sideways: 0.7 m off the pier holds, barely.
    assert not holds_hull(world, Box(3.0, 5.0, 10.6, 10.6), 0.0, math.radians(15),
                          KINGFISHER, 0.0)


def test_berth_alongside_leaves_ahead_along_the_pier() -> None:
    world = World([PIER], AREA)
    space = _space(world)
    pose = Pose(4.7, 10.7, 0.0)
    assert not space.is_free(pose.xy)
    berth = find_berth("start", pose, space, world, KINGFISHER, 0.0)
    assert berth is not None and not berth.astern
    assert berth.point[1] == pytest.approx(10.7) and berth.point[0] > 7.2  # past the corner
    assert space.is_free(berth.point)
    assert berth.corridor.contains(np.vstack([pose.xy, berth.point]))
    assert holds_hull(world, berth.corridor, pose.heading, berth.heading_tol, KINGFISHER, 0.0)


def test_berth_nose_to_the_pier_backs_out_and_boxed_in_has_none() -> None:
    world = World([PIER], AREA)
    space = _space(world)
    nose_in = Pose(4.7, 10.75, -math.pi / 2)
    berth = find_berth("start", nose_in, space, world, KINGFISHER, 0.0)
    assert berth is not None and berth.astern and berth.point[1] > nose_in.y
    assert find_berth("start", nose_in, space, world, KINGFISHER, 0.0, astern=False) is None
    # A slot between two piers, closed ahead: no straight way out.
    slot = World([PIER, Cuboid((4.7, 12.1), (5.0, 1.0), 0.0),
                  Cuboid((7.8, 11.0), (1.0, 3.0), 0.0)], AREA)
    assert find_berth("start", Pose(4.7, 10.8, 0.0), _space(slot), slot, KINGFISHER,
                      0.0, astern=False) is None


BERTHS = {
    "departure alongside": ("start: {x: 2, y: 15, heading_deg: 0}",
                            "start: {x: 4.7, y: 10.7, heading_deg: 0}", "departure"),
    "departure astern": ("start: {x: 2, y: 15, heading_deg: 0}",
                         "start: {x: 4.7, y: 10.75, heading_deg: -90}", "departure"),
    "arrival alongside": ("goal: {x: 18, y: 1, heading_deg: 0}",
                          "goal: {x: 15, y: 3.3, heading_deg: 0}", "arrival"),
}
OBSTACLES = """planner: {iterations: 1500}
obstacles:
  - {type: cuboid, center: [4.7, 8], size: [5, 4]}
  - {type: cuboid, center: [15, 6], size: [5, 4]}
  - {type: cylinder, center: [13, 12], radius: 2}
"""


@pytest.mark.parametrize("case", list(BERTHS))
def test_plans_out_of_and_into_berths(case, write, cli, tmp_path) -> None:
    old, new, key = BERTHS[case]
    path = write(BASE.replace(old, new) + OBSTACLES)
    result = cli("plan", path, "--objective", "both", "--out", tmp_path / "out",
                 "--no-figures")
    assert result.exit_code == 0, result.output
    for objective in ("min_control", "min_acceleration"):
        folder = tmp_path / "out" / "test" / objective
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["status"] == "ok" and summary["verification"]["passed"]
        berth = summary["frontend"][key]
        assert berth is not None and summary["min_hull_clearance"] > 0.0
        assert summary["verification"]["max_excess"]["berth heading"] <= math.radians(1.0)
        _, data = read_csv(folder / "trajectory.csv")
        held = [i + 1 for i, seg in enumerate(summary["segments"]) if seg["heading"]
                and seg["heading"]["at_start"] == (key == "departure") and not seg["slowing"]]
        assert held and (held[0] == 1 if key == "departure"
                         else held[-1] == len(summary["segments"]))
        rows = data[np.isin(data[:, 0], held)]
        target = data[0, 4] if key == "departure" else data[-1, 4]
        tol = math.radians(berth["heading_tol_deg"]) + 1e-6
        assert np.all(np.abs(rows[:, 4] - target) <= tol)  # the heading is held
        # The berth leg meets the rest of the route inside the berth's corridor.
        box = berth["corridor"]
        meet = summary["waypoints"][held[-1] - 1 if key == "departure" else held[0] - 2]
        assert box["x_min"] - 1e-6 <= meet[0] <= box["x_max"] + 1e-6
        assert box["y_min"] - 1e-6 <= meet[1] <= box["y_max"] + 1e-6
        # An independent dense look at the hull along the whole trajectory.
        _, x, _ = dense_from_csv(data)
        corners = hull_corners(x[:, :3], 1.35, 0.98)
        world_obstacles = [Cuboid((4.7, 8), (5, 4), 0.0), Cuboid((15, 6), (5, 4), 0.0)]
        assert min(footprint_signed_distance(o, c) for o in world_obstacles
                   for c in corners[::5]) > 0.0


def test_a_start_with_no_way_out_fails_with_the_reason(write, cli, tmp_path) -> None:
    path = write(BASE.replace("start: {x: 2, y: 15, heading_deg: 0}",
                              "start: {x: 4.7, y: 10.8, heading_deg: 0}") + OBSTACLES + """\
  - {type: cuboid, center: [4.7, 12.1], size: [5, 1]}
  - {type: cuboid, center: [7.8, 11.0], size: [1, 3]}
  - {type: cuboid, center: [1.6, 11.0], size: [1, 3]}
""")
    result = cli("plan", path, "--out", tmp_path / "out")
    assert result.exit_code == 1
    assert "invalid_start" in result.stderr and "no straight leg along its heading" in \
        result.stderr.replace("\n", " ")
    assert "Traceback" not in result.output


def test_strip_around_a_segment() -> None:
    strip = Strip.around((1.0, 1.0), (4.0, 5.0), 0.2)
    corners = strip.corners()
    (ax, ay), (nx, ny) = strip.axes
    assert strip.along[1] - strip.along[0] == pytest.approx(5.0)
    assert strip.across[1] - strip.across[0] == pytest.approx(0.4)
    for p in ((1.0, 1.0), (4.0, 5.0), (2.5, 3.0)):  # the segment lies on its midline
        assert nx * p[0] + ny * p[1] == pytest.approx(sum(strip.across) / 2)
    assert np.allclose(np.sort(corners @ [ax, ay]), np.repeat(strip.along, 2))
    # A box region and its corners as a polygon sweep the same hull.
    box = Box(1.0, 2.0, 3.0, 3.5)
    assert np.allclose(swept_hull(box, 0.3, 1.35, 0.98),
                       swept_hull(box_corners(box), 0.3, 1.35, 0.98))


def test_berth_along_a_turned_pier_keeps_to_its_strip(write, cli, tmp_path) -> None:
    """Moored 0.2 m off a pier turned by 30 deg: the leg out runs diagonally, where no
    axis-aligned box holds the hull; the centre is also held to a strip along the leg."""
    path = write("""\
name: turned
area: {x: [0, 20], y: [0, 20]}
start: {x: 9.155, y: 11.464, heading_deg: 30}
goal: {x: 3, y: 3, heading_deg: 180}
obstacles:
  - {type: cuboid, center: [10, 10], size: [8, 2], yaw_deg: 30}
planner: {iterations: 1500}
""")
    pier = Cuboid((10.0, 10.0), (8.0, 2.0), math.radians(30))
    assert footprint_signed_distance(pier, hull_corners([(9.155, 11.464, math.radians(30))],
                                                         1.35, 0.98)[0]) == \
        pytest.approx(0.2, abs=1e-3)
    result = cli("plan", path, "--out", tmp_path / "out", "--no-figures")
    assert result.exit_code == 0, result.output
    folder = tmp_path / "out" / "turned" / "min_control"
    summary = json.loads((folder / "summary.json").read_text())
    lane = summary["frontend"]["departure"]["lane"]
    assert lane is not None and lane["angle_deg"] == pytest.approx(30.0)
    _, data = read_csv(folder / "trajectory.csv")
    _, x, _ = dense_from_csv(data[data[:, 0] == 1])
    a = math.radians(lane["angle_deg"])
    along = x[:, 0] * math.cos(a) + x[:, 1] * math.sin(a)
    across = -x[:, 0] * math.sin(a) + x[:, 1] * math.cos(a)
    assert np.all((along >= lane["along"][0] - 2e-3) & (along <= lane["along"][1] + 2e-3))
    assert np.all((across >= lane["across"][0] - 2e-3) & (across <= lane["across"][1] + 2e-3))
    _, x, _ = dense_from_csv(data)
    corners = hull_corners(x[:, :3], 1.35, 0.98)
    assert min(footprint_signed_distance(pier, c) for c in corners) > 0.0


def test_holds_hull_keeps_the_hull_inside_the_area() -> None:
    world = World([], AREA)  # no obstacles: only the area's edge can refuse
    assert holds_hull(world, Box(1.0, 3.0, 5.0, 5.0), 0.0, 0.0, KINGFISHER, 0.0)
    assert not holds_hull(world, Box(0.6, 3.0, 5.0, 5.0), 0.0, 0.0, KINGFISHER, 0.0)
    # Across the heading only half the beam (plus the turn) must fit.
    assert holds_hull(world, Box(5.0, 6.0, 0.6, 0.6), 0.0, 0.0, KINGFISHER, 0.0)
    assert not holds_hull(world, Box(5.0, 6.0, 0.6, 0.6), 0.0, math.radians(15),
                          KINGFISHER, 0.0)


def test_verification_checks_a_berth_legs_heading_and_strip() -> None:
    """The verification re-checks the berth bounds independently: a held heading the
    trajectory leaves, or a strip it does not keep to, fails it."""
    scenario = load_scenario(PAPER_FIXED)
    [result] = plan(scenario, ("min_control",))
    trajectory, segments = result.back.trajectory, result.front.segments
    first = trajectory.segments[0]
    turn = float(np.max(np.abs(first.x[:, 2] - first.x[0, 2])))

    def check(hold: HeadingHold, lane: Strip | None = None):
        held = (replace(segments[0], heading=hold, lane=lane), *segments[1:])
        return verify(trajectory, build_world(scenario), scenario.vessel, scenario.limits, held,
                      scenario.goal)

    assert check(HeadingHold(True, turn)).passed
    failed = check(HeadingHold(True, 0.5 * turn))
    assert not failed.passed and any("berth heading" in p for p in failed.problems)
    far = Strip(0.0, (100.0, 101.0), (100.0, 101.0))
    failed = check(HeadingHold(True, turn), far)
    assert not failed.passed and any("berth lane" in p for p in failed.problems)


def test_a_boat_moored_bow_in_backs_out_as_far_as_the_slip_needs(write, cli, tmp_path) -> None:
    """Bow-in in a slip 1.6 m wide and 5 m deep: the disc of the planner is free only some
    4 m astern, far beyond one hull length; the boat backs out along the slip, slowly (the
    surge limit astern is 0.1 m/s), over as many segments as that takes."""
    path = write("""\
name: slip
area: {x: [0, 30], y: [0, 30]}
start: {x: 10, y: 24.9, heading_deg: 90}
goal: {x: 25, y: 5, heading_deg: 0}
obstacles:
  - {type: cuboid, center: [10, 26.5], size: [6, 1.6]}
  - {type: cuboid, center: [8.7, 23.0], size: [1.0, 5.5]}
  - {type: cuboid, center: [11.3, 23.0], size: [1.0, 5.5]}
""")
    result = cli("plan", path, "--out", tmp_path / "out", "--no-figures")
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "out" / "slip" / "min_control" / "summary.json")
                         .read_text())
    departure = summary["frontend"]["departure"]
    assert departure["astern"]
    assert math.dist(departure["point"], (10, 24.9)) > 2 * KINGFISHER.length
    astern = [seg for seg in summary["segments"] if seg["astern"]]
    assert len(astern) >= 2  # 0.1 m/s astern: the leg takes longer than one segment may
    _, data = read_csv(tmp_path / "out" / "slip" / "min_control" / "trajectory.csv")
    rows = data[data[:, 0] <= len(astern)]
    assert np.all(rows[:, 5] <= 1e-6)  # surge: astern (or still) all along the leg
    assert np.all(np.abs(rows[:, 4] - math.pi / 2) <= math.radians(15) + 1e-6)
