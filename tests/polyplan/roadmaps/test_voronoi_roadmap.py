"""The Voronoi roadmap: a real generalised Voronoi diagram, clearance, retraction, queries.

Known medial axes (a corridor, a square ring) check the diagram itself; a bisection over
eroded free space (shapely ``buffer(-c)``) gives the best bottleneck clearance between two
points, which the planner's roadmap part must reach to within 10 %.
"""

from __future__ import annotations

import math
import re

import networkx as nx
import numpy as np
import pytest
import shapely
from helpers.corpus import get_map
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, MultiLineString, Point

import polyplan
from polyplan import InvalidOptionError, InvalidQueryError, Status, VoronoiRoadmap
from polyplan.planning.roadmap import check_roadmap
from polyplan.roadmaps.voronoi_roadmap import default_resolution
from polyplan.testing import assert_path_valid, assert_same_length


def _roadmap_lines(vr: VoronoiRoadmap) -> MultiLineString:
    pos = vr.graph.nodes(data="pos")
    return MultiLineString([[pos[u], pos[v]] for u, v in vr.graph.edges])


def _node_xy(vr: VoronoiRoadmap) -> np.ndarray:
    return np.array([vr.graph.nodes[i]["pos"] for i in range(vr.graph.number_of_nodes())])


def _max_deviation(points: np.ndarray, geom) -> float:
    return float(shapely.distance(shapely.points(points), geom).max())


def _bottleneck(pmap: polyplan.PolygonMap, a, b, iters: int = 30) -> float:
    """Largest c for which a and b lie in one component of the free space eroded by c."""
    free = pmap.free_space
    pa, pb = Point(a), Point(b)
    lo, hi = 0.0, float(min(free.boundary.distance(pa), free.boundary.distance(pb)))

    def joined(c: float) -> bool:
        eroded = free.buffer(-c, quad_segs=32)
        parts = getattr(eroded, "geoms", [eroded])
        return any(p.intersects(pa) and p.intersects(pb) for p in parts)

    if joined(hi):
        return hi
    for _ in range(iters):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if joined(mid) else (lo, mid)
    return lo


def _check_clearance(pmap, vr, res) -> None:
    """Reported clearances are the path's, and the roadmap part is nearly the widest."""
    bnd = pmap.free_space.boundary
    path = res.path
    assert res.stats.extra["min_clearance"] == pytest.approx(
        LineString(path).distance(bnd) if len(path) > 1 and res.length > 0 else 0.0,
        abs=1e-9)
    if res.stats.extra["start_link"] == "direct":
        return
    inner = path[1:-1]
    part = LineString(inner) if len(inner) > 1 else Point(inner[0])
    roadmap_c = res.stats.extra["roadmap_clearance"]
    assert roadmap_c == pytest.approx(part.distance(bnd), abs=1e-9)
    best = _bottleneck(pmap, inner[0], inner[-1])
    assert roadmap_c >= 0.9 * best, (roadmap_c, best)


# -- the diagram ----------------------------------------------------------------------------


def test_corridor_roadmap_is_its_centre_line():
    pmap = polyplan.PolygonMap([(0, 0), (20, 0), (20, 2), (0, 2)])
    vr = VoronoiRoadmap(pmap, resolution=0.1)
    h = vr.build_stats.extra["resolution"]
    axis = MultiLineString([[(1, 1), (19, 1)], [(0, 0), (1, 1)], [(0, 2), (1, 1)],
                            [(20, 0), (19, 1)], [(20, 2), (19, 1)]])
    # Between parallel walls a gap w apart the sample ridges stay within h^2 / (8 w) of the
    # mid line (0.000625 here); one spacing is a generous bound that also covers the corners.
    assert _max_deviation(_node_xy(vr), axis) <= h
    centre = np.column_stack([np.linspace(1, 19, 200), np.ones(200)])
    assert _max_deviation(centre, _roadmap_lines(vr)) <= h
    assert nx.is_connected(vr.graph)


def _square_ring_axis() -> MultiLineString:
    # Room [0, 10]^2 around the obstacle [4, 6]^2. In the corner square [0, 4]^2 the nearest
    # obstacle point is the corner (4, 4): the axis is the room diagonal up to x0, then the
    # parabola y = 2 + (x - 4)^2 / 8 equidistant from the wall y = 0 and that corner.
    x0 = 4 * math.sqrt(2) / (1 + math.sqrt(2))
    xs = np.linspace(x0, 4, 60)
    octant = [np.array([[0.0, 0.0], [x0, x0]]),
              np.column_stack([xs, 2 + (xs - 4) ** 2 / 8]),
              np.array([[4.0, 2.0], [5.0, 2.0]])]
    lines = []
    for piece in octant:
        for swap in (False, True):
            p = piece[:, ::-1] if swap else piece
            for sx in (1, -1):
                for sy in (1, -1):
                    lines.append(np.column_stack([5 + sx * (p[:, 0] - 5),
                                                  5 + sy * (p[:, 1] - 5)]))
    return MultiLineString([line.tolist() for line in lines])


def test_square_ring_roadmap_is_its_medial_axis():
    pmap = polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)],
                               [[(4, 4), (6, 4), (6, 6), (4, 6)]])
    vr = VoronoiRoadmap(pmap, resolution=0.1)
    h = vr.build_stats.extra["resolution"]
    axis = _square_ring_axis()
    assert _max_deviation(_node_xy(vr), axis) <= h
    # Every axis point away from the room corners (where clearance falls to 0 and the
    # ridges of neighbouring samples are dropped) is within one spacing of the roadmap.
    pts = np.array([axis.interpolate(d).coords[0]
                    for d in np.linspace(0, axis.length, 2000)])
    corner_dist = np.min([np.hypot(*(pts - c).T) for c in [(0, 0), (10, 0), (0, 10),
                                                            (10, 10)]], axis=0)
    assert _max_deviation(pts[corner_dist > 4 * h], _roadmap_lines(vr)) <= h
    assert nx.is_connected(vr.graph)


def test_graph_follows_the_roadmap_conventions_and_carries_clearance():
    pmap = get_map("shipped_office")
    vr = VoronoiRoadmap(pmap)
    g = vr.graph
    check_roadmap(g)
    assert nx.is_frozen(g)
    assert g.number_of_nodes() == vr.build_stats.nodes > 0
    assert g.number_of_edges() == vr.build_stats.edges
    assert {k for _, k in g.nodes(data="kind")} == {"voronoi"}
    bnd = pmap.free_space.boundary
    xy = _node_xy(vr)
    clear = np.array([g.nodes[i]["clearance"] for i in range(len(xy))])
    np.testing.assert_allclose(clear, shapely.distance(shapely.points(xy), bnd), atol=1e-9)
    assert (clear > 0).all()
    rng = np.random.default_rng(0)
    edges = list(g.edges(data="clearance"))
    for k in rng.choice(len(edges), 200, replace=False):
        u, v, c = edges[k]
        assert c == pytest.approx(LineString([g.nodes[u]["pos"], g.nodes[v]["pos"]])
                                  .distance(bnd), abs=1e-9)
        assert c <= min(clear[u], clear[v]) + 1e-12
    u, v = zip(*g.edges)
    assert pmap.segments_free(xy[list(u)], xy[list(v)]).all()
    # one connected piece per free component
    assert nx.number_connected_components(g) == len(pmap.components)


def test_default_resolution():
    office = get_map("shipped_office")
    assert default_resolution(office) == pytest.approx(30 / 100)
    # Coarser than extent / 20 is never used: the walls would not hold a connected diagram.
    coarse = VoronoiRoadmap(office, resolution=1000.0)
    assert coarse.build_stats.extra["resolution"] == pytest.approx(30 / 20)
    assert "resolution=1000" in repr(coarse)
    assert nx.number_connected_components(coarse.graph) == 1
    # Two obstacles 0.4 apart in a world of side 100: the largest spacing is 1, yet the
    # sampling adapts to the slot between them, which is in the diagram.
    pmap = polyplan.PolygonMap([(0, 0), (100, 0), (100, 100), (0, 100)],
                               [[(20, 20), (49.8, 20), (49.8, 80), (20, 80)],
                                [(50.2, 20), (80, 20), (80, 80), (50.2, 80)]])
    assert default_resolution(pmap) == pytest.approx(1.0)
    vr = VoronoiRoadmap(pmap)
    assert vr.build_stats.extra["refinements"] == 0
    assert _max_deviation(np.array([[50.0, 30.0], [50.0, 70.0]]), _roadmap_lines(vr)) < 0.01


# -- adaptive sampling ------------------------------------------------------------------------


def _check_graph_against_shapely(pmap, vr, n_edges: int = 300) -> None:
    """Every edge free (the exact predicate); clearances are shapely's distances."""
    g = vr.graph
    xy = _node_xy(vr)
    edges = np.array(list(g.edges))
    assert pmap.segments_free(xy[edges[:, 0]], xy[edges[:, 1]]).all()
    bnd = pmap.free_space.boundary
    clear = np.array([g.nodes[i]["clearance"] for i in range(len(xy))])
    np.testing.assert_allclose(clear, shapely.distance(shapely.points(xy), bnd), atol=1e-9)
    rng = np.random.default_rng(1)
    pick = rng.choice(len(edges), min(n_edges, len(edges)), replace=False)
    lines = shapely.linestrings(np.stack([xy[edges[pick, 0]], xy[edges[pick, 1]]], axis=1))
    got = np.array([g.edges[int(u), int(v)]["clearance"] for u, v in edges[pick]])
    np.testing.assert_allclose(got, shapely.distance(lines, bnd), atol=1e-9)
    assert nx.number_connected_components(g) == len(pmap.components)


@pytest.mark.parametrize("name", ["cluttered", "maze", "floor_plan"])
def test_shipped_maps_roadmap_is_free_exact_and_whole(name):
    pmap = polyplan.datasets.load(name)
    vr = VoronoiRoadmap(pmap)
    _check_graph_against_shapely(pmap, vr)
    # The diagram came out whole at the first spacing: no stray piece from sparse samples.
    assert vr.build_stats.extra["refinements"] == 0
    assert vr.build_stats.extra["pruned_nodes"] == 0
    pts = pmap.sample_free(12, seed=3)
    for s, t in zip(pts[:6], pts[6:]):
        s, t = tuple(s), tuple(t)
        res = vr.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert_same_length(res, vr.query(t, s), 1e-9)


def test_cluttered_needs_far_fewer_samples_than_uniform_spacing():
    pmap = polyplan.datasets.load("cluttered")
    vr = VoronoiRoadmap(pmap)
    v = pmap.vertices
    perimeter = float(np.hypot(*(v[pmap.vertex_next] - v).T).sum())
    # A uniform spacing that puts two samples across the narrowest gap between two rings.
    rings = [r for poly in pmap.free_space.geoms for r in (poly.exterior, *poly.interiors)]
    _, gaps = shapely.STRtree(rings).query_nearest(rings, exclusive=True, return_distance=True)
    uniform = perimeter / (float(gaps.min()) / 2)
    assert vr.build_stats.extra["samples"] < 0.3 * uniform
    # ... and no more than a few per largest spacing on top of the vertices
    assert vr.build_stats.extra["samples"] < len(v) + 3 * perimeter / vr.resolution


def test_parallel_slot_is_sampled_densely_and_its_clearance_kept():
    # A slot 0.4 wide and 60 long in a world of side 100 (largest spacing 1). Between parallel
    # walls every point of the mid line is a bottleneck, so the spacing there is 0.35 times
    # the half-width, and the sampled ridges lose at most 0.35**2 / 16 of the clearance. One
    # wall is thin (0.12), so its side is sampled by another rule and the samples of the two
    # walls do not line up (at the free-space spacing they would lose 1/16).
    pmap = polyplan.PolygonMap([(0, 0), (100, 0), (100, 100), (0, 100)],
                               [[(20, 20), (49.8, 20), (49.8, 80), (20, 80)],
                                [(50.2, 20), (50.32, 20), (50.32, 80), (50.2, 80)]])
    vr = VoronoiRoadmap(pmap)
    _check_graph_against_shapely(pmap, vr)
    xy = _node_xy(vr)
    clear = np.array([vr.graph.nodes[i]["clearance"] for i in range(len(xy))])
    mid = (np.abs(xy[:, 0] - 50) < 0.2) & (xy[:, 1] > 25) & (xy[:, 1] < 75)
    assert mid.sum() > 0.9 * 50 / (0.35 * 0.2)  # about one node per sample along a wall
    assert clear[mid].min() >= 0.2 * (1 - 0.35**2 / 16) - 1e-12
    assert clear[mid].max() <= 0.2 + 1e-12


def test_bottleneck_between_a_corner_and_a_wall_is_exact():
    # A wedge hangs from the ceiling with its tip 1 above the floor: the only way from left
    # to right passes under the tip, with clearance exactly 0.5. The tip's foot on the floor
    # is a sample, so the sampled diagram has that exact clearance, however sparse the rest.
    pmap = polyplan.PolygonMap([(0, 0), (20, 0), (20, 10), (0, 10)],
                               [[(6.2, 10), (10.37, 1), (14.5, 10)]])
    for resolution in (None, 2.0):
        vr = VoronoiRoadmap(pmap, resolution=resolution)
        res = vr.query((2.0, 5.0), (18.0, 5.0))
        assert_path_valid(pmap, res, (2.0, 5.0), (18.0, 5.0))
        assert res.stats.extra["width"] == pytest.approx(0.5, abs=1e-9)
        assert res.stats.extra["roadmap_clearance"] == pytest.approx(0.5, abs=1e-9)
        assert _bottleneck(pmap, res.path[1], res.path[-2]) == pytest.approx(0.5, abs=1e-3)


@pytest.mark.parametrize("pmap", [
    # thin star spikes next to other obstacles: samples on one side of a spike would claim
    # free space on the other side through it, unless its tip keeps them off
    polyplan.random_world(46, seed=100, coverage=0.3),
    # merged boxes leave acute free wedges, whose sides are a passage of their own
    polyplan.random_world(43, seed=85, coverage=0.289, kinds=("box",)),
], ids=["spikes", "wedges"])
def test_sparse_samples_do_not_break_the_diagram(pmap):
    vr = VoronoiRoadmap(pmap)
    assert vr.build_stats.extra["refinements"] == 0
    assert vr.build_stats.extra["pruned_nodes"] == 0
    _check_graph_against_shapely(pmap, vr)


def test_sampled_route_width_matches_the_erosion_oracle():
    # The widest route between the two retraction points against the largest clearance c
    # for which they stay joined in the free space eroded by c (shapely buffer).
    pmap = polyplan.random_world(12, seed=4, size=50.0)
    vr = VoronoiRoadmap(pmap)
    pts = pmap.sample_free(40, seed=5)
    ratios = []
    for s, t in zip(pts[:20], pts[20:]):
        res = vr.query(tuple(s), tuple(t))
        assert res.ok
        if res.stats.extra["start_link"] == "direct":
            continue
        best = _bottleneck(pmap, res.path[1], res.path[-2], iters=20)
        ratios.append(res.stats.extra["width"] / best)
    assert len(ratios) >= 8
    assert np.median(ratios) >= 0.99 and min(ratios) >= 0.9
    assert max(ratios) <= 1 + 1e-3  # no route is wider than the free space allows


# -- queries ----------------------------------------------------------------------------------


def test_path_takes_the_wide_way_round():
    # The way under the obstacle is shorter but 1 wide; the way over it is 3 wide.
    pmap = polyplan.PolygonMap([(0, 0), (20, 0), (20, 12), (0, 12)],
                               [[(5, 1), (15, 1), (15, 9), (5, 9)]])
    vr = VoronoiRoadmap(pmap)
    s, t = (2.0, 3.0), (18.0, 3.0)
    res = vr.query(s, t)
    assert_path_valid(pmap, res, s, t)
    assert res.path[:, 1].max() > 9
    assert res.stats.extra["roadmap_clearance"] >= 0.9 * 1.5
    _check_clearance(pmap, vr, res)
    vg = polyplan.VisibilityGraph(pmap).query(s, t)
    assert res.length > vg.length


@pytest.mark.parametrize("map_name", ["one_hole", "u_obstacle", "shipped_narrow_passage",
                                      "shipped_office", "random_8_1"])
def test_queries_are_valid_symmetric_and_wide(map_name):
    pmap = get_map(map_name)
    vr = VoronoiRoadmap(pmap)
    pts = pmap.sample_free(8, seed=1)
    for s, t in zip(pts[:4], pts[4:]):
        s, t = tuple(s), tuple(t)
        res = vr.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert_same_length(res, vr.query(t, s), 1e-9)
        _check_clearance(pmap, vr, res)


def test_start_and_goal_on_the_boundary():
    pmap = get_map("u_obstacle")
    vr = VoronoiRoadmap(pmap)
    corner, on_edge, inner = (2.0, 2.0), (5.0, 4.0), (9.0, 9.0)  # U corner, U's pocket floor
    for s, t in [(corner, on_edge), (on_edge, inner), ((0.0, 0.0), (5.0, 7.0))]:
        res = vr.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert res.stats.extra["min_clearance"] == pytest.approx(0.0, abs=1e-9)
        assert res.stats.extra["roadmap_clearance"] > 0
        assert res.stats.extra["start_link"] == "gradient"
        assert_same_length(res, vr.query(t, s), 1e-9)


def test_start_equals_goal_and_visible_goal():
    pmap = get_map("one_hole")
    vr = VoronoiRoadmap(pmap)
    res = vr.query((1, 1), (1, 1))
    assert res.ok and res.length == 0.0 and res.path.shape == (2, 2)
    res = vr.query((1, 1), (9, 1))
    assert res.path.tolist() == [[1, 1], [9, 1]]
    assert res.stats.extra["start_link"] == "direct"
    assert res.stats.extra["min_clearance"] == pytest.approx(1.0)


def test_no_path_between_components():
    vr = VoronoiRoadmap(get_map("island"))
    res = vr.query((1, 1), (5, 5))
    assert res.status is Status.NO_PATH and res.path.shape == (0, 2)
    assert math.isnan(res.stats.extra["min_clearance"])


def test_budget():
    vr = VoronoiRoadmap(get_map("shipped_office"))
    s, t = (2.0, 2.0), (27.0, 17.0)
    full = vr.query(s, t)
    assert full.ok and full.stats.expansions > 1
    tight = vr.query(s, t, max_expansions=1)
    assert tight.status is Status.BUDGET_EXHAUSTED and math.isinf(tight.length)
    assert vr.query(s, t, max_expansions=full.stats.expansions).ok
    for bad in (0, -3, 1.5, True):
        with pytest.raises(InvalidQueryError, match="max_expansions"):
            vr.query(s, t, max_expansions=bad)


@pytest.mark.parametrize("bad", [-1.0, 0, 0.0, math.nan, math.inf, "0.1", True])
def test_bad_resolution(bad):
    with pytest.raises(InvalidOptionError, match=r"resolution .*" + re.escape(repr(bad))):
        VoronoiRoadmap(get_map("one_hole"), resolution=bad)


def test_too_fine_resolution_is_refused():
    with pytest.raises(InvalidOptionError, match="boundary samples"):
        VoronoiRoadmap(get_map("one_hole"), resolution=1e-6)


def test_registered_and_repr():
    assert polyplan.PLANNERS["voronoi_roadmap"] is VoronoiRoadmap
    vr = VoronoiRoadmap(get_map("one_hole"), resolution=0.2)
    assert "resolution=0.2" in repr(vr)
    with pytest.raises(InvalidOptionError, match="PolygonMap"):
        VoronoiRoadmap("office")


@settings(max_examples=8)
@given(k=st.integers(2, 7), seed=st.integers(0, 10_000), qseed=st.integers(0, 10_000))
def test_random_worlds(k, seed, qseed):
    pmap = polyplan.random_world(k, seed=seed, size=50.0)
    vr = VoronoiRoadmap(pmap)
    s, t = (tuple(p) for p in pmap.sample_free(2, seed=qseed))
    res = vr.query(s, t)
    assert_path_valid(pmap, res, s, t)
    assert_same_length(res, vr.query(t, s), 1e-9)
    _check_clearance(pmap, vr, res)
