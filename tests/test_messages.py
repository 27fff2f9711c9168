"""What a user reads: paths without ``..`` steps in summary.json and the command line's
output, and the messages of validate, compare and simulate (each through the CLI)."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

from asvtraj.scenario.loader import load_scenario
from asvtraj.scenario.paths import tidy
from tests.test_charts import ORIGIN, _write_chart

from .conftest import PAPER_FIXED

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
