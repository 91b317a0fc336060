"""PolygonMap at the limits of its tolerance: sub-tolerance slivers and far-off coordinates.

A part of the free space narrower than ``MIN_FEATURE`` tolerances is removed with a
``SliverWarning`` (then every exact planner agrees on every query), and coordinates whose float
spacing exceeds a quarter of the tolerance get a ``PrecisionWarning``.
"""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest
import shapely
from helpers.corpus import SQUARE, _box
from hypothesis import given, settings
from hypothesis import strategies as st

import polyplan
from polyplan import InvalidMapError, PolygonMap
from polyplan.maps import polygon_map
from polyplan.maps.polygon_map import MIN_FEATURE, PrecisionWarning, SliverWarning

EXACT = ("visibility_graph", "minimal_construct", "polyanya", "goal_field")


def build(*args, **kwargs) -> tuple[PolygonMap, list[warnings.WarningMessage]]:
    """The map and every warning its construction gave."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        pmap = PolygonMap(*args, **kwargs)
    return pmap, list(caught)


def sliver_messages(caught) -> list[str]:
    return [str(w.message) for w in caught if issubclass(w.category, SliverWarning)]


def assert_exact_planners_agree(pmap: PolygonMap, n: int = 40, seed: int = 1,
                                queries=()) -> None:
    """Every exact planner gives the visibility graph's length (NO_PATH alike)."""
    planners = {name: polyplan.PLANNERS[name](pmap) for name in EXACT}
    pts = pmap.sample_free(2 * n, seed=seed)
    for s, t in [*queries, *zip(map(tuple, pts[::2]), map(tuple, pts[1::2]))]:
        lengths = {name: p.query(s, t).length for name, p in planners.items()}
        best = lengths["visibility_graph"]
        for name, length in lengths.items():
            if math.isinf(best):
                assert math.isinf(length), (name, s, t, lengths)
            else:
                assert length == pytest.approx(best, rel=1e-9, abs=1e-9), (name, s, t, lengths)


def vertex_set(pmap: PolygonMap) -> set[tuple[float, float]]:
    return {tuple(v) for v in pmap.vertices.tolist()}


def slanted_pair(w: float) -> list[np.ndarray]:
    """Two triangles along the line (3, 3)-(7, 6.3), ``w`` apart across it (overlapping by
    ``-w`` when negative): the fuzzing case where the planners disagreed."""
    p, q = np.array([3.0, 3.0]), np.array([7.0, 6.3])
    d = (q - p) / np.linalg.norm(q - p)
    n = np.array([-d[1], d[0]])
    below = [p, q, p - 1.5 * n + 2 * d]
    above = [p + w * n, q + w * n, p + 2 * n + 2.2 * d]
    return [np.array(below), np.array(above)]


# -- slivers: reproducers --------------------------------------------------------------------


def test_a_corridor_one_tolerance_wide_between_two_walls_is_closed():
    pmap, caught = build(SQUARE, [_box(4, 0, 6, 5), _box(4, 5 + 1e-8, 6, 10)])
    (message,) = sliver_messages(caught)
    assert "removed 1 part(s) of the free space narrower than 1e-07" in message
    assert "a gap 1e-08 wide between obstacle 0 and obstacle 1 at (4, 5.000000005)" in message
    assert "widen it to at least 1e-07" in message
    # The walls are one wall now, at exactly the coordinates given.
    assert len(pmap.components) == 2 and len(pmap.obstacles) == 1
    assert vertex_set(pmap) == {(0, 0), (4, 0), (4, 10), (0, 10), (6, 0), (10, 0), (10, 10),
                                (6, 10)}
    assert_exact_planners_agree(pmap, queries=[((1, 5), (9, 5)), ((1, 1), (1, 9))])
    assert polyplan.VisibilityGraph(pmap).query((1, 5), (9, 5)).status is polyplan.Status.NO_PATH


@pytest.mark.parametrize("w", [1e-10, 1e-9, 1e-8, 3e-8])
def test_a_slanted_corridor_below_the_tolerance_is_closed_and_the_planners_agree(w):
    # Before: 17 of 150 queries disagreed at w = 1e-8 (up to 25 % in length).
    pmap, caught = build(SQUARE, slanted_pair(w))
    (message,) = sliver_messages(caught)
    assert "between obstacle 0 and obstacle 1" in message
    assert len(pmap.obstacles) == 1
    assert_exact_planners_agree(pmap, n=150)


@pytest.mark.parametrize("w", [1e-10, 1e-8, 2e-8, 3e-8])
def test_obstacles_overlapping_by_a_hair_leave_no_zigzag(w):
    # The union of two triangles overlapping by w leaves clusters of vertices a few
    # tolerances apart at the ends of the overlap; before, Polyanya's mesh raised "cells
    # must not overlap" at 3e-8 and paths differed by up to 34 %.
    pmap, _ = build(SQUARE, slanted_pair(-w))
    assert len(pmap.obstacles) == 1
    V = pmap.vertices
    gaps = np.hypot(*(V[pmap.vertex_next] - V).T)
    assert gaps.min() >= MIN_FEATURE * pmap.tolerance
    assert_exact_planners_agree(pmap, n=150)


@pytest.mark.parametrize("w", [1e-10, 1e-9, 5e-8])
def test_a_notch_into_an_obstacle_is_filled(w):
    box_with_notch = [(4, 4), (6, 4), (6, 5), (4.5, 5 + w / 2), (6, 5 + w), (6, 6), (4, 6)]
    pmap, caught = build(SQUARE, [box_with_notch])
    (message,) = sliver_messages(caught)
    assert f"a crack {w:.3g} wide in obstacle 0 at (6, " in message
    assert vertex_set(pmap) == {(0, 0), (10, 0), (10, 10), (0, 10), (4, 4), (6, 4), (6, 6),
                                (4, 6)}
    assert_exact_planners_agree(pmap, queries=[((8, 5), (3, 5)), ((5, 8), (5, 2))])


@pytest.mark.parametrize("w", [1e-10, 1e-8])
def test_a_spike_thinner_than_the_tolerance_stays_and_blocks(w):
    # An obstacle that thin is harmless: a segment crosses both of its edges, however close.
    spiked = [(4, 4), (6, 4), (6, 5), (9, 5 + w / 2), (6, 5 + w), (6, 6), (4, 6)]
    pmap, caught = build(SQUARE, [spiked])
    assert not sliver_messages(caught)
    assert (9, 5 + w / 2) in vertex_set(pmap)
    assert not pmap.segments_free((8, 2), (8, 8))[0]
    assert_exact_planners_agree(pmap, queries=[((8, 2), (8, 8)), ((9.5, 2), (9.5, 8))])


def test_an_obstacle_overlapping_the_boundary_by_a_hair_is_clipped_exactly():
    pmap, caught = build(SQUARE, [_box(-1e-10, 4, 6, 6)])
    assert not caught
    assert vertex_set(pmap) == {(0, 0), (10, 0), (10, 10), (0, 10), (0, 4), (6, 4), (6, 6),
                                (0, 6)}
    assert_exact_planners_agree(pmap, queries=[((1, 2), (1, 8))])


def test_an_obstacle_a_hair_inside_the_boundary_joins_it():
    pmap, caught = build(SQUARE, [_box(1e-10, 4, 6, 6)])
    (message,) = sliver_messages(caught)
    assert "a gap 1e-10 wide between the boundary and obstacle 0 at (5e-11, " in message
    # The obstacle's corners become the corners of the boundary there.
    assert vertex_set(pmap) == {(0, 0), (10, 0), (10, 10), (0, 10), (1e-10, 4), (6, 4), (6, 6),
                                (1e-10, 6)}
    assert_exact_planners_agree(pmap, queries=[((1, 2), (1, 8))])


def test_the_warning_names_the_input_obstacles():
    far, left, right = _box(1, 1, 2, 2), _box(3, 6, 4, 8), _box(4 + 2e-9, 6, 5, 8)
    _, caught = build(SQUARE, [far, left, right])
    (message,) = sliver_messages(caught)
    assert "a gap 2e-09 wide between obstacle 1 and obstacle 2 at (4.000000001, " in message


def test_a_micro_bevel_at_a_corner_is_merged_silently():
    # A corner cut by an edge 0.6 tolerances long: the planners disagreed by 18 % around it.
    a, b, c = np.array([3.0, 3.5]), np.array([7.3, 3.2]), np.array([5.1, 6.8])
    u, v = (b - a) / np.linalg.norm(b - a), (c - a) / np.linalg.norm(c - a)
    # In this order the topology-preserving simplifier kept the bevel.
    bevelled = [b, c, a + 3e-9 * v, a + 3e-9 * u]
    pmap, caught = build(SQUARE, [bevelled])
    assert not caught
    assert len(pmap.vertices) == 4 + 3
    assert_exact_planners_agree(pmap, n=60)


def test_a_sliver_that_cannot_be_removed_raises_naming_it(monkeypatch):
    monkeypatch.setattr(polygon_map, "_sliver_patch",
                        lambda *args: (shapely.Polygon(), []))
    # Either end of the corridor may be named.
    with pytest.raises(InvalidMapError, match=re.escape(
            "the free space has a gap 1e-08 wide between obstacle 0 and obstacle 1 at (")
            + "[46]" + re.escape(
            ", 5.000000005), narrower than 1e-07 (10 times the map's tolerance, EPS x extent), "
            "and it cannot be removed; widen it to at least 1e-07 or close it")):
        PolygonMap(SQUARE, [_box(4, 0, 6, 5), _box(4, 5 + 1e-8, 6, 10)])


def test_a_passage_wider_than_the_minimum_stays():
    wide = 1.01 * MIN_FEATURE * 1e-8
    pmap, caught = build(SQUARE, [_box(4, 0, 6, 5), _box(4, 5 + wide, 6, 10)])
    assert not caught
    assert len(pmap.components) == 1
    assert polyplan.VisibilityGraph(pmap).query((1, 5), (9, 5 + wide / 2)).ok


@settings(max_examples=15, deadline=None, derandomize=True)
@given(log_w=st.floats(-2.0, 1.5), sign=st.sampled_from([-1.0, 1.0]),
       seed=st.integers(0, 10_000))
def test_property_hairline_gaps_and_overlaps_leave_the_planners_agreeing(log_w, sign, seed):
    rng = np.random.default_rng(seed)
    p, q = rng.uniform(3, 5, 2), rng.uniform(5, 7, 2)
    d = (q - p) / np.linalg.norm(q - p)
    n = np.array([-d[1], d[0]])
    L = float(np.linalg.norm(q - p))
    w = sign * 10.0 ** log_w * 1e-8  # the map's tolerance is 1e-8
    below = [p, q, p + L * rng.uniform(0.2, 0.8) * d - rng.uniform(1, 3) * n]
    above = [p + w * n, q + w * n, p + L * rng.uniform(0.2, 0.8) * d + rng.uniform(1, 3) * n]
    pmap, _ = build(SQUARE, [below, above])
    assert_exact_planners_agree(pmap, n=30, seed=seed)


# -- slivers: maps that have none ------------------------------------------------------------


@pytest.mark.parametrize("name", polyplan.datasets.names())
def test_shipped_maps_build_without_warnings(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        polyplan.datasets.load(name).inflate(0.2)


@pytest.mark.parametrize(("k", "seed", "size"), [(10, 1, 100.0), (40, 2, 100.0), (80, 3, 100.0),
                                                 (20, 5, 1.0), (20, 6, 1e4)])
def test_random_worlds_build_without_warnings(k, seed, size):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        polyplan.random_world(k, seed=seed, size=size).inflate(size / 100)


# -- large coordinates ------------------------------------------------------------------------


def _moved_square(offset: float, extent: float) -> list[tuple[float, float]]:
    return [(offset + x * extent / 10, offset + y * extent / 10) for x, y in SQUARE]


@pytest.mark.parametrize(("offset", "extent", "warns"), [
    (0.0, 1.0, False),
    (1e6, 1.0, False),  # floats 1.2e-10 apart, the tolerance 1e-9: still fine
    (1e8, 100.0, False),  # floats 1.5e-8 apart, the tolerance 1e-7
    (-1e6, 1.0, False),
    (1e7, 1.0, True),  # floats 1.9e-9 apart: more than the tolerance itself
    (1e12, 1.0, True),
    (-1e12, 1.0, True),
])
def test_precision_warning_when_the_offset_eats_the_tolerance(offset, extent, warns):
    hole = [(offset + x * extent / 10, offset + y * extent / 10) for x, y in _box(4, 4, 6, 6)]
    pmap, caught = build(_moved_square(offset, extent), [hole])
    got = [str(w.message) for w in caught if issubclass(w.category, PrecisionWarning)]
    assert bool(got) is warns
    if warns:
        big = abs(offset) + (extent if offset > 0 else 0.0)
        spacing = float(np.spacing(big))
        (message,) = got
        assert f"coordinates reach {big:.6g}, where floats are {spacing:.3g} apart" in message
        assert f"tolerance {pmap.tolerance:.3g}" in message
        assert "subtract an origin near the map" in message
    assert not sliver_messages(caught)


def test_precision_warning_names_the_map():
    o = 1e12
    with pytest.warns(PrecisionWarning, match="PolygonMap 'far away': coordinates reach 1e\\+12"):
        PolygonMap(_moved_square(o, 1.0), name="far away")


def _square_geojson(x0, y0, side):
    ring = [[x0, y0], [x0 + side, y0], [x0 + side, y0 + side], [x0, y0 + side], [x0, y0]]
    return {"type": "Polygon", "coordinates": [ring]}


def test_lon_lat_geojson_warns_that_lengths_are_degrees():
    floor = _square_geojson(-122.4194, 37.7749, 0.0004)  # a 35 m floor plan in San Francisco
    with pytest.warns(polyplan.GeographicWarning, match="longitude and latitude.*project"):
        polyplan.PolygonMap.from_geojson(floor)


@pytest.mark.parametrize(("x0", "y0", "side"), [(0, 0, 4), (-2, -2, 4), (0, 0, 30),
                                                (500_000, 4_000_000, 30), (150, 80, 20)])
def test_metric_geojson_does_not_warn(x0, y0, side):
    with warnings.catch_warnings():
        warnings.simplefilter("error", polyplan.GeographicWarning)
        polyplan.PolygonMap.from_geojson(_square_geojson(x0, y0, side))
