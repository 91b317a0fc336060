"""JPS+ and goal bounding against oracles they share no code with.

* Costs: A* (``gridbridge.AStar``) and ``scipy.sparse.csgraph`` on the grid graph built
  from the movement rule with numpy slices (``helpers.oracles``), on many random grids,
  hand-made corner cases, open grids full of equal-cost ties, and crops of Moving AI maps;
  with and without goal bounding.
* Paths: every step an allowed move (``helpers.oracles.step_allowed_oracle``), summing to
  the cost, from the exact start to the exact goal, and the same interpolation between
  jump points as :class:`~gridbridge.JPS`.
* Tables: the jump distances against a plain walk over the blocked array with the
  forced-neighbour rule written out; the bounding boxes against all-pairs csgraph
  distances (a box only holds cells that some optimal path with that first move reaches,
  and every reachable cell lies in a box).
* Moving AI: every scenario of the small maps (with goal bounding too) and of arena2 and
  Berlin_1_256, a seeded sample on the larger maps; skipped without the data.
"""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from helpers.benchdata import (
    LARGE_MAPS,
    SMALL_MAPS,
    load_grid,
    load_scenarios,
    requires_benchmarks,
    tolerance,
)
from helpers.grids import (
    CORRIDOR,
    DOUBLE_CORNER,
    WALL_WITH_GAP,
    grid_from,
    perfect_maze,
)
from helpers.oracles import grid_graph, oracle_field, step_allowed_oracle
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

from gridbridge import JPS, PLANNERS, AStar, OccupancyGrid
from gridbridge.planners.jps import interpolate_jumps
from gridbridge.planners.jps_plus import DEFAULT_MAX_BOUNDING_CELLS, JPSPlus
from polyplan import InvalidOptionError, InvalidQueryError, PolyplanError, Status, path_length

TOL = 1e-9
SQRT2 = math.sqrt(2.0)
RULE = (8, False)

#: (row, col) steps of the 8 directions, in MovementRule.steps() order.
STEPS = ((0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (1, -1), (-1, -1), (-1, 1))


def world(cell) -> tuple[float, float]:
    """The centre of a cell of a grid with resolution 1 and origin (0, 0)."""
    return (cell[1] + 0.5, cell[0] + 0.5)


def random_grid(seed: int, *, low: int = 2, high: int = 40) -> OccupancyGrid:
    rng = np.random.default_rng(seed)
    rows, cols = (int(v) for v in rng.integers(low, high, size=2))
    return OccupancyGrid(rng.random((rows, cols)) < rng.choice([0.0, 0.05, 0.2, 0.3, 0.4]))


def free_pairs(grid: OccupancyGrid, k: int, seed: int) -> list[tuple[tuple, tuple]]:
    """``k`` seeded pairs of free cells (unreachable ones included), plus start == goal."""
    free = np.argwhere(grid.free)
    if len(free) == 0:
        return []
    rng = np.random.default_rng(seed)
    out = [(tuple(free[0]), tuple(free[-1])), (tuple(free[0]), tuple(free[0]))]
    for _ in range(k):
        a, b = rng.integers(len(free), size=2)
        out.append((tuple(free[a]), tuple(free[b])))
    return [(tuple(map(int, a)), tuple(map(int, b))) for a, b in out]


def cells_ok(blocked: np.ndarray, cells: np.ndarray) -> tuple[bool, float]:
    """Vectorised path check: unit steps between free cells, no diagonal past a blocked
    cell; and the summed step cost (for the long paths of the Moving AI maps and the
    all-pairs checks)."""
    d = np.diff(cells, axis=0)
    if len(d) == 0:
        return bool(~blocked[tuple(cells[0])]), 0.0
    unit = bool((np.abs(d).max(axis=1) == 1).all())
    free = not blocked[cells[:, 0], cells[:, 1]].any()
    diag = (d[:, 0] != 0) & (d[:, 1] != 0)
    a, dd = cells[:-1][diag], d[diag]
    corners = not (blocked[a[:, 0] + dd[:, 0], a[:, 1]].any()
                   or blocked[a[:, 0], a[:, 1] + dd[:, 1]].any())
    return unit and free and corners, float(len(d) + diag.sum() * (SQRT2 - 1))


def assert_valid(res, grid: OccupancyGrid, start, goal, *, quick: bool = False) -> None:
    """Allowed steps from the start cell to the goal cell summing to the cost, the world
    path from the exact start to the exact goal, and JPS's cells between the jump points.
    ``quick`` checks the steps with :func:`cells_ok` instead of step by step."""
    assert res.status is Status.SOLVED, res.status
    cells = res.cells
    assert tuple(cells[0]) == tuple(start) and tuple(cells[-1]) == tuple(goal)
    if quick:
        ok, steps = cells_ok(grid.blocked, cells)
        assert ok, cells.tolist()
    else:
        steps = 0.0
        for a, b in zip(cells[:-1], cells[1:]):
            assert step_allowed_oracle(grid.blocked, a, b, RULE), (a.tolist(), b.tolist())
            steps += SQRT2 if (a != b).all() else 1.0
    assert abs(steps * grid.resolution - res.cost) <= TOL * max(1.0, res.cost)
    np.testing.assert_array_equal(res.path[0], grid.cell_to_world(start))
    np.testing.assert_array_equal(res.path[-1], grid.cell_to_world(goal))
    assert abs(res.length - path_length(res.path)) <= TOL * max(1.0, res.length)
    jumps = res.stats.extra["jump_points"]
    np.testing.assert_array_equal(interpolate_jumps(jumps), cells)
    assert res.stats.expansions == len(res.visited)


def check_against_oracles(grid: OccupancyGrid, planners, pairs) -> None:
    """Each planner's answer to each pair against csgraph's cost and A*'s."""
    astar = AStar(grid)
    fields: dict[tuple, np.ndarray] = {}
    for s, g in pairs:
        if g not in fields:
            fields[g] = oracle_field(grid.blocked, RULE, g)
        want = fields[g][s]
        ref = astar.query(world(s), world(g))
        assert (ref.status is Status.SOLVED) == math.isfinite(want)
        if math.isfinite(want):
            assert abs(ref.cost - want) <= TOL * max(1.0, want)
        for p in planners:
            res = p.query(world(s), world(g))
            if not math.isfinite(want):
                assert res.status is Status.NO_PATH, (p, s, g)
                assert res.cells.shape == (0, 2) and math.isinf(res.cost)
                continue
            assert_valid(res, grid, s, g)
            assert abs(res.cost - want) <= TOL * max(1.0, want), (p, s, g, res.cost, want)


def check_every_pair(grid: OccupancyGrid, planners, *, most: int = 2000) -> None:
    """Each planner between every two free cells (a seeded sample of ``most`` pairs when
    there are more) against csgraph's all-pairs costs."""
    cols = grid.shape[1]
    dist = csgraph_dijkstra(grid_graph(grid.blocked), directed=True)
    free = [tuple(map(int, c)) for c in np.argwhere(grid.free)]
    pairs = [(a, b) for a in free for b in free]
    if len(pairs) > most:
        keep = np.random.default_rng(len(pairs)).choice(len(pairs), most, replace=False)
        pairs = [pairs[i] for i in np.sort(keep)]
    for s, g in pairs:
        want = dist[s[0] * cols + s[1], g[0] * cols + g[1]]
        for p in planners:
            res = p.query(world(s), world(g))
            if not math.isfinite(want):
                assert res.status is Status.NO_PATH, (p, s, g)
                continue
            assert_valid(res, grid, s, g, quick=True)
            assert abs(res.cost - want) <= TOL * max(1.0, want), (p, s, g, res.cost, want)


# -- costs on grids -------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(60))
def test_cost_equals_astar_and_csgraph_on_random_grids(seed):
    grid = random_grid(2000 + seed)
    planners = [JPSPlus(grid), JPSPlus(grid, goal_bounding=True)]
    check_against_oracles(grid, planners, free_pairs(grid, 30, seed))


HANDMADE = {
    "one_cell_wall_with_gap": WALL_WITH_GAP,
    "one_cell_corridor": CORRIDOR,
    "double_corner": DOUBLE_CORNER,
    "goal_enclosed": """
        .....
        ..#..
        .#.#.
        ..#..
        .....
    """,
    "pillars": """
        ..........
        .#..#..#..
        ..........
        ....#.....
        .#......#.
        ..........
    """,
    "one_row": "....#...",
    "one_column": ".\n.\n#\n.\n.\n.",
    "one_by_one": ".",
}


@pytest.mark.parametrize("name", sorted(HANDMADE))
def test_every_pair_on_handmade_grids(name):
    grid = grid_from(HANDMADE[name])
    check_every_pair(grid, [JPSPlus(grid), JPSPlus(grid, goal_bounding=True)], most=800)


@pytest.mark.parametrize("blocked_cells", [(), ((3, 4),), ((2, 3), (5, 6), (6, 2)),
                                           ((3, 1), (3, 2), (3, 3), (3, 4)),
                                           ((2, 2), (3, 3), (4, 4))],
                         ids=["empty", "one", "three", "wall", "diagonal"])
def test_every_pair_on_open_grids_full_of_ties(blocked_cells):
    # Open ground has many equally short paths with different first moves: the cases where
    # goal bounding must keep every optimal first move, whichever tie the query breaks
    # (with only the first move found per cell, some of these pairs come out too long).
    blocked = np.zeros((7, 8), bool)
    for cell in blocked_cells:
        blocked[cell] = True
    grid = OccupancyGrid(blocked)
    check_every_pair(grid, [JPSPlus(grid, goal_bounding=True)])


@requires_benchmarks
@pytest.mark.parametrize("name,corner", [("Berlin_1_256", (100, 60)), ("AR0011SR", (200, 150)),
                                         ("8room_000", (40, 40)), ("maze512-1-0", (0, 0))])
def test_goal_bounding_on_crops_of_moving_ai_maps(name, corner):
    r, c = corner
    grid = OccupancyGrid(load_grid(name).blocked[r:r + 48, c:c + 48].copy())
    check_against_oracles(grid, [JPSPlus(grid, goal_bounding=True)],
                          free_pairs(grid, 150, seed=len(name)))


@pytest.mark.parametrize("seed", range(6))
def test_every_pair_in_corridor_mazes_with_loops(seed):
    # Turns and dead ends of corridors are expanded as soon as a jump reaches them, and stay
    # open: through a loop a turn is often reached again more cheaply, from its other side.
    grid = OccupancyGrid(perfect_maze(7, seed, loops=(0.0, 0.15, 0.4)[seed % 3]))
    check_every_pair(grid, [JPSPlus(grid), JPSPlus(grid, goal_bounding=True)], most=1500)


def test_query_records_carry_the_jump_rows():
    grid = random_grid(17, low=10, high=20)
    p = JPSPlus(grid)
    p.query(*(world(c) for c in free_pairs(grid, 1, seed=0)[0]))
    records = p._scratch[0].nodes
    np.testing.assert_array_equal(records["jump"], p.jump_distances.reshape(-1, 8))


# -- tables ---------------------------------------------------------------------------------


def _allowed(blocked, r, c, dr, dc) -> bool:
    return step_allowed_oracle(blocked, (r, c), (r + dr, c + dc), RULE)


def _straight_jump_point(blocked, r, c, dr, dc) -> bool:
    """Entered moving (dr, dc): a side cell is reachable from here but not from behind."""
    for sr, sc in ((dc, dr), (-dc, -dr)):
        if _allowed(blocked, r, c, sr, sc) and not _allowed(blocked, r - dr, c - dc, sr, sc):
            return True
    return False


def _walk(blocked, r, c, dr, dc) -> int:
    """The signed jump distance from (r, c) in direction (dr, dc), by walking."""
    steps = 0
    while _allowed(blocked, r, c, dr, dc):
        r, c = r + dr, c + dc
        steps += 1
        if dr and dc:
            if _walk(blocked, r, c, dr, 0) > 0 or _walk(blocked, r, c, 0, dc) > 0:
                return steps
        elif _straight_jump_point(blocked, r, c, dr, dc):
            return steps
    return -steps


@pytest.mark.parametrize("seed", range(6))
def test_jump_distances_equal_a_walk_over_the_grid(seed):
    grid = random_grid(50 + seed, low=5, high=18)
    table = JPSPlus(grid).jump_distances
    assert table.shape == (*grid.shape, 8)
    for r, c in np.argwhere(grid.free):
        got = [int(v) for v in table[r, c]]
        want = [_walk(grid.blocked, int(r), int(c), dr, dc) for dr, dc in STEPS]
        assert got == want, (r, c)
    assert not table[grid.blocked].any()


@pytest.mark.parametrize("seed", range(8))
def test_bounding_boxes_against_all_pairs_distances(seed):
    grid = random_grid(300 + seed, low=4, high=16)
    boxes = JPSPlus(grid, goal_bounding=True).bounding_boxes
    rows, cols = grid.shape
    dist = csgraph_dijkstra(grid_graph(grid.blocked), directed=True)
    for u in np.flatnonzero(~grid.blocked.ravel()):
        ur, uc = divmod(int(u), cols)
        reach = np.isfinite(dist[u])
        reach[u] = False
        covered = np.zeros(rows * cols, bool)
        for k, (dr, dc) in enumerate(STEPS):
            lo_r, hi_r, lo_c, hi_c = (int(v) for v in boxes[ur, uc, k])
            # A first move's box is empty exactly when the move is not allowed (an allowed
            # step is the one shortest path to its neighbour).
            assert (lo_r > hi_r) == (not _allowed(grid.blocked, ur, uc, dr, dc)), (ur, uc, k)
            if lo_r > hi_r:
                continue
            # The box lies inside the box of every cell that some optimal path starting
            # with this move reaches (csgraph: d(u, t) = cost(k) + d(u + k, t)).
            v = (ur + dr) * cols + uc + dc
            cost = SQRT2 if dr and dc else 1.0
            with np.errstate(invalid="ignore"):  # inf - inf where neither reaches
                through = reach & (np.abs(dist[u] - cost - dist[v]) <= 1e-9)
            tr, tc = np.divmod(np.flatnonzero(through), cols)
            assert tr.min() <= lo_r <= hi_r <= tr.max() and tc.min() <= lo_c <= hi_c <= tc.max()
            inside = np.zeros((rows, cols), bool)
            inside[lo_r:hi_r + 1, lo_c:hi_c + 1] = True
            covered |= inside.ravel()
        assert covered[reach].all(), (ur, uc)  # every reachable cell has a first move
    assert (boxes[grid.blocked][..., 0] > boxes[grid.blocked][..., 1]).all()


def test_goal_bounding_prunes_and_expands_fewer_nodes():
    rng = np.random.default_rng(11)
    blocked = rng.random((60, 60)) < 0.25
    grid = OccupancyGrid(blocked)
    plain, bounded = JPSPlus(grid), JPSPlus(grid, goal_bounding=True)
    fewer = pruned = total_plain = total_bounded = 0
    for s, g in free_pairs(grid, 60, seed=2):
        a, b = plain.query(world(s), world(g)), bounded.query(world(s), world(g))
        assert a.status is b.status
        if a.ok:
            assert abs(a.cost - b.cost) <= TOL * max(1.0, a.cost)
            total_plain += a.stats.expansions
            total_bounded += b.stats.expansions
            fewer += b.stats.expansions < a.stats.expansions
            pruned += b.stats.extra["pruned"]
            assert "pruned" not in a.stats.extra
    assert pruned > 0 and fewer > 20 and total_bounded < 0.5 * total_plain


def test_jps_plus_expands_jump_points_as_jps_does():
    rng = np.random.default_rng(5)
    grid = OccupancyGrid(rng.random((50, 70)) < 0.2)
    astar, jps, plus = AStar(grid), JPS(grid), JPSPlus(grid)
    n_astar = n_jps = n_plus = 0
    for s, g in free_pairs(grid, 40, seed=9):
        a, b = jps.query(world(s), world(g)), plus.query(world(s), world(g))
        assert a.status is b.status
        if a.ok:
            assert abs(a.cost - b.cost) <= TOL * max(1.0, a.cost)
            n_astar += astar.query(world(s), world(g)).stats.expansions
            n_jps += a.stats.expansions
            n_plus += b.stats.expansions
    # The same jump points, give or take the nodes where a diagonal stops in the goal's
    # row or column and ties broken in another order: far fewer expansions than A*.
    assert 0.7 * n_jps <= n_plus <= 1.3 * n_jps and n_plus < 0.5 * n_astar


def test_docstring_example_and_build_stats():
    grid = grid_from("""
        .....
        .###.
        ..#..
    """)
    res = JPSPlus(grid).query((0.5, 2.5), (3.5, 2.5))
    assert res.cost == 9.0
    assert res.stats.extra["jump_points"].tolist() == [[2, 0], [0, 0], [0, 4], [2, 4], [2, 3]]
    plain = JPSPlus(grid).build_stats.extra
    assert plain["goal_bounding"] is False and "bounding_s" not in plain
    assert plain["jump_table_bytes_per_cell"] == 16 and plain["bytes_per_cell"] == 56
    bounded = JPSPlus(grid, goal_bounding=True)
    extra = bounded.build_stats.extra
    assert extra["bounding_searches"] == int(grid.free.sum()) == 11
    assert extra["bounding_bytes_per_cell"] == 64 and extra["bytes_per_cell"] == 120
    assert extra["bounding_s"] >= 0 and bounded.build_stats.time_s >= extra["bounding_s"]
    assert JPSPlus(grid).bounding_boxes is None
    assert "goal_bounding=True" in repr(bounded)


# -- results: no path, budgets, start == goal, repeated and concurrent queries ---------------


@pytest.mark.parametrize("bounded", [False, True])
def test_sealed_goals_are_no_path(bounded):
    grid = grid_from(HANDMADE["goal_enclosed"])
    p = JPSPlus(grid, goal_bounding=bounded)
    for s, g in [((0, 0), (2, 2)), ((2, 2), (4, 4))]:
        res = p.query(world(s), world(g))
        assert res.status is Status.NO_PATH
        assert res.path.shape == (0, 2) and math.isinf(res.length) and math.isinf(res.cost)
        assert res.stats.expansions == len(res.visited) >= 1
    two = OccupancyGrid(np.array([[0, 1], [1, 0]], bool))
    assert JPSPlus(two, goal_bounding=bounded).query((0.5, 0.5), (1.5, 1.5)).status \
        is Status.NO_PATH


@pytest.mark.parametrize("bounded", [False, True])
def test_start_equals_goal(bounded):
    grid = OccupancyGrid(np.zeros((1, 1), bool))
    res = JPSPlus(grid, goal_bounding=bounded).query((0.5, 0.5), (0.5, 0.5))
    assert res.ok and res.cost == 0.0 and res.length == 0.0
    assert res.cells.tolist() == [[0, 0]] and res.path.shape == (2, 2)
    res = JPSPlus(grid, goal_bounding=bounded).query((0.2, 0.3), (0.9, 0.6))
    assert res.ok and res.cost == 0.0
    np.testing.assert_array_equal(res.path[[0, -1]], [[0.2, 0.3], [0.9, 0.6]])
    big = random_grid(7, low=20, high=21)
    cell = tuple(np.argwhere(big.free)[5])
    res = JPSPlus(big, goal_bounding=bounded).query(world(cell), world(cell))
    assert res.ok and res.cost == 0.0 and len(res.path) == 2 and len(res.cells) == 1


def test_budget_and_repeated_queries_give_the_same_answers():
    rng = np.random.default_rng(3)
    grid = OccupancyGrid(rng.random((40, 40)) < 0.3)
    p = JPSPlus(grid)
    pairs = [pair for pair in free_pairs(grid, 30, seed=4)]
    first = [p.query(world(s), world(g)) for s, g in pairs]
    for (s, g), res in zip(pairs, first):
        cut = p.query(world(s), world(g), max_expansions=1)
        if res.stats.expansions > 1:
            assert cut.status is Status.BUDGET_EXHAUSTED and cut.stats.expansions == 1
        again = p.query(world(s), world(g))
        assert again.status is res.status and again.cost == res.cost
        np.testing.assert_array_equal(again.cells, res.cells)
    # The per-cell state is reused with a stamp per query; when the stamps wrap, it is
    # cleared and the answers stay the same.
    p._scratch[0].epoch[0] = 2**25 - 2
    for (s, g), res in zip(pairs, first):
        again = p.query(world(s), world(g))
        assert again.status is res.status and again.cost == res.cost
    assert p._scratch[0].epoch[0] < 100


def test_concurrent_queries_on_a_shared_planner():
    rng = np.random.default_rng(8)
    grid = OccupancyGrid(rng.random((64, 64)) < 0.25)
    p = JPSPlus(grid, goal_bounding=True)
    pairs = free_pairs(grid, 40, seed=1)
    want = [p.query(world(s), world(g)).cost for s, g in pairs]
    got: dict[int, list[float]] = {}

    def work(i: int) -> None:
        got[i] = [p.query(world(s), world(g)).cost for s, g in pairs]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(got[i] == want for i in range(6))


def test_world_placement_scales_the_cost():
    grid = OccupancyGrid(np.array([[0, 0, 0, 1], [1, 1, 0, 0], [0, 0, 0, 0]], bool),
                         resolution=0.5, origin=(-3.0, 2.0))
    start, goal = (-2.9, 2.1), (-1.05, 3.4)  # cells (0, 0) and (2, 3)
    expect = oracle_field(grid.blocked, RULE, (2, 3))[0, 0] * 0.5
    for bounded in (False, True):
        res = JPSPlus(grid, goal_bounding=bounded).query(start, goal)
        assert res.ok and abs(res.cost - expect) <= TOL
        np.testing.assert_array_equal(res.path[[0, -1]], [start, goal])


# -- typed errors and the registry ----------------------------------------------------------


def test_registered_and_flagged_optimal():
    assert PLANNERS["jps_plus"] is JPSPlus
    assert JPSPlus.optimal and not JPSPlus.any_angle and not JPSPlus.incremental


@pytest.mark.parametrize("options,words", [
    ({"connectivity": 4}, ["connectivity", "8", "AStar"]),
    ({"corner_cutting": True}, ["corner_cutting", "False"]),
    ({"goal_bounding": "yes"}, ["goal_bounding", "True or False", "'yes'"]),
    ({"goal_bounding": 1}, ["goal_bounding", "True or False"]),
    ({"max_bounding_cells": 0}, ["max_bounding_cells", ">= 1"]),
    ({"max_bounding_cells": 2.5}, ["max_bounding_cells", "integer"]),
    ({"max_bounding_cells": True}, ["max_bounding_cells", "integer"]),
])
def test_bad_options_are_typed_errors(options, words):
    grid = OccupancyGrid(np.zeros((3, 3), bool))
    with pytest.raises(InvalidOptionError) as err:
        JPSPlus(grid, **options)
    for w in words:
        assert w in str(err.value)


def test_goal_bounding_refuses_large_maps_unless_the_limit_is_raised():
    assert DEFAULT_MAX_BOUNDING_CELLS == 256 * 256
    blocked = np.zeros((257, 256), bool)
    blocked[0, :5] = True  # 65,787 free cells, over the default limit
    big = OccupancyGrid(blocked)
    with pytest.raises(InvalidOptionError) as err:
        JPSPlus(big, goal_bounding=True)
    msg = str(err.value)
    for w in ("goal_bounding", "65787 free cells", "257 x 256", "max_bounding_cells=65536",
              "max_bounding_cells=65787"):
        assert w in msg, msg
    JPSPlus(big)  # without goal bounding any size is fine
    small = OccupancyGrid(np.zeros((6, 6), bool))
    with pytest.raises(InvalidOptionError, match="36 free cells"):
        JPSPlus(small, goal_bounding=True, max_bounding_cells=35)
    assert JPSPlus(small, goal_bounding=True, max_bounding_cells=36).query(
        (0.5, 0.5), (5.5, 3.5)).ok


def test_bad_grid_and_bad_queries_are_typed_errors():
    with pytest.raises(InvalidOptionError, match="OccupancyGrid"):
        JPSPlus(np.zeros((3, 3), bool))
    grid = grid_from("""
        ..#
        ...
    """)
    p = JPSPlus(grid, goal_bounding=True)
    with pytest.raises(InvalidQueryError, match="blocked"):
        p.query((0.5, 0.5), (2.5, 0.5))
    with pytest.raises(InvalidQueryError, match="outside"):
        p.query((-1.0, 0.5), (0.5, 0.5))
    with pytest.raises(InvalidQueryError, match="finite"):
        p.query((math.nan, 0.5), (0.5, 0.5))
    with pytest.raises(InvalidQueryError, match="max_expansions"):
        p.query((0.5, 0.5), (1.5, 1.5), max_expansions=0)


WRONG = st.one_of(st.none(), st.booleans(), st.text(max_size=4),
                  st.sampled_from([math.nan, math.inf, -1, 0, 0.5, 2**70, -(2**70), 3]),
                  st.just([]), st.just((1, 2)), st.just(object()), st.just(np.zeros(2)))


@pytest.mark.parametrize("argument", ["goal_bounding", "max_bounding_cells", "connectivity",
                                      "corner_cutting", "start", "max_expansions"])
@settings(max_examples=30, deadline=None)
@given(value=WRONG)
def test_wrong_input_raises_only_typed_errors(argument, value):
    grid = OccupancyGrid(np.zeros((6, 8), bool))
    try:
        if argument == "start":
            JPSPlus(grid, goal_bounding=True).query(value, (7.5, 5.5))
        elif argument == "max_expansions":
            JPSPlus(grid).query((0.5, 0.5), (7.5, 5.5), max_expansions=value)
        elif argument == "max_bounding_cells":
            JPSPlus(grid, goal_bounding=True, max_bounding_cells=value)
        else:
            JPSPlus(grid, **{argument: value})
    except PolyplanError as exc:
        assert str(exc)


# -- Moving AI scenarios --------------------------------------------------------------------

#: Maps whose every scenario is checked (the small ones also with goal bounding).
EVERY = [*SMALL_MAPS, "arena2", "Berlin_1_256"]
SAMPLED = [m for m in LARGE_MAPS if m not in EVERY]
#: Scenarios per sampled map.
N_SAMPLE = 150


def _seed(name: str) -> int:
    return sum((i + 1) * ord(ch) for i, ch in enumerate(name))


def scenarios(name: str) -> tuple:
    scens = load_scenarios(name)
    if name in EVERY:
        return scens
    rng = np.random.default_rng(_seed(name))
    pick = np.sort(rng.choice(len(scens), size=min(N_SAMPLE, len(scens)), replace=False))
    return tuple(scens[i] for i in pick)


def check_scenarios(name: str, planner) -> None:
    blocked = planner.grid.blocked
    scens = scenarios(name)
    bad = []
    for s in scens:
        res = planner.query(s.start_point, s.goal_point)
        want = s.optimal_length
        if not res.ok or abs(res.cost - want) > tolerance(name, want):
            bad.append((s.start_cell, s.goal_cell, res.status.value, res.cost, want))
            continue
        ok, steps = cells_ok(blocked, res.cells)
        if not ok or abs(steps - res.cost) > 1e-9 * max(1.0, steps):
            bad.append((s.start_cell, s.goal_cell, "invalid cell path", res.cost, steps))
    assert not bad, f"{len(bad)} of {len(scens)} scenarios of {name} wrong; first: {bad[:5]}"


@requires_benchmarks
@pytest.mark.parametrize("name", EVERY + SAMPLED)
def test_moving_ai_optimal_lengths(name):
    check_scenarios(name, JPSPlus(load_grid(name)))


@requires_benchmarks
@pytest.mark.parametrize("name", SMALL_MAPS)
def test_moving_ai_optimal_lengths_with_goal_bounding(name):
    check_scenarios(name, JPSPlus(load_grid(name), goal_bounding=True))
