"""GoalField and shortest_path_map: exactness against the visibility graph, the per-goal cache,
and the shortest-path map's regions."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from helpers.corpus import (
    MULTI_COMPONENT,
    SMALL_MAPS,
    component_of,
    edge_points,
    get_map,
    get_queries,
    get_vg,
)
from helpers.state import assert_same_state, snapshot

import polyplan
from polyplan import GoalField, InvalidOptionError, InvalidQueryError, Status, shortest_path_map
from polyplan.testing import assert_path_valid, assert_same_length

RTOL = 1e-9


@pytest.fixture(scope="module")
def planners():
    cache: dict[str, GoalField] = {}

    def get(map_name: str) -> GoalField:
        if map_name not in cache:
            cache[map_name] = GoalField(get_map(map_name))
        return cache[map_name]

    return get


def test_registered_with_flags():
    assert polyplan.PLANNERS["goal_field"] is GoalField
    assert GoalField.optimal and GoalField.any_angle and not GoalField.incremental


@pytest.mark.parametrize("map_name", sorted(SMALL_MAPS))
def test_many_starts_to_one_goal_equal_the_visibility_graph(map_name, planners):
    pmap = get_map(map_name)
    gf, vg = planners(map_name), get_vg(map_name)
    rng = np.random.default_rng(len(map_name))
    pts = np.concatenate([pmap.sample_free(10, seed=rng),
                          pmap.vertices[rng.choice(len(pmap.vertices), 4, replace=False)],
                          edge_points(pmap, 4, rng)])
    comp = component_of(pmap, pts)
    for g in range(3):
        goal = tuple(pts[g].tolist())
        for i in range(len(pts)):
            s = tuple(pts[i].tolist())
            res, ref = gf.query(s, goal), vg.query(s, goal)
            if comp[i] != comp[g]:
                assert res.status is Status.NO_PATH and ref.status is Status.NO_PATH
                continue
            assert_path_valid(pmap, res, s, goal)
            assert_same_length(res, ref, RTOL)
            if pmap.segments_free(s, goal)[0]:
                assert res.path.shape == (2, 2)


@pytest.mark.parametrize("seed", range(6))
def test_random_worlds_equal_the_visibility_graph(seed):
    pmap = polyplan.random_world(10 + 6 * seed, seed=100 + seed)
    gf, vg = GoalField(pmap), polyplan.VisibilityGraph(pmap)
    pts = pmap.sample_free(25, seed=seed)
    comp = component_of(pmap, pts)
    goal = tuple(pts[0].tolist())
    for i, p in enumerate(pts):
        s = tuple(p.tolist())
        res, ref = gf.query(s, goal), vg.query(s, goal)
        assert res.status is ref.status
        if comp[i] == comp[0]:
            assert_path_valid(pmap, res, s, goal)
            assert_same_length(res, ref, RTOL)


@pytest.mark.parametrize("map_name", ["u_obstacle", "collinear", "random_16_3"])
def test_contract_queries_both_ways(map_name, planners):
    gf, vg = planners(map_name), get_vg(map_name)
    for s, t in get_queries(map_name):
        assert_same_length(gf.query(s, t), vg.query(s, t), RTOL)
        assert_same_length(gf.query(t, s), vg.query(t, s), RTOL)


def test_start_on_a_vertex_does_not_repeat_it(planners):
    gf, vg = planners("one_hole"), get_vg("one_hole")
    for s in [(4.0, 4.0), (6.0, 4.0), (0.0, 0.0)]:
        res = gf.query(s, (9.0, 9.0))
        assert_same_length(res, vg.query(s, (9.0, 9.0)), RTOL)
        assert res.path[0].tolist() == list(s)
        assert np.any(res.path[1:] != res.path[:-1], axis=1).all()


def test_start_equals_goal(planners):
    gf = planners("u_room")
    p = (1.0, 1.0)
    res = gf.query(p, p)
    assert res.status is Status.SOLVED and res.length == 0.0 and res.path.shape == (2, 2)


@pytest.mark.parametrize("map_name", MULTI_COMPONENT)
def test_no_path_across_components_and_inf_field(map_name, planners):
    pmap = get_map(map_name)
    gf = planners(map_name)
    reps = [tuple(c.representative_point().coords[0]) for c in pmap.components]
    res = gf.query(reps[0], reps[1])
    assert res.status is Status.NO_PATH and math.isinf(res.length)
    d = gf.field(reps[1])
    comp = component_of(pmap, pmap.vertices)
    home = component_of(pmap, np.array([reps[1]]))[0]
    assert np.isinf(d[comp != home]).all()
    assert np.isfinite(d[comp == home]).all()


def test_field_is_cached_per_goal_and_reused():
    pmap = get_map("random_12_2")
    gf = GoalField(pmap, cache_size=2)
    goal = (99.0, 99.0) if pmap.contains([(99.0, 99.0)])[0] else tuple(pmap.sample_free(1, 0)[0])
    starts = [tuple(p) for p in pmap.sample_free(6, seed=4).tolist()]
    first = gf.query(starts[0], goal)
    assert first.stats.extra["field_cached"] is False
    field_time = first.stats.extra["field_time_s"]
    for s in starts[1:]:
        res = gf.query(s, goal)
        assert res.stats.extra["field_cached"] is True
        # The same cached field answers: its build time is the first query's.
        assert res.stats.extra["field_time_s"] == field_time
        assert res.stats.extra["visibility_checks"] >= 1
    d = gf.field(goal)
    assert d is gf.field(goal)  # cached with the goal
    assert not d.flags.writeable
    # Least recently used goals are dropped beyond cache_size.
    others = [tuple(p) for p in pmap.sample_free(2, seed=9).tolist()]
    for g in others:
        gf.query(starts[0], g)
    assert len(gf._fields) == 2
    assert gf.query(starts[1], goal).stats.extra["field_cached"] is False


def test_field_values_are_the_shortest_distances(planners):
    pmap = get_map("random_8_1")
    gf, vg = planners("random_8_1"), get_vg("random_8_1")
    goal = tuple(pmap.sample_free(1, seed=2)[0].tolist())
    d = gf.field(goal)
    assert d.shape == (len(pmap.vertices),)
    for i in range(0, len(pmap.vertices), 3):
        ref = vg.query(tuple(pmap.vertices[i]), goal).length
        assert d[i] == pytest.approx(ref, rel=RTOL, abs=1e-12)


def test_queries_leave_the_planner_unchanged_except_its_cache():
    pmap = get_map("random_12_2")
    gf = GoalField(pmap)
    graph = gf.graph
    before = snapshot(gf)
    qs = get_queries("random_12_2")
    first = [gf.query(s, t) for s, t in qs]
    second = [gf.query(s, t) for s, t in qs]
    for a, b in zip(first, second):
        np.testing.assert_array_equal(a.path, b.path)
    assert gf.graph is graph
    assert len(gf._fields) > 0  # the cache did fill; it is the one part left out below
    assert_same_state(before, snapshot(gf))


def test_budget_counts_candidates():
    pmap = get_map("random_20_4")
    gf = GoalField(pmap)
    s, t = (1.0, 1.0), (99.0, 99.0)
    full = gf.query(s, t)
    pops = full.stats.expansions
    assert pops >= 1
    exact = gf.query(s, t, max_expansions=pops)
    assert_same_length(exact, full, 0.0)
    if pops > 1:
        assert gf.query(s, t, max_expansions=pops - 1).status is Status.BUDGET_EXHAUSTED
    with pytest.raises(InvalidQueryError, match="max_expansions"):
        gf.query(s, t, max_expansions=0)


def test_bad_options_raise():
    with pytest.raises(InvalidOptionError, match="cache_size"):
        GoalField(get_map("one_hole"), cache_size=0)
    with pytest.raises(InvalidOptionError, match="PolygonMap"):
        GoalField("office")
    with pytest.raises(InvalidQueryError, match="goal"):
        GoalField(get_map("one_hole")).field((5.0, 5.0))
    with pytest.raises(InvalidOptionError, match="resolution"):
        shortest_path_map(get_map("one_hole"), (1, 1), resolution=0)


# -- shortest-path map -------------------------------------------------------------------


@pytest.mark.parametrize("map_name", ["u_obstacle", "random_12_2", "two_components",
                                      "shipped_office"])
def test_shortest_path_map_covers_the_reachable_free_space(map_name):
    pmap = get_map(map_name)
    goal = tuple(pmap.components[0].representative_point().coords[0])
    xmin, ymin, xmax, ymax = pmap.bounds
    res = max(xmax - xmin, ymax - ymin) / 100
    regions = shortest_path_map(pmap, goal, resolution=res)
    labels = [v for v, _ in regions]
    assert labels == sorted(set(labels)) and -1 in labels
    assert all(isinstance(r, shapely.Polygon | shapely.MultiPolygon) for _, r in regions)
    union = shapely.union_all([r for _, r in regions])
    home = pmap.components[0]
    # Within the free space, and covering the goal's component up to the resolution.
    assert shapely.difference(union, pmap.free_space).area <= 1e-9 * home.area
    assert shapely.difference(union, home).area <= 1e-9 * home.area
    missing = shapely.difference(home, union).area
    assert missing <= res * home.length  # at most a strip of one cell along the boundary
    pts = pmap.sample_free(200, seed=1)
    pts = pts[component_of(pmap, pts) == 0]
    assert (shapely.distance(union, shapely.points(pts)) <= 1.5 * res).all()
    # Regions do not overlap.
    assert sum(r.area for _, r in regions) == pytest.approx(union.area, rel=1e-9)


@pytest.mark.parametrize("map_name", ["u_obstacle", "l_room", "random_16_3", "shipped_office"])
def test_region_label_is_the_last_vertex_of_the_visibility_graph_path(map_name):
    pmap = get_map(map_name)
    gf, vg = GoalField(pmap), get_vg(map_name)
    goal = tuple(pmap.sample_free(1, seed=5)[0].tolist())
    xmin, ymin, xmax, ymax = pmap.bounds
    res = max(xmax - xmin, ymax - ymin) / 80
    regions = shortest_path_map(pmap, goal, resolution=res, planner=gf)
    cells = gf.pmap.vertices
    xs = xmin + (np.arange(int(math.ceil((xmax - xmin) / res))) + 0.5) * res
    ys = ymin + (np.arange(int(math.ceil((ymax - ymin) / res))) + 0.5) * res
    rng = np.random.default_rng(0)
    # Cell centres are the samples the labels come from; check some against the oracle.
    centres = np.column_stack([rng.choice(xs, 300), rng.choice(ys, 300)])
    centres = centres[pmap.contains(centres)]
    centres = centres[component_of(pmap, centres) == component_of(pmap, np.array([goal]))[0]]
    checked = 0
    for p in centres[:60]:
        s = tuple(p.tolist())
        ref = vg.query(s, goal)
        last = -1 if len(ref.path) == 2 else None
        if last is None:
            before = ref.path[-2]
            hit = np.flatnonzero((cells == before).all(axis=1))
            assert len(hit) == 1
            last = int(hit[0])
        lab = gf.last_vertex(s, goal)
        if lab != last:
            # A tie: both last vertices give the same length (a point on a region boundary).
            alt = gf.query(s, goal)
            assert_same_length(alt, ref, RTOL)
            continue
        region = dict(regions)[lab]
        assert shapely.dwithin(region, shapely.Point(s), 1e-9)
        checked += 1
    assert checked >= min(20, len(centres))


def test_every_spelling_of_a_cached_goal_finds_its_field():
    # The lookup takes a pair of floats as its key directly; every other spelling of the
    # same point goes through the checked array route and must find the same field.
    pmap = polyplan.datasets.load("office")
    gf = GoalField(pmap)
    vg = polyplan.VisibilityGraph(pmap)
    start, goal = (2.0, 2.0), (27.0, 17.0)
    first = gf.query(start, goal)
    entry = gf._cached(goal)
    assert entry is not None and not first.stats.extra["field_cached"]
    for spelling in ([27.0, 17.0], (27, 17), (np.float64(27.0), np.float64(17.0)),
                     np.array([27.0, 17.0]), np.array([27, 17])):
        assert gf._cached(spelling) is entry
        res = gf.query((3.0, 18.0), spelling)
        assert res.stats.extra["field_cached"]
        assert tuple(res.path[-1]) == goal
        assert_same_length(res, vg.query((3.0, 18.0), goal))
    assert gf._cached((27.0, 17.5)) is None
    for bad in ((float("nan"), 17.0), (27.0, math.inf), ("x", 17.0), (27.0,)):
        assert gf._cached(bad) is None
        with pytest.raises(InvalidQueryError, match="goal"):
            gf.query(start, bad)
    assert len(gf._fields) == 1
