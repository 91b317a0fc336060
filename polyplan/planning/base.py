"""The base of every polygon planner: the map check, the query ends, the result.

A polygon planner subclasses :class:`PolygonPlanner`, builds everything in its constructor
(after ``super().__init__(pmap)``), and implements ``_plan(s, t, budget)``, which gets the
validated start and goal as float arrays of shape (2,) and returns a
:class:`~polyplan.core.planner.Plan`. The base turns that into a
:class:`~polyplan.PlanResult` whose path starts and ends at the exact query points, with the
query's time; :meth:`~polyplan.core.planner.PlannerBase.query` is the template.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from polyplan.core.planner import Plan, PlannerBase
from polyplan.core.result import PlanResult, SearchStats, Status
from polyplan.core.validation import check_type
from polyplan.maps.polygon_map import PolygonMap

__all__ = ["PolygonPlanner", "check_map"]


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

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.pmap!r})"

    def _check_ends(self, start: Any, goal: Any) -> tuple[np.ndarray, np.ndarray]:
        # Both points in one vectorised test: the common case costs one shapely call.
        try:
            pts = np.array([start, goal], dtype=float)
        except (TypeError, ValueError):
            pts = None
        if pts is not None and pts.shape == (2, 2) and np.isfinite(pts).all() \
                and self.pmap.contains(pts).all():
            return pts[0], pts[1]
        # The per-point checks word the errors.
        return self.pmap.check_point(start, "start"), self.pmap.check_point(goal, "goal")

    def _finish(self, plan: Plan, s: np.ndarray, t: np.ndarray, elapsed: float) -> PlanResult:
        stats = SearchStats(plan.expansions, plan.generated, elapsed, plan.extra)
        if plan.status is not Status.SOLVED:
            return PlanResult.failed(plan.status, self.name, stats)
        path = np.array(plan.path, dtype=float)
        if path.ndim != 2:
            path = path.reshape(-1, 2).copy()
        # The exact query points, not their round trip through a kernel or an overlay.
        path[0], path[-1] = s, t
        path.setflags(write=False)  # owned and read-only: the result keeps it uncopied
        return PlanResult.solved(path, self.name, stats)
