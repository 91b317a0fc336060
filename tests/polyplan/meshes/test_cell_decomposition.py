"""CellDecomposition: its answers are the shortest paths of its textbook roadmap (networkx)."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from helpers.corpus import SMALL_MAPS, component_of, get_map

import gridbridge
import polyplan
from polyplan import CellDecomposition, Status
from polyplan.testing import assert_path_valid


def _roadmap_length(cd: CellDecomposition, s, t) -> float:
    """Shortest s-t length on ``cd.graph`` with s and t joined to the centroid and portal
    midpoints of their cells (and to each other when they share one), by networkx."""
    g = nx.Graph(cd.graph)
    cells = cd.mesh.locate([s, t])
    ends = []
    for p, c in zip((s, t), cells.tolist(), strict=True):
        node = ("end", len(ends))
        g.add_node(node, pos=tuple(p))
        members = [u for u, d in cd.graph.nodes(data=True)
                   if d["cell"] == c or (d["kind"] == "portal" and cd.graph.has_edge(u, c))]
        for u in members:
            g.add_edge(node, u, weight=math.dist(p, cd.graph.nodes[u]["pos"]))
        ends.append(node)
    if cells[0] == cells[1]:
        g.add_edge(ends[0], ends[1], weight=math.dist(s, t))
    try:
        return nx.dijkstra_path_length(g, ends[0], ends[1])
    except nx.NetworkXNoPath:
        return math.inf


def _checked_queries(cd: CellDecomposition, pmap, pts, pairs):
    """Query ``cd`` between the points of each index pair; check each answer against the
    connectivity oracle and the networkx roadmap length, and yield the found ones."""
    comp = component_of(pmap, pts)
    for a, b in pairs:
        s, t = tuple(pts[a].tolist()), tuple(pts[b].tolist())
        res = cd.query(s, t)
        if comp[a] != comp[b]:
            assert res.status is Status.NO_PATH
            continue
        assert_path_valid(pmap, res, s, t)
        assert res.length == pytest.approx(_roadmap_length(cd, s, t), rel=1e-9)
        yield s, t, res


@pytest.mark.parametrize("kind", ["trapezoidal", "triangulated"])
@pytest.mark.parametrize("map_name", sorted(SMALL_MAPS))
def test_paths_are_the_roadmaps_shortest(kind, map_name):
    pmap = get_map(map_name)
    cd = CellDecomposition(pmap, kind=kind)
    nodes = {tuple(p) for _, p in cd.graph.nodes(data="pos")}
    pts = pmap.sample_free(16, seed=11)
    for s, t, res in _checked_queries(cd, pmap, pts, [(a, a + 1) for a in range(15)]):
        # Between its ends the path runs through roadmap nodes only, and after the first
        # portal midpoint every second point is a centroid (the textbook zig-zag).
        inner = [tuple(p) for p in res.path[1:-1].tolist()]
        assert all(p in nodes for p in inner)
        centroids = {tuple(p) for p in np.asarray(cd.mesh.centroids).tolist()}
        assert all(p in centroids for p in inner[1::2])
        back = cd.query(t, s)
        assert (back.path[::-1] == res.path).all()


def test_cluttered_map_and_budget():
    pmap = polyplan.datasets.load("cluttered")
    cd = CellDecomposition(pmap)
    assert cd.build_stats.extra["search_edges"] > 0
    pts = pmap.sample_free(6, seed=3)
    assert len(list(_checked_queries(cd, pmap, pts, [(0, 3), (1, 4), (2, 5)]))) == 3
    res = cd.query(tuple(pts[0]), tuple(pts[3]), max_expansions=1)
    assert res.status is Status.BUDGET_EXHAUSTED


def test_query_points_are_checked():
    pmap = get_map("one_hole")  # the hole is [4, 6] x [4, 6]
    cd = CellDecomposition(pmap)
    with pytest.raises(polyplan.InvalidQueryError, match=r"start \(5.0, 5.0\) lies inside"):
        cd.query((5.0, 5.0), (9.0, 9.0))
    with pytest.raises(polyplan.InvalidQueryError, match="goal .* outside the boundary"):
        cd.query((1.0, 1.0), (11.0, 9.0))
    with pytest.raises(polyplan.InvalidQueryError, match="goal must be a pair of finite"):
        cd.query((1.0, 1.0), (float("nan"), 1.0))
    with pytest.raises(polyplan.InvalidQueryError, match="start must be a pair"):
        cd.query((1.0, 1.0, 1.0), (9.0, 9.0))
    # Other array shapes of a point go through the map's own conversion.
    res = cd.query(np.array([[1.0], [1.0]]), (9.0, 9.0))
    assert_path_valid(pmap, res, (1.0, 1.0), (9.0, 9.0))
    # Points on the boundary and on a hole's corner are in the closed free space.
    for s, t in [((0.0, 0.0), (6.0, 6.0)), ((10.0, 5.0), (4.0, 4.0))]:
        assert_path_valid(pmap, cd.query(s, t), s, t)
    # The cells reported are the start's and the goal's, whichever way the search ran.
    fwd, back = cd.query((1.0, 1.0), (9.0, 9.0)), cd.query((9.0, 9.0), (1.0, 1.0))
    cells = cd.mesh.locate([(1.0, 1.0), (9.0, 9.0)]).tolist()
    assert [fwd.stats.extra["start_cell"], fwd.stats.extra["goal_cell"]] == cells
    assert [back.stats.extra["start_cell"], back.stats.extra["goal_cell"]] == cells[::-1]


def test_inflated_robot_map():
    # Issue 11: the shipped ROS map of a 4 m arena with round pillars, vectorised and inflated
    # by a robot radius, made the trapezoid sweep raise "cells must not overlap": its arcs
    # have nearly vertical edges with x coordinates a few units in the last place apart.
    grid = gridbridge.OccupancyGrid.from_ros(
        polyplan.datasets.path("office").with_name("robot_arena.yaml"))
    assert grid.blocked.shape == (80, 80) and grid.resolution == 0.05
    pmap = gridbridge.vectorize(grid).inflate(0.105)
    cd = CellDecomposition(pmap)
    cd.mesh.validate()
    assert min(np.ptp(cd.mesh.vertices[c][:, 0]) for c in cd.mesh.cells) > pmap.tolerance
    pts = pmap.sample_free(12, seed=8)
    found = list(_checked_queries(cd, pmap, pts, [(a, a + 1) for a in range(0, 12, 2)]))
    assert found  # the robot's free space is one room: some pairs must connect
