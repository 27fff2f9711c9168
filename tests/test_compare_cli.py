"""`asvtraj compare`: the paper table, batches with seeds and workers, failures as rows."""

from __future__ import annotations

import csv
import json

import pytest
import yaml

from asvtraj.world.generate import random_scenario_data

from .conftest import PAPER_FIXED


def _rows(path):
    with path.open() as fh:
        return list(csv.DictReader(fh))


def test_batch_with_seeds_and_workers_gives_one_row_per_run(tmp_path, cli) -> None:
    import numpy as np

    small = tmp_path / "small.yaml"
    data = random_scenario_data(np.random.default_rng(5), side=20.0, obstacles=2, name="small",
                                iterations=300)
    small.write_text(yaml.safe_dump(data))
    broken = tmp_path / "broken.yaml"
    broken.write_text("name: broken\narea: {x: [0, 1]}\n")
    out = tmp_path / "out"
    result = cli("compare", PAPER_FIXED, small, broken, "--seeds", "2", "--workers", "2",
                 "--out", out)
    # An invalid file is bad input (exit 2), after the batch has run everything else.
    assert result.exit_code == 2, result.output
    assert str(broken) in result.stderr and "missing required key" in result.stderr
    rows = _rows(out / "comparison.csv")
    assert len(rows) == 3 * 2 * 2  # scenarios x seeds x objectives
    assert {r["status"] for r in rows if r["scenario"] == "broken"} == {"bad_input"}
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) >= 4
    folders = [(r["folder"], r["objective"]) for r in rows]
    assert len(set(folders)) == len(folders)  # no two runs share a folder
    for r in ok:
        summary = json.loads((out / r["folder"] / r["objective"] / "summary.json").read_text())
        assert summary["seed"] == int(r["seed"]) and summary["status"] == "ok"
    seeds = {r["seed"] for r in rows if r["scenario"] == "small"}
    assert seeds == {str(data["planner"]["seed"]), str(data["planner"]["seed"] + 1)}
    assert (out / "comparison.md").read_text().count("\n|") >= 12
    assert (out / "comparison.png").stat().st_size > 0


WALLED = """name: walled
area: {x: [0, 20], y: [0, 20]}
start: {x: 2, y: 15, heading_deg: 0}
goal: {x: 15, y: 5, heading_deg: 0}
planner: {iterations: 200}
obstacles:
  - {type: cuboid, center: [15, 8], size: [6, 1]}
  - {type: cuboid, center: [15, 2], size: [6, 1]}
  - {type: cuboid, center: [12.5, 5], size: [1, 5]}
  - {type: cuboid, center: [17.5, 5], size: [1, 5]}
"""


def test_strict_batch_exits_1_on_a_failed_plan(tmp_path, cli) -> None:
    walled = tmp_path / "walled.yaml"
    walled.write_text(WALLED)
    relaxed = cli("compare", walled, "--objective", "min_control", "--out", tmp_path / "a")
    assert relaxed.exit_code == 0, relaxed.output
    strict = cli("compare", walled, "--objective", "min_control", "--strict", "--out",
                 tmp_path / "b")
    assert strict.exit_code == 1
    rows = _rows(tmp_path / "b" / "comparison.csv")
    assert [r["status"] for r in rows] == ["no_path"]


def test_budgets_and_objective_reach_every_run(tmp_path, cli) -> None:
    out = tmp_path / "out"
    result = cli("compare", PAPER_FIXED.parent / "paper.yaml", "--objective", "min_control",
                 "--iterations", "300", "--no-figures", "--out", out)
    assert result.exit_code == 0, result.output
    [row] = _rows(out / "comparison.csv")
    summary = json.loads((out / row["folder"] / "min_control" / "summary.json").read_text())
    assert summary["frontend"]["iterations"] == 300
    assert summary["frontend"]["stopped"] == "iterations"


def test_tables_and_chart_give_spread_across_seeds_and_name_failures() -> None:
    """comparison.md's per-scenario mean and standard deviation, recomputed here, and a chart
    that names failed runs instead of leaving them out, with no legend entry for rows that
    are not there."""
    import statistics

    import matplotlib

    from asvtraj.batch.compare import groups, mean_sd, write_table
    from asvtraj.output.plots import bar_chart

    rows = [{"label": f"a seed {k}", "scenario": "a", "objective": "min_control",
             "status": "ok", "avg_speed": v, "min_hull_clearance": 0.3 + k / 10,
             "total_time": 20.0 + k} for k, v in enumerate((0.5, 0.7, 0.9))]
    rows += [{"label": f"b seed {k}", "scenario": "b", "objective": "min_control",
              "status": "no_path", "reason": "walled in"} for k in range(2)]
    assert list(groups(rows)) == [("a", "min_control"), ("b", "min_control")]
    mean, sd, n = mean_sd(groups(rows)[("a", "min_control")], "avg_speed")
    assert (mean, n) == (pytest.approx(0.7), 3)
    assert sd == pytest.approx(statistics.stdev([0.5, 0.7, 0.9]))
    assert mean_sd(groups(rows)[("b", "min_control")], "avg_speed") is None
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory() as tmp:
        write_table(rows, Path(tmp))
        text = (Path(tmp) / "comparison.md").read_text()
    assert "Across seeds:" in text
    assert "| a (min_control) | 3 of 3 | 0.7000 ± 0.2000 |" in text
    assert "| b (min_control) | 0 of 2 |" in text
    entries = [{"label": "a (min_control)", "objective": "min_control", "avg_speed": 0.7,
                "avg_speed_sd": 0.2},
               {"label": "b (min_control)", "objective": "min_control", "failed": "no_path"}]
    fig = bar_chart(entries, "t")
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert any("no_path" in t for t in texts) and any("± 0.2" in t for t in texts)
    legend = [t.get_text() for t in fig.axes[-1].get_legend().get_texts()]
    assert legend == ["min_control"]  # no "quoted" entry without quoted rows
    matplotlib.pyplot.close(fig)
