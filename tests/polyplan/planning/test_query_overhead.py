"""The fast query path of the polygon planners: results built without re-checking, the
shared query-point checks, and the compiled pieces the cached-goal queries run on.

Oracles: a fresh planner's answer, ``dataclasses.replace`` (which runs every check of the
result again), the array route of the point check, ``NavMesh.locate``, scipy's Dijkstra and
the visibility graph.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.sparse as sp
from helpers.corpus import SMALL_MAPS, component_of, get_map, get_queries, get_vg
from scipy.sparse.csgraph import dijkstra

import polyplan
from polyplan.core.result import GROW_CODE, path_length
from polyplan.core.validation import as_xy
from polyplan.kernels.csr import best_first, search_capacity
from polyplan.kernels.paths import end_path
from polyplan.meshes.point_location import locate_point
from polyplan.planning.roadmap import RoadmapArrays, distances_from

# The planners whose queries this work changed, on maps that take them a moment to build.
FAST = ("goal_field", "mesh_refinement", "visibility_graph", "polyanya", "funnel")


def _same(a, b):
    assert a.status is b.status and a.planner == b.planner
    np.testing.assert_array_equal(a.path, b.path)
    assert a.length == b.length or (math.isinf(a.length) and math.isinf(b.length))


@pytest.mark.parametrize("name", FAST)
@pytest.mark.parametrize("map_name", ["one_hole", "u_room", "two_components"])
def test_a_second_query_equals_a_fresh_planners(name, map_name):
    pmap = get_map(map_name)
    cls = polyplan.PLANNERS[name]
    warm = cls(pmap)
    for s, t in get_queries(map_name):
        warm.query(s, t)
    for s, t in get_queries(map_name):
        _same(warm.query(s, t), cls(pmap).query(s, t))


@pytest.mark.parametrize("name", FAST)
def test_results_are_what_their_checks_would_make_them(name):
    pmap = get_map("u_room")
    planner = polyplan.PLANNERS[name](pmap)
    for s, t in get_queries("u_room"):
        for res in (planner.query(s, t), planner.query(s, t)):  # the goal's field built, cached
            again = dataclasses.replace(res)  # __post_init__: the frozen, checked result
            _same(res, again)
            assert not res.path.flags.writeable
            if res.ok:
                assert tuple(res.path[0]) == tuple(map(float, s))
                assert tuple(res.path[-1]) == tuple(map(float, t))
                assert res.length == pytest.approx(path_length(res.path), rel=1e-12)
            else:
                assert res.path.shape == (0, 2) and math.isinf(res.length)
            assert dataclasses.replace(res.stats) == res.stats


@pytest.mark.parametrize("name", FAST)
def test_unsolved_results_are_checked_results_too(name):
    pmap = get_map("two_components")
    pts = pmap.sample_free(8, seed=3)
    comp = component_of(pmap, pts)
    other = int(np.flatnonzero(comp != comp[0])[0])
    planner = polyplan.PLANNERS[name](pmap)
    for _ in range(2):
        res = planner.query(tuple(pts[0]), tuple(pts[other]))
        assert res.status is polyplan.Status.NO_PATH
        _same(res, dataclasses.replace(res))
        assert res.path.shape == (0, 2) and not res.path.flags.writeable


def test_budget_results_are_checked_results_too():
    pmap = get_map("random_20_4")
    gf = polyplan.GoalField(pmap)
    full = gf.query((1.0, 1.0), (99.0, 99.0))
    assert full.stats.expansions > 1
    res = gf.query((1.0, 1.0), (99.0, 99.0), max_expansions=full.stats.expansions - 1)
    assert res.status is polyplan.Status.BUDGET_EXHAUSTED
    _same(res, dataclasses.replace(res))


def _as_xy_by_arrays(point):
    try:
        p = np.asarray(point, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return None
    return p if p.shape == (2,) and np.isfinite(p).all() else None


@pytest.mark.parametrize("point", [
    (1, 2), (1.5, -2), [3, 4.25], (np.float64(1), 2), (True, 2), (np.float32(0.5), 1),
    np.array([1.0, 2.0]), np.array([1, 2]), ((1, 2),), (1, 2, 3), (math.inf, 0),
    (0, math.nan), "ab", None, (1, "a"), (), [1], np.array([[1.0], [2.0]]),
    np.array([np.nan, 1.0]),
])
def test_the_fast_point_check_agrees_with_the_array_route(point):
    ref = _as_xy_by_arrays(point)
    got = as_xy(point)
    if ref is None:
        assert got is None
    else:
        assert got.dtype == np.float64 and got.shape == (2,)
        np.testing.assert_array_equal(got, ref)


def test_ends_in_free_space_or_within_the_tolerance_are_taken():
    pmap = get_map("one_hole")
    vg = get_vg("one_hole")
    x0, y0, x1, y1 = pmap.obstacles[0].bounds
    just_out = (x0 - 0.5 * pmap.tolerance, 0.5 * (y0 + y1))  # on the hole's edge, to tol
    res = vg.query(just_out, (0.5, 0.5))
    assert res.ok and tuple(res.path[0]) == just_out
    with pytest.raises(polyplan.InvalidQueryError, match="^start .* lies inside obstacle"):
        vg.query((0.5 * (x0 + x1), 0.5 * (y0 + y1)), (0.5, 0.5))
    with pytest.raises(polyplan.InvalidQueryError, match="^goal must be a pair"):
        vg.query((0.5, 0.5), (1.0, math.nan))


@pytest.mark.parametrize("map_name", ["maze", "office"])
def test_long_detours_stay_exact(map_name):
    # Paths many times the straight distance: the goal field's candidate rounds grow often.
    pmap = polyplan.datasets.load(map_name)
    gf, vg = polyplan.GoalField(pmap), polyplan.VisibilityGraph(pmap)
    pts = pmap.sample_free(24, seed=5)
    for goal in pts[:2]:
        for s in pts[2:]:
            a, b = gf.query(tuple(s), tuple(goal)), vg.query(tuple(s), tuple(goal))
            assert a.status is b.status
            if b.ok:
                assert a.length == pytest.approx(b.length, rel=1e-9, abs=1e-12)


def test_locate_point_is_locate():
    for map_name in sorted(SMALL_MAPS)[:6]:
        pmap = get_map(map_name)
        mesh = polyplan.NavMesh.for_planner(pmap, None)
        loc = mesh.locator
        x0, y0, x1, y1 = pmap.bounds
        rng = np.random.default_rng(1)
        pts = np.concatenate([rng.uniform((x0 - 1, y0 - 1), (x1 + 1, y1 + 1), (300, 2)),
                              mesh.vertices,
                              0.5 * (mesh.vertices[mesh.cells[0][0]] + mesh.vertices[
                                  mesh.cells[0][1]])[None]])
        want = mesh.locate(pts)
        got = [locate_point(*loc, px, py) for px, py in pts.tolist()]
        assert got == want.tolist()


def test_end_path_follows_pred_and_drops_a_start_on_the_first_node():
    pos = np.array([[1.0, 0.0], [1.0, 2.0], [3.0, 2.0]])
    pred = np.array([1, 2, 3])  # 0 -> 1 -> 2 -> the goal (id 3)
    path, length = end_path(0.0, 0.0, pos, pred, 0, 3.0, 3.0)
    np.testing.assert_array_equal(path, [[0, 0], [1, 0], [1, 2], [3, 2], [3, 3]])
    assert length == pytest.approx(path_length(path))
    path, _ = end_path(1.0, 0.0, pos, pred, 0, 3.0, 3.0)  # the start is node 0 itself
    np.testing.assert_array_equal(path, [[1, 0], [1, 2], [3, 2], [3, 3]])
    path, length = end_path(0.5, 0.5, pos, pred, 3, 3.0, 3.0)  # the goal in sight
    np.testing.assert_array_equal(path, [[0.5, 0.5], [3, 3]])
    assert length == pytest.approx(math.hypot(2.5, 2.5))


def _random_graph(n, m, seed):
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, 10, (n, 2))
    e = rng.integers(0, n, (m, 2))
    e = e[e[:, 0] != e[:, 1]]
    e = np.unique(np.sort(e, axis=1), axis=0)
    return RoadmapArrays.from_edges(pos, e), e


def test_the_search_reruns_on_a_larger_open_list():
    base, e = _random_graph(300, 3000, 2)
    empty = RoadmapArrays(np.zeros(base.n + 1, np.int64), np.empty(0, np.int64), np.empty(0),
                          np.empty((0, 2)))
    *_, code = best_first(base, empty, 0, -1, False, -1, 2)
    assert code == GROW_CODE
    w = np.hypot(*(base.pos[e[:, 0]] - base.pos[e[:, 1]]).T)
    ref = dijkstra(sp.coo_matrix((w, (e[:, 0], e[:, 1])), shape=(base.n, base.n)).tocsr(),
                   directed=False, indices=0)
    np.testing.assert_allclose(distances_from(base, 0), ref, rtol=1e-12)
    g, _, _, _, code = best_first(base, empty, 0, -1, False, -1,
                                  search_capacity(base, empty) * 64)
    assert code != GROW_CODE
    np.testing.assert_allclose(g, ref, rtol=1e-12)
