"""The benchmark peers (polyplan.bench.peers): other projects' planners behind one interface.

Each peer's library comes with the bench extra; without it the peer's tests skip, naming the
module. The exact polygon peers must match the visibility graph's lengths, the grid peers
gridbridge's A*, and OMPL must return valid paths no shorter than the optimum.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import gridbridge
import polyplan
from gridbridge.moves import step_allowed
from polyplan.bench import peers
from polyplan.bench.peers import PEERS, Peer, PeerAnswer, PeerUnavailable, available, peer_class
from polyplan.errors import InvalidOptionError, InvalidQueryError
from polyplan.testing import assert_path_valid

QUERIES = 10


def need(name: str) -> type[Peer]:
    """The peer's class, or skip the test when its library is not installed."""
    pytest.importorskip(PEERS[name].module,
                        reason=f"{PEERS[name].module} not installed (the bench extra)")
    return peer_class(name)


@pytest.fixture(scope="module")
def world() -> polyplan.PolygonMap:
    return polyplan.random_world(20, seed=3)


@pytest.fixture(scope="module")
def office() -> polyplan.PolygonMap:
    return polyplan.datasets.load("office")


@pytest.fixture(scope="module")
def u_shape() -> polyplan.PolygonMap:
    """A non-convex boundary: a path that left it would cross the notch at the top."""
    return polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (7, 10), (7, 3), (3, 3), (3, 10),
                                (0, 10)],
                               [[(1, 1), (2, 1), (2, 2)], [(8, 5), (9, 5), (9, 6), (8, 6)]],
                               name="u_shape")


@pytest.fixture(scope="module")
def world_peers(world) -> dict:
    """Peers built on ``world`` once for the module (pyvisgraph's build takes a second)."""
    return {}


def built(cache: dict, name: str, pmap: polyplan.PolygonMap) -> Peer:
    if name not in cache:
        cache[name] = need(name)(pmap)
    return cache[name]


def pairs(pmap: polyplan.PolygonMap, n: int = QUERIES, seed: int = 0) -> list:
    pts = pmap.sample_free(2 * n, seed=seed)
    return list(zip(pts[::2], pts[1::2]))


def check_exact(peer: Peer, pmap: polyplan.PolygonMap, queries: list) -> None:
    vg = polyplan.VisibilityGraph(pmap)
    for s, t in queries:
        answer = peer.query(s, t)
        assert isinstance(answer, PeerAnswer)
        assert_path_valid(pmap, answer.path, s, t)
        assert (answer.path[0] == s).all() and (answer.path[-1] == t).all()
        best = vg.query(s, t).length
        assert math.isclose(answer.length, best, rel_tol=1e-9), (s, t, answer.length, best)


# -- the exact polygon peers ----------------------------------------------------------------

@pytest.mark.parametrize("name", ["extremitypathfinder", "pyvisgraph"])
def test_exact_polygon_peer_matches_visibility_graph(name, world, world_peers):
    check_exact(built(world_peers, name, world), world, pairs(world))


def test_pyvisgraph_on_office(office):
    check_exact(need("pyvisgraph")(office), office, pairs(office, seed=1))


def test_pyvisgraph_closes_off_a_non_convex_boundary(u_shape):
    peer = need("pyvisgraph")(u_shape)
    # Across the notch: pyvisgraph alone would walk straight over its open top.
    check_exact(peer, u_shape, [((1.5, 9.0), (8.5, 9.0)), ((2.9, 9.9), (7.1, 9.9))])
    check_exact(peer, u_shape, pairs(u_shape, seed=2))


def test_pyvisgraph_refuses_a_boundary_it_cannot_close_off():
    cls = need("pyvisgraph")
    angles = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    radius = np.where(np.arange(10) % 2 == 0, 10.0, 4.0)
    star = polyplan.PolygonMap(np.column_stack([radius * np.cos(angles),
                                                radius * np.sin(angles)]))
    with pytest.raises(InvalidOptionError, match="convex hull"):
        cls(star)


def test_extremitypathfinder_on_a_non_convex_boundary(u_shape):
    peer = need("extremitypathfinder")(u_shape)
    check_exact(peer, u_shape, [((1.5, 9.0), (8.5, 9.0))] + pairs(u_shape, seed=2))


@pytest.mark.xfail(strict=True, reason="extremitypathfinder 2.7.2 sees along an obstacle edge "
                   "through a wall that meets it (the office's T-shaped walls); a library bug, "
                   "passed on unchanged for the harness to report")
def test_extremitypathfinder_on_office_t_junction(office):
    peer = need("extremitypathfinder")(office)
    check_exact(peer, office, [((8.5, 11.5), (11.5, 11.5))])


@pytest.mark.parametrize("name", ["extremitypathfinder", "pyvisgraph", "ompl"])
def test_polygon_peer_needs_one_free_component(name):
    cls = need(name)
    two = polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)],
                              [[(4, -1), (6, -1), (6, 11), (4, 11)]])
    assert len(two.components) == 2
    if name == "ompl":  # a sampling planner needs no single component
        cls(two, time_limit=0.05)
        return
    with pytest.raises(InvalidOptionError, match="one free component; map .* has 2"):
        cls(two)


@pytest.mark.parametrize("name", ["extremitypathfinder", "pyvisgraph"])
def test_polygon_peer_checks_query_points(name, world, world_peers):
    peer = built(world_peers, name, world)
    with pytest.raises(InvalidQueryError, match="goal"):
        peer.query(world.sample_free(1, seed=0)[0], (-5.0, 50.0))


# -- OMPL -----------------------------------------------------------------------------------

@pytest.mark.parametrize("planner", ["rrtstar", "prm"])
def test_ompl_paths_are_valid_and_no_shorter_than_the_optimum(planner, world):
    peer = need("ompl")(world, planner=planner, time_limit=0.2, seed=1)
    vg = polyplan.VisibilityGraph(world)
    solved = 0
    for s, t in pairs(world, n=3, seed=4):
        answer = peer.query(s, t)
        extra = answer.extra or {}
        assert extra["vertices"] > 0 and extra["motion_checks"] > 0
        assert "invalid_segments" not in extra and "invalid_ends" not in extra
        if answer.path is None:  # time-limited: a slow machine may find nothing
            continue
        solved += 1
        assert_path_valid(world, answer.path, s, t)
        assert (answer.path[0] == s).all() and (answer.path[-1] == t).all()
        assert answer.length >= vg.query(s, t).length - 1e-9
    assert solved >= 1


def test_ompl_prm_keeps_its_roadmap(office):
    peer = need("ompl")(office, planner="prm", time_limit=0.2, simplify=False)
    sizes = []
    for s, t in pairs(office, n=2, seed=5):
        answer = peer.query(s, t)
        if answer.path is not None:
            assert_path_valid(office, answer.path, s, t)
        sizes.append(answer.extra["vertices"])
    assert sizes[1] >= sizes[0]


@pytest.mark.parametrize("options, match", [
    ({"planner": "rrt"}, "planner must be one of"),
    ({"time_limit": 0}, "time_limit must be a finite number > 0"),
    ({"simplify": "yes"}, "simplify must be True or False"),
    ({"seed": -1}, "seed must be an integer >= 0"),
    ({"seed": 2**32}, "seed must be an integer from 0"),
    ({"resolution": 0.1}, "ompl: unknown option 'resolution'; the options are planner, "
                          "time_limit, simplify, seed"),
])
def test_ompl_options_are_checked(options, match, world):
    cls = need("ompl")
    with pytest.raises(InvalidOptionError, match=match):
        cls(world, **options)


# -- grid peers -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def grid(world) -> gridbridge.OccupancyGrid:
    return gridbridge.rasterize(world, 2.0)


def grid_pairs(world, grid, n: int = QUERIES) -> list:
    pts = world.sample_free(20 * n, seed=6)
    pts = pts[grid.is_free_point(pts)][: 2 * n]
    return list(zip(pts[::2], pts[1::2]))


def check_cell_path(grid, path, s, t, corner_cutting: bool = False) -> None:
    """Exact ends; in between, the centres of free cells, each one allowed step apart."""
    assert (path[0] == s).all() and (path[-1] == t).all()
    cells = grid.world_to_cell(path[1:-1])
    assert np.allclose(grid.cell_to_world(cells), path[1:-1], rtol=0, atol=1e-12)
    assert grid.is_free(cells).all()
    assert (cells[0] == grid.world_to_cell(s)).all() or len(path) == 2
    for (r, c), (r2, c2) in zip(cells[:-1], cells[1:]):
        dr, dc = int(r2 - r), int(c2 - c)
        assert max(abs(dr), abs(dc)) == 1
        assert step_allowed(grid.blocked, int(r), int(c), dr, dc, corner_cutting)


@pytest.mark.parametrize("name, options", [
    ("w9-pathfinding", {}),
    ("w9-pathfinding", {"algorithm": "dijkstra"}),
    ("w9-pathfinding", {"algorithm": "bi_astar"}),
    ("w9-pathfinding", {"corner_cutting": True}),
    ("w9-pathfinding", {"connectivity": 4}),
    ("python-pathfinding", {}),
    ("python-pathfinding", {"corner_cutting": True}),
    ("scipy-dijkstra", {}),
    ("scipy-dijkstra", {"corner_cutting": True}),
    ("scipy-dijkstra", {"connectivity": 4}),
])
def test_grid_peer_matches_gridbridge_astar(name, options, world, grid):
    peer = need(name)(grid, **options)
    rule = {k: v for k, v in options.items() if k != "algorithm"}
    astar = gridbridge.AStar(grid, **rule)
    solved = 0
    for s, t in grid_pairs(world, grid):
        answer, ref = peer.query(s, t), astar.query(s, t)
        assert (answer.path is None) == (ref.status is not polyplan.Status.SOLVED)
        if answer.path is None:
            continue
        solved += 1
        assert math.isclose(answer.length, ref.length, rel_tol=1e-9, abs_tol=1e-9)
        check_cell_path(grid, answer.path, s, t, rule.get("corner_cutting", False))
        if not rule:  # the conservative raster's free cells are free in the map too
            assert_path_valid(world, answer.path, s, t)
    assert solved >= QUERIES // 2
    if name == "python-pathfinding":
        assert answer.expansions > 0


@pytest.mark.parametrize("name", ["w9-pathfinding", "python-pathfinding", "scipy-dijkstra"])
def test_grid_peer_no_path_and_same_cell(name):
    blocked = np.zeros((5, 5), bool)
    blocked[:, 2] = True
    small = gridbridge.OccupancyGrid(blocked, resolution=0.5)
    peer = need(name)(small)
    assert peer.query((0.3, 0.3), (2.3, 2.3)).path is None
    answer = peer.query((0.3, 0.3), (0.4, 0.1))  # one cell: start, its centre, goal
    ref = gridbridge.AStar(small).query((0.3, 0.3), (0.4, 0.1))
    np.testing.assert_array_equal(answer.path, ref.path)


@pytest.mark.parametrize("name", ["w9-pathfinding", "python-pathfinding"])
def test_grid_peer_checks_space_options_and_points(name, world, grid):
    cls = need(name)
    with pytest.raises(InvalidOptionError, match="space must be a gridbridge.OccupancyGrid"):
        cls(world)
    with pytest.raises(InvalidOptionError, match="algorithm must be one of"):
        cls(grid, algorithm="jps")
    with pytest.raises(InvalidOptionError, match="connectivity"):
        cls(grid, connectivity=6)
    with pytest.raises(InvalidOptionError, match=f"{name}: unknown option 'radius'; the "
                                                 "options are algorithm, connectivity, "
                                                 "corner_cutting"):
        cls(grid, radius=1.0)
    blocked_cell = np.argwhere(grid.blocked)[0]
    with pytest.raises(InvalidQueryError, match="start .* blocked cell"):
        cls(grid).query(grid.cell_to_world(blocked_cell), (1.0, 1.0))


# -- the registry ---------------------------------------------------------------------------

def test_unknown_peer_names_it_and_the_known_ones():
    with pytest.raises(InvalidOptionError, match=r"unknown peer 'dijkstar'; choose one of "
                                                 r"\['extremitypathfinder', 'pyvisgraph'"):
        peer_class("dijkstar")


def test_polygon_peer_unknown_option(world):
    cls = need("pyvisgraph")
    with pytest.raises(InvalidOptionError, match="pyvisgraph: unknown option 'workers'; the "
                                                 "options are none"):
        cls(world, workers=2)


class _Missing(Peer):
    name, kind, module = "missing", "polygon", "no_such_module_xyz"


def test_unimportable_peer_is_unavailable_with_a_one_line_reason(monkeypatch):
    monkeypatch.setitem(PEERS, "missing", _Missing)
    with pytest.raises(PeerUnavailable) as info:
        peer_class("missing")
    reason = 'missing: not installed (pip install "polyplan[bench]")'
    assert info.value.reason == str(info.value) == reason
    assert isinstance(info.value, polyplan.PolyplanError)
    assert available()["missing"] == reason
    with pytest.raises(PeerUnavailable):  # built directly, it says the same
        _Missing(polyplan.random_world(0, seed=0))


def test_broken_peer_gives_the_first_line_of_its_error(monkeypatch, tmp_path):
    (tmp_path / "broken_peer_xyz.py").write_text(
        'raise RuntimeError("cannot load libfoo.so\\nsee the log for more")\n')
    monkeypatch.syspath_prepend(str(tmp_path))

    class Broken(Peer):
        name, kind, module = "broken", "grid", "broken_peer_xyz"

    monkeypatch.setitem(PEERS, "broken", Broken)
    with pytest.raises(PeerUnavailable) as info:
        peer_class("broken")
    assert info.value.reason == "broken: cannot load libfoo.so"


def test_available_lists_every_peer():
    status = available()
    assert list(status) == list(PEERS)
    assert set(PEERS) == {"extremitypathfinder", "pyvisgraph", "w9-pathfinding",
                          "python-pathfinding", "scipy-dijkstra", "ompl"}
    for name, reason in status.items():
        assert reason is None or (reason.startswith(f"{name}: ") and "\n" not in reason)
        assert PEERS[name].kind in ("polygon", "grid") and PEERS[name].module


def test_peer_answer_defaults():
    answer = PeerAnswer(None)
    assert answer.expansions == 0 and answer.extra is None and answer.length == math.inf
    assert PeerAnswer(np.array([[0.0, 0.0], [3.0, 4.0]])).length == 5.0
    assert peers.__all__  # the module's public names are declared
