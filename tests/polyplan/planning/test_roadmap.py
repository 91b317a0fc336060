"""The shared graph layer against networkx and scipy.sparse.csgraph."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

from polyplan import Status
from polyplan.planning.roadmap import (
    KINDS,
    Overlay,
    RoadmapArrays,
    check_roadmap,
    distances_from,
    make_roadmap,
    search,
)

SEEDS = range(8)


def geometric_roadmap(n: int, radius: float, seed: int) -> nx.Graph:
    """A random geometric graph in the unit square, as a frozen roadmap."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 1, (n, 2))
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    i, j = np.nonzero(np.triu(d < radius, 1))
    return make_roadmap(pos, np.column_stack([i, j]))


def to_csgraph(arrays: RoadmapArrays) -> sp.csr_array:
    return sp.csr_array((arrays.weights, arrays.indices, arrays.indptr),
                        shape=(arrays.n, arrays.n))


def euclid(graph: nx.Graph):
    def h(u, v):
        (x0, y0), (x1, y1) = graph.nodes[u]["pos"], graph.nodes[v]["pos"]
        return math.hypot(x1 - x0, y1 - y0)

    return h


# -- conventions -----------------------------------------------------------------------------


def test_make_roadmap_follows_the_conventions():
    pos = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 0.0]])
    g = make_roadmap(pos, np.array([[0, 1], [1, 2]]), kind=["vertex", "voronoi", "portal"],
                     attrs={"vertex": np.array([7, 8, 9])})
    assert nx.is_frozen(g)
    assert not g.is_directed()
    assert sorted(g.nodes) == [0, 1, 2]
    assert g.nodes[1]["pos"] == (3.0, 4.0)
    assert [g.nodes[i]["kind"] for i in range(3)] == ["vertex", "voronoi", "portal"]
    assert [g.nodes[i]["vertex"] for i in range(3)] == [7, 8, 9]
    assert type(g.nodes[0]["vertex"]) is int  # numpy scalars are unwrapped
    assert g.edges[0, 1]["weight"] == 5.0
    assert g.edges[1, 2]["weight"] == 4.0
    assert g.number_of_edges() == 2
    check_roadmap(g)
    with pytest.raises(nx.NetworkXError):
        g.add_edge(0, 2)


def test_make_roadmap_kind_none_and_no_edges():
    g = make_roadmap(np.array([[1.0, 2.0]]), np.empty((0, 2)), kind=None)
    assert "kind" not in g.nodes[0]
    assert g.number_of_edges() == 0
    check_roadmap(g)


def test_kinds_are_the_documented_ones():
    assert KINDS == ("vertex", "voronoi", "centroid", "portal", "sample")


def _graph(**node_overrides) -> nx.Graph:
    g = nx.Graph()
    g.add_node(0, pos=(0.0, 0.0), kind="vertex")
    g.add_node(1, pos=(3.0, 4.0), kind="vertex")
    g.add_edge(0, 1, weight=5.0)
    for key, val in node_overrides.items():
        g.nodes[1][key] = val
    return g


def test_check_roadmap_accepts_a_good_graph():
    check_roadmap(_graph())


@pytest.mark.parametrize(
    ("make_bad", "match"),
    [
        (lambda: nx.DiGraph(_graph()), "undirected"),
        (lambda: nx.relabel_nodes(_graph(), {0: 5}), "0..n-1"),
        (lambda: nx.relabel_nodes(_graph(), {0: "a"}), "0..n-1"),
        (lambda: _graph(kind="wall"), "kind"),
        (lambda: _graph(pos=(1.0, 2.0, 3.0)), "pos"),
        (lambda: _drop_pos(_graph()), "pos"),
        (lambda: _set_weight(_graph(), 4.0), "weight"),
        (lambda: _set_weight(_graph(), None), "weight"),
        (lambda: _set_weight(_graph(), 5.0 * (1 + 1e-6)), "weight"),
    ],
    ids=["directed", "gap-in-ids", "str-id", "bad-kind", "pos-3d", "no-pos", "wrong-weight",
         "no-weight", "weight-off-1e-6"],
)
def test_check_roadmap_rejects_bad_graphs(make_bad, match):
    with pytest.raises(ValueError, match=match):
        check_roadmap(make_bad())


def _drop_pos(g: nx.Graph) -> nx.Graph:
    del g.nodes[1]["pos"]
    return g


def _set_weight(g: nx.Graph, w) -> nx.Graph:
    g.edges[0, 1]["weight"] = w
    return g


def test_make_roadmap_rejects_an_invalid_kind():
    with pytest.raises(ValueError, match="wall"):
        make_roadmap(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[0, 1]]), kind="wall")


def test_check_roadmap_tolerance_is_relative():
    g = _set_weight(_graph(), 5.0 * (1 + 1e-12))
    check_roadmap(g)


# -- CSR view --------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
def test_arrays_from_graph_match_networkx(seed):
    g = geometric_roadmap(60, 0.25, seed)
    arr = RoadmapArrays.from_graph(g)
    assert arr.n == g.number_of_nodes()
    assert arr.indptr.shape == (arr.n + 1,)
    assert len(arr.indices) == len(arr.weights) == 2 * g.number_of_edges()
    for a in (arr.indptr, arr.indices, arr.weights, arr.pos):
        assert not a.flags.writeable
    dense = to_csgraph(arr).toarray()
    expected = nx.to_numpy_array(g, nodelist=range(arr.n), weight="weight")
    np.testing.assert_array_equal(dense, expected)
    np.testing.assert_array_equal(arr.pos, [g.nodes[i]["pos"] for i in range(arr.n)])


def test_arrays_from_empty_graph():
    arr = RoadmapArrays.from_graph(make_roadmap(np.empty((0, 2)), np.empty((0, 2))))
    assert arr.n == 0
    assert arr.indptr.tolist() == [0]


# -- search ----------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
def test_search_matches_networkx_and_csgraph(seed):
    g = geometric_roadmap(120, 0.16, seed)
    arr = RoadmapArrays.from_graph(g)
    cs = csgraph_dijkstra(to_csgraph(arr), directed=False)
    rng = np.random.default_rng(seed)
    h = euclid(g)
    checked = 0
    for s, t in rng.integers(0, arr.n, (25, 2)):
        s, t = int(s), int(t)
        astar = search(arr, s, t)
        dijk = search(arr, s, t, heuristic=False)
        if not nx.has_path(g, s, t):
            assert astar.status is dijk.status is Status.NO_PATH
            assert math.isinf(cs[s, t])
            continue
        checked += 1
        want = nx.dijkstra_path_length(g, s, t)
        assert astar.status is dijk.status is Status.SOLVED
        assert astar.cost == pytest.approx(want, rel=1e-12)
        assert dijk.cost == pytest.approx(want, rel=1e-12)
        assert astar.cost == pytest.approx(nx.astar_path_length(g, s, t, heuristic=h),
                                           rel=1e-12)
        assert dijk.cost == pytest.approx(cs[s, t], rel=1e-12)
        for out in (astar, dijk):
            assert out.nodes[0] == s and out.nodes[-1] == t
            walked = sum(g.edges[u, v]["weight"] for u, v in zip(out.nodes, out.nodes[1:]))
            assert walked == pytest.approx(out.cost, rel=1e-12)
    assert checked >= 10


@pytest.mark.parametrize("seed", SEEDS)
def test_distances_from_matches_csgraph(seed):
    g = geometric_roadmap(150, 0.13, seed)
    arr = RoadmapArrays.from_graph(g)
    src = seed % arr.n
    got = distances_from(arr, src)
    want = csgraph_dijkstra(to_csgraph(arr), directed=False, indices=src)
    assert got.shape == (arr.n,)
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert np.array_equal(np.isinf(got), np.isinf(want))


@pytest.mark.parametrize("seed", SEEDS)
def test_dijkstra_expansions_are_counted(seed):
    g = geometric_roadmap(100, 0.2, seed)
    arr = RoadmapArrays.from_graph(g)
    dist = distances_from(arr, 0)
    reachable = np.flatnonzero(np.isfinite(dist) & (dist > 0))
    t = int(reachable[len(reachable) // 2])
    out = search(arr, 0, t, heuristic=False)
    # Dijkstra closes every node strictly nearer than the target, the target itself, and at
    # most the nodes tied with it.
    assert np.sum(dist < dist[t]) + 1 <= out.expansions <= np.sum(dist <= dist[t])
    assert out.generated >= out.expansions
    astar = search(arr, 0, t)
    h = np.hypot(*(arr.pos - arr.pos[t]).T)
    # A* with a consistent heuristic closes only nodes with g + h <= C*.
    assert astar.expansions <= np.sum(dist + h <= dist[t] * (1 + 1e-12))
    assert astar.expansions >= len(astar.nodes)


@pytest.mark.parametrize("heuristic", [True, False])
def test_budget_gives_budget_exhausted(heuristic):
    g = geometric_roadmap(120, 0.18, 3)
    arr = RoadmapArrays.from_graph(g)
    dist = distances_from(arr, 0)
    t = int(np.argmax(np.where(np.isfinite(dist), dist, -1)))
    full = search(arr, 0, t, heuristic=heuristic)
    assert full.status is Status.SOLVED and full.expansions > 2
    exact = search(arr, 0, t, heuristic=heuristic, max_expansions=full.expansions)
    assert exact.status is Status.SOLVED
    assert exact.cost == full.cost
    short = search(arr, 0, t, heuristic=heuristic, max_expansions=full.expansions - 1)
    assert short.status is Status.BUDGET_EXHAUSTED
    assert short.nodes == [] and math.isinf(short.cost)
    assert short.expansions == full.expansions - 1
    one = search(arr, 0, t, heuristic=heuristic, max_expansions=1)
    assert one.status is Status.BUDGET_EXHAUSTED and one.expansions == 1


def test_unreachable_gives_no_path():
    pos = np.array([[0.0, 0.0], [1.0, 0.0], [5.0, 5.0], [6.0, 5.0]])
    arr = RoadmapArrays.from_graph(make_roadmap(pos, np.array([[0, 1], [2, 3]])))
    out = search(arr, 0, 3)
    assert out.status is Status.NO_PATH
    assert out.nodes == [] and math.isinf(out.cost)
    assert out.expansions == 2  # the whole component of the source was closed
    dist = distances_from(arr, 0)
    assert dist.tolist() == [0.0, 1.0, math.inf, math.inf]


def test_source_equals_target():
    arr = RoadmapArrays.from_graph(geometric_roadmap(10, 0.5, 0))
    out = search(arr, 4, 4)
    assert out.status is Status.SOLVED
    assert out.nodes == [4] and out.cost == 0.0


# -- overlay ---------------------------------------------------------------------------------


def _overlay_case(seed: int):
    g = geometric_roadmap(80, 0.18, seed)
    arr = RoadmapArrays.from_graph(g)
    rng = np.random.default_rng(100 + seed)
    pts = rng.uniform(0, 1, (3, 2))
    ov = Overlay(arr, pts)
    links = {}
    for k in range(3):
        d = np.hypot(*(arr.pos - pts[k]).T)
        near = np.argsort(d)[: 2 + k]
        ov.link(k, near)
        links[k] = [int(v) for v in near]
    ov.link(0, [ov.node(2)])  # an overlay-to-overlay edge as well
    links[0].append(ov.node(2))
    # The networkx oracle: a copy of the graph with the overlay's edges added.
    h = nx.Graph(g)
    for k in range(3):
        h.add_node(ov.node(k), pos=tuple(pts[k]))
    for k, nbrs in links.items():
        for v in nbrs:
            pu, pv = h.nodes[ov.node(k)]["pos"], h.nodes[v]["pos"]
            h.add_edge(ov.node(k), v, weight=math.hypot(pu[0] - pv[0], pu[1] - pv[1]))
    return g, arr, ov, h


@pytest.mark.parametrize("seed", SEEDS)
def test_search_with_overlay_matches_networkx_on_a_copy(seed):
    g, arr, ov, h = _overlay_case(seed)
    before = [a.copy() for a in (arr.indptr, arr.indices, arr.weights, arr.pos)]
    edges_before = sorted(g.edges(data="weight"))
    ids = [ov.node(k) for k in range(3)] + [0, arr.n - 1]
    for s in ids:
        want_all = nx.single_source_dijkstra_path_length(h, s)
        got_all = distances_from(arr, s, overlay=ov)
        assert got_all.shape == (arr.n + 3,)
        for v in range(arr.n + 3):
            if v in want_all:
                assert got_all[v] == pytest.approx(want_all[v], rel=1e-12)
            else:
                assert math.isinf(got_all[v])
        for t in ids:
            for heuristic in (True, False):
                out = search(arr, s, t, overlay=ov, heuristic=heuristic)
                if t in want_all:
                    assert out.status is Status.SOLVED
                    assert out.cost == pytest.approx(want_all[t], rel=1e-12)
                    assert out.nodes[0] == s and out.nodes[-1] == t
                else:
                    assert out.status is Status.NO_PATH
    # The overlay never touched the base: arrays equal and the graph unchanged.
    for a, b in zip(before, (arr.indptr, arr.indices, arr.weights, arr.pos)):
        np.testing.assert_array_equal(a, b)
    assert sorted(g.edges(data="weight")) == edges_before
    assert g.number_of_nodes() == arr.n


def test_overlay_positions_and_ids():
    g = geometric_roadmap(5, 1.0, 0)
    arr = RoadmapArrays.from_graph(g)
    ov = Overlay(arr, [(0.5, 0.5), (0.25, 0.75)])
    assert ov.node(0) == 5 and ov.node(1) == 6
    np.testing.assert_array_equal(ov.position([6, 0, 5]),
                                  [[0.25, 0.75], arr.pos[0], [0.5, 0.5]])
    indptr, indices, weights, pos = ov.arrays()
    assert indptr.shape == (8,) and len(indices) == len(weights) == 0
    np.testing.assert_array_equal(pos, [(0.5, 0.5), (0.25, 0.75)])
    ov.link(0, [ov.node(1)])
    indptr, indices, weights, _ = ov.arrays()
    assert sorted(indices.tolist()) == [5, 6]
    np.testing.assert_allclose(weights, [math.hypot(0.25, 0.25)] * 2)


def test_overlay_bridges_two_components():
    pos = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [4.0, 0.0]])
    arr = RoadmapArrays.from_graph(make_roadmap(pos, np.array([[0, 1], [2, 3]])))
    assert search(arr, 0, 3).status is Status.NO_PATH
    ov = Overlay(arr, [(2.0, 1.0)])
    ov.link(0, [1, 2])
    out = search(arr, 0, 3, overlay=ov)
    assert out.status is Status.SOLVED
    assert out.nodes == [0, 1, 4, 2, 3]
    assert out.cost == pytest.approx(2.0 + 2 * math.sqrt(2))
    # and the base alone is still split
    assert search(arr, 0, 3).status is Status.NO_PATH
