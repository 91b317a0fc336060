"""The distance-transform planner: Jarvis's navigation function by raster sweeps.

Jarvis's distance transform path planning (Jarvis, 1985; after Rosenfeld & Pfaltz's
sequential distance transforms) computes the cost to the goal from every cell with two
raster passes over the grid: a forward pass (rows top to bottom, columns left to right)
where each free cell takes the minimum of its own value and ``cost + value`` of the
neighbours already visited in that order (left, and the three cells of the row before),
then a backward pass in the opposite order with the mirrored mask. Obstacles make the
propagation turn, so the pair of passes is repeated until a pass changes nothing; the field
is then the exact fixed point of ``d(u) = min over allowed steps (c(u, v) + d(v))``, i.e.
the geodesic cost under the movement rule (straight 1, diagonal sqrt(2), the corner policy
of :class:`~gridbridge.moves.MovementRule`). This is not the Euclidean distance transform of
``scipy.ndimage``, which measures clearance, not cost to a goal.

A path follows steepest descent: from each cell the step that minimises
``step cost + field``. At the fixed point that minimum equals the cell's own value, so every
step lies on an optimal path and the path cost equals the field at the start.

The number of passes grows with how often optimal paths turn back against the raster order,
so winding maps (mazes) need many; the field is computed once per goal and the last few are
cached.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numba as nb
import numpy as np

from polyplan.result import Status

from .grid_planner import CellPlan, GridPlanner, register
from .search_kernels import GoalCache, MoveTable, check_cache_size, flat_to_cells

__all__ = ["DistanceTransform"]

# Step directions (indices into MovementRule.steps()) of the cells that come before a cell
# in the forward raster order, and their mirror images for the backward pass.
_FORWARD_4 = np.array([2, 3], np.int64)  # left, up
_BACKWARD_4 = np.array([0, 1], np.int64)  # right, down
_FORWARD_8 = np.array([2, 6, 3, 7], np.int64)  # left, up-left, up, up-right
_BACKWARD_8 = np.array([0, 4, 1, 5], np.int64)  # right, down-right, down, down-left
for _dirs in (_FORWARD_4, _BACKWARD_4, _FORWARD_8, _BACKWARD_8):
    _dirs.setflags(write=False)

# Cells per block of the sweeps' skip bookkeeping (see _sweeps).
_BLOCK = 32


@nb.njit(cache=True, inline="always")
def _relax_cell(field, masks, offsets, costs, dirs, u):
    bits = masks[u]
    best = field[u]
    for i in range(dirs.shape[0]):
        k = dirs[i]
        if (bits >> k) & 1:
            val = field[u + offsets[k]] + costs[k]
            if val < best:
                best = val
    if best < field[u]:
        field[u] = best
        return True
    return False


@nb.njit(cache=True)
def _sweeps(masks, cols, offsets, costs, forward, backward, goal, width, max_visits):
    """The cost-to-goal field by alternating raster passes.

    Returns ``(field, passes, visits, complete)``: ``visits`` counts cell relaxations; with
    a budget, ``complete`` is False when the next block of cells would exceed it.

    Each row is cut into blocks of ``width`` cells. A block is relaxed only if it or a
    block its mask reads from (left, and the three blocks above; mirrored for the backward
    pass) changed since this mask last relaxed it: otherwise none of its inputs moved and
    it cannot change. Skipping such blocks gives exactly the values of the full sweep; late
    passes on winding maps touch only the few places where the values still move.
    """
    n = masks.shape[0]
    rows = n // cols
    nb_ = (cols + width - 1) // width
    field = np.full(n, np.inf)
    field[goal] = 0.0
    movable = np.zeros((rows, nb_), np.int64)
    for u in range(n):
        if masks[u] != 0:  # blocked or walled-in cells never change
            r = u // cols
            movable[r, (u - r * cols) // width] += 1
    # Last pass that changed each block; -1 is the goal's initial value, -2 never.
    changed_at = np.full((rows, nb_), -2, np.int64)
    gr = goal // cols
    changed_at[gr, (goal - gr * cols) // width] = -1
    passes = 0
    visits = 0
    while True:
        p = passes
        fwd = p % 2 == 0
        # This mask last relaxed every block in pass p - 2, so a change in pass p - 1 or p
        # means "moved since"; before each mask's first pass every change counts, the
        # goal's initial value (-1) included.
        ahead = p - 1 if p >= 2 else -1
        changed = False
        for i in range(rows):
            r = i if fwd else rows - 1 - i
            src = r - 1 if fwd else r + 1  # the row the mask reads besides r itself
            for t in range(nb_):
                j = t if fwd else nb_ - 1 - t
                if movable[r, j] == 0:
                    continue
                stale = changed_at[r, j] >= ahead
                side = j - 1 if fwd else j + 1
                if not stale and 0 <= side < nb_:
                    stale = changed_at[r, side] >= ahead
                if not stale and 0 <= src < rows:
                    for jj in range(max(j - 1, 0), min(j + 2, nb_)):
                        if changed_at[src, jj] >= ahead:
                            stale = True
                            break
                if not stale:
                    continue
                if max_visits >= 0 and visits + movable[r, j] > max_visits:
                    return field, passes, visits, False
                visits += movable[r, j]
                lo = r * cols + j * width
                hi = min(lo + width, (r + 1) * cols)
                moved = False
                if fwd:
                    for u in range(lo, hi):
                        if masks[u] != 0 and _relax_cell(field, masks, offsets, costs,
                                                         forward, u):
                            moved = True
                else:
                    for u in range(hi - 1, lo - 1, -1):
                        if masks[u] != 0 and _relax_cell(field, masks, offsets, costs,
                                                         backward, u):
                            moved = True
                if moved:
                    changed_at[r, j] = p
                    changed = True
        passes += 1
        # A pass leaves every cell no worse than its mask's neighbours; once a pass changes
        # nothing, the previous pass's guarantee still holds too, so both masks are settled
        # (from the second pass on).
        if not changed and passes >= 2:
            return field, passes, visits, True


@nb.njit(cache=True)
def _steepest_descent(masks, offsets, costs, field, start, goal):
    """Flat cells from ``start`` to ``goal`` always taking the step that minimises
    ``cost + field``."""
    n = masks.shape[0]
    path = np.empty(64, np.int64)
    path[0] = start
    m = 1
    u = start
    nsteps = offsets.shape[0]
    # Each step lowers the field by at least 1, so the loop is bounded; the cap only guards
    # against a field that is not a fixed point.
    while u != goal and m <= n:
        bits = masks[u]
        best = np.inf
        nxt = -1
        for k in range(nsteps):
            if (bits >> k) & 1:
                val = costs[k] + field[u + offsets[k]]
                if val < best:
                    best = val
                    nxt = u + offsets[k]
        u = nxt
        if m == path.shape[0]:
            grown = np.empty(2 * m, np.int64)
            grown[:m] = path
            path = grown
        path[m] = u
        m += 1
    return path[:m]


@register
class DistanceTransform(GridPlanner):
    """Distance-transform planner: the exact cost-to-goal field by raster sweeps, then
    steepest descent.

    Parameters
    ----------
    grid : OccupancyGrid
        The map.
    connectivity : {4, 8}, default 8
        The sweep masks: straight neighbours only, or diagonals (cost sqrt(2)) too.
    corner_cutting : bool, default False
        Allow a diagonal step past one blocked orthogonal neighbour (never past two); the
        sweeps and the descent obey the same rule.
    cache_size : int, default 8
        How many goals' fields to keep (least recently used dropped; 0 keeps none). A field
        costs 8 bytes per cell.

    Notes
    -----
    The field is exact (a fixed point, not one pass), so paths are optimal and ``cost`` is
    the field's value at the start cell. ``stats.expansions`` counts the cell relaxations
    of the sweeps (the same whether or not the field was cached) and
    ``stats.extra["passes"]`` the passes; ``visited`` are the cells the field reaches.
    ``max_expansions`` bounds the relaxations: a field that needs more gives
    ``BUDGET_EXHAUSTED`` (with ``expansions`` equal to the budget), cached or not.

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import OccupancyGrid
    >>> from gridbridge.distance_transform import DistanceTransform
    >>> grid = OccupancyGrid(np.array([[0, 0, 0],
    ...                                [1, 1, 0],
    ...                                [0, 0, 0]], bool))
    >>> planner = DistanceTransform(grid)
    >>> res = planner.query((0.5, 2.5), (0.5, 0.5))
    >>> res.cost, res.cells.tolist()
    (6.0, [[2, 0], [2, 1], [2, 2], [1, 2], [0, 2], [0, 1], [0, 0]])
    >>> planner.field((0.5, 0.5)).tolist()
    [[0.0, 1.0, 2.0], [inf, inf, 3.0], [6.0, 5.0, 4.0]]
    """

    name: ClassVar[str] = "distance_transform"
    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False

    def __init__(self, grid: Any, *, connectivity: int = 8, corner_cutting: bool = False,
                 cache_size: int = 8) -> None:
        self._fields = GoalCache(check_cache_size(cache_size))
        super().__init__(grid, connectivity=connectivity, corner_cutting=corner_cutting)

    def _build(self) -> None:
        self._moves = MoveTable(self.grid.blocked, self.rule)
        eight = self.rule.connectivity == 8
        self._forward = _FORWARD_8 if eight else _FORWARD_4
        self._backward = _BACKWARD_8 if eight else _BACKWARD_4

    def _field(self, goal: int, max_expansions: int) -> tuple[np.ndarray | None, int, int]:
        """``(field in cells, relaxations, passes)``; the field is None when the sweeps need
        more than the budget."""
        entry = self._fields.get(goal)
        if entry is None:
            m = self._moves
            field, passes, visits, complete = _sweeps(m.masks, m.cols, m.offsets, m.costs,
                                                      self._forward, self._backward, goal,
                                                      _BLOCK, max_expansions)
            if not complete:
                # Reported as the whole budget, as for a cached field that needs more.
                return None, max_expansions, 0
            field.setflags(write=False)
            entry = (field, int(visits), int(passes))
            self._fields.put(goal, entry)
        field, visits, passes = entry
        if 0 <= max_expansions < visits:
            return None, max_expansions, 0
        return field, visits, passes

    def _plan(self, start: tuple[int, int], goal: tuple[int, int],
              max_expansions: int) -> CellPlan:
        m = self._moves
        cols = m.cols
        g = goal[0] * cols + goal[1]
        field, visits, passes = self._field(g, max_expansions)
        if field is None:
            return CellPlan(Status.BUDGET_EXHAUSTED, np.empty((0, 2), np.int64), np.inf,
                            visits, 0)
        extra = {"passes": passes}
        visited = flat_to_cells(np.flatnonzero(np.isfinite(field)), cols)
        s = start[0] * cols + start[1]
        if not np.isfinite(field[s]):
            return CellPlan(Status.NO_PATH, np.empty((0, 2), np.int64), np.inf, visits, 0,
                            visited, extra)
        path = _steepest_descent(m.masks, m.offsets, m.costs, field, s, g)
        return CellPlan(Status.SOLVED, flat_to_cells(path, cols), float(field[s]), visits, 0,
                        visited, extra)

    def field(self, goal: Any) -> np.ndarray:
        """The cost to a world point's cell from every cell (for plotting and tests).

        Parameters
        ----------
        goal : (float, float)
            World point in a free cell.

        Returns
        -------
        ndarray of shape (rows, cols)
            Path cost centre to centre in map units; ``inf`` at blocked and unreachable
            cells.

        Raises
        ------
        InvalidQueryError
            When ``goal`` lies outside the grid or in a blocked cell.
        """
        _, (r, c) = self.grid.check_point(goal, "goal")
        field, _, _ = self._field(r * self._moves.cols + c, -1)
        return field.reshape(self.grid.shape) * self.grid.resolution
