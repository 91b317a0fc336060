"""The simulated robot of :func:`gridbridge.navigate`: its world, its sensing, its moves and
the log of its steps, as arrays that compiled code reads and writes.

A navigation repeats sense -> plan -> move hundreds of times, and the planning of most steps
takes a few microseconds: a Python round trip per step would cost more than the planning
itself. So a :class:`Robot` holds the whole loop's state in arrays, and an agent of
:mod:`~gridbridge.replanning.agents` runs the loop with :func:`halt`, :func:`sense`,
:func:`log_step` and :func:`move`: inside one compiled function per agent (D* Lite, A*), or
from Python (:meth:`Agent.run <gridbridge.replanning.agents.Agent.run>`, the default).
:func:`~gridbridge.navigate` calls the run once per stretch of steps between scripted changes
of the world (once per step when it records frames) and grows the log when it is full.

One step ``t`` of the loop: stop at the goal; sense (the 3x3 block too after a bump, then
every cell within the sensor's reach), writing what differs into the robot's map; plan (timed);
log; move one cell, or bump when the true world forbids the step.

Examples
--------
>>> import numpy as np
>>> world = np.zeros((3, 3), bool); world[1, 1] = True
>>> robot = Robot.new(world, np.zeros((3, 3), bool), sensor_offsets(1.5, 1.0), start=0,
...                   goal=8, corner_cutting=False, capacity=8)
>>> halt(robot, 8), sense(robot), robot.sensed_cells[0].tolist()  # the robot sees (1, 1)
(-1, 1, [1, 1])
>>> log_step(robot, 1, 3, 0, True, 1500)
>>> move(robot, 4)  # into the blocked cell: a bump, the robot stays
>>> robot.state.tolist()  # step, moves, cell, bumped
[1, 0, 0, 1]
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from gridbridge.moves import step_allowed
from polyplan.core import SOLVED_CODE

__all__ = ["Robot", "sensor_offsets", "halt", "sense", "log_step", "move", "CONTINUE",
           "PAUSED", "T", "MOVES", "CELL", "BUMPED"]

#: :func:`halt` codes besides ``SOLVED_CODE`` (at the goal): go on with the step, or stop
#: because the stretch ends at this step or the log is full.
CONTINUE, PAUSED = -1, -2
#: Indices into :attr:`Robot.state`: steps taken, moves made, the robot's flat cell, and
#: whether its last step bumped.
T, MOVES, CELL, BUMPED = 0, 1, 2, 3


def sensor_offsets(radius: float, resolution: float) -> np.ndarray:
    """``(d_row, d_col)`` of every cell whose centre lies within ``radius`` of the centre of
    the robot's cell (int64 (K, 2), row by row)."""
    k = int(math.floor(radius / resolution + 1e-9))
    off = np.arange(-k, k + 1)
    dr, dc = np.meshgrid(off, off, indexing="ij")
    keep = np.hypot(dr, dc) * resolution <= radius + 1e-9
    return np.column_stack([dr[keep], dc[keep]]).astype(np.int64)


_BUMP = sensor_offsets(1.5, 1.0)


class Robot(NamedTuple):
    """The state of one navigation, updated in place by the loop's kernels."""

    truth: np.ndarray  #: bool (rows, cols): the true world
    known: np.ndarray  #: bool (rows, cols): the robot's map
    offsets: np.ndarray  #: int64 (K, 2): the cells it senses, relative to its own
    bump: np.ndarray  #: int64 (9, 2): the block it senses after a bump
    goal: int  #: flat goal cell
    corner_cutting: bool
    state: np.ndarray  #: int64 (4,): at :data:`T`, :data:`MOVES`, :data:`CELL`, :data:`BUMPED`
    sensed_cells: np.ndarray  #: int64 (K + 9, 2): the cells the current step sensed changed
    sensed_flags: np.ndarray  #: bool (K + 9,): their state (blocked)
    cells: np.ndarray  #: int64 (L + 1,): flat cells of the trajectory, start first
    expanded: np.ndarray  #: int64 (L,): per step, cells expanded
    updated: np.ndarray  #: int64 (L,): per step, rhs updates
    seconds: np.ndarray  #: float (L,): per step, planning time
    replanned: np.ndarray  #: bool (L,): per step, whether a search ran
    sensed: np.ndarray  #: int64 (L,): per step, cells sensing changed

    @classmethod
    def new(cls, truth: np.ndarray, known: np.ndarray, offsets: np.ndarray, *, start: int,
            goal: int, corner_cutting: bool, capacity: int) -> Robot:
        """A robot at flat cell ``start`` with room in its log for ``capacity`` steps (the
        arrays ``truth`` and ``known`` are used, not copied)."""
        k = len(offsets) + len(_BUMP)
        robot = cls(truth, known, np.ascontiguousarray(offsets, np.int64), _BUMP, int(goal),
                    bool(corner_cutting), np.array([0, 0, start, 0], np.int64),
                    np.empty((k, 2), np.int64), np.empty(k, np.bool_),
                    *_log_arrays(capacity))
        robot.cells[0] = start
        return robot

    @property
    def capacity(self) -> int:
        """Steps the log has room for."""
        return len(self.expanded)

    def grown(self) -> Robot:
        """The same robot with twice the room in its log (the logged steps copied)."""
        logs = _log_arrays(2 * self.capacity)
        for new, old in zip(logs, self[_LOGS:]):
            new[:len(old)] = old
        return Robot(*self[:_LOGS], *logs)


#: Index of the first log array in a Robot.
_LOGS = Robot._fields.index("cells")


def _log_arrays(capacity: int) -> tuple[np.ndarray, ...]:
    return (np.empty(capacity + 1, np.int64), np.empty(capacity, np.int64),
            np.empty(capacity, np.int64), np.empty(capacity, np.float64),
            np.empty(capacity, np.bool_), np.empty(capacity, np.int64))


@nb.njit(cache=True)
def halt(robot, stop):
    """Whether the loop stops before step ``robot.state[T]``: ``SOLVED_CODE`` at the goal,
    :data:`PAUSED` at step ``stop`` or with a full log, else :data:`CONTINUE`."""
    state = robot.state
    if state[CELL] == robot.goal:
        return SOLVED_CODE
    if state[T] >= stop or state[T] >= robot.expanded.shape[0]:
        return PAUSED
    return CONTINUE


@nb.njit(cache=True)
def _sense_block(robot, offsets, r0, c0, n):
    truth, known = robot.truth, robot.known
    rows, cols = truth.shape
    for i in range(offsets.shape[0]):
        r = r0 + offsets[i, 0]
        c = c0 + offsets[i, 1]
        if 0 <= r < rows and 0 <= c < cols and known[r, c] != truth[r, c]:
            known[r, c] = truth[r, c]
            robot.sensed_cells[n, 0] = r
            robot.sensed_cells[n, 1] = c
            robot.sensed_flags[n] = truth[r, c]
            n += 1
    return n


@nb.njit(cache=True)
def sense(robot):
    """Write what the robot sees into its map; returns ``n``, the number of cells that
    changed, in ``robot.sensed_cells[:n]`` and ``robot.sensed_flags[:n]``."""
    state = robot.state
    cols = robot.truth.shape[1]
    r0 = state[CELL] // cols
    c0 = state[CELL] - r0 * cols
    n = 0
    if state[BUMPED]:
        state[BUMPED] = 0
        n = _sense_block(robot, robot.bump, r0, c0, n)
    return _sense_block(robot, robot.offsets, r0, c0, n)


@nb.njit(cache=True)
def log_step(robot, n, expanded, updated, replanned, nanoseconds):
    """Log the counters of step ``robot.state[T]`` and count it."""
    t = robot.state[T]
    robot.sensed[t] = n
    robot.expanded[t] = expanded
    robot.updated[t] = updated
    robot.replanned[t] = replanned
    robot.seconds[t] = nanoseconds * 1e-9
    robot.state[T] = t + 1


@nb.njit(cache=True)
def move(robot, nxt):
    """Step to the neighbouring flat cell ``nxt`` when the true world allows it; else bump
    (stay, and sense the 3x3 block at the next step)."""
    state = robot.state
    cols = robot.truth.shape[1]
    u = state[CELL]
    r = u // cols
    c = u - r * cols
    nr = nxt // cols
    if step_allowed(robot.truth, r, c, nr - r, nxt - nr * cols - c, robot.corner_cutting):
        state[CELL] = nxt
        state[MOVES] += 1
        robot.cells[state[MOVES]] = nxt
    else:
        state[BUMPED] = 1

