"""A* on an occupancy grid: the best-first search of :mod:`gridbridge.planners.best_first`
with the rule's consistent heuristic (octile for 8-connectivity, Manhattan for 4)."""

from __future__ import annotations

from typing import ClassVar

from gridbridge.planners.base import CellPlan, GridPlanner, register
from gridbridge.planners.best_first import run_best_first

__all__ = ["AStar"]


@register
class AStar(GridPlanner):
    """A* on an occupancy grid: optimal cell paths under the movement rule.

    The heuristic is the octile distance (8-connectivity) or the Manhattan distance
    (4-connectivity), both consistent, and ties on ``f`` go to the larger ``g``. The whole
    search loop is compiled (numba), with a lazy-deletion array heap; the first query of a
    fresh installation pays the compilation once, later processes load it from numba's
    cache.

    Parameters
    ----------
    grid : OccupancyGrid
        The map.
    connectivity : {4, 8}, default 8
        Orthogonal steps only, or diagonal steps (cost sqrt(2)) too.
    corner_cutting : bool, default False
        Allow a diagonal step past one blocked orthogonal neighbour (never past two).

    Attributes
    ----------
    grid : OccupancyGrid
    rule : MovementRule

    Notes
    -----
    ``query`` returns a :class:`~gridbridge.GridPlanResult`: ``cells`` is the optimal cell
    path (start cell first), ``cost`` its length centre to centre in map units, ``visited``
    the expanded cells in expansion order; ``stats.expansions`` counts closed cells
    (the goal included) and ``stats.generated`` counts heap pushes (re-pushes included).

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import OccupancyGrid
    >>> from gridbridge import AStar
    >>> grid = OccupancyGrid(np.array([[0, 0, 0],
    ...                                [1, 1, 0],
    ...                                [0, 0, 0]], bool))
    >>> res = AStar(grid).query((0.5, 0.5), (0.5, 2.5))
    >>> res.status.value, res.cost, res.cells.tolist()
    ('solved', 6.0, [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 1], [2, 0]])

    Cutting corners, the diagonals past the wall's end are allowed:

    >>> res = AStar(grid, corner_cutting=True).query((0.5, 0.5), (0.5, 2.5))
    >>> round(res.cost, 6), res.cells.tolist()
    (4.828427, [[0, 0], [0, 1], [1, 2], [2, 1], [2, 0]])
    """

    name: ClassVar[str] = "astar"
    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False

    def _plan_cells(self, start: tuple[int, int], goal: tuple[int, int],
                    max_expansions: int) -> CellPlan:
        scratch = self._scratch.take()
        try:
            return run_best_first(self._moves, start, goal, max_expansions,
                                  self.rule.heuristic_code, scratch)
        finally:
            self._scratch.give(scratch)
