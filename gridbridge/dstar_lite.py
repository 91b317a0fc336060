"""D* Lite: incremental replanning for an agent that moves while its map changes.

This module holds the compiled core shared with :mod:`gridbridge.lpa_star` and the
:class:`DStarLite` planner (Koenig & Likhachev, AAAI 2002, the optimised final version).

Both planners keep, per cell, the cost-to-source estimate ``g``, the one-step lookahead
``rhs`` and the key of the cell's live priority-queue entry. The search runs from a
*source* (``rhs = 0``) towards a *target* whose key ends it: D* Lite searches backwards
(source = goal, target = the agent's cell) so that moving the agent keeps every ``g``
valid; LPA* searches forwards (source = start, target = goal). Keys are
``(min(g, rhs) + h(target, s) + k_m, min(g, rhs))``; D* Lite adds
``h(s_last, s_start)`` to ``k_m`` after each move instead of re-sorting the queue, and
LPA* keeps ``k_m = 0``.

The priority queue is an array heap of ``(k1, k2, cell)`` rows with lazy deletion: an
entry is live only while its cell is locally inconsistent (``g != rhs``) and the entry's
key equals the cell's recorded key, so a cell is never searched for inside the heap; a
changed key pushes a fresh entry and the old one is dropped when it reaches the top.
:func:`compute_shortest_path` (ComputeShortestPath) and :func:`update_cells_kernel` (the
edge-cost updates of changed cells) run entirely in numba over flat arrays; the Python
classes keep the state between calls.

Edge costs. Cell ``u`` has a traversal cost ``cost[u] >= 1`` (1 on a plain occupancy
grid, ``inf`` when blocked). The step from ``u`` to a neighbour ``v`` costs
``step * (cost[u] + cost[v]) / 2`` with ``step`` = 1 or sqrt(2) cells: the mean of the two
cells, so the grid graph stays undirected (a backward search needs no separate
predecessor costs). A diagonal step also needs its two orthogonal side cells free (or,
with corner cutting, one of them); the side cells' costs do not enter the step's cost.
Because every step costs at least its length, the octile distance is a consistent
heuristic for any cost grid.
"""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar

import numba as nb
import numpy as np

from polyplan.errors import InvalidQueryError
from polyplan.result import Status

from .grid import OccupancyGrid
from .grid_planner import CellPlan, GridPlanner, GridPlanResult
from .search_kernels import flat_to_cells

__all__ = ["DStarLite", "compute_shortest_path", "update_cells_kernel", "extract_path"]

#: Heuristic codes of the kernels.
H_ZERO, H_MANHATTAN, H_OCTILE = 0, 1, 2
HEURISTICS = {"zero": H_ZERO, "manhattan": H_MANHATTAN, "octile": H_OCTILE}

_INF = np.inf


# -- compiled core ----------------------------------------------------------------------------

@nb.njit(cache=True, inline="always")
def _edge(cost, rows, cols, r, c, dr, dc, step, corner_cutting):
    """Cost of the step (r, c) -> (r + dr, c + dc); ``inf`` when the step is not allowed."""
    r2 = r + dr
    c2 = c + dc
    if r2 < 0 or r2 >= rows or c2 < 0 or c2 >= cols:
        return _INF
    a = cost[r * cols + c]
    b = cost[r2 * cols + c2]
    if a == _INF or b == _INF:
        return _INF
    if dr != 0 and dc != 0:
        sa = cost[r2 * cols + c] == _INF
        sb = cost[r * cols + c2] == _INF
        if corner_cutting:
            if sa and sb:
                return _INF
        elif sa or sb:
            return _INF
    return step * (a + b) * 0.5


@nb.njit(cache=True, inline="always")
def _heur(r0, c0, r1, c1, mode):
    dr = abs(r1 - r0)
    dc = abs(c1 - c0)
    if mode == H_OCTILE:
        if dr > dc:
            return dc * 1.4142135623730951 + (dr - dc)
        return dr * 1.4142135623730951 + (dc - dr)
    if mode == H_MANHATTAN:
        return float(dr + dc)
    return 0.0


@nb.njit(cache=True, inline="always")
def _less(a1, a2, b1, b2):
    """Key order: ``k1`` first, equal within rounding, then ``k2``.

    ``k1`` sums path costs, the heuristic and ``k_m`` in different orders for different
    cells, so two mathematically equal ``k1`` can differ in the last bits; an exact
    comparison would then let the tie-break on ``k2`` fail and stop the search early.
    """
    if a1 == np.inf or b1 == np.inf:
        return a1 < b1 or (a1 == b1 and a2 < b2)
    tol = 1e-10 * (abs(a1) + abs(b1) + 1.0)
    d = a1 - b1
    if d < -tol:
        return True
    if d > tol:
        return False
    return a2 < b2


@nb.njit(cache=True)
def _heap_push(heap, size, k1, k2, node):
    """Insert ``(k1, k2, node)``; returns ``(heap, size)`` (the heap may be a new array)."""
    if size == heap.shape[0]:
        bigger = np.empty((2 * heap.shape[0], 3), np.float64)
        bigger[:size] = heap[:size]
        heap = bigger
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if _less(k1, k2, heap[p, 0], heap[p, 1]):
            heap[i, 0] = heap[p, 0]
            heap[i, 1] = heap[p, 1]
            heap[i, 2] = heap[p, 2]
            i = p
        else:
            break
    heap[i, 0] = k1
    heap[i, 1] = k2
    heap[i, 2] = node
    return heap, size + 1


@nb.njit(cache=True)
def _heap_pop(heap, size):
    """Drop the top entry of a non-empty heap; returns the new size."""
    size -= 1
    if size > 0:
        k1 = heap[size, 0]
        k2 = heap[size, 1]
        x = heap[size, 2]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            right = child + 1
            if right < size and _less(heap[right, 0], heap[right, 1], heap[child, 0],
                                      heap[child, 1]):
                child = right
            if _less(heap[child, 0], heap[child, 1], k1, k2):
                heap[i, 0] = heap[child, 0]
                heap[i, 1] = heap[child, 1]
                heap[i, 2] = heap[child, 2]
                i = child
            else:
                break
        heap[i, 0] = k1
        heap[i, 1] = k2
        heap[i, 2] = x
    return size


@nb.njit(cache=True)
def _update_vertex(u, g, rhs, key, inopen, heap, size, cols, target, km, hmode):
    """UpdateVertex: (re)queue ``u`` when inconsistent, unqueue it (lazily) otherwise.
    Returns ``(heap, size, pushed)``."""
    if g[u] != rhs[u]:
        m = min(g[u], rhs[u])
        r = u // cols
        c = u - r * cols
        tr = target // cols
        k1 = m + _heur(r, c, tr, target - tr * cols, hmode) + km
        if inopen[u] and key[u, 0] == k1 and key[u, 1] == m:
            return heap, size, 0
        heap, size = _heap_push(heap, size, k1, m, u)
        key[u, 0] = k1
        key[u, 1] = m
        inopen[u] = 1
        return heap, size, 1
    inopen[u] = 0
    return heap, size, 0


@nb.njit(cache=True)
def _best_rhs(u, g, cost, rows, cols, drs, dcs, steps, corner_cutting):
    """min over the neighbours v of c(u, v) + g(v)."""
    r = u // cols
    c = u - r * cols
    best = _INF
    for k in range(drs.shape[0]):
        ce = _edge(cost, rows, cols, r, c, drs[k], dcs[k], steps[k], corner_cutting)
        if ce == _INF:
            continue
        val = ce + g[u + drs[k] * cols + dcs[k]]
        if val < best:
            best = val
    return best


@nb.njit(cache=True)
def update_cells_kernel(changed, g, rhs, key, inopen, heap, size, cost, rows, cols, drs, dcs,
                        steps, corner_cutting, hmode, source, target, km):
    """Re-establish ``rhs`` after the costs of the flat cells ``changed`` were rewritten.

    Every edge whose cost or admissibility a cell affects has both ends in that cell's 3x3
    block (its own steps, and without corner cutting the diagonals past its corners, which
    join its orthogonal neighbours), so each such cell gets its ``rhs`` recomputed from its
    neighbours and is requeued. Returns ``(heap, size, updated, pushed)``.
    """
    mark = np.zeros(rows * cols, np.uint8)
    updated = 0
    pushed = 0
    for i in range(changed.shape[0]):
        u0 = changed[i]
        r0 = u0 // cols
        c0 = u0 - r0 * cols
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                r = r0 + dr
                c = c0 + dc
                if r < 0 or r >= rows or c < 0 or c >= cols:
                    continue
                u = r * cols + c
                if mark[u]:
                    continue
                mark[u] = 1
                if u != source:
                    rhs[u] = _best_rhs(u, g, cost, rows, cols, drs, dcs, steps, corner_cutting)
                heap, size, p = _update_vertex(u, g, rhs, key, inopen, heap, size, cols, target,
                                               km, hmode)
                updated += 1
                pushed += p
    return heap, size, updated, pushed


@nb.njit(cache=True)
def compute_shortest_path(g, rhs, key, inopen, heap, size, cost, rows, cols, drs, dcs, steps,
                          corner_cutting, hmode, source, target, km):
    """ComputeShortestPath of the optimised D* Lite / LPA*, until ``target`` is consistent
    and no live key is below its key.

    Returns ``(heap, size, expanded, updated, pushed)``: ``expanded`` counts the cells made
    consistent or raised to ``inf`` (key refreshes excluded), ``updated`` the ``rhs``
    updates of neighbours.
    """
    expanded = 0
    updated = 0
    pushed = 0
    tr = target // cols
    tc = target - tr * cols
    nsteps = drs.shape[0]
    while True:
        # Drop stale entries (cell consistent again, or requeued with another key).
        while size > 0:
            u = np.int64(heap[0, 2])
            if inopen[u] and heap[0, 0] == key[u, 0] and heap[0, 1] == key[u, 1]:
                break
            size = _heap_pop(heap, size)
        if size == 0:
            break
        kt1 = heap[0, 0]
        kt2 = heap[0, 1]
        ms = min(g[target], rhs[target])
        if not (_less(kt1, kt2, ms + km, ms) or rhs[target] > g[target]):
            break
        u = np.int64(heap[0, 2])
        r = u // cols
        c = u - r * cols
        m = min(g[u], rhs[u])
        kn1 = m + _heur(r, c, tr, tc, hmode) + km
        if _less(kt1, kt2, kn1, m):
            # The key was computed with an older k_m: refresh it instead of re-sorting.
            size = _heap_pop(heap, size)
            heap, size = _heap_push(heap, size, kn1, m, u)
            key[u, 0] = kn1
            key[u, 1] = m
            pushed += 1
            continue
        expanded += 1
        if g[u] > rhs[u]:
            # Overconsistent: settle u and relax its neighbours.
            g[u] = rhs[u]
            size = _heap_pop(heap, size)
            inopen[u] = 0
            gu = g[u]
            for k in range(nsteps):
                ce = _edge(cost, rows, cols, r, c, drs[k], dcs[k], steps[k], corner_cutting)
                if ce == _INF:
                    continue
                v = u + drs[k] * cols + dcs[k]
                if v != source and ce + gu < rhs[v]:
                    rhs[v] = ce + gu
                    heap, size, p = _update_vertex(v, g, rhs, key, inopen, heap, size, cols,
                                                   target, km, hmode)
                    updated += 1
                    pushed += p
        else:
            # Underconsistent: raise u to inf; every cell whose rhs came through u recomputes.
            g_old = g[u]
            g[u] = _INF
            for k in range(nsteps):
                ce = _edge(cost, rows, cols, r, c, drs[k], dcs[k], steps[k], corner_cutting)
                if ce == _INF:
                    continue
                v = u + drs[k] * cols + dcs[k]
                if v != source and rhs[v] == ce + g_old:
                    rhs[v] = _best_rhs(v, g, cost, rows, cols, drs, dcs, steps, corner_cutting)
                    heap, size, p = _update_vertex(v, g, rhs, key, inopen, heap, size, cols,
                                                   target, km, hmode)
                    updated += 1
                    pushed += p
            if u != source:
                rhs[u] = _best_rhs(u, g, cost, rows, cols, drs, dcs, steps, corner_cutting)
            heap, size, p = _update_vertex(u, g, rhs, key, inopen, heap, size, cols, target, km,
                                           hmode)
            updated += 1
            pushed += p
    return heap, size, expanded, updated, pushed


@nb.njit(cache=True)
def extract_path(g, cost, rows, cols, drs, dcs, steps, corner_cutting, source, target):
    """Greedy walk from ``target`` to ``source``: each step goes to the neighbour
    minimising ``c + g`` (never to ``g = inf``). Returns ``(flat cells, cost)``, or an empty
    array and ``inf`` when the walk fails."""
    n = rows * cols
    out = np.empty(n, np.int64)
    out[0] = target
    k = 1
    u = target
    total = 0.0
    while u != source:
        if k >= n:
            return out[:0], _INF
        r = u // cols
        c = u - r * cols
        best = _INF
        best_ce = _INF
        bv = -1
        for d in range(drs.shape[0]):
            ce = _edge(cost, rows, cols, r, c, drs[d], dcs[d], steps[d], corner_cutting)
            if ce == _INF:
                continue
            v = u + drs[d] * cols + dcs[d]
            val = ce + g[v]
            if val < best:
                best = val
                best_ce = ce
                bv = v
        if bv < 0 or best == _INF:
            return out[:0], _INF
        total += best_ce
        u = bv
        out[k] = u
        k += 1
    return out[:k], total


# -- shared Python layer ------------------------------------------------------------------------

def _check_costs(costs: Any, grid: OccupancyGrid) -> np.ndarray:
    """The per-cell cost array (flat float, ``inf`` = blocked) of a grid and optional costs."""
    if costs is None:
        arr = np.ones(grid.shape, np.float64)
    else:
        try:
            arr = np.array(costs, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidQueryError(f"costs must be a float array of shape {grid.shape}: "
                                    f"{exc}") from exc
        if arr.shape != grid.shape:
            raise InvalidQueryError(f"costs must have the grid's shape {grid.shape}, got "
                                    f"{arr.shape}")
        if np.isnan(arr).any() or (arr < 1.0).any():
            raise InvalidQueryError("costs must be traversal multipliers >= 1 (np.inf = "
                                    "blocked), without NaN; rescale the cost grid so that "
                                    "its smallest value is 1")
    arr = np.where(grid.blocked, np.inf, arr)
    return np.ascontiguousarray(arr.reshape(-1))


def _check_heuristic(heuristic: Any, connectivity: int) -> int:
    if heuristic not in HEURISTICS:
        raise InvalidQueryError(f"heuristic must be one of {sorted(HEURISTICS)}, got "
                                f"{heuristic!r}")
    if heuristic == "manhattan" and connectivity == 8:
        raise InvalidQueryError("heuristic 'manhattan' is inconsistent with diagonal steps; "
                                "use 'octile' with connectivity=8")
    return HEURISTICS[heuristic]


class _Incremental(GridPlanner):
    """The state and update API shared by :class:`DStarLite` and :class:`LPAStar`."""

    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = True

    def _setup(self, costs: Any, heuristic: Any) -> None:
        rows, cols = self.grid.shape
        self._rows, self._cols = rows, cols
        self._hmode = _check_heuristic(heuristic, self.rule.connectivity)
        self._cost = _check_costs(costs, self.grid)
        # What an unblocked cell returns to: its own finite cost, else 1.
        self._base = np.where(np.isfinite(self._cost), self._cost, 1.0)
        self._drs, self._dcs, self._steps = self.rule.arrays()
        self._cc = bool(self.rule.corner_cutting)
        n = rows * cols
        self._g = np.full(n, np.inf)
        self._rhs = np.full(n, np.inf)
        self._key = np.zeros((n, 2))
        self._inopen = np.zeros(n, np.uint8)
        self._heap = np.empty((1024, 3))
        self._size = 0
        self._km = 0.0
        self._ready = False
        self._pending_updated = 0
        self._pending_pushed = 0

    def _start_search(self, source: int, target: int) -> None:
        self._source, self._target = source, target
        self._rhs[source] = 0.0
        self._heap, self._size, _ = _update_vertex(
            source, self._g, self._rhs, self._key, self._inopen, self._heap, self._size,
            self._cols, target, self._km, self._hmode)
        self._ready = True

    # -- the map ----------------------------------------------------------------------------

    @property
    def blocked(self) -> np.ndarray:
        """The current blocked cells: bool array (rows, cols) (a copy)."""
        return np.isinf(self._cost).reshape(self._rows, self._cols)

    @property
    def costs(self) -> np.ndarray:
        """The current per-cell costs, ``inf`` where blocked: float array (rows, cols)."""
        return self._cost.reshape(self._rows, self._cols).copy()

    def current_grid(self) -> OccupancyGrid:
        """The current map as an :class:`~gridbridge.OccupancyGrid` (same placement)."""
        return self.grid.with_blocked(self.blocked)

    def _check_cells(self, cells: Any) -> np.ndarray:
        try:
            rc = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        except (TypeError, ValueError) as exc:
            raise InvalidQueryError(f"cells must be (row, col) pairs, got {cells!r}") from exc
        if not np.isfinite(rc).all() or (rc != np.round(rc)).any():
            raise InvalidQueryError(f"cells must be integer (row, col) pairs, got {cells!r}")
        rc = rc.astype(np.int64)
        bad = ~self.grid.in_bounds(rc)
        if bad.any():
            r, c = rc[np.argmax(bad)]
            raise InvalidQueryError(f"cell (row {r}, col {c}) is outside the grid of shape "
                                    f"{self.grid.shape}")
        return rc[:, 0] * self._cols + rc[:, 1]

    def _apply(self, flat: np.ndarray, values: np.ndarray) -> None:
        changed = flat[self._cost[flat] != values]
        self._cost[flat] = values
        if not self._ready or len(changed) == 0:
            return
        self._heap, self._size, updated, pushed = update_cells_kernel(
            np.ascontiguousarray(changed), self._g, self._rhs, self._key, self._inopen,
            self._heap, self._size, self._cost, self._rows, self._cols, self._drs, self._dcs,
            self._steps, self._cc, self._hmode, self._source, self._target, self._km)
        self._pending_updated += int(updated)
        self._pending_pushed += int(pushed)

    def update_cells(self, cells: Any, blocked: bool) -> None:
        """Block or unblock cells; the next :meth:`replan` repairs the plan.

        Parameters
        ----------
        cells : array_like of int, shape (N, 2) or (2,)
            ``(row, col)`` of the cells.
        blocked : bool
            True blocks them (cost ``inf``); False frees them with their original cost
            (1 on a plain grid, or 1 for a cell that started blocked).

        Raises
        ------
        InvalidQueryError
            For a cell outside the grid.
        """
        flat = self._check_cells(cells)
        values = np.full(len(flat), np.inf) if blocked else self._base[flat]
        self._apply(flat, values)

    def set_costs(self, cells: Any, costs: Any) -> None:
        """Give cells new traversal costs (>= 1, ``np.inf`` blocks).

        Parameters
        ----------
        cells : array_like of int, shape (N, 2)
        costs : float or array_like of float, shape (N,)
        """
        flat = self._check_cells(cells)
        vals = np.broadcast_to(np.asarray(costs, dtype=np.float64), flat.shape).copy()
        if np.isnan(vals).any() or (vals < 1.0).any():
            raise InvalidQueryError(f"costs must be >= 1 (np.inf = blocked), got {costs!r}")
        self._base[flat] = np.where(np.isfinite(vals), vals, self._base[flat])
        self._apply(flat, vals)

    def _point(self, point: Any, role: str) -> tuple[np.ndarray, int]:
        """Validate a world point against the current map: ``(point, flat cell)``."""
        try:
            p = np.asarray(point, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            p = np.empty(0)
        if p.shape != (2,) or not np.isfinite(p).all():
            raise InvalidQueryError(f"{role} must be a pair of finite numbers (x, y), got "
                                    f"{point!r}")
        r, c = (int(v) for v in self.grid.world_to_cell(p)[0])
        if not self.grid.in_bounds((r, c))[0]:
            raise InvalidQueryError(
                f"{role} ({p[0]:g}, {p[1]:g}) is in cell (row {r}, col {c}), outside the grid "
                f"of shape {self.grid.shape} (bounds {self.grid.bounds}); pick a point inside "
                "the grid")
        if math.isinf(self._cost[r * self._cols + c]):
            raise InvalidQueryError(
                f"{role} ({p[0]:g}, {p[1]:g}) is in blocked cell (row {r}, col {c}) of the grid "
                f"of shape {self.grid.shape}; pick a point in a free cell")
        return p, r * self._cols + c

    # -- searching ----------------------------------------------------------------------------

    def _search(self, s_point: np.ndarray, g_point: np.ndarray, reverse: bool
                ) -> GridPlanResult:
        t0 = time.perf_counter()
        self._heap, self._size, expanded, updated, pushed = compute_shortest_path(
            self._g, self._rhs, self._key, self._inopen, self._heap, self._size, self._cost,
            self._rows, self._cols, self._drs, self._dcs, self._steps, self._cc, self._hmode,
            self._source, self._target, self._km)
        extra = {"expanded": int(expanded), "updated": int(updated) + self._pending_updated,
                 "heap_size": int(self._size)}
        generated = int(pushed) + self._pending_pushed
        self._pending_updated = self._pending_pushed = 0
        if math.isinf(self._rhs[self._target]):
            plan = CellPlan(Status.NO_PATH, np.empty((0, 2), np.int64), math.inf,
                            int(expanded), generated, extra=extra)
        else:
            flat, cost = extract_path(self._g, self._cost, self._rows, self._cols, self._drs,
                                      self._dcs, self._steps, self._cc, self._source,
                                      self._target)
            if len(flat) == 0:  # pragma: no cover - the search invariants rule this out
                raise RuntimeError("incremental search left an inconsistent path")
            if reverse:
                flat = flat[::-1]
            plan = CellPlan(Status.SOLVED, flat_to_cells(flat, self._cols), float(cost),
                            int(expanded), generated, extra=extra)
        return self._result(plan, s_point, g_point, time.perf_counter() - t0)


class DStarLite(_Incremental):
    """D* Lite (Koenig & Likhachev 2002, optimised version): replanning for a moving agent.

    The search runs backwards from the goal, so after the agent moves and cells change,
    :meth:`replan` repairs only the part of the search that the changes affect. Keys use
    the key modifier ``k_m`` (``k_m += h(s_last, s_start)`` after each move) instead of
    re-sorting the queue, and the queue is a heap with lazy deletion. The core loop is
    compiled (numba); the instance keeps ``g``, ``rhs`` and the queue between calls, so
    unlike the other grid planners it is stateful: do not share one between agents.

    It is not in :data:`gridbridge.PLANNERS`: its constructor needs the goal, while
    registered planners are built as ``cls(grid)``.

    Parameters
    ----------
    grid : OccupancyGrid
        The initial map (placement and blocked cells).
    goal : (float, float)
        Goal world point; must lie in a free cell.
    connectivity : {4, 8}, default 8
    corner_cutting : bool, default False
        See :class:`~gridbridge.moves.MovementRule`.
    heuristic : {"octile", "manhattan", "zero"}, default "octile"
        Consistent heuristic in cells ("manhattan" only with 4-connectivity).
    costs : array_like of float, shape (rows, cols), optional
        Per-cell traversal multipliers >= 1, ``np.inf`` = blocked (cells blocked in
        ``grid`` are blocked whatever their cost). A step from ``u`` to ``v`` costs its
        length times ``(costs[u] + costs[v]) / 2``; see the module docstring.

    Attributes
    ----------
    name : str
        ``"dstar_lite"``.
    position : ndarray of shape (2,)
        The agent's current world point (``None`` before the first :meth:`plan`).

    Notes
    -----
    Results are :class:`~gridbridge.GridPlanResult` s of the current position to the goal:
    ``cells`` start at the agent's cell, ``cost`` is the path cost in map units, and
    ``stats.extra`` holds the counters of the last replan: ``expanded`` (cells made
    consistent or raised; also ``stats.expansions``), ``updated`` (``rhs`` updates,
    including those made by :meth:`update_cells` since the previous replan) and
    ``heap_size``. ``NO_PATH`` means ``rhs(start) = inf``.

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import OccupancyGrid
    >>> from gridbridge.dstar_lite import DStarLite
    >>> grid = OccupancyGrid(np.zeros((3, 5), bool))
    >>> planner = DStarLite(grid, goal=(4.5, 0.5))
    >>> res = planner.plan((0.5, 0.5))
    >>> res.cost, res.cells.tolist()
    (4.0, [[0, 0], [0, 1], [0, 2], [0, 3], [0, 4]])
    >>> planner.update_cells([(0, 2), (1, 2)], blocked=True)  # a wall appears
    >>> planner.move_to((0, 1))  # the agent steps (ints: a cell; floats: a world point)
    >>> res = planner.replan()
    >>> round(res.cost, 6), res.cells.tolist()
    (6.414214, [[0, 1], [1, 1], [2, 1], [2, 2], [2, 3], [1, 3], [0, 4]])
    >>> planner.update_cells([(2, 2)], blocked=True)  # the wall closes
    >>> planner.replan().status.value
    'no_path'
    """

    name: ClassVar[str] = "dstar_lite"

    def __init__(self, grid: OccupancyGrid, goal: Any, *, connectivity: int = 8,
                 corner_cutting: bool = False, heuristic: str = "octile",
                 costs: Any = None) -> None:
        super().__init__(grid, connectivity=connectivity, corner_cutting=corner_cutting)
        self._setup(costs, heuristic)
        self._goal_point, self._goal = self._point(goal, "goal")
        self.position: np.ndarray | None = None

    @property
    def goal_cell(self) -> tuple[int, int]:
        """``(row, col)`` of the goal."""
        return divmod(self._goal, self._cols)

    @property
    def cell(self) -> tuple[int, int] | None:
        """``(row, col)`` of the agent (``None`` before the first :meth:`plan`)."""
        return None if not self._ready else divmod(self._target, self._cols)

    def plan(self, start: Any) -> GridPlanResult:
        """Plan from world point ``start`` (the first call starts the search; a later call
        is :meth:`move_to` then :meth:`replan`)."""
        if self._ready:
            self.move_to(start)
            return self.replan()
        p, s = self._point(start, "start")
        self.position = p
        self._start_search(self._goal, s)
        return self.replan()

    def move_to(self, cell_or_point: Any) -> None:
        """Move the agent to a free cell (a pair of ints, ``(row, col)``) or world point (a
        pair with any float); ``k_m`` grows by the heuristic distance moved.

        Raises
        ------
        InvalidQueryError
            Before the first :meth:`plan`, or for a point/cell outside the grid or blocked.
        """
        if not self._ready:
            raise InvalidQueryError("call plan(start) before move_to")
        vals = np.asarray(cell_or_point)
        if vals.shape == (2,) and np.issubdtype(vals.dtype, np.integer):
            p = self.grid.cell_to_world(vals)[0]
            self._check_cells(vals)
        else:
            p = cell_or_point
        p, s = self._point(p, "position")
        r0, c0 = divmod(self._target, self._cols)
        r1, c1 = divmod(s, self._cols)
        self._km += _heur(r0, c0, r1, c1, self._hmode)
        self._target = s
        self.position = p

    def replan(self) -> GridPlanResult:
        """Repair the plan after moves and map changes; the path from the current position."""
        if not self._ready:
            raise InvalidQueryError("call plan(start) before replan")
        return self._search(self.position, self._goal_point, reverse=False)

    def query(self, start: Any, goal: Any, *, max_expansions: int | None = None
              ) -> GridPlanResult:
        """:meth:`plan` from ``start``; ``goal`` must lie in the planner's goal cell, and no
        budget is supported."""
        if max_expansions is not None:
            raise InvalidQueryError("DStarLite does not support max_expansions")
        _, gc = self._point(goal, "goal")
        if gc != self._goal:
            raise InvalidQueryError(f"goal {goal!r} is not in this planner's goal cell "
                                    f"{self.goal_cell}; build a new DStarLite for it")
        return self.plan(start)
