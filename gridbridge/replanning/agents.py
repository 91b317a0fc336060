"""The planners :func:`gridbridge.navigate` can drive, behind one small interface.

An :class:`Agent` is built on the robot's initial map and the goal, hears of every cell that
sensing changed (:meth:`Agent.update`) and names the robot's next cell each step
(:meth:`Agent.plan`, answering an :class:`~gridbridge.replanning.dstar_lite.AgentStep` as
:meth:`DStarLite.step <gridbridge.DStarLite.step>` does); for recorded runs it also shows its
whole plan and its values (:meth:`Agent.path`, :meth:`Agent.values`, :meth:`Agent.rhs`),
built only when asked for. :func:`~gridbridge.navigate` runs an agent with :meth:`Agent.run`,
the sense -> plan -> move loop over a :class:`~gridbridge.replanning.robot.Robot`: in Python
by default, compiled whole for D* Lite and A* (whose steps cost about as little as a Python
round trip). :data:`AGENTS` maps the names :func:`~gridbridge.navigate` accepts to the
classes:

* ``"dstar_lite"``: :class:`DStarLiteAgent`, :class:`~gridbridge.DStarLite` repairing its
  search after each change;
* ``"astar"``: :class:`AStarAgent`, A* from scratch from the robot to the goal, run only when
  the current path is blocked on the robot's map (or at the start);
* ``"backward_astar"``: :class:`BackwardAStarAgent`, the same from the goal to the robot:
  what D* Lite does from scratch, so the two differ only by the reuse;
* ``"rtaa"``: :class:`RTAAAgent`, :class:`~gridbridge.RTAAStar`, one bounded look-ahead per
  step.

Examples
--------
>>> import numpy as np
>>> from gridbridge import MovementRule, OccupancyGrid
>>> agent = AGENTS["astar"](OccupancyGrid(np.zeros((1, 3), bool)), (2.5, 0.5), MovementRule())
>>> agent.plan((0, 0))
AgentStep(next_cell=(0, 1), expanded=3, updated=0, replanned=True)
>>> agent.path().tolist()
[[0, 0], [0, 1], [0, 2]]
>>> agent.plan((0, 1))  # the robot took the step; its path is still free: no search
AgentStep(next_cell=(0, 2), expanded=0, updated=0, replanned=False)
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numba as nb
import numpy as np

from gridbridge.grid import OccupancyGrid
from gridbridge.moves import MovementRule, MoveTable, block_cells, flat_to_cells, refresh_masks
from gridbridge.planners.best_first import best_first
from gridbridge.replanning.clock import monotonic_ns
from gridbridge.replanning.dstar_lite import AgentStep, DStarLite
from gridbridge.replanning.robot import CELL, CONTINUE, Robot, halt, log_step, move, sense
from gridbridge.replanning.rtaa_star import RTAAStar
from polyplan.core import NO_PATH_CODE, SOLVED_CODE
from polyplan.kernels.paths import trace_parents

__all__ = ["Agent", "DStarLiteAgent", "AStarAgent", "BackwardAStarAgent", "RTAAAgent",
           "AGENTS"]

_NO_CELLS = np.empty((0, 2), np.int64)
_NO_FLAGS = np.empty(0, np.bool_)


class Agent:
    """A planner as :func:`~gridbridge.navigate` drives it.

    Every agent is built as ``cls(known, goal, rule, *, lookahead=16)`` and takes from these
    what its planner needs.

    Parameters
    ----------
    known : OccupancyGrid
        The robot's initial map.
    goal : (float, float)
        The goal world point, in a free cell of ``known``.
    rule : MovementRule
    lookahead : int, default 16
        Expansions per step, for the real-time planners.
    """

    name: ClassVar[str] = ""

    def run(self, robot: Robot, stop: int) -> int:
        """Drive the robot (:mod:`~gridbridge.replanning.robot`) from step
        ``robot.state[T]`` until step ``stop``, the goal or no path: sense, :meth:`update`,
        :meth:`plan` (these two timed), log, move. Returns the code of
        :func:`~gridbridge.replanning.robot.halt` that ended the loop, or ``NO_PATH_CODE``.

        This loop runs in Python, a few microseconds per step; an agent whose planning step
        costs about as little runs the same loop compiled instead.
        """
        cols = robot.truth.shape[1]
        while True:
            code = halt(robot, stop)
            if code != CONTINUE:
                return code
            n = sense(robot)
            cells, flags = robot.sensed_cells[:n].copy(), robot.sensed_flags[:n].copy()
            t0 = time.perf_counter_ns()
            if n:
                self.update(cells, flags)
            nxt, expanded, updated, replanned = self.plan(divmod(int(robot.state[CELL]), cols))
            log_step(robot, n, expanded, updated, replanned, time.perf_counter_ns() - t0)
            if nxt is None:
                return NO_PATH_CODE
            move(robot, nxt[0] * cols + nxt[1])

    def update(self, cells: np.ndarray, blocked: np.ndarray) -> None:
        """Sensing changed the robot's map: ``cells`` (N, 2) are now ``blocked`` (N,)."""
        raise NotImplementedError

    def plan(self, cell: tuple[int, int]) -> AgentStep:
        """The robot stands at ``cell``: where to go next (``next_cell`` None when the goal
        is unreachable on the robot's map), what it cost, and whether a search ran."""
        raise NotImplementedError

    def path(self) -> np.ndarray:
        """The plan of the last :meth:`plan` that found one, as ``(row, col)`` cells (K, 2),
        the robot's cell first."""
        raise NotImplementedError

    def values(self) -> np.ndarray:
        """The planner's values in cells, float (rows, cols), for drawing a frame."""
        raise NotImplementedError

    def rhs(self) -> np.ndarray | None:
        """D* Lite's ``rhs`` values in cells (None for the other planners)."""
        return None


class DStarLiteAgent(Agent):
    """D* Lite through :meth:`~gridbridge.DStarLite.step`: one compiled call per step, which
    repairs and replans only after a change of the map (the paper's main loop) and otherwise
    names the next cell down the ``g`` values."""

    name: ClassVar[str] = "dstar_lite"

    def __init__(self, known: OccupancyGrid, goal: Any, rule: MovementRule, *,
                 lookahead: int = 16) -> None:
        self.planner = DStarLite(known, goal, connectivity=rule.connectivity,
                                 corner_cutting=rule.corner_cutting)
        self.cells = _NO_CELLS
        self.blocked = _NO_FLAGS

    def run(self, robot: Robot, stop: int) -> int:
        # The whole loop in one compiled call: a step that finds nothing new costs well
        # under a microsecond there, and a Python round trip per step several.
        return self.planner.drive(robot, stop)

    def update(self, cells: np.ndarray, blocked: np.ndarray) -> None:
        # Handed to the next step(), which writes them in the same compiled call.
        self.cells, self.blocked = cells, blocked

    def plan(self, cell: tuple[int, int]) -> AgentStep:
        step = self.planner.step(cell, self.cells, self.blocked)
        self.cells, self.blocked = _NO_CELLS, _NO_FLAGS
        return step

    def path(self) -> np.ndarray:
        return self.planner.path_cells()

    def values(self) -> np.ndarray:
        return self.planner.g_values

    def rhs(self) -> np.ndarray:
        return self.planner.rhs_values


@nb.njit(cache=True)
def _write_cells(masks, blocked, cells, flags, drs, dcs, corner_cutting):
    """Set ``blocked`` of the cells ``(row, col)`` to ``flags`` and refresh the move masks
    around them: one compiled call per sensing step, where the numpy indexing and the two
    calls of :meth:`~gridbridge.moves.MoveTable.refresh` cost several times the work."""
    rows, cols = blocked.shape
    changed = np.empty(cells.shape[0], np.int64)
    for i in range(cells.shape[0]):
        blocked[cells[i, 0], cells[i, 1]] = flags[i]
        changed[i] = cells[i, 0] * cols + cells[i, 1]
    refresh_masks(masks, blocked, block_cells(changed, rows, cols), drs, dcs, corner_cutting)


@nb.njit(cache=True)
def _path_ok(masks, offsets, path, i0):
    """Whether every step of ``path[i0:]`` (flat cells) is allowed by the move table."""
    for i in range(i0, path.shape[0] - 1):
        u = path[i]
        d = path[i + 1] - u
        ok = False
        for k in range(offsets.shape[0]):
            if offsets[k] == d and (masks[u] >> k) & 1:
                ok = True
                break
        if not ok:
            return False
    return True


_NO_ROUTE = np.empty(0, np.int64)


@nb.njit(cache=True)
def _astar_plan(masks, blocked, offsets, drs, dcs, costs, hmode, goal, backward, route, i,
                dirty, u):
    """One planning step of :class:`AStarAgent` at flat cell ``u``: keep the current
    ``route`` (flat cells; empty when there is none) while it stays free, else search anew.

    Returns ``(next, expanded, searched, route, i, g, closed)``: the next cell (-1 when the
    goal is unreachable), the robot's index ``i`` on the route, and the ``g`` values and
    closed cells of the search (empty when none ran).
    """
    cols = blocked.shape[1]
    if route.shape[0] > 0:
        # The robot took the step it was given (or bumped and stayed).
        if i + 1 < route.shape[0] and route[i + 1] == u:
            i += 1
        if route[i] == u and (not dirty or _path_ok(masks, offsets, route, i)):
            return (route[min(i + 1, route.shape[0] - 1)], 0, False, route, i,
                    np.empty(0), _NO_ROUTE)
    gr = goal // cols
    if blocked[gr, goal - gr * cols]:
        return -1, 0, True, _NO_ROUTE, 0, np.empty(0), _NO_ROUTE
    # Steps are allowed both ways, so a search from the goal gives the robot's path by
    # following the parents from the robot.
    src, dst = (goal, u) if backward else (u, goal)
    code, g, parent, order, n_exp, _ = best_first(masks, cols, src, dst, offsets, drs, dcs,
                                                  costs, hmode, -1)
    if code != SOLVED_CODE:
        return -1, n_exp, True, _NO_ROUTE, 0, g, order[:n_exp]
    route = trace_parents(parent, dst)
    if backward:
        route = route[::-1].copy()
    return route[min(1, route.shape[0] - 1)], n_exp, True, route, 0, g, order[:n_exp]


@nb.njit(cache=True)
def _astar_drive(masks, blocked, offsets, drs, dcs, costs, hmode, corner_cutting, goal,
                 backward, route, i, dirty, robot, stop):
    """The loop of :meth:`AStarAgent.run`; returns ``(code, route, i, dirty, searched, g,
    closed)``, the last three of the last search."""
    searched = False
    g_last = np.empty(0)
    closed_last = _NO_ROUTE
    code = CONTINUE
    while True:
        code = halt(robot, stop)
        if code != CONTINUE:
            break
        n = sense(robot)
        t0 = monotonic_ns()
        if n > 0:
            _write_cells(masks, blocked, robot.sensed_cells[:n], robot.sensed_flags[:n], drs,
                         dcs, corner_cutting)
            dirty = True
        nxt, expanded, did, route, i, g, closed = _astar_plan(
            masks, blocked, offsets, drs, dcs, costs, hmode, goal, backward, route, i, dirty,
            robot.state[CELL])
        dirty = False
        log_step(robot, n, expanded, 0, did, monotonic_ns() - t0)
        if did:
            searched = True
            g_last = g
            closed_last = closed
        if nxt < 0:
            code = NO_PATH_CODE
            break
        move(robot, nxt)
    return code, route, i, dirty, searched, g_last, closed_last


class AStarAgent(Agent):
    """Repeated A* from scratch on the known map, run only when the current path is blocked
    (or at the start). The path is checked only after the map changed (an unchanged map
    keeps it valid), with one compiled pass over its remaining steps: the same per-step
    economy as the D* Lite agent, so the two differ by their searches."""

    name: ClassVar[str] = "astar"
    #: Search from the goal to the robot instead.
    backward: ClassVar[bool] = False

    def __init__(self, known: OccupancyGrid, goal: Any, rule: MovementRule, *,
                 lookahead: int = 16) -> None:
        self.blocked = np.array(known.blocked)
        self.moves = MoveTable(self.blocked, rule, writable=True)
        self.cols = known.shape[1]
        _, (gr, gc) = known.check_point(goal, "goal")
        self.goal = gr * self.cols + gc
        self.route = None  # flat cells of the current plan
        self.i = 0  # the robot's index on it
        self.dirty = True
        self.last = (np.empty(0), np.empty(0, np.int64))

    def run(self, robot: Robot, stop: int) -> int:
        # The whole loop in one compiled call, as for D* Lite, so that the two differ by
        # their searches and not by the Python around them.
        moves = self.moves
        route = self.route if self.route is not None else _NO_ROUTE
        code, route, self.i, self.dirty, searched, g, closed = _astar_drive(
            moves.masks, self.blocked, moves.offsets, moves.drs, moves.dcs, moves.costs,
            moves.rule.heuristic_code, moves.rule.corner_cutting, self.goal, self.backward,
            route, self.i, self.dirty, robot, stop)
        self.route = route if len(route) else None
        if searched:
            self.last = (g, closed)  # the values field is built only when drawn
        return int(code)

    def update(self, cells: np.ndarray, blocked: np.ndarray) -> None:
        moves = self.moves
        _write_cells(moves.masks, self.blocked, cells, blocked, moves.drs, moves.dcs,
                     moves.rule.corner_cutting)
        self.dirty = True

    def plan(self, cell: tuple[int, int]) -> AgentStep:
        moves = self.moves
        route = self.route if self.route is not None else _NO_ROUTE
        nxt, n_exp, searched, route, self.i, g, closed = _astar_plan(
            moves.masks, self.blocked, moves.offsets, moves.drs, moves.dcs, moves.costs,
            moves.rule.heuristic_code, self.goal, self.backward, route, self.i, self.dirty,
            cell[0] * self.cols + cell[1])
        self.dirty = False
        self.route = route if len(route) else None
        if searched:
            self.last = (g, closed)
        return AgentStep(None if nxt < 0 else divmod(int(nxt), self.cols), int(n_exp), 0,
                         bool(searched))

    def path(self) -> np.ndarray:
        return flat_to_cells(self.route[self.i:], self.cols)

    def values(self) -> np.ndarray:
        g, closed = self.last
        out = np.full(self.blocked.size, np.inf)
        out[closed] = g[closed]
        return out.reshape(self.blocked.shape)


class BackwardAStarAgent(AStarAgent):
    """Repeated A* from the goal to the robot: the from-scratch counterpart of D* Lite's
    backward search (same direction and heuristic target), replanned when the path is
    blocked."""

    name: ClassVar[str] = "backward_astar"
    backward: ClassVar[bool] = True


class RTAAAgent(Agent):
    """RTAA*, one bounded look-ahead per step.

    A look-ahead never sees the whole map, so it cannot tell a far goal from an unreachable
    one: with the goal cut off, the agent would wander its component, raising ``h``, until
    the step budget ran out. So whenever the learned ``h`` of the agent's cell passes a
    threshold (first twice the initial distance, then doubling), the agent checks whether
    the goal is still in the robot's free component of the known map, and answers no path
    when it is not. A learned ``h`` only grows that far when the robot is trapped or the
    detour is long, and the doubling keeps the O(cells) check to a few calls per run.
    """

    name: ClassVar[str] = "rtaa"

    def __init__(self, known: OccupancyGrid, goal: Any, rule: MovementRule, *,
                 lookahead: int = 16) -> None:
        self.planner = RTAAStar(known, lookahead=lookahead, connectivity=rule.connectivity,
                                corner_cutting=rule.corner_cutting)
        self.goal_point, self.goal = known.check_point(goal, "goal")
        self.goal_blocked = False  # the goal's cell on the robot's map
        self.check_at = None
        self.lookahead_plan = _NO_CELLS

    def update(self, cells: np.ndarray, blocked: np.ndarray) -> None:
        at_goal = (cells[:, 0] == self.goal[0]) & (cells[:, 1] == self.goal[1])
        if at_goal.any():
            self.goal_blocked = bool(blocked[at_goal][-1])
        for flag in (True, False):
            sel = cells[blocked == flag]
            if len(sel):
                self.planner.update_cells(sel, blocked=flag)
                if not flag:
                    # Freed cells can make the learned h inadmissible: start learning anew.
                    self.planner.reset()
                    self.check_at = None

    def plan(self, cell: tuple[int, int]) -> AgentStep:
        if self.goal_blocked:
            return AgentStep(None, 0, 0, True)
        h = self.planner.learned_h(cell, self.goal)
        if self.check_at is None:
            self.check_at = 2.0 * h + 2.0
        elif h > self.check_at:
            if not self.planner.reachable(cell, self.goal):
                return AgentStep(None, 0, 0, True)
            self.check_at *= 2.0
        nxt, plan, n = self.planner.step(cell, self.goal)
        if nxt is not None:
            self.lookahead_plan = plan
        return AgentStep(nxt, n, 0, True)

    def path(self) -> np.ndarray:
        # The look-ahead's path towards s̄; its first step is the one taken.
        return self.lookahead_plan

    def values(self) -> np.ndarray:
        return self.planner.heuristic(self.goal_point) / self.planner.grid.resolution


#: Name -> agent class, the planners :func:`~gridbridge.navigate` accepts.
AGENTS: dict[str, type[Agent]] = {cls.name: cls for cls in (
    DStarLiteAgent, AStarAgent, BackwardAStarAgent, RTAAAgent)}
