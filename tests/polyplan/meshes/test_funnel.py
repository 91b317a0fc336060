"""The funnel algorithm and the navmesh planners (Funnel, CellDecomposition)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from helpers.corpus import SMALL_MAPS, get_map, get_queries, get_vg, mesh_point_queries

import polyplan
import polyplan.testing
from polyplan import CellDecomposition, Funnel, NavMesh
from polyplan.meshes.funnel import funnel
from polyplan.testing import assert_path_valid, assert_same_length


def test_funnel_straight_channel():
    portals = [((1.0, 1.0), (1.0, 0.0)), ((2.0, 1.0), (2.0, 0.0))]
    path = funnel((0.5, 0.5), (2.5, 0.5), portals)
    assert path.tolist() == [[0.5, 0.5], [2.5, 0.5]]


def test_funnel_bends_at_corners():
    # Up, right, down: the path bends around (1, 1) and (2, 1), both on its right.
    portals = [((0.0, 1.0), (1.0, 1.0)), ((1.0, 2.0), (1.0, 1.0)), ((2.0, 2.0), (2.0, 1.0)),
               ((3.0, 1.0), (2.0, 1.0))]
    path = funnel((0.5, 0.0), (2.5, 0.0), portals)
    assert path.tolist() == [[0.5, 0.0], [1.0, 1.0], [2.0, 1.0], [2.5, 0.0]]


def test_funnel_collinear_portals_and_shared_apex():
    # A fan of portals that all share the corner (1, 1) (a triangle fan around a vertex),
    # some of them collinear with the path: the apex must not loop or be repeated.
    portals = [((0.0, 1.0), (1.0, 1.0)), ((0.0, 2.0), (1.0, 1.0)), ((1.0, 2.0), (1.0, 1.0)),
               ((2.0, 2.0), (1.0, 1.0)), ((2.0, 1.0), (1.0, 1.0))]
    path = funnel((0.0, 0.0), (2.0, 0.0), portals, tol=1e-12)
    assert path.tolist() == [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]
    # Degenerate portals of zero width at the corner itself.
    path = funnel((0.0, 0.0), (2.0, 0.0), [((1.0, 1.0), (1.0, 1.0))] * 3, tol=1e-12)
    assert path.tolist() == [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]


@pytest.mark.parametrize("dy", [0.0, 1e-13, -1e-13])
def test_funnel_from_a_start_on_the_first_portal(dy):
    # The start lies on the first portal (0, 0)-(4, 0), exactly or an ulp to either side;
    # seen edge-on, that portal opened the funnel to a half-plane, and the next portal,
    # which shares the end (0, 0), made its far end (4, 0) pass for a corner (issue 11).
    first, second = ((4.0, 0.0), (0.0, 0.0)), ((-1.0, -3.0), (0.0, 0.0))
    s, t = (2.0, dy), (-2.0, 1.0)
    path = funnel(s, t, [first, second], tol=1e-12)
    assert path.tolist() == [[2.0, dy], [0.0, 0.0], [-2.0, 1.0]]
    # The same walk backwards: the goal on the last portal.
    back = funnel(t, s, [second[::-1], first[::-1]], tol=1e-12)
    assert back.tolist() == [[-2.0, 1.0], [0.0, 0.0], [2.0, dy]]


def test_funnel_without_portals_is_the_segment():
    assert funnel((0, 0), (3, 4), np.empty((0, 2, 2))).tolist() == [[0, 0], [3, 4]]


def zigzag_corridor(n_bends: int = 6) -> polyplan.PolygonMap:
    """A corridor without holes that bends n times: every channel is the only one."""
    pts = [(0.0, 0.0)]
    for k in range(n_bends):
        x, y = pts[-1]
        pts.append((x + 5.0, y) if k % 2 == 0 else (x, 5.0 - y))
    poly = shapely.LineString(pts).buffer(1.0, cap_style="flat", join_style="mitre")
    assert poly.geom_type == "Polygon" and not poly.interiors
    return polyplan.PolygonMap(poly, name="zigzag")


@pytest.mark.parametrize("mesh_kind", ["merged", "triangulated", "trapezoidal"])
def test_funnel_is_optimal_when_the_channel_is_unique(mesh_kind):
    pmap = zigzag_corridor()
    mesh = {"merged": lambda p: NavMesh.merged(NavMesh.triangulated(p)),
            "triangulated": NavMesh.triangulated,
            "trapezoidal": NavMesh.trapezoidal}[mesh_kind](pmap)
    fun = Funnel(pmap, mesh=mesh)
    vg = polyplan.VisibilityGraph(pmap)
    pts = np.concatenate([pmap.sample_free(20, seed=4), pmap.vertices[::3]])
    for s, t in zip(pts, np.roll(pts, 5, axis=0), strict=True):
        res = fun.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert_same_length(res, vg.query(s, t), 1e-9)


@pytest.mark.parametrize("map_name", ["hole_touching_boundary", "empty_square"])
def test_funnel_is_optimal_on_simply_connected_corpus_maps(map_name):
    pmap = get_map(map_name)
    # Without holes the channel between two cells is unique, so the funnel is exact.
    assert not any(len(c.interiors) for c in pmap.components), map_name
    fun, vg = Funnel(pmap), get_vg(map_name)
    for s, t in get_queries(map_name):
        assert_same_length(fun.query(s, t), vg.query(s, t), 1e-9)


def comb() -> polyplan.PolygonMap:
    """A corridor with ten pockets along one side, without holes."""
    ring = [(0.0, 0.0), (22.0, 0.0), (22.0, 4.0)]
    for k in reversed(range(10)):
        x = 2.0 * k + 1.0
        ring += [(x + 1.5, 4.0), (x + 1.5, 9.0), (x + 0.5, 9.5), (x, 9.0), (x, 4.0)]
    ring.append((0.0, 4.0))
    return polyplan.PolygonMap(ring, name="comb")


@pytest.mark.parametrize("mesh_kind", ["merged", "triangulated", "trapezoidal"])
@pytest.mark.parametrize("map_name", ["zigzag", "comb", "hole_touching_boundary"])
def test_funnel_is_optimal_from_mesh_portals_on_simply_connected_maps(map_name, mesh_kind):
    # Starts and goals on portals and vertices of the funnel's mesh (issue 11): with one
    # channel between any two cells the funnel is exact from them too.
    pmap = {"zigzag": zigzag_corridor, "comb": comb}.get(map_name,
                                                          lambda: get_map(map_name))()
    assert not any(len(c.interiors) for c in pmap.components), map_name
    mesh = {"merged": lambda p: NavMesh.merged(NavMesh.triangulated(p)),
            "triangulated": NavMesh.triangulated,
            "trapezoidal": NavMesh.trapezoidal}[mesh_kind](pmap)
    fun = Funnel(pmap, mesh=mesh)
    vg = polyplan.VisibilityGraph(pmap)
    queries = mesh_point_queries(pmap, mesh, 16, seed=7)
    assert len(queries) >= 60
    for s, t in queries:
        res = fun.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert_same_length(res, vg.query(s, t), 1e-9)


def test_a_mesh_of_another_map_is_rejected():
    pmap = get_map("one_hole")
    with pytest.raises(polyplan.InvalidMapError,
                       match=r"does not cover the free space.*area is 100, the free space's 96"):
        Funnel(pmap, mesh=NavMesh.from_pmap(get_map("empty_square")))
    mesh = NavMesh.trapezoidal(pmap)
    assert Funnel(pmap, mesh=mesh).mesh is mesh


@pytest.mark.parametrize("map_name", sorted(SMALL_MAPS))
def test_funnel_is_shortest_within_its_channel(map_name):
    """The funnel path is no longer than the visibility graph's path inside the channel's
    cells (the channel as a polygon map of its own)."""
    pmap = get_map(map_name)
    fun = Funnel(pmap)
    for s, t in get_queries(map_name)[:6]:
        if pmap.segments_free(s, t)[0]:
            continue
        res = fun.query(s, t)
        cells = fun.channel_cells(s, t)
        sleeve = shapely.union_all(fun.mesh.polygons[cells])
        if sleeve.geom_type != "Polygon":
            continue  # cells meeting at a vertex only (a pinch): not a map of its own
        local = polyplan.PolygonMap(sleeve)
        best = polyplan.VisibilityGraph(local).query(s, t)
        assert_same_length(res, best, 1e-7)


@pytest.mark.parametrize("planner", [Funnel, CellDecomposition,
                                     lambda p: CellDecomposition(p, kind="triangulated")])
@pytest.mark.parametrize("map_name", ["shipped_office", "random_25_5", "collinear"])
def test_paths_are_valid_and_not_shorter_than_the_visibility_graph(planner, map_name):
    pmap = get_map(map_name)
    pl, vg = planner(pmap), get_vg(map_name)
    for s, t in get_queries(map_name):
        res = pl.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert res.length >= vg.query(s, t).length * (1 - 1e-9)
        assert_same_length(res, pl.query(t, s), 1e-9)


def test_funnel_straight_segment_when_visible():
    pmap = get_map("one_hole")
    res = Funnel(pmap).query((1, 1), (9, 1))
    assert res.path.tolist() == [[1, 1], [9, 1]]


def test_funnel_options_are_checked():
    pmap = get_map("one_hole")
    with pytest.raises(polyplan.InvalidOptionError, match="mesh must be"):
        Funnel(pmap, mesh="merged")
    with pytest.raises(polyplan.InvalidOptionError, match="PolygonMap"):
        Funnel("office")


def test_funnel_graph_follows_the_roadmap_conventions():
    fun = Funnel(get_map("random_12_2"))
    polyplan.planning.roadmap.check_roadmap(fun.graph)
    assert {k for _, k in fun.graph.nodes(data="kind")} == {"portal"}
    assert fun.build_stats.extra["cells"] == fun.mesh.n_cells


def test_registered():
    assert polyplan.PLANNERS["funnel"] is Funnel
    assert polyplan.PLANNERS["cell_decomposition"] is CellDecomposition
    assert Funnel.any_angle and not Funnel.optimal
    assert not CellDecomposition.any_angle and not CellDecomposition.optimal
    assert math.isfinite(Funnel(get_map("u_room")).query((1, 9), (9, 9)).length)


def test_many_office_queries():
    # Regression: ties of A* can touch a portal without crossing it (seed 1 hit one).
    pmap = polyplan.datasets.load("office")
    fun, vg = Funnel(pmap), polyplan.VisibilityGraph(pmap)
    pts = pmap.sample_free(600, seed=1)
    for s, t in zip(pts[:300], pts[300:], strict=True):
        res = fun.query(s, t)
        assert_path_valid(pmap, res, s, t)
        assert res.length >= vg.query(s, t).length * (1 - 1e-9)


def test_channel_cuts_loops_and_rejects_portals_that_do_not_fit():
    fun = Funnel(get_map("random_12_2"))
    portals = fun.mesh.portals
    # Portal k0 joins cells a and b, portal k1 joins b and a third cell c.
    rows = portals.tolist()
    k0, k1 = next((k0, k1) for k0, (_, _, b, _) in enumerate(rows)
                  for k1, (c, _, d, _) in enumerate(rows) if k1 != k0 and b in (c, d))
    a, b = int(portals[k0, 0]), int(portals[k0, 2])
    cells, ends = fun.channel([a, b], [k0])
    assert cells == [a, b] and ends.shape == (1, 2, 2)
    # Into c and straight back (a tie of A*): the loop b -> c -> b is cut out.
    looped, looped_ends = fun.channel([a, b], [k0, k1, k1])
    assert looped == [a, b]
    np.testing.assert_array_equal(looped_ends, ends)
    # Leaving c, the portal's ends swap sides.
    c = int(portals[k1, 2] if portals[k1, 0] == b else portals[k1, 0])
    there = fun.channel([b, c], [k1])[1]
    back = fun.channel([c, b], [k1])[1]
    np.testing.assert_array_equal(there[0], back[0][::-1])
    with pytest.raises(polyplan.InvalidQueryError, match=f"portal {k1} does not join"):
        fun.channel([a, b], [k1])
