"""HPA* against oracles it does not share code with.

* Validity: every returned cell path is a chain of steps that the movement rule, written
  out plainly (:func:`helpers.oracles.step_allowed_oracle`), allows, from the start cell to
  the goal cell, and its cost is the sum of those steps.
* Completeness: on many random grids and under every movement rule HPA* finds a path exactly
  when A* does, and its cost is never below the ``scipy.sparse.csgraph`` optimum.
* A bound: with ``X`` the number of cluster changes along an optimal (A*) path, every
  border crossing can be moved to a transition of its entrance by walking along the
  entrance, there and back, at most ``m`` cells each way (``m`` follows from the threshold
  6 and the spacing of the transitions on long entrances), plus ``2 - sqrt 2`` where a
  diagonal crossing becomes two orthogonal steps. So
  ``unsmoothed_cost <= optimum + X * (2 m + 2 - sqrt 2)``, and smoothing only shortens.
* The abstract graph: its intra edges and the query's abstract cost are checked against
  csgraph distances inside each cluster and networkx's Dijkstra on the drawn graph; the
  in-cluster paths the build stores are chains of allowed steps inside their cluster, of
  the csgraph distance.
* Smoothing's shortcuts: a shortest grid path (octile or Manhattan) between two cells is
  found exactly when csgraph's distance between them equals the grid distance.
* Upper levels: their intra distances and stored chains against networkx on the level-1
  graph restricted to each cluster; the abstract cost is the same with 1, 2 and 3 levels.
* Map edits: after ``update_cells`` the planner equals a freshly built one (every level),
  reaches exactly what A* on the edited grid reaches, and redoes only the clusters next to
  the edit on every level.
* The Moving AI optima in ``../shared/benchmarks`` (skipped without them): the small maps
  in full, long scenarios of the 512 x 512 maps sampled.
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from helpers.benchdata import (
    load_grid,
    load_scenarios,
    requires_benchmarks,
    tolerance,
)
from helpers.oracles import oracle_field, step_allowed_oracle

from gridbridge import AStar, OccupancyGrid
from gridbridge.planners.base import PLANNERS
from gridbridge.planners.hpa_star import (
    SPACING,
    TWO_TRANSITIONS,
    HPAStar,
    _pair_index,
    _shortest_cells,
)
from polyplan import InvalidOptionError, InvalidQueryError, Status, path_length

TOL = 1e-9
SQRT2 = math.sqrt(2.0)
RULES = ((8, False), (8, True), (4, False))


def rule_id(rule) -> str:
    return f"{rule[0]}conn{'-cut' if rule[1] else ''}"


def world(cell) -> tuple[float, float]:
    return (cell[1] + 0.5, cell[0] + 0.5)


def random_grid(seed: int) -> tuple[OccupancyGrid, int, tuple[int, bool]]:
    """A seeded random grid, cluster size and movement rule."""
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(2, 46, size=2))
    density = float(rng.choice([0.05, 0.2, 0.3, 0.4, 0.5]))
    grid = OccupancyGrid(rng.random((rows, cols)) < density)
    return grid, int(rng.integers(2, 13)), RULES[seed % 3]


def free_pairs(grid: OccupancyGrid, k: int, seed: int) -> list[tuple[tuple, tuple]]:
    free = np.argwhere(grid.free)
    if len(free) == 0:
        return []
    rng = np.random.default_rng(seed)
    picks = rng.integers(len(free), size=(k, 2))
    return [(tuple(map(int, free[a])), tuple(map(int, free[b]))) for a, b in picks]


def check_path(res, grid: OccupancyGrid, rule, s, g) -> float:
    """Assert ``res`` is a valid solved path from cell ``s`` to cell ``g``; its step cost."""
    assert res.status is Status.SOLVED
    cells = res.cells
    assert tuple(cells[0]) == s and tuple(cells[-1]) == g
    cost = 0.0
    for a, b in zip(cells[:-1], cells[1:]):
        assert step_allowed_oracle(grid.blocked, a, b, rule), (a.tolist(), b.tolist(), rule)
        cost += SQRT2 if (a != b).all() else 1.0
    cost *= grid.resolution
    assert abs(cost - res.cost) <= TOL * max(1.0, cost)
    np.testing.assert_array_equal(res.path[0], grid.cell_to_world(s))
    np.testing.assert_array_equal(res.path[-1], grid.cell_to_world(g))
    assert abs(res.length - path_length(res.path)) <= TOL * max(1.0, res.length)
    return cost


def detour_per_crossing(size: int, rule) -> float:
    """The bound's extra cost per border crossing (see the module docstring)."""
    m = 0
    for length in range(1, size + 1):
        if length < TWO_TRANSITIONS:
            m = max(m, length // 2)  # the middle cell of a short entrance
        else:
            # both ends and evenly spread between, gaps of at most SPACING cells
            gaps = math.ceil((length - 1) / SPACING)
            m = max(m, math.ceil((length - 1) / gaps) // 2)
    return 2 * m + (2 - SQRT2 if rule[0] == 8 else 0.0)


def crossings(cells: np.ndarray, size: int) -> int:
    cluster = (cells[:, 0] // size) * 100_000 + cells[:, 1] // size
    return int(np.count_nonzero(cluster[1:] != cluster[:-1]))


# -- completeness, validity, the bound --------------------------------------------------------


@pytest.mark.parametrize("seed", range(60))
def test_finds_a_path_exactly_when_astar_does_and_stays_within_the_bound(seed):
    grid, size, rule = random_grid(seed)
    smooth = seed % 4 != 0
    hpa = HPAStar(grid, cluster_size=size, levels=1 + seed % 3, smooth=smooth,
                  connectivity=rule[0], corner_cutting=rule[1])
    astar = AStar(grid, connectivity=rule[0], corner_cutting=rule[1])
    fields = {}
    for s, g in free_pairs(grid, 20, seed):
        a = astar.query(world(s), world(g))
        h = hpa.query(world(s), world(g))
        assert h.status is a.status, (s, g, rule, size)
        if g not in fields:
            fields[g] = oracle_field(grid.blocked, rule, g)
        best = fields[g][s]
        if not a.ok:
            assert math.isinf(best) and h.cells.shape == (0, 2) and math.isinf(h.cost)
            continue
        cost = check_path(h, grid, rule, s, g)
        raw = h.stats.extra["unsmoothed_cost"]
        assert cost >= best - TOL
        assert raw >= cost - TOL * max(1.0, cost)
        if not smooth:
            assert abs(raw - cost) <= TOL * max(1.0, cost)
        bound = best + crossings(a.cells, size) * detour_per_crossing(size, rule)
        assert raw <= bound + TOL * max(1.0, bound), (s, g, raw, best)


@pytest.mark.parametrize("rule", RULES, ids=rule_id)
def test_handmade_corridors_walls_and_corners(rule):
    rows = [
        ".#.......#......",
        ".#.#####.#.####.",
        ".#.#...#.#....#.",
        ".#.#.#.#.####.#.",
        "...#.#...#....#.",
        "####.#####.####.",
        "......#.........",
        ".####.#.#######.",
        ".#..#...#.....#.",
        ".#..#####.###.#.",
    ]
    blocked = np.array([[ch == "#" for ch in r] for r in rows], bool)
    grid = OccupancyGrid(blocked)
    for size in (2, 3, 4, 5, 16):
        hpa = HPAStar(grid, cluster_size=size, connectivity=rule[0], corner_cutting=rule[1])
        for s, g in [((0, 0), (8, 2)), ((0, 0), (9, 15)), ((4, 6), (8, 10)), ((6, 0), (0, 15)),
                     ((3, 6), (3, 6))]:
            best = oracle_field(blocked, rule, g)[s]
            res = hpa.query(world(s), world(g))
            if math.isinf(best):
                assert res.status is Status.NO_PATH
                continue
            assert check_path(res, grid, rule, s, g) >= best - TOL


def test_diagonal_steps_across_cluster_corners_are_transitions():
    # On open ground the optimal path from corner to corner runs through the points where
    # four clusters meet; only the corner links let the abstract path take them diagonally.
    grid = OccupancyGrid(np.zeros((40, 40), bool))
    hpa = HPAStar(grid, cluster_size=10, smooth=False)
    res = hpa.query(world((0, 0)), world((39, 39)))
    assert abs(res.cost - 39 * SQRT2) <= TOL
    weights = [d["weight"] for _, _, d in hpa.abstract_graph().edges(data=True)
               if d["kind"] == "inter"]
    assert sum(abs(w - SQRT2) <= TOL for w in weights) == 2 * 9  # 9 corner points, 2 each
    # One blocked side cell: the diagonal past it is a step only when corners may be cut.
    blocked = np.zeros((20, 20), bool)
    blocked[9, 10] = True
    for cut, expect in ((False, 0), (True, 1)):
        h = HPAStar(OccupancyGrid(blocked), cluster_size=10, corner_cutting=cut)
        ent = h.entrances()
        single = [e for e in ent if (e[0, 0] == e[0, 1]).all() and (e[1, 0] == e[1, 1]).all()
                  and (np.abs(e[0, 0] - e[1, 0]) == 1).all()]
        assert len(single) == expect


def test_entrances_are_maximal_runs_with_one_or_two_transitions():
    # One vertical border (between columns 11 and 12 of a 12 x 24 grid, clusters of 12)
    # with openings of 1 .. 5 and 6 cells; the rest of the border is wall.
    blocked = np.zeros((24, 24), bool)
    blocked[:, 11] = True
    blocked[12, :] = True  # a horizontal wall: no other border has entrances
    openings = [(0, 1), (2, 2), (5, 5)]  # (first row, length) in the top clusters
    for r, n in openings:
        blocked[r:r + n, 11] = False
    blocked[13:19, 11] = False  # length 6 in the bottom clusters
    hpa = HPAStar(OccupancyGrid(blocked), cluster_size=12)
    runs = sorted((int(e[0, 0, 0]), int(e[0, 1, 0] - e[0, 0, 0] + 1)) for e in hpa.entrances())
    assert runs == sorted(openings + [(13, 6)])
    inter = sorted(tuple(sorted(d["cell"] for d in (hpa.abstract_graph().nodes[u],
                                                      hpa.abstract_graph().nodes[v])))
                   for u, v, k in hpa.abstract_graph().edges(data="kind") if k == "inter")
    rows_used = sorted(a[0] for a, _ in inter)
    # one in the middle of each short run, both ends of the long one
    assert rows_used == [0, 2, 7, 13, 18]
    assert all(a[1] == 11 and b == (a[0], 12) for a, b in inter)


@pytest.mark.parametrize("length", [6, 8, 9, 13, 17, 32])
def test_long_entrances_get_transitions_at_both_ends_and_at_most_spacing_apart(length):
    # One vertical border (columns 31 | 32 of a 32 x 64 grid, clusters of 32) open over
    # ``length`` rows from row 3 (or all 32).
    blocked = np.zeros((32, 64), bool)
    first = 0 if length == 32 else 3
    blocked[:, 31] = True
    blocked[first:first + length, 31] = False
    hpa = HPAStar(OccupancyGrid(blocked), cluster_size=32)
    graph = hpa.abstract_graph()
    rows = sorted(min(graph.nodes[u]["cell"], graph.nodes[v]["cell"])[0]
                  for u, v, k in graph.edges(data="kind") if k == "inter")
    assert rows[0] == first and rows[-1] == first + length - 1
    gaps = np.diff(rows)
    assert len(rows) == 1 + math.ceil((length - 1) / SPACING)  # as few as the spacing allows
    assert gaps.max() <= SPACING and gaps.max() - gaps.min() <= 1  # evenly spread


# -- the abstract graph against csgraph and networkx ---------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_abstract_graph_distances_and_costs_against_networkx(seed):
    grid, size, rule = random_grid(100 + seed)
    hpa = HPAStar(grid, cluster_size=size, smooth=False, connectivity=rule[0],
                  corner_cutting=rule[1])
    graph = hpa.abstract_graph()
    res_scale = grid.resolution
    bounds = hpa.cluster_bounds()
    by_cluster: dict[int, list[int]] = {}
    for u, d in graph.nodes(data=True):
        by_cluster.setdefault(d["cluster"], []).append(u)

    def inside(k, cell):
        r0, c0, r1, c1 = bounds[k]
        return oracle_field(grid.blocked[r0:r1, c0:c1], rule, (cell[0] - r0, cell[1] - c0))

    intra = nx.Graph([(u, v, d) for u, v, d in graph.edges(data=True) if d["kind"] == "intra"])
    for k, nodes in by_cluster.items():
        r0, c0 = bounds[k][:2]
        for u in nodes:
            field = inside(k, graph.nodes[u]["cell"])
            got = nx.single_source_dijkstra_path_length(intra, u) if u in intra else {u: 0}
            for v in nodes:
                r, c = graph.nodes[v]["cell"]
                want = field[r - r0, c - c0] * res_scale
                if math.isinf(want):
                    assert v not in got
                else:
                    assert abs(got[v] - want) <= 1e-9 * max(1.0, want), (u, v)
    # the query's abstract cost: networkx on the drawn graph with start and goal attached
    for s, g in free_pairs(grid, 12, seed):
        if s == g:
            continue
        full = nx.Graph(graph)
        for label, cell in (("s", s), ("g", g)):
            k = (cell[0] // size) * len(range(0, grid.shape[1], size)) + cell[1] // size
            field = inside(k, cell)
            r0, c0 = bounds[k][:2]
            full.add_node(label)
            for v in by_cluster.get(k, []):
                r, c = graph.nodes[v]["cell"]
                if math.isfinite(field[r - r0, c - c0]):
                    full.add_edge(label, v, weight=field[r - r0, c - c0] * res_scale)
            if label == "s" and k == (g[0] // size) * len(range(0, grid.shape[1], size)) \
                    + g[1] // size and math.isfinite(field[g[0] - r0, g[1] - c0]):
                full.add_edge("s", "g", weight=field[g[0] - r0, g[1] - c0] * res_scale)
        try:
            want = nx.dijkstra_path_length(full, "s", "g")
        except nx.NetworkXNoPath:
            want = math.inf
        res = hpa.query(world(s), world(g))
        if math.isinf(want):
            assert res.status is Status.NO_PATH
        else:
            assert abs(res.stats.extra["unsmoothed_cost"] - want) <= 1e-9 * max(1.0, want)
            assert abs(res.cost - want) <= 1e-9 * max(1.0, want)  # smooth=False


@pytest.mark.parametrize("seed", range(6))
def test_stored_paths_are_allowed_chains_of_the_in_cluster_distance(seed):
    grid, size, rule = random_grid(300 + seed)
    hpa = HPAStar(grid, cluster_size=size, connectivity=rule[0], corner_cutting=rule[1])
    bounds = hpa.cluster_bounds()
    cols = grid.shape[1]
    checked = 0
    for k, (r0, c0, r1, c1) in enumerate(bounds):
        nodes = hpa._node_cells[hpa._nptr[k]:hpa._nptr[k + 1]]
        m, width = len(nodes), c1 - c0
        head = hpa._pptr[k]
        data = head + m * (m - 1) // 2 + 1
        inside = grid.blocked[r0:r1, c0:c1]
        for a in range(m):
            field = oracle_field(inside, rule, (nodes[a] // cols - r0, nodes[a] % cols - c0))
            for b in range(a + 1, m):
                p = _pair_index(a, b, m)
                loc = hpa._paths[data + hpa._paths[head + p]:data + hpa._paths[head + p + 1]]
                want = field[nodes[b] // cols - r0, nodes[b] % cols - c0]
                if math.isinf(want):
                    assert len(loc) == 0
                    continue
                cells = np.column_stack([loc // width + r0, loc % width + c0])
                assert cells[0, 0] * cols + cells[0, 1] == nodes[a]
                assert cells[-1, 0] * cols + cells[-1, 1] == nodes[b]
                cost = sum(SQRT2 if (u != v).all() else 1.0 for u, v in zip(cells[:-1], cells[1:]))
                for u, v in zip(cells[:-1], cells[1:]):
                    assert step_allowed_oracle(inside, u - [r0, c0], v - [r0, c0], rule)
                assert abs(cost - want) <= 1e-9 * max(1.0, want)
                checked += 1
    assert checked > 0 or len(hpa._node_cells) < 2


@pytest.mark.parametrize("seed", range(6))
def test_upper_levels_keep_the_distances_of_the_level_below(seed):
    """Each upper level's intra distances are networkx's in the level-1 graph restricted to
    the cluster, its stored chains are paths of that graph of that length, and the query's
    abstract cost is the same with 1, 2 and 3 levels."""
    grid, size, rule = random_grid(500 + seed)
    size = min(size, 4)
    opts = dict(cluster_size=size, smooth=False, connectivity=rule[0], corner_cutting=rule[1])
    one, two, three = (HPAStar(grid, levels=k, **opts) for k in (1, 2, 3))
    graph = one.abstract_graph()
    cols = grid.shape[1]
    cell_of = {u: d["cell"] for u, d in graph.nodes(data=True)}
    node_of = {c[0] * cols + c[1]: u for u, c in cell_of.items()}
    for level, hpa in ((2, two), (2, three), (3, three)):
        up = hpa._up[level - 2]
        side = size * 5 ** (level - 1)

        def owner(cell, side=side):
            return (cell[0] // side, cell[1] // side)

        checked = 0
        for k in range(len(up["nptr"]) - 1):
            cells = up["node_cells"][up["nptr"][k]:up["nptr"][k + 1]]
            if len(cells) == 0:
                continue
            key = owner(divmod(int(cells[0]), cols))
            sub = graph.subgraph([u for u in graph if owner(cell_of[u]) == key])
            m = len(cells)
            for a in range(m):
                want = nx.single_source_dijkstra_path_length(sub, node_of[int(cells[a])])
                for b in range(m):
                    got = up["dist"][up["dptr"][k] + a * m + b] * grid.resolution
                    w = want.get(node_of[int(cells[b])], math.inf)
                    assert got == w if math.isinf(w) else abs(got - w) <= 1e-9 * max(1, w)
                    if a < b and math.isfinite(w):
                        head = up["pptr"][k]
                        data = head + m * (m - 1) // 2 + 1
                        p = _pair_index(a, b, m)
                        chain = up["paths"][data + up["paths"][head + p]:
                                            data + up["paths"][head + p + 1]]
                        ids = [node_of[int(c)] for c in chain]
                        assert ids[0] == node_of[int(cells[a])]
                        assert ids[-1] == node_of[int(cells[b])]
                        assert all(owner(cell_of[u]) == key for u in ids)
                        cost = sum(sub[u][v]["weight"] for u, v in zip(ids[:-1], ids[1:]))
                        assert abs(cost - w) <= 1e-9 * max(1.0, w)
                        checked += 1
        assert checked > 0 or len(up["node_cells"]) < 2
    for s, g in free_pairs(grid, 15, seed):
        r1, r2, r3 = (h.query(world(s), world(g)) for h in (one, two, three))
        assert r1.status is r2.status is r3.status
        if r1.ok:
            want = r1.stats.extra["unsmoothed_cost"]
            for r in (r2, r3):
                assert abs(r.stats.extra["unsmoothed_cost"] - want) <= 1e-9 * max(1.0, want)
                check_path(r, grid, rule, s, g)


def grid_distance(a, b, rule) -> float:
    dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
    if rule[0] == 4:
        return float(dr + dc)
    return min(dr, dc) * SQRT2 + abs(dr - dc)


@pytest.mark.parametrize("seed", range(9))
def test_shortest_grid_paths_exist_exactly_when_csgraph_says_so(seed):
    rng = np.random.default_rng(400 + seed)
    rule = RULES[seed % 3]
    rows, cols = (int(v) for v in rng.integers(2, 30, size=2))
    blocked = rng.random((rows, cols)) < float(rng.choice([0.1, 0.25, 0.4]))
    grid = OccupancyGrid(blocked)
    reach = np.empty(rows * cols, np.bool_)
    found = 0
    for s, g in free_pairs(grid, 60, seed):
        best = oracle_field(blocked, rule, s)[g]
        got = _shortest_cells(blocked, s[0], s[1], g[0], g[1], rule[0], rule[1], reach)
        want = grid_distance(s, g, rule)
        shortest = abs(best - want) <= 1e-9 * max(1.0, want)
        assert (len(got) > 0) == shortest, (s, g, rule, best, want)
        if not shortest:
            continue
        found += 1
        cells = np.column_stack([got // cols, got % cols])
        assert tuple(cells[0]) == s and tuple(cells[-1]) == g
        cost = 0.0
        for u, v in zip(cells[:-1], cells[1:]):
            assert step_allowed_oracle(blocked, u, v, rule)
            cost += SQRT2 if (u != v).all() else 1.0
        assert abs(cost - want) <= 1e-9 * max(1.0, want)
    assert found > 0


@pytest.mark.parametrize("seed", range(6))
def test_landmark_distances_against_networkx(seed):
    grid, size, rule = random_grid(300 + seed)
    hpa = HPAStar(grid, cluster_size=size, levels=1, connectivity=rule[0],
                  corner_cutting=rule[1])
    graph = hpa.abstract_graph()
    n = graph.number_of_nodes()
    lm = hpa._lm
    assert lm.shape == (n, min(8, n)) and hpa.build_stats.extra["landmarks"] == lm.shape[1]
    for j in range(lm.shape[1]):
        at = int(np.argmin(lm[:, j]))
        want = nx.single_source_dijkstra_path_length(graph, at)
        for v in range(n):
            if v in want:
                w = want[v] / grid.resolution
                assert abs(lm[v, j] - w) <= 1e-9 * max(1.0, w), (j, v)
            else:
                assert lm[v, j] == math.inf


@pytest.mark.parametrize("seed", range(6))
def test_landmarks_change_no_abstract_cost(seed):
    """The landmark bound is a lower bound: with or without it the abstract search finds an
    abstract path of the same (optimal) cost, and it closes no more nodes with it."""
    grid, size, rule = random_grid(400 + seed)
    opts = dict(cluster_size=size, levels=1 + seed % 2, connectivity=rule[0],
                corner_cutting=rule[1], smooth=False)
    plain, alt = HPAStar(grid, landmarks=0, **opts), HPAStar(grid, landmarks=3, **opts)
    assert plain._lm.shape[1] == 0
    closed_plain = closed_alt = 0
    for s, g in free_pairs(grid, 20, seed):
        a, b = plain.query(world(s), world(g)), alt.query(world(s), world(g))
        assert a.status is b.status
        if a.ok:
            want = a.stats.extra["unsmoothed_cost"]
            assert abs(b.stats.extra["unsmoothed_cost"] - want) <= 1e-9 * max(1.0, want)
            closed_plain += a.stats.extra["abstract_expansions"]
            closed_alt += b.stats.extra["abstract_expansions"]
    assert closed_alt <= closed_plain


def test_landmarks_option():
    grid = OccupancyGrid(np.zeros((40, 40), bool))
    assert HPAStar(grid, cluster_size=10).landmarks == 8
    few = HPAStar(grid, cluster_size=20, levels=1, landmarks=50)
    assert few._lm.shape == (len(few._node_cells), len(few._node_cells))  # at most one per node
    assert "landmarks=50" in repr(few)
    for bad in (-1, 2.5, "8", True):
        with pytest.raises(InvalidOptionError, match="landmarks"):
            HPAStar(grid, landmarks=bad)


# -- map edits ----------------------------------------------------------------------------


def same_planner(a: HPAStar, b: HPAStar) -> None:
    np.testing.assert_array_equal(a._node_cells, b._node_cells)
    for x, y in zip(a._csr, b._csr, strict=True):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(a._table, b._table)
    np.testing.assert_array_equal(a._paths, b._paths)
    np.testing.assert_array_equal(a._pptr, b._pptr)
    np.testing.assert_array_equal(a.grid.blocked, b.grid.blocked)
    # an edit leaves the landmark distances to the next query: compare them as it sees them
    for p in (a, b):
        if p._lm is None:
            p._lm = p._landmarks()
    np.testing.assert_array_equal(a._lm, b._lm)
    assert len(a._up) == len(b._up)
    for up_a, up_b in zip(a._up, b._up, strict=True):
        for key in ("node_cells", "nptr", "ids", "owner", "dist", "dptr", "paths", "pptr"):
            np.testing.assert_array_equal(up_a[key], up_b[key], err_msg=key)
        for x, y in zip(up_a["csr"], up_b["csr"], strict=True):
            np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("seed", range(8))
def test_update_cells_equals_a_fresh_build_and_astar_reachability(seed):
    grid, size, rule = random_grid(200 + seed)
    opts = dict(cluster_size=size, levels=2 + seed % 2, connectivity=rule[0],
                corner_cutting=rule[1])
    hpa = HPAStar(grid, **opts)
    rng = np.random.default_rng(seed)
    rows, cols = grid.shape
    for step in range(6):
        k = int(rng.integers(1, 6))
        cells = np.column_stack([rng.integers(rows, size=k), rng.integers(cols, size=k)])
        hpa.update_cells(cells, blocked=bool(step % 2 == 0))
        fresh = HPAStar(hpa.grid, **opts)
        same_planner(hpa, fresh)
        astar = AStar(hpa.grid, connectivity=rule[0], corner_cutting=rule[1])
        for s, g in free_pairs(hpa.grid, 8, seed + step):
            a = astar.query(world(s), world(g))
            h = hpa.query(world(s), world(g))
            f = fresh.query(world(s), world(g))
            assert h.status is a.status is f.status
            np.testing.assert_array_equal(h.cells, f.cells)
            if h.ok:
                assert check_path(h, hpa.grid, rule, s, g) >= a.cost - TOL


def test_update_cells_rebuilds_only_the_touched_clusters():
    grid = OccupancyGrid(np.zeros((50, 50), bool))
    hpa = HPAStar(grid, cluster_size=10)
    hpa.update_cells([(25, 25)], blocked=True)  # inside cluster (2, 2): its own table only
    assert hpa.last_update["clusters"] == 1 and hpa.last_update["groups"] == 8
    hpa.update_cells([(29, 25)], blocked=True)  # on its lower border: the entrance splits
    assert hpa.last_update["clusters"] == 2
    hpa.update_cells([(29, 25)], blocked=True)  # no change
    assert hpa.last_update["clusters"] == 0
    with pytest.raises(InvalidQueryError, match="blocked"):
        hpa.query(world((25, 25)), world((0, 0)))
    hpa.update_cells(np.array([[25, 25], [29, 25]]), blocked=False)
    same_planner(hpa, HPAStar(grid, cluster_size=10))
    # a wall across the map: no path, and the planner says so like A*
    hpa.update_cells([(r, 30) for r in range(50)], blocked=True)
    assert hpa.query(world((0, 0)), world((0, 49))).status is Status.NO_PATH
    assert AStar(hpa.grid).query(world((0, 0)), world((0, 49))).status is Status.NO_PATH
    # Level 2 (clusters of 50 cells, 2 x 2 of them): an edit redoes the level-2 clusters
    # holding the edited cluster or its neighbours, and only those.
    big = OccupancyGrid(np.zeros((100, 100), bool))
    hpa = HPAStar(big, cluster_size=10, levels=2)
    assert hpa.build_stats.extra["upper_levels"][0]["clusters"] == 4
    hpa.update_cells([(25, 25)], blocked=True)
    assert hpa.last_update["clusters"] == 1 and hpa.last_update["upper_clusters"] == [1]
    hpa.update_cells([(45, 25)], blocked=True)  # next to the level-2 border below it
    assert hpa.last_update["upper_clusters"] == [2]
    hpa.update_cells([(45, 45)], blocked=True)  # next to the level-2 corner
    assert hpa.last_update["upper_clusters"] == [4]
    hpa.update_cells([(45, 45)], blocked=True)
    assert hpa.last_update["upper_clusters"] == [0]
    same_planner(hpa, HPAStar(hpa.grid, cluster_size=10, levels=2))


# -- queries leave the planner alone; ends, budgets, bad input ------------------------------


def test_queries_do_not_change_the_planner_and_repeat_exactly():
    grid, size, rule = random_grid(7)
    hpa = HPAStar(grid, cluster_size=size)
    before = [a.copy() for a in hpa._csr] + [hpa._table.copy(), hpa._node_cells.copy()]
    pairs = free_pairs(grid, 10, 3)
    first = [hpa.query(world(s), world(g)) for s, g in pairs]
    again = [hpa.query(world(s), world(g)) for s, g in reversed(pairs)][::-1]
    for a, b in zip(first, again, strict=True):
        assert a.status is b.status and a.cost == b.cost
        np.testing.assert_array_equal(a.cells, b.cells)
    after = [*hpa._csr, hpa._table, hpa._node_cells]
    for x, y in zip(before, after, strict=True):
        np.testing.assert_array_equal(x, y)


def test_start_equals_goal_tiny_and_placed_grids():
    one = OccupancyGrid(np.zeros((1, 1), bool))
    res = HPAStar(one).query((0.2, 0.3), (0.9, 0.6))
    assert res.ok and res.cost == 0.0 and res.cells.tolist() == [[0, 0]]
    np.testing.assert_array_equal(res.path[[0, -1]], [[0.2, 0.3], [0.9, 0.6]])
    placed = OccupancyGrid(np.array([[0, 0, 0, 1], [1, 1, 0, 0], [0, 0, 0, 0]], bool),
                           resolution=0.5, origin=(-3.0, 2.0))
    res = HPAStar(placed, cluster_size=2).query((-2.9, 2.1), (-1.05, 3.4))
    best = oracle_field(placed.blocked, (8, False), (2, 3))[0, 0] * 0.5
    assert res.ok and res.cost >= best - TOL
    np.testing.assert_array_equal(res.path[[0, -1]], [[-2.9, 2.1], [-1.05, 3.4]])
    assert res.stats.extra["unsmoothed_cost"] >= res.cost - TOL
    for shape in ((0, 0), (0, 4), (4, 0)):
        with pytest.raises(InvalidQueryError, match="outside"):
            HPAStar(OccupancyGrid(np.zeros(shape, bool))).query((0.5, 0.5), (0.5, 0.5))


def test_budget_exhausted_and_enough_budget():
    grid = OccupancyGrid(np.random.default_rng(10).random((64, 64)) < 0.1)
    free = np.argwhere(grid.free)
    s, g = world(free[0]), world(free[-1])
    hpa = HPAStar(grid)
    full = hpa.query(s, g)
    assert full.ok and full.stats.expansions == (full.stats.extra["abstract_expansions"]
                                                 + full.stats.extra["cell_expansions"])
    for budget in (1, 2, 40, full.stats.extra["abstract_expansions"]):
        res = hpa.query(s, g, max_expansions=budget)
        assert res.status is Status.BUDGET_EXHAUSTED
        assert res.stats.expansions <= budget
        assert res.path.shape == (0, 2) and math.isinf(res.cost) and math.isinf(res.length)
    again = hpa.query(s, g, max_expansions=full.stats.expansions)
    assert again.ok and again.cost == full.cost


def test_bad_input_is_a_typed_error_naming_the_value():
    grid = OccupancyGrid(np.zeros((6, 6), bool))
    for bad in (0, 1, -3, 2.5, True, "10", None):
        with pytest.raises(InvalidOptionError, match="cluster_size"):
            HPAStar(grid, cluster_size=bad)
    for bad in (0, -1, 1.5, True, "2", None):
        with pytest.raises(InvalidOptionError, match="levels"):
            HPAStar(grid, levels=bad)
    for bad in (1, "yes", None):
        with pytest.raises(InvalidOptionError, match="smooth"):
            HPAStar(grid, smooth=bad)
    with pytest.raises(InvalidOptionError, match="connectivity"):
        HPAStar(grid, connectivity=6)
    with pytest.raises(InvalidOptionError, match="corner_cutting"):
        HPAStar(grid, corner_cutting="no")
    with pytest.raises(InvalidOptionError, match="OccupancyGrid"):
        HPAStar(np.zeros((4, 4), bool))
    with pytest.raises(TypeError):
        HPAStar(grid, 4)  # options are keyword-only
    blocked = np.zeros((6, 6), bool)
    blocked[2, 2] = True
    hpa = HPAStar(OccupancyGrid(blocked), cluster_size=3)
    with pytest.raises(InvalidQueryError, match="start .* blocked"):
        hpa.query((2.5, 2.5), (0.5, 0.5))
    with pytest.raises(InvalidQueryError, match="goal .* outside"):
        hpa.query((0.5, 0.5), (0.5, -1.0))
    with pytest.raises(InvalidQueryError, match="max_expansions"):
        hpa.query((0.5, 0.5), (1.5, 0.5), max_expansions=0)
    with pytest.raises(InvalidQueryError, match="outside the grid"):
        hpa.update_cells([(6, 0)], blocked=True)
    with pytest.raises(InvalidQueryError, match="integer cells"):
        hpa.update_cells([(0.5, 1)], blocked=True)
    with pytest.raises(InvalidOptionError, match="blocked"):
        hpa.update_cells([(0, 0)], blocked="yes")
    assert not hpa.grid.blocked[0, 0]  # a rejected edit changes nothing


def test_registry_flags_and_build_stats():
    assert PLANNERS["hpa_star"] is HPAStar
    assert HPAStar.optimal is False and HPAStar.any_angle is False
    assert HPAStar.incremental is False and ">>>" in HPAStar.__doc__
    hpa = HPAStar(OccupancyGrid(np.zeros((30, 30), bool)), cluster_size=10)
    stats = hpa.build_stats
    assert stats.nodes == hpa.abstract_graph().number_of_nodes()
    assert stats.edges == hpa.abstract_graph().number_of_edges()
    assert stats.extra["clusters"] == 9 and len(hpa.cluster_bounds()) == 9
    assert stats.extra["bytes"] > 0 and stats.extra["intra_edges"] > 0
    assert "cluster_size=10" in repr(hpa) and "smooth=True" in repr(hpa)
    assert "levels=2" in repr(hpa) and hpa.levels == 2
    assert stats.extra["upper_levels"][0]["clusters"] == 1


# -- the Moving AI optima ------------------------------------------------------------------


def check_cells_vectorised(blocked: np.ndarray, cells: np.ndarray) -> float:
    """The step cost of a cell path that must be 8-connected without corner cutting."""
    d = np.diff(cells, axis=0)
    assert (np.abs(d).max(axis=1) == 1).all()
    assert not blocked[cells[:, 0], cells[:, 1]].any()
    diag = (d[:, 0] != 0) & (d[:, 1] != 0)
    a, dd = cells[:-1][diag], d[diag]
    assert not blocked[a[:, 0] + dd[:, 0], a[:, 1]].any()
    assert not blocked[a[:, 0], a[:, 1] + dd[:, 1]].any()
    return float(len(d) + diag.sum() * (SQRT2 - 1))


@requires_benchmarks
@pytest.mark.parametrize("name", ["arena", "room-32-32-4", "random-32-32-10",
                                  "random-64-64-10"])
def test_small_movingai_maps_every_scenario(name):
    grid = load_grid(name)
    # Clusters of 10 (the paper's, the default) explicitly: larger ones would cover a
    # 32 x 32 map with one cluster and test nothing of the hierarchy.
    hpa = HPAStar(grid, cluster_size=10)
    astar = AStar(grid)
    per = detour_per_crossing(hpa.cluster_size, (8, False))
    ratios = []
    for s in load_scenarios(name):
        want = s.optimal_length
        res = hpa.query(s.start_point, s.goal_point)
        assert res.ok
        steps = check_cells_vectorised(grid.blocked, res.cells)
        assert abs(steps - res.cost) <= 1e-9 * max(1.0, steps)
        assert res.cost >= want - tolerance(name, want)
        x = crossings(astar.query(s.start_point, s.goal_point).cells, hpa.cluster_size)
        assert res.stats.extra["unsmoothed_cost"] <= want + x * per + tolerance(name, want)
        if want > 0:
            ratios.append(res.cost / want)
    # Measured: mean 1.0000 to 1.0099, so a change in the method shows.
    assert np.mean(ratios) <= 1.02


#: The 512 x 512 maps, with bounds on the mean and worst ratio to the optimum after
#: smoothing on the long scenarios below, per setting: the default (the paper's clusters of
#: 10, two levels), clusters of 32 (two levels) and one level of clusters of 48. Where the
#: setting meets the issue's target (1 % on average) the mean bound is the target, else the
#: measured value plus a margin; the worst is the measured one plus a margin. Measured,
#: default: mean 1.0163 and worst 1.0216 on random512-10-0, 1.0085 and 1.0130 on 8room_000;
#: clusters of 32: 1.0066 and 1.0100 on random512-10-0, 1.0 on the other three; clusters of
#: 48: 1.0052 and 1.0083 on random512-10-0, 1.0002 and 1.0018 on AR0011SR, 1.0 on the other
#: two.
LARGE = {
    ("random512-10-0", "default"): (1.02, 1.025), ("maze512-1-0", "default"): (1.001, 1.001),
    ("8room_000", "default"): (1.01, 1.015), ("AR0011SR", "default"): (1.01, 1.01),
    ("random512-10-0", "c32"): (1.01, 1.015), ("maze512-1-0", "c32"): (1.001, 1.001),
    ("8room_000", "c32"): (1.01, 1.005), ("AR0011SR", "c32"): (1.01, 1.005),
    ("random512-10-0", "c48"): (1.01, 1.012), ("maze512-1-0", "c48"): (1.001, 1.001),
    ("8room_000", "c48"): (1.001, 1.001), ("AR0011SR", "c48"): (1.01, 1.005),
}
SETTINGS = {"default": {}, "c32": {"cluster_size": 32},
            "c48": {"cluster_size": 48, "levels": 1}}


@requires_benchmarks
@pytest.mark.parametrize(("name", "setting"), sorted(LARGE))
def test_long_scenarios_of_the_512_maps(name, setting):
    grid = load_grid(name)
    scens = load_scenarios(name)
    top = max(s.bucket for s in scens)
    longs = [s for s in scens if s.bucket >= top - 9]
    pick = np.random.default_rng(sum(map(ord, name))).choice(len(longs), 12, replace=False)
    hpa = HPAStar(grid, **SETTINGS[setting])
    ratios, raw = [], []
    for i in sorted(pick):
        s = longs[i]
        want = s.optimal_length
        res = hpa.query(s.start_point, s.goal_point)
        assert res.ok
        steps = check_cells_vectorised(grid.blocked, res.cells)
        assert abs(steps - res.cost) <= 1e-9 * steps
        assert res.cost >= want - tolerance(name, want)
        ratios.append(res.cost / want)
        raw.append(res.stats.extra["unsmoothed_cost"] / want)
    mean_bound, worst_bound = LARGE[name, setting]
    assert np.mean(ratios) <= mean_bound and max(ratios) <= worst_bound
    assert all(r >= q - 1e-12 for r, q in zip(raw, ratios, strict=True))
