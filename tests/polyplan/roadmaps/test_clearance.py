"""The clearance planner: exact tangent-and-arc paths that keep a distance from obstacles."""

from __future__ import annotations

import math
import re

import networkx as nx
import numpy as np
import pytest
import shapely
from helpers.corpus import get_map, get_queries, get_vg
from hypothesis import given, settings
from hypothesis import strategies as st

import polyplan
from polyplan import ClearancePlanner, InvalidOptionError, InvalidQueryError, PolygonMap, Status
from polyplan.testing import assert_path_valid, assert_same_length

SQUARE = [(0, 0), (10, 0), (10, 10), (0, 10)]
ONE_BOX = PolygonMap(SQUARE, [[(4, 4), (6, 4), (6, 6), (4, 6)]], name="one_box")


def clearance_of(pmap: PolygonMap, pts) -> np.ndarray:
    """Distance of each point to the obstacles and the boundary (shapely, not polyplan)."""
    return shapely.distance(shapely.points(np.asarray(pts)), pmap.free_space.boundary)


def segment_clearance(pmap: PolygonMap, path: np.ndarray) -> np.ndarray:
    lines = shapely.linestrings(np.stack([path[:-1], path[1:]], axis=1))
    return shapely.distance(lines, pmap.free_space.boundary)


def test_square_obstacle_matches_the_analytic_tangent_arc_tangent_length():
    c = 0.5
    res = ClearancePlanner(ONE_BOX, clearance=c).query((1, 5), (9, 5))
    assert res.ok
    # Tangent from (1, 5) to the circle at the corner (4, 6), a quarter-turn-less arc onto
    # the top edge offset by c, the offset edge, and the mirror image on the other side.
    D = math.dist((1, 5), (4, 6))
    tangent = math.sqrt(D * D - c * c)
    arc = c * (math.atan2(1, 3) + math.asin(c / D))
    assert res.stats.extra["exact_length"] == pytest.approx(2 * (tangent + arc) + 2, rel=1e-12)
    assert res.stats.extra["exact_length"] <= res.length <= \
        res.stats.extra["exact_length"] * (1 + 1e-3)
    assert res.stats.extra["min_clearance"] >= c - 1e-9
    assert_path_valid(ONE_BOX, res, (1, 5), (9, 5))
    # The polyline stays outside the corner circles at every point.
    corners = shapely.points([(4, 6), (6, 6), (4, 4), (6, 4)])
    assert shapely.distance(corners, shapely.linestrings(res.path)).min() >= c - 1e-12


def test_goal_in_clear_sight_is_reached_straight():
    res = ClearancePlanner(ONE_BOX, clearance=0.5).query((1, 1), (9, 1.5))
    assert res.path.tolist() == [[1, 1], [9, 1.5]]
    assert res.stats.extra["exact_length"] == res.length


def test_goal_in_sight_too_close_to_an_obstacle_takes_a_detour():
    # The straight line grazes the box's bottom edge; with clearance it must keep off.
    s, t = (1, 3.8), (9, 3.8)
    cp = ClearancePlanner(ONE_BOX, clearance=0.5)
    assert ONE_BOX.segments_free(s, t)[0]
    res = cp.query(s, t)
    assert res.length > math.dist(s, t)
    assert segment_clearance(ONE_BOX, res.path).min() >= 0.5 - 1e-9


@pytest.mark.parametrize("map_name", ["one_hole", "u_obstacle", "shipped_office",
                                      "random_12_2"])
def test_vanishing_clearance_gives_the_visibility_graph_length(map_name):
    pmap = get_map(map_name)
    vg = get_vg(map_name)
    xmin, ymin, xmax, ymax = pmap.bounds
    extent = max(xmax - xmin, ymax - ymin)
    queries = get_queries(map_name)[:6]
    for rel in (1e-4, 1e-12):
        cp = ClearancePlanner(pmap, clearance=rel * extent)
        for s, t in queries:
            best = vg.query(s, t).length
            res = cp.query(s, t)
            assert res.ok, (s, t)
            # Each bend costs at most a half turn around a circle of radius c.
            assert res.stats.extra["exact_length"] == pytest.approx(best, abs=50 * rel * extent)
            if rel == 1e-12:
                assert res.stats.extra["exact_length"] == pytest.approx(best, abs=1e-9)
                assert res.length == pytest.approx(best, abs=1e-9)


def test_zero_clearance_is_the_visibility_graph():
    pmap = get_map("u_obstacle")
    cp = ClearancePlanner(pmap, clearance=0)
    for s, t in get_queries("u_obstacle")[:5]:
        res = cp.query(s, t)
        assert_same_length(res, get_vg("u_obstacle").query(s, t), 1e-12)
        assert res.planner == "clearance"
        assert res.stats.extra["exact_length"] == res.length


@pytest.mark.parametrize("map_name", ["shipped_office", "random_20_4", "u_room"])
def test_length_never_decreases_with_the_clearance(map_name):
    pmap = get_map(map_name)
    xmin, ymin, xmax, ymax = pmap.bounds
    extent = max(xmax - xmin, ymax - ymin)
    steps = extent * np.array([0.0, 0.001, 0.003, 0.006, 0.01])
    # Only points clear of everything by the largest clearance: the others relax the rule.
    pts = pmap.sample_free(60, seed=5)
    pts = pts[clearance_of(pmap, pts) >= steps[-1]][:8]
    planners = [ClearancePlanner(pmap, clearance=float(c)) for c in steps]
    for s, t in zip(pts[:-1], pts[1:]):
        lengths = [p.query(s, t).stats.extra.get("exact_length", math.inf) for p in planners]
        assert all(b >= a * (1 - 1e-12) for a, b in zip(lengths, lengths[1:])), lengths


@pytest.mark.parametrize("map_name", ["one_hole", "u_obstacle", "touching_vertex",
                                      "hole_touching_boundary", "collinear", "shipped_office",
                                      "shipped_narrow_passage", "random_25_5"])
def test_every_path_keeps_the_clearance(map_name):
    pmap = get_map(map_name)
    cp = polyplan.PLANNERS["clearance"](pmap)
    c = cp.clearance
    for s, t in get_queries(map_name):
        res = cp.query(s, t)
        assert res.ok
        assert_path_valid(pmap, res, s, t)
        seg = segment_clearance(pmap, res.path)
        near_s, near_t = clearance_of(pmap, [s, t]) < c
        # The documented exception: a start (goal) closer than c leaves (is reached) along
        # the first (last) segment, which may be close to obstacles before it gets clear.
        inner = seg[int(near_s):len(seg) - int(near_t)]
        assert (inner >= c - 1e-9).all(), (s, t, inner.min())
        assert (clearance_of(pmap, res.path[1:-1]) >= c - 1e-9).all()
        if not (near_s or near_t):
            assert res.stats.extra["min_clearance"] >= c - 1e-9
        assert res.stats.extra["exact_length"] <= res.length * (1 + 1e-12)
        assert res.length <= res.stats.extra["exact_length"] * (1 + 3e-4)


def test_a_start_on_a_reflex_corner_gets_out():
    # The inner corners of the U are reflex obstacle corners: no tangent leaves them, the
    # path first has to move away from both walls.
    pmap = get_map("u_obstacle")
    cp = ClearancePlanner(pmap, clearance=0.2)
    for corner in [(4, 4), (6, 4)]:
        res = cp.query(corner, (5, 9.5))
        assert res.ok
        assert_path_valid(pmap, res, corner, (5, 9.5))
        assert (segment_clearance(pmap, res.path)[1:] >= 0.2 - 1e-9).all()


def test_a_clearance_that_closes_the_passage_gives_no_path():
    # Two walls leave a gap of 1 between y = 5 and y = 6.
    pmap = PolygonMap(SQUARE, [[(4, 0), (6, 0), (6, 5), (4, 5)],
                               [(4, 6), (6, 6), (6, 10), (4, 10)]])
    s, t = (1, 5.5), (9, 5.5)
    assert ClearancePlanner(pmap, clearance=0.45).query(s, t).ok
    closed = ClearancePlanner(pmap, clearance=0.55).query(s, t)
    assert closed.status is Status.NO_PATH
    assert math.isinf(closed.length) and closed.path.shape == (0, 2)


def test_the_default_keeps_the_office_doors_open():
    office = get_map("shipped_office")
    cp = ClearancePlanner(office)
    xmin, ymin, xmax, ymax = office.bounds
    assert cp.clearance == pytest.approx(0.01 * max(xmax - xmin, ymax - ymin))
    res = cp.query((2.0, 2.0), (27.0, 17.0))
    assert res.ok and res.stats.extra["min_clearance"] >= cp.clearance - 1e-9
    assert_same_length(res, cp.query((27.0, 17.0), (2.0, 2.0)), 1e-9)


def test_graph_follows_the_roadmap_conventions():
    cp = ClearancePlanner(get_map("random_12_2"))
    g = cp.graph
    assert nx.is_frozen(g)
    polyplan.planning.roadmap.check_roadmap(g)
    arcs = [(u, v, d) for u, v, d in g.edges(data=True) if d["arc"]]
    assert arcs and len(arcs) < g.number_of_edges()
    for u, v, d in arcs:
        assert g.nodes[u]["corner"] == g.nodes[v]["corner"]
        assert d["length"] >= d["weight"]
    assert cp.build_stats.nodes == g.number_of_nodes()
    assert cp.build_stats.edges == g.number_of_edges()


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, -math.inf, True, "1", [1.0]])
def test_bad_clearance_raises(bad):
    with pytest.raises(InvalidOptionError, match="clearance must be .*" + re.escape(repr(bad))):
        ClearancePlanner(ONE_BOX, clearance=bad)


def test_bad_options_raise():
    with pytest.raises(InvalidOptionError,
                       match=r"narrow must be one of \('block', 'voronoi'\), got 'x'"):
        ClearancePlanner(ONE_BOX, narrow="x")
    with pytest.raises(InvalidOptionError, match="narrow must be one of"):
        ClearancePlanner(ONE_BOX, narrow=None)
    with pytest.raises(InvalidOptionError, match="PolygonMap"):
        ClearancePlanner(ONE_BOX.free_space)
    cp = ClearancePlanner(ONE_BOX)
    with pytest.raises(InvalidQueryError, match="inside obstacle 0"):
        cp.query((5, 5), (1, 1))
    with pytest.raises(InvalidQueryError, match="max_expansions"):
        cp.query((1, 1), (9, 9), max_expansions=0)


def test_budget_exhausts():
    cp = ClearancePlanner(ONE_BOX, clearance=0.5)
    res = cp.query((1, 5), (9, 5), max_expansions=1)
    assert res.status is Status.BUDGET_EXHAUSTED
    assert cp.query((1, 5), (9, 5), max_expansions=10**6).ok


# Two walls leave a passage of width 1 between y = 5 and y = 6: the only way across.
GAP = PolygonMap(SQUARE, [[(4, 0), (6, 0), (6, 5), (4, 5)], [(4, 6), (6, 6), (6, 10), (4, 10)]],
                 name="gap")
# The same passage, and a wide opening (width 2) above the upper wall.
GAP_AND_DOOR = PolygonMap(SQUARE, [[(4, 0), (6, 0), (6, 5), (4, 5)],
                                   [(4, 6), (6, 6), (6, 8), (4, 8)]], name="gap_and_door")


@pytest.mark.parametrize(("s", "t"), [((1, 5.5), (9, 5.5)), ((1, 1), (9, 9)),
                                      ((2, 8), (8, 2))])
def test_narrow_voronoi_goes_through_a_passage_that_block_closes(s, t):
    c = 0.7  # 2c = 1.4 > 1: the passage is too narrow to keep the clearance
    blocked = ClearancePlanner(GAP, clearance=c).query(s, t)
    assert blocked.status is Status.NO_PATH
    cp = ClearancePlanner(GAP, clearance=c, narrow="voronoi")
    res = cp.query(s, t)
    assert res.status is Status.SOLVED
    assert_path_valid(GAP, res, s, t)
    extra = res.stats.extra
    assert extra["voronoi_fallback"] is True
    # Inside the passage the path follows the Voronoi diagram: its centre line y = 5.5.
    h = cp.voronoi.build_stats.extra["resolution"]
    assert extra["min_clearance"] == pytest.approx(0.5, abs=h)
    assert extra["min_clearance"] == pytest.approx(
        float(segment_clearance(GAP, res.path).min()), abs=1e-12)
    inside = res.path[(res.path[:, 0] > 4) & (res.path[:, 0] < 6)]
    assert len(inside) and np.abs(inside[:, 1] - 5.5).max() <= h
    # Away from the passage the path keeps the clearance: closer only within the walls' reach.
    line = shapely.linestrings(res.path)
    pts = shapely.get_coordinates(shapely.segmentize(line, 0.01))
    far = (pts[:, 0] < 4 - c) | (pts[:, 0] > 6 + c)
    assert far.any() and (clearance_of(GAP, pts[far]) >= c - 1e-9).all()
    assert extra["exact_length"] <= res.length * (1 + 1e-12)
    assert res.length <= extra["exact_length"] * (1 + 3e-4)
    assert res.length >= math.dist(s, t) - 1e-12
    back = cp.query(t, s)
    assert back.ok and back.stats.extra["exact_length"] == pytest.approx(extra["exact_length"],
                                                                         rel=1e-9)


def test_narrow_voronoi_is_only_a_fallback():
    # The passage would be shorter, but a path that keeps the clearance exists: it wins.
    c = 0.7
    s, t = (1, 5.5), (9, 5.5)
    block = ClearancePlanner(GAP_AND_DOOR, clearance=c).query(s, t)
    res = ClearancePlanner(GAP_AND_DOOR, clearance=c, narrow="voronoi").query(s, t)
    assert block.ok and res.ok
    assert res.stats.extra["voronoi_fallback"] is False
    assert res.stats.extra["exact_length"] == block.stats.extra["exact_length"]
    assert res.stats.extra["min_clearance"] >= c - 1e-9
    assert res.path.tolist() == block.path.tolist()


@pytest.mark.parametrize("map_name", ["one_hole", "u_obstacle", "shipped_office"])
def test_narrow_voronoi_matches_block_when_no_passage_is_narrow(map_name):
    pmap = get_map(map_name)
    block = ClearancePlanner(pmap)
    vor = ClearancePlanner(pmap, narrow="voronoi")
    for s, t in get_queries(map_name)[:6]:
        a, b = block.query(s, t), vor.query(s, t)
        assert a.ok and b.ok
        assert b.stats.extra["exact_length"] == a.stats.extra["exact_length"]
        assert b.stats.extra["voronoi_fallback"] is False


def test_narrow_voronoi_still_fails_between_free_components():
    # A wall across the whole map: no passage at all, however narrow.
    pmap = PolygonMap(SQUARE, [[(4, 0), (6, 0), (6, 10), (4, 10)]])
    res = ClearancePlanner(pmap, clearance=0.5, narrow="voronoi").query((1, 5), (9, 5))
    assert res.status is Status.NO_PATH
    assert res.stats.extra["voronoi_fallback"] is False


def test_narrow_voronoi_with_zero_clearance_is_the_visibility_graph():
    cp = ClearancePlanner(GAP, clearance=0, narrow="voronoi")
    res = cp.query((1, 1), (9, 9))
    assert_same_length(res, polyplan.VisibilityGraph(GAP).query((1, 1), (9, 9)), 1e-12)
    assert res.stats.extra["voronoi_fallback"] is False


@pytest.mark.parametrize("map_name", ["shipped_narrow_passage", "random_25_5", "u_room"])
def test_narrow_voronoi_connects_what_a_large_clearance_closes(map_name):
    pmap = get_map(map_name)
    xmin, ymin, xmax, ymax = pmap.bounds
    c = 0.06 * max(xmax - xmin, ymax - ymin)
    block = ClearancePlanner(pmap, clearance=c)
    vor = ClearancePlanner(pmap, clearance=c, narrow="voronoi")
    fallbacks = 0
    for s, t in get_queries(map_name):
        a, b = block.query(s, t), vor.query(s, t)
        assert b.ok, (s, t)  # every query of the corpus lies in one free component
        assert_path_valid(pmap, b, s, t)
        fallbacks += b.stats.extra["voronoi_fallback"]
        assert b.stats.extra["voronoi_fallback"] is not a.ok
        if a.ok:
            assert b.path.tolist() == a.path.tolist()
        assert b.stats.extra["min_clearance"] == pytest.approx(
            float(segment_clearance(pmap, b.path).min()), abs=1e-12)
        assert b.stats.extra["exact_length"] <= b.length * (1 + 1e-12)
    assert fallbacks > 0


@settings(max_examples=12, deadline=None, derandomize=True)
@given(k=st.integers(1, 10), seed=st.integers(0, 10_000), qseed=st.integers(0, 10_000),
       c1=st.floats(0.2, 2.0), c2=st.floats(0.2, 2.0))
def test_property_clearance_kept_and_monotone_on_random_worlds(k, seed, qseed, c1, c2):
    pmap = polyplan.random_world(k, seed=seed)
    lo, hi = sorted((c1, c2))
    pts = pmap.sample_free(40, seed=qseed)
    # Ends that are themselves clear of the larger clearance, so no end exception applies.
    pts = pts[clearance_of(pmap, pts) >= hi + 1e-6]
    if len(pts) < 2:
        return
    s, t = tuple(pts[0]), tuple(pts[1])
    exact = polyplan.VisibilityGraph(pmap).query(s, t).length
    lengths = []
    for c in (lo, hi):
        res = ClearancePlanner(pmap, clearance=c).query(s, t)
        if not res.ok:
            lengths.append(math.inf)
            continue
        assert_path_valid(pmap, res, s, t)
        assert segment_clearance(pmap, res.path).min() >= c - 1e-9
        assert res.stats.extra["exact_length"] >= exact - 1e-9
        assert res.length >= res.stats.extra["exact_length"] - 1e-9
        lengths.append(res.stats.extra["exact_length"])
    assert lengths[0] <= lengths[1] + 1e-9


# -- the tangent build --------------------------------------------------------------------------


def dense_tangents(cp: ClearancePlanner):
    """The clear tangents by the dense construction the compiled build replaced: every pair
    of corner circles at once, as arrays of all pairs (an oracle for small maps only)."""
    C, c = cp._centres, cp.clearance
    i, j = np.triu_indices(len(C), 1)
    d = C[j] - C[i]
    L = np.hypot(d[:, 0], d[:, 1])
    keep = L > 2 * cp._tol
    i, j, d, L = i[keep], j[keep], d[keep], L[keep]
    e = d / L[:, None]
    nrm = np.column_stack([-e[:, 1], e[:, 0]])
    ci, cj, pa, pb = [], [], [], []
    for side in (1.0, -1.0):
        ci.append(i)
        cj.append(j)
        pa.append(C[i] + side * c * nrm)
        pb.append(C[j] + side * c * nrm)
    cross = L > 2 * c
    cosb = 2 * c / L[cross]
    sinb = np.sqrt(np.maximum(1 - cosb**2, 0.0))
    for side in (1.0, -1.0):
        w = cosb[:, None] * e[cross] + side * sinb[:, None] * nrm[cross]
        ci.append(i[cross])
        cj.append(j[cross])
        pa.append(C[i[cross]] + c * w)
        pb.append(C[j[cross]] - c * w)
    ci, cj, pa, pb = (np.concatenate(a) for a in (ci, cj, pa, pb))
    ok = cp._in_range(ci, cp._rel_angle(ci, pa)) & cp._in_range(cj, cp._rel_angle(cj, pb))
    ci, cj, pa, pb = ci[ok], cj[ok], pa[ok], pb[ok]
    tested = len(ci)
    ok = cp.pmap.segments_free(pa, pb)
    ok[ok] = cp._clear(pa[ok], pb[ok])
    return (ci[ok], cj[ok], pa[ok], pb[ok]), tested


def _inflated(k: int, seed: int, r: float) -> PolygonMap:
    # Inflation turns every corner into a fan of corners with narrow free ranges: the case
    # the angular prefilter prunes hardest. A tight chord tolerance makes the fans dense
    # (about 32 corners per quarter circle).
    return polyplan.random_world(k, seed=seed).inflate(r, chord_tolerance=3e-4 * r)


@pytest.mark.parametrize(("make", "fractions"), [
    (lambda: get_map("u_obstacle"), (0.003, 0.02, 0.2)),
    (lambda: get_map("shipped_office"), (0.002, 0.01, 0.05)),
    (lambda: get_map("random_25_5"), (0.001, 0.01, 0.04)),
    (lambda: get_map("collinear"), (0.01, 0.05)),
    (lambda: _inflated(4, 1, 1.5), (0.001, 0.01, 0.03)),
], ids=["u_obstacle", "office", "random_25_5", "collinear", "inflated"])
def test_compiled_tangents_are_the_dense_ones_to_the_bit(make, fractions):
    pmap = make()
    xmin, ymin, xmax, ymax = pmap.bounds
    extent = max(xmax - xmin, ymax - ymin)
    kept = 0
    for frac in fractions:
        cp = ClearancePlanner(pmap, clearance=frac * extent)
        got, tested = cp._tangents()
        want, want_tested = dense_tangents(cp)
        assert tested == want_tested
        for a, b in zip(got, want):
            assert a.dtype.kind == b.dtype.kind and np.array_equal(a, b)
        kept += len(got[0])
    assert kept > 0


@settings(max_examples=10, deadline=None, derandomize=True)
@given(k=st.integers(1, 8), seed=st.integers(0, 10_000), r=st.floats(0.0, 3.0),
       frac=st.floats(1e-4, 0.1))
def test_property_compiled_tangents_are_the_dense_ones(k, seed, r, frac):
    pmap = polyplan.random_world(k, seed=seed)
    if r > 0:
        pmap = pmap.inflate(r)
    cp = ClearancePlanner(pmap, clearance=frac * 100.0)
    got, tested = cp._tangents()
    want, want_tested = dense_tangents(cp)
    assert tested == want_tested
    for a, b in zip(got, want):
        assert np.array_equal(a, b)


def test_build_memory_grows_with_the_graph_not_with_the_pairs():
    import tracemalloc

    pmap = _inflated(6, 3, 1.0)
    n = int(pmap.convex.sum())
    assert n > 1000  # 650,000 pairs: the dense arrays took 300 MB here
    ClearancePlanner(polyplan.random_world(3, seed=0))  # compile outside the measurement
    tracemalloc.start()
    try:
        cp = ClearancePlanner(pmap)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert cp.build_stats.nodes > 1000
    assert peak < 30e6, peak
