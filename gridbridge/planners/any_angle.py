"""What Theta* and Lazy Theta* share: the compiled any-angle search and the planner base.

Both are A* over the grid graph of the movement rule, except that a generated cell may take
the *parent of the expanded cell* as its own parent whenever the two see each other
(:func:`gridbridge.line_of_sight.los_free`, with the same corner policy as the steps). The one
kernel runs either variant: a flag decides whether line of sight is checked when a cell is
generated (:class:`~gridbridge.ThetaStar`) or when it is expanded
(:class:`~gridbridge.LazyThetaStar`). The open list is the one array heap of
:mod:`polyplan.kernels.heap`, and the steps come from the grid's
:class:`~gridbridge.moves.MoveTable`.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numba as nb
import numpy as np

from gridbridge.line_of_sight import los_free
from gridbridge.moves import unravel_cells
from gridbridge.planners.base import GROW_CODE, CellPlan, GridPlanner, next_epoch
from polyplan.core import BUDGET_CODE, NO_PATH_CODE, SOLVED_CODE
from polyplan.kernels.heap import heap_pop, heap_push
from polyplan.kernels.paths import trace_parents

__all__ = ["AnyAnglePlanner", "any_angle_search"]

# The state nibble of a stamp (gridbridge.planners.base.next_epoch). _SURE is an open cell
# whose parent is known to be in sight (a step from the start, or a lazy repair), so
# expanding it needs no check.
_OPEN, _CLOSED, _SURE = 1, 2, 3


@nb.njit(cache=True, inline="always")
def _dist(r0, c0, r1, c1):
    dr = r1 - r0
    dc = c1 - c0
    return math.sqrt(float(dr * dr + dc * dc))


@nb.njit(cache=True, nogil=True)
def any_angle_search(blocked, masks, offsets, drs, dcs, costs, sr, sc, gr, gc,
                     corner_cutting, lazy, requeue, max_exp, g, parent, stamp, epoch, order,
                     heap):
    """Theta* (``lazy=False``) or Lazy Theta* (``lazy=True``) between two free cells.

    Parameters
    ----------
    blocked : bool ndarray of shape (rows, cols)
    masks, offsets, drs, dcs, costs : ndarrays
        The grid's :class:`~gridbridge.moves.MoveTable` under the movement rule.
    sr, sc, gr, gc : int
        Start and goal cells.
    corner_cutting : bool
        The corner policy of the line of sight (the move table's too).
    lazy : bool
    requeue : bool
        Lazy only: a cell whose g rises in its repair goes back to the open list.
    max_exp : int
        Expansion budget, -1 for none.
    g, parent, stamp, epoch, order, heap : ndarrays
        The per-cell arrays and buffers of a
        :class:`~gridbridge.planners.base.SearchScratch`: a cell's entries count only where
        its stamp is this query's generation, so nothing of the grid's size is allocated or
        cleared.

    Returns
    -------
    status : int
        The status code (:data:`~polyplan.core.SOLVED_CODE`, ...), or
        :data:`~gridbridge.planners.base.GROW_CODE` when ``heap`` ran out of room (grow it
        and search again).
    cost : float
        The path's cost in cells (``inf`` unless solved).
    cells : int64 ndarray of shape (K, 2)
        The path's corner cells ``(row, col)``, start first; empty unless solved.
    visited : int64 ndarray of shape (M, 2)
        The expanded cells in expansion order.
    expansions, generated, los_checks, repairs : int
        ``repairs`` counts lazy line-of-sight checks that failed.
    """
    cols = blocked.shape[1]
    e = next_epoch(stamp, epoch)
    is_open = (e << 4) | _OPEN
    is_closed = (e << 4) | _CLOSED
    is_sure = (e << 4) | _SURE
    room = heap.shape[0]
    start = sr * cols + sc
    goal = gr * cols + gc
    g[start] = 0.0
    parent[start] = -1
    stamp[start] = is_open
    size = heap_push(heap, 0, _dist(sr, sc, gr, gc), 0.0, start)
    generated = 1
    expansions = 0
    los_checks = 0
    repairs = 0
    status = NO_PATH_CODE
    nsteps = drs.shape[0]
    while size > 0:
        u, gk, size = heap_pop(heap, size)
        if stamp[u] == is_closed or gk != g[u]:
            # A stale copy: the cell was pushed again with another g (an improvement, or a
            # lazy repair that raised it) and the current copy decides.
            continue
        ur = u // cols
        uc = u - ur * cols
        p = parent[u]
        if lazy and p >= 0 and stamp[u] != is_sure:
            pr = p // cols
            pc = p - pr * cols
            los_checks += 1
            if not los_free(blocked, pr, pc, ur, uc, corner_cutting):
                # The optimistic parent was wrong: fall back to the best path through a
                # closed neighbour. One always exists, the cell that generated u, and its
                # step to u was allowed, so the repaired segment is valid by construction.
                best = np.inf
                best_p = -1
                bits = masks[u]
                for k in range(nsteps):
                    if not (bits >> k) & 1:
                        continue
                    v = u + offsets[k]
                    if stamp[v] == is_closed and g[v] + costs[k] < best:
                        best = g[v] + costs[k]
                        best_p = v
                repairs += 1
                g[u] = best
                parent[u] = best_p
                p = best_p
                if requeue and best > gk:
                    # u came off the list with an optimistic key; expanding it now could
                    # close it before cells that are really cheaper. Back on the list with
                    # its true key, and with a parent known to be in sight.
                    if size == room:
                        status = GROW_CODE
                        break
                    stamp[u] = is_sure
                    size = heap_push(heap, size, best + _dist(ur, uc, gr, gc), best, u)
                    generated += 1
                    continue
        stamp[u] = is_closed
        order[expansions] = u
        expansions += 1
        if u == goal:
            status = SOLVED_CODE
            break
        if max_exp >= 0 and expansions >= max_exp:
            status = BUDGET_CODE
            break
        gu = g[u]
        pr = pc = 0
        gp = 0.0
        if p >= 0:
            pr = p // cols
            pc = p - pr * cols
            gp = g[p]
        bits = masks[u]
        for k in range(nsteps):
            if not (bits >> k) & 1:
                continue
            vr = ur + drs[k]
            vc = uc + dcs[k]
            v = u + offsets[k]
            sv = stamp[v]
            if sv == is_closed:
                continue
            seen = sv == is_open or sv == is_sure
            new_state = is_open
            if p < 0:
                new_g = gu + costs[k]
                new_p = u
                new_state = is_sure
            else:
                through_parent = gp + _dist(pr, pc, vr, vc)
                # The grand-parent route is never longer than the step (triangle inequality),
                # so when even it cannot improve v no line of sight is worth checking.
                if seen and through_parent >= g[v]:
                    continue
                if lazy:
                    new_g = through_parent
                    new_p = p
                else:
                    los_checks += 1
                    if los_free(blocked, pr, pc, vr, vc, corner_cutting):
                        new_g = through_parent
                        new_p = p
                    else:
                        new_g = gu + costs[k]
                        new_p = u
            if not seen or new_g < g[v]:
                if size == room:
                    status = GROW_CODE
                    break
                g[v] = new_g
                parent[v] = new_p
                stamp[v] = new_state
                size = heap_push(heap, size, new_g + _dist(vr, vc, gr, gc), new_g, v)
                generated += 1
        if status == GROW_CODE:
            break
    visited = unravel_cells(order[:expansions], cols)
    if status != SOLVED_CODE:
        return (status, np.inf, np.empty((0, 2), np.int64), visited, expansions, generated,
                los_checks, repairs)
    cells = unravel_cells(trace_parents(parent, goal), cols)
    return status, g[goal], cells, visited, expansions, generated, los_checks, repairs


class AnyAnglePlanner(GridPlanner):
    """What Theta* and Lazy Theta* share: the steps, the kernel call and the counters.

    Not registered itself; :class:`ThetaStar` and
    :class:`~gridbridge.LazyThetaStar` differ in :attr:`lazy` (and the
    latter's ``requeue`` option).
    """

    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = True
    incremental: ClassVar[bool] = False
    #: Check line of sight when a cell is expanded (Lazy Theta*) instead of generated.
    lazy: ClassVar[bool] = False
    _requeue: bool = False

    def _plan_cells(self, start: tuple[int, int], goal: tuple[int, int],
                    max_expansions: int) -> CellPlan:
        m = self._moves
        scratch = self._scratch.take()
        try:
            while True:
                status, cost, cells, visited, exp, gen, los, repairs = any_angle_search(
                    self.grid.blocked, m.masks, m.offsets, m.drs, m.dcs, m.costs, start[0],
                    start[1], goal[0], goal[1], self.rule.corner_cutting, self.lazy,
                    self._requeue, max_expansions, scratch.g, scratch.parent, scratch.stamp,
                    scratch.epoch, scratch.order, scratch.heap)
                if status != GROW_CODE:
                    break
                scratch.grow()
        finally:
            self._scratch.give(scratch)
        extra = {"los_checks": int(los)}
        if self.lazy:
            extra["repairs"] = int(repairs)
        return CellPlan.from_kernel(status, cells, cost, visited, exp, gen, extra)
