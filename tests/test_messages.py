"""What a user reads: paths without ``..`` steps in summary.json and the command line's
output, and the messages of validate, compare and simulate (each through the CLI)."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
from pathlib import Path

import pytest

from asvtraj.scenario.loader import load_scenario
from asvtraj.scenario.paths import tidy
from tests.test_charts import ORIGIN, _write_chart

from .conftest import BASE, PAPER_FIXED, SCENARIOS

# -- paths ----------------------------------------------------------------------------------


def _detour(tmp_path: Path) -> tuple[Path, Path]:
    """A scenario in tmp/shared, and the same file named through tmp/my/../shared."""
    (tmp_path / "my").mkdir()
    shared = tmp_path / "shared"
    shared.mkdir()
    shutil.copy(PAPER_FIXED, shared / "paper_fixed.yaml")
    return shared / "paper_fixed.yaml", tmp_path / "my" / ".." / "shared" / "paper_fixed.yaml"


def test_summary_and_the_table_name_paths_without_detours(cli, tmp_path) -> None:
    plain, detour = _detour(tmp_path)
    result = cli("plan", detour, "--objective", "min_control", "--no-figures",
                 "--out", tmp_path / "my" / ".." / "out")
    assert result.exit_code == 0, result.stderr
    folder = tmp_path / "out" / "paper_fixed" / "min_control"
    assert json.loads((folder / "summary.json").read_text())["source"] == str(plain)
    assert str(folder) in result.stdout and ".." not in result.stdout


def test_a_relative_path_stays_relative(cli, tmp_path, monkeypatch) -> None:
    _detour(tmp_path)
    monkeypatch.chdir(tmp_path)
    result = cli("plan", "my/../shared/paper_fixed.yaml", "--objective", "min_control",
                 "--no-figures", "--out", "my/../out")
    assert result.exit_code == 0, result.stderr
    summary = json.loads(Path("out/paper_fixed/min_control/summary.json").read_text())
    assert summary["source"] == os.path.join("shared", "paper_fixed.yaml")
    assert " out/paper_fixed/min_control" in result.stdout


def test_chart_files_and_the_chart_command_name_paths_without_detours(cli, tmp_path,
                                                                       monkeypatch) -> None:
    (tmp_path / "charts").mkdir()
    (tmp_path / "plans").mkdir()
    _write_chart(tmp_path / "charts" / "harbour.gpkg")
    scenario = tmp_path / "plans" / "charted.yaml"
    scenario.write_text(f"name: charted\norigin: {{lat: {ORIGIN[0]}, lon: {ORIGIN[1]}}}\n"
                        "area: {x: [-100, 100], y: [-100, 75]}\n"
                        "start: {x: 20, y: -80, heading_deg: 90}\n"
                        "goal: {x: 20, y: 40, heading_deg: 90}\n"
                        "charts_from: [../plans/../charts/harbour.gpkg]\n")
    s = load_scenario(tmp_path / "charts" / ".." / "plans" / "charted.yaml")
    assert s.source == str(scenario)
    assert s.charts["files"][0]["file"] == str(tmp_path / "charts" / "harbour.gpkg")
    monkeypatch.chdir(tmp_path)
    result = cli("chart", "plans/../charts/harbour.gpkg", "--preview", "plans/../preview.png")
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].startswith(os.path.join("charts", "harbour.gpkg") + ": ")
    assert lines[-1] == "wrote preview.png" and Path("preview.png").is_file()


def test_a_detour_through_a_symbolic_link_is_kept_as_given(tmp_path) -> None:
    """``link/..`` goes up from the link's target: taking the ``..`` away would name
    another file, so the path stays as it was written."""
    (tmp_path / "deep" / "inner").mkdir(parents=True)
    (tmp_path / "deep" / "s.yaml").write_text("x")
    (tmp_path / "link").symlink_to(tmp_path / "deep" / "inner")
    through = tmp_path / "link" / ".." / "s.yaml"
    assert through.is_file()
    assert tidy(through) == through
    assert tidy(tmp_path / "deep" / "inner" / ".." / "s.yaml") == tmp_path / "deep" / "s.yaml"
    assert tidy("missing/../nothing.yaml") == Path("missing/../nothing.yaml")


# -- "did you mean" for every mapping ---------------------------------------------------------

GEO = "origin: {lat: 60.0, lon: 5.0}\n"
MISSPELT = [  # (what is added to BASE, the key the message must suggest)
    ("vessel: {preset: kingfisher, lenght: 2}\n", "length"),  # `str | VesselSpec`
    ("vessel: {preset: kingfisher, draugth: 0.5}\n", "draught"),
    ("origin: {lat: 60.0, lonn: 5.0}\n", "lon"),
    ("limits: {surg: [0, 1]}\n", "surge"),
    ("planner: {iteratons: 100}\n", "iterations"),
    ("optimizer: {intervalz: 10}\n", "intervals"),
    ("environment: {current: {sped: 0.1}}\n", "speed"),
    ("environment: {curent: {speed: 0.1}}\n", "current"),
    ("simulation: {modl: rich}\n", "model"),
    ("obstacles: [{type: cylinder, center: [5, 5], raduis: 1}]\n", "radius"),
    (GEO + "obstacles: [{type: polygon, points: [{lat: 60.0, lonn: 5.0}, [1, 1], [2, 0]]}]\n",
     "lon"),  # a {lat, lon} point inside an obstacle type
    (GEO + "waypoints: [{lat: 60.0001, lonn: 5.0001}]\n", "lon"),
    ("traffic: [{name: a, x: 5, y: 5, heading_deg: 0, sped: 1, length: 5, width: 2}]\n",
     "speed"),
    ("traffic: [{name: a, track: [{t: 0, x: 5, y: 5}, {t: 1, x: 6, yy: 5}], length: 5, "
     "width: 2}]\n", "y"),
    ("colregs: {rule: true}\n", "rules"),
    ("charts: {water_levl: 1}\n", "water_level"),
]


@pytest.mark.parametrize(("extra", "meant"), MISSPELT, ids=[m for _, m in MISSPELT])
def test_every_misspelt_key_gets_a_suggestion(cli, write, extra, meant) -> None:
    result = cli("validate", write(BASE + extra))
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr  # one mistake, one message
    assert f"did you mean {meant!r}?" in lines[0], result.stderr


def test_a_short_list_is_still_said_to_be_short(cli, write) -> None:
    result = cli("validate", write(BASE + "obstacles: [{type: polygon, points: [[1, 1], "
                                          "[2, 0]]}]\n"))
    assert result.exit_code == 2 and "expected 3 values, got 2" in result.stderr


# -- a start or goal on the charts ---------------------------------------------------------


def _charted(tmp_path: Path, start: str) -> Path:
    """The synthetic chart of test_charts (land for y > 60; 1.0 m least depth for x < 0, 10 m
    for x > 0; a quay at x = 40, y 30..60) and a boat of 1.2 m draught: it needs 1.5 m."""
    _write_chart(tmp_path / "harbour.gpkg")
    path = tmp_path / "charted.yaml"
    path.write_text(f"name: charted\norigin: {{lat: {ORIGIN[0]}, lon: {ORIGIN[1]}}}\n"
                    "area: {x: [-100, 100], y: [-100, 75]}\n"
                    "vessel: {preset: kingfisher, draught: 1.2}\n"
                    f"start: {{{start}, heading_deg: 90}}\n"
                    "goal: {x: 20, y: 40, heading_deg: 90}\ncharts_from: [harbour.gpkg]\n")
    return path


@pytest.mark.parametrize(("start", "said"), [
    ("x: 0, y: 70", "(land; polygon of"),
    ("x: -50, y: 0", "(shallow water (charted depth 1 m, needs 1.5 m); polygon of"),
    ("x: 40, y: 45", "(a charted structure, danger or mark"),
], ids=["land", "shallow", "quay"])
def test_a_start_on_the_charts_says_what_is_charted_there(cli, tmp_path, start, said) -> None:
    result = cli("validate", _charted(tmp_path, start))
    assert result.exit_code == 2
    assert "start: the hull touches obstacles[" in result.stderr and said in result.stderr, \
        result.stderr


# -- validate: the other vessels ------------------------------------------------------------


def test_validate_shows_each_vessel_s_motion_and_encounter(cli) -> None:
    """traffic.yaml: the ferry at constant velocity, the launch on a two-point track, each
    with the encounter the planner finds for them (head_on, crossing_give_way)."""
    result = cli("validate", SCENARIOS / "traffic.yaml")
    assert result.exit_code == 0, result.stderr
    text = result.stdout
    assert "track points" not in text
    assert "ferry: 6 x 2.5 m, at (50.0, 15.0) at t = 0, 0.50 m/s heading 180 deg, constant " \
           "velocity" in text
    assert "launch: 4 x 1.8 m, at (30.0, 2.0) at t = 0, 0.43 m/s heading 90 deg" in text
    kinds = re.findall(r"encounter (\w+) \(if sailed straight to the goal, at t = 0\)", text)
    assert kinds == ["head_on", "crossing_give_way"]


def test_validate_judges_encounters_on_given_waypoints_or_says_it_cannot(cli, write,
                                                                         tmp_path) -> None:
    """With given waypoints the route is known: validate names the encounter the plan's
    summary.json records; where obstacles block the straight line, it says it cannot."""
    traffic = ("traffic:\n  - {name: ferry, x: 18, y: 5, heading_deg: 90, speed: 0.5, "
               "length: 4, width: 2}\n")
    path = write(BASE + "waypoints: [[18, 15]]\n" + traffic, "given.yaml")
    given = cli("validate", path)
    assert given.exit_code == 0, given.stderr
    planned = cli("plan", path, "--objective", "min_control", "--no-figures", "--out",
                  tmp_path / "out")
    summary = json.loads((tmp_path / "out" / "test" / "min_control" /
                          "summary.json").read_text())
    kind = summary["traffic"][0]["encounter"]
    assert kind != "none", planned.stdout
    assert f"encounter {kind} (on the given waypoints, at t = 0)" in given.stdout
    walled = cli("validate", write(BASE + "obstacles: [{type: cuboid, center: [10, 8], "
                                          "size: [3, 3]}]\n" + traffic, "walled.yaml"))
    assert walled.exit_code == 0, walled.stderr
    assert "encounters: judged on the planned route" in walled.stdout
    track = cli("validate", SCENARIOS / "chelsea_traffic.yaml")
    assert "ferry: 40 x 10 m, on a track of 5 points from (5.0, 380.0) at t = 0 s to " \
           "t = 720 s" in track.stdout


# -- compare: a bad file once -------------------------------------------------------------


def test_compare_checks_a_bad_file_once_and_says_so_once(cli, tmp_path, monkeypatch) -> None:
    from asvtraj.batch import compare

    broken = tmp_path / "broken.yaml"
    broken.write_text(BASE + "obstacles: [{type: cylinder, center: [2, 15], radius: 2}]\n")
    loads = []

    def counted(path):
        loads.append(Path(path).name)
        return load_scenario(path)

    monkeypatch.setattr(compare, "load_scenario", counted)
    out = tmp_path / "out"
    result = cli("compare", broken, PAPER_FIXED, "--seeds", "2", "--no-figures", "--out", out)
    assert result.exit_code == 2
    assert loads.count("broken.yaml") == 1  # checked once, never planned
    assert result.stderr.count("start: the hull touches obstacles[0]") == 1, result.stderr
    rows = list(csv.DictReader((out / "comparison.csv").open()))
    bad = [r for r in rows if r["scenario"] == "test"]
    assert len(bad) == 4 and {r["status"] for r in bad} == {"bad_input"}
    assert not (out / "runs" / "test-seed0").exists()
    failed = (out / "comparison.md").read_text().split("Failed runs:")[1]
    assert failed.count("hull touches") == 1 and "test (all 4 runs): bad_input" in failed


# -- simulate without obstacles -----------------------------------------------------------


def test_simulate_without_obstacles_says_so(cli, write, tmp_path) -> None:
    scenario = write("name: open\narea: {x: [0, 12], y: [0, 10]}\n"
                     "start: {x: 2, y: 5, heading_deg: 0}\ngoal: {x: 8, y: 5, heading_deg: 0}\n")
    result = cli("simulate", scenario, "--objective", "min_control", "--trials", "1",
                 "--no-figures", "--out", tmp_path / "out")
    assert result.exit_code == 0, result.stderr
    trials = [line for line in result.stdout.splitlines() if " trials (seed" in line]
    assert trials and trials[0].endswith("; no obstacles"), result.stdout
    assert "least hull clearance -" not in result.stdout
