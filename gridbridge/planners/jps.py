"""Jump point search (JPS) for 8-connected grids without corner cutting.

JPS (Harabor & Grastien, AAAI'11) is A* over *jump points*: from an expanded cell it scans
straight and diagonal lines and only puts on the open list the cells where an optimal path
may have to turn. The pruning rules here are those for the rule the Moving AI lengths assume,
where a diagonal step needs both orthogonal neighbours free (Harabor & Grastien 2012 /
ICAPS'14); the 2011 rules assume corner cutting and would miss turns here.

With that rule, for a step in direction ``d`` into cell ``n`` from ``p = n - d``:

* straight ``d``: the natural successor is ``n + d``; for each side ``s`` perpendicular to
  ``d``, if ``n + s`` is free but ``p + s`` is blocked, the cells ``n + s`` and ``n + d + s``
  can only be reached optimally through ``n`` (the diagonal from ``p`` is not allowed), so
  they are *forced* and ``n`` is a jump point;
* diagonal ``d = (dr, dc)``: the natural successors are ``n + (dr, 0)``, ``n + (0, dc)`` and
  ``n + d``; there are no forced neighbours, because the step into ``n`` required both
  ``p + (dr, 0)`` and ``p + (0, dc)`` free, and every other neighbour is reached at least as
  cheaply through them. A diagonal scan therefore stops at a cell only when one of the two
  straight scans started from it finds a jump point or the goal.

The goal is tested at every cell every scan visits, the straight scans that a diagonal scan
starts at each of its cells included, so a goal in the middle of a corridor is never jumped
over. All scans read the per-cell move table of :class:`gridbridge.moves.MoveTable`, so the
movement rule is evaluated in one place.
"""

from __future__ import annotations

from typing import ClassVar

import numba as nb
import numpy as np

from gridbridge.moves import octile, unravel_cells
from gridbridge.planners.base import GROW_CODE, CellPlan, GridPlanner, next_epoch, register
from polyplan.core import BUDGET_CODE, NO_PATH_CODE, SOLVED_CODE, option_error
from polyplan.kernels.heap import heap_pop, heap_push
from polyplan.kernels.paths import trace_parents

__all__ = ["JPS", "DIRECTION_OF", "ROW_PART", "COL_PART", "interpolate_jumps",
           "interpolate_cells", "jps_search"]

# Direction k is MovementRule.steps()[k]: 0..3 straight, 4..7 diagonal. DIRECTION_OF maps
# (dr + 1) * 3 + (dc + 1) to k; ROW_PART and COL_PART give the straight directions that a
# diagonal k is made of.
DIRECTION_OF = np.array([6, 3, 7, 2, -1, 0, 5, 1, 4], np.int64)
ROW_PART = np.array([-1, -1, -1, -1, 1, 1, 3, 3], np.int64)
COL_PART = np.array([-1, -1, -1, -1, 0, 2, 2, 0], np.int64)
for _table in (DIRECTION_OF, ROW_PART, COL_PART):
    _table.setflags(write=False)


@nb.njit(cache=True, inline="always")
def _has(bits, k):
    return (bits >> k) & 1


@nb.njit(cache=True)
def _jump_straight(masks, offsets, u, k, target):
    """Scan from ``u`` in straight direction ``k``; returns ``(jump point or -1, steps)``."""
    side_a = (k + 1) & 3
    side_b = (k + 3) & 3
    step = offsets[k]
    v = u
    steps = 0
    while _has(masks[v], k):
        v += step
        steps += 1
        if v == target:
            return v, steps
        here = masks[v]
        behind = masks[v - step]
        if (_has(here, side_a) and not _has(behind, side_a)) or \
                (_has(here, side_b) and not _has(behind, side_b)):
            return v, steps
    return -1, steps


@nb.njit(cache=True)
def _jump_diagonal(masks, offsets, u, k, target):
    """Scan from ``u`` in diagonal direction ``k``; returns ``(jump point or -1, steps)``."""
    kr = ROW_PART[k]
    kc = COL_PART[k]
    step = offsets[k]
    v = u
    steps = 0
    while _has(masks[v], k):
        v += step
        steps += 1
        if v == target:
            return v, steps
        hit, s1 = _jump_straight(masks, offsets, v, kr, target)
        steps += s1
        if hit >= 0:
            return v, steps
        hit, s2 = _jump_straight(masks, offsets, v, kc, target)
        steps += s2
        if hit >= 0:
            return v, steps
    return -1, steps


@nb.njit(cache=True)
def _successor_dirs(masks, offsets, u, parent_cell, cols, out):
    """Directions to scan from expanded cell ``u``; writes them to ``out``, returns how
    many."""
    bits = masks[u]
    m = 0
    if parent_cell < 0:
        for k in range(8):
            if _has(bits, k):
                out[m] = k
                m += 1
        return m
    ru = u // cols
    rp = parent_cell // cols
    dr = (ru > rp) - (ru < rp)
    cu = u - ru * cols
    cp = parent_cell - rp * cols
    dc = (cu > cp) - (cu < cp)
    k = DIRECTION_OF[(dr + 1) * 3 + (dc + 1)]
    if k < 4:
        out[0] = k
        m = 1
        behind = masks[u - offsets[k]]
        for side in ((k + 1) & 3, (k + 3) & 3):
            if _has(bits, side) and not _has(behind, side):
                out[m] = side
                m += 1
                # The diagonal between d and the side: its direction index from its parts.
                sr = dr + (1 if side == 1 else (-1 if side == 3 else 0))
                sc = dc + (1 if side == 0 else (-1 if side == 2 else 0))
                out[m] = DIRECTION_OF[(sr + 1) * 3 + (sc + 1)]
                m += 1
        return m
    out[0] = ROW_PART[k]
    out[1] = COL_PART[k]
    out[2] = k
    return 3


_OPEN, _CLOSED = 1, 2  # the state nibble of a stamp (gridbridge.planners.base.next_epoch)


@nb.njit(cache=True, nogil=True)
def jps_search(masks, cols, offsets, source, target, max_exp, g, parent, stamp, epoch, order,
               heap):
    """JPS from flat cell ``source`` to ``target`` on the caller's per-cell arrays and
    buffers (a :class:`~gridbridge.planners.base.SearchScratch`: entries count where their
    stamp is this query's generation, so nothing of the grid's size is allocated or
    cleared).

    Returns
    -------
    code, cost, cells, jumps, visited, n_expanded, generated, scanned
        ``jumps`` the path's jump points and ``cells`` every cell between them (int arrays
        (J, 2) and (K, 2) of ``(row, col)``, start first, empty unless solved), ``cost`` in
        cells, ``visited`` the expanded jump points in order; ``code`` may be
        :data:`~gridbridge.planners.base.GROW_CODE` (grow the heap and ask again).
    """
    e = next_epoch(stamp, epoch)
    is_open = (e << 4) | _OPEN
    is_closed = (e << 4) | _CLOSED
    room = heap.shape[0]
    dirs = np.empty(8, np.int64)
    tr = target // cols
    tc = target - tr * cols
    g[source] = 0.0
    parent[source] = -1
    stamp[source] = is_open
    size = heap_push(heap, 0, 0.0, 0.0, source)
    generated = 1
    expanded = 0
    scanned = 0
    status = NO_PATH_CODE
    while size > 0:
        u, gu, size = heap_pop(heap, size)
        if stamp[u] == is_closed:
            continue
        stamp[u] = is_closed
        order[expanded] = u
        expanded += 1
        if u == target:
            status = SOLVED_CODE
            break
        if max_exp >= 0 and expanded >= max_exp:
            status = BUDGET_CODE
            break
        ru = u // cols
        cu = u - ru * cols
        nd = _successor_dirs(masks, offsets, u, parent[u], cols, dirs)
        for i in range(nd):
            k = dirs[i]
            if k < 4:
                jp, steps = _jump_straight(masks, offsets, u, k, target)
            else:
                jp, steps = _jump_diagonal(masks, offsets, u, k, target)
            scanned += steps
            if jp < 0:
                continue
            sj = stamp[jp]
            if sj == is_closed:
                continue
            rj = jp // cols
            cj = jp - rj * cols
            # Jump points lie on a straight or diagonal line from u, so the octile distance
            # is the exact cost of the line.
            gj = gu + octile(ru, cu, rj, cj)
            if sj != is_open or gj < g[jp]:
                if size == room:
                    status = GROW_CODE
                    break
                g[jp] = gj
                parent[jp] = u
                stamp[jp] = is_open
                size = heap_push(heap, size, gj + octile(rj, cj, tr, tc), gj, jp)
                generated += 1
        if status == GROW_CODE:
            break
    visited = unravel_cells(order[:expanded], cols)
    if status != SOLVED_CODE:
        none = np.empty((0, 2), np.int64)
        return status, np.inf, none, none, visited, expanded, generated, scanned
    jumps = unravel_cells(trace_parents(parent, target), cols)
    return (status, g[target], interpolate_cells(jumps), jumps, visited, expanded, generated,
            scanned)


@nb.njit(cache=True)
def interpolate_cells(jumps):
    """Every cell on the straight and diagonal segments between consecutive rows of
    ``jumps`` (int64 array (J, 2)), the first row included."""
    n = jumps.shape[0]
    if n == 0:
        return np.empty((0, 2), np.int64)
    total = 1
    for i in range(1, n):
        total += max(abs(jumps[i, 0] - jumps[i - 1, 0]), abs(jumps[i, 1] - jumps[i - 1, 1]))
    out = np.empty((total, 2), np.int64)
    out[0, 0] = jumps[0, 0]
    out[0, 1] = jumps[0, 1]
    j = 1
    for i in range(1, n):
        r = jumps[i - 1, 0]
        c = jumps[i - 1, 1]
        dr = jumps[i, 0] - r
        dc = jumps[i, 1] - c
        steps = max(abs(dr), abs(dc))
        sr = (dr > 0) - (dr < 0)
        sc = (dc > 0) - (dc < 0)
        for t in range(1, steps + 1):
            out[j, 0] = r + t * sr
            out[j, 1] = c + t * sc
            j += 1
    return out


def interpolate_jumps(jump_cells: np.ndarray) -> np.ndarray:
    """Every cell on the straight and diagonal segments between consecutive jump points
    (int array (J, 2) of ``(row, col)``), as an int64 array (K, 2), the first point
    included."""
    return interpolate_cells(np.ascontiguousarray(jump_cells, dtype=np.int64).reshape(-1, 2))


@register
class JPS(GridPlanner):
    """Jump point search: A*'s optimal paths with far fewer open-list operations.

    Only for the Moving AI rule: 8-connectivity without corner cutting (the pruning rules
    are derived for it; see the module docstring).

    Parameters
    ----------
    grid : OccupancyGrid
        The map.
    connectivity : {8}, default 8
        JPS prunes diagonal symmetries, so 4-connectivity is refused.
    corner_cutting : {False}, default False
        The pruning rules assume no corner cutting, so ``True`` is refused.

    Raises
    ------
    InvalidOptionError
        For ``connectivity=4`` or ``corner_cutting=True``.

    Notes
    -----
    ``cells`` of the result is the full cell path (every step an allowed move, as for
    :class:`~gridbridge.AStar`), interpolated between the jump points;
    ``stats.extra["jump_points"]`` holds the jump points themselves (int array (J, 2),
    start cell first, goal cell last). ``visited`` and ``stats.expansions`` count the
    expanded jump points; ``stats.extra["scanned"]`` counts the cells the scans stepped
    over. The cost is the same as A*'s; the path may be another of the equally short ones.

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import OccupancyGrid
    >>> from gridbridge import JPS
    >>> grid = OccupancyGrid(np.array([[0, 0, 0, 0, 0],
    ...                                [0, 1, 1, 1, 0],
    ...                                [0, 0, 1, 0, 0]], bool))
    >>> res = JPS(grid).query((0.5, 2.5), (3.5, 2.5))
    >>> res.cost, res.stats.extra["jump_points"].tolist()
    (9.0, [[2, 0], [0, 0], [0, 4], [2, 4], [2, 3]])
    >>> len(res.cells)
    10
    """

    name: ClassVar[str] = "jps"
    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False

    def _build(self) -> None:
        if self.rule.connectivity != 8:
            raise option_error("connectivity", "8 for JPS (it prunes diagonal symmetries)",
                               self.rule.connectivity, "use AStar for 4-connected grids")
        if self.rule.corner_cutting:
            raise option_error("corner_cutting",
                               "False for JPS (it implements the no-corner-cutting pruning "
                               "rules)", True, "use AStar to cut corners")
        super()._build()

    def _plan_cells(self, start: tuple[int, int], goal: tuple[int, int],
                    max_expansions: int) -> CellPlan:
        m = self._moves
        cols = m.cols
        source, target = start[0] * cols + start[1], goal[0] * cols + goal[1]
        scratch = self._scratch.take()
        try:
            while True:
                status, cost, cells, jumps, visited, expanded, generated, scanned = \
                    jps_search(m.masks, cols, m.offsets, source, target, max_expansions,
                               scratch.g, scratch.parent, scratch.stamp, scratch.epoch,
                               scratch.order, scratch.heap)
                if status != GROW_CODE:
                    break
                scratch.grow()
        finally:
            self._scratch.give(scratch)
        extra = {"scanned": int(scanned)}
        if status == SOLVED_CODE:
            jumps.setflags(write=False)
            extra["jump_points"] = jumps
        return CellPlan.from_kernel(status, cells, cost, visited, expanded, generated, extra)
