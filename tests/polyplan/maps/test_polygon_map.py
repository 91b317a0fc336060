"""PolygonMap: construction, validation, normalisation, queries, inflation, random worlds."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import shapely
from helpers.corpus import SQUARE, _box, get_map
from helpers.messages import point_in_message, point_pattern
from shapely.geometry import MultiPolygon, Polygon, box

import polyplan
from polyplan import (
    InvalidMapError,
    InvalidOptionError,
    InvalidQueryError,
    PolygonMap,
    VisibilityGraph,
)
from polyplan.testing import assert_path_valid, assert_same_length

HOLE = _box(4, 4, 6, 6)


def expected_free(boundary, obstacles) -> shapely.Geometry:
    """The free space computed straight from shapely, for comparison."""
    return Polygon(boundary).difference(shapely.union_all([Polygon(o) for o in obstacles]))


def same_geometry(a, b) -> bool:
    return a.symmetric_difference(b).area <= 1e-12 * max(a.area, 1.0)


# -- construction ------------------------------------------------------------------------------


def test_from_coordinate_lists():
    pmap = PolygonMap(SQUARE, [HOLE], name="sq")
    assert pmap.name == "sq"
    assert pmap.bounds == (0.0, 0.0, 10.0, 10.0)
    assert len(pmap.obstacles) == 1
    assert pmap.free_space.area == pytest.approx(96.0)
    assert isinstance(pmap.free_space, MultiPolygon)
    assert same_geometry(pmap.free_space, expected_free(SQUARE, [HOLE]))
    assert pmap.tolerance == pytest.approx(polyplan.EPS * 10)
    assert "sq" in repr(pmap) and "1 obstacles" in repr(pmap)


def test_from_numpy_arrays_and_closed_rings():
    ring = np.array(SQUARE + [SQUARE[0]], dtype=float)
    pmap = PolygonMap(ring, [np.array(HOLE + [HOLE[0]])])
    assert same_geometry(pmap.free_space, expected_free(SQUARE, [HOLE]))
    assert len(pmap.vertices) == 8  # the closing duplicates are gone


def test_from_shapely_geometry():
    outer = Polygon(SQUARE, [HOLE])
    extra = MultiPolygon([box(1, 1, 2, 2), box(7, 7, 8, 9)])
    pmap = PolygonMap(outer, [extra, box(1, 7, 2, 8)])
    assert len(pmap.obstacles) == 4
    want = box(0, 0, 10, 10).difference(
        shapely.union_all([Polygon(HOLE), extra, box(1, 7, 2, 8)]))
    assert same_geometry(pmap.free_space, want)


def test_obstacle_with_a_hole_leaves_an_island():
    pmap = get_map("island")
    assert len(pmap.components) == 2
    areas = sorted(c.area for c in pmap.components)
    assert areas == pytest.approx([4.0, 100.0 - 36.0])


GEOJSON_POLYGON = {
    "type": "Polygon",
    "coordinates": [[[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]],
                    [[4, 4], [6, 4], [6, 6], [4, 6], [4, 4]]],
}


def _feature(role, coords):
    return {"type": "Feature", "properties": {"role": role},
            "geometry": {"type": "Polygon", "coordinates": [coords]}}


GEOJSON_COLLECTION = {
    "type": "FeatureCollection",
    "name": "two_boxes",
    "features": [
        _feature("boundary", [[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]),
        _feature("obstacle", [[4, 4], [6, 4], [6, 6], [4, 6], [4, 4]]),
        _feature("obstacle", [[1, 1], [2, 1], [2, 2], [1, 2], [1, 1]]),
    ],
}


def test_from_geojson_polygon_with_holes():
    pmap = PolygonMap.from_geojson(GEOJSON_POLYGON)
    assert same_geometry(pmap.free_space, expected_free(SQUARE, [HOLE]))


def test_from_geojson_feature():
    feat = {"type": "Feature", "properties": {}, "geometry": GEOJSON_POLYGON}
    pmap = PolygonMap.from_geojson(feat)
    assert same_geometry(pmap.free_space, expected_free(SQUARE, [HOLE]))


def test_from_geojson_feature_collection_with_roles():
    pmap = PolygonMap.from_geojson(GEOJSON_COLLECTION)
    assert pmap.name == "two_boxes"
    assert len(pmap.obstacles) == 2
    assert same_geometry(pmap.free_space,
                         expected_free(SQUARE, [HOLE, _box(1, 1, 2, 2)]))


def test_from_geojson_string_and_file(tmp_path):
    text = json.dumps(GEOJSON_COLLECTION)
    from_text = PolygonMap.from_geojson(text)
    path = tmp_path / "room.geojson"
    path.write_text(text)
    from_path = PolygonMap.from_geojson(path)
    from_str_path = PolygonMap.from_geojson(str(path))
    for pmap in (from_text, from_path, from_str_path):
        assert same_geometry(pmap.free_space, expected_free(SQUARE, [HOLE, _box(1, 1, 2, 2)]))
    # the collection's own name wins over the file stem; without one the stem is used
    assert from_path.name == "two_boxes"
    anon = tmp_path / "lobby.json"
    anon.write_text(json.dumps(GEOJSON_POLYGON))
    assert PolygonMap.from_geojson(anon).name == "lobby"
    assert PolygonMap.from_geojson(anon, name="x").name == "x"


def test_from_wkt_text_and_file(tmp_path):
    wkt = Polygon(SQUARE, [HOLE]).wkt
    pmap = PolygonMap.from_wkt(wkt)
    assert same_geometry(pmap.free_space, expected_free(SQUARE, [HOLE]))
    path = tmp_path / "hall.wkt"
    path.write_text(wkt + "\n")
    for src in (path, str(path)):
        got = PolygonMap.from_wkt(src)
        assert got.name == "hall"
        assert same_geometry(got.free_space, pmap.free_space)


def test_from_wkt_multipolygon_gives_several_components():
    wkt = "MULTIPOLYGON (((0 0, 4 0, 4 4, 0 4, 0 0)), ((6 0, 10 0, 10 4, 6 4, 6 0)))"
    pmap = PolygonMap.from_wkt(wkt)
    assert len(pmap.components) == 2
    assert pmap.free_space.area == pytest.approx(32.0)


def test_from_free_space():
    free = box(0, 0, 4, 4).difference(box(1, 1, 2, 2))
    pmap = PolygonMap.from_free_space(free, name="f")
    assert pmap.name == "f"
    assert same_geometry(pmap.free_space, free)
    with pytest.raises(InvalidMapError, match="empty"):
        PolygonMap.from_free_space(Polygon())


@pytest.mark.parametrize("name", ["one_hole", "island", "collinear", "random_12_2"])
def test_to_geojson_round_trip(name, tmp_path):
    pmap = get_map(name)
    gj = pmap.to_geojson()
    assert gj["type"] == "FeatureCollection"
    roles = [f["properties"]["role"] for f in gj["features"]]
    assert roles.count("boundary") == 1 and roles.count("obstacle") == len(pmap.obstacles)
    back = PolygonMap.from_geojson(gj)
    assert back.name == pmap.name
    assert same_geometry(back.free_space, pmap.free_space)
    # through a file too (plain JSON, no numpy types left in it)
    path = tmp_path / "m.geojson"
    path.write_text(json.dumps(gj))
    assert same_geometry(PolygonMap.from_geojson(path).free_space, pmap.free_space)


# -- validation --------------------------------------------------------------------------------


BOWTIE = [(5, 5), (7, 7), (7, 5), (5, 7)]


@pytest.mark.parametrize(
    ("boundary", "obstacles", "names"),
    [
        ([(0, 0), (10, 10), (10, 0), (0, 10)], [], ["boundary", "Self-intersection"]),
        (SQUARE, [_box(1, 1, 2, 2), _box(3, 3, 4, 4), BOWTIE],
         ["obstacle 2", "Self-intersection"]),
        (SQUARE, [[(1, 1), (2, 2)]], ["obstacle 0", "fewer than 3 distinct"]),
        (SQUARE, [_box(1, 1, 2, 2), [(1, 1), (2, 2), (2, 2), (1, 1)]],
         ["obstacle 1", "fewer than 3 distinct"]),
        ([(0, 0), (1, 1)], [], ["boundary", "fewer than 3 distinct"]),
        (SQUARE, [[(1, 1), (2, math.nan), (1, 2)]], ["obstacle 0", "non-finite"]),
        ([(0, 0), (math.inf, 0), (1, 1)], [], ["boundary", "non-finite"]),
        ([], [], ["boundary", "empty"]),
        (Polygon(), [], ["boundary", "empty"]),
        ([(0, 0, 0), (1, 0, 0), (1, 1, 0)], [], ["boundary", "shape (N, 2)"]),
        (SQUARE, [[1, 2, 3]], ["obstacle 0", "shape (N, 2)"]),
        (SQUARE, [[(1, 1), (2, 1), (2,)]], ["obstacle 0", "(x, y) pairs"]),
        ("abc", [], ["boundary", "(x, y) pairs"]),
        (Polygon(SQUARE, [[(1, 1), (3, 3), (3, 1), (1, 3)]]), [],
         ["obstacle 0", "Self-intersection"]),
        (SQUARE, [_box(-1, -1, 11, 11)], ["no free space"]),
    ],
    ids=["bowtie-boundary", "bowtie-obstacle-2", "two-vertices", "repeats-only",
         "two-vertex-boundary", "nan", "inf", "empty", "empty-polygon", "3d", "flat-obstacle",
         "ragged", "string", "bowtie-hole", "all-covered"],
)
def test_invalid_maps_raise_naming_ring_and_reason(boundary, obstacles, names):
    with pytest.raises(InvalidMapError) as info:
        PolygonMap(boundary, obstacles)
    msg = str(info.value)
    for word in names:
        assert word in msg, f"{word!r} not in {msg!r}"
    assert isinstance(info.value, ValueError)


def test_too_few_distinct_vertices_message_counts_distinct_vertices():
    with pytest.raises(InvalidMapError) as info:
        PolygonMap(SQUARE, [[(1, 1), (2, 2), (1, 1), (2, 2)]])
    msg = str(info.value)
    assert re.search(r"\b2\b", msg) and not re.search(r"\b4\b", msg), msg


@pytest.mark.parametrize(
    ("boundary", "obstacles", "word"),
    [
        pytest.param(MultiPolygon([box(0, 0, 1, 1), box(2, 2, 3, 3)]), (), "boundary",
                     id="multipolygon-boundary"),
        pytest.param(SQUARE, [[(1, 1), (2, 2)]], "obstacle 0", id="obstacle-two-points"),
        pytest.param(SQUARE, 5, "obstacles must be a list", id="obstacles-a-number"),
        pytest.param([(0, 0), (1, 0, 3), (1, 1)], (), "boundary must be a sequence of",
                     id="ragged-boundary"),
        pytest.param([(-1e308, -1e308), (1e308, -1e308), (1e308, 1e308), (-1e308, 1e308)], (),
                     "beyond the range of floats", id="overflowing-extent"),
    ],
)
def test_wrong_argument_types_raise_invalid_map_error(boundary, obstacles, word):
    with pytest.raises(InvalidMapError, match=word):
        PolygonMap(boundary, obstacles)


def test_obstacles_none_means_no_obstacles():
    assert PolygonMap(SQUARE, None).obstacles == ()


def test_a_multipolygon_of_obstacles_is_accepted():
    many = MultiPolygon([box(1, 1, 2, 2), box(7, 7, 8, 8)])
    pmap = PolygonMap(SQUARE, many)
    assert len(pmap.obstacles) == 2


def test_non_polygon_obstacles_raise_invalid_map_error():
    for obs in (shapely.LineString([(1, 1), (2, 2)]), shapely.Point(1, 1)):
        with pytest.raises(InvalidMapError, match="obstacle 0"):
            PolygonMap(SQUARE, [obs])
    with pytest.raises(InvalidMapError, match=r"obstacle 0 must have shape \(N, 2\)"):
        PolygonMap(SQUARE, [(1, 1), (2, 1), (2, 2)])  # one ring instead of a list of rings


def test_validate_false_gives_the_same_map_for_valid_input():
    a = PolygonMap(SQUARE, [HOLE, _box(1, 1, 2, 3)])
    b = PolygonMap(SQUARE, [HOLE, _box(1, 1, 2, 3)], validate=False)
    assert a.free_space.equals(b.free_space)
    with pytest.raises(InvalidMapError):
        PolygonMap(SQUARE, [BOWTIE])


def _fc(*features):
    return {"type": "FeatureCollection", "features": list(features)}


OUTER = [[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]
SMALL = [[1, 1], [2, 1], [2, 2], [1, 2], [1, 1]]


@pytest.mark.parametrize(
    ("source", "words"),
    [
        (_fc(_feature("boundary", OUTER), _feature("wall", SMALL)), ["feature 1", "'wall'"]),
        (_fc(_feature("obstacle", SMALL)), ["no feature with role 'boundary'"]),
        (_fc(_feature("boundary", OUTER), _feature("boundary", OUTER)),
         ["feature 1", "second boundary"]),
        (_fc({"type": "Feature", "properties": None,
              "geometry": {"type": "Polygon", "coordinates": [OUTER]}}),
         ["feature 0", "None"]),
        (_fc(_feature("boundary", OUTER),
             _feature("obstacle", [[5, 5], [7, 7], [7, 5], [5, 7], [5, 5]])),
         ["obstacle 0", "Self-intersection"]),
        ({"type": "Point", "coordinates": [0, 0]}, ["Point"]),
        ({"type": "Polygon"}, ["not a GeoJSON geometry"]),
        ('{"type": ', ["not valid JSON"]),
        ("/nonexistent/dir/map.geojson", ["cannot read"]),
        (_fc({"type": "Feature", "properties": {"role": "boundary"},
              "geometry": {"type": "MultiPolygon", "coordinates": [[OUTER]]}}),
         ["boundary must be a Polygon"]),
        ({"type": "Polygn", "coordinates": [OUTER]}, ["not a GeoJSON geometry", "polygn"]),
        ("[" * 100_000 + "]" * 100_000, ["nested too deeply"]),
    ],
    ids=["bad-role", "no-boundary", "two-boundaries", "no-properties", "bad-obstacle",
         "point", "no-coordinates", "bad-json", "missing-file", "multipolygon-boundary",
         "misspelt-type", "deep-nesting"],
)
def test_bad_geojson_raises_invalid_map_error(source, words):
    with pytest.raises(InvalidMapError) as info:
        PolygonMap.from_geojson(source)
    for word in words:
        assert word in str(info.value), f"{word!r} not in {str(info.value)!r}"


@pytest.mark.parametrize(
    ("wkt", "word"),
    [
        ("POLYGON ((0 0, 1", "cannot parse WKT"),
        ("POINT (0 0)", "Point"),
    ],
)
def test_bad_wkt_raises_invalid_map_error(wkt, word):
    with pytest.raises(InvalidMapError, match=re.escape(word)):
        PolygonMap.from_wkt(wkt)


@pytest.mark.parametrize(("content", "word"), [("POINT (0 0)", "Point"),
                                               ("LINESTRING (0 0, 1 1)", "LineString"),
                                               ("POLYGON ((0 0, 1", "cannot parse WKT")])
def test_bad_wkt_file_raises_invalid_map_error(tmp_path, content, word):
    path = tmp_path / "bad.wkt"
    path.write_text(content)
    with pytest.raises(InvalidMapError, match=re.escape(word)):
        PolygonMap.from_wkt(path)


def test_missing_wkt_file_raises_invalid_map_error(tmp_path):
    with pytest.raises(InvalidMapError, match="cannot read"):
        PolygonMap.from_wkt(tmp_path / "nope.wkt")


# -- normalisation -----------------------------------------------------------------------------


def _signed_area(ring: np.ndarray) -> float:
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


@pytest.mark.parametrize("name", ["one_hole", "clockwise", "island", "random_8_1", "u_room"])
def test_orientation_is_normalised(name):
    pmap = get_map(name)
    for poly in pmap.free_space.geoms:
        assert _signed_area(np.asarray(poly.exterior.coords)[:-1]) > 0
        for hole in poly.interiors:
            assert _signed_area(np.asarray(hole.coords)[:-1]) < 0
    # free space on the left of every edge v[i] -> v[next[i]]: a point just left of the
    # middle of every edge is free, a point just right is not
    v, nxt = pmap.vertices, pmap.vertex_next
    mid = 0.5 * (v + v[nxt])
    d = v[nxt] - v
    normal = np.column_stack([-d[:, 1], d[:, 0]]) / np.hypot(*d.T)[:, None]
    step = 1e-4 * (pmap.bounds[2] - pmap.bounds[0])
    assert pmap.contains(mid + step * normal).all()
    assert not pmap.contains(mid - step * normal).any()


def test_clockwise_input_works_identically():
    ccw = PolygonMap(SQUARE, [HOLE, _box(1, 6, 3, 9)])
    cw = get_map("clockwise")
    assert same_geometry(ccw.free_space, cw.free_space)
    assert sorted(map(tuple, ccw.vertices[ccw.convex])) == \
        sorted(map(tuple, cw.vertices[cw.convex]))
    a, b = VisibilityGraph(ccw), VisibilityGraph(cw)
    for s, t in [((0.5, 0.5), (9.5, 9.5)), ((2, 5), (7, 5)), ((0.5, 9.5), (6, 3))]:
        ra, rb = a.query(s, t), b.query(s, t)
        assert_same_length(ra, rb)
        assert_path_valid(cw, rb, s, t)


def test_convex_flags_mark_corners_pointing_into_free_space():
    pmap = get_map("u_room")
    flagged = {tuple(p) for p in pmap.vertices[pmap.convex].tolist()}
    # The U room's two reflex boundary corners and all four obstacle corners.
    assert flagged == {(7.0, 3.0), (3.0, 3.0), (8.0, 5.0), (9.0, 5.0), (9.0, 6.0), (8.0, 6.0)}


def test_overlapping_obstacles_are_merged():
    a, b = _box(2, 2, 5, 5), _box(4, 4, 7, 7)
    pmap = PolygonMap(SQUARE, [a, b, _box(4.5, 4.5, 4.8, 4.8)])
    assert len(pmap.obstacles) == 1
    assert pmap.obstacles[0].area == pytest.approx(9 + 9 - 1)
    assert same_geometry(pmap.free_space, expected_free(SQUARE, [a, b]))


def test_obstacles_sharing_an_edge_become_one():
    pmap = PolygonMap(SQUARE, [_box(2, 2, 5, 6), _box(5, 2, 8, 6)])
    assert len(pmap.obstacles) == 1
    # the shared edge leaves no vertices behind
    assert sorted(map(tuple, pmap.vertices.tolist())) == sorted(
        [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0),
         (2.0, 2.0), (8.0, 2.0), (8.0, 6.0), (2.0, 6.0)])
    assert not pmap.segments_free([(5, 1)], [(5, 7)])[0]


def test_obstacles_touching_at_a_vertex_leave_no_squeeze_path():
    pmap = get_map("touching_vertex")  # boxes (2,2)-(5,5) and (5,5)-(8,8)
    assert len(pmap.obstacles) == 1
    s, t = (2.5, 7.5), (7.5, 2.5)  # the straight line runs through the shared vertex
    assert not pmap.segments_free(s, t)[0]
    assert not pmap.segments_free((4, 6), (6, 4))[0]
    res = VisibilityGraph(pmap).query(s, t)
    assert_path_valid(pmap, res, s, t)
    assert res.length > math.dist(s, t) + 1.0
    # the path keeps clear of the pinch point
    seg = shapely.LineString(res.path)
    assert seg.distance(shapely.Point(5, 5)) > 1e-3


def test_hole_touching_the_boundary_leaves_no_squeeze_path():
    pmap = get_map("hole_touching_boundary")  # triangle with its apex on x = 10 at y = 5
    s, t = (9.9, 4.0), (9.9, 6.0)
    assert not pmap.segments_free(s, t)[0]
    res = VisibilityGraph(pmap).query(s, t)
    assert_path_valid(pmap, res, s, t)
    assert res.length > 5.0  # around the triangle's left side at x = 7


def test_obstacles_are_clipped_to_the_boundary():
    pmap = PolygonMap(SQUARE, [_box(-2, 4, 3, 6), _box(8, 8, 12, 12), _box(20, 20, 21, 21)])
    assert len(pmap.obstacles) == 2
    for obs in pmap.obstacles:
        assert pmap.boundary.covers(obs)
    assert pmap.free_space.area == pytest.approx(100 - 6 - 4)
    assert pmap.bounds == (0.0, 0.0, 10.0, 10.0)


def test_duplicate_and_collinear_vertices_are_dropped():
    pmap = get_map("collinear")
    v, p, n = pmap.vertices, pmap.vertex_prev, pmap.vertex_next
    assert len(np.unique(v, axis=0)) == len(v)
    a, b = v - v[p], v[n] - v
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    assert np.all(np.abs(cross) > 1e-12)
    assert len(v) == 4 + 4 * 4


def test_ring_arrays_are_consistent():
    pmap = get_map("random_12_2")
    v, p, n, ring = pmap.vertices, pmap.vertex_prev, pmap.vertex_next, pmap.vertex_ring
    idx = np.arange(len(v))
    np.testing.assert_array_equal(p[n], idx)
    np.testing.assert_array_equal(n[p], idx)
    np.testing.assert_array_equal(ring[n], ring)
    for arr in (v, p, n, ring, pmap.convex):
        assert not arr.flags.writeable
    n_rings = sum(1 + len(g.interiors) for g in pmap.free_space.geoms)
    assert len(np.unique(ring)) == n_rings == 1 + len(pmap.obstacles)


# -- contains, sampling, points -------------------------------------------------------------


def test_contains_is_closed():
    pmap = get_map("one_hole")
    pts = [(5, 5), (4, 5), (4, 4), (6, 6), (5, 4), (1, 1), (0, 0), (0, 5), (10, 10),
           (-0.1, 5), (11, 11), (4.5, 4.5)]
    assert pmap.contains(pts).tolist() == [False, True, True, True, True, True, True, True,
                                           True, False, False, False]
    assert pmap.contains((1, 1)).shape == (1,)
    with pytest.raises(InvalidQueryError):
        pmap.contains([(1, 2, 3)])
    with pytest.raises(InvalidQueryError):
        pmap.contains([(math.nan, 1)])


def test_sample_free_is_reproducible_and_inside():
    pmap = get_map("random_16_3")
    a = pmap.sample_free(500, seed=7)
    b = pmap.sample_free(500, seed=7)
    c = pmap.sample_free(500, seed=8)
    assert a.shape == (500, 2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert shapely.contains_xy(pmap.free_space, a[:, 0], a[:, 1]).all()
    assert pmap.sample_free(0, seed=1).shape == (0, 2)
    rng = np.random.default_rng(3)
    assert pmap.sample_free(3, seed=rng).shape == (3, 2)


def test_sample_free_covers_every_component():
    pmap = get_map("two_components")
    pts = pmap.sample_free(400, seed=0)
    left = pts[:, 0] < 4
    assert 0.2 < left.mean() < 0.8


@pytest.mark.parametrize("n", [-1, 1.5, "3", None])
def test_sample_free_rejects_bad_n(n):
    with pytest.raises(InvalidOptionError, match="n must be"):
        get_map("one_hole").sample_free(n)


def test_map_is_immutable():
    pmap = PolygonMap(SQUARE, [HOLE])
    with pytest.raises(AttributeError, match="immutable"):
        pmap.name = "other"
    with pytest.raises(AttributeError):
        pmap._free = None
    with pytest.raises(ValueError):
        pmap.vertices[0, 0] = 3.0
    assert pmap.name == ""


def test_map_attributes_cannot_be_deleted():
    pmap = PolygonMap(SQUARE, [HOLE], name="kept")
    with pytest.raises(AttributeError):
        del pmap.name


def test_check_point_messages_name_point_and_obstacle():
    # given out of order on purpose: the message's index is the one of pmap.obstacles
    pmap = PolygonMap(SQUARE, [_box(7, 7, 8, 8), _box(1, 1, 3, 3), _box(4, 4, 5, 5)])
    for p in [(7.5, 7.25), (2, 2), (4.5, 4.75)]:
        with pytest.raises(InvalidQueryError) as info:
            pmap.check_point(p, "start")
        msg = str(info.value)
        m = re.search(r"inside obstacle (\d+)", msg)
        assert m, msg
        assert pmap.obstacles[int(m.group(1))].contains(shapely.Point(p))
        assert point_in_message(msg, "start") == pytest.approx(p)
        assert "free space" in msg
    with pytest.raises(InvalidQueryError,
                       match=point_pattern("goal", 11, 5) + " lies outside the boundary"):
        pmap.check_point((11, 5), "goal")
    got = pmap.check_point((0.5, 9), "start")
    assert got.dtype == float and got.tolist() == [0.5, 9.0]


@pytest.mark.parametrize("bad", [(math.nan, 1), (1, math.inf), (1, 2, 3), "ab", None, (1,)])
def test_check_point_rejects_non_points(bad):
    with pytest.raises(InvalidQueryError, match="pair of finite numbers"):
        get_map("one_hole").check_point(bad, "start")


def test_describe_point():
    pmap = get_map("one_hole")
    assert pmap.describe_point((1, 1)) == "in free space"
    assert pmap.describe_point((4, 4)) == "in free space"
    assert pmap.describe_point((5, 5)) == "inside obstacle 0"
    assert pmap.describe_point((-1, 5)) == "outside the boundary"


def test_check_point_message_names_large_coordinates():
    o = 1e6
    pmap = PolygonMap([(o + x, o + y) for x, y in SQUARE], [[(o + x, o + y) for x, y in HOLE]])
    with pytest.raises(InvalidQueryError) as info:
        pmap.check_point((o + 5.25, o + 4.5), "start")
    assert "1000005.25" in str(info.value), str(info.value)


# -- inflation -----------------------------------------------------------------------------------


def _blocked(pmap: PolygonMap):
    return shapely.union_all([*pmap.obstacles, pmap.boundary.exterior])


@pytest.mark.parametrize(("name", "radius"), [("one_hole", 0.5), ("u_room", 0.4),
                                              ("random_12_2", 0.5), ("random_20_4", 1.5),
                                              ("touching_vertex", 0.3)])
def test_inflate_keeps_sampled_points_at_the_radius(name, radius):
    pmap = get_map(name)
    grown = pmap.inflate(radius)
    assert isinstance(grown, PolygonMap)
    assert grown.free_space.area < pmap.free_space.area
    assert pmap.free_space.covers(grown.free_space)
    pts = grown.sample_free(1500, seed=1)
    d = shapely.distance(_blocked(pmap), shapely.points(pts))
    assert d.min() >= radius * (1 - 1e-9)
    # and nothing much farther than the radius was lost: the true C-space is not far off
    true = pmap.free_space.buffer(-radius, quad_segs=64)
    assert grown.free_space.area >= 0.98 * true.area


@pytest.mark.parametrize(("name", "radius"), [("sharp_triangle", 1.0), ("random_12_2", 0.5)])
def test_inflate_keeps_its_whole_boundary_at_the_radius(name, radius):
    pmap = (PolygonMap(SQUARE, [[(3, 3), (7, 4), (3.5, 4.2)]]) if name == "sharp_triangle"
            else get_map(name))
    grown = pmap.inflate(radius)
    pts = shapely.get_coordinates(shapely.segmentize(grown.free_space.boundary, radius / 100))
    d = shapely.distance(_blocked(pmap), shapely.points(pts))
    assert d.min() >= radius * (1 - 1e-9), f"{d.min()} < {radius}"


@pytest.mark.parametrize(("name", "radius", "tol"), [("office", 0.05, None), ("office", 0.4, 1e-4),
                                                     ("random_12_2", 0.5, 1e-3),
                                                     ("cluttered", 1.0, None)])
def test_inflate_arcs_stay_within_the_chord_tolerance(name, radius, tol):
    pmap = polyplan.datasets.load(name) if name in polyplan.datasets.names() else get_map(name)
    grown = pmap.inflate(radius, chord_tolerance=tol)
    xmin, ymin, xmax, ymax = pmap.bounds
    tol = 1e-4 * max(xmax - xmin, ymax - ymin) if tol is None else tol
    pts = shapely.get_coordinates(shapely.segmentize(grown.free_space.boundary, radius / 50))
    d = shapely.distance(_blocked(pmap), shapely.points(pts))
    # Never nearer than the radius (clearance is never overstated), and never farther than
    # the radius and the tolerance (where the grown boundary meets an obstacle's own
    # boundary, as a pocket closes, the distance is the radius too).
    assert d.min() >= radius * (1 - 1e-9)
    assert d.max() <= radius + tol * (1 + 1e-6)


def test_inflate_vertices_grow_with_the_root_of_radius_over_tolerance():
    office = polyplan.datasets.load("office")
    assert len(office.vertices) == 200
    assert len(office.inflate(0.05).vertices) <= 600
    coarse = len(office.inflate(0.2, chord_tolerance=1e-2).vertices)
    fine = len(office.inflate(0.2, chord_tolerance=1e-4).vertices)
    assert coarse < fine <= 12 * coarse


@pytest.mark.parametrize("tol", [0, -1e-3, math.nan, math.inf, "1"])
def test_inflate_rejects_bad_chord_tolerance(tol):
    with pytest.raises(InvalidOptionError, match="chord_tolerance"):
        get_map("one_hole").inflate(0.5, chord_tolerance=tol)


def test_inflate_closes_narrow_passages():
    # two rooms joined by a corridor 1 wide
    pmap = PolygonMap(SQUARE, [_box(4, 0, 6, 4.5), _box(4, 5.5, 6, 10)])
    assert len(pmap.components) == 1
    res = VisibilityGraph(pmap).query((1, 5), (9, 5))
    assert res.ok
    open_ = pmap.inflate(0.45)
    assert len(open_.components) == 1
    assert VisibilityGraph(open_).query((1, 5), (9, 5)).ok
    shut = pmap.inflate(0.55)
    assert len(shut.components) == 2
    res = VisibilityGraph(shut).query((1, 5), (9, 5))
    assert res.status is polyplan.Status.NO_PATH


def test_inflate_keeps_passages_the_robot_fits_through():
    pmap = PolygonMap(SQUARE, [_box(4, 0, 6, 4.5), _box(4, 5.5, 6, 10)])
    shrunk = pmap.inflate(0.499)
    assert len(shrunk.components) == 1
    assert VisibilityGraph(shrunk).query((1, 5), (9, 5)).ok


def test_inflate_zero_is_identity_and_result_may_split():
    pmap = get_map("one_hole")
    assert pmap.inflate(0) is pmap
    assert pmap.inflate(0.0) is pmap
    split = pmap.inflate(2.0)  # only the four corner pockets stay
    assert len(split.components) == 4


@pytest.mark.parametrize("radius", [-1, -1e-9, math.nan, math.inf, "1", None])
def test_inflate_rejects_bad_radius(radius):
    with pytest.raises(InvalidOptionError, match="radius"):
        get_map("one_hole").inflate(radius)


def test_inflate_too_large_raises():
    with pytest.raises(InvalidOptionError, match="no free space"):
        get_map("one_hole").inflate(6.0)


def test_shortest_path_with_robot_radius_keeps_clearance():
    pmap = get_map("u_obstacle")
    s, t = (5, 5), (5, 1)  # from inside the U's pocket to below its base
    res = polyplan.shortest_path(pmap, s, t, robot_radius=0.4)
    assert res.ok
    line = shapely.LineString(res.path)
    assert line.distance(shapely.union_all(pmap.obstacles)) >= 0.4 * (1 - 1e-6)
    plain = polyplan.shortest_path(pmap, s, t)
    assert res.length >= plain.length


# -- random worlds -----------------------------------------------------------------------------


def test_random_world_is_reproducible():
    a = polyplan.random_world(10, seed=4)
    b = polyplan.random_world(10, seed=4)
    c = polyplan.random_world(10, seed=5)
    assert a.free_space.equals_exact(b.free_space, 0.0)
    assert not a.free_space.equals(c.free_space)
    assert a.name == "random_world(10, seed=4)"


@pytest.mark.parametrize(("n", "kinds"), [(0, ("convex",)), (1, ("star",)), (7, ("box",)),
                                          (25, ("convex", "star", "box"))])
def test_random_world_has_the_right_obstacles(n, kinds):
    pmap = polyplan.random_world(n, seed=2, size=50.0, kinds=kinds)
    assert len(pmap.obstacles) == n
    assert pmap.bounds == (0.0, 0.0, 50.0, 50.0)
    assert len(pmap.components) == 1
    inner = box(1, 1, 49, 49)  # the 2 % margin
    for obs in pmap.obstacles:
        assert inner.contains(obs)
    covered = sum(o.area for o in pmap.obstacles) / 50.0**2
    if n:
        assert 0.05 < covered < 0.5


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [({"n_obstacles": -1}, "n_obstacles"), ({"n_obstacles": 2.5}, "n_obstacles"),
     ({"n_obstacles": "3"}, "n_obstacles"), ({"size": 0}, "size"),
     ({"size": math.nan}, "size"), ({"size": -5}, "size"), ({"coverage": 0}, "coverage"),
     ({"coverage": 0.7}, "coverage"), ({"coverage": math.nan}, "coverage"),
     ({"kinds": ("triangle",)}, "triangle"), ({"kinds": ()}, "kinds")],
)
def test_random_world_validates_arguments(kwargs, word):
    args = {"n_obstacles": 3, **kwargs}
    n = args.pop("n_obstacles")
    with pytest.raises(InvalidOptionError, match=word):
        polyplan.random_world(n, seed=0, **args)


def test_random_world_places_few_obstacles_at_the_default_coverage():
    for seed in (16, 39, 74):
        assert len(polyplan.random_world(2, seed=seed).obstacles) == 2


def test_random_world_coverage_out_of_range_raises():
    with pytest.raises(InvalidOptionError, match="coverage"):
        polyplan.random_world(40, seed=0, coverage=0.6)


def test_repr_and_components_of_a_shipped_style_map():
    pmap = get_map("two_components")
    assert len(pmap.components) == 2
    assert all(isinstance(c, Polygon) for c in pmap.components)
    assert len(pmap.obstacles) == 2 and "2 obstacles" in repr(pmap)


def test_path_objects_are_accepted(tmp_path):
    path = Path(tmp_path) / "p.geojson"
    path.write_text(json.dumps(GEOJSON_POLYGON))
    assert PolygonMap.from_geojson(path).obstacles[0].area == pytest.approx(4.0)


def test_a_point_in_the_margin_of_an_inflated_map_is_told_its_clearance():
    pmap = PolygonMap(SQUARE, [_box(4, 4, 6, 6)])
    robot = pmap.inflate(0.5)
    with pytest.raises(InvalidQueryError, match=r"start \(5\.0, 3\.7\) is 0\.3 from obstacle 0, "
                                                r"closer than robot_radius 0\.5"):
        robot.check_point((5.0, 3.7), "start")
    with pytest.raises(InvalidQueryError, match=r"goal \(9\.8, 5\.0\) is 0\.2 from the boundary"):
        polyplan.shortest_path(pmap, (1, 1), (9.8, 5.0), robot_radius=0.5)
    # Inside the obstacle itself the old message stands.
    with pytest.raises(InvalidQueryError, match="lies inside obstacle 0"):
        robot.check_point((5.0, 5.0), "start")
    assert pmap.clearance_at((5.0, 3.0)) == (1.0, "obstacle 0")
