"""The figures say what the plan does: no axis offset that turns noise into wiggles, boats
visible on a large map, an RRT* tree thinned where it would drown the map."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pytest
from matplotlib.collections import LineCollection
from matplotlib.patches import Rectangle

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


def test_boats_are_drawn_large_enough_to_see_on_a_large_map(lake) -> None:
    fig = maps.map_figure(lake)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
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


def _legend(fig) -> list[str]:
    return [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def test_corridors_are_outlines_and_every_drawn_thing_is_in_the_legend(lake) -> None:
    fig = maps.map_figure(lake)
    ax = fig.axes[0]
    boxes = [p for p in ax.patches if isinstance(p, Rectangle)]  # the corridors and the area
    assert len(boxes) > 1 and not any(p.get_fill() for p in boxes)  # no fills to blend
    labels = _legend(fig)
    assert "kept out of by the centre: margin + hull's disc" in labels
    assert "sailing corridors (outlines)" in labels
    plt.close(fig)


def test_the_current_is_an_arrow_and_a_geographic_map_has_lat_lon(marina) -> None:
    fig = maps.map_figure(marina)
    labels = _legend(fig)
    assert any(t.startswith("current 0.1 m/s") for t in labels), labels
    arrows = [a for a in fig.axes[0].texts if getattr(a, "arrow_patch", None) is not None]
    assert len(arrows) == 1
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
        assert ("sailing corridors (outlines)" in labels) is corridors, detail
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
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for name in ("surge limits", "sway limits", "yaw-rate limits",
                 "u over ground, along the heading"):
        assert name in labels, labels
    plt.close(fig)
