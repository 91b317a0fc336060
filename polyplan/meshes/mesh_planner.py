"""The base of the planners that search a navigation mesh.

A mesh planner's cells cover the map's closed free space to its tolerance, so locating the
query's ends in the mesh (which the search needs anyway) is the free-space test:
:class:`MeshPlanner` checks only that the ends are numbers, and the planner's ``_plan``
locates them with ``self.mesh.locate_ends(s, t, self.pmap)``, which asks the map to word
the error for an end in no cell ("lies inside obstacle 3", ...). One shapely test per end
less than :class:`~polyplan.PolygonPlanner`'s check, on every query.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from polyplan.core import check_xy
from polyplan.planning import PolygonPlanner

__all__ = ["MeshPlanner"]


class MeshPlanner(PolygonPlanner):
    """A :class:`~polyplan.PolygonPlanner` whose ``_plan`` locates its ends in
    ``self.mesh`` (see the module).

    Examples
    --------
    >>> import polyplan
    >>> issubclass(polyplan.Polyanya, MeshPlanner), issubclass(polyplan.VisibilityGraph,
    ...                                                      MeshPlanner)
    (True, False)
    """

    def _check_ends(self, start: Any, goal: Any) -> tuple[np.ndarray, np.ndarray]:
        return check_xy(start, "start"), check_xy(goal, "goal")
