"""The incremental search core of D* Lite and LPA*: a search that keeps its work between calls.

Both planners keep, per cell, the cost-to-source estimate ``g``, the one-step lookahead
``rhs`` and the key of the cell's live queue entry. The search runs from a *source*
(``rhs = 0``) towards a *target* whose key ends it: D* Lite (:mod:`.dstar_lite`) searches
backwards (source = goal, target = the agent's cell), so that moving the agent keeps every
``g`` valid; LPA* (:mod:`.lpa_star`) searches forwards (source = start, target = goal).
D* Lite adds ``h(s_last, s_start)`` to the key modifier ``k_m`` when the map changes after
moves, instead of re-sorting the queue; LPA* keeps ``k_m = 0``.

Keys are ``(k1, k2) = (min(g, rhs) + h(target, s) + k_m, min(g, rhs))``, smaller first, as
in the paper (Koenig & Likhachev 2002). Breaking ``k1`` ties towards the larger ``rhs``, as A*
on grids breaks them towards the larger ``g``, shortens the first search but only moves its
work into the repairs after the first detour, where an expansion costs more (navigation in
the replanning benchmark took about 1.5 times as long), so the paper's rule stays.

Rounding. Path costs sum 1s and sqrt(2)s in different orders, so equal costs can differ in
their last bits. Keys tie, ``g`` and ``rhs`` count as equal, and a relaxation lowers ``rhs``
only when they differ by more than ``1e-12`` of their size: a relaxation that lowered a
settled cell's ``rhs`` by noise would reopen it and, through it, every cell settled from it,
and a recomputed ``rhs`` one ulp above ``g`` would raise a whole subtree.

The queue is the array heap of :mod:`polyplan.kernels.heap` (``k1`` equal within rounding,
then the second value, larger first; rows hold ``(k1, -k2, cell)`` so that the smaller
``k2`` leaves first) with lazy deletion: an entry is live only while its key equals the
cell's recorded key (NaN for a cell that has no live entry), so a cell is never searched for
inside the heap; a changed key pushes a fresh entry and the old one is dropped when it
reaches the top. :func:`compute_shortest_path` (ComputeShortestPath),
:func:`update_cells_kernel` (the edge-cost updates of changed cells), :func:`extract_path`
and :func:`main_step` (one step of the paper's main loop, for :func:`gridbridge.navigate`;
:func:`agent_step` calls it from Python) run entirely in numba over the flat arrays of a
:class:`SearchArrays`; :class:`IncrementalPlanner` keeps them between calls.

Edge costs. Cell ``u`` has a traversal cost ``cost[u] >= 1`` (1 on a plain occupancy grid,
``inf`` when blocked). The step from ``u`` to a neighbour ``v`` costs
``step * (cost[u] + cost[v]) / 2`` with ``step`` = 1 or sqrt(2) cells: the mean of the two
cells, so the grid graph stays undirected (a backward search needs no separate predecessor
costs). Which steps are allowed is the movement rule of :mod:`gridbridge.moves` on the
blocked cells (``cost = inf``), kept as its move masks and refreshed around changed cells;
the side cells of a diagonal step decide whether it is allowed but not what it costs. Every
step costs at least its length, so the octile distance is a consistent heuristic for any
cost grid.

Examples
--------
The kernels on a 1 x 4 corridor, searched from cell 0 to cell 3 without a heuristic; the
search stops once the target's ``rhs`` is final, before expanding the target itself:

>>> import numpy as np
>>> from gridbridge import MovementRule
>>> from gridbridge.moves import H_ZERO
>>> from polyplan.kernels.heap import heap_new
>>> st = new_search(np.ones(4), (1, 4), MovementRule(), H_ZERO)
>>> heap, size = start_search(st, heap_new(16), 0, 0, 3, 0.0)
>>> heap, size, expanded, updated, pushed = compute_shortest_path(st, heap, size, 0, 3, 0.0)
>>> flat, cost = extract_path(st, 0, 3)
>>> flat.tolist(), cost, int(expanded)
([3, 2, 1, 0], 3.0, 3)
"""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar, NamedTuple

import numba as nb
import numpy as np

from gridbridge.grid import OccupancyGrid
from gridbridge.moves import (
    H_MANHATTAN,
    H_OCTILE,
    H_ZERO,
    MovementRule,
    block_cells,
    flat_to_cells,
    heuristic,
    move_masks,
    refresh_masks,
)
from gridbridge.planners.base import CellPlan, GridPlanner, GridPlanResult
from polyplan.core import Status, check_choice, check_flag, option_error
from polyplan.errors import InvalidQueryError
from polyplan.kernels.heap import heap_new, heap_pop, heap_push, heap_room, heap_top

__all__ = ["IncrementalPlanner", "SearchArrays", "HEURISTICS", "new_search", "start_search",
           "compute_shortest_path", "update_cells_kernel", "extract_path", "agent_step",
           "main_step"]

#: The ``heuristic`` option of the planners and its kernel code.
HEURISTICS = {"octile": H_OCTILE, "manhattan": H_MANHATTAN, "zero": H_ZERO}

_INF = np.inf


class SearchArrays(NamedTuple):
    """Everything of one incremental search that the kernels read or write, bar the queue
    (which grows by replacement) and the moving scalars (target, ``k_m``).

    Cells are flat indices ``row * cols + col``; the kernels update the arrays in place.
    """

    g: np.ndarray  #: float (n,): cost-to-source estimates, in cells
    rhs: np.ndarray  #: float (n,): one-step lookahead values
    key: np.ndarray  #: float (n, 2): key of the cell's live queue entry, NaN when it has none
    cost: np.ndarray  #: float (n,): traversal costs, inf where blocked
    base: np.ndarray  #: float (n,): the cost a freed cell returns to
    blocked: np.ndarray  #: bool (rows, cols): ``cost == inf``, what the movement rule reads
    masks: np.ndarray  #: uint8 (n,): the move masks of :mod:`gridbridge.moves`
    drs: np.ndarray  #: int (K,): row step of direction k
    dcs: np.ndarray  #: int (K,): column step of direction k
    steps: np.ndarray  #: float (K,): length of direction k, in cells
    corner_cutting: bool
    hmode: int  #: heuristic code of :mod:`gridbridge.moves`


def new_search(cost: np.ndarray, shape: tuple[int, int], rule: MovementRule,
               hmode: int) -> SearchArrays:
    """The arrays of a search that has not started, on flat per-cell ``cost`` (>= 1,
    ``inf`` = blocked) of a grid of ``shape`` (copied)."""
    cost = np.array(cost, dtype=np.float64).reshape(-1)
    n = cost.shape[0]
    blocked = np.isinf(cost).reshape(shape)
    drs, dcs, steps = rule.arrays()
    cc = bool(rule.corner_cutting)
    # What an unblocked cell returns to: its own finite cost, else 1.
    base = np.where(np.isfinite(cost), cost, 1.0)
    return SearchArrays(np.full(n, _INF), np.full(n, _INF), np.full((n, 2), np.nan), cost, base,
                        blocked, move_masks(blocked, drs, dcs, cc), drs, dcs, steps, cc,
                        int(hmode))


# -- compiled core ----------------------------------------------------------------------------

@nb.njit(cache=True, inline="always")
def _below(a, b):
    """Whether ``a < b`` by more than rounding: ``a`` and ``b`` are sums of step costs, the
    heuristic and ``k_m`` taken in different orders for different cells, so two
    mathematically equal values can differ in their last bits (up to about ``1e-16`` times
    the value per term summed)."""
    if a == _INF or b == _INF:
        return a < b
    return a < b - 1e-12 * (abs(a) + abs(b) + 1.0)


@nb.njit(cache=True, inline="always")
def _differ(a, b):
    """Whether ``a`` and ``b`` differ by more than rounding (``inf`` equals only itself)."""
    return _below(a, b) or _below(b, a)


@nb.njit(cache=True, inline="always")
def _before(a1, a2, b1, b2):
    """Whether key ``(a1, a2)`` comes before key ``(b1, b2)``: smaller ``k1`` first, then
    smaller ``k2``, with ``k1`` equal within rounding (an exact comparison would let noise in
    the last bits decide instead of ``k2``, and stop a search early). Unlike the heap's
    order this takes an infinite ``b1``: the key of an unreached target."""
    if _below(a1, b1):
        return True
    if _below(b1, a1):
        return False
    return a2 < b2


# The helpers below run once per neighbour and take only the arrays they read: numba hands a
# called function every field of a SearchArrays (counting a reference to each array), which
# costs more than the helper's own work, and inlining them instead makes the first
# compilation about a third longer.

@nb.njit(cache=True, inline="always")
def _key_of(u, r, c, g, rhs, tr, tc, km, hmode):
    """The key ``(k1, k2)`` of cell ``u`` at ``(r, c)``; the target is at ``(tr, tc)``."""
    m = min(g[u], rhs[u])
    return m + heuristic(r, c, tr, tc, hmode) + km, m


# Inlined, as _best_rhs: a compiled call that returns the heap array costs reference
# counting on every neighbour update, a large part of D* Lite's time per expansion.
@nb.njit(cache=True, inline="always")
def _update_vertex(u, r, c, g, rhs, key, heap, size, tr, tc, km, hmode):
    """UpdateVertex: (re)queue ``u`` (at ``(r, c)``) when inconsistent, unqueue it (lazily)
    otherwise. Returns ``(heap, size, pushed)``."""
    if _differ(g[u], rhs[u]):
        k1, k2 = _key_of(u, r, c, g, rhs, tr, tc, km, hmode)
        if key[u, 0] == k1 and key[u, 1] == k2:
            return heap, size, 0  # its live entry already has this key
        # Queued keys are finite (g and rhs differ), as the heap's order needs.
        heap = heap_room(heap, size)
        size = heap_push(heap, size, k1, -k2, u)
        key[u, 0] = k1
        key[u, 1] = k2
        return heap, size, 1
    key[u, 0] = np.nan  # no live entry: NaN equals no heap key
    return heap, size, 0


@nb.njit(cache=True, inline="always")
def _best_rhs(u, g, cost, masks, cols, drs, dcs, steps):
    """min over the neighbours v of c(u, v) + g(v)."""
    best = _INF
    bits = masks[u]
    cu = cost[u]
    for k in range(drs.shape[0]):
        if (bits >> k) & 1:
            v = u + drs[k] * cols + dcs[k]
            val = steps[k] * (cu + cost[v]) * 0.5 + g[v]
            if val < best:
                best = val
    return best


@nb.njit(cache=True)
def start_search(st, heap, size, source, target, km):
    """Put ``source`` (``rhs = 0``) on the queue of a fresh search towards ``target``;
    returns ``(heap, size)``."""
    cols = st.blocked.shape[1]
    st.rhs[source] = 0.0
    sr = source // cols
    tr = target // cols
    heap, size, _ = _update_vertex(source, sr, source - sr * cols, st.g, st.rhs, st.key, heap,
                                   size, tr, target - tr * cols, km, st.hmode)
    return heap, size


@nb.njit(cache=True)
def update_cells_kernel(st, changed, heap, size, source, target, km):
    """Re-establish the move masks and ``rhs`` after the costs (and ``blocked``) of the flat
    cells ``changed`` were rewritten.

    Every edge whose cost or admissibility a cell affects has both ends in that cell's 3x3
    block (its own steps, and without corner cutting the diagonals past its corners, which
    join its orthogonal neighbours), so each such cell gets its mask and ``rhs`` recomputed
    and is requeued. Returns ``(heap, size, updated, pushed)``.
    """
    g, rhs, key, cost, masks = st.g, st.rhs, st.key, st.cost, st.masks
    drs, dcs, steps, hmode = st.drs, st.dcs, st.steps, st.hmode
    rows, cols = st.blocked.shape
    cand = block_cells(changed, rows, cols)
    refresh_masks(masks, st.blocked, cand, drs, dcs, st.corner_cutting)
    tr = target // cols
    tc = target - tr * cols
    updated = 0
    pushed = 0
    for i in range(cand.shape[0]):
        u = cand[i]
        if u != source:
            rhs[u] = _best_rhs(u, g, cost, masks, cols, drs, dcs, steps)
        r = u // cols
        heap, size, p = _update_vertex(u, r, u - r * cols, g, rhs, key, heap, size, tr, tc, km,
                                       hmode)
        updated += 1
        pushed += p
    return heap, size, updated, pushed


@nb.njit(cache=True)
def compute_shortest_path(st, heap, size, source, target, km):
    """ComputeShortestPath of the optimised D* Lite / LPA*, until ``target`` is consistent
    and no live key comes before its key.

    Returns ``(heap, size, expanded, updated, pushed)``: ``expanded`` counts the cells made
    consistent or raised to ``inf`` (key refreshes excluded), ``updated`` the ``rhs``
    updates of neighbours.
    """
    g, rhs, key, cost, masks = st.g, st.rhs, st.key, st.cost, st.masks
    drs, dcs, steps, hmode = st.drs, st.dcs, st.steps, st.hmode
    cols = st.blocked.shape[1]
    expanded = 0
    updated = 0
    pushed = 0
    tr = target // cols
    tc = target - tr * cols
    nsteps = drs.shape[0]
    while True:
        # Drop stale entries (cell consistent again, or requeued with another key).
        while size > 0:
            kt1, neg_kt2, u = heap_top(heap)
            if kt1 == key[u, 0] and -neg_kt2 == key[u, 1]:
                break
            size = heap_pop(heap, size)[2]
        if size == 0:
            break
        kt1, neg_kt2, u = heap_top(heap)
        kt2 = -neg_kt2
        ms = min(g[target], rhs[target])
        if not (_before(kt1, kt2, ms + km, ms) or _below(g[target], rhs[target])):
            break
        r = u // cols
        c = u - r * cols
        kn1, kn2 = _key_of(u, r, c, g, rhs, tr, tc, km, hmode)
        size = heap_pop(heap, size)[2]
        if _before(kt1, kt2, kn1, kn2):
            # The key was computed with an older k_m: refresh it instead of re-sorting.
            heap = heap_room(heap, size)
            size = heap_push(heap, size, kn1, -kn2, u)
            key[u, 0] = kn1
            key[u, 1] = kn2
            pushed += 1
            continue
        expanded += 1
        key[u, 0] = np.nan
        bits = masks[u]
        cu = cost[u]
        # Overconsistent: settle u and relax its neighbours. Underconsistent: raise u to inf;
        # every cell whose rhs came through u recomputes, and so does u's queue entry (its
        # own rhs does not depend on g(u), so it stays). Both cases share one pass, u itself
        # taking the last turn, so that UpdateVertex (inlined, with the heap's push) is
        # compiled at one place: three copies made this function's first compilation the
        # longest part of a first D* Lite navigation.
        over = g[u] > rhs[u]
        g_old = g[u]
        g[u] = rhs[u] if over else _INF
        gu = g[u]
        for k in range(nsteps + 1):
            if k < nsteps:
                if not (bits >> k) & 1:
                    continue
                v = u + drs[k] * cols + dcs[k]
                if v == source:
                    continue
                if over:
                    val = steps[k] * (cu + cost[v]) * 0.5 + gu
                    # Only a real improvement counts: lowering rhs by rounding noise would
                    # reopen a settled cell and, through it, every cell settled from it.
                    if not _below(val, rhs[v]):
                        continue
                    rhs[v] = val
                else:
                    if rhs[v] != steps[k] * (cu + cost[v]) * 0.5 + g_old:
                        continue
                    rhs[v] = _best_rhs(v, g, cost, masks, cols, drs, dcs, steps)
                vr = r + drs[k]
                vc = c + dcs[k]
                updated += 1
            elif over:
                break
            else:
                v, vr, vc = u, r, c
            heap, size, p = _update_vertex(v, vr, vc, g, rhs, key, heap, size, tr, tc, km,
                                           hmode)
            pushed += p
    return heap, size, expanded, updated, pushed


@nb.njit(cache=True)
def _next_cell(u, g, cost, masks, cols, drs, dcs, steps):
    """The neighbour of ``u`` minimising ``c + g`` and that step's cost; ``(-1, inf)`` when
    every neighbour is at ``inf``."""
    best = _INF
    best_ce = _INF
    bv = -1
    bits = masks[u]
    cu = cost[u]
    for k in range(drs.shape[0]):
        if (bits >> k) & 1:
            v = u + drs[k] * cols + dcs[k]
            ce = steps[k] * (cu + cost[v]) * 0.5
            val = ce + g[v]
            if val < best:
                best = val
                best_ce = ce
                bv = v
    if best == _INF:
        return -1, _INF
    return bv, best_ce


@nb.njit(cache=True)
def extract_path(st, source, target):
    """Greedy walk from ``target`` to ``source``: each step goes to the neighbour
    minimising ``c + g`` (never to ``g = inf``). Returns ``(flat cells, cost)``, or an empty
    array and ``inf`` when the walk fails."""
    n = st.g.shape[0]
    cols = st.blocked.shape[1]
    out = np.empty(n, np.int64)
    out[0] = target
    k = 1
    u = target
    total = 0.0
    while u != source:
        if k >= n:
            return out[:0], _INF
        v, ce = _next_cell(u, st.g, st.cost, st.masks, cols, st.drs, st.dcs, st.steps)
        if v < 0:
            return out[:0], _INF
        total += ce
        u = v
        out[k] = u
        k += 1
    return out[:k], total


@nb.njit(cache=True)
def agent_step(arrays, cells, flags, heap, size, source, target, km, agent, expected):
    """:func:`main_step` for a call from Python, with the search's :class:`SearchArrays` as
    a plain tuple ``arrays`` (``tuple(st)``): numba checks the types of a plain tuple
    argument in half the time of a NamedTuple's, about 1.3 microseconds less per call."""
    return main_step(SearchArrays(*arrays), cells, flags, heap, size, source, target, km,
                     agent, expected)


@nb.njit(cache=True)
def main_step(st, cells, flags, heap, size, source, target, km, agent, expected):
    """One step of the D* Lite main loop for an agent at flat cell ``agent``.

    Writes the sensed cells (``cells`` (N, 2) ``(row, col)``, ``flags`` (N,) bool: blocked; a
    freed cell gets its ``base`` cost) and, when a cost changed or the agent is not where
    the last step sent it (``expected``), moves the search's target to the agent (``k_m``
    grows by ``h(target, agent)``), repairs the edge costs and runs ComputeShortestPath, as
    the paper does only after a change. Then picks the agent's next cell.

    Returns ``(heap, size, target, km, next, expanded, updated, pushed, replanned)``;
    ``next`` is -1 when the goal is unreachable, -2 when a cell is outside the grid, and
    ``agent`` itself at the goal.
    """
    cost, blocked = st.cost, st.blocked
    rows, cols = blocked.shape
    changed = np.empty(cells.shape[0], np.int64)
    n = 0
    for i in range(cells.shape[0]):
        r = cells[i, 0]
        c = cells[i, 1]
        if r < 0 or r >= rows or c < 0 or c >= cols:
            return heap, size, target, km, -2, 0, 0, 0, False
        u = r * cols + c
        val = _INF if flags[i] else st.base[u]
        if cost[u] != val:
            cost[u] = val
            blocked[r, c] = flags[i]
            changed[n] = u
            n += 1
    expanded = updated = pushed = 0
    replanned = n > 0 or agent != expected
    if replanned:
        if agent != target:
            tr = target // cols
            ar = agent // cols
            km += heuristic(tr, target - tr * cols, ar, agent - ar * cols, st.hmode)
            target = agent
        if n > 0:
            heap, size, updated, pushed = update_cells_kernel(st, changed[:n], heap, size,
                                                              source, target, km)
        heap, size, expanded, upd, psh = compute_shortest_path(st, heap, size, source, target,
                                                               km)
        updated += upd
        pushed += psh
        if st.rhs[agent] == _INF:
            return heap, size, target, km, -1, expanded, updated, pushed, True
    if agent == source:
        # At the goal; if it has just been blocked there is no path, as for any blocked goal.
        nxt = agent if cost[source] < _INF else -1
    else:
        # Between changes the agent walks down the g values the last search left exact
        # along its path (the paper's main loop), without moving the search's target.
        nxt, _ = _next_cell(agent, st.g, cost, st.masks, cols, st.drs, st.dcs, st.steps)
    return heap, size, target, km, nxt, expanded, updated, pushed, replanned


# -- the Python layer ---------------------------------------------------------------------------

def _check_costs(costs: Any, grid: OccupancyGrid) -> np.ndarray:
    """The per-cell cost array (flat float, ``inf`` = blocked) of a grid and optional costs."""
    fix = "give per-cell traversal multipliers >= 1 (np.inf = blocked), one per grid cell"
    if costs is None:
        arr = np.ones(grid.shape, np.float64)
    else:
        try:
            arr = np.array(costs, dtype=np.float64)
        except (TypeError, ValueError):
            raise option_error("costs", f"a float array of shape {grid.shape}", costs,
                               fix) from None
        if arr.shape != grid.shape:
            raise option_error("costs", f"an array of the grid's shape {grid.shape}",
                               f"shape {arr.shape}", fix)
        bad = np.isnan(arr) | (arr < 1.0)
        if bad.any():
            raise option_error("costs", "traversal multipliers >= 1 (np.inf = blocked)",
                               float(arr[bad][0]),
                               "rescale the cost grid so that its smallest value is 1")
    return np.where(grid.blocked, np.inf, arr).reshape(-1)


def _check_heuristic(name: Any, rule: MovementRule) -> int:
    """The kernel code of the ``heuristic`` option, which must be consistent with the rule."""
    check_choice("heuristic", name, tuple(HEURISTICS))
    if name == "manhattan" and rule.connectivity == 8:
        raise option_error("heuristic", "'octile' or 'zero' with connectivity=8", name,
                           "'manhattan' is inconsistent with diagonal steps")
    return HEURISTICS[name]


class IncrementalPlanner(GridPlanner):
    """The base of the incremental planners (:class:`~gridbridge.DStarLite`,
    :class:`~gridbridge.LPAStar`): the search state, the map it runs on and the edit API.

    A subclass validates its end points with :meth:`_check_point`, starts the search with
    :meth:`_start_search` and answers with :meth:`_search`. The instance keeps ``g``,
    ``rhs`` and the queue between calls, so unlike the other grid planners it is stateful.

    Parameters
    ----------
    grid : OccupancyGrid
        The initial map (placement and blocked cells).
    connectivity : {4, 8}, default 8
    corner_cutting : bool, default False
        See :class:`~gridbridge.moves.MovementRule`.
    heuristic : {"octile", "manhattan", "zero"}, default "octile"
        Consistent heuristic in cells ("manhattan" only with 4-connectivity).
    costs : array_like of float, shape (rows, cols), optional
        Per-cell traversal multipliers >= 1, ``np.inf`` = blocked (cells blocked in
        ``grid`` are blocked whatever their cost). A step from ``u`` to ``v`` costs its
        length times ``(costs[u] + costs[v]) / 2``; see the module docstring.

    Raises
    ------
    InvalidOptionError
        For a bad option (the message says which and why).
    """

    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = True

    def __init__(self, grid: OccupancyGrid, *, connectivity: int = 8,
                 corner_cutting: bool = False, heuristic: str = "octile",
                 costs: Any = None) -> None:
        # For _build, which the base calls to precompute; dropped there (the costs live on in
        # the search's own copy).
        self._options = (heuristic, costs)
        super().__init__(grid, connectivity=connectivity, corner_cutting=corner_cutting)

    def _build(self) -> None:
        name, costs = self._options
        del self._options
        hmode = _check_heuristic(name, self.rule)
        self._rows, self._cols = self.grid.shape
        self._st = new_search(_check_costs(costs, self.grid), self.grid.shape, self.rule,
                              hmode)
        # The map the planner was built on, which restore_cells returns cells to.
        self._initial = self._st.cost.copy()
        self._heap = heap_new(1024)
        self._size = 0
        self._km = 0.0
        self._ready = False
        self._pending_updated = 0
        self._pending_pushed = 0

    def _start_search(self, source: int, target: int) -> None:
        self._source, self._target = source, target
        # The agent's cell; the search's target catches up with it before the next search.
        self._agent = target
        self._heap, self._size = start_search(self._st, self._heap, self._size, source, target,
                                              self._km)
        self._ready = True

    def _sync_target(self) -> None:
        """Move the search's target to the agent; ``k_m`` grows by ``h(target, agent)``.

        Deferred from the moves to the next change or search, as in the paper's main loop:
        between searches no key is computed, so ``k_m`` only needs to have grown by then.
        """
        if self._agent != self._target:
            r0, c0 = divmod(self._target, self._cols)
            r1, c1 = divmod(self._agent, self._cols)
            self._km += heuristic(r0, c0, r1, c1, self._st.hmode)
            self._target = self._agent

    def _check_point(self, point: Any, role: str) -> tuple[np.ndarray, int]:
        """A world point checked against the current map: ``(point, flat cell)``."""
        p, (r, c) = self.grid.check_point(point, role, blocked=self._st.blocked)
        return p, r * self._cols + c

    def _check_cells(self, cells: Any) -> np.ndarray:
        """Cells ``(row, col)`` inside the grid as flat indices."""
        rc = self.grid.check_cells(cells, "cells")
        return rc[:, 0] * self._cols + rc[:, 1]

    # -- the map ----------------------------------------------------------------------------

    @property
    def blocked(self) -> np.ndarray:
        """The current blocked cells: bool array (rows, cols) (a copy)."""
        return self._st.blocked.copy()

    @property
    def costs(self) -> np.ndarray:
        """The current per-cell costs, ``inf`` where blocked: float array (rows, cols)."""
        return self._st.cost.reshape(self._rows, self._cols).copy()

    def current_grid(self) -> OccupancyGrid:
        """The current map as an :class:`~gridbridge.OccupancyGrid` (same placement)."""
        return self.grid.with_blocked(self._st.blocked)

    def _apply(self, flat: np.ndarray, values: np.ndarray) -> None:
        st = self._st
        changed = np.ascontiguousarray(flat[st.cost[flat] != values])
        st.cost[flat] = values
        st.blocked.reshape(-1)[flat] = np.isinf(values)
        if len(changed) == 0:
            return
        if not self._ready:
            refresh_masks(st.masks, st.blocked, block_cells(changed, self._rows, self._cols),
                          st.drs, st.dcs, st.corner_cutting)
            return
        self._sync_target()
        self._heap, self._size, updated, pushed = update_cells_kernel(
            st, changed, self._heap, self._size, self._source, self._target, self._km)
        self._pending_updated += int(updated)
        self._pending_pushed += int(pushed)

    def update_cells(self, cells: Any, blocked: bool) -> None:
        """Block or unblock cells; the next ``replan`` repairs the plan.

        Parameters
        ----------
        cells : array_like of int, shape (N, 2) or (2,)
            ``(row, col)`` of the cells.
        blocked : bool
            True blocks them (cost ``inf``); False frees them with their original cost
            (1 on a plain grid), literally: a wall of the map the planner was built on
            becomes free too, with cost 1. To take back an earlier change instead (an
            obstacle that appeared is gone), use :meth:`restore_cells`.

        Raises
        ------
        InvalidQueryError
            For a cell outside the grid.
        """
        blocked = check_flag("blocked", blocked)
        flat = self._check_cells(cells)
        values = np.full(len(flat), np.inf) if blocked else self._st.base[flat]
        self._apply(flat, values)

    def restore_cells(self, cells: Any) -> None:
        """Return cells to the map the planner was built on (walls stay walls, costs go
        back to their initial values); the next ``replan`` repairs the plan.

        The undo of :meth:`update_cells` and :meth:`set_costs`: an obstacle that appeared
        over a patch that overlaps walls is removed without opening the walls.

        Parameters
        ----------
        cells : array_like of int, shape (N, 2) or (2,)
            ``(row, col)`` of the cells.

        Raises
        ------
        InvalidQueryError
            For a cell outside the grid.

        Examples
        --------
        >>> import numpy as np
        >>> from gridbridge import DStarLite, OccupancyGrid
        >>> walls = np.zeros((3, 5), bool); walls[:2, 2] = True
        >>> d = DStarLite(OccupancyGrid(walls), (4.5, 0.5))
        >>> d.plan((0.5, 0.5)).cost                     # round the wall, through row 2
        6.82842712474619
        >>> d.update_cells([(1, 2), (2, 2)], True)     # a box closes the gap
        >>> d.replan().status.value
        'no_path'
        >>> d.restore_cells([(1, 2), (2, 2)])          # it goes; the wall cell (1, 2) stays
        >>> d.replan().cost, bool(d.blocked[1, 2])
        (6.82842712474619, True)
        """
        flat = self._check_cells(cells)
        initial = self._initial[flat]
        self._st.base[flat] = np.where(np.isinf(initial), 1.0, initial)
        self._apply(flat, initial)

    def set_costs(self, cells: Any, costs: Any) -> None:
        """Give cells new traversal costs (>= 1, ``np.inf`` blocks).

        Parameters
        ----------
        cells : array_like of int, shape (N, 2)
        costs : float or array_like of float, shape (N,)

        Raises
        ------
        InvalidQueryError
            For a cell outside the grid or a cost below 1.
        """
        flat = self._check_cells(cells)
        vals = np.broadcast_to(np.asarray(costs, dtype=np.float64), flat.shape).copy()
        if np.isnan(vals).any() or (vals < 1.0).any():
            raise InvalidQueryError(f"costs must be >= 1 (np.inf = blocked), got {costs!r}")
        self._st.base[flat] = np.where(np.isfinite(vals), vals, self._st.base[flat])
        self._apply(flat, vals)

    # -- searching ----------------------------------------------------------------------------

    def _search(self, s_point: np.ndarray, g_point: np.ndarray, reverse: bool
                ) -> GridPlanResult:
        """ComputeShortestPath and the result between two world points: the path runs from
        the target to the source, or the other way round with ``reverse``."""
        t0 = time.perf_counter()
        self._sync_target()
        st = self._st
        self._heap, self._size, expanded, updated, pushed = compute_shortest_path(
            st, self._heap, self._size, self._source, self._target, self._km)
        extra = {"expanded": int(expanded), "updated": int(updated) + self._pending_updated,
                 "heap_size": int(self._size)}
        generated = int(pushed) + self._pending_pushed
        self._pending_updated = self._pending_pushed = 0
        # The source's rhs is 0 by definition, so a blocked source (a goal that was
        # blocked while the agent stood on it) has to be caught here.
        if math.isinf(st.rhs[self._target]) or math.isinf(st.cost[self._source]):
            plan = CellPlan(Status.NO_PATH, np.empty((0, 2), np.int64), math.inf,
                            int(expanded), generated, extra=extra)
        else:
            flat, cost = extract_path(st, self._source, self._target)
            if len(flat) == 0:  # pragma: no cover - the search invariants rule this out
                raise RuntimeError("incremental search left an inconsistent path")
            if reverse:
                flat = flat[::-1]
            plan = CellPlan(Status.SOLVED, flat_to_cells(flat, self._cols), float(cost),
                            int(expanded), generated, extra=extra)
        first, last = (self._source, self._target) if reverse else (self._target, self._source)
        return self._finish(plan, (s_point, divmod(first, self._cols)),
                            (g_point, divmod(last, self._cols)), time.perf_counter() - t0)
