"""The compiled best-first search on grids that A*, Dijkstra and repeated-A* navigation share.

The search runs on flat cell indices ``row * cols + col`` entirely inside one numba function.
The allowed steps come from a :class:`~gridbridge.moves.MoveTable`, built once from the
movement rule; the open list is the one array heap of :mod:`polyplan.kernels.heap` with lazy
deletion (``f`` equal within rounding is a tie, broken towards the larger ``g``).

The per-cell arrays (cost so far, parent, state) and the buffers (closed order, open list)
are the caller's: a planner passes its :class:`~gridbridge.planners.base.SearchScratch`,
reused from query to query, and a cell's entries count only where its generation stamp is
the current query's (:func:`~gridbridge.planners.base.next_epoch`), so nothing of the grid's
size is allocated or cleared per query and a query costs what it touches.
:func:`best_first_into` is the search; :func:`best_first` (fresh arrays, the cost field when
there is no target) and :func:`best_first_plan` (a planner's scratch, the finished cells)
call it.

With a consistent heuristic (:func:`gridbridge.moves.heuristic`) a cell is closed with its
optimal cost, so a closed cell is never reopened.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from gridbridge.moves import MoveTable, heuristic, unravel_cells
from gridbridge.planners.base import GROW_CODE, CellPlan, SearchScratch, next_epoch
from polyplan.core import BUDGET_CODE, NO_PATH_CODE, SOLVED_CODE
from polyplan.kernels.heap import heap_pop, heap_push
from polyplan.kernels.paths import trace_parents

__all__ = ["best_first", "best_first_into", "best_first_plan", "run_best_first"]

# The state nibble of a stamp (see gridbridge.planners.base.next_epoch).
_OPEN, _CLOSED = 1, 2


@nb.njit(cache=True)
def best_first_into(masks, cols, source, target, offsets, drs, dcs, costs, hmode, max_exp,
                    g, parent, stamp, epoch, order, heap):
    """Best-first search over a move table from flat cell ``source``, on the caller's
    per-cell arrays and buffers (those of a :class:`~gridbridge.planners.base.SearchScratch`).

    With ``target >= 0`` the search stops when ``target`` is closed (A* when ``hmode`` is
    not :data:`~gridbridge.moves.H_ZERO`, else Dijkstra); with ``target < 0`` it runs until
    the open list is empty.

    ``g``, ``parent`` (one entry per cell) and ``stamp`` are written only at the cells the
    search reaches, each with the new generation of ``epoch`` in its stamp; the entries of a
    cell are this query's where ``stamp[cell] >> 4 == epoch[0]`` after the call. ``order``
    (one entry per cell) receives the closed cells in order; ``heap`` is the open list.

    Returns
    -------
    code, n_expanded, generated
        The status code, or :data:`~gridbridge.planners.base.GROW_CODE` when ``heap`` ran
        out of room (grow it and search again); ``order[:n_expanded]`` holds the closed
        cells in the order they were closed.
    """
    e = next_epoch(stamp, epoch)
    is_open = (e << 4) | _OPEN
    is_closed = (e << 4) | _CLOSED
    nsteps = offsets.shape[0]
    room = heap.shape[0]
    tr = tc = 0
    if target >= 0:
        tr = target // cols
        tc = target - tr * cols
    g[source] = 0.0
    parent[source] = -1
    stamp[source] = is_open
    size = heap_push(heap, 0, 0.0, 0.0, source)  # the first pop needs no true f
    generated = 1
    expanded = 0
    while size > 0:
        u, gu, size = heap_pop(heap, size)
        if stamp[u] == is_closed:
            continue  # a stale copy: the cell was closed through a cheaper entry
        stamp[u] = is_closed
        order[expanded] = u
        expanded += 1
        if u == target:
            return SOLVED_CODE, expanded, generated
        if max_exp >= 0 and expanded >= max_exp:
            return BUDGET_CODE, expanded, generated
        bits = masks[u]
        r = u // cols
        c = u - r * cols
        for k in range(nsteps):
            if not (bits >> k) & 1:
                continue
            v = u + offsets[k]
            sv = stamp[v]
            if sv == is_closed:
                continue
            gv = gu + costs[k]
            if sv != is_open or gv < g[v]:
                if size == room:
                    return GROW_CODE, expanded, generated
                g[v] = gv
                parent[v] = u
                stamp[v] = is_open
                h = heuristic(r + drs[k], c + dcs[k], tr, tc, hmode)
                size = heap_push(heap, size, gv + h, gv, v)
                generated += 1
    return (SOLVED_CODE if target < 0 else NO_PATH_CODE), expanded, generated


@nb.njit(cache=True)
def best_first(masks, cols, source, target, offsets, drs, dcs, costs, hmode, max_exp):
    """:func:`best_first_into` on fresh arrays: what a caller that keeps the arrays uses.

    Returns
    -------
    code, g, parent, order, n_expanded, generated
        The status code; ``order[:n_expanded]`` holds the closed cells in the order they were
        closed; ``g`` and ``parent`` are meaningful only at cells that were reached, except
        that with ``target < 0`` ``g`` is the full cost field (``inf`` where unreachable).
    """
    n = masks.shape[0]
    g = np.empty(n, np.float64)
    parent = np.empty(n, np.int64)
    stamp = np.zeros(n, np.int32)
    epoch = np.zeros(1, np.int64)
    order = np.empty(max(n, 1), np.int64)
    room = 1024
    while True:
        heap = np.empty((room, 3), np.float64)
        code, expanded, generated = best_first_into(
            masks, cols, source, target, offsets, drs, dcs, costs, hmode, max_exp, g, parent,
            stamp, epoch, order, heap)
        if code != GROW_CODE:
            break
        room *= 2
    if target < 0:
        e = epoch[0]
        for i in range(n):
            if stamp[i] >> 4 != e:
                g[i] = np.inf
    return code, g, parent, order, expanded, generated


@nb.njit(cache=True, nogil=True)
def best_first_plan(masks, cols, source, target, offsets, drs, dcs, costs, hmode, max_exp,
                    g, parent, stamp, epoch, order, heap):
    """One planner query of :func:`best_first_into` to ``target >= 0``, with its cells.

    Returns
    -------
    code, cost, cells, visited, n_expanded, generated
        ``cells`` the path's ``(row, col)`` from source to target (empty unless solved),
        ``cost`` its cost in cells, ``visited`` the closed cells in order; ``code`` may be
        :data:`~gridbridge.planners.base.GROW_CODE` (grow the heap and ask again).
    """
    code, expanded, generated = best_first_into(
        masks, cols, source, target, offsets, drs, dcs, costs, hmode, max_exp, g, parent,
        stamp, epoch, order, heap)
    visited = unravel_cells(order[:expanded], cols)
    if code != SOLVED_CODE:
        return code, np.inf, np.empty((0, 2), np.int64), visited, expanded, generated
    cells = unravel_cells(trace_parents(parent, target), cols)
    return code, g[target], cells, visited, expanded, generated


def run_best_first(moves: MoveTable, start: tuple[int, int], goal: tuple[int, int],
                   max_expansions: int, hmode: int, scratch: SearchScratch | None = None
                   ) -> CellPlan:
    """One query of :func:`best_first_plan` as a :class:`~gridbridge.planners.base.CellPlan`,
    on ``scratch`` (a fresh one when None)."""
    cols = moves.cols
    if scratch is None:
        scratch = SearchScratch(len(moves.masks))
    source, target = start[0] * cols + start[1], goal[0] * cols + goal[1]
    while True:
        code, cost, cells, visited, expanded, generated = best_first_plan(
            moves.masks, cols, source, target, moves.offsets, moves.drs, moves.dcs,
            moves.costs, hmode, max_expansions, scratch.g, scratch.parent, scratch.stamp,
            scratch.epoch, scratch.order, scratch.heap)
        if code != GROW_CODE:
            return CellPlan.from_kernel(code, cells, cost, visited, expanded, generated)
        scratch.grow()
