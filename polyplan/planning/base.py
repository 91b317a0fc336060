"""The base of every polygon planner: the map check, the query ends, the result.

A polygon planner subclasses :class:`PolygonPlanner`, builds everything in its constructor
(after ``super().__init__(pmap)``), and implements ``_plan(s, t, budget)``, which gets the
validated start and goal as float arrays of shape (2,) and returns a
:class:`~polyplan.core.planner.Plan`. The base turns that into a
:class:`~polyplan.PlanResult` whose path starts and ends at the exact query points, with the
query's time; :meth:`~polyplan.core.planner.PlannerBase.query` is the template.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import shapely

from polyplan.core.planner import Plan, PlannerBase
from polyplan.core.result import PlanResult, SearchStats, Status, path_length, unchecked
from polyplan.core.validation import as_xy, check_type
from polyplan.maps.polygon_map import PolygonMap

__all__ = ["PolygonPlanner", "check_map"]

_NO_POINTS = np.empty((0, 2))
_NO_POINTS.setflags(write=False)  # shared by every unsolved result: empty and read-only


def check_map(pmap: Any) -> PolygonMap:
    """``pmap`` itself; raise :class:`~polyplan.InvalidOptionError` unless it is a
    :class:`~polyplan.PolygonMap`."""
    # polyplan does not import gridbridge, so a grid is told by its type's name.
    fix = ("vectorise the grid first: gridbridge.vectorize(grid)"
           if type(pmap).__name__ == "OccupancyGrid" else
           "build one with PolygonMap(boundary, obstacles) or polyplan.datasets.load(name)")
    return check_type("pmap", pmap, PolygonMap, "a polyplan.PolygonMap", fix)


class PolygonPlanner(PlannerBase):
    """Base class of the planners on a :class:`~polyplan.PolygonMap`.

    Parameters
    ----------
    pmap : PolygonMap
        The map; it is not copied.

    Examples
    --------
    A planner that answers only goals in sight:

    >>> import polyplan
    >>> from polyplan.core import Plan, Status
    >>> class InSight(polyplan.PolygonPlanner):
    ...     name = "in_sight"
    ...     def _plan(self, s, t, budget):
    ...         if self.pmap.segments_free(s, t)[0]:
    ...             return Plan.straight(s, t)
    ...         return Plan(Status.NO_PATH)
    >>> pmap = polyplan.PolygonMap([(0, 0), (4, 0), (4, 4), (0, 4)])
    >>> InSight(pmap).query((1, 1), (3, 2)).length == 5 ** 0.5
    True
    """

    def __init__(self, pmap: PolygonMap) -> None:
        self.pmap = check_map(pmap)
        # The map's prepared free space in a 0-d object array: given a geometry, shapely's
        # point predicates prepare it again on every call, which costs six times the test.
        self._free_space = np.empty((), dtype=object)
        self._free_space[()] = self.pmap.free_space

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.pmap!r})"

    def _free(self, x: Any, y: Any) -> Any:
        """Whether points lie in the closed free space (``pmap.contains``' first test): True
        for every point ``pmap.check_point`` takes but those within the map's tolerance
        outside it, which the caller must send there."""
        return shapely.intersects_xy(self._free_space, x, y)

    def _check_ends(self, start: Any, goal: Any) -> tuple[np.ndarray, np.ndarray]:
        # Both points in one test of the closed free space: the common case costs one
        # shapely call, and no argument checks beyond the two pairs of numbers.
        s, t = as_xy(start), as_xy(goal)
        if s is not None and t is not None and self._free(np.array((s[0], t[0])),
                                                         np.array((s[1], t[1]))).all():
            return s, t
        # The per-point checks word the errors (and take a point within the tolerance).
        return self.pmap.check_point(start, "start"), self.pmap.check_point(goal, "goal")

    def _finish(self, plan: Plan, s: np.ndarray, t: np.ndarray, elapsed: float) -> PlanResult:
        # Every value below is already what the frozen classes' checks would make of it.
        stats = unchecked(SearchStats, {"expansions": plan.expansions,
                                        "generated": plan.generated, "time_s": elapsed,
                                        "extra": plan.extra})
        if plan.status is not Status.SOLVED:
            return unchecked(PlanResult, {"status": plan.status, "path": _NO_POINTS,
                                          "length": math.inf, "planner": self.name,
                                          "stats": stats})
        if plan.length is not None:  # Plan.from_kernel: a finished path of the kernel's own
            path = plan.path
            length = plan.length
        else:
            path = np.array(plan.path, dtype=float)
            if path.ndim != 2:
                path = path.reshape(-1, 2).copy()
            if path.shape[1] != 2 or len(path) < 2:
                return PlanResult.solved(path, self.name, stats)  # raises, saying why
            # The exact query points, not their round trip through a kernel or an overlay.
            path[0], path[-1] = s, t
            length = path_length(path)
        path.setflags(write=False)  # owned and read-only: the result keeps it uncopied
        return unchecked(PlanResult, {"status": Status.SOLVED, "path": path,
                                      "length": length, "planner": self.name,
                                      "stats": stats})
