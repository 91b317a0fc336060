"""The distance-transform planner: Jarvis's navigation function by raster sweeps.

Jarvis's distance transform path planning (Jarvis, 1985; after Rosenfeld & Pfaltz's
sequential distance transforms) computes the cost to the goal from every cell with two
raster passes over the grid: a forward pass (rows top to bottom, columns left to right)
where each free cell takes the minimum of its own value and ``cost + value`` of the
neighbours already visited in that order (left, and the three cells of the row before),
then a backward pass in the opposite order with the mirrored mask. As in Danielsson's
sequential transforms, each row is also scanned back the other way (reading only the
neighbour on the other side) before the pass moves on, so a pass carries values along a
row in both directions. Obstacles make the propagation turn, so the pair of passes is
repeated until a pass changes nothing; the field is then the exact fixed point of
``d(u) = min over allowed steps (c(u, v) + d(v))``, i.e. the geodesic cost under the
movement rule (straight 1, diagonal sqrt(2), the corner policy of
:class:`~gridbridge.moves.MovementRule`). This is not the Euclidean distance transform of
``scipy.ndimage``, which measures clearance, not cost to a goal.

A pass relaxes only the cells whose inputs changed since they were last relaxed in that
direction (see :func:`_sweeps`); the others would keep their values, so the field after
each pass is the one a scan of every cell gives, at the cost of the cells that move. On the
512x512 Moving AI maps that makes the full field about as fast as
``scipy.sparse.csgraph.dijkstra`` on the same graph (``benchmarks/suites/grid_peers.toml``).

A path follows steepest descent: from each cell the step that minimises
``step cost + field``. At the fixed point that minimum equals the cell's own value, so every
step lies on an optimal path and the path cost equals the field at the start.

The number of passes grows with how often optimal paths turn back up or down against the
row order, so winding maps (mazes) need many; the field is computed once per goal and the
last few are cached.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numba as nb
import numpy as np

from gridbridge.planners.base import FieldPlanner, register
from polyplan.kernels.arrays import append

__all__ = ["DistanceTransform"]

# Step directions (indices into MovementRule.steps()) of the cells that come before a cell
# in the forward raster order, and their mirror images for the backward pass.
_FORWARD_4 = np.array([2, 3], np.int64)  # left, up
_BACKWARD_4 = np.array([0, 1], np.int64)  # right, down
_FORWARD_8 = np.array([2, 6, 3, 7], np.int64)  # left, up-left, up, up-right
_BACKWARD_8 = np.array([0, 4, 1, 5], np.int64)  # right, down-right, down, down-left
for _dirs in (_FORWARD_4, _BACKWARD_4, _FORWARD_8, _BACKWARD_8):
    _dirs.setflags(write=False)

# Above this many candidates in a row, the first scan walks their span instead of sorting.
_DENSE = 16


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
def _sweeps(masks, cols, offsets, costs, forward, backward, goal, max_visits):
    """The cost-to-goal field by alternating raster passes.

    Returns ``(field, passes, visits, complete)``: ``visits`` counts cell relaxations; with
    a budget, ``complete`` is False when the next relaxation would exceed it.

    A forward pass takes the rows top to bottom; each row is scanned left to right with the
    forward mask (left, and the three cells of the row above), then right to left reading
    only the right neighbour (Danielsson's row scans). The backward pass mirrors it. After
    both scans a row is consistent along itself, so a row's cells can only improve when the
    row the mask reads (above in a forward pass) changed since the row was last scanned in
    this direction: in the previous pass or earlier in this one. The first scan therefore
    relaxes only the cells under such changes, continuing along the row while values drop,
    and the second scan only the cells beside the first scan's changes. The field after
    every pass equals that of scanning every cell; late passes on winding maps cost only the
    few cells where the values still move.
    """
    n = masks.shape[0]
    rows = n // cols
    field = np.full(n, np.inf)
    field[goal] = 0.0
    # Changed cells of the previous and the current pass, in scan order, with each row's
    # slice [lo, hi).
    prev = np.empty(2 * n + 1, np.int64)
    prev_lo = np.zeros(rows, np.int64)
    prev_hi = np.zeros(rows, np.int64)
    cur = np.empty(2 * n + 1, np.int64)
    cur_lo = np.zeros(rows, np.int64)
    cur_hi = np.zeros(rows, np.int64)
    gr = goal // cols
    # Deduplicated by ``mark``, a row never has more candidates than cells.
    cand = np.empty(cols, np.int64)
    mark = np.full(n, -1, np.int64)  # last pass a cell was made a candidate
    # The 8-connected masks also read the diagonal neighbours in the other row.
    spread = 1 if forward.shape[0] > 2 else 0
    side_fwd = backward[:1]  # the right neighbour, read by the forward pass's second scan
    side_bwd = forward[:1]  # the left neighbour
    passes = 0
    visits = 0
    while True:
        p = passes
        fwd = p % 2 == 0
        dirs = forward if fwd else backward
        side = side_fwd if fwd else side_bwd
        step = 1 if fwd else -1  # direction of the first scan along a row
        ncur = 0
        for i in range(rows):
            r = i if fwd else rows - 1 - i
            src = r - step  # the other row the mask reads
            base = r * cols
            cur_lo[r] = ncur
            k = 0
            if p == 0 and r == gr:
                # The goal's own value is the first change: it spreads along its row here,
                # and to the next rows through the change list.
                cur[ncur] = goal
                ncur += 1
                c = goal - base + 1
                if c < cols:
                    mark[base + c] = p
                    cand[0] = c
                    k = 1
            if 0 <= src < rows:
                sbase = src * cols
                for which in range(2):
                    if which == 0:
                        lo, hi, lst = prev_lo[src], prev_hi[src], prev
                    else:
                        lo, hi, lst = cur_lo[src], cur_hi[src], cur
                    for t in range(lo, hi):
                        c0 = lst[t] - sbase
                        for c in range(max(c0 - spread, 0), min(c0 + spread + 1, cols)):
                            if mark[base + c] != p:
                                mark[base + c] = p
                                cand[k] = c
                                k += 1
            if k == 0 and ncur == cur_lo[r]:
                cur_hi[r] = ncur
                continue
            # The first scan, in the pass's direction, visits the candidates in order, and
            # after a cell whose value dropped the next cell too (its in-row input moved);
            # that carry comes before every remaining candidate, or is the next one. Few
            # candidates are sorted; many are found by walking their span and reading
            # ``mark``, which is cheaper than sorting them.
            dense = k > _DENSE
            if dense:
                first = cols
                last = -1
                for a in range(k):
                    first = min(first, cand[a])
                    last = max(last, cand[a])
                if not fwd:
                    first, last = last, first
            else:
                for a in range(1, k):  # insertion sort: k is small
                    x = cand[a]
                    b = a - 1
                    while b >= 0 and cand[b] > x:
                        cand[b + 1] = cand[b]
                        b -= 1
                    cand[b + 1] = x
                first = last = 0
            j = 0
            c = first - step
            carry = False
            while True:
                if carry:
                    c += step
                    if not dense and j < k and cand[j if fwd else k - 1 - j] == c:
                        j += 1
                elif dense:
                    c += step
                    while (last - c) * step >= 0 and mark[base + c] != p:
                        c += step
                    if (last - c) * step < 0:
                        break
                elif j < k:
                    c = cand[j if fwd else k - 1 - j]
                    j += 1
                else:
                    break
                if not 0 <= c < cols:
                    break
                carry = False
                u = base + c
                if masks[u] == 0:
                    continue
                if max_visits >= 0 and visits >= max_visits:
                    return field, passes, visits, False
                visits += 1
                if _relax_cell(field, masks, offsets, costs, dirs, u):
                    cur[ncur] = u
                    ncur += 1
                    carry = True
            # Second scan, backwards along the row: the cells behind the first scan's
            # changes, continuing while values drop. The relaxation step is written out in
            # both scans on purpose: a shared helper returning the counters as a tuple made
            # numba's loop several times slower.
            first_end = ncur
            at = cols if fwd else -1  # last cell relaxed, in the second scan's order
            t = first_end - 1
            carry = -1
            while True:
                if carry >= 0:
                    c = carry
                elif t >= cur_lo[r]:
                    c = cur[t] - base - step
                    t -= 1
                    if not 0 <= c < cols or (c - at) * step >= 0:
                        continue  # off the row, or already passed
                else:
                    break
                carry = -1
                at = c
                u = base + c
                if masks[u] == 0:
                    continue
                if max_visits >= 0 and visits >= max_visits:
                    return field, passes, visits, False
                visits += 1
                if _relax_cell(field, masks, offsets, costs, side, u):
                    cur[ncur] = u
                    ncur += 1
                    if 0 <= c - step < cols:
                        carry = c - step
            cur_hi[r] = ncur
        passes += 1
        if ncur == 0:
            # Nothing changed, so no cell has an input that moved: the field is settled.
            return field, passes, visits, True
        prev, cur = cur, prev
        prev_lo, cur_lo = cur_lo, prev_lo
        prev_hi, cur_hi = cur_hi, prev_hi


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
        path = append(path, m, u)
        m += 1
    return path[:m]


@register
class DistanceTransform(FieldPlanner):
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
    >>> from gridbridge import DistanceTransform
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

    def _build(self) -> None:
        super()._build()
        eight = self.rule.connectivity == 8
        self._forward = _FORWARD_8 if eight else _FORWARD_4
        self._backward = _BACKWARD_8 if eight else _BACKWARD_4

    def _compute_field(self, goal: int, max_expansions: int
                       ) -> tuple[np.ndarray | None, int, dict[str, Any]]:
        m = self._moves
        field, passes, visits, complete = _sweeps(m.masks, m.cols, m.offsets, m.costs,
                                                  self._forward, self._backward, goal,
                                                  max_expansions)
        return (field if complete else None), int(visits), {"passes": int(passes)}

    def _reached(self, field_: np.ndarray) -> np.ndarray:
        return np.isfinite(field_)

    def _descend(self, field_: np.ndarray, start: int, goal: int
                 ) -> tuple[np.ndarray, float, dict[str, Any]]:
        m = self._moves
        return (_steepest_descent(m.masks, m.offsets, m.costs, field_, start, goal),
                float(field_[start]), {})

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
        field, _, _ = self._goal_field(self._goal_index(goal), -1)
        return field.reshape(self.grid.shape) * self.grid.resolution
