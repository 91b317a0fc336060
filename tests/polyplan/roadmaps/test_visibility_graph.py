"""VisibilityGraph: its roadmap, its build against brute force, and its query bookkeeping.

The build scans from each corner for what it sees instead of testing every pair; its edges
are checked to be exactly the pairs that testing every (bitangent) pair with the same exact
predicates gives, on the corpus, vectorised Moving AI maps and a Polyanya mesh.
"""

from __future__ import annotations

import functools
import math
import time

import networkx as nx
import numba as nb
import numpy as np
import pytest
from helpers.benchdata import MESHES, load_grid, requires_benchmarks
from helpers.corpus import HANDMADE, RANDOM_WORLDS, SQUARE, _box, get_map, get_queries, get_vg
from helpers.oracles import shapely_free

import polyplan
from polyplan import InvalidOptionError, InvalidQueryError, PolygonMap, Status, VisibilityGraph
from polyplan.kernels.geometry import tangent_at
from polyplan.planning.roadmap import check_roadmap
from polyplan.testing import assert_path_valid

GRAPH_MAPS = sorted(HANDMADE) + [f"random_{k}_{s}" for k, s in RANDOM_WORLDS[:4]]


def vertex_edges(vg: VisibilityGraph) -> set[tuple[int, int]]:
    """The graph's edges as pairs of indices into ``pmap.vertices``."""
    ids = nx.get_node_attributes(vg.graph, "vertex")
    return {tuple(sorted((ids[u], ids[v]))) for u, v in vg.graph.edges}


@nb.njit
def _candidate_pairs(V, P, N, nodes, reduced, tol):
    """Every pair (a, b), a < b, of positions in ``nodes``; with ``reduced`` only those
    tangent at both ends (the shared tangent test, as the build applies it)."""
    out = []
    for a in range(nodes.shape[0]):
        i = nodes[a]
        for b in range(a + 1, nodes.shape[0]):
            j = nodes[b]
            if reduced and not (
                    tangent_at(V[i, 0], V[i, 1], V[j, 0], V[j, 1], V[P[j], 0], V[P[j], 1],
                               V[N[j], 0], V[N[j], 1], tol)
                    and tangent_at(V[j, 0], V[j, 1], V[i, 0], V[i, 1], V[P[i], 0], V[P[i], 1],
                                   V[N[i], 0], V[N[i], 1], tol)):
                continue
            out.append((a, b))
    return out


def every_pair_edges(pmap: PolygonMap, reduced: bool) -> np.ndarray:
    """The graph's edges by testing every (bitangent) pair of nodes with the exact segment
    predicate, from the earlier node: the build's answer without its scans, as (m, 2)
    positions in node order."""
    nodes = (np.flatnonzero(pmap.convex) if reduced else np.arange(len(pmap.vertices)))
    nodes = nodes.astype(np.int64)
    rings = pmap.ring_arrays
    pairs = np.array(_candidate_pairs(rings.vertices, rings.prev, rings.nxt, nodes, reduced,
                                      pmap.tolerance), dtype=np.int64).reshape(-1, 2)
    v = rings.vertices[nodes]
    free = pmap.segment_index.free(v[pairs[:, 0]], v[pairs[:, 1]])
    return pairs[free]


def graph_edges(vg: VisibilityGraph) -> np.ndarray:
    """The graph's edges as sorted (m, 2) node pairs (smaller id first)."""
    e = np.array(sorted(tuple(sorted(uv)) for uv in vg.graph.edges), dtype=np.int64)
    return e.reshape(-1, 2)


@functools.cache
def bench_map(name: str) -> PolygonMap:
    """A Moving AI map vectorised, or (``*.mesh``) a Polyanya mesh's polygon map."""
    if name.endswith(".mesh"):
        from gridbridge.bridge.worlds import polygon_map_of, read_world

        return polygon_map_of(read_world(MESHES / name))[0]
    from gridbridge import vectorize

    return vectorize(load_grid(name))


@pytest.mark.parametrize("reduced", [True, False])
@pytest.mark.parametrize("name", GRAPH_MAPS)
def test_graph_follows_the_roadmap_conventions(name, reduced):
    pmap, vg = get_map(name), get_vg(name, reduced)
    g = vg.graph
    check_roadmap(g)
    assert nx.is_frozen(g)
    assert vg.build_stats.nodes == g.number_of_nodes()
    assert vg.build_stats.edges == g.number_of_edges()
    assert vg.build_stats.extra["pairs_tested"] >= g.number_of_edges()
    for _, data in g.nodes(data=True):
        assert data["kind"] == "vertex"
        assert tuple(pmap.vertices[data["vertex"]]) == data["pos"]


@pytest.mark.parametrize("name", GRAPH_MAPS)
def test_full_graph_equals_brute_force_visibility(name):
    """Every pair of mutually visible vertices, decided by shapely on the exact geometry."""
    pmap, full = get_map(name), get_vg(name, False)
    v = pmap.vertices
    i, j = np.triu_indices(len(v), 1)
    exact = shapely_free(pmap.free_space, v[i], v[j])
    grown = shapely_free(pmap.free_space, v[i], v[j], grow=10 * pmap.tolerance)
    got = vertex_edges(full)
    listed = np.array([(a, b) in got for a, b in zip(i.tolist(), j.tolist())])
    # Where growing the free space by 10 x tolerance changes shapely's answer the pair only
    # grazes (or dips less than that into) an obstacle, and either answer is acceptable.
    sure = exact == grown
    bad = sure & (listed != exact)
    assert not bad.any(), [(v[a].tolist(), v[b].tolist()) for a, b in zip(i[bad], j[bad])][:5]
    assert sure.mean() > 0.95
    assert len(got) == int(listed.sum())


@pytest.mark.parametrize("name", GRAPH_MAPS)
def test_reduced_graph_is_the_bitangent_part_of_the_full_graph(name):
    pmap, red, full = get_map(name), get_vg(name, True), get_vg(name, False)
    v, prev, nxt = pmap.vertices, pmap.vertex_prev, pmap.vertex_next
    red_edges, full_edges = vertex_edges(red), vertex_edges(full)
    assert red_edges <= full_edges

    def side(a, b, p):
        return np.sign((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]))

    def tangent(i, j):  # at j, seen from i
        sp, sq = side(v[i], v[j], v[prev[j]]), side(v[i], v[j], v[nxt[j]])
        return sp * sq >= 0

    convex = set(np.flatnonzero(pmap.convex).tolist())
    for i, j in full_edges:
        expected = i in convex and j in convex and tangent(i, j) and tangent(j, i)
        assert ((i, j) in red_edges) == expected, (v[i].tolist(), v[j].tolist())


@pytest.mark.parametrize("reduced", [True, False])
@pytest.mark.parametrize("name", sorted(HANDMADE) + [f"random_{k}_{s}" for k, s in RANDOM_WORLDS]
                         + ["shipped_office", "shipped_narrow_passage"])
def test_scanned_build_equals_testing_every_pair(name, reduced):
    pmap = get_map(name)
    vg = get_vg(name, reduced)
    want = every_pair_edges(pmap, reduced)
    got = graph_edges(vg)
    assert got.shape == want.shape and (got == want).all(), (
        f"{len(set(map(tuple, got)) - set(map(tuple, want)))} extra, "
        f"{len(set(map(tuple, want)) - set(map(tuple, got)))} missing")
    # The scans report few pairs that turn out hidden (each costs one segment test: light
    # leaks where shadows are shortened at corners, e.g. through a vectorised map's welds);
    # in the full graph, also the vertices of the scanning vertex's own obstacle.
    tests = vg.build_stats.extra["pairs_tested"]
    assert len(want) <= tests <= (1.5 if reduced else 2.5) * len(want) + 8


@requires_benchmarks
@pytest.mark.parametrize("name, reduced", [
    ("arena", True), ("arena", False), ("room-32-32-4", True), ("room-32-32-4", False),
    ("random-32-32-10", True), ("random-64-64-10", True), ("brc202d", True),
    ("AR0011SR", True), ("arena.mesh", True), ("arena-merged.mesh", True)])
def test_scanned_build_equals_testing_every_pair_on_benchmark_maps(name, reduced):
    pmap = bench_map(name)
    vg = VisibilityGraph(pmap, reduced=reduced)
    want = every_pair_edges(pmap, reduced)
    got = graph_edges(vg)
    assert len(want) > 100
    assert got.shape == want.shape and (got == want).all(), (
        f"{len(set(map(tuple, got)) - set(map(tuple, want)))} extra, "
        f"{len(set(map(tuple, want)) - set(map(tuple, got)))} missing")
    assert vg.build_stats.extra["pairs_tested"] <= (1.5 if reduced else 2.5) * len(want)


@pytest.mark.parametrize("name", GRAPH_MAPS)
def test_every_graph_edge_is_free(name):
    pmap = get_map(name)
    for vg in (get_vg(name, True), get_vg(name, False)):
        pos = nx.get_node_attributes(vg.graph, "pos")
        edges = list(vg.graph.edges)
        if not edges:
            continue
        a = np.array([pos[u] for u, _ in edges])
        b = np.array([pos[w] for _, w in edges])
        assert pmap.segments_free(a, b).all()
        for p, q in zip(a, b):
            assert_path_valid(pmap, np.array([p, q]))


def test_empty_square_has_no_nodes_and_plans_straight():
    vg = get_vg("empty_square")
    assert vg.graph.number_of_nodes() == 0
    res = vg.query((1, 1), (9, 3))
    assert res.ok and len(res.path) == 2
    assert res.length == pytest.approx(math.hypot(8, 2))
    assert res.stats.extra["visibility_checks"] == 1
    assert res.stats.expansions == 0


def test_l_room_bends_at_its_reflex_corner():
    vg = get_vg("l_room")
    nodes = {vg.graph.nodes[k]["pos"] for k in vg.graph.nodes}
    assert (4.0, 4.0) in nodes
    res = vg.query((9, 1), (1, 9))
    assert res.path.tolist() == [[9.0, 1.0], [4.0, 4.0], [1.0, 9.0]]
    assert res.length == pytest.approx(2 * math.hypot(5, 3))


def test_query_stats_are_counted():
    vg = get_vg("random_16_3")
    t0 = time.perf_counter()
    res = vg.query((1.0, 1.0), (99.0, 99.0))
    wall = time.perf_counter() - t0
    assert res.ok and len(res.path) > 2
    extra = res.stats.extra
    n = vg.build_stats.nodes
    assert 1 < extra["visibility_checks"] <= 1 + 2 * n
    assert extra["start_links"] >= 1 and extra["goal_links"] >= 1
    assert 1 <= res.stats.expansions <= n + 2
    assert res.stats.generated >= res.stats.expansions
    assert 0 < res.stats.time_s <= wall  # the query's own clock, inside the call
    assert res.stats.as_dict()["visibility_checks"] == extra["visibility_checks"]
    assert len(vg.visible_nodes((1.0, 1.0))) == extra["start_links"]


def test_visible_nodes_are_visible_and_tangent():
    pmap, vg = get_map("random_12_2"), get_vg("random_12_2")
    v, prev, nxt = pmap.vertices, pmap.vertex_prev, pmap.vertex_next
    ids = nx.get_node_attributes(vg.graph, "vertex")
    for p in pmap.sample_free(10, seed=9):
        seen = vg.visible_nodes(p)
        verts = np.array([ids[int(k)] for k in seen], dtype=int)
        assert pmap.segments_free(np.broadcast_to(p, (len(verts), 2)), v[verts]).all()
        for i in verts:
            a = (v[i] - p)
            sp = a[0] * (v[prev[i]] - p)[1] - a[1] * (v[prev[i]] - p)[0]
            sq = a[0] * (v[nxt[i]] - p)[1] - a[1] * (v[nxt[i]] - p)[0]
            assert sp * sq >= -1e-9
    with pytest.raises(InvalidQueryError):
        vg.visible_nodes(pmap.obstacles[0].representative_point().coords[0])


def test_path_ends_are_the_exact_query_points():
    vg = get_vg("random_20_4")
    s = (1.0000000000000002, 3.3333333333333335)
    t = (98.76543210987654, 97.1)
    res = vg.query(s, t)
    assert tuple(res.path[0]) == s and tuple(res.path[-1]) == t
    assert res.path.flags.writeable is False


def test_options_are_validated():
    pmap = get_map("one_hole")
    with pytest.raises(InvalidOptionError, match="reduced"):
        VisibilityGraph(pmap, reduced="yes")
    with pytest.raises(InvalidOptionError, match="PolygonMap"):
        VisibilityGraph(pmap.free_space)
    with pytest.raises(TypeError):
        VisibilityGraph(pmap, True)  # options are keyword-only
    assert VisibilityGraph(pmap, reduced=np.bool_(False)).reduced is False


def test_repr_and_flags():
    vg = get_vg("one_hole")
    assert "reduced=True" in repr(vg) and "nodes" in repr(vg)
    assert VisibilityGraph.name == "visibility_graph"
    assert VisibilityGraph.optimal and VisibilityGraph.any_angle
    assert not VisibilityGraph.incremental


def test_docstring_example_on_a_map_with_a_wall():
    pmap = PolygonMap(SQUARE, [_box(4, 0, 6, 8)])
    res = polyplan.shortest_path(pmap, (1, 1), (9, 1))
    assert res.path.tolist() == [[1.0, 1.0], [4.0, 8.0], [6.0, 8.0], [9.0, 1.0]]
    assert res.length == pytest.approx(2 * math.hypot(3, 7) + 2)


def test_queries_on_shared_planner_do_not_interfere():
    vg = get_vg("random_25_5")
    qs = get_queries("random_25_5")
    lengths = [vg.query(s, t).length for s, t in qs]
    # interleave other queries; the answers stay the same
    other = tuple(get_map("random_25_5").sample_free(1, seed=11)[0])
    again = []
    for s, t in qs:
        assert vg.query(t, other).ok
        again.append(vg.query(s, t).length)
    assert lengths == again


def test_no_path_between_components_has_stats():
    vg = get_vg("two_components")
    res = vg.query((1, 1), (9, 9))
    assert res.status is Status.NO_PATH
    assert res.stats.expansions >= 1
    assert res.path.shape == (0, 2) and math.isinf(res.length)
