"""The navigation loop: sensing, replanning and moving in unknown and changing worlds."""

from __future__ import annotations

import gc
import math
import time
import warnings

import numpy as np
import pytest

from gridbridge import AStar, MapChange, Navigation, OccupancyGrid, animate, navigate, rasterize
from gridbridge.replanning.navigate import NAV_PLANNERS, FrameLog
from polyplan import InvalidOptionError, InvalidQueryError, Status, datasets


def random_grid(n, density, seed):
    rng = np.random.default_rng(seed)
    b = rng.random((n, n)) < density
    b[0, 0] = b[-1, -1] = False
    return OccupancyGrid(b)


def corridor_world():
    """A 9x15 room split by a wall at column 7 with a door at row 4, and a second gap at
    row 8 (the top row)."""
    b = np.zeros((9, 15), bool)
    b[:8, 7] = True
    b[4, 7] = False
    return OccupancyGrid(b)


def assert_valid(nav: Navigation, truth_blocked: np.ndarray, corner_cutting=False):
    cells = nav.cells
    assert not truth_blocked[cells[:, 0], cells[:, 1]].any()
    d = np.diff(cells, axis=0)
    assert (np.abs(d).max(axis=1) == 1).all()
    for (r0, c0), (dr, dc) in zip(cells[:-1].tolist(), d.tolist()):
        if dr and dc:
            a, b = truth_blocked[r0 + dr, c0], truth_blocked[r0, c0 + dc]
            assert not (a and b) if corner_cutting else not (a or b)
    np.testing.assert_allclose(nav.trajectory, nav.known.cell_to_world(cells))
    s = len(nav.expanded)
    assert len(nav.updated) == len(nav.replan_times) == len(nav.replanned) == s
    assert len(nav.sensed) == s and np.isfinite(nav.replan_times).all()


def solvable(grid, s, t):
    return AStar(grid).query(s, t).status is Status.SOLVED


GRIDS = {
    "random40": random_grid(40, 0.25, 2),
    "random32": random_grid(32, 0.3, 8),
    "corridor": corridor_world(),
    "office": rasterize(datasets.load("office"), 0.5),
}


def endpoints(name, grid):
    if name == "office":
        return (2.0, 2.0), (27.0, 17.0)
    x0, y0, x1, y1 = grid.bounds
    return (x0 + 0.5 * grid.resolution, y0 + 0.5 * grid.resolution), \
        (x1 - 0.5 * grid.resolution, y1 - 0.5 * grid.resolution)


@pytest.mark.parametrize("name", list(GRIDS))
@pytest.mark.parametrize("planner", NAV_PLANNERS)
def test_reaches_goal_in_unknown_terrain(planner, name):
    grid = GRIDS[name]
    s, t = endpoints(name, grid)
    assert solvable(grid, s, t), "the fixed test grids are chosen solvable"
    radius = 2.0 * grid.resolution
    nav = navigate(grid, s, t, planner=planner, sensor_radius=radius)
    assert nav.reached and nav.status is Status.SOLVED and nav.planner == planner
    assert tuple(nav.cells[0]) == grid.check_point(s)[1]
    assert tuple(nav.cells[-1]) == grid.check_point(t)[1]
    assert_valid(nav, grid.blocked)
    # The known map is correct wherever the robot looked, and never invents obstacles.
    assert not (nav.known.blocked & ~grid.blocked).any()
    for cell in nav.cells[:: max(len(nav.cells) // 10, 1)]:
        c = grid.cell_to_world(cell)
        rr, cc = np.mgrid[0:grid.shape[0], 0:grid.shape[1]]
        centres = grid.cell_to_world(np.column_stack([rr.ravel(), cc.ravel()]))
        near = (np.hypot(*(centres - c).T) <= radius + 1e-9).reshape(grid.shape)
        np.testing.assert_array_equal(nav.known.blocked[near], grid.blocked[near])
    optimal = AStar(grid).query(s, t).cost
    assert nav.cost >= optimal - 2 * grid.resolution  # cell centres vs exact end points


@pytest.mark.parametrize("planner", ["dstar_lite", "astar", "backward_astar"])
def test_known_map_gives_optimal_path(planner):
    grid = GRIDS["random40"]
    s, t = endpoints("random40", grid)
    t0 = time.perf_counter()
    nav = navigate(grid, s, t, planner=planner, known=grid)
    wall = time.perf_counter() - t0
    # The per-step times are parts of the call: positive, and together within its wall time.
    assert (nav.replan_times > 0).all() and nav.replan_times.sum() <= wall
    best = AStar(grid).query(s, t).cost
    assert nav.reached and nav.cost == pytest.approx(best)
    assert nav.expanded[0] > 0 and (nav.expanded[1:] == 0).all()
    assert (nav.sensed == 0).all()


def test_astar_replans_only_when_blocked():
    grid = GRIDS["random40"]
    s, t = endpoints("random40", grid)
    nav = navigate(grid, s, t, planner="astar", sensor_radius=1.5)
    assert nav.reached
    assert nav.replanned[0] and 1 < nav.replanned.sum() < len(nav.replanned)
    assert (nav.expanded[~nav.replanned] == 0).all()


def test_dstar_lite_expands_less_than_repeated_astar():
    grid = random_grid(64, 0.25, 1)
    s, t = endpoints("random64", grid)
    assert solvable(grid, s, t), "the fixed test grids are chosen solvable"
    d = navigate(grid, s, t, planner="dstar_lite", sensor_radius=2.0)
    a = navigate(grid, s, t, planner="astar", sensor_radius=2.0)
    b = navigate(grid, s, t, planner="backward_astar", sensor_radius=2.0)
    assert d.reached and a.reached and b.reached
    assert d.total_expanded < a.total_expanded
    # Against its own from-scratch counterpart (same search direction) the reuse is large.
    assert 2 * d.total_expanded < b.total_expanded


@pytest.mark.parametrize("planner", NAV_PLANNERS)
def test_no_path(planner):
    b = np.zeros((7, 7), bool)
    b[2:5, 2:5] = True
    b[3, 3] = False  # an enclosed free cell
    grid = OccupancyGrid(b)
    nav = navigate(grid, (0.5, 0.5), (3.5, 3.5), planner=planner, sensor_radius=1.5)
    assert nav.status is Status.NO_PATH and not nav.reached
    known = nav.known.blocked
    assert not (known & ~b).any()  # it learned only true obstacles
    # It stops as soon as its map proves the enclosure: the four orthogonal ring cells
    # (without corner cutting the corners alone leave no way in), not necessarily all 8.
    assert known[2, 3] and known[4, 3] and known[3, 2] and known[3, 4]
    assert AStar(nav.known).query((0.5, 0.5), (3.5, 3.5)).status is Status.NO_PATH
    # RTAA* finds out through its learned h, long before the default budget of 4 * 49 + 100.
    assert len(nav.expanded) < 100


@pytest.mark.parametrize("planner", NAV_PLANNERS)
def test_door_closes(planner):
    grid = corridor_world()
    start, goal = (0.5, 4.5), (14.5, 4.5)
    door = MapChange(step=2, cells=[(4, 7)], blocked=True)
    nav = navigate(grid, start, goal, planner=planner, sensor_radius=2.0, changes=[door])
    assert nav.reached
    truth = grid.blocked.copy()
    truth[4, 7] = True
    assert_valid(nav, truth)
    assert nav.known.blocked[4, 7]
    assert (nav.cells[:, 0] == 8).any()  # went round through the top gap
    # Without the change it goes straight through the door.
    direct = navigate(grid, start, goal, planner=planner, sensor_radius=2.0)
    assert direct.cost < nav.cost


@pytest.mark.parametrize("planner", ["dstar_lite", "astar", "backward_astar"])
def test_passage_opens_and_obstacle_appears(planner):
    b = np.zeros((9, 15), bool)
    b[:, 7] = True  # no way through at first
    grid = OccupancyGrid(b)
    known = grid  # the robot knows the wall
    opening = (5, [(4, 7)], False)  # a door opens at step 5 ...
    rock = MapChange(0, [(4, 10)], True)  # ... and a rock sits behind it
    nav = navigate(grid, (3.5, 4.5), (14.5, 4.5), planner=planner, known=known,
                   sensor_radius=3.0, changes=[opening, rock])
    # Until the robot sees the door open, its map says no path: the loop stops.
    assert nav.status is Status.NO_PATH
    nav = navigate(grid, (6.5, 4.5), (14.5, 4.5), planner=planner, known=known,
                   sensor_radius=3.0, changes=[(0, [(4, 7)], False), rock])
    assert nav.reached and nav.known.blocked[4, 10] and not nav.known.blocked[4, 7]


def test_never_blocks_the_robot_and_bumps():
    grid = OccupancyGrid(np.zeros((5, 5), bool))
    nav = navigate(grid, (0.5, 0.5), (4.5, 4.5), changes=[(0, [(0, 0)], True)])
    assert nav.reached
    # A sensor of one cell cannot see diagonal cells: the robot bumps and goes round.
    b = np.zeros((5, 5), bool)
    b[1, 1] = True
    nav = navigate(OccupancyGrid(b), (0.5, 0.5), (4.5, 4.5), sensor_radius=1.0)
    assert nav.reached and not (nav.cells == [1, 1]).all(axis=1).any()
    assert nav.steps < len(nav.expanded)


def test_resolution_origin_and_rules():
    grid = OccupancyGrid(random_grid(20, 0.2, 4).blocked, resolution=0.25, origin=(-3.0, 1.0))
    s, t = endpoints("x", grid)
    for cc, conn in ((True, 8), (False, 4)):
        for planner in NAV_PLANNERS:
            nav = navigate(grid, s, t, planner=planner, sensor_radius=0.5,
                           connectivity=conn, corner_cutting=cc)
            if not nav.reached:
                assert not solvable(grid, s, t)
                continue
            assert_valid(nav, grid.blocked, corner_cutting=cc)
            if conn == 4:
                assert (np.abs(np.diff(nav.cells, axis=0)).sum(axis=1) == 1).all()


def test_max_steps():
    grid = OccupancyGrid(np.zeros((1, 20), bool))
    nav = navigate(grid, (0.5, 0.5), (19.5, 0.5), max_steps=4)
    assert nav.status is Status.BUDGET_EXHAUSTED and nav.steps == 4
    assert math.isclose(nav.cost, 4.0)


@pytest.mark.parametrize("planner", NAV_PLANNERS)
def test_record_and_animate(planner, tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    grid = corridor_world()
    nav = navigate(grid, (0.5, 0.5), (14.5, 0.5), planner=planner, record=True)
    assert len(nav.frames) == len(nav.expanded)
    assert [f.moves for f in nav.frames[:3]] == [0, 1, 2]
    assert nav.frames[-1].moves == nav.steps - 1
    fr = nav.frames[0]
    assert fr.known.shape == grid.shape and fr.values.shape == grid.shape
    assert tuple(fr.plan[0]) == fr.cell
    if planner == "dstar_lite":
        last = nav.frames[-1]
        assert last.rhs.shape == grid.shape
        goal = (0, 14)
        assert last.rhs[goal] == 0.0 and last.values[goal] == 0.0
        # The recorded plan is the whole path to the goal.
        assert tuple(last.plan[-1]) == goal
    else:
        assert fr.rhs is None
    import matplotlib.pyplot as plt

    # Nothing is built that is never rendered (matplotlib would warn when it is collected).
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if planner == "dstar_lite":
            anim, saved = animate(nav, true_grid=grid, path=tmp_path / "nav.gif", every=6)
            assert saved == tmp_path / "nav.gif" and anim is not None
        else:
            anim, saved = animate(nav, true_grid=grid, path=tmp_path / "nav.strip", every=6)
            assert saved == tmp_path / "nav.png" and anim is None
        assert saved.stat().st_size > 0
        anim, strip = animate(nav, path=tmp_path / "nav.strip", max_strip=3)
        assert anim is None and strip.suffix == ".png" and strip.exists()
        del anim
        gc.collect()
    assert not [w for w in caught if "Animation" in str(w.message)]
    anim, saved = animate(nav)  # to show: an animation over every frame, nothing saved
    assert saved is None and anim is not None
    anim.save(tmp_path / "shown.gif", writer="pillow")
    plt.close("all")


def test_bad_arguments():
    grid = OccupancyGrid(np.zeros((4, 4), bool))
    s, t = (0.5, 0.5), (3.5, 3.5)
    # Options of the simulation.
    bad_options = [
        ({"planner": "dijkstra"}, "planner must be one of"),
        ({"sensor_radius": 0.5}, "sensor_radius must be a finite number >= 1"),
        ({"sensor_radius": np.inf}, "sensor_radius"),
        ({"known": np.zeros((3, 3), bool)}, "known must be"),
        ({"changes": [(-1, [(0, 1)], True)]}, "MapChange.step must be an integer >= 0"),
        ({"changes": [(0, [(9, 9)], True)]}, "MapChange.cells must be"),
        ({"changes": [(0,)]}, "changes must be"),
        ({"max_steps": 0}, "max_steps must be an integer >= 1"),
        ({"lookahead": 0}, "lookahead must be"),
        ({"record": "yes"}, "record must be True or False"),
        ({"connectivity": 6}, "connectivity"),
    ]
    for kwargs, message in bad_options:
        with pytest.raises(InvalidOptionError, match=message):
            navigate(grid, s, t, **kwargs)
    with pytest.raises(InvalidOptionError, match="grid must be"):
        navigate(np.zeros((4, 4), bool), s, t)
    with pytest.raises(InvalidOptionError, match="record=True"):
        animate(navigate(grid, s, t))
    # Query arguments: the end points, on the true map and on the robot's.
    with pytest.raises(InvalidQueryError, match="outside"):
        navigate(grid, (9.0, 9.0), t)
    known = np.zeros((4, 4), bool)
    known[3, 3] = True
    with pytest.raises(InvalidQueryError, match="blocked"):
        navigate(grid, s, t, known=known)


@pytest.mark.parametrize("planner", NAV_PLANNERS)
def test_obstacle_that_goes_away_leaves_the_walls(planner):
    # A box dropped over a wall and its gap, then taken away again: restoring returns the
    # true map to the initial one, so the wall cells under the box stay walls.
    b = np.zeros((9, 15), bool)
    b[:7, 7] = True  # a wall with a gap in rows 7 and 8
    grid = OccupancyGrid(b)
    patch = [(r, c) for r in range(5, 9) for c in range(6, 9)]
    box = MapChange(0, patch, True)
    gone = MapChange.restore(4, patch)
    nav = navigate(grid, (0.5, 4.5), (14.5, 4.5), planner=planner, sensor_radius=2.0,
                   changes=[box, gone])
    assert nav.reached
    assert_valid(nav, grid.blocked)
    assert nav.known.blocked[:7, 7].all()
    # The literal False frees the walls too (a door opens): here the straight row 4.
    opened = navigate(grid, (0.5, 4.5), (14.5, 4.5), planner=planner, sensor_radius=2.0,
                      changes=[MapChange(0, [(4, 7)], False)])
    assert opened.reached and (opened.cells == [4, 7]).all(axis=1).any()


def test_map_change_state_is_checked():
    grid = OccupancyGrid(np.zeros((5, 5), bool))
    with pytest.raises(InvalidOptionError, match="MapChange.blocked must be True"):
        navigate(grid, (0.5, 0.5), (4.5, 4.5), changes=[(0, [(2, 2)], "yes")])


@pytest.mark.parametrize("planner", NAV_PLANNERS)
def test_recorded_frames_are_stored_as_changes_and_rebuilt_exactly(planner, monkeypatch):
    rng = np.random.default_rng(4)
    blocked = rng.random((120, 120)) < 0.2
    blocked[0, 0] = blocked[-1, -1] = False
    grid = OccupancyGrid(blocked)
    ends = ((0.5, 0.5), (119.5, 119.5))
    nav = navigate(grid, *ends, planner=planner, record=True, sensor_radius=3)
    n = len(nav.frames)
    assert n > 2 * FrameLog.EVERY
    # The same run with a full copy at every frame is the reference of every rebuilt frame.
    monkeypatch.setattr(FrameLog, "EVERY", 1)
    ref = navigate(grid, *ends, planner=planner, record=True, sensor_radius=3)
    assert len(ref.frames) == n
    for i in (0, 1, 63, 64, 65, n // 2, n - 1):
        a, b = nav.frames[i], ref.frames[i]
        assert (a.cell, a.moves) == (b.cell, b.moves)
        np.testing.assert_array_equal(a.known, b.known)
        np.testing.assert_array_equal(a.values, b.values)
        np.testing.assert_array_equal(a.plan, b.plan)
        assert (a.rhs is None) == (b.rhs is None)
        if a.rhs is not None:
            np.testing.assert_array_equal(a.rhs, b.rhs)
    every_third = nav.frames[::3]
    assert len(every_third) == len(range(0, n, 3))
    np.testing.assert_array_equal(every_third[5].values, ref.frames[15].values)
    # Copies of the grid-sized arrays at every frame would hold this many bytes.
    copies = n * grid.blocked.size * (1 + 8 * (2 if planner == "dstar_lite" else 1))
    assert nav.frames.nbytes < 0.25 * copies


def test_animate_takes_figsize_and_dpi(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from PIL import Image

    nav = navigate(corridor_world(), (0.5, 0.5), (14.5, 0.5), record=True)
    _, saved = animate(nav, path=tmp_path / "run.strip", max_strip=3, figsize=(2, 1.5), dpi=40)
    with Image.open(saved) as img:
        assert img.size == (3 * 2 * 40, 1.5 * 40)
    for bad in ({"figsize": (2,)}, {"figsize": (0, 1)}, {"dpi": -1}, {"figsize": "big"}):
        with pytest.raises(InvalidOptionError, match="figsize|dpi"):
            animate(nav, path=tmp_path / "x.strip", **bad)


@pytest.mark.parametrize("planner", ["dstar_lite", "astar", "backward_astar", "rtaa"])
def test_kernels_are_warmed_up_before_the_first_timed_step(planner, monkeypatch):
    import importlib

    monkeypatch.setattr(importlib.import_module("gridbridge.replanning.navigate"), "_WARM",
                        set())
    world = np.zeros((6, 6), bool)
    world[1:5, 3] = True
    grid = OccupancyGrid(world)
    first = navigate(grid, (0.5, 0.5), (5.5, 0.5), planner=planner)
    again = navigate(grid, (0.5, 0.5), (5.5, 0.5), planner=planner)
    # The warm-up ran once, before the first run's timed steps, and is reported apart.
    assert first.compile_s > 0 and again.compile_s == 0.0
    assert first.reached and again.reached
    np.testing.assert_array_equal(first.cells, again.cells)
