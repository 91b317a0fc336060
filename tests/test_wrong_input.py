"""Every public constructor and query, fed wrong types and values, raises one of the
documented errors (the PolyplanError family) or succeeds; nothing escapes from deep inside
numpy, shapely or numba.

The values come from hypothesis: wrong types (None, strings, dicts, objects, bools), bad
numbers (NaN, infinities, negatives, 1e308, huge integers) and wrongly shaped arrays, in
every argument position of each call.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gridbridge
import polyplan
from polyplan import PolyplanError

SQUARE = [(0, 0), (10, 0), (10, 10), (0, 10)]
PMAP = polyplan.PolygonMap(SQUARE, [[(4, 4), (6, 4), (6, 6), (4, 6)]])
GRID = gridbridge.OccupancyGrid(np.zeros((6, 8), bool))

numbers = st.sampled_from([math.nan, math.inf, -math.inf, -1, -1e-300, 0, 1e308, -1e308,
                           2**70, 0.5, 3])
wrong = st.one_of(
    st.none(), st.booleans(), st.text(max_size=4), numbers,
    st.just({}), st.just({"type": "Polygon"}), st.just(object()), st.just([]),
    st.just([[1, 2, 3]]), st.just([(0, 0), (1,)]), st.just(np.full((2, 3), np.nan)),
    st.just([(0, 0), (1, 1)]), st.just(np.array([math.nan, 1.0])), st.just((1e308, -1e308)),
    st.lists(numbers, min_size=1, max_size=3),
)


def _calls():
    """(name, function of one wrong value) for each public entry point and argument."""
    good_start, good_goal = (1.0, 1.0), (9.0, 9.0)
    yield "PolygonMap(boundary)", lambda v: polyplan.PolygonMap(v)
    yield "PolygonMap(obstacles)", lambda v: polyplan.PolygonMap(SQUARE, v)
    yield "PolygonMap(name)", lambda v: polyplan.PolygonMap(SQUARE, name=v)
    yield "PolygonMap.from_geojson", lambda v: polyplan.PolygonMap.from_geojson(v)
    yield "PolygonMap.from_wkt", lambda v: polyplan.PolygonMap.from_wkt(v)
    yield "PolygonMap.inflate", lambda v: PMAP.inflate(v)
    yield "PolygonMap.sample_free", lambda v: PMAP.sample_free(v)
    yield "PolygonMap.check_point", lambda v: PMAP.check_point(v)
    yield "random_world(n)", lambda v: polyplan.random_world(v, seed=1)
    yield "random_world(seed)", lambda v: polyplan.random_world(3, seed=v)
    yield "random_world(size)", lambda v: polyplan.random_world(3, seed=1, size=v)
    yield "NavMesh(vertices)", lambda v: polyplan.NavMesh(v, [[0, 1, 2]])
    yield "NavMesh(cells)", lambda v: polyplan.NavMesh([(0, 0), (1, 0), (0, 1)], v)
    yield "shortest_path(robot_radius)", lambda v: polyplan.shortest_path(
        PMAP, good_start, good_goal, robot_radius=v)
    yield "OccupancyGrid(blocked)", lambda v: gridbridge.OccupancyGrid(v)
    yield "OccupancyGrid(resolution)", lambda v: gridbridge.OccupancyGrid(
        np.zeros((2, 2), bool), resolution=v)
    yield "OccupancyGrid(origin)", lambda v: gridbridge.OccupancyGrid(
        np.zeros((2, 2), bool), origin=v)
    yield "OccupancyGrid.inflate", lambda v: GRID.inflate(v)
    yield "OccupancyGrid.is_free_point", lambda v: GRID.is_free_point(v)
    yield "rasterize(resolution)", lambda v: gridbridge.rasterize(PMAP, v)
    yield "rasterize(robot_radius)", lambda v: gridbridge.rasterize(PMAP, 1.0, robot_radius=v)
    yield "navigate(max_steps)", lambda v: gridbridge.navigate(GRID, (0.5, 0.5), (7.5, 5.5),
                                                               max_steps=v)
    yield "navigate(sensor_radius)", lambda v: gridbridge.navigate(
        GRID, (0.5, 0.5), (7.5, 5.5), sensor_radius=v)
    yield "DStarLite(goal)", lambda v: gridbridge.DStarLite(GRID, v)
    for name, cls in polyplan.PLANNERS.items():
        planner = cls(PMAP)
        yield f"{name}(pmap)", lambda v, cls=cls: cls(v)
        yield f"{name}.query(start)", lambda v, p=planner: p.query(v, good_goal)
        yield f"{name}.query(goal)", lambda v, p=planner: p.query(good_start, v)
        yield f"{name}.query(max_expansions)", lambda v, p=planner: p.query(
            good_start, good_goal, max_expansions=v)
    for name, cls in gridbridge.PLANNERS.items():
        planner = cls(GRID)
        yield f"{name}(grid)", lambda v, cls=cls: cls(v)
        yield f"{name}(connectivity)", lambda v, cls=cls: cls(GRID, connectivity=v)
        yield f"{name}.query(start)", lambda v, p=planner: p.query(v, (7.5, 5.5))
        yield f"{name}.query(max_expansions)", lambda v, p=planner: p.query(
            (0.5, 0.5), (7.5, 5.5), max_expansions=v)


CALLS = dict(_calls())


@pytest.mark.parametrize("name", sorted(CALLS))
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(value=wrong)
def test_wrong_input_raises_a_documented_error(name, value):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # warnings are allowed; exceptions must be typed
        try:
            CALLS[name](value)
        except PolyplanError as exc:
            assert str(exc), "an error must say what is wrong"
        except Exception as exc:  # noqa: BLE001 - any other exception is the failure looked for
            pytest.fail(f"{name}({value!r:.60}) raised {type(exc).__name__}: {exc}")
