"""Every figure, rendered for the paper map, a traffic plan and a real chart, passes what a
reader would check by eye and a program can: each legend entry stands for something drawn
(an artist with data, carrying that label, on the figure's axes); no text leaves the canvas;
no two texts overlap; maps carry the data's credit. The real-chart case is a small window of
NOAA's Boston cell (skipped where the data is absent); the slow tier adds Helsinki (501
segments), Chelsea Piers with traffic and Kartverket's Trondheim chart.
"""

from __future__ import annotations

import itertools
import os
import types
from dataclasses import replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.artist import Artist
from matplotlib.collections import Collection
from matplotlib.colors import to_rgb
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text
from PIL import Image

from asvtraj.output import animation, maps, plots, traffic_plots, trials_plots
from asvtraj.output.chart_preview import chart_figure
from asvtraj.output.style import has_data
from asvtraj.pipeline import plan
from asvtraj.scenario.attribution import KARTVERKET, NOAA, OPENSTREETMAP
from asvtraj.scenario.charts import chart_layers
from asvtraj.scenario.loader import load_scenario
from asvtraj.simulate.trials import TrialRun, Trials

from .conftest import PAPER, ROOT, SCENARIOS

# The shared data beside the repository (as tests/test_charts.py reads it), or elsewhere.
CHARTS = Path(os.environ.get("ASVTRAJ_DATA", ROOT.parent / "shared" / "data")) / "charts"
BOSTON = CHARTS / "US5BOSBE.000"
needs_boston = pytest.mark.skipif(not BOSTON.exists(), reason=f"{BOSTON} is absent")


# --- the checks -----------------------------------------------------------------------------

def _texts(fig: plt.Figure) -> list[Text]:
    """Every text ``fig`` draws (titles, labels, the ticks in view, legends, map labels),
    once each: recorded as the figure is drawn."""
    drawn: list[Text] = []
    draw = Text.draw

    def record(self, renderer):  # noqa: ANN001, ANN202
        if self.get_visible() and self.get_text().strip() and \
                all(t is not self for t in drawn):
            drawn.append(self)
        return draw(self, renderer)
    Text.draw = record
    try:
        fig.canvas.draw()
    finally:
        Text.draw = draw
    return drawn


def _box(t: Text, renderer):  # noqa: ANN001, ANN202
    return Text.get_window_extent(t, renderer)  # the text's own box (not a leader arrow)


def _artists(fig: plt.Figure) -> list[Artist]:
    return [a for ax in fig.axes for a in ax.get_children()
            if isinstance(a, (Line2D, Patch, Collection))]


def check_figure(fig: plt.Figure) -> None:
    """The three checks of the module docstring, on ``fig`` as it will be saved."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox
    # 1. Legend entries = drawn artists.
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    drawn = _artists(fig)
    for legend in legends:
        for text in legend.get_texts():
            label = text.get_text()
            assert any(a.get_label() == label and has_data(a) for a in drawn), \
                f"legend entry {label!r} stands for nothing drawn"
    # 2. No text outside the canvas.
    texts = _texts(fig)
    for t in texts:
        b = _box(t, renderer)
        assert b.x0 >= canvas.x0 - 1 and b.y0 >= canvas.y0 - 1 and b.x1 <= canvas.x1 + 1 \
            and b.y1 <= canvas.y1 + 1, f"{t.get_text()!r} leaves the canvas: {b} / {canvas}"
    # 3. No two texts overlap.
    boxes = [(t.get_text(), _box(t, renderer)) for t in texts]
    for (a, ba), (b, bb) in itertools.combinations(boxes, 2):
        overlap = min(ba.x1, bb.x1) - max(ba.x0, bb.x0), min(ba.y1, bb.y1) - max(ba.y0, bb.y0)
        assert min(overlap) <= 0.5, f"{a!r} overlaps {b!r}"


def _credits(fig: plt.Figure) -> str:
    return " ".join(t.get_text() for t in _texts(fig))


# --- the runs -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def paper():
    [result] = plan(load_scenario(PAPER), ("min_control",))
    assert result.ok, result.reason
    return result


@pytest.fixture(scope="module")
def traffic():
    [result] = plan(load_scenario(SCENARIOS / "traffic.yaml"), ("min_control",))
    assert result.ok, result.reason
    return result


def with_trials(result, offsets_m=(0.0, 0.25, -0.6)):  # noqa: ANN001, ANN201
    """``result`` with Monte-Carlo trials for its figure, without sailing them (seconds a
    trial): each trial the plan moved sideways by an offset. The figure's own work (where
    each trial came closest to a vessel as that trial had it sail) is the real code's."""
    traj = result.back.trajectory
    t = np.linspace(traj.t_start, traj.t_end, 300)
    x, _, _ = traj.sample(t)
    normal = np.column_stack([-np.sin(x[:, 2]), np.cos(x[:, 2])])
    runs = []
    for k, d in enumerate(offsets_m):
        path = np.column_stack([x[:, :2] + d * normal, x[:, 2]])
        row = {"trial": k, "max_cross_track": abs(d), "final_error": abs(d),
               "max_along_track_error": 0.0, "min_hull_clearance": None,
               "min_area_margin": 1.0, "collided": False, "min_traffic_clearance": 1.0,
               "within_safety_distance": False}
        runs.append(TrialRun(row, path, None, t, np.full(len(t), abs(d))))
    trials = Trials(result.seed, tuple(runs))
    return replace(result, experiment=types.SimpleNamespace(trials=trials))


def _window(tmp: Path, chart: Path, text: str) -> Path:
    path = tmp / "window.yaml"
    path.write_text(text + f"charts_from: ['{chart}']\n")
    return path


@pytest.fixture(scope="module")
def boston(tmp_path_factory):
    """A 60 m run in a 120 m window of NOAA's south Boston cell: depth bands, a buoy."""
    if not BOSTON.exists():
        pytest.skip(f"{BOSTON} is absent")
    path = _window(tmp_path_factory.mktemp("boston"), BOSTON, (
        "name: boston-window\norigin: {lat: 42.2700, lon: -70.9320}\n"
        "area: {x: [-90, 30], y: [-60, 60]}\n"
        "start: {x: -40, y: -30, heading_deg: 45}\ngoal: {x: 0, y: 20, heading_deg: 45}\n"))
    [result] = plan(load_scenario(path), ("min_control",))
    assert result.ok, result.reason
    return result


def _all_figures(result) -> list[plt.Figure]:  # noqa: ANN001
    figures = [maps.map_figure(result), plots.states_figure(result)]
    if result.scenario.traffic:
        figures.append(traffic_plots.traffic_figure(result))
    if result.experiment is not None:
        figures.append(plots.tracking_figure(result))
        if result.experiment.trials is not None:
            figures.append(trials_plots.trials_figure(result))
    return figures


# --- the tests ------------------------------------------------------------------------------

def test_paper_figures_pass_the_checks(paper) -> None:
    for fig in _all_figures(paper):
        check_figure(fig)
        plt.close(fig)


def test_traffic_figures_pass_the_checks_and_locate_the_vessels(traffic) -> None:
    figures = _all_figures(traffic) + [trials_plots.trials_figure(with_trials(traffic))]
    for fig in figures:
        check_figure(fig)
    labels = [t.get_text() for t in figures[0].legends[0].get_texts()]
    assert "ferry (predicted)" in labels and "launch (predicted)" in labels
    # each closest approach is written on the map with its distance and time
    texts = [t.get_text() for t in figures[0].axes[0].texts]
    for p in traffic.traffic.passages:
        assert f"{p.vessel.name}: {p.clearance:.1f} m at {p.clearance_time:.0f} s" in texts
    # trials.png shows the vessels and where each trial came closest to one, named in red
    # where inside the safety distance (the plan moved 0.6 m to the ferry's side is)
    trial_labels = [t.get_text() for t in figures[-1].legends[0].get_texts()]
    assert "ferry (predicted)" in trial_labels and "each trial's closest approach" in \
        trial_labels, trial_labels
    plt.close("all")


def test_the_animation_draws_hulls_to_scale_and_keeps_its_legend(traffic, tmp_path,
                                                                  monkeypatch) -> None:
    """The frame holds the map, the readout and a zoom (own hull to scale there: its drawn
    length is the vessel's); nothing is cut off."""
    monkeypatch.setattr(animation, "FRAMES", 3)
    checked = []

    def spy(fig):  # noqa: ANN001, ANN202
        freeze(fig)
        check_figure(fig)
        checked.append(fig)
    freeze = animation.freeze_layout
    monkeypatch.setattr(animation, "freeze_layout", spy)
    path = tmp_path / "animation.gif"
    assert animation.write_animation(traffic, path) == 3
    fig = checked[0]
    zoom = fig.axes[-1]
    own = next(p for p in zoom.patches if p.get_facecolor()[:3] ==
               pytest.approx(to_rgb(animation.OWN)))
    corners = own.get_xy()[:4]
    assert np.hypot(*(corners[1] - corners[0])) == pytest.approx(traffic.scenario.vessel.length)
    with Image.open(path) as im:
        assert im.size[0] >= 600 and im.n_frames == 3


@needs_boston
def test_real_chart_figures_pass_the_checks_and_credit_noaa(boston, tmp_path) -> None:
    assert boston.scenario.attribution == (NOAA,)
    figures = _all_figures(boston)
    for fig in figures:
        check_figure(fig)
    assert NOAA in _credits(figures[0])
    bars = [ax for ax in figures[0].axes if ax.get_label() == "<colorbar>"]
    assert len(bars) == 1  # the depth bands' scale
    plt.close("all")


@needs_boston
def test_chart_preview_bands_shallow_water_and_credits_the_producer() -> None:
    kind, layers = chart_layers(BOSTON)
    fig = chart_figure(BOSTON, layers)
    check_figure(fig)
    assert NOAA in _credits(fig)
    bar = next(ax for ax in fig.axes if ax.get_label() == "<colorbar>")
    ticks = [t.get_text() for t in bar.get_yticklabels()]
    assert {"0", "1", "2", "5"} <= set(ticks), ticks  # the first metres resolved
    assert any(t.startswith("dries") for t in ticks), ticks  # the cell has drying areas
    plt.close(fig)


def test_a_blocked_search_writes_a_map_marking_where(tmp_path, cli, monkeypatch) -> None:
    """A traffic_conflict from the search in space and time: exit 1, summary.json, and a
    map with the vessel that blocked it where it was then (a 14 m safety distance on 30 m
    of water; the search's budget cut, as its answer is the same, only sooner)."""
    from asvtraj.frontend import timing
    monkeypatch.setattr(timing, "ITERATIONS", 150)
    text = (SCENARIOS / "traffic.yaml").read_text().replace(
        "safety_distance: null", "safety_distance: 14")
    path = tmp_path / "blocked.yaml"
    path.write_text(text)
    result = cli("plan", path, "--objective", "min_control", "--out", tmp_path)
    assert result.exit_code == 1, result.output
    folder = tmp_path / "traffic" / "min_control"
    assert "traffic_conflict" in (folder / "summary.json").read_text()
    assert (folder / "map.png").exists()
    [r] = plan(load_scenario(path), ("min_control",))
    assert r.status == "traffic_conflict" and r.blocked is not None
    fig = maps.map_figure(r)
    check_figure(fig)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert any(t.startswith(f"blocked by {r.blocked[0]}") for t in texts), texts
    plt.close(fig)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["helsinki.yaml", "chelsea_traffic.yaml"])
def test_harbour_figures_pass_the_checks(name, tmp_path) -> None:
    scenario = load_scenario(SCENARIOS / name)
    [result] = plan(scenario, ("min_control",))
    assert result.ok, result.reason
    for fig in _all_figures(result):
        check_figure(fig)
    if name == "helsinki.yaml":
        assert scenario.attribution == (OPENSTREETMAP,)
    animation.FRAMES, frames = 4, animation.FRAMES
    try:
        animation.write_animation(result, tmp_path / "a.gif")
    finally:
        animation.FRAMES = frames
    plt.close("all")


@pytest.mark.slow
def test_sailed_traffic_trials_figures_pass_the_checks() -> None:
    """The heavy variant of the traffic case: sailed on the simulated boat, with trials."""
    [result] = plan(load_scenario(SCENARIOS / "traffic.yaml"), ("min_control",),
                    simulate=True, trials=3)
    assert result.experiment is not None and result.experiment.trials is not None
    for fig in _all_figures(result):
        check_figure(fig)
    plt.close("all")


@pytest.mark.slow
@pytest.mark.skipif(not (CHARTS / "Trondheim.gdb").exists(), reason="Trondheim.gdb is absent")
def test_kartverket_chart_figures_credit_kartverket(tmp_path) -> None:
    path = _window(tmp_path, CHARTS / "Trondheim.gdb", (
        "name: trondheim-window\norigin: {lat: 63.4385, lon: 10.4000}\n"
        "area: {x: [-600, 600], y: [500, 1300]}\n"
        "start: {x: -400, y: 800, heading_deg: 0}\ngoal: {x: 500, y: 1100, heading_deg: 30}\n"))
    [result] = plan(load_scenario(path), ("min_control",))
    assert result.ok, result.reason
    fig = maps.map_figure(result)
    check_figure(fig)
    assert KARTVERKET in _credits(fig)
    preview = chart_figure(CHARTS / "Trondheim.gdb", chart_layers(CHARTS / "Trondheim.gdb")[1])
    check_figure(preview)
    assert KARTVERKET in _credits(preview)
    plt.close("all")


def test_comparison_chart_formats_spreads_and_keeps_failures_clear() -> None:
    """comparison.png: a spread far below the value's last digit reads "< 0.001", the
    legend sits clear of the failure words, every row label whole."""
    entries = [{"label": "paper (min_control), 2 of 2 seeds ok", "objective": "min_control",
                "avg_speed": 0.8001, "avg_speed_sd": 0.00027, "min_hull_clearance": 0.409,
                "min_hull_clearance_sd": 6.8e-05, "total_time": 28.63,
                "total_time_sd": 0.011},
               {"label": "paper (min_acceleration), 2 of 2 seeds ok",
                "objective": "min_acceleration", "avg_speed": 0.508, "avg_speed_sd": 0.0037},
               {"label": "broken (min_control), 0 of 2 seeds ok", "objective": "min_control",
                "failed": "bad_input"},
               {"label": "broken (min_acceleration), 0 of 2 seeds ok",
                "objective": "min_acceleration", "failed": "bad_input"}]
    fig = plots.bar_chart(entries, "asvtraj comparison: 2 scenarios x 2 seeds")
    check_figure(fig)
    legend = [t.get_text() for t in fig.axes[-1].get_legend().get_texts()]
    assert legend == ["min_control", "min_acceleration"]
    assert [ax.get_title() for ax in fig.axes] == [
        "average speed, m/s", "min obstacle distance, m", "min hull clearance, m",
        "average control input", "total time, s"]
    texts = [t.get_text().strip() for ax in fig.axes for t in ax.texts]
    assert "0.409 ± <0.001" in texts and "0.800 ± <0.001" in texts, texts
    assert "28.6 ± 0.0" not in texts and "28.6 ± <0.1" in texts, texts
    assert "0.508 ± 0.004" in texts, texts
    plt.close(fig)
