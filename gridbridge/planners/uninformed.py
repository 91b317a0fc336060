"""Uninformed grid searches: the kernel and base of breadth-first and depth-first search.

The two textbook baselines (Russell & Norvig, *AIMA* ch. 3) that every informed planner is
measured against, on the same move table and with the same result type as the others:

* :class:`~gridbridge.BreadthFirst` expands cells in the order they were reached (a FIFO queue) and
  stops as soon as it reaches the goal, so its path has the fewest *steps*. With
  4-connectivity every step costs 1 and that path is a shortest one; with 8-connectivity a
  diagonal costs sqrt(2) but counts as one step, so the path can be longer than the octile
  optimum (by at most sqrt(2), as for :class:`~gridbridge.Wavefront`, which is
  the same flood run from the goal over the whole grid).
* :class:`~gridbridge.DepthFirst` always expands the most recently reached cell (a LIFO stack); the
  first path it finds is usually far from shortest. It is here to show what a search
  without any notion of distance does; its expansions and path lengths in
  :func:`gridbridge.compare` tables are the reason heuristics exist.

Both try the steps in the order of :meth:`gridbridge.moves.MovementRule.steps` (the four
straight steps, then the diagonals); depth-first search pushes them in reverse so that it
tries them in that order.
"""

from __future__ import annotations

from typing import ClassVar

import numba as nb
import numpy as np

from gridbridge.moves import SQRT2, unravel_cells
from gridbridge.planners.base import GROW_CODE, CellPlan, GridPlanner, next_epoch
from polyplan.core import BUDGET_CODE, NO_PATH_CODE, SOLVED_CODE
from polyplan.kernels.paths import trace_parents

__all__ = ["UninformedPlanner", "uninformed_search", "uninformed_search_into"]


@nb.njit(cache=True)
def uninformed_search_into(masks, offsets, source, target, depth_first, max_exp, parent,
                           stamp, epoch, order, stack):
    """Breadth-first (FIFO) or depth-first (LIFO) search from ``source`` to ``target`` on
    the caller's per-cell arrays and buffers (those of a
    :class:`~gridbridge.planners.base.SearchScratch`): ``parent`` and ``stamp`` are written
    only where the search reaches, a cell counting as reached where
    ``stamp[cell] >> 4 == epoch[0]`` (see :func:`~gridbridge.planners.base.next_epoch`), so
    nothing of the grid's size is allocated or cleared.

    Returns ``(code, expanded, generated)`` with the status code
    (:data:`~polyplan.core.SOLVED_CODE`, ..., or
    :data:`~gridbridge.planners.base.GROW_CODE` when depth-first search's ``stack`` (int
    array (capacity, 2)) ran out of room: grow it and search again); ``order[:expanded]``
    (``order`` has an entry per cell) are the expanded cells in order.

    Breadth-first search marks a cell when it is first reached (each cell enters the queue
    once) and stops when the target is reached, which keeps the fewest steps; it expands
    the queue in order, so the queue is also the expansion order. Depth-first search marks a
    cell when it is expanded and records the parent it was popped with, so the parent links
    form the depth-first tree; a cell can then sit on the stack several times, which is why
    its stack holds ``(cell, parent)`` pairs and grows on demand.
    """
    e = next_epoch(stamp, epoch)
    seen = (e << 4) | 1
    nsteps = offsets.shape[0]
    expanded = 0
    generated = 1
    if depth_first:
        room = stack.shape[0]
        stack[0, 0] = source
        stack[0, 1] = -1
        top = 1
        while top > 0:
            top -= 1
            u = stack[top, 0]
            if stamp[u] == seen:
                continue
            stamp[u] = seen
            parent[u] = stack[top, 1]
            order[expanded] = u
            expanded += 1
            if u == target:
                return SOLVED_CODE, expanded, generated
            if max_exp >= 0 and expanded >= max_exp:
                return BUDGET_CODE, expanded, generated
            bits = masks[u]
            for i in range(nsteps - 1, -1, -1):
                if (bits >> i) & 1:
                    v = u + offsets[i]
                    if stamp[v] != seen:
                        if top == room:
                            return GROW_CODE, expanded, generated
                        stack[top, 0] = v
                        stack[top, 1] = u
                        top += 1
                        generated += 1
        return NO_PATH_CODE, expanded, generated
    # Each cell enters the queue once and leaves it in order: the queue is the expansion
    # order, and it fits in ``order``.
    queue = order
    stamp[source] = seen
    parent[source] = -1
    queue[0] = source
    tail = 1
    if source == target:
        return SOLVED_CODE, 1, generated
    while expanded < tail:
        if max_exp >= 0 and expanded >= max_exp:
            return BUDGET_CODE, expanded, generated
        u = queue[expanded]
        expanded += 1
        bits = masks[u]
        for i in range(nsteps):
            if (bits >> i) & 1:
                v = u + offsets[i]
                if stamp[v] != seen:
                    stamp[v] = seen
                    parent[v] = u
                    queue[tail] = v
                    tail += 1
                    generated += 1
                    if v == target:
                        return SOLVED_CODE, expanded, generated
    return NO_PATH_CODE, expanded, generated


@nb.njit(cache=True)
def uninformed_search(masks, offsets, source, target, depth_first, max_exp):
    """:func:`uninformed_search_into` on fresh arrays: ``(code, parent, order, expanded,
    generated)``, ``parent`` meaningful at the reached cells."""
    n = masks.shape[0]
    parent = np.empty(n, np.int64)
    stamp = np.zeros(n, np.int32)
    epoch = np.zeros(1, np.int64)
    order = np.empty(max(n, 1), np.int64)
    room = 64
    while True:
        stack = np.empty((room, 2), np.int64)
        code, expanded, generated = uninformed_search_into(
            masks, offsets, source, target, depth_first, max_exp, parent, stamp, epoch, order,
            stack)
        if code != GROW_CODE:
            return code, parent, order, expanded, generated
        room *= 2


@nb.njit(cache=True, nogil=True)
def uninformed_plan(masks, offsets, cols, source, target, depth_first, max_exp, parent,
                    stamp, epoch, order, stack):
    """One planner query of :func:`uninformed_search_into`: ``(code, cells, visited,
    expanded, generated, cost)`` with the path's cells (empty unless solved), the expanded
    cells, and the path's cost in cells (a diagonal step sqrt(2)); ``code`` may be
    :data:`~gridbridge.planners.base.GROW_CODE`."""
    code, expanded, generated = uninformed_search_into(
        masks, offsets, source, target, depth_first, max_exp, parent, stamp, epoch, order,
        stack)
    visited = unravel_cells(order[:expanded], cols)
    if code != SOLVED_CODE:
        return code, np.empty((0, 2), np.int64), visited, expanded, generated, np.inf
    cells = unravel_cells(trace_parents(parent, target), cols)
    cost = 0.0
    for i in range(1, cells.shape[0]):
        diagonal = cells[i, 0] != cells[i - 1, 0] and cells[i, 1] != cells[i - 1, 1]
        cost += SQRT2 if diagonal else 1.0
    return code, cells, visited, expanded, generated, cost


class UninformedPlanner(GridPlanner):
    """What :class:`~gridbridge.BreadthFirst` and :class:`~gridbridge.DepthFirst` share: the
    kernel call and the path's length (a diagonal step counts as sqrt(2))."""

    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False
    _depth_first: ClassVar[bool] = False

    def _plan_cells(self, start: tuple[int, int], goal: tuple[int, int],
                    max_expansions: int) -> CellPlan:
        m = self._moves
        cols = m.cols
        source, target = start[0] * cols + start[1], goal[0] * cols + goal[1]
        scratch = self._scratch.take()
        try:
            while True:
                code, cells, visited, expanded, generated, cost = uninformed_plan(
                    m.masks, m.offsets, cols, source, target, self._depth_first,
                    max_expansions, scratch.parent, scratch.stamp, scratch.epoch,
                    scratch.order, scratch.stack)
                if code != GROW_CODE:
                    break
                scratch.grow()
        finally:
            self._scratch.give(scratch)
        plan = CellPlan.from_kernel(code, cells, cost, visited, expanded, generated)
        if code == SOLVED_CODE:
            plan.extra["steps"] = len(cells) - 1
        return plan
