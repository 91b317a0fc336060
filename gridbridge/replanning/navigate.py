"""The navigation loop: a robot in unknown (or changing) terrain senses, replans and moves.

:func:`navigate` simulates a robot on a *true* occupancy grid that it does not know. It
starts with a map of its own (by default all free: the free-space assumption), and at every
step

1. the world changes when a scripted :class:`MapChange` is due (doors closing, obstacles
   appearing, passages opening);
2. the robot senses every cell whose centre lies within ``sensor_radius`` of its own cell's
   centre and writes what it sees into its map;
3. the planner replans on the robot's map;
4. the robot moves one cell along the plan.

Planners: ``"dstar_lite"`` (:class:`~gridbridge.DStarLite`, repairing its search after
each change), ``"astar"`` (repeated A* from scratch from the robot to the goal, run only
when the current path is blocked on the robot's map, or at the start),
``"backward_astar"`` (the same, searching from the goal to the robot: what D* Lite does
from scratch, so the two differ only by the reuse) and ``"rtaa"``
(:class:`~gridbridge.RTAAStar`, one bounded look-ahead per step); each is driven through
the interface of :mod:`gridbridge.replanning.agents`. The result is a :class:`Navigation`
record with the trajectory, per-step counters and times, and the final known map;
:func:`gridbridge.animate` draws a recorded run.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gridbridge.grid import OccupancyGrid
from gridbridge.moves import MovementRule, flat_to_cells
from gridbridge.planners.base import check_grid
from gridbridge.replanning.agents import AGENTS
from gridbridge.replanning.clock import HAVE_CLOCK
from gridbridge.replanning.robot import CELL, MOVES, PAUSED, Robot, T, sensor_offsets
from polyplan.core import (
    BUDGET_CODE,
    NO_PATH_CODE,
    Status,
    check_choice,
    check_flag,
    check_int,
    check_number,
    option_error,
)

__all__ = ["navigate", "Navigation", "MapChange", "Frame", "FrameLog", "NAV_PLANNERS"]

#: The planners :func:`navigate` accepts.
NAV_PLANNERS = tuple(AGENTS)

_NO_CELLS = np.empty((0, 2), np.int64)
_NO_CELLS.setflags(write=False)


@dataclass(frozen=True)
class MapChange:
    """A scripted change of the true world.

    Attributes
    ----------
    step : int
        The step (0 = before the first plan) at which the change happens, before sensing.
    cells : int array (N, 2)
        ``(row, col)`` of the cells that change.
    blocked : bool or None, default True
        True: they become blocked (an obstacle appears, a door closes). False: they become
        free, walls of the initial map included (a door in a wall opens). None: they return
        to the true grid's initial state (an obstacle that appeared goes away; walls of the
        initial map under it stay walls); :meth:`restore` makes such a change.

    Examples
    --------
    >>> from gridbridge import MapChange
    >>> rock = MapChange(3, [(4, 6), (4, 7)])          # appears at step 3 ...
    >>> gone = MapChange.restore(9, [(4, 6), (4, 7)])  # ... and is gone at step 9
    >>> rock.blocked, gone.blocked
    (True, None)
    """

    step: int
    cells: Any
    blocked: bool | None = True

    @classmethod
    def restore(cls, step: int, cells: Any) -> MapChange:
        """The change that returns ``cells`` to the true grid's initial state at ``step``
        (``blocked=None``)."""
        return cls(step, cells, None)


@dataclass(frozen=True)
class Frame:
    """What the robot knew at one step (recorded with ``record=True``)."""

    cell: tuple[int, int]
    known: np.ndarray  # bool (rows, cols)
    values: np.ndarray  # float (rows, cols): D* Lite g, A* g of the last search, RTAA* h
    plan: np.ndarray  # (K, 2) cells of the current plan, robot first
    rhs: np.ndarray | None = None  # float (rows, cols): D* Lite's rhs (None for the others)
    moves: int = 0  # moves made before this step


def _changed(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """Flat indices where two arrays of one shape differ (NaN equals NaN)."""
    same = before == after
    if after.dtype.kind == "f":
        same |= np.isnan(before) & np.isnan(after)
    return np.flatnonzero(~same)


class FrameLog(Sequence):
    """The frames of a recorded run, stored as changes: a full copy of the robot's map and
    its planner's values every :attr:`EVERY` frames, and in between only the cells that
    changed since the frame before. Indexing (or iterating) rebuilds the :class:`Frame`;
    a slice is a log of the frames it picks.

    Why: a frame's arrays are grid-sized, and copying them at every step costs gigabytes on
    a large map (554 steps on a 185k-cell map: 2 GB), while a step changes a few cells.

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import OccupancyGrid, navigate
    >>> nav = navigate(OccupancyGrid(np.zeros((3, 6), bool)), (0.5, 0.5), (5.5, 2.5),
    ...                record=True)
    >>> len(nav.frames), nav.frames[-1].moves, nav.frames[1:].__class__.__name__
    (5, 4, 'FrameLog')
    """

    #: Frames between full copies: rebuilding a frame replays at most this many changes.
    EVERY = 64

    def __init__(self) -> None:
        self._full: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray | None]] = {}
        self._steps: list[tuple[Any, ...]] = []  # per frame: changes and the small fields
        self._last: tuple[np.ndarray, np.ndarray, np.ndarray | None] | None = None
        self._pick: range | None = None
        self._base: FrameLog = self
        self._every = self.EVERY

    def append(self, cell: tuple[int, int], known: np.ndarray, values: np.ndarray,
               plan: np.ndarray, rhs: np.ndarray | None, moves: int) -> None:
        """Record one frame (the arrays are read, not kept)."""
        i = len(self._steps)
        state = (known.copy(), values.copy(), None if rhs is None else rhs.copy())
        delta = None
        if i % self._every == 0 or self._last is None:
            self._full[i] = state
        else:
            # The changes from the frame before, per array (rhs only when there is one).
            delta = tuple((k, now.ravel()[k]) for now, before in zip(state, self._last)
                          if now is not None for k in [_changed(before, now)])
        self._last = state
        self._steps.append((delta, cell, np.asarray(plan), moves))

    def _frame(self, i: int) -> Frame:
        start = i - i % self._every
        known, values, rhs = (None if a is None else a.copy() for a in self._full[start])
        for j in range(start + 1, i + 1):
            for target, (k, v) in zip((known, values, rhs), self._steps[j][0]):
                target.ravel()[k] = v
        _, cell, plan, moves = self._steps[i]
        return Frame(cell, known, values, plan, rhs, moves)

    def __len__(self) -> int:
        return len(self._pick) if self._pick is not None else len(self._steps)

    @property
    def nbytes(self) -> int:
        """Bytes of array data the log holds (all of it, for a slice too)."""
        base = self._base
        full = sum(a.nbytes for state in base._full.values() for a in state if a is not None)
        steps = sum(k.nbytes + v.nbytes for delta, *_ in base._steps if delta is not None
                    for k, v in delta)
        return full + steps + sum(plan.nbytes for _, _, plan, _ in base._steps)

    def __getitem__(self, index: Any) -> Any:
        pick = self._pick if self._pick is not None else range(len(self._steps))
        if isinstance(index, slice):
            view = FrameLog.__new__(FrameLog)
            view._base, view._pick = self._base, pick[index]
            return view
        return self._base._frame(pick[index])


@dataclass(frozen=True)
class Navigation:
    """The record of one :func:`navigate` run.

    Attributes
    ----------
    status : Status
        ``SOLVED`` (goal reached), ``NO_PATH`` (the known map separates the robot from the
        goal) or ``BUDGET_EXHAUSTED`` (``max_steps`` moves made).
    planner : str
    cells : int ndarray (T, 2)
        The robot's cells, start first.
    trajectory : float ndarray (T, 2)
        Their world centres ``(x, y)``.
    expanded, updated : int ndarray (S,)
        Per planning step (one per loop iteration): cells expanded (D* Lite: made
        consistent or raised; A*: closed, 0 when the old path was kept; RTAA*: look-ahead
        expansions) and ``rhs`` updates (D* Lite only, else 0).
    replan_times : float ndarray (S,)
        Wall time of each planning step (map update plus search), in seconds.
    replanned : bool ndarray (S,)
        Whether a search ran: always for RTAA*; for A* when the path was blocked; for
        D* Lite when the map changed since its last search (otherwise the robot follows
        the suffix of its last path, which the unchanged ``g`` values keep optimal).
    sensed : int ndarray (S,)
        Cells of the known map changed by sensing before each planning step.
    known : OccupancyGrid
        The robot's final map.
    frames : FrameLog
        Per planning step, when ``record=True`` (else empty): a sequence of
        :class:`Frame`, stored as the changes between steps.
    compile_s : float
        Seconds this call spent warming the planner's kernels up (compiling them, or
        loading them from numba's cache) before the first timed step; 0 once they are
        warm in this process. Never part of ``replan_times``.
    """

    status: Status
    planner: str
    cells: np.ndarray
    trajectory: np.ndarray
    expanded: np.ndarray
    updated: np.ndarray
    replan_times: np.ndarray
    replanned: np.ndarray
    sensed: np.ndarray
    known: OccupancyGrid
    frames: FrameLog = field(default_factory=FrameLog)
    compile_s: float = 0.0

    @property
    def reached(self) -> bool:
        """Whether the robot reached the goal cell."""
        return self.status is Status.SOLVED

    @property
    def steps(self) -> int:
        """Number of moves."""
        return max(len(self.cells) - 1, 0)

    @property
    def cost(self) -> float:
        """Length of the trajectory in map units."""
        return float(np.hypot(*np.diff(self.trajectory, axis=0).T).sum()) if self.steps else 0.0

    @property
    def total_expanded(self) -> int:
        return int(self.expanded.sum())

    @property
    def total_time(self) -> float:
        return float(self.replan_times.sum())


# -- the loop -----------------------------------------------------------------------------------

def _check_changes(changes: Iterable[Any] | None, shape: tuple[int, int]
                   ) -> dict[int, list[tuple[np.ndarray, bool | None]]]:
    """The scripted changes by step: ``{step: [(cells (N, 2), blocked or None), ...]}``."""
    out: dict[int, list[tuple[np.ndarray, bool | None]]] = {}
    for ch in changes or ():
        if not isinstance(ch, MapChange):
            try:
                ch = MapChange(*ch)
            except TypeError:
                raise option_error("changes", "a sequence of MapChange or (step, cells, "
                                   "blocked)", ch) from None
        step = check_int("MapChange.step", ch.step, minimum=0)
        try:
            cells = np.asarray(ch.cells, dtype=np.int64).reshape(-1, 2)
        except (TypeError, ValueError):
            cells = None
        if cells is None or ((cells < 0) | (cells >= np.array(shape))).any():
            raise option_error("MapChange.cells", f"cells (row, col) inside the grid of shape "
                               f"{shape}", ch.cells)
        if ch.blocked is not None and not isinstance(ch.blocked, bool | np.bool_):
            raise option_error("MapChange.blocked", "True (block), False (free) or None "
                               "(restore the initial map)", ch.blocked)
        state = None if ch.blocked is None else bool(ch.blocked)
        out.setdefault(step, []).append((cells, state))
    return out


#: (planner, rule, look-ahead) whose kernels are warm in this process.
_WARM: set[tuple[str, int, bool, int]] = set()


def _warm_up(planner: str, rule: MovementRule, lookahead: int) -> float:
    """Run the loop on a tiny grid where the robot plans, then sees a wall across its path
    and replans, so that no timed step of a run compiles a kernel (numba compiles per
    process, on first call); returns the seconds it took, 0 when already warm."""
    key = (planner, rule.connectivity, rule.corner_cutting, lookahead)
    if key in _WARM:
        return 0.0
    t0 = time.perf_counter()
    truth = np.zeros((4, 4), bool)
    truth[2, 2] = True
    agent = AGENTS[planner](OccupancyGrid(np.zeros((4, 4), bool)), (3.5, 3.5), rule,
                            lookahead=lookahead)
    robot = Robot.new(truth, np.zeros((4, 4), bool), sensor_offsets(1.5, 1.0), start=0,
                      goal=15, corner_cutting=rule.corner_cutting, capacity=1)
    agent.run(robot, 1)
    agent.run(robot.grown().grown(), 4)
    _WARM.add(key)
    return time.perf_counter() - t0


def navigate(true_grid: OccupancyGrid, start: Any, goal: Any, *,
             planner: str = "dstar_lite", sensor_radius: float | None = None,
             known: Any = None, changes: Sequence[Any] | None = None,
             max_steps: int | None = None, connectivity: int = 8,
             corner_cutting: bool = False, lookahead: int = 16,
             record: bool = False) -> Navigation:
    """Simulate a robot navigating ``true_grid`` with a map it discovers by sensing.

    Parameters
    ----------
    true_grid : OccupancyGrid
        The real world (changed over time by ``changes``).
    start, goal : (float, float)
        World points in free cells of the true grid (and of ``known``).
    planner : {"dstar_lite", "astar", "backward_astar", "rtaa"}, default "dstar_lite"
        See the module docstring; ``"astar"`` and ``"backward_astar"`` replan from scratch
        only when the current path is blocked on the robot's map.
    sensor_radius : float, optional
        Sensing range in map units (default ``1.5 * resolution``: the 8 neighbours), at
        least one cell (``resolution``). With less than ``sqrt(2) * resolution`` the robot
        may bump into a diagonal cell it could not see; a bump senses its 3x3 block and
        costs a step without moving.
    known : OccupancyGrid or bool array, optional
        The robot's initial map (same shape); default all free.
    changes : sequence of MapChange or (step, cells, blocked), optional
        Scripted changes of the true world; a change due at step ``t`` happens before the
        robot senses at step ``t``. Cells under the robot are never blocked. ``blocked``
        None returns the cells to ``true_grid`` (see :class:`MapChange`).
    max_steps : int, optional
        Loop iterations allowed (default ``4 * cells + 100``). D* Lite and A* stop with
        ``NO_PATH`` as soon as the known map separates robot and goal. RTAA*'s look-ahead
        cannot see that; it stops with ``NO_PATH`` once its learned ``h`` has grown past
        twice the initial distance (then 4x, 8x, ...) and a check of the known map's free
        components finds the goal cut off, so it notices later, after some wandering.
    connectivity, corner_cutting
        The movement rule.
    lookahead : int, default 16
        RTAA* expansions per step.
    record : bool, default False
        Keep a :class:`Frame` per step (known map, values, plan) for
        :func:`gridbridge.animate`.

    Returns
    -------
    Navigation

    Raises
    ------
    InvalidOptionError
        For a bad option (the grid, the planner, the sensor, the initial map, the changes,
        the budget, the movement rule).
    InvalidQueryError
        When start or goal lies outside the grid or in a blocked cell of the true or the
        initial map.

    Examples
    --------
    >>> import numpy as np
    >>> from gridbridge import OccupancyGrid
    >>> world = np.zeros((5, 7), bool); world[0:4, 3] = True
    >>> nav = navigate(OccupancyGrid(world), (0.5, 0.5), (6.5, 0.5), sensor_radius=1.5)
    >>> nav.reached, nav.cells[-1].tolist(), bool(nav.known.blocked[3, 3])
    (True, [0, 6], True)
    """
    check_grid(true_grid)
    check_choice("planner", planner, NAV_PLANNERS)
    rule = MovementRule(connectivity=connectivity, corner_cutting=corner_cutting)
    res = true_grid.resolution
    if sensor_radius is None:
        sensor_radius = 1.5 * res
    sensor_radius = check_number("sensor_radius", sensor_radius, minimum=res * (1 - 1e-9),
                                 fix="the robot must sense at least its 4 neighbours")
    # Beyond the grid's diagonal a robot senses every cell: the same as the diagonal.
    sensor_radius = min(sensor_radius, res * (math.hypot(*true_grid.shape) + 2))
    lookahead = check_int("lookahead", lookahead, minimum=1)
    record = check_flag("record", record)
    shape = true_grid.shape
    initial = np.asarray(true_grid.blocked)
    truth = initial.copy()
    if known is None:
        kb = np.zeros(shape, bool)
    else:
        kb = np.array(known.blocked if isinstance(known, OccupancyGrid) else known, dtype=bool)
        if kb.shape != shape:
            raise option_error("known", f"a map of the true grid's shape {shape}",
                               f"shape {kb.shape}")
    schedule = _check_changes(changes, shape)
    if max_steps is None:
        max_steps = 4 * truth.size + 100
    max_steps = check_int("max_steps", max_steps, minimum=1)
    known_grid = true_grid.with_blocked(kb)
    _, s_cell = true_grid.check_point(start, "start")
    _, g_cell = true_grid.check_point(goal, "goal")
    known_grid.check_point(start, "start")
    known_grid.check_point(goal, "goal")
    compile_s = _warm_up(planner, rule, lookahead)
    agent = AGENTS[planner](known_grid, goal, rule, lookahead=lookahead)
    cols = shape[1]
    robot = Robot.new(truth, kb, sensor_offsets(sensor_radius, res),
                      start=s_cell[0] * cols + s_cell[1], goal=g_cell[0] * cols + g_cell[1],
                      corner_cutting=rule.corner_cutting, capacity=min(max_steps, 1024))
    frames = FrameLog()
    # The loop runs in stretches between the steps at which the world changes (one step at
    # a time when recording frames, or where no compiled clock times the steps).
    change_steps = sorted(schedule)
    by_step = record or not HAVE_CLOCK
    applied = -1
    while True:
        t = int(robot.state[T])
        if t > applied:
            _apply_changes(truth, initial, schedule.get(t, ()),
                           divmod(int(robot.state[CELL]), cols))
            applied = t
        if t >= max_steps and robot.state[CELL] != robot.goal:
            code = BUDGET_CODE
            break
        if t >= robot.capacity:
            robot = robot.grown()
        stop = next((k for k in change_steps if k > t), max_steps)
        if by_step:
            stop = t + 1
        cell, moves = divmod(int(robot.state[CELL]), cols), int(robot.state[MOVES])
        t0 = time.perf_counter()
        code = agent.run(robot, stop)
        if not HAVE_CLOCK and robot.state[T] > t:
            robot.seconds[t] = time.perf_counter() - t0
        if record and robot.state[T] > t:
            frames.append(cell, kb, agent.values(),
                          _NO_CELLS if code == NO_PATH_CODE else agent.path(), agent.rhs(),
                          moves)
        if code != PAUSED:
            break
    steps, moves = int(robot.state[T]), int(robot.state[MOVES])
    cell_arr = flat_to_cells(robot.cells[:moves + 1], cols)
    return Navigation(Status.from_code(code), planner, cell_arr,
                      true_grid.cell_to_world(cell_arr), robot.expanded[:steps].copy(),
                      robot.updated[:steps].copy(), robot.seconds[:steps].copy(),
                      robot.replanned[:steps].copy(), robot.sensed[:steps].copy(),
                      true_grid.with_blocked(kb), frames, compile_s)


def _apply_changes(truth: np.ndarray, initial: np.ndarray,
                   changes: Iterable[tuple[np.ndarray, bool | None]],
                   robot: tuple[int, int]) -> None:
    """Write the scripted changes of one step into the true world (never blocking the
    robot's cell)."""
    for cells, flag in changes:
        r, c = cells[:, 0], cells[:, 1]
        if flag is None:
            truth[r, c] = initial[r, c]
        elif flag:
            keep = ~((r == robot[0]) & (c == robot[1]))
            truth[r[keep], c[keep]] = True
        else:
            truth[r, c] = False
