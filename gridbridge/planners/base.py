"""What every grid planner shares: the result type, the query ends, path building, registry.

A grid planner is built as ``cls(grid, *, connectivity=8, corner_cutting=False, ...)`` and
answers ``query(start, goal, *, max_expansions=None)`` with world points, exactly like the
polygon planners (the query template is :class:`polyplan.core.PlannerBase`), so the two
families compare row by row. Subclasses implement :meth:`GridPlanner._plan_cells` on cells
and return a :class:`CellPlan`; this base checks the points, and turns the cells into a world
path whose first and last points are the exact start and goal.

A query costs what it touches, not the grid's size: the compiled searches keep their
per-cell arrays (cost so far, parent, state) in a :class:`SearchScratch` that the planner
reuses from query to query. A generation *stamp* per cell says which query wrote it (a query
bumps the generation, :func:`next_epoch`), so nothing is cleared between queries. A
:class:`ScratchPool` hands each query in flight a scratch of its own, so one planner can be
queried from several threads at once.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numba as nb
import numpy as np

from gridbridge.grid import OccupancyGrid
from gridbridge.moves import MovementRule, MoveTable, flat_to_cells
from polyplan.core import (
    GoalCache,
    PlannerBase,
    PlanResult,
    Registry,
    SearchStats,
    Status,
    check_int,
    check_type,
)
from polyplan.core.result import GROW_CODE, BuildStats, frozen_points, unchecked
from polyplan.kernels.paths import trace_parents

__all__ = ["GridPlanResult", "GridPlanner", "FieldPlanner", "CellPlan", "PLANNERS", "register",
           "check_grid", "SearchScratch", "ScratchPool", "next_epoch", "EPOCH_LIMIT",
           "GROW_CODE", "world_path"]

#: Registry name -> grid planner class. Every class is constructed as ``cls(grid)``.
PLANNERS = Registry("grid planner")

#: Class decorator: add a grid planner class to :data:`PLANNERS` under ``cls.name``.
register = PLANNERS.register

_NO_CELLS = np.empty((0, 2), np.int64)
_NO_CELLS.setflags(write=False)
_NO_POINTS = np.empty((0, 2))
_NO_POINTS.setflags(write=False)

#: Generations a scratch counts before its stamps are cleared: a stamp is
#: ``generation << 4 | state`` in an int32 (4 bits of per-search state: open, closed, ...).
EPOCH_LIMIT = 2**27


@nb.njit(cache=True)
def next_epoch(stamp, epoch):
    """Start a query on a scratch: the new generation ``e`` (stored in ``epoch[0]``).

    A cell's entries belong to this query only where ``stamp[cell] >> 4 == e``; every other
    cell reads as unseen, whatever its g and parent hold. When the generations run out the
    stamps are cleared once (every ``EPOCH_LIMIT`` queries) and counting starts again.
    """
    e = epoch[0] + 1
    if e >= EPOCH_LIMIT:
        stamp[:] = 0
        e = 1
    epoch[0] = e
    return e


class SearchScratch:
    """The per-cell arrays and buffers of one compiled grid search, kept between queries.

    Attributes
    ----------
    g : float64 ndarray of shape (n,)
        Cost so far.
    parent : int64 ndarray of shape (n,)
        Flat parent cell.
    stamp : int32 ndarray of shape (n,)
        ``generation << 4 | state`` of the query that last wrote the cell (see
        :func:`next_epoch`); zero-filled once, never cleared per query.
    epoch : int64 ndarray of shape (1,)
        The last generation used.
    order : int64 ndarray of shape (n,)
        The cells in the order a search closes them (each at most once).
    heap : float64 ndarray of shape (capacity, 3)
        The open list (:mod:`polyplan.kernels.heap`).
    stack : int64 ndarray of shape (capacity, 2)
        A depth-first search's stack of ``(cell, parent)``.

    Notes
    -----
    Only ``stamp`` is written when made (and calloc gives it zero pages lazily): ``g``,
    ``parent`` and ``order`` are read only where this query wrote them, so their pages are
    not touched until a search does.

    The kernels never grow ``heap`` or ``stack`` themselves: a buffer variable that is
    reassigned inside a numba loop costs a reference-count increment and decrement per
    iteration (about 6 ns, as much as the rest of a JPS+ expansion), so a kernel whose buffer
    is full stops with :data:`GROW_CODE`, and its caller calls :meth:`grow` and runs the
    query again. The room is kept, so that happens a few times in a planner's life.
    """

    __slots__ = ("g", "parent", "stamp", "epoch", "order", "heap", "stack")

    def __init__(self, n: int) -> None:
        self.g = np.empty(n, np.float64)
        self.parent = np.empty(n, np.int64)
        self.stamp = np.zeros(n, np.int32)
        self.epoch = np.zeros(1, np.int64)
        self.order = np.empty(max(n, 1), np.int64)
        self.heap = np.empty((1024, 3), np.float64)
        self.stack = np.empty((64, 2), np.int64)

    def grow(self) -> None:
        """Twice the room in ``heap`` and ``stack`` (their contents are not kept: a query
        that ran out of room starts again)."""
        self.heap = np.empty((2 * len(self.heap), 3), np.float64)
        self.stack = np.empty((2 * len(self.stack), 2), np.int64)


class ScratchPool:
    """Scratch objects for the queries of one planner, one per query in flight.

    :meth:`take` hands out a free scratch (a new one, ``kind(n)``, when all are in use) and
    :meth:`give` returns it; ``list.pop`` and ``list.append`` are atomic, so queries from
    several threads never share one, and the pool holds as many as were ever in flight at
    once. A planner makes its pool empty: the first query pays for the first scratch.
    """

    __slots__ = ("kind", "n", "_free")

    def __init__(self, kind: type, n: int) -> None:
        self.kind = kind
        self.n = n
        self._free: list[Any] = []

    def take(self) -> Any:
        """A scratch no other query is using."""
        try:
            return self._free.pop()
        except IndexError:
            return self.kind(self.n)

    def give(self, scratch: Any) -> None:
        """Return a scratch taken with :meth:`take`."""
        self._free.append(scratch)

    def __len__(self) -> int:
        return len(self._free)

    def __getitem__(self, i: int) -> Any:
        return self._free[i]


@nb.njit(cache=True)
def world_path(cells, sx, sy, tx, ty, ox, oy, res):
    """The world path of a cell path and its length.

    The exact start ``(sx, sy)``, the centres of ``cells`` (int array (K, 2) of
    ``(row, col)``, on a grid with corner ``(ox, oy)`` and cell size ``res``) and the exact
    goal, with each point that repeats the one before it dropped; two points (both the
    start, or start and goal) when fewer remain. Returns ``(path (N, 2), length)``.
    """
    k = cells.shape[0]
    out = np.empty((k + 2, 2))
    out[0, 0] = sx
    out[0, 1] = sy
    n = 1
    for i in range(k):
        x = ox + (cells[i, 1] + 0.5) * res
        y = oy + (cells[i, 0] + 0.5) * res
        if x != out[n - 1, 0] or y != out[n - 1, 1]:
            out[n, 0] = x
            out[n, 1] = y
            n += 1
    if tx != out[n - 1, 0] or ty != out[n - 1, 1] or n < 2:
        out[n, 0] = tx
        out[n, 1] = ty
        n += 1
    length = 0.0
    for i in range(1, n):
        length += math.hypot(out[i, 0] - out[i - 1, 0], out[i, 1] - out[i - 1, 1])
    return out[:n].copy(), length


def check_grid(grid: Any) -> OccupancyGrid:
    """``grid`` itself; raise :class:`~polyplan.InvalidOptionError` unless it is an
    :class:`~gridbridge.OccupancyGrid`."""
    return check_type("grid", grid, OccupancyGrid, "a gridbridge.OccupancyGrid",
                      "build one with OccupancyGrid(blocked) or "
                      "gridbridge.rasterize(pmap, resolution)")


@dataclass(frozen=True)
class GridPlanResult(PlanResult):
    """A :class:`polyplan.PlanResult` with the grid search's cells.

    Attributes
    ----------
    cells : int ndarray of shape (K, 2)
        ``(row, col)`` of the path's cells (or corner cells of an any-angle path), start
        cell first; empty unless solved.
    visited : int ndarray of shape (M, 2)
        The cells the search expanded, for plotting.
    cost : float
        Path cost on the grid in map units (cell centre to cell centre); ``inf`` unless
        solved. ``length`` is the world path's length, from the exact start to the exact goal.
    """

    cells: np.ndarray = field(default_factory=lambda: np.empty((0, 2), np.int64))
    visited: np.ndarray = field(default_factory=lambda: np.empty((0, 2), np.int64))
    cost: float = math.inf

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("cells", "visited"):
            object.__setattr__(self, name, frozen_points(getattr(self, name), 2, name,
                                                         np.int64))


@dataclass
class CellPlan:
    """What a subclass's :meth:`GridPlanner._plan_cells` returns (cells, not world points)."""

    status: Status
    cells: np.ndarray  # (K, 2) path cells, start cell first; empty unless solved
    cost: float  # in cells (multiplied by the resolution by the base class)
    expansions: int = 0
    generated: int = 0
    visited: np.ndarray | None = None  # (M, 2) expanded cells
    extra: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_search(cls, code: int, parent: np.ndarray, target: int, cost: float,
                    order: np.ndarray, expanded: int, generated: int, cols: int,
                    extra: dict[str, Any] | None = None) -> CellPlan:
        """The plan of a compiled search on flat cells: its status ``code``, the ``parent``
        array to walk back from ``target``, the path ``cost`` in cells, and the cells it
        expanded (``order[:expanded]``)."""
        status = Status.from_code(code)
        visited = flat_to_cells(order[:expanded], cols)
        if status is not Status.SOLVED:
            return cls(status, _NO_CELLS, math.inf, int(expanded), int(generated), visited,
                       extra or {})
        cells = flat_to_cells(trace_parents(parent, target), cols)
        return cls(Status.SOLVED, cells, float(cost), int(expanded), int(generated), visited,
                   extra or {})

    @classmethod
    def from_kernel(cls, code: int, cells: np.ndarray, cost: float, visited: np.ndarray,
                    expanded: int, generated: int, extra: dict[str, Any] | None = None
                    ) -> CellPlan:
        """The plan of a compiled search that hands back finished cells: ``cells`` and
        ``visited`` (int64 arrays (K, 2) and (M, 2), ``cells`` empty unless solved) must be
        arrays the kernel made for this query, which the result then keeps as they are."""
        status = Status.from_code(code)
        extra = extra if extra is not None else {}
        if status is not Status.SOLVED:
            plan = cls(status, _NO_CELLS, math.inf, int(expanded), int(generated), visited,
                       extra)
        else:
            plan = cls(status, cells, float(cost), int(expanded), int(generated), visited,
                       extra)
        # The kernel's arrays are its own (nothing else refers to them), so the result may
        # take them without a copy: _finish checks that these very objects are still the
        # plan's before it does.
        plan._own = (plan.cells, visited)
        return plan


class GridPlanner(PlannerBase):
    """Base class of the grid planners (see the module docstring).

    Parameters
    ----------
    grid : OccupancyGrid
    connectivity : {4, 8}, default 8
    corner_cutting : bool, default False
        See :class:`~gridbridge.moves.MovementRule`.

    Notes
    -----
    ``query`` returns a :class:`GridPlanResult`; it raises
    :class:`~polyplan.InvalidQueryError` when start or goal lies outside the grid or in a
    blocked cell (the message names the point, the cell and the grid shape).
    """

    def __init__(self, grid: OccupancyGrid, *, connectivity: int = 8,
                 corner_cutting: bool = False) -> None:
        self.grid = check_grid(grid)
        t0 = time.perf_counter()
        rows, cols = self.grid.shape
        self._scratch = ScratchPool(SearchScratch, rows * cols)
        self.rule = MovementRule(connectivity=connectivity, corner_cutting=corner_cutting)
        self._build()
        self.build_stats = BuildStats(time_s=time.perf_counter() - t0,
                                      extra=self._build_extra())

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.grid!r}, connectivity={self.rule.connectivity}, "
                f"corner_cutting={self.rule.corner_cutting})")

    # -- hooks for subclasses ---------------------------------------------------------------

    def _build(self) -> None:
        """Precomputation that does not depend on the query: by default the move table."""
        self._moves = MoveTable(self.grid.blocked, self.rule)

    def _build_extra(self) -> dict[str, Any]:
        return {}

    def _plan_cells(self, start: tuple[int, int], goal: tuple[int, int],
                    max_expansions: int) -> CellPlan:
        """Plan between two free cells; ``max_expansions`` is -1 for no budget."""
        raise NotImplementedError

    # -- the query template ------------------------------------------------------------------

    def _check_ends(self, start: Any, goal: Any) -> tuple[tuple, tuple]:
        return self.grid.check_point(start, "start"), self.grid.check_point(goal, "goal")

    def _plan(self, s: tuple, t: tuple, budget: int) -> CellPlan:
        return self._plan_cells(s[1], t[1], budget)

    def _finish(self, plan: CellPlan, s: tuple, t: tuple, elapsed: float) -> GridPlanResult:
        (sp, _), (tp, _) = s, t
        cells, visited = plan.cells, plan.visited
        own = getattr(plan, "_own", None)
        if own is not None and own[0] is cells and own[1] is visited:
            # Fresh kernel output of the right shape and dtype (CellPlan.from_kernel).
            cells.setflags(write=False)
            visited.setflags(write=False)
        else:
            visited = _NO_CELLS if visited is None else frozen_points(visited, 2, "visited",
                                                                       np.int64)
            if plan.status is Status.SOLVED:
                cells = frozen_points(np.asarray(cells, dtype=np.int64).reshape(-1, 2), 2,
                                      "cells", np.int64)
        stats = unchecked(SearchStats, {"expansions": plan.expansions,
                                        "generated": plan.generated, "time_s": elapsed,
                                        "extra": dict(plan.extra)})
        if plan.status is not Status.SOLVED:
            return unchecked(GridPlanResult, {
                "status": plan.status, "path": _NO_POINTS, "length": math.inf,
                "planner": self.name, "stats": stats, "cells": _NO_CELLS, "visited": visited,
                "cost": math.inf})
        grid = self.grid
        ox, oy = grid.origin
        # The exact query points join the centres of their own cells: that segment stays in
        # the cell, so every line-of-sight guarantee between centres carries over to the path.
        path, length = world_path(cells if cells.flags.c_contiguous else
                                  np.ascontiguousarray(cells), float(sp[0]), float(sp[1]),
                                  float(tp[0]), float(tp[1]), float(ox), float(oy),
                                  float(grid.resolution))
        path.setflags(write=False)
        return unchecked(GridPlanResult, {
            "status": Status.SOLVED, "path": path, "length": length, "planner": self.name,
            "stats": stats, "cells": cells, "visited": visited,
            "cost": float(plan.cost) * grid.resolution})

    def query(self, start: Any, goal: Any, *, max_expansions: int | None = None
              ) -> GridPlanResult:
        """Plan from world point ``start`` to world point ``goal``.

        Returns
        -------
        GridPlanResult
            ``SOLVED`` with a world path from the exact start through the centres of the
            path cells to the exact goal, ``NO_PATH`` when the goal's cell cannot be reached,
            or ``BUDGET_EXHAUSTED``.

        Raises
        ------
        InvalidQueryError
            When start or goal lies outside the grid or in a blocked cell (the message
            names the point, the cell and the grid shape), or for a bad budget.
        """
        return self._query(start, goal, max_expansions)


class FieldPlanner(GridPlanner):
    """Base of the planners that compute a field over the whole grid per goal (wavefront,
    distance transform) and answer every start from it.

    The last ``cache_size`` goals' fields are kept (least recently used dropped; 0 keeps
    none). A query never changes a field, so a cached answer is the answer a fresh planner
    would give; budgets are checked against the work the field took, cached or not.
    Subclasses implement :meth:`_compute_field`, :meth:`_reached` and :meth:`_descend`.
    """

    def __init__(self, grid: OccupancyGrid, *, connectivity: int = 8,
                 corner_cutting: bool = False, cache_size: int = 8) -> None:
        self._fields = GoalCache(check_int("cache_size", cache_size, minimum=0,
                                           fix="give how many goals' fields to keep"))
        super().__init__(grid, connectivity=connectivity, corner_cutting=corner_cutting)

    def _compute_field(self, goal: int, max_expansions: int
                       ) -> tuple[np.ndarray | None, int, dict[str, Any]]:
        """``(field over flat cells, work, extra)`` for flat goal cell ``goal``; the field
        is None when the work would exceed ``max_expansions`` (-1: no budget)."""
        raise NotImplementedError

    def _goal_field(self, goal: int, max_expansions: int
                    ) -> tuple[np.ndarray | None, int, dict[str, Any]]:
        """:meth:`_compute_field` through the cache; a field that took more work than the
        budget is ``(None, budget, {})``."""
        entry = self._fields.get(goal)
        if entry is None:
            field_, work, extra = self._compute_field(goal, max_expansions)
            if field_ is None:
                return None, max_expansions, {}
            field_.setflags(write=False)
            entry = (field_, int(work), extra)
            self._fields.put(goal, entry)
        field_, work, extra = entry
        if 0 <= max_expansions < work:
            return None, max_expansions, {}
        return field_, work, dict(extra)

    def _goal_index(self, goal: Any) -> int:
        """The flat cell of a world point, checked like a query's goal."""
        _, (r, c) = self.grid.check_point(goal, "goal")
        return r * self._moves.cols + c

    def _reached(self, field_: np.ndarray) -> np.ndarray:
        """Bool array over flat cells: the field reached the cell."""
        raise NotImplementedError

    def _descend(self, field_: np.ndarray, start: int, goal: int
                 ) -> tuple[np.ndarray, float, dict[str, Any]]:
        """The path from flat cell ``start`` down the field: ``(flat cells, cost in cells,
        extra counters)``."""
        raise NotImplementedError

    def _generated(self, work: int) -> int:
        """What the field's work counts as generated nodes (0: the field has no open list)."""
        return 0

    def _plan_cells(self, start: tuple[int, int], goal: tuple[int, int],
                    max_expansions: int) -> CellPlan:
        cols = self._moves.cols
        g = goal[0] * cols + goal[1]
        s = start[0] * cols + start[1]
        field_, work, extra = self._goal_field(g, max_expansions)
        gen = self._generated(work)
        if field_ is None:
            return CellPlan(Status.BUDGET_EXHAUSTED, _NO_CELLS, math.inf, work, gen)
        reached = self._reached(field_)
        visited = flat_to_cells(np.flatnonzero(reached), cols)
        if not reached[s]:
            return CellPlan(Status.NO_PATH, _NO_CELLS, math.inf, work, gen, visited, extra)
        path, cost, more = self._descend(field_, s, g)
        return CellPlan(Status.SOLVED, flat_to_cells(path, cols), float(cost), work, gen,
                        visited, {**extra, **more})
