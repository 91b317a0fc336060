"""MeshRefinement: valid, never shorter than the optimum, close to it, sharing its cache."""

from __future__ import annotations

import numpy as np
import pytest

import polyplan
from polyplan import InvalidQueryError, MeshRefinement, Status
from polyplan.testing import assert_path_valid


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_lengths_against_the_visibility_graph(seed):
    pmap = polyplan.random_world(30, seed=seed)
    mr, vg = MeshRefinement(pmap), polyplan.VisibilityGraph(pmap)
    pts = pmap.sample_free(204, seed=seed)
    ratios = []
    for g in pts[:4]:
        for s in pts[4:]:
            res, best = mr.query(s, g), vg.query(s, g)
            assert_path_valid(pmap, res, s, g)
            assert res.length >= best.length * (1 - 1e-9)
            if pmap.segments_free(s, g)[0]:
                assert res.length == pytest.approx(best.length, rel=1e-12)
            ratios.append(res.length / best.length)
    ratios = np.array(ratios)
    # An approximation, but a close one: most answers are the optimum itself.
    assert ratios.mean() < 1.03
    assert (ratios < 1 + 1e-9).mean() > 0.75


def test_it_shares_the_goal_field_cache():
    pmap = polyplan.datasets.load("office")
    mr = MeshRefinement(pmap, cache_size=2)
    goal = (27.0, 17.0)
    first = mr.query((2.0, 2.0), goal)
    second = mr.query((3.0, 18.0), goal)
    assert not first.stats.extra["field_cached"] and second.stats.extra["field_cached"]
    # The exact planner it carries reads the same field.
    exact = mr.field.query((3.0, 18.0), goal)
    assert exact.stats.extra["field_cached"]
    assert second.length >= exact.length * (1 - 1e-12)


def test_a_cell_without_corners_falls_back_to_the_exact_field(monkeypatch):
    pmap = polyplan.datasets.load("maze")
    mr = MeshRefinement(pmap)
    monkeypatch.setattr(mr, "_cell_nodes", np.empty(0, np.int64))
    monkeypatch.setattr(mr, "_cell_ptr", np.zeros(mr.mesh.n_cells + 1, np.int64))
    s, g = (0.5, 0.5), (11.5, 11.5)
    res = mr.query(s, g)
    assert res.stats.extra["fallback"]
    assert res.length == pytest.approx(polyplan.VisibilityGraph(pmap).query(s, g).length,
                                       rel=1e-12)


def test_no_path_and_bad_points():
    pmap = polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)],
                               [[(4.5, -1), (5.5, -1), (5.5, 11), (4.5, 11)]])
    mr = MeshRefinement(pmap)
    assert mr.query((1, 1), (9, 9)).status is Status.NO_PATH
    with pytest.raises(InvalidQueryError, match="start"):
        mr.query((5.0, 5.0), (9, 9))
    with pytest.raises(InvalidQueryError, match="goal"):
        mr.query((1, 1), (5.0, 5.0))


def test_registered_and_in_the_protocol():
    assert polyplan.PLANNERS["mesh_refinement"] is MeshRefinement
    assert not MeshRefinement.optimal and not MeshRefinement.symmetric


def test_a_cached_goal_in_any_spelling_gives_a_fresh_planners_answer():
    pmap = polyplan.datasets.load("office")
    warm = MeshRefinement(pmap)
    pts = pmap.sample_free(12, seed=5)
    goal = tuple(map(float, pts[0]))
    warm.query(tuple(map(float, pts[1])), goal)
    for spelling in (goal, list(goal), np.array(goal)):
        for s in pts[2:]:
            got, fresh = warm.query(s, spelling), MeshRefinement(pmap).query(s, goal)
            assert got.stats.extra["field_cached"]
            np.testing.assert_array_equal(got.path, fresh.path)
            assert got.length == fresh.length
            assert_path_valid(pmap, got, s, goal)
    with pytest.raises(InvalidQueryError, match="goal"):
        warm.query(tuple(pts[1]), (float("nan"), 1.0))
