"""The planner contract: every planner of the registry x every map of the small corpus.

Parametrised over ``polyplan.PLANNERS`` at collection time, so a newly registered planner is
held to the contract without touching this file. The capability flags decide what applies:

- every planner: valid paths (checked by shapely, not by polyplan), ``length`` equals the sum
  of the segment lengths, the reversed query has the same length, never shorter than the
  brute-force optimum, ``NO_PATH`` across components, queries leave the planner unchanged;
- ``optimal``: the length equals the visibility graph's and the brute-force oracle's to 1e-9;
- the planners of the mesh family (``polyplan.meshes``) also on queries whose ends lie on
  their mesh: on portals, on vertices, on the portals of the merged mesh;
- ``any_angle``: a goal in sight is reached by the straight segment;
- ``incremental``: may keep search state between calls, so only the answers (not the
  internal state) must repeat.

"Unchanged" is checked on the planner's whole state (:func:`helpers.state.snapshot`: every
attribute, recursively, but the per-goal cache).
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
from helpers.corpus import (
    MULTI_COMPONENT,
    SMALL_MAPS,
    component_of,
    get_map,
    get_mesh_queries,
    get_planner,
    get_queries,
    get_vg,
)
from helpers.messages import point_pattern
from helpers.oracles import oracle_length
from helpers.state import assert_same_state, snapshot

import polyplan
from polyplan import (
    BuildStats,
    InvalidOptionError,
    InvalidQueryError,
    NoPathError,
    PlanResult,
    Status,
)
from polyplan.testing import assert_path_valid, assert_same_length

PLANNER_NAMES = sorted(polyplan.PLANNERS)
MAP_NAMES = sorted(SMALL_MAPS)
RTOL = 1e-9

planners = pytest.mark.parametrize("planner_name", PLANNER_NAMES)
maps = pytest.mark.parametrize("map_name", MAP_NAMES)

#: The planners of the navigation-mesh family (``polyplan.meshes``): each runs on a mesh of
#: the map, exposed as ``planner.mesh``.
MESH_PLANNERS = [n for n in PLANNER_NAMES
                 if polyplan.PLANNERS[n].__module__.startswith("polyplan.meshes.")]


def flags(name: str) -> tuple[bool, bool, bool]:
    cls = polyplan.PLANNERS[name]
    return cls.optimal, cls.any_angle, cls.incremental


def test_registry_is_not_empty():
    assert "visibility_graph" in polyplan.PLANNERS
    assert polyplan.PLANNERS["visibility_graph"] is polyplan.VisibilityGraph


def test_shipped_maps_are_in_the_corpus():
    for name in ("office", "narrow_passage"):
        assert name in polyplan.datasets.names()
        assert f"shipped_{name}" in SMALL_MAPS


@planners
def test_planner_class_follows_the_protocol(planner_name):
    cls = polyplan.PLANNERS[planner_name]
    assert cls.name == planner_name
    for flag in ("optimal", "any_angle", "incremental"):
        assert isinstance(getattr(cls, flag), bool), flag
    planner = cls(get_map("one_hole"))
    assert isinstance(planner, polyplan.Planner)
    assert isinstance(planner.build_stats, BuildStats)


@planners
@maps
def test_queries_are_valid_and_as_short_as_the_oracle(planner_name, map_name):
    pmap = get_map(map_name)
    planner = get_planner(planner_name, map_name)
    vg = get_vg(map_name)
    optimal, any_angle, _ = flags(planner_name)
    queries = get_queries(map_name)
    assert len(queries) >= 6
    for s, t in queries:
        res = planner.query(s, t)
        assert isinstance(res, PlanResult)
        assert res.planner == planner_name
        assert_path_valid(pmap, res, s, t)
        assert res.path[0].tolist() == list(s) and res.path[-1].tolist() == list(t)
        assert res.length == pytest.approx(polyplan.path_length(res.path), rel=1e-12)
        back = planner.query(t, s)
        assert_path_valid(pmap, back, t, s)
        if type(planner).symmetric:
            assert_same_length(res, back, RTOL)
        best = oracle_length(pmap, s, t)
        assert math.isfinite(best)
        if optimal:
            assert_same_length(res, vg.query(s, t), RTOL)
            assert_same_length(res, best, RTOL)
        else:
            assert res.length >= best * (1 - RTOL), (s, t, res.length, best)
        straight = math.dist(s, t)
        assert res.length >= straight * (1 - 1e-12)
        if any_angle and pmap.segments_free(s, t)[0]:
            assert res.length == pytest.approx(straight, rel=RTOL, abs=1e-12)


def test_mesh_planners_are_found():
    assert {"polyanya", "funnel", "cell_decomposition"} <= set(MESH_PLANNERS)


@pytest.mark.parametrize("planner_name", MESH_PLANNERS)
@maps
def test_queries_from_mesh_portals_and_vertices(planner_name, map_name):
    # Starts and goals on the planner's own mesh: 37 % along its portals (an ulp to one side
    # of the portal, so point location puts them in one cell only), on its vertices, and on
    # the portals of the merged mesh (issue 11: Polyanya seeded only that one cell).
    pmap = get_map(map_name)
    planner = get_planner(planner_name, map_name)
    assert isinstance(planner.mesh, polyplan.NavMesh)
    optimal, _, _ = flags(planner_name)
    vg = get_vg(map_name)
    queries = get_mesh_queries(planner_name, map_name)
    assert len(queries) >= 12
    for s, t in queries:
        res = planner.query(s, t)
        assert_path_valid(pmap, res, s, t)
        best = vg.query(s, t)
        if optimal:
            assert_same_length(res, best, RTOL)
        else:
            assert res.length >= best.length * (1 - RTOL), (s, t, res.length, best.length)


@planners
@pytest.mark.parametrize("map_name", ["u_obstacle", "touching_vertex", "island",
                                      "random_12_2", "random_30_6"])
def test_query_does_not_mutate_the_planner(planner_name, map_name):
    pmap = get_map(map_name)
    planner = polyplan.PLANNERS[planner_name](pmap)
    _, _, incremental = flags(planner_name)
    before = snapshot(planner)
    graph = getattr(planner, "graph", None)
    queries = get_queries(map_name)[:8]
    first = [planner.query(s, t) for s, t in queries]
    second = [planner.query(s, t) for s, t in queries]
    for a, b in zip(first, second):
        assert a.status is b.status
        assert_same_length(a, b, 0.0)
        if not incremental:
            np.testing.assert_array_equal(a.path, b.path)
    if not incremental:
        assert_same_state(before, snapshot(planner))
    if graph is not None:
        assert planner.graph is graph
        assert nx.is_frozen(graph)
        polyplan.planning.roadmap.check_roadmap(graph)


@planners
@pytest.mark.parametrize("map_name", MULTI_COMPONENT)
def test_no_path_to_another_component(planner_name, map_name):
    pmap = get_map(map_name)
    planner = get_planner(planner_name, map_name)
    # one point per component for sure (a small island is easily missed by sampling)
    pts = np.concatenate([[c.representative_point().coords[0] for c in pmap.components],
                          pmap.sample_free(8, seed=3)])
    comp = component_of(pmap, pts)
    pairs = [(a, b) for a in range(len(pts)) for b in range(len(pts)) if comp[a] != comp[b]]
    assert pairs
    for a, b in pairs[:6]:
        s, t = tuple(pts[a]), tuple(pts[b])
        res = planner.query(s, t)
        assert res.status is Status.NO_PATH, (s, t)
        assert math.isinf(res.length) and res.length > 0
        assert res.path.shape == (0, 2)
        assert not res.ok
        with pytest.raises(NoPathError):
            res.raise_for_status()
        assert math.isinf(oracle_length(pmap, s, t))


@planners
@pytest.mark.parametrize("map_name", ["empty_square", "u_room", "random_8_1"])
def test_start_equals_goal(planner_name, map_name):
    pmap = get_map(map_name)
    planner = get_planner(planner_name, map_name)
    for p in [tuple(pmap.sample_free(1, seed=0)[0]), tuple(pmap.vertices[0])]:
        res = planner.query(p, p)
        assert res.status is Status.SOLVED
        assert res.length == 0.0
        assert res.path.shape == (2, 2)
        assert_path_valid(pmap, res, p, p)


@planners
def test_invalid_queries_raise(planner_name):
    planner = get_planner(planner_name, "one_hole")
    with pytest.raises(InvalidQueryError,
                       match=point_pattern("start", 5, 5) + ".*inside obstacle 0"):
        planner.query((5, 5), (1, 1))
    with pytest.raises(InvalidQueryError,
                       match=point_pattern("goal", 12, 1) + ".*outside the boundary"):
        planner.query((1, 1), (12, 1))
    with pytest.raises(InvalidQueryError, match="start"):
        planner.query((math.nan, 1), (1, 1))
    with pytest.raises(InvalidQueryError, match="goal"):
        planner.query((1, 1), (1, 2, 3))


@planners
def test_budget(planner_name):
    planner = get_planner(planner_name, "random_20_4")
    pmap = get_map("random_20_4")
    s, t = (1.0, 1.0), (99.0, 99.0)
    assert not pmap.segments_free(s, t)[0]
    full = planner.query(s, t)
    assert full.ok
    tight = planner.query(s, t, max_expansions=1)
    assert tight.status in (Status.SOLVED, Status.BUDGET_EXHAUSTED)
    if tight.status is Status.BUDGET_EXHAUSTED:
        assert math.isinf(tight.length) and tight.path.shape == (0, 2)
        with pytest.raises(NoPathError):
            tight.raise_for_status()
    else:
        assert_same_length(tight, full)
    roomy = planner.query(s, t, max_expansions=10**9)
    assert_same_length(roomy, full)
    for bad in (0, -1, 2.5):
        with pytest.raises(InvalidQueryError, match="max_expansions"):
            planner.query(s, t, max_expansions=bad)


def test_visibility_graph_budget_exhausts_on_a_search():
    vg = get_vg("random_20_4")
    res = vg.query((1.0, 1.0), (99.0, 99.0), max_expansions=1)
    assert res.status is Status.BUDGET_EXHAUSTED
    assert res.stats.expansions == 1
    full = vg.query((1.0, 1.0), (99.0, 99.0))
    assert full.stats.expansions > 1
    exact = vg.query((1.0, 1.0), (99.0, 99.0), max_expansions=full.stats.expansions)
    assert exact.ok


@planners
def test_shortest_path_front_door(planner_name):
    pmap = get_map("u_obstacle")
    res = polyplan.shortest_path(pmap, (5, 5), (5, 1), planner=planner_name)
    assert_path_valid(pmap, res, (5, 5), (5, 1))
    assert res.planner == planner_name
    with pytest.raises(InvalidOptionError, match="unknown polygon planner 'no_such_planner'"):
        polyplan.shortest_path(pmap, (5, 5), (5, 1), planner="no_such_planner")
    with pytest.raises(InvalidOptionError, match="PolygonMap"):
        polyplan.shortest_path("office", (5, 5), (5, 1), planner=planner_name)


# -- the assertion helpers themselves ----------------------------------------------------------


def test_assert_path_valid_accepts_paths_that_touch_and_run_along_edges():
    pmap = get_map("one_hole")  # hole (4,4)-(6,6)
    assert_path_valid(pmap, np.array([[1, 4], [4, 4], [6, 4], [6, 6], [9, 9]]), (1, 4), (9, 9))
    assert_path_valid(pmap, [[0, 8], [8, 0]])  # grazing the corner (4, 4)
    assert_path_valid(pmap, [[3, 3], [3, 3]])  # start == goal


@pytest.mark.parametrize(
    ("path", "start", "goal", "match"),
    [
        ([[3, 3], [7, 7]], None, None, r"segment 0 from \(3, 3\) to \(7, 7\) leaves"),
        ([[1, 1], [3, 3], [5, 5], [9, 9]], None, None, r"segment 1 from \(3, 3\)"),
        ([[1, 1], [1, 2]], (1, 1.5), None, "starts at"),
        ([[1, 1], [1, 2]], None, (1, 3), "ends at"),
        ([[1, 1]], None, None, "at least 2 points"),
        (np.empty((0, 2)), None, None, "at least 2 points"),
        ([[1, 1], [np.nan, 2]], None, None, "not finite"),
        ([[1, 1, 1], [2, 2, 2]], None, None, "shape"),
        ([[-1, 1], [2, 2]], None, None, "segment 0"),  # leaves the boundary
        ([[5, 5], [5, 5]], None, None, "segment 0"),  # a point inside the hole
    ],
)
def test_assert_path_valid_rejects_bad_paths(path, start, goal, match):
    with pytest.raises(AssertionError, match=match):
        assert_path_valid(get_map("one_hole"), path, start, goal)


def test_assert_path_valid_rejects_the_squeeze_through_a_weld():
    pmap = get_map("touching_vertex")
    with pytest.raises(AssertionError, match="segment 0"):
        assert_path_valid(pmap, [[2.5, 7.5], [7.5, 2.5]])


def test_assert_path_valid_tolerance():
    pmap = get_map("one_hole")
    dip = [[3, 4.0 + 1e-8], [7, 4.0 + 1e-8]]  # 1e-8 inside the hole's bottom edge
    assert_path_valid(pmap, dip)  # default atol = 1e-7 x extent = 1e-6
    with pytest.raises(AssertionError, match="segment 0"):
        assert_path_valid(pmap, dip, atol=0.0)
    with pytest.raises(AssertionError):
        assert_path_valid(pmap, [[3, 4.01], [7, 4.01]])


def test_assert_path_valid_checks_results():
    pmap = get_map("one_hole")
    good = PlanResult.solved(np.array([[1.0, 1.0], [4.0, 4.0], [9.0, 4.0]]), "x",
                             polyplan.SearchStats())
    assert_path_valid(pmap, good, (1, 1), (9, 4))
    wrong_length = PlanResult(Status.SOLVED, good.path, good.length * (1 + 1e-6), "x")
    with pytest.raises(AssertionError, match="length"):
        assert_path_valid(pmap, wrong_length)
    failed = PlanResult.failed(Status.NO_PATH, "x", polyplan.SearchStats())
    with pytest.raises(AssertionError, match="no_path"):
        assert_path_valid(pmap, failed)
    with pytest.raises(TypeError):
        assert_path_valid(pmap.free_space, good)


def test_assert_path_valid_caches_per_map_and_forgets_dead_maps():
    import gc

    from polyplan import testing

    pmap = polyplan.PolygonMap([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (2, 1), (2, 2)]])
    assert_path_valid(pmap, [[0, 0], [4, 4]])
    grown = testing._LOCAL.grown  # this thread's cache
    assert pmap in grown
    size = len(grown)
    del pmap
    gc.collect()
    assert len(grown) == size - 1


def test_assert_same_length():
    assert_same_length(10.0, 10.0 * (1 + 1e-12))
    assert_same_length(math.inf, math.inf)
    assert_same_length(0.0, 0.0)
    with pytest.raises(AssertionError, match="lengths differ"):
        assert_same_length(10.0, 10.0 * (1 + 1e-6))
    with pytest.raises(AssertionError, match="inf"):
        assert_same_length(math.inf, 3.0)
    with pytest.raises(AssertionError):
        assert_same_length(math.nan, 3.0)
    assert_same_length(10.0, 10.1, rtol=0.02)
    res = PlanResult.solved(np.array([[0.0, 0.0], [3.0, 4.0]]), "x", polyplan.SearchStats())
    assert_same_length(res, 5.0)
    assert_same_length(res, res)
