"""The compiled navigation loop (gridbridge.replanning.robot, clock and the agents' runs)
against the loop written out in Python over the planners' step-by-step APIs."""

from __future__ import annotations

import math
import time

import numba as nb
import numpy as np
import pytest

from gridbridge import DStarLite, MapChange, MovementRule, OccupancyGrid, navigate
from gridbridge.replanning.agents import AGENTS
from gridbridge.replanning.clock import HAVE_CLOCK, monotonic_ns
from polyplan import Status


def random_world(n, density, seed):
    rng = np.random.default_rng(seed)
    b = rng.random((n, n)) < density
    b[0, 0] = b[-1, -1] = False
    return OccupancyGrid(b)


def disk(radius):
    """Offsets of the cells whose centres lie within ``radius`` cells, written here rather
    than taken from the module under test."""
    k = int(radius)
    return np.array([(dr, dc) for dr in range(-k, k + 1) for dc in range(-k, k + 1)
                     if dr * dr + dc * dc <= radius * radius + 1e-9], np.int64)


def stepped(grid, start, goal, radius, planner):
    """The navigation with a sensor of ``radius`` cells (at least sqrt(2): no bumps) as a
    Python loop: numpy sensing, then DStarLite.step (D* Lite) or the agent's update and
    plan (the others) once per step."""
    truth = grid.blocked
    kb = np.zeros(grid.shape, bool)
    rows, cols = grid.shape
    pos = tuple(int(v) for v in grid.world_to_cell(start))
    target = tuple(int(v) for v in grid.world_to_cell(goal))
    if planner == "dstar_lite":
        dsl = DStarLite(grid.with_blocked(kb), goal)
    else:
        agent = AGENTS[planner](grid.with_blocked(kb), goal, MovementRule())
    offs = disk(radius)
    cells, expanded, updated, replanned, sensed = [pos], [], [], [], []
    while pos != target:
        c = offs + np.array(pos)
        c = c[(c[:, 0] >= 0) & (c[:, 0] < rows) & (c[:, 1] >= 0) & (c[:, 1] < cols)]
        diff = c[kb[c[:, 0], c[:, 1]] != truth[c[:, 0], c[:, 1]]]
        vals = truth[diff[:, 0], diff[:, 1]]
        kb[diff[:, 0], diff[:, 1]] = vals
        if planner == "dstar_lite":
            nxt, n_exp, n_upd, did = dsl.step(pos, diff, vals)
        else:
            if len(diff):
                agent.update(diff, vals)
            nxt, n_exp, n_upd, did = agent.plan(pos)
        expanded.append(n_exp)
        updated.append(n_upd)
        replanned.append(did)
        sensed.append(len(diff))
        if nxt is None:
            return Status.NO_PATH, cells, expanded, updated, replanned, sensed
        pos = tuple(int(v) for v in nxt)
        cells.append(pos)
    return Status.SOLVED, cells, expanded, updated, replanned, sensed


@pytest.mark.parametrize("planner", ["dstar_lite", "astar", "backward_astar"])
@pytest.mark.parametrize("seed", [3, 5])
def test_compiled_loop_takes_the_steps_of_the_python_loop(planner, seed):
    grid = random_world(48, 0.25, seed)
    ends = ((0.5, 0.5), (47.5, 47.5))
    status, cells, expanded, updated, replanned, sensed = stepped(grid, *ends, 2.0, planner)
    nav = navigate(grid, *ends, planner=planner, sensor_radius=2.0)
    assert nav.status is status
    np.testing.assert_array_equal(nav.cells, np.array(cells))
    np.testing.assert_array_equal(nav.expanded, expanded)
    np.testing.assert_array_equal(nav.updated, updated)
    np.testing.assert_array_equal(nav.replanned, replanned)
    np.testing.assert_array_equal(nav.sensed, sensed)
    assert (nav.replan_times > 0).all()


@pytest.mark.parametrize("planner", ["dstar_lite", "astar", "backward_astar", "rtaa"])
def test_stretches_steps_and_log_growth_give_one_run(planner):
    """A run cut into stretches by scripted changes, one run stepped one step per call
    (record=True) and one whose log grows past its first 1024 steps are the same run."""
    b = np.zeros((60, 60), bool)
    b[2:58:6, 0:58] = True  # a serpentine of corridors two cells wide
    b[5:58:6, 2:60] = True
    grid = OccupancyGrid(b)
    ends = ((0.5, 0.5), (59.5, 59.5))
    # Boxes that appear in one lane of a corridor and go away ten steps later.
    changes = [MapChange(t, [(3 * (t % 20), 25 + t % 11)]) for t in range(5, 1100, 23)] + \
        [MapChange.restore(t + 10, [(3 * (t % 20), 25 + t % 11)]) for t in range(5, 1100, 23)]
    runs = [navigate(grid, *ends, planner=planner, changes=changes, record=rec)
            for rec in (False, True)]
    assert runs[0].steps > 1024  # the log grew
    for nav in runs:
        assert nav.reached
    a, b = runs
    np.testing.assert_array_equal(a.cells, b.cells)
    for field in ("expanded", "updated", "replanned", "sensed"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert len(b.frames) == len(b.expanded)
    assert [tuple(f.cell) for f in b.frames] == [tuple(c) for c in a.cells[:len(b.frames)]]


def test_budget_ends_a_stretch_at_the_last_step():
    grid = OccupancyGrid(np.zeros((1, 3000), bool))
    nav = navigate(grid, (0.5, 0.5), (2999.5, 0.5), max_steps=2500)
    assert nav.status is Status.BUDGET_EXHAUSTED and nav.steps == 2500
    assert len(nav.expanded) == 2500 and math.isclose(nav.cost, 2500.0)
    done = navigate(grid, (0.5, 0.5), (2999.5, 0.5), max_steps=2999)
    assert done.reached and done.steps == 2999 and len(done.expanded) == 2999


def test_a_bump_senses_the_block_at_the_next_step():
    # A sensor of one cell misses the diagonal cell (1, 1); the robot bumps into it, and
    # the next step senses the 3x3 block round it before planning again.
    b = np.zeros((4, 4), bool)
    b[1, 1] = True
    nav = navigate(OccupancyGrid(b), (0.5, 0.5), (3.5, 3.5), sensor_radius=1.0)
    assert nav.reached and not (nav.cells == [1, 1]).all(axis=1).any()
    # Steps outnumber moves by the bump, which costs a step without moving; the step after
    # it saw the one changed cell of the block and replanned.
    assert len(nav.expanded) == nav.steps + 1
    assert nav.sensed.tolist()[:2] == [0, 1] and nav.replanned[1]
    assert nav.known.blocked[1, 1]


@pytest.mark.skipif(not HAVE_CLOCK, reason="no compiled monotonic clock on this platform")
def test_compiled_clock_is_the_monotonic_clock():
    @nb.njit
    def read():
        return monotonic_ns()

    read()
    before = time.clock_gettime_ns(time.CLOCK_MONOTONIC)
    now = read()
    after = time.clock_gettime_ns(time.CLOCK_MONOTONIC)
    assert before <= now <= after
