"""Both registries at once: one name lookup across polyplan's and gridbridge's planners, and
the warm-up every timed comparison runs first.

The first query of a planner class in a process pays for loading (or compiling) its numba
kernels: 10-50 ms from the cache, minutes when numba compiles. :func:`warm_up` pays it on a
tiny map once per class, so that no reported query or build time includes it; the CLI, the
grid comparison and the bench harness all use it.
"""

from __future__ import annotations

import os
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


#: A first query slower than this means numba is compiling, not loading from its cache.
_COLD_S = 1.0

#: The class a first run probes the cache with when it is among those to warm: its kernels
#: compile in about 3 s (so a cold cache shows) and serve most grid planners (the shared
#: best-first search), where probing with the first class could mean 45 s of compiling in
#: this process before the children start.
_PROBE = "astar"

#: Classes whose kernels compile longest, measured on a cold cache (seconds on one core:
#: the visibility graph 18 and Minimal Construct 18, which share the shadow scan, so one
#: child compiles both; HPA* 21, Polyanya 13, experience graphs 12, the Voronoi roadmap 11;
#: ``python benchmarks/first_run.py --serial``).
#: The children take them first, so that no long compile starts last.
_SLOW = (("visibility_graph", "minimal_construct"), ("hpa_star",), ("polyanya",),
         ("egraph",), ("voronoi_roadmap",))


def warm_up(classes: Iterable[type] = (), *, workers: int | None = None
            ) -> dict[type, float]:
    """Build each planner class and answer one query on a tiny map, the first time in this
    process; returns the seconds each one's first query took (default: every grid planner).

    When the probe class (:data:`_PROBE`, A*, when it is among them; else the first) turns
    out to be compiling (the first run after an install: numba's cache is empty), the others
    are compiled in up to ``workers`` child processes at once (default: the machine's cores,
    at most 4), the slowest first (:data:`_SLOW`), each filling numba's cache for its
    classes, and then loaded here from the cache: the first run waits about one core's share
    of the compile time instead of all of it. With ``workers=1``, or when no child process
    can be started, everything compiles here.

    Examples
    --------
    >>> first = warm_up([planner_class("astar")])
    >>> first[planner_class("astar")] >= 0.0
    True
    """
    todo = [cls for cls in (classes or PLANNERS.values()) if cls not in _FIRST]
    if todo:
        probe = next((cls for cls in todo if cls.name == _PROBE), todo[0])
        _warm_here([probe])
        rest = [cls.name for cls in todo if cls is not probe]
        n = min(workers or os.cpu_count() or 1, 4, len(rest))
        if _FIRST[probe] > _COLD_S and n > 1:
            _warm_in_children(_tasks(rest), n)
        _warm_here(todo)
    return {cls: _FIRST[cls] for cls in (classes or PLANNERS.values())}


def _tasks(names: list[str]) -> list[tuple[str, ...]]:
    """The children's tasks for these planner names: the :data:`_SLOW` groups first (those
    present), then one task per other name, in order."""
    left = list(names)
    tasks = []
    for group in _SLOW:
        got = tuple(name for name in group if name in left)
        if got:
            tasks.append(got)
            left = [name for name in left if name not in got]
    return tasks + [(name,) for name in left]


def _warm_here(classes: Iterable[type]) -> None:
    tiny_grid = OccupancyGrid(np.zeros((4, 4), bool))
    tiny_map = PolygonMap([(0, 0), (4, 0), (4, 4), (0, 4)], [[(1, 1), (3, 1), (3, 3), (1, 3)]])
    for cls in classes:
        if cls not in _FIRST:
            t0 = time.perf_counter()
            try:
                cls(tiny_grid if issubclass(cls, GridPlanner) else tiny_map).query(
                    (0.5, 0.5), (3.5, 3.5))
            except PolyplanError:
                pass  # the timed run reports what this planner makes of the real map
            _FIRST[cls] = time.perf_counter() - t0


def _warm_in_children(tasks: list[tuple[str, ...]], workers: int) -> bool:
    """Compile the named planners' kernels into numba's cache from ``workers`` child
    processes, one task (a tuple of names, compiled in one process) at a time, in order;
    whether they all finished. A failure here only costs time: the caller then compiles
    what is missing itself."""
    import concurrent.futures
    import multiprocessing

    try:
        with concurrent.futures.ProcessPoolExecutor(
                workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            return all(pool.map(_warm_by_name, tasks))
    except Exception:  # noqa: BLE001 - any failure falls back to compiling in-process
        return False


def _warm_by_name(names: tuple[str, ...]) -> bool:
    _warm_here([planner_class(name) for name in names])
    return True
