"""Both registries at once: one name lookup across polyplan's and gridbridge's planners, and
the warm-up every timed comparison runs first.

The first query of a planner class in a process pays for loading (or compiling) its numba
kernels: 10-50 ms from the cache, minutes when numba compiles. :func:`warm_up` pays it on a
tiny map once per class, so that no reported query or build time includes it; the CLI, the
grid comparison and the bench harness all use it.
"""

from __future__ import annotations

import time
from collections.abc import Iterable

import numpy as np

import polyplan
from gridbridge.grid import OccupancyGrid
from gridbridge.planners.base import PLANNERS, GridPlanner
from polyplan.errors import InvalidOptionError, PolyplanError
from polyplan.maps.polygon_map import PolygonMap

__all__ = ["planner_class", "warm_up"]

#: Seconds the first query of each class took (its kernels' loading), per process.
_FIRST: dict[type, float] = {}


def planner_class(name: str) -> type:
    """The planner class registered as ``name`` in either registry.

    Raises
    ------
    InvalidOptionError
        For a name in neither; the message lists both.

    Examples
    --------
    >>> planner_class("astar").__name__, planner_class("polyanya").__name__
    ('AStar', 'Polyanya')
    """
    if name in polyplan.PLANNERS:
        return polyplan.PLANNERS[name]
    if name in PLANNERS:
        return PLANNERS[name]
    raise InvalidOptionError(f"unknown planner {name!r}; choose one of {sorted(polyplan.PLANNERS)}"
                             f" (polygon maps) or {sorted(PLANNERS)} (grids)")


def warm_up(classes: Iterable[type] = ()) -> dict[type, float]:
    """Build each planner class and answer one query on a tiny map, the first time in this
    process; returns the seconds each one's first query took (default: every grid planner).

    Examples
    --------
    >>> first = warm_up([planner_class("astar")])
    >>> first[planner_class("astar")] >= 0.0
    True
    """
    tiny_grid = OccupancyGrid(np.zeros((4, 4), bool))
    tiny_map = PolygonMap([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (3, 1), (3, 3), (1, 3)]])
    out = {}
    for cls in classes or PLANNERS.values():
        if cls not in _FIRST:
            t0 = time.perf_counter()
            try:
                cls(tiny_grid if issubclass(cls, GridPlanner) else tiny_map).query(
                    (0.5, 0.5), (3.5, 3.5))
            except PolyplanError:
                pass  # the timed run reports what this planner makes of the real map
            _FIRST[cls] = time.perf_counter() - t0
        out[cls] = _FIRST[cls]
    return out
