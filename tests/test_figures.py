"""The figures say what the plan does: no axis offset that turns noise into wiggles, boats
visible on a large map, an RRT* tree thinned where it would drown the map, corridors as one
outline, a yaw-rate axis whose zero is the speeds' zero, segment boundaries that never merge
into bands. (tests/test_figure_checks.py checks legends, canvas and overlaps on every
figure.)"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.patches import PathPatch

from asvtraj.output import maps, plots
from asvtraj.pipeline import plan
from asvtraj.scenario.loader import load_scenario, parse_scenario

from .conftest import SCENARIOS


@pytest.fixture(scope="module")
def lake():
    """A 200 m lake with one island: a straight-ish course, a heading that hardly changes."""
    data = {"name": "lake", "area": {"x": [0, 200], "y": [0, 200]},
            "start": {"x": 10, "y": 100, "heading_deg": 0},
            "goal": {"x": 190, "y": 100, "heading_deg": 0},
            "obstacles": [{"type": "cylinder", "center": [100, 101], "radius": 10}]}
    [result] = plan(parse_scenario(data), ("min_control",))
    assert result.ok, result.reason
    return result


def test_heading_axis_has_no_offset_and_a_sensible_span(lake) -> None:
    fig = plots.states_figure(lake)
    ax = fig.axes[0]
    fig.canvas.draw()
    assert ax.yaxis.get_offset_text().get_text() == ""
    low, high = ax.get_ylim()
    assert high - low >= plots.MIN_HEADING_SPAN_DEG - 1e-9
    plt.close(fig)


def _legend(fig) -> list[str]:
    return [t.get_text() for t in fig.legends[0].get_texts()]


def test_boats_are_drawn_large_enough_to_see_on_a_large_map(lake) -> None:
    fig = maps.map_figure(lake)
    labels = _legend(fig)
    assert any("boats drawn" in t and "x size" in t for t in labels), labels
    plt.close(fig)


def test_a_large_rrt_tree_is_thinned(lake, monkeypatch) -> None:
    edges = len(lake.front.rrt.edges)  # the island blocks the straight line: a tree grew
    assert edges >= 4
    monkeypatch.setattr(maps, "TREE_EDGES_DRAWN", 2)
    fig = maps.map_figure(lake)
    trees = [c for c in fig.axes[0].collections if isinstance(c, LineCollection)
             and "RRT* tree" in str(c.get_label())]
    assert len(trees) == 1 and len(trees[0].get_segments()) <= edges // 2 + 1
    assert "every" in trees[0].get_label()
    plt.close(fig)


@pytest.fixture(scope="module")
def marina():
    """A geographic scenario in a current, sailed on the simulated boat."""
    [result] = plan(load_scenario(SCENARIOS / "geo_marina.yaml"), ("min_control",),
                    simulate=True)
    assert result.ok, result.reason
    return result


def test_corridors_are_one_outline_and_every_drawn_thing_is_in_the_legend(lake) -> None:
    """The corridor boxes are drawn as the water they cover together: one outline in the
    legend's colour (boxes drawn one by one blended into colours no entry has)."""
    fig = maps.map_figure(lake)
    ax = fig.axes[0]
    labels = _legend(fig)
    name = next(t for t in labels if t.startswith("sailing corridors"))
    n = len(lake.front.corridors)
    assert name == f"sailing corridors ({n} box{'es' if n > 1 else ''}, together)"
    [outline] = [p for p in ax.patches if p.get_label() == name]
    assert isinstance(outline, PathPatch) and not outline.get_fill()
    legend_colour = fig.legends[0].legend_handles[labels.index(name)].get_edgecolor()
    assert legend_colour == outline.get_edgecolor()
    covered = maps.corridor_union(lake.front.corridors)
    _, x, _, _ = lake.back.trajectory.dense(4)
    inside = outline.get_path().contains_points(x[:, :2], radius=1e-6)
    assert inside.mean() > 0.99 and covered.area > 0  # the trajectory keeps to them
    assert "kept out of by the centre: margin + hull's disc" in labels
    plt.close(fig)


def test_the_current_is_an_arrow_and_a_geographic_map_has_lat_lon(marina) -> None:
    fig = maps.map_figure(marina)
    labels = _legend(fig)
    assert any(t.startswith("current 0.1 m/s") for t in labels), labels
    arrows = [p for p in fig.axes[0].patches if p.get_label().startswith("current")]
    assert len(arrows) == 1 and type(arrows[0]).__name__ == "FancyArrowPatch"
    secondary = [c for c in fig.axes[0].child_axes]
    names = {c.get_xlabel() or c.get_ylabel() for c in secondary}
    assert names == {"longitude, deg E", "latitude, deg N"}
    plt.close(fig)


def test_plan_closed_loop_and_open_loop_lines_are_told_apart(marina) -> None:
    fig = maps.map_figure(marina)
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    planned = lines["planned trajectory"]
    closed = next(ln for k, ln in lines.items() if k.startswith("sailed, closed loop"))
    open_loop = lines["open-loop replay (simulated)"]
    styles = {(ln.get_linewidth(), ln.get_linestyle(), ln.get_color()) for ln in
              (planned, closed, open_loop)}
    assert len(styles) == 3 and planned.get_linewidth() > closed.get_linewidth()
    assert planned.get_zorder() < closed.get_zorder()  # the plan never hides the sailed run
    plt.close(fig)


def test_figure_detail_leaves_out_the_search_and_the_corridors(lake) -> None:
    for detail, tree, corridors in (("full", True, True), ("plan", False, True),
                                    ("clean", False, False)):
        labels = _legend(maps.map_figure(lake, detail))
        assert any("RRT* tree" in t for t in labels) is tree, detail
        assert any(t.startswith("sailing corridors") for t in labels) is corridors, detail
        plt.close("all")
    with pytest.raises(ValueError, match="clean"):
        maps.map_figure(lake, "busy")


def test_states_tell_sway_from_yaw_rate_and_label_their_limits(marina) -> None:
    fig = plots.states_figure(marina)
    ax, twin = fig.axes[1], fig.axes[-1]
    colours = {ln.get_label(): ln.get_color() for ln in ax.get_lines() + twin.get_lines()}
    assert colours["v (sway)"] != colours["r (yaw rate)"]
    assert colours["u (surge, through the water)"] not in (colours["v (sway)"],
                                                           colours["r (yaw rate)"])
    labels = [t.get_text() for t in twin.get_legend().get_texts()]
    for name in ("surge limits", "sway limits", "yaw-rate limits",
                 "u over ground, along the heading"):
        assert name in labels, labels
    plt.close(fig)


def test_the_yaw_rate_axis_shares_the_speeds_zero(marina) -> None:
    fig = plots.states_figure(marina)
    ax, twin = fig.axes[1], fig.axes[-1]
    shares = [-low / (high - low) for low, high in (ax.get_ylim(), twin.get_ylim())]
    assert shares[0] == pytest.approx(shares[1], abs=1e-9) and 0.0 < shares[0] < 1.0
    plt.close(fig)


def test_many_segment_boundaries_are_ticked_not_drawn_across(lake, monkeypatch) -> None:
    """Past plots.SEGMENT_LINES_UP_TO boundaries, each is a short tick at the axis' foot."""
    def heights(fig) -> set[float]:
        marks = fig.axes[0].collections[-1]
        return {round(float(np.ptp(seg[:, 1])), 3) for seg in marks.get_segments()}
    fig = plots.states_figure(lake)
    assert heights(fig) == {1.0}
    plt.close(fig)
    monkeypatch.setattr(plots, "SEGMENT_LINES_UP_TO", 1)
    fig = plots.states_figure(lake)
    assert max(heights(fig)) < 0.05 and "ticked" in fig.get_suptitle()
    plt.close(fig)
