"""polyplan.plot: what it draws, on which axes, and what it refuses."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection, PathCollection  # noqa: E402
from matplotlib.patches import PathPatch  # noqa: E402
from shapely.geometry import MultiPolygon, box  # noqa: E402

import polyplan  # noqa: E402
from polyplan import PlanResult, PolygonMap, SearchStats, Status  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def world():
    pmap = polyplan.random_world(8, seed=1)
    vg = polyplan.VisibilityGraph(pmap)
    return pmap, vg, vg.query((1.0, 1.0), (99.0, 99.0))


def _no_path(planner: str = "nothing") -> PlanResult:
    return PlanResult.failed(Status.NO_PATH, planner, SearchStats())


def _legend_texts(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()]


def _colour_at(ax, point) -> tuple[int, int, int]:
    """The rendered RGB colour under a data point (what a reader of the figure sees)."""
    fig = ax.figure
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    x, y = ax.transData.transform(point)
    # Display coordinates grow upwards, image rows downwards.
    return tuple(int(c) for c in rgba[rgba.shape[0] - 1 - int(round(y)), int(round(x)), :3])


WHITE = (255, 255, 255)


def test_returns_axes_with_equal_aspect_covering_the_map(world):
    pmap, _, res = world
    ax = polyplan.plot(pmap, res)
    assert isinstance(ax, matplotlib.axes.Axes)
    assert ax.get_aspect() == 1.0
    xmin, ymin, xmax, ymax = pmap.bounds
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    assert x0 < xmin and x1 > xmax and y0 < ymin and y1 > ymax
    assert ax.get_title() == pmap.name


def test_draws_into_a_given_axes():
    pmap = PolygonMap([(0, 0), (4, 0), (4, 4), (0, 4)])
    fig, ax = plt.subplots()
    assert polyplan.plot(pmap, ax=ax, title="") is ax
    assert ax.get_title() == ""
    assert ax.get_legend() is None


def test_one_line_per_solved_result_and_legend_lengths(world):
    pmap, vg, res = world
    full = polyplan.VisibilityGraph(pmap, reduced=False).query((1.0, 1.0), (99.0, 99.0))
    ax = polyplan.plot(pmap, res, full)
    assert len(ax.lines) == 2
    np.testing.assert_allclose(ax.lines[0].get_xydata(), res.path)
    texts = _legend_texts(ax)
    assert texts[0] == f"visibility_graph: {res.length:.6g}"
    assert texts[1].startswith("visibility_graph: ")
    assert "start" in texts and "goal" in texts


def test_unsolved_result_is_listed_but_not_drawn(world):
    pmap, _, res = world
    ax = polyplan.plot(pmap, res, _no_path("stuck"))
    assert len(ax.lines) == 1
    assert "stuck: no path" in _legend_texts(ax)


def test_only_unsolved_results():
    pmap = PolygonMap([(0, 0), (4, 0), (4, 4), (0, 4)])
    budget = PlanResult.failed(Status.BUDGET_EXHAUSTED, "slow", SearchStats())
    ax = polyplan.plot(pmap, _no_path(), budget)
    assert len(ax.lines) == 0
    texts = _legend_texts(ax)
    assert texts[0] == "nothing: no path"
    assert texts[1].startswith("slow: no path")


def test_labels_replace_planner_names(world):
    pmap, _, res = world
    ax = polyplan.plot(pmap, res, _no_path(), labels=["reduced", "other"])
    assert _legend_texts(ax)[:2] == [f"reduced: {res.length:.6g}", "other: no path"]


def test_roadmap_is_drawn_edge_by_edge(world):
    pmap, vg, res = world
    ax = polyplan.plot(pmap, res, roadmap=vg.graph)
    collections = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(collections) == 1
    assert len(collections[0].get_segments()) == vg.graph.number_of_edges()
    assert len(ax.lines) == 1


def test_show_vertices_marks_every_vertex(world):
    pmap, _, _ = world
    ax = polyplan.plot(pmap, show_vertices=True)
    marks = [c for c in ax.collections if isinstance(c, PathCollection)]
    assert len(marks) == 1
    assert len(marks[0].get_offsets()) == len(pmap.vertices)


def test_obstacles_are_holes_of_the_free_space_patch():
    pmap = PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)], [[(4, 4), (6, 4), (6, 6), (4, 6)]])
    ax = polyplan.plot(pmap)
    assert _colour_at(ax, (1.0, 1.0)) == WHITE
    inside, outside = _colour_at(ax, (5.0, 5.0)), _colour_at(ax, (-0.2, 5.0))
    assert inside != WHITE and inside == outside
    # The grey obstacle is drawn over the free space, so check the white patch on its own:
    # over a red background, its hole must show red.
    (free,) = [p for p in ax.patches if p.get_facecolor()[:3] == (1.0, 1.0, 1.0)]
    _, alone = plt.subplots()
    alone.set_facecolor("red")
    alone.add_patch(PathPatch(free.get_path(), facecolor="white", edgecolor="none"))
    alone.set_xlim(-1, 11)
    alone.set_ylim(-1, 11)
    assert _colour_at(alone, (5.0, 5.0)) == (255, 0, 0)
    assert _colour_at(alone, (1.0, 1.0)) == WHITE


def test_multipolygon_free_space():
    free = MultiPolygon([box(0, 0, 4, 4).difference(box(1, 1, 2, 2)), box(6, 0, 10, 4)])
    pmap = PolygonMap.from_free_space(free)
    assert len(pmap.free_space.geoms) == 2
    vg = polyplan.VisibilityGraph(pmap)
    solved = vg.query((0.5, 0.5), (3.5, 0.5))
    apart = vg.query((0.5, 0.5), (9.0, 3.0))
    assert apart.status is Status.NO_PATH
    ax = polyplan.plot(pmap, solved, apart)
    assert len(ax.lines) == 1
    assert _colour_at(ax, (0.5, 3.0)) == WHITE
    assert _colour_at(ax, (8.0, 2.0)) == WHITE
    grey = _colour_at(ax, (1.5, 1.5))
    assert grey != WHITE and _colour_at(ax, (5.0, 2.0)) == grey
    assert any("no path" in t for t in _legend_texts(ax))


def test_renders_to_png(world, tmp_path):
    pmap, vg, res = world
    ax = polyplan.plot(pmap, res, _no_path(), roadmap=vg.graph, show_vertices=True)
    out = tmp_path / "plot.png"
    ax.figure.savefig(out)
    assert out.stat().st_size > 10_000


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"labels": ["a", "b"]}, "labels has 2 entries for 1 results"),
        ({"roadmap": "not a graph"}, "networkx graph"),
    ],
)
def test_bad_options(world, kwargs, match):
    pmap, _, res = world
    with pytest.raises(polyplan.InvalidOptionError, match=match):
        polyplan.plot(pmap, res, **kwargs)


def test_rejects_non_results_and_non_maps(world):
    pmap, _, res = world
    with pytest.raises(polyplan.InvalidOptionError, match="result 1 must be a polyplan.PlanResult"):
        polyplan.plot(pmap, res, res.path)
    with pytest.raises(polyplan.InvalidOptionError, match="pmap must be"):
        polyplan.plot(pmap.free_space, res)


def test_roadmap_without_positions(world):
    import networkx as nx

    pmap, _, res = world
    with pytest.raises(polyplan.InvalidOptionError, match="'pos'"):
        polyplan.plot(pmap, res, roadmap=nx.path_graph(3))


def test_legend_stays_in_its_panel_in_subplot_layouts(world):
    pmap, _, res = world
    fig, axes = plt.subplots(1, 2, figsize=(8, 4), layout="constrained")
    for ax in axes:
        polyplan.plot(pmap, res, ax=ax)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in axes:
        legend = ax.get_legend().get_window_extent(renderer)
        box_ = ax.get_window_extent(renderer)
        # Under its own map, within the map's width: never over the next panel.
        assert legend.y1 <= box_.y0 + 1 and box_.x0 - 1 <= legend.x0 <= legend.x1 <= box_.x1 + 1
        figure = fig.bbox
        assert legend.y0 >= figure.y0 - 1  # and inside the figure
    alone = polyplan.plot(pmap, res)  # a figure of its own: the legend on the right
    alone.figure.canvas.draw()
    r = alone.figure.canvas.get_renderer()
    assert alone.get_legend().get_window_extent(r).x0 >= alone.get_window_extent(r).x1 - 1
    with pytest.raises(polyplan.InvalidOptionError, match="legend"):
        polyplan.plot(pmap, res, legend="top")
