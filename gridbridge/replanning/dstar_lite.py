"""D* Lite (Koenig & Likhachev, AAAI 2002, the optimised final version): replanning for an
agent that moves while its map changes.

The search runs backwards from the goal on the incremental core of
:mod:`gridbridge.replanning.incremental` (keys, queue, edge costs and rounding are described
there), so moving the agent keeps every ``g`` valid and a change of the map repairs only the
part of the search it affects.
"""

from __future__ import annotations

from typing import Any, ClassVar, NamedTuple

import numba as nb
import numpy as np

from gridbridge.grid import OccupancyGrid
from gridbridge.moves import flat_to_cells
from gridbridge.planners.base import GridPlanResult
from gridbridge.replanning.clock import monotonic_ns
from gridbridge.replanning.incremental import (
    IncrementalPlanner,
    agent_step,
    extract_path,
    main_step,
)
from gridbridge.replanning.robot import CELL, CONTINUE, Robot, T, halt, log_step, move, sense
from polyplan.core import NO_PATH_CODE
from polyplan.errors import InvalidQueryError

__all__ = ["DStarLite", "AgentStep"]

_NO_CELLS = np.empty((0, 2), np.int64)
_NO_FLAGS = np.empty(0, np.bool_)


class AgentStep(NamedTuple):
    """What :meth:`DStarLite.step` returns."""

    next_cell: tuple[int, int] | None
    expanded: int
    updated: int
    replanned: bool


class DStarLite(IncrementalPlanner):
    """D* Lite (Koenig & Likhachev 2002, optimised version): replanning for a moving agent.

    The search runs backwards from the goal, so after the agent moves and cells change,
    :meth:`replan` repairs only the part of the search that the changes affect. Keys use
    the key modifier ``k_m`` (``k_m += h(s_last, s_start)`` at the first change or replan
    after moves) instead of re-sorting the queue, and the queue is a heap with lazy
    deletion. The core loop is compiled (numba); the instance keeps ``g``, ``rhs`` and the
    queue between calls, so unlike the other grid planners it is stateful: do not share one
    between agents.

    Three ways to drive it: :meth:`update_cells` / :meth:`move_to` / :meth:`replan`, which
    validate their input and return full results; :meth:`step`, one compiled call per
    step of a navigation loop (sensed cells in, next cell out); or :meth:`drive`, the
    whole sense -> plan -> move loop of a simulated robot in one compiled call (what
    :func:`gridbridge.navigate` uses); then :meth:`path_cells`, :attr:`g_values` and
    :attr:`rhs_values` to look at the plan.

    It is not in :data:`gridbridge.PLANNERS`: its constructor needs the goal, while
    registered planners are built as ``cls(grid)``.

    Parameters
    ----------
    grid : OccupancyGrid
        The initial map (placement and blocked cells).
    goal : (float, float)
        Goal world point; must lie in a free cell.
    connectivity, corner_cutting, heuristic, costs
        The movement rule, the heuristic and per-cell traversal costs, as for
        :class:`~gridbridge.replanning.incremental.IncrementalPlanner`.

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
    >>> from gridbridge.replanning.dstar_lite import DStarLite
    >>> grid = OccupancyGrid(np.zeros((3, 5), bool))
    >>> planner = DStarLite(grid, goal=(4.5, 0.5))
    >>> res = planner.plan((0.5, 0.5))
    >>> res.cost, res.cells.tolist()
    (4.0, [[0, 0], [0, 1], [0, 2], [0, 3], [0, 4]])
    >>> planner.update_cells([(0, 2), (1, 2)], blocked=True)  # a wall appears
    >>> planner.move_to((0, 1))  # the agent steps to cell (0, 1); move_to_point((1.5, 0.5))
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
        super().__init__(grid, connectivity=connectivity, corner_cutting=corner_cutting,
                         heuristic=heuristic, costs=costs)
        self._goal_point, self._goal = self._check_point(goal, "goal")
        self._arrays = tuple(self._st)  # the search's arrays as agent_step takes them
        self._position: np.ndarray | None = None
        self._expected = -1  # the cell the last step() sent the agent to

    @property
    def goal_cell(self) -> tuple[int, int]:
        """``(row, col)`` of the goal."""
        return divmod(self._goal, self._cols)

    @property
    def position(self) -> np.ndarray | None:
        """The agent's current world point, ``(x, y)`` (``None`` before the first
        :meth:`plan`); after :meth:`step`, its cell's centre."""
        if self._position is None and self._ready:
            self._position = self.grid.cell_to_world(divmod(self._agent, self._cols))
        return self._position

    @position.setter
    def position(self, point: np.ndarray) -> None:
        self._position = point

    @property
    def cell(self) -> tuple[int, int] | None:
        """``(row, col)`` of the agent (``None`` before the first :meth:`plan`)."""
        return None if not self._ready else divmod(self._agent, self._cols)

    @property
    def g_values(self) -> np.ndarray:
        """The cost-to-goal estimates ``g`` in cells (``inf`` where unknown or unreachable):
        float array (rows, cols) (a copy)."""
        return self._st.g.reshape(self._rows, self._cols).copy()

    @property
    def rhs_values(self) -> np.ndarray:
        """The one-step lookahead values ``rhs`` in cells: float array (rows, cols) (a
        copy)."""
        return self._st.rhs.reshape(self._rows, self._cols).copy()

    def plan(self, start: Any) -> GridPlanResult:
        """Plan from world point ``start`` (the first call starts the search; a later call
        is :meth:`move_to_point` then :meth:`replan`)."""
        if self._ready:
            self.move_to_point(start)
            return self.replan()
        p, s = self._check_point(start, "start")
        self.position = p
        self._start_search(self._goal, s)
        return self.replan()

    def move_to(self, cell: Any) -> None:
        """Move the agent to a free cell ``(row, col)`` (integers, like the cells of a
        result); :meth:`move_to_point` takes a world point. ``k_m`` grows by the heuristic
        distance moved at the next change or replan.

        Raises
        ------
        TypeError
            For a cell that is not a pair of integers (a world point goes to
            :meth:`move_to_point`).
        InvalidQueryError
            Before the first :meth:`plan`, or for a cell outside the grid or blocked.
        """
        vals = np.asarray(cell)
        if vals.shape != (2,) or not np.issubdtype(vals.dtype, np.integer):
            raise TypeError(f"move_to takes a cell (row, col) of two integers, got {cell!r:.60}; "
                            "for a world point (x, y) use move_to_point")
        self._check_cells(vals)
        self.move_to_point(self.grid.cell_to_world(vals))

    def move_to_point(self, point: Any) -> None:
        """Move the agent to the free cell holding world point ``(x, y)``.

        Raises
        ------
        InvalidQueryError
            Before the first :meth:`plan`, or for a point outside the grid or blocked.
        """
        if not self._ready:
            raise InvalidQueryError("call plan(start) before moving the agent")
        p, s = self._check_point(point, "position")
        self._agent = s
        self.position = p

    def step(self, cell: Any, cells: Any = None, blocked: Any = None) -> AgentStep:
        """One step of the paper's main loop, for a navigation loop: the agent is at
        ``cell`` and has just sensed ``cells``; returns where to go next.

        The changed costs are repaired and the plan recomputed only when a sensed cell
        differs from the planner's map or the agent is not at the cell the previous step
        named; otherwise the agent keeps walking down the ``g`` values. The whole step is
        one compiled call with no per-cell checks beyond the grid's bounds, so it costs a few
        microseconds plus the search's own work; :meth:`update_cells`, :meth:`move_to` and
        :meth:`replan` are the validated, result-building equivalents.

        Parameters
        ----------
        cell : (int, int)
            ``(row, col)`` of the agent, a free cell on the planner's map (the start cell
            on the first call, which starts the search).
        cells : int array_like of shape (N, 2), optional
            ``(row, col)`` of sensed cells.
        blocked : bool array_like of shape (N,), optional
            Their state: blocked (cost ``inf``) or free (their original cost).

        Returns
        -------
        AgentStep
            ``next_cell`` (the agent's cell itself at the goal, ``None`` when the goal is
            unreachable on the map), ``expanded`` and ``updated`` (this step's counters, as
            in :meth:`replan`) and ``replanned`` (whether a search ran).

        Raises
        ------
        InvalidQueryError
            For a sensed cell outside the grid, or a first ``cell`` that is outside or
            blocked.
        """
        r, c = int(cell[0]), int(cell[1])
        u = r * self._cols + c
        if not self._ready:
            self._check_point(self.grid.cell_to_world((r, c)), "start")
            self._start_search(self._goal, u)
            self._expected = -1
        if cells is None:
            cells, blocked = _NO_CELLS, _NO_FLAGS
        elif not (isinstance(cells, np.ndarray) and cells.dtype == np.int64 and cells.ndim == 2
                  and isinstance(blocked, np.ndarray) and blocked.dtype == np.bool_):
            cells = np.asarray(cells, np.int64).reshape(-1, 2)
            blocked = np.broadcast_to(np.asarray(blocked, np.bool_), len(cells))
        (self._heap, self._size, self._target, self._km, nxt, expanded, updated, pushed,
         replanned) = agent_step(
            self._arrays, cells, blocked, self._heap, self._size, self._source, self._target,
            self._km, u, self._expected)
        if nxt == -2:
            raise InvalidQueryError(f"a sensed cell is outside the grid of shape "
                                    f"{self.grid.shape}")
        self._agent = u
        self._position = None  # the agent's cell centre, built when asked for
        if self._pending_updated:
            updated += self._pending_updated
            self._pending_updated = self._pending_pushed = 0
        if nxt < 0:
            self._expected = -1
            return AgentStep(None, expanded, updated, replanned)
        self._expected = nxt
        return AgentStep(divmod(nxt, self._cols), expanded, updated, replanned)

    def drive(self, robot: Robot, stop: int) -> int:
        """Run the robot's sense -> plan -> move loop (:mod:`~gridbridge.replanning.robot`)
        with this planner, as :meth:`step` would step by step, in one compiled call, from
        step ``robot.state[T]`` until step ``stop``, the goal or no path.

        The robot's map must be the planner's, and its cell free on it (the start cell on
        the first call, which starts the search). Returns the code of :func:`halt` that
        ended the loop, or ``NO_PATH_CODE``.
        """
        if not self._ready:
            self._start_search(self._goal, int(robot.state[CELL]))
            self._expected = -1
        first = int(robot.state[T])
        (self._heap, self._size, self._target, self._km, self._expected, agent, code) = _drive(
            self._st, self._heap, self._size, self._source, self._target, self._km,
            self._expected, robot, stop)
        if agent >= 0:  # the cell of the last plan, which path_cells starts from
            self._agent = int(agent)
            self._position = None
            if self._pending_updated:
                robot.updated[first] += self._pending_updated
                self._pending_updated = self._pending_pushed = 0
        return int(code)

    def path_cells(self) -> np.ndarray:
        """The agent's current plan as ``(row, col)`` cells, agent first (empty when the
        goal is unreachable): the greedy descent of ``g`` that :meth:`step` follows, valid
        after a :meth:`step` or :meth:`replan`."""
        if not self._ready:
            raise InvalidQueryError("call plan(start) or step(cell) first")
        flat, _ = extract_path(self._st, self._source, self._agent)
        return flat_to_cells(flat, self._cols)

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
        _, gc = self._check_point(goal, "goal")
        if gc != self._goal:
            raise InvalidQueryError(f"goal {goal!r} is not in this planner's goal cell "
                                    f"{self.goal_cell}; build a new DStarLite for it")
        return self.plan(start)


@nb.njit(cache=True)
def _drive(st, heap, size, source, target, km, expected, robot, stop):
    """The loop of :meth:`DStarLite.drive`; returns ``(heap, size, target, km, expected,
    agent, code)``, ``agent`` the cell of the last plan (-1 when none was made)."""
    code = CONTINUE
    agent = -1
    while True:
        code = halt(robot, stop)
        if code != CONTINUE:
            break
        n = sense(robot)
        agent = robot.state[CELL]
        t0 = monotonic_ns()
        heap, size, target, km, nxt, expanded, updated, _, replanned = main_step(
            st, robot.sensed_cells[:n], robot.sensed_flags[:n], heap, size, source, target,
            km, agent, expected)
        log_step(robot, n, expanded, updated, replanned, monotonic_ns() - t0)
        if nxt < 0:
            expected = -1
            code = NO_PATH_CODE
            break
        expected = nxt
        move(robot, nxt)
    return heap, size, target, km, expected, agent, code
