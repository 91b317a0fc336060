"""OccupancyGrid: conversions, query checks, inflation, components, the grid graph."""

from __future__ import annotations

import math
import re

import networkx as nx
import numpy as np
import pytest

from gridbridge import MovementRule, OccupancyGrid
from gridbridge.moves import block_cells, step_allowed
from polyplan import InvalidMapError, InvalidOptionError, InvalidQueryError


def random_grid(seed: int, shape=(9, 11), p=0.3, **kw) -> OccupancyGrid:
    rng = np.random.default_rng(seed)
    return OccupancyGrid(rng.random(shape) < p, **kw)


# -- construction and immutability ------------------------------------------------------------


def test_blocked_is_a_read_only_copy():
    src = np.zeros((2, 3), bool)
    grid = OccupancyGrid(src)
    src[0, 0] = True
    assert not grid.blocked[0, 0]
    with pytest.raises(ValueError):
        grid.blocked[0, 0] = True


def test_attributes_cannot_be_set():
    grid = OccupancyGrid(np.zeros((2, 2), bool))
    for name in ("blocked", "resolution", "origin", "_blocked", "_resolution"):
        with pytest.raises(AttributeError, match="immutable"):
            setattr(grid, name, None)
    assert grid.resolution == 1.0


def test_zero_one_arrays_are_accepted_and_other_values_refused():
    assert OccupancyGrid([[0, 1], [1, 0]]).blocked.dtype == bool
    with pytest.raises(InvalidMapError, match="booleans"):
        OccupancyGrid([[0, 2]])
    with pytest.raises(InvalidMapError, match="2-D"):
        OccupancyGrid(np.zeros(4, bool))


@pytest.mark.parametrize("res", [0, -1.0, math.inf, math.nan, "1"])
def test_bad_resolution(res):
    with pytest.raises(InvalidMapError, match="resolution"):
        OccupancyGrid(np.zeros((2, 2), bool), resolution=res)


@pytest.mark.parametrize("origin", [(1.0,), (math.nan, 0.0), "ab", None])
def test_bad_origin(origin):
    with pytest.raises(InvalidMapError, match="origin"):
        OccupancyGrid(np.zeros((2, 2), bool), origin=origin)


# -- conversions ------------------------------------------------------------------------------


def test_bounds_and_cell_squares():
    grid = OccupancyGrid(np.zeros((3, 5), bool), resolution=0.5, origin=(-1.0, 2.0))
    assert grid.shape == (3, 5)
    assert grid.bounds == (-1.0, 2.0, 1.5, 3.5)
    # Cell (row 2, col 4) is the top-right one: x in [1.0, 1.5], y in [3.0, 3.5].
    assert grid.cell_to_world((2, 4)).tolist() == [1.25, 3.25]
    assert grid.cell_to_world([(2, 4)]).tolist() == [[1.25, 3.25]]


def test_world_cell_round_trip():
    rng = np.random.default_rng(3)
    grid = OccupancyGrid(np.zeros((40, 30), bool), resolution=0.25, origin=(-3.0, 7.5))
    cells = np.column_stack([rng.integers(0, 40, 200), rng.integers(0, 30, 200)])
    centres = grid.cell_to_world(cells)
    assert np.array_equal(grid.world_to_cell(centres), cells)
    # Any point inside the square maps to its cell.
    jitter = rng.uniform(-0.49, 0.49, centres.shape) * grid.resolution
    assert np.array_equal(grid.world_to_cell(centres + jitter), cells)


def test_points_on_cell_edges_belong_to_the_cell_above_right():
    grid = OccupancyGrid(np.zeros((4, 4), bool))
    assert grid.world_to_cell([(1.0, 2.0), (0.0, 0.0), (4.0, 4.0)]).tolist() == [
        [2, 1], [0, 0], [4, 4]]


def test_moving_ai_convention():
    # Scenario cell (x, y) is blocked[y, x], with world centre (x + 0.5, y + 0.5).
    b = np.zeros((4, 6), bool)
    b[3, 5] = True
    grid = OccupancyGrid(b)
    assert grid.world_to_cell((5.5, 3.5)).tolist() == [3, 5]
    row, col = grid.world_to_cell((5.5, 3.5))
    assert (row, col) == (3, 5)
    assert grid.is_free([(3, 5), (3, 4), (-1, 0), (0, 6)]).tolist() == [False, True, False,
                                                                      False]


def test_in_bounds_and_is_free_out_of_range():
    grid = OccupancyGrid(np.array([[0, 1]], bool))
    assert grid.in_bounds([(0, 0), (0, 1), (1, 0), (0, -1)]).tolist() == [True, True, False,
                                                                          False]
    assert grid.is_free([(0, 0), (0, 1), (5, 5)]).tolist() == [True, False, False]


# -- check_point ------------------------------------------------------------------------------


def test_check_point_returns_point_and_cell():
    grid = OccupancyGrid(np.zeros((3, 3), bool), resolution=2.0)
    p, cell = grid.check_point((3.0, 5.5), "start")
    assert p.tolist() == [3.0, 5.5] and cell == (2, 1)


def test_check_point_blocked_names_point_cell_and_shape():
    b = np.zeros((3, 4), bool)
    b[1, 2] = True
    grid = OccupancyGrid(b)
    with pytest.raises(InvalidQueryError) as exc:
        grid.check_point((2.5, 1.25), "goal")
    msg = str(exc.value)
    assert msg.startswith("goal (2.5, 1.25)")
    assert "row 1, col 2" in msg and "(3, 4)" in msg and "blocked" in msg


def test_check_point_outside_names_point_cell_and_shape():
    grid = OccupancyGrid(np.zeros((3, 4), bool))
    with pytest.raises(InvalidQueryError) as exc:
        grid.check_point((-0.5, 7.0), "start")
    msg = str(exc.value)
    assert msg.startswith("start (-0.5, 7)")
    assert "row 7, col -1" in msg and "(3, 4)" in msg and "outside" in msg


@pytest.mark.parametrize("bad", [(1.0,), (math.nan, 1.0), "xy", None, (1, 2, 3)])
def test_check_point_rejects_non_points(bad):
    grid = OccupancyGrid(np.zeros((3, 3), bool))
    with pytest.raises(InvalidQueryError, match=re.escape("start must be a pair")):
        grid.check_point(bad, "start")


# -- inflate ----------------------------------------------------------------------------------


def disk_distance(grid: OccupancyGrid) -> np.ndarray:
    """Brute force: distance from each cell centre to the nearest blocked square or to the
    outside of the grid, in map units."""
    rows, cols = grid.shape
    res = grid.resolution
    centres = grid.cell_to_world(np.argwhere(np.ones(grid.shape, bool)))
    xmin, ymin, xmax, ymax = grid.bounds
    best = np.minimum.reduce([centres[:, 0] - xmin, xmax - centres[:, 0],
                              centres[:, 1] - ymin, ymax - centres[:, 1]])
    for r, c in np.argwhere(grid.blocked):
        x0, y0 = xmin + c * res, ymin + r * res
        dx = np.maximum(np.maximum(x0 - centres[:, 0], centres[:, 0] - (x0 + res)), 0)
        dy = np.maximum(np.maximum(y0 - centres[:, 1], centres[:, 1] - (y0 + res)), 0)
        best = np.minimum(best, np.hypot(dx, dy))
    return best.reshape(rows, cols)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("radius", [0.3, 1.0, 1.6, 2.5])
def test_inflate_never_blocks_a_cell_farther_than_the_radius(seed, radius):
    grid = random_grid(seed, (14, 17), p=0.08, resolution=0.5)
    dist = disk_distance(grid)
    newly = grid.inflate(radius).blocked & ~grid.blocked
    assert (dist[newly] <= radius + 1e-12).all()
    assert (grid.inflate(radius).blocked >= grid.blocked).all()


@pytest.mark.parametrize("radius", [0.8, 1.6])
def test_inflate_matches_a_brute_force_disk(radius):
    # One blocked cell: its diagonal neighbours' centres are 0.71 from its square, the
    # knight's-move ones 1.58.
    b = np.zeros((9, 9), bool)
    b[4, 4] = True
    grid = OccupancyGrid(b)
    expected = grid.blocked | (disk_distance(grid) <= radius)
    assert np.array_equal(grid.inflate(radius).blocked, expected)


@pytest.mark.parametrize("seed", range(6))
def test_inflate_is_the_exact_disk_rule_at_every_radius(seed):
    # Random radii hit the band between the two distance bounds (d - 1/2, d - sqrt(2)/2)
    # that the distance transform alone cannot decide.
    rng = np.random.default_rng(seed)
    grid = random_grid(seed, (23, 31), p=[0.01, 0.03, 0.1, 0.3, 0.02, 0.05][seed],
                       resolution=0.25)
    dist = disk_distance(grid)
    for radius in np.concatenate([rng.uniform(0, 4, 12), [0.25, 0.5, 1.0, 2.75]]):
        expected = grid.blocked | (dist <= radius)
        assert np.array_equal(grid.inflate(radius).blocked, expected), radius


@pytest.mark.parametrize("radius", [12.5, 50, 100, 1e9, 1e300])
def test_inflate_with_a_radius_as_large_as_the_grid_blocks_everything(radius):
    grid = OccupancyGrid(np.zeros((50, 25), bool), resolution=1.0)
    assert grid.inflate(radius).blocked.all()
    # The middle column's centres lie 12.5 from the sides: just below that, one stays free.
    assert grid.inflate(12.49).free.any()


def test_inflate_keeps_placement_and_zero_radius_is_identity():
    grid = random_grid(0, resolution=0.2, origin=(1.0, -2.0))
    assert grid.inflate(0) is grid
    big = grid.inflate(0.3)
    assert (big.resolution, big.origin, big.shape) == (0.2, (1.0, -2.0), grid.shape)


@pytest.mark.parametrize("radius", [-1, math.nan, math.inf, "1"])
def test_inflate_bad_radius(radius):
    with pytest.raises(InvalidOptionError, match="radius"):
        OccupancyGrid(np.zeros((3, 3), bool)).inflate(radius)


# -- components and the grid graph --------------------------------------------------------


RULES = [MovementRule(4, False), MovementRule(8, False), MovementRule(8, True)]


def rule_id(rule: MovementRule) -> str:
    return f"{rule.connectivity}{'-cut' if rule.corner_cutting else ''}"


def allowed_edges(grid: OccupancyGrid, rule: MovementRule) -> set[frozenset]:
    """Every step the shared compiled movement rule allows, as undirected cell pairs."""
    out = set()
    rows, cols = grid.shape
    for r, c in np.argwhere(grid.free):
        for dr, dc, _ in rule.steps():
            if step_allowed(grid.blocked, int(r), int(c), dr, dc, rule.corner_cutting):
                out.add(frozenset({(int(r), int(c)), (int(r + dr), int(c + dc))}))
    return out


# The grids of these tests hold double corners, where two grid rules part ways.
CHECKER = OccupancyGrid(np.array([[0, 1, 0, 0, 0],
                                  [1, 0, 0, 0, 1],
                                  [0, 0, 1, 0, 0]], bool))


@pytest.mark.parametrize("rule", RULES[:2], ids=rule_id)
@pytest.mark.parametrize("seed", range(3))
def test_to_networkx_edges_follow_the_movement_rule(rule, seed):
    grid = random_grid(seed, p=0.35) if seed else CHECKER
    g = grid.to_networkx(connectivity=rule.connectivity, corner_cutting=rule.corner_cutting)
    assert {frozenset(e) for e in g.edges} == allowed_edges(grid, rule)
    assert set(g.nodes) == {tuple(map(int, rc)) for rc in np.argwhere(grid.free)}
    for u, v, w in g.edges(data="weight"):
        diagonal = u[0] != v[0] and u[1] != v[1]
        assert w == pytest.approx(math.sqrt(2) if diagonal else 1.0)
        assert g.nodes[u]["pos"] == tuple(grid.cell_to_world(u))


def test_to_networkx_diagonal_needs_both_orthogonal_neighbours():
    g = CHECKER.to_networkx()
    # (1, 1) -> (0, 0) would pass the blocked (0, 1) and (1, 0); (1, 1) -> (2, 0) passes
    # the free (2, 1) and the blocked (1, 0): no corner cutting forbids both. (0, 2) -> (1, 3)
    # passes two free cells.
    assert not g.has_edge((1, 1), (0, 0)) and not g.has_edge((1, 1), (2, 0))
    assert g.has_edge((0, 2), (1, 3))
    assert g.edges[(1, 1), (1, 2)]["weight"] == 1.0


def test_to_networkx_weights_scale_with_resolution():
    grid = OccupancyGrid(np.zeros((2, 2), bool), resolution=0.5)
    g = grid.to_networkx()
    assert g.edges[(0, 0), (1, 1)]["weight"] == pytest.approx(0.5 * math.sqrt(2))
    assert len(grid.to_networkx(connectivity=4).edges) == 4


def test_to_networkx_corner_cutting_never_passes_two_blocked_cells():
    rule = RULES[2]
    g = CHECKER.to_networkx(connectivity=8, corner_cutting=True)
    assert {frozenset(e) for e in g.edges} == allowed_edges(CHECKER, rule)


@pytest.mark.parametrize("rule", RULES[:2], ids=rule_id)
@pytest.mark.parametrize("seed", range(4))
def test_free_components_match_the_graph(rule, seed):
    grid = random_grid(seed, (12, 12), p=0.4) if seed else CHECKER
    labels, n = grid.free_components(connectivity=rule.connectivity,
                                     corner_cutting=rule.corner_cutting)
    g = grid.to_networkx(connectivity=rule.connectivity, corner_cutting=rule.corner_cutting)
    comps = list(nx.connected_components(g))
    assert n == len(comps)
    assert (labels[grid.blocked] == 0).all()
    for comp in comps:
        assert len({int(labels[rc]) for rc in comp}) == 1
    assert len({int(labels[next(iter(c))]) for c in comps}) == n


def test_free_components_with_corner_cutting():
    _, n = CHECKER.free_components(connectivity=8, corner_cutting=True)
    _, n4 = CHECKER.free_components(connectivity=4)
    assert n == n4


# -- degenerate grids ---------------------------------------------------------------------


def test_empty_grid_does_not_crash():
    grid = OccupancyGrid(np.zeros((0, 0), bool))
    assert grid.shape == (0, 0) and grid.blocked_fraction == 1.0
    assert grid.bounds == (0.0, 0.0, 0.0, 0.0)
    labels, n = grid.free_components()
    assert labels.shape == (0, 0) and n == 0
    assert grid.to_networkx().number_of_nodes() == 0
    assert grid.inflate(1.0).shape == (0, 0)
    assert grid.is_free(np.empty((0, 2), int)).shape == (0,)
    with pytest.raises(InvalidQueryError, match="outside the grid"):
        grid.check_point((0.0, 0.0))
    assert "shape=(0, 0)" in repr(grid)


def test_is_free_takes_integer_cells_and_is_free_point_world_points():
    grid = OccupancyGrid(np.array([[0, 0, 1], [0, 1, 0]], bool), resolution=0.5,
                         origin=(-1.0, 2.0))
    assert grid.is_free((0, 1)) is True and grid.is_free((1, 1)) is False
    assert grid.is_free(np.array([1, 2])) is True
    # Floats were read as indices silently: (2.0, 2.0) is a world point, not a cell.
    for bad in [(2.0, 2.0), np.array([[0.0, 1.0]]), [(0, 1.5)]]:
        with pytest.raises(TypeError, match="is_free_point"):
            grid.is_free(bad)
    # World points: cell (0, 1) spans x in [-0.5, 0), y in [2, 2.5).
    assert grid.is_free_point((-0.25, 2.25)) is True
    assert grid.is_free_point((0.25, 2.75)) is True  # cell (1, 2)
    assert grid.is_free_point((-0.25, 2.75)) is False  # cell (1, 1)
    assert grid.is_free_point([(-0.25, 2.25), (0.25, 2.25), (5.0, 5.0)]).tolist() == [
        True, False, False]


def test_all_blocked_grid_does_not_crash():
    grid = OccupancyGrid(np.ones((3, 4), bool))
    assert grid.blocked_fraction == 1.0
    labels, n = grid.free_components()
    assert n == 0 and not labels.any()
    assert grid.to_networkx().number_of_nodes() == 0
    assert grid.inflate(2.0).blocked.all()
    with pytest.raises(InvalidQueryError, match="blocked"):
        grid.check_point((0.5, 0.5))


def test_one_cell_grid():
    grid = OccupancyGrid(np.zeros((1, 1), bool))
    assert grid.to_networkx().number_of_nodes() == 1
    assert grid.free_components()[1] == 1
    assert grid.inflate(0.5).blocked.all()  # its centre is 0.5 from the outside


def test_repr_mentions_shape_and_fraction():
    text = repr(OccupancyGrid(np.array([[0, 1]], bool), resolution=0.5))
    assert "shape=(1, 2)" in text and "50.0%" in text



def test_block_cells_lists_each_cell_of_the_blocks_once():
    rng = np.random.default_rng(5)
    for rows, cols, k in ((1, 1, 1), (3, 7, 4), (20, 30, 50), (64, 64, 600)):
        changed = rng.integers(0, rows * cols, size=k)
        got = block_cells(changed, rows, cols)
        want = {(r + dr) * cols + c + dc for r, c in (divmod(int(u), cols) for u in changed)
                for dr in (-1, 0, 1) for dc in (-1, 0, 1)
                if 0 <= r + dr < rows and 0 <= c + dc < cols}
        assert len(got) == len(set(got.tolist())) == len(want)
        assert set(got.tolist()) == want
    assert len(block_cells(np.empty(0, np.int64), 5, 5)) == 0
