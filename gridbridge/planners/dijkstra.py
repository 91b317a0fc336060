"""Dijkstra on an occupancy grid: the best-first search of
:mod:`gridbridge.planners.best_first` with h = 0.

Kept as its own planner because it is the reference the others are measured against (its
expansions show what a heuristic saves) and because the same kernel, run without a target,
gives the full cost field from one cell (:meth:`Dijkstra.field`).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from gridbridge.moves import H_ZERO
from gridbridge.planners.base import CellPlan, GridPlanner, register
from gridbridge.planners.best_first import best_first, run_best_first

__all__ = ["Dijkstra"]


@register
class Dijkstra(GridPlanner):
    """Dijkstra's algorithm on an occupancy grid: optimal cell paths, no heuristic.

    Parameters
    ----------
    grid : OccupancyGrid
        The map.
    connectivity : {4, 8}, default 8
        Orthogonal steps only, or diagonal steps (cost sqrt(2)) too.
    corner_cutting : bool, default False
        Allow a diagonal step past one blocked orthogonal neighbour (never past two).

    Notes
    -----
    Same result fields as :class:`~gridbridge.AStar`; the search stops when the goal
    cell is closed.

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import OccupancyGrid
    >>> from gridbridge import Dijkstra
    >>> grid = OccupancyGrid(np.array([[0, 0, 0],
    ...                                [0, 1, 0]], bool))
    >>> planner = Dijkstra(grid)
    >>> res = planner.query((0.5, 1.5), (2.5, 1.5))
    >>> round(res.cost, 6), res.cells.tolist()
    (4.0, [[1, 0], [0, 0], [0, 1], [0, 2], [1, 2]])
    >>> planner.field((0.5, 0.5)).round(3).tolist()
    [[0.0, 1.0, 2.0], [1.0, inf, 3.0]]
    """

    name: ClassVar[str] = "dijkstra"
    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False

    def _plan_cells(self, start: tuple[int, int], goal: tuple[int, int],
                    max_expansions: int) -> CellPlan:
        scratch = self._scratch.take()
        try:
            return run_best_first(self._moves, start, goal, max_expansions, H_ZERO, scratch)
        finally:
            self._scratch.give(scratch)

    def field(self, source: Any) -> np.ndarray:
        """The cost from a world point's cell to every cell (the grid graph is undirected,
        so this is also the cost to it).

        Parameters
        ----------
        source : (float, float)
            World point in a free cell.

        Returns
        -------
        ndarray of shape (rows, cols)
            Path cost centre to centre in map units; ``inf`` at blocked and unreachable cells.

        Raises
        ------
        InvalidQueryError
            When ``source`` lies outside the grid or in a blocked cell.
        """
        _, (r, c) = self.grid.check_point(source, "source")
        m = self._moves
        _, g, _, _, _, _ = best_first(m.masks, m.cols, r * m.cols + c, -1, m.offsets, m.drs,
                                      m.dcs, m.costs, H_ZERO, -1)
        return g.reshape(self.grid.shape) * self.grid.resolution
