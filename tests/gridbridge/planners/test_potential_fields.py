"""Potential fields and harmonic navigation functions on grids.

Oracles: the distance transform's reachability (``DistanceTransform`` gives ``NO_PATH``
exactly when the goal's cell cannot be reached under the movement rule, as
``test_grid_planners`` checks against csgraph), the movement rule written out plainly
(``helpers.oracles.step_allowed_oracle``) for every step, a dense ``numpy.linalg.solve`` of
the discrete Laplace equation assembled here cell by cell for the harmonic field's values,
and the Moving AI optimal lengths for the maze.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from helpers.benchdata import BENCH, requires_benchmarks
from helpers.grids import (
    CORRIDOR,
    DOUBLE_CORNER,
    WALL_WITH_GAP,
    grid_from,
    perfect_maze,
)
from helpers.oracles import step_allowed_oracle

import gridbridge
import polyplan
from gridbridge import DistanceTransform, OccupancyGrid
from gridbridge.planners.base import PLANNERS
from gridbridge.planners.harmonic_field import HarmonicField
from gridbridge.planners.potential_field import PotentialField
from polyplan import InvalidOptionError, InvalidQueryError, Status, path_length

TOL = 1e-9
RULES = ((8, False), (8, True), (4, False))
BOUNDARIES = ("dirichlet", "neumann")


def rule_id(rule) -> str:
    return f"{rule[0]}conn{'-cut' if rule[1] else ''}"


HANDMADE = {
    "wall_with_gap": grid_from(WALL_WITH_GAP),
    "corridor": grid_from(CORRIDOR),
    "double_corner": grid_from(DOUBLE_CORNER),
    "double_corner_only": grid_from("""
        .#
        #.
    """),
    "goal_enclosed": grid_from("""
        .....
        ..#..
        .#.#.
        ..#..
        .....
    """),
    "cup": grid_from("""
        ..........
        ..#####...
        ......#...
        ......#...
        ..#####...
        ..........
    """),
    "one_by_one": grid_from("."),
    "one_row": grid_from("....#..."),
    "placed": OccupancyGrid(np.array([[0, 0, 0, 1], [1, 1, 0, 0], [0, 0, 0, 0]], bool),
                            resolution=0.5, origin=(-3.0, 2.0)),
}

#: (rows, cols, density, seed) of the random grids: several densities, several seeds.
RANDOM_SPECS = [(14, 14, 0.0, 0), (12, 19, 0.1, 1), (16, 16, 0.2, 2), (18, 13, 0.3, 3),
                (15, 15, 0.4, 4), (20, 20, 0.5, 5), (17, 11, 0.25, 6), (9, 30, 0.35, 7),
                (24, 24, 0.15, 8), (13, 21, 0.45, 9)]


def corpus() -> dict[str, OccupancyGrid]:
    out = dict(HANDMADE)
    for rows, cols, density, seed in RANDOM_SPECS:
        rng = np.random.default_rng(seed)
        out[f"random_{rows}x{cols}_{density}_{seed}"] = OccupancyGrid(
            rng.random((rows, cols)) < density)
    return out


GRIDS = corpus()


def pairs(grid: OccupancyGrid, k: int, seed: int = 0) -> list[tuple[tuple, tuple]]:
    """``k`` seeded world (start, goal) pairs of free cell centres, plus the first and
    last free cells and start == goal; unreachable pairs included."""
    free = np.argwhere(grid.free)
    if len(free) == 0:
        return []
    rng = np.random.default_rng(seed)
    cells = [(free[0], free[-1]), (free[0], free[0])]
    cells += [(free[a], free[b]) for a, b in rng.integers(len(free), size=(k, 2))]
    return [(tuple(grid.cell_to_world(a).tolist()), tuple(grid.cell_to_world(b).tolist()))
            for a, b in cells]


def assert_valid(res, grid: OccupancyGrid, rule, start, goal) -> None:
    """Solved; every cell free; every step an allowed move; cost the sum of the steps; the
    world path from the exact start to the exact goal."""
    assert res.status is Status.SOLVED, res.status
    cells = res.cells
    assert tuple(cells[0]) == tuple(grid.world_to_cell(start))
    assert tuple(cells[-1]) == tuple(grid.world_to_cell(goal))
    assert not grid.blocked[cells[:, 0], cells[:, 1]].any()
    steps = 0.0
    for a, b in zip(cells[:-1], cells[1:]):
        assert step_allowed_oracle(grid.blocked, a, b, rule), (a.tolist(), b.tolist(), rule)
        steps += math.sqrt(2.0) if (a != b).all() else 1.0
    assert abs(steps * grid.resolution - res.cost) <= TOL * max(1.0, res.cost)
    np.testing.assert_array_equal(res.path[0], start)
    np.testing.assert_array_equal(res.path[-1], goal)
    assert abs(res.length - path_length(res.path)) <= TOL * max(1.0, res.length)


def allowed_neighbours(grid: OccupancyGrid, cell, rule) -> list[tuple[int, int]]:
    r, c = (int(v) for v in cell)
    out = []
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if (dr or dc) and step_allowed_oracle(grid.blocked, (r, c), (r + dr, c + dc), rule):
                out.append((r + dr, c + dc))
    return out


# -- the potential field ----------------------------------------------------------------------


@pytest.mark.parametrize("rule", RULES, ids=rule_id)
def test_potential_field_reaches_every_goal_of_an_open_room(rule):
    grid = OccupancyGrid(np.zeros((30, 40), bool), resolution=0.1, origin=(-1.0, 2.0))
    planner = PotentialField(grid, connectivity=rule[0], corner_cutting=rule[1])
    for start, goal in pairs(grid, 30, seed=1):
        res = planner.query(start, goal)
        assert_valid(res, grid, rule, start, goal)
        # In an open room the potential falls towards the goal everywhere: no minimum.
        assert res.length >= math.dist(start, goal) - TOL


@pytest.mark.parametrize("name", sorted(GRIDS))
@pytest.mark.parametrize("rule", RULES, ids=rule_id)
def test_potential_field_walks_down_and_stops_only_in_local_minima(name, rule):
    grid = GRIDS[name]
    planner = PotentialField(grid, connectivity=rule[0], corner_cutting=rule[1],
                             repulsive=0.5, influence=2.0)
    dt = DistanceTransform(grid, connectivity=rule[0], corner_cutting=rule[1])
    for start, goal in pairs(grid, 12, seed=2):
        res = planner.query(start, goal)
        field = planner.field(goal)
        walk = res.visited
        assert tuple(walk[0]) == tuple(grid.world_to_cell(start))
        values = field[walk[:, 0], walk[:, 1]]
        assert (np.diff(values) < 0).all(), "the potential must fall at every step"
        for a, b in zip(walk[:-1], walk[1:]):
            assert step_allowed_oracle(grid.blocked, a, b, rule)
        if res.status is Status.SOLVED:
            assert dt.query(start, goal).status is Status.SOLVED
            assert_valid(res, grid, rule, start, goal)
            continue
        assert res.status is Status.NO_PATH
        extra = res.stats.extra
        stuck = tuple(walk[-1])
        assert extra["stuck_cell"] == stuck
        np.testing.assert_allclose(extra["stuck_at"], grid.cell_to_world(stuck))
        assert "local minimum" in extra["reason"] and f"row {stuck[0]}" in extra["reason"]
        # A true local minimum: no allowed step (by the plain rule) leads lower.
        assert all(field[v] >= field[stuck] for v in allowed_neighbours(grid, stuck, rule))
        assert res.path.shape == (0, 2) and math.isinf(res.length)


def u_trap_grid(resolution: float) -> tuple[OccupancyGrid, tuple, tuple]:
    """The shipped U-trap rasterised, and the start and goal stored in its file."""
    props = json.loads(polyplan.datasets.path("u_trap").read_text(encoding="utf-8"))
    start, goal = tuple(props["properties"]["start"]), tuple(props["properties"]["goal"])
    return gridbridge.rasterize(polyplan.datasets.load("u_trap"), resolution), start, goal


@pytest.mark.parametrize("resolution", [0.1, 0.25])
def test_potential_field_is_trapped_in_the_u_and_the_complete_planners_are_not(resolution):
    grid, start, goal = u_trap_grid(resolution)
    res = PotentialField(grid).query(start, goal)
    assert res.status is Status.NO_PATH
    x, y = res.stats.extra["stuck_at"]
    # Inside the U's pocket (x 8.0-12.8, y 3.2-8.8), against its base.
    assert 8.0 < x < 12.8 and 3.2 < y < 8.8, (x, y)
    assert x > 11.0
    assert res.stats.extra["distance_to_goal"] > 4.0
    assert res.visited.shape[0] == res.stats.extra["steps"] + 1
    rule = (8, False)
    dt = DistanceTransform(grid).query(start, goal)
    assert_valid(dt, grid, rule, start, goal)
    for boundary in BOUNDARIES:
        hf = HarmonicField(grid, boundary=boundary).query(start, goal)
        assert_valid(hf, grid, rule, start, goal)
        assert hf.stats.extra["plateau_escapes"] == 0
        assert hf.cost >= dt.cost - TOL


def test_goal_fade_lets_the_walk_enter_a_goal_beside_a_wall():
    blocked = np.zeros((40, 40), bool)
    blocked[:, 30:] = True
    grid = OccupancyGrid(blocked, resolution=0.1)
    start, goal = (0.25, 0.25), (2.95, 2.05)  # the goal cell touches the wall
    res = PotentialField(grid, repulsive=1.0).query(start, goal)
    assert_valid(res, grid, (8, False), start, goal)
    textbook = PotentialField(grid, repulsive=1.0, goal_fade=False).query(start, goal)
    assert textbook.status is Status.NO_PATH
    assert textbook.stats.extra["distance_to_goal"] < 1.0  # held off by the wall's push


def test_potential_field_clearance_is_the_exact_euclidean_distance():
    grid = GRIDS["random_16x16_0.2_2"]
    planner = PotentialField(grid)
    blocked = np.argwhere(grid.blocked)
    rows, cols = grid.shape
    # The border counts as blocked: the cells just outside the grid.
    ring = [(r, c) for r in range(-1, rows + 1) for c in (-1, cols)]
    ring += [(r, c) for r in (-1, rows) for c in range(cols)]
    walls = np.vstack([blocked, np.array(ring)])
    for r, c in np.argwhere(grid.free):
        expect = np.hypot(*(walls - (r, c)).T).min() * grid.resolution
        assert planner.clearance[r, c] == pytest.approx(expect, abs=1e-12)


def test_potential_field_budget():
    grid = OccupancyGrid(np.zeros((20, 20), bool))
    res = PotentialField(grid).query((0.5, 0.5), (19.5, 19.5), max_expansions=5)
    assert res.status is Status.BUDGET_EXHAUSTED
    assert res.stats.expansions == 5


# -- the harmonic field -----------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(GRIDS))
@pytest.mark.parametrize("rule", RULES, ids=rule_id)
def test_harmonic_field_reaches_exactly_the_reachable_goals(name, rule):
    grid = GRIDS[name]
    dt = DistanceTransform(grid, connectivity=rule[0], corner_cutting=rule[1])
    planners = [HarmonicField(grid, boundary=b, connectivity=rule[0], corner_cutting=rule[1])
                for b in BOUNDARIES]
    for start, goal in pairs(grid, 10, seed=3):
        ref = dt.query(start, goal)
        for planner in planners:
            res = planner.query(start, goal)
            if ref.status is Status.NO_PATH:
                assert res.status is Status.NO_PATH, (planner.boundary, start, goal)
                assert res.cells.shape == (0, 2)
                continue
            assert_valid(res, grid, rule, start, goal)
            assert res.stats.extra["plateau_escapes"] == 0
            assert res.cost >= ref.cost - TOL


def dense_psi(blocked: np.ndarray, goal: tuple[int, int]) -> np.ndarray:
    """``1 - phi`` of the Dirichlet problem (8-connected, no corner cutting, weights 1 and
    1/4, walls at 0, goal at 1) by a dense solve, assembled cell by cell."""
    rows, cols = blocked.shape
    free = [(r, c) for r in range(rows) for c in range(cols) if not blocked[r, c]]
    index = {cell: i for i, cell in enumerate(free)}
    a = np.zeros((len(free), len(free)))
    b = np.zeros(len(free))
    for (r, c), i in index.items():
        if (r, c) == goal:
            a[i, i], b[i] = 1.0, 1.0
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if not (dr or dc):
                    continue
                w = 0.25 if dr and dc else 1.0
                v = (r + dr, c + dc)
                if step_allowed_oracle(blocked, (r, c), v, (8, False)):
                    a[i, i] += w
                    a[i, index[v]] -= w
                elif not (0 <= v[0] < rows and 0 <= v[1] < cols) or blocked[v]:
                    a[i, i] += w  # a wall next to the cell: value 0
    psi = np.linalg.solve(a, b)
    out = np.zeros(blocked.shape)
    for (r, c), i in index.items():
        out[r, c] = psi[i]
    return out


@pytest.mark.parametrize("name", ["wall_with_gap", "cup", "random_16x16_0.2_2",
                                  "random_18x13_0.3_3"])
def test_dirichlet_field_is_the_log_of_the_dense_solution(name):
    grid = GRIDS[name]
    planner = HarmonicField(grid)
    free = np.argwhere(grid.free)
    for cell in (free[0], free[len(free) // 2], free[-1]):
        goal = tuple(int(v) for v in cell)
        theta = planner.field(grid.cell_to_world(goal))
        psi = dense_psi(grid.blocked, goal)
        reach = psi > 0
        assert theta[goal] == 0.0
        np.testing.assert_array_equal(np.isfinite(theta), reach)
        np.testing.assert_allclose(np.exp(-theta[reach]), psi[reach], rtol=1e-10)


def test_neumann_field_is_harmonic_between_source_and_goal():
    grid = GRIDS["random_16x16_0.2_2"]
    rule = (8, False)
    planner = HarmonicField(grid, boundary="neumann")
    free = np.argwhere(grid.free)
    start, goal = tuple(free[3]), tuple(free[-5])
    phi = planner.field(grid.cell_to_world(goal), grid.cell_to_world(start))
    assert phi[start] == 1.0 and phi[goal] == 0.0
    for cell in map(tuple, free):
        if cell in (start, goal) or not np.isfinite(phi[cell]):
            continue
        # Zero net flow out of every cell but the source and the sink.
        flux = sum((0.25 if v[0] != cell[0] and v[1] != cell[1] else 1.0) * (phi[cell] - phi[v])
                   for v in allowed_neighbours(grid, cell, rule))
        assert abs(flux) < 1e-10, cell
    with pytest.raises(InvalidQueryError, match="start"):
        planner.field(grid.cell_to_world(goal))


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_descent_crosses_a_512_maze_far_below_the_double_range(boundary):
    grid = OccupancyGrid(perfect_maze(255, seed=4, size=512))
    assert grid.shape == (512, 512)
    start, goal = (1.5, 1.5), (509.5, 509.5)
    ref = DistanceTransform(grid).query(start, goal)
    assert ref.status is Status.SOLVED and ref.cost > 1000
    res = HarmonicField(grid, boundary=boundary).query(start, goal)
    assert_valid(res, grid, (8, False), start, goal)
    assert res.stats.extra["plateau_escapes"] == 0
    # A perfect maze has one way between two rooms: the descent takes it.
    assert res.cost == pytest.approx(ref.cost, abs=1e-9)
    if boundary == "dirichlet":
        # 1 - phi at the start is exp(-theta): below the smallest double, so a solve for
        # phi itself would give 1 (no gradient) there.
        assert res.stats.extra["field_at_start"] > 800


@requires_benchmarks
def test_descent_reaches_the_goal_on_the_moving_ai_maze():
    path = BENCH / "movingai" / "maze" / "maze512-1-0.map"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    grid = gridbridge.read_movingai(path)
    scen = gridbridge.read_scenarios(path.with_name(path.name + ".scen"))
    planner = HarmonicField(grid)
    longest = sorted(scen, key=lambda s: s.optimal_length)[-2:]
    for s in longest:
        res = planner.query(s.start_point, s.goal_point)
        assert_valid(res, grid, (8, False), s.start_point, s.goal_point)
        assert res.cost >= s.optimal_length - 1e-6 * s.optimal_length
        assert res.stats.extra["field_at_start"] > 5000


def test_harmonic_field_budget_and_cache():
    grid = GRIDS["random_16x16_0.2_2"]
    free = np.argwhere(grid.free)
    start, goal = grid.cell_to_world(free[0]), grid.cell_to_world(free[-1])
    for boundary in BOUNDARIES:
        planner = HarmonicField(grid, boundary=boundary)
        assert planner.query(start, goal, max_expansions=3).status is Status.BUDGET_EXHAUSTED
        first, again = planner.query(start, goal), planner.query(start, goal)
        np.testing.assert_array_equal(first.cells, again.cells)
        fresh = HarmonicField(grid, boundary=boundary, cache_size=0).query(start, goal)
        np.testing.assert_array_equal(first.cells, fresh.cells)


# -- options and registry ---------------------------------------------------------------------


@pytest.mark.parametrize(("option", "value"), [
    ("attractive", 0), ("attractive", -1.0), ("attractive", math.nan), ("attractive", "1"),
    ("attractive", True), ("quadratic_radius", 0.0), ("quadratic_radius", math.inf),
    ("repulsive", -0.5), ("repulsive", None), ("influence", 0), ("influence", -2.0),
    ("goal_fade", "yes"), ("goal_fade", 1), ("connectivity", 6), ("corner_cutting", "no"),
])
def test_potential_field_bad_options_are_typed_errors(option, value):
    grid = GRIDS["wall_with_gap"]
    with pytest.raises(InvalidOptionError) as info:
        PotentialField(grid, **{option: value})
    assert option in str(info.value) and repr(value)[:20] in str(info.value)


@pytest.mark.parametrize(("option", "value"), [
    ("boundary", "robin"), ("boundary", None), ("boundary", "Dirichlet"), ("cache_size", -1),
    ("cache_size", 1.5), ("connectivity", 5), ("corner_cutting", 0),
])
def test_harmonic_field_bad_options_are_typed_errors(option, value):
    grid = GRIDS["wall_with_gap"]
    with pytest.raises(InvalidOptionError) as info:
        HarmonicField(grid, **{option: value})
    assert option in str(info.value) and repr(value)[:20] in str(info.value)


@pytest.mark.parametrize("cls", [PotentialField, HarmonicField])
def test_registered_and_checks_grid_and_points(cls):
    assert PLANNERS[cls.name] is cls
    with pytest.raises(InvalidOptionError, match="grid"):
        cls(np.zeros((3, 3), bool))
    planner = cls(GRIDS["wall_with_gap"])
    with pytest.raises(InvalidQueryError, match="blocked"):
        planner.query((0.5, 0.5), (5.5, 0.5))
    with pytest.raises(InvalidQueryError, match="outside"):
        planner.query((-3.0, 0.5), (0.5, 0.5))
    assert not cls.optimal and not cls.symmetric
    assert cls.complete is (cls is HarmonicField)
