"""Minimal Construct against the visibility graph: same lengths, lazily built graphs.

The contract suite holds the planner to the common rules once it is registered; these tests
cover what is particular to it: the blocking-edge kernel, equality with the visibility graph
on random and degenerate maps (in both ways of joining the graph: rings joined to every node
as in the paper, and nodes joined by a visibility scan), reopening of closed nodes,
re-parenting, its counters, bounded graphs on huge rings, and that a query leaves nothing
behind on the planner. The differential tests run a few hundred thousand seeded queries
against the visibility graph, in batches: the reference lengths of all pairs of a point set
come from one all-pairs search over the visibility graph's own roadmap.
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from helpers.benchdata import SMALL_MAPS, load_grid, load_scenarios, requires_benchmarks
from helpers.corpus import (
    HANDMADE,
    MULTI_COMPONENT,
    SQUARE,
    _box,
    component_of,
    edge_points,
    get_map,
    get_queries,
    get_vg,
)
from helpers.oracles import oracle_length
from helpers.state import assert_same_state, snapshot
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import shortest_path

import polyplan
from polyplan import InvalidOptionError, InvalidQueryError, MinimalConstruct, PolygonMap, Status
from polyplan.kernels.segments import first_blocking_edge, segment_blocked, segments_free
from polyplan.kernels.visibility import visible_from
from polyplan.maps import SegmentIndex
from polyplan.roadmaps.minimal_construct import SCAN_ABOVE
from polyplan.testing import assert_path_valid, assert_same_length

RTOL = 1e-9

#: The two ways of joining the lazy graph: rings joined to every node (the paper's way, the
#: default on small graphs; here never left), nodes joined to what a scan finds they see
#: (from the start), a switch from the first to the second after the first few corners, and
#: the default switch.
MODES = {"join": 10**9, "scan": 0, "switch": 6, "default": SCAN_ABOVE}


def agree(pmap: PolygonMap, queries, mc: MinimalConstruct | None = None,
          vg: polyplan.VisibilityGraph | None = None, scan_above: int = SCAN_ABOVE) -> None:
    mc = mc or MinimalConstruct(pmap, scan_above=scan_above)
    vg = vg or polyplan.VisibilityGraph(pmap)
    for s, t in queries:
        res = mc.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert_same_length(res, vg.query(s, t), RTOL)


def mixed_points(pmap: PolygonMap, seed: int, n: int = 10) -> np.ndarray:
    """Random free points, corners and edge points: the places where exactness is tested."""
    rng = np.random.default_rng(seed)
    v = pmap.vertices
    return np.concatenate([pmap.sample_free(n, seed=rng),
                           v[rng.choice(len(v), size=min(4, len(v)), replace=False)],
                           edge_points(pmap, 4, rng)])


def same_component_pairs(pmap: PolygonMap, pts: np.ndarray):
    comp = component_of(pmap, pts)
    return [(tuple(pts[a]), tuple(pts[b])) for a, b in zip(range(len(pts)),
                                                          np.roll(range(len(pts)), -3))
            if comp[a] == comp[b] >= 0]


# -- the blocking-edge kernel -------------------------------------------------------------


@pytest.mark.parametrize("map_name", ["random_20_4", "collinear", "touching_vertex",
                                      "hole_touching_boundary", "u_room"])
def test_first_blocking_edge_agrees_with_segment_blocked(map_name):
    pmap = get_map(map_name)
    idx = pmap.segment_index
    pts = np.concatenate([pmap.vertices, pmap.sample_free(60, seed=1)])
    rng = np.random.default_rng(2)
    ring = pmap.vertex_ring
    alone = {}
    for _ in range(1500):
        a, b = pts[rng.integers(len(pts), size=2)]
        e = first_blocking_edge(idx.arrays, a[0], a[1], b[0], b[1])
        assert (e >= 0) == segment_blocked(idx.arrays, a[0], a[1], b[0], b[1])
        if e >= 0:
            # Minimal Construct inserts the ring of this edge, so that ring on its own must
            # block the segment (or the edge would be removed without cause).
            r = int(ring[e])
            if r not in alone:
                alone[r] = ring_index(pmap, r)
            sub = alone[r]
            assert segment_blocked(sub.arrays, a[0], a[1], b[0], b[1])


def ring_index(pmap: PolygonMap, r: int) -> SegmentIndex:
    """The edge index of one ring of the map alone."""
    ids = np.flatnonzero(pmap.vertex_ring == r)
    local = np.full(len(pmap.vertices), -1)
    local[ids] = np.arange(len(ids))
    return SegmentIndex(pmap.vertices[ids], local[pmap.vertex_prev[ids]],
                        local[pmap.vertex_next[ids]], pmap.tolerance)


# -- equality with the visibility graph ----------------------------------------------------


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(("k", "seed"), [(5, 11), (15, 12), (40, 13), (80, 14)])
def test_random_worlds_agree_with_the_visibility_graph(k, seed, mode):
    pmap = polyplan.random_world(k, seed=seed, kinds=("convex", "star", "box"))
    agree(pmap, same_component_pairs(pmap, mixed_points(pmap, seed)), scan_above=MODES[mode])


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("map_name", sorted(HANDMADE))
def test_hand_made_maps_agree_with_the_visibility_graph(map_name, mode):
    pmap = get_map(map_name)
    pts = np.concatenate([mixed_points(pmap, 5, n=6), pmap.vertices])
    agree(pmap, same_component_pairs(pmap, pts), vg=get_vg(map_name),
          scan_above=MODES[mode])


@pytest.mark.parametrize("mode", MODES)
def test_degenerate_contacts_match_the_oracle(mode):
    pmap = get_map("collinear")
    mc = MinimalConstruct(pmap, scan_above=MODES[mode])
    # Along collinear box tops, from a vertex to a vertex, through a vertex, along the wall.
    for s, t in [((0, 5), (10, 5)), ((2, 5), (9, 5)), ((1, 3), (10, 3)), ((2, 3), (8, 5)),
                 ((0, 0), (10, 10)), ((5, 0), (5, 10)), ((1, 9), (3, 7))]:
        res = mc.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert_same_length(res, oracle_length(pmap, s, t), RTOL)


def test_the_outer_boundary_is_a_polygon_too():
    pmap = get_map("l_room")  # the boundary's reflex corner (4, 4) is the only way round
    res = MinimalConstruct(pmap).query((8, 2), (2, 8))
    assert [4.0, 4.0] in res.path.tolist()
    assert_same_length(res, math.dist((8, 2), (4, 4)) + math.dist((4, 4), (2, 8)), RTOL)
    assert res.stats.extra["polygons_inserted"] == 1


@pytest.mark.parametrize("mode", MODES)
def test_far_from_the_origin(mode):
    base = polyplan.random_world(12, seed=3)
    shift = np.array([3e5, -2e5])
    pmap = PolygonMap(np.asarray(base.boundary.exterior.coords) + shift,
                      [np.asarray(o.exterior.coords) + shift for o in base.obstacles])
    agree(pmap, same_component_pairs(pmap, mixed_points(pmap, 4)), scan_above=MODES[mode])


# -- re-parenting, counters, budget, components ------------------------------------------


def reparent_map() -> PolygonMap:
    # The goal is first reached from the wall's corner (5, 3), across the gap under the
    # post; that edge is blocked by the post, so the goal must fall back to another closed
    # node instead of being dropped.
    return PolygonMap(SQUARE, [_box(4, 3, 5, 7), _box(6, 2, 6.5, 4.5)])


def test_a_blocked_parent_is_replaced_by_another_closed_neighbour():
    pmap = reparent_map()
    s, t = (1, 5), (9, 4)
    res = MinimalConstruct(pmap).query(s, t)
    assert res.stats.extra["reparented"] >= 1
    assert_path_valid(pmap, res, s, t)
    assert_same_length(res, oracle_length(pmap, s, t), RTOL)
    assert res.path.tolist() == [[1, 5], [4, 3], [5, 3], [6, 4.5], [6.5, 4.5], [9, 4]]


def test_reparenting_happens_on_random_worlds_and_stays_exact():
    pmap = get_map("random_30_6")
    mc, vg = MinimalConstruct(pmap), get_vg("random_30_6")
    pts = pmap.sample_free(30, seed=9)
    total = 0
    for s, t in zip(pts[::2], pts[1::2]):
        res = mc.query(s, t)
        total += res.stats.extra["reparented"]
        assert_same_length(res, vg.query(s, t), RTOL)
    assert total > 0


def test_counters_of_a_straight_query():
    res = MinimalConstruct(get_map("one_hole")).query((1, 1), (9, 2))
    extra = res.stats.extra
    assert (extra["line_tests"], extra["polygons_inserted"]) == (1, 0)
    assert (extra["graph_nodes"], extra["graph_edges"], extra["edges_blocked"]) == (2, 1, 0)
    assert res.stats.expansions == 2 and res.path.shape == (2, 2)


def test_counters_are_sensible():
    pmap = get_map("random_25_5")
    mc = MinimalConstruct(pmap)
    corners_per_ring = np.bincount(pmap.vertex_ring[pmap.convex],
                                   minlength=pmap.vertex_ring.max() + 1)
    for s, t in get_queries("random_25_5")[:10]:
        res = mc.query(s, t)
        x = res.stats.extra
        assert 1 <= x["line_tests"] <= x["graph_edges"] + x["edges_blocked"]
        assert x["polygons_inserted"] <= mc.build_stats.extra["rings"]
        assert 2 <= x["graph_nodes"] <= 2 + mc.build_stats.extra["corners"]
        assert x["graph_nodes"] - 2 <= np.sort(corners_per_ring)[::-1][
            :x["polygons_inserted"]].sum()
        assert x["edges_blocked"] >= x["polygons_inserted"]
        assert res.stats.generated >= res.stats.expansions >= 1
        if not pmap.segments_free(s, t)[0]:
            assert x["polygons_inserted"] >= 1
    assert mc.build_stats.nodes == mc.build_stats.edges == 0
    assert mc.build_stats.extra["obstacle_edges"] == len(pmap.vertices)


@pytest.mark.parametrize("mode", MODES)
def test_budget_exhausts(mode):
    mc = MinimalConstruct(get_map("random_20_4"), scan_above=MODES[mode])
    s, t = (1.0, 1.0), (99.0, 99.0)
    full = mc.query(s, t)
    assert full.ok and full.stats.expansions > 2
    tight = mc.query(s, t, max_expansions=2)
    assert tight.status is Status.BUDGET_EXHAUSTED
    assert tight.stats.expansions == 2 and math.isinf(tight.length)
    exact = mc.query(s, t, max_expansions=full.stats.expansions)
    assert exact.ok
    assert_same_length(exact, full, 0.0)
    for bad in (0, -3, 1.5, True, "10"):
        with pytest.raises(InvalidQueryError, match="max_expansions"):
            mc.query(s, t, max_expansions=bad)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("map_name", MULTI_COMPONENT)
def test_no_path_across_components(map_name, mode):
    pmap = get_map(map_name)
    mc = MinimalConstruct(pmap, scan_above=MODES[mode])
    pts = [c.representative_point().coords[0] for c in pmap.components]
    for a in range(len(pts)):
        for b in range(len(pts)):
            if a != b:
                res = mc.query(pts[a], pts[b])
                assert res.status is Status.NO_PATH
                assert res.path.shape == (0, 2) and math.isinf(res.length)
                if mode != "scan":
                    # The start-goal edge is tested, and some ring blocks it.
                    assert res.stats.extra["polygons_inserted"] >= 1


def test_invalid_input_is_rejected_like_the_visibility_graph():
    pmap = get_map("one_hole")
    mc = MinimalConstruct(pmap)
    for s, t in [((5, 5), (1, 1)), ((1, 1), (12, 1)), ((math.nan, 1), (1, 1))]:
        with pytest.raises(InvalidQueryError) as mine:
            mc.query(s, t)
        with pytest.raises(InvalidQueryError) as theirs:
            get_vg("one_hole").query(s, t)
        assert str(mine.value) == str(theirs.value)
    with pytest.raises(InvalidOptionError, match="PolygonMap"):
        MinimalConstruct(pmap.free_space)


@pytest.mark.parametrize("mode", MODES)
def test_queries_leave_the_planner_unchanged(mode):
    pmap = get_map("random_30_6")
    mc = MinimalConstruct(pmap, scan_above=MODES[mode])
    before = snapshot(mc)
    first = [mc.query(s, t) for s, t in get_queries("random_30_6")]
    again = [mc.query(s, t) for s, t in get_queries("random_30_6")]
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a.path, b.path)
        assert a.stats.extra == b.stats.extra
    assert_same_state(before, snapshot(mc))


def test_registered():
    assert polyplan.PLANNERS["minimal_construct"] is MinimalConstruct
    assert MinimalConstruct.optimal and MinimalConstruct.any_angle
    assert not MinimalConstruct.incremental


def test_scan_above_is_checked():
    pmap = get_map("one_hole")
    assert MinimalConstruct(pmap).scan_above == SCAN_ABOVE
    assert MinimalConstruct(pmap, scan_above=0).scan_above == 0
    for bad in (-1, 2.5, True, "8", None):
        with pytest.raises(InvalidOptionError, match="scan_above"):
            MinimalConstruct(pmap, scan_above=bad)


def test_scans_replace_joining_only_past_the_threshold():
    pmap = get_map("random_30_6")
    joined = MinimalConstruct(pmap, scan_above=10_000)
    scanned = MinimalConstruct(pmap, scan_above=0)
    vg = get_vg("random_30_6")
    for s, t in get_queries("random_30_6"):
        a, b = joined.query(s, t), scanned.query(s, t)
        assert a.stats.extra["scans"] == 0
        assert b.stats.extra["scans"] >= b.stats.expansions - 1
        for res in (a, b):
            assert_path_valid(pmap, res, s, t)
            assert_same_length(res, vg.query(s, t), RTOL)


# -- the missed route: a node closed before the corner that reaches it cheaper -------------


def three_boxes() -> PolygonMap:
    return PolygonMap(SQUARE, [
        [(4.105, 3.3473), (4.7727, 3.8993), (5.7477, 2.72), (5.08, 2.168)],
        [(6.0409, 3.4548), (5.6382, 4.3372), (6.4332, 4.7), (6.8359, 3.8176)],
        [(6.1161, 4.9711), (5.3601, 5.4179), (5.6961, 5.9864), (6.4521, 5.5396)]])


@pytest.mark.parametrize("mode", MODES)
def test_issue_11_three_boxes_take_the_shorter_route(mode):
    pmap = three_boxes()
    s, t = (7.42, 6.46), (3.91, 1.64)
    res = MinimalConstruct(pmap, scan_above=MODES[mode]).query(s, t)
    ref = polyplan.VisibilityGraph(pmap).query(s, t)
    assert_path_valid(pmap, res, s, t)
    assert_same_length(res, ref, RTOL)
    assert_same_length(res, oracle_length(pmap, s, t), RTOL)
    # The route bends round the third box's corner, which the search once skipped.
    assert [6.1161, 4.9711] in res.path.tolist()


def test_issue_11_the_missed_case_is_a_reopened_node():
    # Joining rings as in the paper, the box holding the better corner is inserted only
    # after a node that it reaches more cheaply was closed; that node must be reopened.
    res = MinimalConstruct(three_boxes()).query((7.42, 6.46), (3.91, 1.64))
    assert res.stats.extra["reopened"] >= 1
    assert res.stats.extra["polygons_inserted"] == 3


# -- huge rings: the graph grows with what the search sees, not with the ring --------------


def comb(teeth: int) -> PolygonMap:
    """A wall across a box with ``teeth`` thin teeth hanging down (two corners each), their
    ends on a convex curve: from the end of a tooth only the next teeth are in sight."""
    wall = [(1.0, 6.0), (1.0, 5.0)]
    for i in range(teeth):
        x = gap_left(teeth, i)
        y = 1.5 + 1.5 * ((x - 10.0) / 9.0) ** 2
        wall += [(x, 5.0), (x, y), (x + 9.0 / teeth, y), (x + 9.0 / teeth, 5.0)]
    wall += [(19.0, 5.0), (19.0, 6.0)]
    return PolygonMap([(0, 0), (20, 0), (20, 10), (0, 10)], [wall])


def gap_left(teeth: int, i: int) -> float:
    """x of tooth ``i``'s left side; the gap after it is centred 13.5 / teeth further."""
    return 1.0 + 18.0 * (i + 0.25) / teeth


def test_one_huge_ring_makes_no_quadratic_graph():
    teeth = 250
    pmap = comb(teeth)  # one ring of about 500 corners
    vg = polyplan.VisibilityGraph(pmap)
    mc = MinimalConstruct(pmap)
    gap = [(gap_left(teeth, i) + 13.5 / teeth, 4.0) for i in (10, 120, 240)]
    for s, t in [((10.3, 0.5), (10.1, 9.5)), ((0.5, 4.0), (19.5, 4.1)), (gap[0], gap[2]),
                 ((2.0, 1.0), gap[1]), (gap[1], (12.0, 8.0))]:
        res = mc.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert_same_length(res, vg.query(s, t), RTOL)
        x = res.stats.extra
        # Joined as in the paper, the teeth's corners make tens of thousands of edges.
        assert x["scans"] > 0
        assert x["graph_edges"] <= 20 * x["graph_nodes"]
        assert x["graph_nodes"] <= 2 + mc.build_stats.extra["corners"]


# -- differential: hundreds of thousands of seeded queries against the visibility graph ----


def all_pair_lengths(pmap: PolygonMap, vg: polyplan.VisibilityGraph, pts: np.ndarray):
    """Shortest lengths between all pairs of ``pts`` (P x P, inf across components) through
    ``vg``'s roadmap: the corners each point joins (the visibility graph's own rule), one
    all-pairs search over the roadmap, and the direct segment where it is free."""
    seg = pmap.segment_index.arrays
    corners = vg.nodes
    pos = pmap.vertices[corners]
    adj = nx.to_scipy_sparse_array(vg.graph, nodelist=range(len(corners)), weight="weight",
                                   format="csr")
    between = shortest_path(adj, directed=False)
    joined = np.full((len(pts), len(corners)), np.inf)
    for a, p in enumerate(pts):
        seen, _ = visible_from(float(p[0]), float(p[1]), corners, pmap.ring_arrays, True, seg)
        joined[a, seen] = np.hypot(*(pos[seen] - p).T)
    to_corner = np.min(joined[:, :, None] + between[None, :, :], axis=1)
    out = np.min(to_corner[:, None, :] + joined[None, :, :], axis=2)
    ia, ib = np.triu_indices(len(pts), 1)
    free = segments_free(seg, np.ascontiguousarray(pts[ia]), np.ascontiguousarray(pts[ib]))
    direct = np.full(out.shape, np.inf)
    direct[ia[free], ib[free]] = np.hypot(*(pts[ia[free]] - pts[ib[free]]).T)
    np.fill_diagonal(out, 0.0)
    return np.minimum(out, np.minimum(direct, direct.T))


def mismatches(pmap: PolygonMap, mc: MinimalConstruct, pts: np.ndarray, ref: np.ndarray):
    """The pairs ``(a, b)``, ``a < b``, whose length by ``mc`` differs from ``ref`` by more
    than ``RTOL``, with both lengths.

    The search runs through ``_plan``, the planner's own search: the query wrapper's
    checks and result cost more than the search on these small maps, and they have their
    own tests.
    """
    bad = []
    for a in range(len(pts)):
        for b in range(a + 1, len(pts)):
            plan = mc._plan(pts[a], pts[b], -1)
            got = math.inf if plan.path is None else float(
                np.hypot(*np.diff(plan.path, axis=0).T).sum())
            want = ref[a, b]
            if not (got == want or abs(got - want) <= RTOL * max(1.0, want)):
                bad.append((tuple(pts[a]), tuple(pts[b]), got, want))
    return bad


def world_points(pmap: PolygonMap, seed: int, n: int) -> np.ndarray:
    """``n`` seeded query points: a quarter on edges, a quarter on vertices, the rest free."""
    rng = np.random.default_rng(seed)
    v, nxt = pmap.vertices, pmap.vertex_next
    on_vertices = min(n // 4, len(v))
    e = rng.integers(len(v), size=n // 4)
    on_edges = v[e] + rng.uniform(0.05, 0.95, n // 4)[:, None] * (v[nxt[e]] - v[e])
    pts = np.concatenate([pmap.sample_free(n - on_vertices - n // 4, seed=rng),
                          v[rng.choice(len(v), on_vertices, replace=False)], on_edges])
    # An interpolated point can fall an ulp inside its obstacle: not a legal query.
    return pts[pmap.contains(pts)]


#: (worlds, points per world) per mode: 250 x 40 points give 195,000 queries joined as in
#: the paper (the worlds 76, 83, 103 and 116 held the 10 routes the search once missed);
#: the scanning modes run fewer.
DIFFERENTIAL = {"join": (250, 40), "scan": (60, 30), "switch": (60, 30), "default": (100, 30)}


@pytest.mark.parametrize("mode", MODES)
def test_differential_random_worlds(mode):
    worlds, n = DIFFERENTIAL[mode]
    bad, total = [], 0
    for seed in range(worlds):
        pmap = polyplan.random_world(2 + seed % 7, seed=seed, kinds=("convex", "star", "box"))
        pts = world_points(pmap, seed, n)
        ref = all_pair_lengths(pmap, polyplan.VisibilityGraph(pmap), pts)
        bad += [(seed, *m) for m in mismatches(
            pmap, MinimalConstruct(pmap, scan_above=MODES[mode]), pts, ref)]
        total += len(pts) * (len(pts) - 1) // 2
    assert total >= 0.9 * worlds * n * (n - 1) / 2
    assert not bad, f"{len(bad)} of {total} queries differ, first: {bad[:3]}"


def test_all_pair_lengths_are_the_visibility_graphs():
    # The batched reference is only as good as its agreement with VisibilityGraph.query.
    for seed in (3, 76, 331):
        pmap = polyplan.random_world(2 + seed % 7, seed=seed, kinds=("convex", "star", "box"))
        vg = polyplan.VisibilityGraph(pmap)
        pts = world_points(pmap, seed, 24)
        ref = all_pair_lengths(pmap, vg, pts)
        comp = component_of(pmap, pts)
        for a in range(len(pts)):
            for b in range(a + 1, len(pts)):
                if comp[a] == comp[b]:
                    assert ref[a, b] == pytest.approx(vg.query(pts[a], pts[b]).length,
                                                      rel=1e-12)
                else:
                    assert math.isinf(ref[a, b])


@requires_benchmarks
@pytest.mark.parametrize("mode", ["join", "scan"])
@pytest.mark.parametrize("map_name", SMALL_MAPS)
def test_differential_vectorised_movingai(map_name, mode):
    from gridbridge import vectorize

    pmap = vectorize(load_grid(map_name))
    rng = np.random.default_rng(11)
    scen = load_scenarios(map_name)
    corners = pmap.vertices[pmap.convex]
    pts = np.concatenate([
        [scen[i].start_point for i in rng.choice(len(scen), 20, replace=False)],
        [scen[i].goal_point for i in rng.choice(len(scen), 10, replace=False)],
        corners[rng.choice(len(corners), 12, replace=False)],
        pmap.sample_free(8, seed=rng)])
    ref = all_pair_lengths(pmap, polyplan.VisibilityGraph(pmap), pts)
    bad = mismatches(pmap, MinimalConstruct(pmap, scan_above=MODES[mode]), pts, ref)
    assert not bad, f"{len(bad)} of {len(pts) * (len(pts) - 1) // 2} differ: {bad[:3]}"


# -- property ------------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(k=st.integers(1, 14), seed=st.integers(0, 10_000), qseed=st.integers(0, 10_000),
       mode=st.sampled_from(sorted(MODES)))
def test_property_equal_to_the_visibility_graph(k, seed, qseed, mode):
    pmap = polyplan.random_world(k, seed=seed, kinds=("star", "box", "convex"))
    mc = MinimalConstruct(pmap, scan_above=MODES[mode])
    vg = polyplan.VisibilityGraph(pmap)
    pts = mixed_points(pmap, qseed, n=4)
    for s, t in same_component_pairs(pmap, pts):
        res = mc.query(s, t)
        ref = vg.query(s, t)
        assert res.status is ref.status is Status.SOLVED
        assert_same_length(res, ref, RTOL)
        assert_same_length(res, mc.query(t, s), RTOL)


@requires_benchmarks
def test_scans_report_few_hidden_corners_on_a_vectorised_room_map():
    # Along a wall seen end-on, a ray that reaches a reflex vertex enters the obstacle there;
    # the scans once let such rays through, so one corner in seven they reported on this
    # map was hidden (302 of 1,994 line tests failed), each costing a blocked edge and a
    # re-parenting. Now 16 of 1,708 fail.
    from gridbridge import vectorize

    pmap = vectorize(load_grid("room-32-32-4"))
    scen = load_scenarios("room-32-32-4")
    mc = MinimalConstruct(pmap, scan_above=0)
    vg = polyplan.VisibilityGraph(pmap)
    blocked = tests = 0
    for i in np.random.default_rng(11).choice(len(scen), 60, replace=False):
        s, t = scen[i].start_point, scen[i].goal_point
        res = mc.query(s, t)
        assert_same_length(res, vg.query(s, t), RTOL)
        blocked += res.stats.extra["edges_blocked"]
        tests += res.stats.extra["line_tests"]
    assert tests > 1000 and blocked <= 0.03 * tests
