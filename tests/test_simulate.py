"""The experiment: the plan sailed on a richer boat, closed loop and open loop."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from asvtraj.backend.trajectory import SegmentTrajectory, Trajectory
from asvtraj.geometry.shapes import Box
from asvtraj.pipeline import plan
from asvtraj.scenario.loader import load_scenario
from asvtraj.scenario.records import Environment, SimulationSettings
from asvtraj.scenario.vessel import KINGFISHER, KINGFISHER_PAPER
from asvtraj.simulate.boat import SimBoat
from asvtraj.simulate.experiment import run_experiment, sail
from asvtraj.world.collision import World, build_world

from .conftest import PAPER
from .helpers import read_csv

CROSS_CURRENT = Environment(current=(0.0, 0.2))  # 0.2 m/s to the north, across the route


@pytest.fixture(scope="module")
def paper():
    s = load_scenario(PAPER)
    world = build_world(s)
    return s, world, {r.objective: r for r in plan(s, ("min_control", "min_acceleration"),
                                                   world=world)}


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
def test_planner_model_tracks_within_2_cm(paper, objective) -> None:
    s, world, runs = paper
    sim = replace(s, simulation=SimulationSettings(model="planner"))
    e = run_experiment(runs[objective].back.trajectory, sim, world)
    assert e.closed.metrics.max_tracking_error < 0.02
    assert e.closed.metrics.max_cross_track < 0.02
    assert e.closed.metrics.final_position_error < 0.02
    assert not e.closed.metrics.collided


@pytest.mark.parametrize("objective", ["min_control", "min_acceleration"])
@pytest.mark.parametrize("environment", [Environment(), CROSS_CURRENT], ids=["calm", "current"])
def test_rich_model_closed_loop_stays_on_the_plan(paper, objective, environment) -> None:
    s, world, runs = paper
    e = run_experiment(runs[objective].back.trajectory, replace(s, environment=environment),
                       world)
    assert e.boat.name == "rich" and e.boat.hydro.m11 == 34.0 and e.boat.hydro.m33 == 3.8
    closed, open_ = e.closed.metrics, e.open.metrics
    # The plan does not know the current here (plans for a known one: asvtraj.simulate.experiment's
    # tests below); the controller learns it, within a third of a metre of the plan.
    assert closed.max_cross_track < (0.1 if environment.current == (0.0, 0.0) else 0.35)
    assert closed.min_hull_clearance > 0.0 and not closed.collided
    assert closed.max_cross_track <= open_.max_cross_track
    if environment.current != (0.0, 0.0):
        assert open_.max_cross_track > 1.0  # replaying the thrusts drifts visibly
        assert open_.collided


def _straight(duration: float = 10.0, thrust: float = 5.0) -> Trajectory:
    t = np.linspace(0.0, duration, 11)
    x = np.zeros((11, 6))
    return Trajectory((SegmentTrajectory(t=t, x=x, F=np.full((11, 2), thrust), xdot=x.copy(),
                                         tau=np.column_stack([np.full(11, 2 * thrust),
                                                              np.zeros(11)])),))


def test_a_boat_at_rest_drifts_with_the_current() -> None:
    s = load_scenario(PAPER)
    world = World([], Box(-50, 50, -50, 50))
    still = _straight(thrust=0.0)
    boat = SimBoat.of(KINGFISHER_PAPER, SimulationSettings(), Environment(current=(0.1, -0.2)))
    run = sail(still, replace(s, obstacles=(), area=world.area), world, boat,
               closed_loop=False)
    # Zero thrust from rest over ground: drag brings the hull up to the water's speed with
    # the time constant m11 / Xu = (29 + 5) / 20 s (m22 / Yv the same), so it has moved
    # V (t - tau (1 - exp(-t / tau))).
    tau = 34.0 / 20.0
    moved = 10.0 - tau * (1.0 - math.exp(-10.0 / tau))
    assert run.state[-1, 0] == pytest.approx(0.1 * moved, rel=1e-3)
    assert run.state[-1, 1] == pytest.approx(-0.2 * moved, rel=1e-3)
    ground = np.hypot(run.state[-1, 3], run.state[-1, 4])
    assert ground == pytest.approx(math.hypot(0.1, 0.2), rel=0.02)


def test_thruster_lag_and_saturation() -> None:
    s = load_scenario(PAPER)
    world = World([], Box(-50, 50, -50, 50))
    boat = SimBoat.of(KINGFISHER, SimulationSettings(thruster_time_constant=0.5), Environment())
    run = sail(_straight(thrust=50.0), replace(s, obstacles=(), area=world.area), world,
               boat, closed_loop=False)
    assert run.thrust_cmd.max() == KINGFISHER.thrust_max  # saturated at 20 N
    k = int(np.searchsorted(run.t, 0.5))  # one time constant: 1 - 1/e of the step
    assert run.thrust[k, 0] == pytest.approx(20.0 * (1 - math.exp(-1.0)), rel=0.03)


def test_simulate_command_writes_the_experiment(tmp_path, cli, paper) -> None:
    path = tmp_path / "current.yaml"
    path.write_text(PAPER.read_text().replace("name: paper", "name: current")
                    + "environment: {current: {speed: 0.2, direction_deg: 90}}\n")
    result = cli("simulate", path, "--out", tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert "closed loop max cross-track" in result.stdout
    folder = tmp_path / "out" / "current" / "min_control"
    for name in ("experiment.csv", "open_loop.csv", "tracking.png", "map.png", "states.png",
                 "trajectory.csv", "summary.json"):
        assert (folder / name).is_file(), name
    summary = json.loads((folder / "summary.json").read_text())
    closed = summary["experiment"]["closed_loop"]
    assert set(closed) >= {"max_cross_track", "mean_cross_track", "final_position_error",
                           "final_heading_error_deg", "min_hull_clearance", "collided"}
    assert summary["experiment"]["boat"]["current"] == pytest.approx([0.0, 0.2], abs=1e-12)
    header, data = read_csv(folder / "experiment.csv")
    assert header[:7] == ["t", "x", "y", "psi", "u", "v", "r"] and "cross_track" in header
    assert data[:, header.index("cross_track")].max() == pytest.approx(
        closed["max_cross_track"], rel=1e-6)
    plain = cli("plan", path, "--out", tmp_path / "plain", "--simulate")
    assert plain.exit_code == 0
    assert (tmp_path / "plain" / "current" / "min_control" / "experiment.csv").is_file()


def too_close(tmp_path) -> object:
    """A plan forced to pass 0.3 m from a wall (given waypoint and corridors hold the centre
    there), sailed on a boat far slower to answer than the planner's (thruster lag 0.5 s,
    triple added mass): it overshoots into the wall."""
    from asvtraj.scenario.loader import load_scenario

    path = tmp_path / "too_close.yaml"
    path.write_text(
        "name: too_close\n"
        "area: {x: [0, 20], y: [0, 14]}\n"
        "vessel: kingfisher\n"
        "start: {x: 2, y: 4, heading_deg: 30}\n"
        "goal: {x: 18, y: 4, heading_deg: -30}\n"
        "obstacles: [{type: cuboid, center: [10, 10.79], size: [6, 4]}]\n"
        "waypoints: [[10, 8]]\n"
        "corridors: [{y_max: 8}, {y_max: 8}]\n"
        "objective: min_control\n"
        "simulation: {thruster_time_constant: 0.5, added_mass: [15, 15, 3]}\n")
    return path, load_scenario(path)


def test_a_simulated_collision_is_never_a_success(tmp_path, cli) -> None:
    path, scenario = too_close(tmp_path)
    (result,) = plan(scenario, simulate=True)
    assert result.verification.passed  # the plan itself is clear ...
    assert result.verification.min_hull_clearance > 0.05
    closed = result.experiment.closed.metrics  # ... the sailed run is not
    assert closed.collided and closed.min_hull_clearance < 0.0
    assert result.status == "unsafe_in_simulation" and not result.ok
    assert "touches obstacles[0]" in result.reason
    contact = closed.contact
    assert contact["obstacle"] == 0 and contact["depth_m"] == pytest.approx(
        -closed.min_hull_clearance, rel=1e-9)
    # Where and when it touched: a hull there overlaps the wall.
    k = int(np.searchsorted(result.experiment.closed.t, contact["t"]))
    assert result.experiment.closed.hull_clearance[k] < 0.0
    assert result.experiment.closed.hull_clearance[k - 1] >= 0.0

    run = cli("simulate", path, "--out", tmp_path / "out", "--no-figures")
    assert run.exit_code == 1
    assert "unsafe_in_simulation" in run.stderr and "touches obstacles[0]" in run.stderr
    folder = tmp_path / "out" / "too_close" / "min_control"
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["status"] == "unsafe_in_simulation"
    assert summary["experiment"]["closed_loop"]["contact"]["depth_m"] > 0.0
    assert not (folder / "trajectory.csv").exists()
    assert (folder / "rejected_trajectory.csv").is_file()
    # Unsimulated, the same plan is a plan like any other.
    assert cli("plan", path, "--out", tmp_path / "plain", "--no-figures").exit_code == 0
