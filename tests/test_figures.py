"""The figures say what the plan does: no axis offset that turns noise into wiggles, boats
visible on a large map, an RRT* tree thinned where it would drown the map."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pytest
from matplotlib.collections import LineCollection

from asvtraj import plots
from asvtraj.loader import parse_scenario
from asvtraj.pipeline import plan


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
    fig = plots.map_figure(lake)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("boats drawn" in t and "x size" in t for t in labels), labels
    plt.close(fig)


def test_a_large_rrt_tree_is_thinned(lake, monkeypatch) -> None:
    edges = len(lake.front.rrt.edges)  # the island blocks the straight line: a tree grew
    assert edges >= 4
    monkeypatch.setattr(plots, "TREE_EDGES_DRAWN", 2)
    fig = plots.map_figure(lake)
    trees = [c for c in fig.axes[0].collections if isinstance(c, LineCollection)
             and "RRT* tree" in str(c.get_label())]
    assert len(trees) == 1 and len(trees[0].get_segments()) <= edges // 2 + 1
    assert "every" in trees[0].get_label()
    plt.close(fig)
