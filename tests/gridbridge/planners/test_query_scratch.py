"""The per-query scratch of the compiled grid searches: reused, stamped, grown, per thread.

Every planner whose search keeps its per-cell arrays between queries (A*, Dijkstra, JPS, JPS+
with and without goal bounding, breadth- and depth-first search, Theta*, Lazy Theta*) must
answer a query on a planner that has answered others exactly as a fresh planner does:
the same status, cost, path, cells, visited cells and counters. The sequences mix solved,
unreachable, budget-limited and start == goal queries, so that a cell left open, closed or
with a parent by an earlier query would show. The optimal planners' costs are also checked
against ``scipy.sparse.csgraph`` on the grid graph (``helpers.oracles``), so that "the same
as a fresh planner" cannot hide a wrong answer given twice. Then: buffers that run out of
room mid-query (the search starts again on grown ones), generation stamps that wrap, the
shared kernels' fresh-array entry points, and queries from several threads at once on one
planner.
"""

from __future__ import annotations

import dataclasses
import math
import threading

import numpy as np
import pytest
from helpers.oracles import oracle_field

from gridbridge import (
    JPS,
    AStar,
    BreadthFirst,
    DepthFirst,
    Dijkstra,
    JPSPlus,
    LazyThetaStar,
    OccupancyGrid,
    ThetaStar,
)
from gridbridge.moves import H_OCTILE, H_ZERO, MovementRule, MoveTable
from gridbridge.planners.base import EPOCH_LIMIT, GROW_CODE, SearchScratch
from gridbridge.planners.best_first import best_first, best_first_into
from gridbridge.planners.uninformed import uninformed_search
from polyplan import Status

TOL = 1e-9
RULES = ((8, False), (8, True), (4, False))


def _jps_plus_bounded(grid, **rule):
    return JPSPlus(grid, goal_bounding=True, **rule)


#: (label, constructor, movement rules it supports, optimal).
PLANNERS = [
    ("astar", AStar, RULES, True),
    ("dijkstra", Dijkstra, RULES, True),
    ("jps", JPS, RULES[:1], True),
    ("jps_plus", JPSPlus, RULES[:1], True),
    ("jps_plus_bounded", _jps_plus_bounded, RULES[:1], True),
    ("bfs", BreadthFirst, RULES, False),
    ("dfs", DepthFirst, RULES, False),
    ("theta_star", ThetaStar, RULES, False),
    ("lazy_theta_star", LazyThetaStar, RULES, False),
]
CASES = [(label, make, rule, optimal) for label, make, rules, optimal in PLANNERS
         for rule in rules]
IDS = [f"{label}-{rule[0]}{'-cut' if rule[1] else ''}" for label, _, rule, _ in CASES]


def world(cell) -> tuple[float, float]:
    return (cell[1] + 0.5, cell[0] + 0.5)


def answer(res) -> tuple:
    """Everything a result says, in comparable form."""
    return (res.status, res.cost, res.length, res.path.tolist(), res.cells.tolist(),
            res.visited.tolist(), res.stats.expansions, res.stats.generated,
            sorted((k, np.asarray(v).tolist()) for k, v in res.stats.extra.items()))


def two_rooms(seed: int) -> OccupancyGrid:
    """A random grid cut in two by a full wall, so that some goals are unreachable."""
    rng = np.random.default_rng(seed)
    blocked = rng.random((30, 37)) < 0.25
    blocked[:, 20] = True
    return OccupancyGrid(blocked)


def query_mix(grid: OccupancyGrid, seed: int, k: int = 24) -> list[tuple]:
    """``(start cell, goal cell, budget)``: random pairs on both sides of the wall, start ==
    goal, and a few with a budget of a handful of expansions."""
    free = [tuple(map(int, c)) for c in np.argwhere(grid.free)]
    rng = np.random.default_rng(seed)
    out = []
    for i in range(k):
        a, b = (free[j] for j in rng.integers(len(free), size=2))
        out.append((a, b, 3 if i % 7 == 3 else None))
    out.append((free[0], free[0], None))
    out.append((free[0], free[-1], None))  # across the wall
    return out


def run(planner, queries) -> list[tuple]:
    return [answer(planner.query(world(s), world(g), max_expansions=b)) for s, g, b in queries]


@pytest.mark.parametrize("label,make,rule,optimal", CASES, ids=IDS)
def test_a_reused_planner_answers_like_a_fresh_one(label, make, rule, optimal):
    grid = two_rooms(1)
    queries = query_mix(grid, 2)
    kw = {"connectivity": rule[0], "corner_cutting": rule[1]}
    planner = make(grid, **kw)
    first = run(planner, queries)
    again = run(planner, queries[::-1])[::-1]
    fresh = [answer(make(grid, **kw).query(world(s), world(g), max_expansions=b))
             for s, g, b in queries]
    assert first == fresh
    assert again == fresh
    statuses = {a[0] for a in first}
    assert statuses == {Status.SOLVED, Status.NO_PATH, Status.BUDGET_EXHAUSTED}
    if optimal:
        for (s, g, b), a in zip(queries, first):
            want = oracle_field(grid.blocked, rule, g)[s]
            if b is None:
                if math.isfinite(want):
                    assert a[0] is Status.SOLVED and abs(a[1] - want) <= TOL * max(1.0, want)
                else:
                    assert a[0] is Status.NO_PATH


@pytest.mark.parametrize("label,make,rule,optimal", CASES, ids=IDS)
def test_results_are_the_public_type_and_survive_a_checked_rebuild(label, make, rule,
                                                                   optimal):
    grid = two_rooms(3)
    planner = make(grid, connectivity=rule[0], corner_cutting=rule[1])
    for s, g, b in query_mix(grid, 4, k=6):
        res = planner.query(world(s), world(g), max_expansions=b)
        # replace() runs __init__ and __post_init__ (the checks and copies the fast
        # construction skips): the rebuilt result must hold the same values.
        rebuilt = dataclasses.replace(res)
        assert type(rebuilt) is type(res)
        assert answer(rebuilt) == answer(res)
        for arr in (res.path, res.cells, res.visited):
            assert not arr.flags.writeable
            assert arr.dtype == (np.float64 if arr is res.path else np.int64)
            assert arr.ndim == 2 and arr.shape[1] == 2
        if res.ok:
            assert len(res.path) >= 2
            np.testing.assert_array_equal(res.path[0], world(s))
            np.testing.assert_array_equal(res.path[-1], world(g))


def _shrink(planner) -> None:
    """Give the planner's scratch buffers of the smallest sizes, so that queries overflow
    them."""
    scratch = planner._scratch.take()
    scratch.heap = np.empty((1, 3))
    scratch.stack = np.empty((1, 2) if isinstance(scratch, SearchScratch) else 1, np.int64)
    planner._scratch.give(scratch)


#: The cases whose search keeps an open list or a stack (breadth-first search's queue has a
#: place per cell and never fills).
GROWING = [(case, i) for case, i in zip(CASES, IDS) if case[0] != "bfs"]


@pytest.mark.parametrize("label,make,rule,optimal", [c for c, _ in GROWING],
                         ids=[i for _, i in GROWING])
def test_buffers_that_run_out_of_room_grow_and_the_answer_stays(label, make, rule, optimal):
    grid = OccupancyGrid(np.random.default_rng(5).random((48, 48)) < 0.2)
    queries = query_mix(grid, 6, k=10)
    kw = {"connectivity": rule[0], "corner_cutting": rule[1]}
    want = run(make(grid, **kw), queries)
    planner = make(grid, **kw)
    _shrink(planner)
    assert run(planner, queries) == want
    scratch = planner._scratch[0]
    assert len(scratch.heap) > 1 or len(scratch.stack) > 1


@pytest.mark.parametrize("label,make,rule,optimal", CASES, ids=IDS)
def test_wrapped_generation_stamps_clear_once(label, make, rule, optimal):
    grid = two_rooms(7)
    queries = query_mix(grid, 8, k=10)
    kw = {"connectivity": rule[0], "corner_cutting": rule[1]}
    planner = make(grid, **kw)
    want = run(planner, queries)
    scratch = planner._scratch[0]
    # JPS+ keeps its own node records and stamp layout, with its own limit.
    limit = EPOCH_LIMIT if isinstance(scratch, SearchScratch) else 2**25
    scratch.epoch[0] = limit - 3
    assert run(planner, queries) == want
    assert scratch.epoch[0] < len(queries) + 3


def test_a_full_heap_is_reported_not_overrun():
    grid = OccupancyGrid(np.zeros((20, 20), bool))
    m = MoveTable(grid.blocked, MovementRule())
    s = SearchScratch(len(m.masks))
    heap = np.empty((4, 3))
    code, _, _ = best_first_into(m.masks, m.cols, 0, 399, m.offsets, m.drs, m.dcs, m.costs,
                                 H_OCTILE, -1, s.g, s.parent, s.stamp, s.epoch, s.order, heap)
    assert code == GROW_CODE


def test_fresh_array_entry_points_match_the_oracles():
    # The kernels' old entry points (used by HPA*, the navigation agents and the lattices)
    # run the same search on arrays of their own.
    rng = np.random.default_rng(9)
    grid = OccupancyGrid(rng.random((70, 90)) < 0.3)
    m = MoveTable(grid.blocked, MovementRule())
    free = np.argwhere(grid.free)
    src = tuple(int(v) for v in free[len(free) // 2])
    code, g, parent, order, n_exp, _ = best_first(m.masks, m.cols, src[0] * m.cols + src[1],
                                                  -1, m.offsets, m.drs, m.dcs, m.costs,
                                                  H_ZERO, -1)
    want = oracle_field(grid.blocked, (8, False), src)
    np.testing.assert_allclose(g.reshape(grid.shape), want, rtol=1e-12, atol=0)
    assert n_exp == np.isfinite(want).sum()
    assert len(set(order[:n_exp].tolist())) == n_exp
    m4 = MoveTable(grid.blocked, MovementRule(connectivity=4))
    want4 = oracle_field(grid.blocked, (4, False), src)
    for dst in free[::97]:
        t = int(dst[0]) * m.cols + int(dst[1])
        code, parent, order, n_exp, _ = uninformed_search(m4.masks, m4.offsets,
                                                          src[0] * m.cols + src[1], t, False, -1)
        if not math.isfinite(want4[tuple(dst)]):
            assert code == Status.NO_PATH.code
            continue
        assert code == Status.SOLVED.code
        steps, u = 0, t
        while parent[u] >= 0:
            u, steps = parent[u], steps + 1
        assert u == src[0] * m.cols + src[1] and steps == want4[tuple(dst)]


@pytest.mark.parametrize("label,make,rule,optimal", CASES, ids=IDS)
def test_interleaved_queries_from_threads(label, make, rule, optimal):
    grid = two_rooms(11)
    queries = query_mix(grid, 12, k=30)
    planner = make(grid, connectivity=rule[0], corner_cutting=rule[1])
    want = run(planner, queries)
    got: dict[int, list] = {}
    barrier = threading.Barrier(6)

    def work(i: int) -> None:
        order = list(range(len(queries)))
        np.random.default_rng(i).shuffle(order)
        barrier.wait()
        out = {}
        for _ in range(3):
            for j in order:
                s, g, b = queries[j]
                out[j] = answer(planner.query(world(s), world(g), max_expansions=b))
        got[i] = [out[j] for j in range(len(queries))]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(got) == list(range(6))
    assert all(got[i] == want for i in range(6))
