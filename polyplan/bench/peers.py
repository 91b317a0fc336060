"""Other projects' planners as benchmark peers, behind one small adapter interface.

A suite lists peers next to the toolkit's own planners. Every peer is a :class:`Peer`: it is
built from one space (a :class:`polyplan.PolygonMap` for ``kind == "polygon"``, a
:class:`gridbridge.OccupancyGrid` for ``kind == "grid"``) with its options checked, and
answers ``query(start, goal)`` with world points in a :class:`PeerAnswer`. The libraries come
with the ``bench`` extra (``pip install "polyplan[bench]"``); each is imported only when its
peer is asked for, so a clone without them still imports this module and
:func:`available` says what is missing.

==========================  =======  ==================================================
peer                        kind     what it runs
==========================  =======  ==================================================
``extremitypathfinder``     polygon  its visibility graph (optimal, exact)
``pyvisgraph``              polygon  its visibility graph (optimal, exact)
``w9-pathfinding``          grid     its C++ searches, A* by default (``algorithm=``)
``python-pathfinding``      grid     its pure-Python searches, A* by default
``scipy-dijkstra``          grid     ``scipy.sparse.csgraph.dijkstra``: a whole field
                                     from the goal, then the path down it
``ompl``                    polygon  OMPL's RRT* or PRM, time-limited (not optimal)
==========================  =======  ==================================================

Every path starts at the exact start and ends at the exact goal. The grid peers move like
:class:`gridbridge.MovementRule` (8-connected, diagonal sqrt(2), no corner cutting unless
``corner_cutting=True``) and return the path the toolkit's grid planners return: the exact
start, the centres of the path's cells, the exact goal. The visibility-graph peers take one
free component: a map with several raises :class:`~polyplan.InvalidOptionError`.

Examples
--------
>>> import polyplan
>>> from polyplan.bench.peers import PEERS, available, peer_class
>>> list(PEERS)  # doctest: +NORMALIZE_WHITESPACE
['extremitypathfinder', 'pyvisgraph', 'w9-pathfinding', 'python-pathfinding',
 'scipy-dijkstra', 'ompl']
>>> peer_class("dijkstra")
Traceback (most recent call last):
...
polyplan.errors.InvalidOptionError: unknown peer 'dijkstra'; choose one of ['extremity...]

With the bench extra the exact peers give the visibility graph's lengths; without it
:func:`available` gives a one-line reason instead:

>>> world = polyplan.random_world(20, seed=3)
>>> s, t = world.sample_free(2, seed=1)
>>> reason = available()["extremitypathfinder"]
>>> if reason is None:
...     answer = peer_class("extremitypathfinder")(world).query(s, t)
...     best = polyplan.VisibilityGraph(world).query(s, t).length
...     ok = abs(answer.length - best) <= 1e-9 * best
... else:
...     ok = "\\n" not in reason
>>> ok
True
"""

from __future__ import annotations

import importlib
import math
from typing import Any, ClassVar, NamedTuple

import numpy as np
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from gridbridge.grid import OccupancyGrid
from gridbridge.moves import SQRT2, MovementRule
from polyplan.core import (
    check_choice,
    check_flag,
    check_int,
    check_number,
    check_type,
    option_error,
    path_length,
)
from polyplan.errors import InvalidOptionError, PolyplanError
from polyplan.maps import PolygonMap

__all__ = ["PeerAnswer", "Peer", "PeerUnavailable", "PEERS", "peer_class", "available",
           "ExtremityPathfinderPeer", "PyvisgraphPeer", "W9PathfindingPeer",
           "PythonPathfindingPeer", "ScipyDijkstraPeer", "OmplPeer"]

_INSTALL = 'not installed (pip install "polyplan[bench]")'


class PeerAnswer(NamedTuple):
    """A peer's answer to one query.

    Attributes
    ----------
    path : ndarray of shape (k, 2) or None
        World points from the exact start to the exact goal; None when the peer found no
        path (or, for OMPL, no exact and valid one).
    expansions : int
        The peer's own expansion count where it exposes one, else 0.
    extra : dict or None
        Other counters the peer exposes (OMPL's roadmap vertices, say); None means none.
        A NamedTuple cannot build a fresh dict per instance, and one shared ``{}`` default
        would be one dict for every answer, so read it as ``answer.extra or {}``.
    """

    path: np.ndarray | None
    expansions: int = 0
    extra: dict[str, Any] | None = None

    @property
    def length(self) -> float:
        """The path's length; ``inf`` without a path."""
        return math.inf if self.path is None else path_length(self.path)


class PeerUnavailable(PolyplanError):
    """A peer's library cannot be imported; ``reason`` is the one-line message."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def _first_line(exc: BaseException) -> str:
    lines = str(exc).strip().splitlines()
    return lines[0].strip() if lines else type(exc).__name__


def _import(cls: type[Peer]) -> Any:
    """The module ``cls.module``, or :class:`PeerUnavailable` saying why not."""
    try:
        return importlib.import_module(cls.module)
    except Exception as exc:  # a broken binary fails with more than ImportError
        missing = (isinstance(exc, ModuleNotFoundError) and exc.name is not None
                   and (cls.module == exc.name or cls.module.startswith(exc.name + ".")))
        reason = f"{cls.name}: {_INSTALL if missing else _first_line(exc)}"
        raise PeerUnavailable(reason) from exc


class Peer:
    """Base class of the peers: the checks every peer shares.

    Parameters
    ----------
    space : PolygonMap or OccupancyGrid
        What the peer plans on, as ``kind`` says; building is timed as the build.
    **options
        The peer's options (its class attribute ``defaults`` lists them with their
        defaults); an unknown one raises :class:`~polyplan.InvalidOptionError`.

    Attributes
    ----------
    name : str
        The suite name.
    kind : {"polygon", "grid"}
    module : str
        The module it imports.
    options : dict
        The options in force, defaults included.

    Raises
    ------
    PeerUnavailable
        When ``module`` cannot be imported.
    InvalidOptionError
        For a space of the wrong type, an unknown option or a bad value.
    """

    name: ClassVar[str] = ""
    kind: ClassVar[str] = ""
    module: ClassVar[str] = ""
    #: Option name -> default; the only options ``__init__`` accepts.
    defaults: ClassVar[dict[str, Any]] = {}

    def __init__(self, space: Any, **options: Any) -> None:
        _import(type(self))
        if self.kind == "polygon":
            check_type("space", space, PolygonMap, "a polyplan.PolygonMap",
                       f"the {self.name} peer plans on polygon maps")
        else:
            check_type("space", space, OccupancyGrid, "a gridbridge.OccupancyGrid",
                       f"the {self.name} peer plans on grids; rasterise a polygon map with "
                       "gridbridge.rasterize(pmap, resolution)")
        for key in options:
            if key not in self.defaults:
                allowed = ", ".join(self.defaults) if self.defaults else "none"
                raise InvalidOptionError(f"{self.name}: unknown option {key!r}; the options "
                                         f"are {allowed}")
        self.space = space
        self.options = {**self.defaults, **options}
        self._build(**self.options)

    def __repr__(self) -> str:
        opts = "".join(f", {k}={v!r}" for k, v in self.options.items())
        return f"{type(self).__name__}({self.space!r}{opts})"

    def _build(self, **options: Any) -> None:
        raise NotImplementedError

    def query(self, start: Any, goal: Any) -> PeerAnswer:
        """Plan from world point ``start`` to world point ``goal``.

        Raises
        ------
        InvalidQueryError
            When either point is not in the space's free part (the message names it).
        """
        raise NotImplementedError


# -- polygon peers --------------------------------------------------------------------------

def _one_component(pmap: PolygonMap, peer: str) -> Polygon:
    """The map's only free component, exterior CCW and holes CW."""
    parts = pmap.components
    if len(parts) != 1:
        raise InvalidOptionError(
            f"the {peer} peer needs a map with one free component; map "
            f"{pmap.name or '(unnamed)'} has {len(parts)}; plan on one of them with "
            "PolygonMap.from_free_space(pmap.components[i])")
    return orient(parts[0], 1.0)


def _ring(coords: Any) -> np.ndarray:
    return np.asarray(coords, dtype=float)[:-1]


def _ends(pmap: PolygonMap, start: Any, goal: Any) -> tuple[np.ndarray, np.ndarray]:
    return pmap.check_point(start, "start"), pmap.check_point(goal, "goal")


def _exact_ends(points: Any, s: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``points`` as (k, 2) floats with the exact query points at both ends."""
    pts = np.array(points, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        return np.vstack([s, t])
    pts[0], pts[-1] = s, t
    return pts


class ExtremityPathfinderPeer(Peer):
    """extremitypathfinder's visibility graph of the extremities (reflex corners).

    It takes one boundary (counter-clockwise) and holes (clockwise), as the map's only free
    component gives them; any boundary shape works. No options; ``extra["graph_vertices"]``
    is the size of its prepared graph (it exposes no expansion count).

    Version 2.7.2 sees along an obstacle edge past a vertex where another wall meets it (a
    T-junction, as in the shipped ``office`` and ``maze`` maps), so some of its paths there
    cross a wall. They are returned as it gives them: the harness's validation reports them.
    """

    name = "extremitypathfinder"
    kind = "polygon"
    module = "extremitypathfinder"
    defaults: ClassVar[dict[str, Any]] = {}

    def _build(self) -> None:
        from extremitypathfinder import PolygonEnvironment

        part = _one_component(self.space, self.name)
        self.env = PolygonEnvironment()
        # validate=False: the map's rings are valid already, and the library's own check
        # rejects vertices that touch, which shapely allows in a valid polygon.
        self.env.store(_ring(part.exterior.coords).tolist(),
                       [_ring(r.coords).tolist() for r in part.interiors], validate=False)
        self._vertices = int(self.env.graph.number_of_nodes())

    def query(self, start: Any, goal: Any) -> PeerAnswer:
        s, t = _ends(self.space, start, goal)
        # verify=False: a start on an edge is in the closed free space, which its own
        # inside test would refuse.
        path, length = self.env.find_shortest_path(tuple(s), tuple(t), verify=False)
        extra = {"graph_vertices": self._vertices}
        if length is None or not path:
            return PeerAnswer(None, 0, extra)
        return PeerAnswer(_exact_ends(path, s, t), 0, extra)


def _hull_edges(ring: np.ndarray) -> np.ndarray:
    """Indices ``i`` of the edges ``ring[i] -> ring[i + 1]`` of a CCW ring that lie on its
    convex hull: no vertex of the ring lies strictly to their right."""
    a, d = ring, np.roll(ring, -1, axis=0) - ring
    rel = ring[None, :, :] - a[:, None, :]
    cross = d[:, None, 0] * rel[:, :, 1] - d[:, None, 1] * rel[:, :, 0]
    return np.flatnonzero((cross >= 0).all(axis=1) & (np.hypot(*d.T) > 0))


def _box_walk(e_from: np.ndarray, e_to: np.ndarray, box: tuple[float, ...]) -> list:
    """The corners of ``box`` passed going clockwise along its edge from ``e_from`` to
    ``e_to`` (both on the edge)."""
    x0, y0, x1, y1 = box
    w, h = x1 - x0, y1 - y0
    perimeter = 2 * (w + h)

    def where(p: np.ndarray) -> float:  # distance along the edge, clockwise from (x0, y0)
        x, y = float(p[0]), float(p[1])
        if x == x0:
            return y - y0
        if y == y1:
            return h + (x - x0)
        if x == x1:
            return h + w + (y1 - y)
        return 2 * h + w + (x1 - x)

    corners = [(0.0, (x0, y0)), (h, (x0, y1)), (h + w, (x1, y1)), (2 * h + w, (x1, y0))]
    a = where(e_from)
    span = (where(e_to) - a) % perimeter
    return [c for _, c in sorted(((pos - a) % perimeter, c) for pos, c in corners
                                 if 0 < (pos - a) % perimeter < span)]


def _outside_pieces(ring: np.ndarray, margin: float, peer: str) -> list[np.ndarray]:
    """Two simple polygons that cover a box ``margin`` beyond the ring, minus the ring's
    inside.

    pyvisgraph plans in the unbounded plane among obstacles, and walks along every edge of
    an obstacle, so the outside of a non-convex boundary has to be given as obstacles, and
    as simple polygons (it takes no holes). Two seams split the ring-shaped outside: they
    leave the ring from the midpoints of two edges on its convex hull along their outward
    normals, so they meet neither the ring nor each other, and no vertex lies in the open
    half-plane a seam starts into (a seam end is shared by both pieces, and pyvisgraph tells
    a chord inside an obstacle from one outside it only between vertices of one polygon).
    A path that slips out along a seam must come back along the other: with the margin
    longer than any path inside the map, that is never the shortest.
    """
    hull = _hull_edges(ring)
    if len(hull) < 2:
        raise InvalidOptionError(
            f"the {peer} peer needs a convex boundary, or one with at least two edges on its "
            "convex hull (to close its outside off); this map has fewer")
    n = len(ring)
    nxt = np.roll(ring, -1, axis=0)
    mids = (ring[hull] + nxt[hull]) / 2
    i1 = int(np.argmax(np.hypot(*(nxt[hull] - ring[hull]).T)))
    i2 = int(np.argmax(np.hypot(*(mids - mids[i1]).T)))
    x0, y0 = ring.min(axis=0) - margin
    x1, y1 = ring.max(axis=0) + margin
    box = (float(x0), float(y0), float(x1), float(y1))

    def seam(k: int) -> tuple[np.ndarray, np.ndarray]:
        edge = hull[k]
        d = nxt[edge] - ring[edge]
        normal = np.array([d[1], -d[0]]) / math.hypot(*d)  # the right of a CCW edge: outward
        q = mids[k]
        lam = []
        for axis, (lo, hi) in enumerate(((box[0], box[2]), (box[1], box[3]))):
            if normal[axis] > 0:
                lam.append(((hi - q[axis]) / normal[axis], axis, hi))
            elif normal[axis] < 0:
                lam.append(((lo - q[axis]) / normal[axis], axis, lo))
        step, axis, bound = min(lam)
        e = q + step * normal
        # On the box edge exactly, so the walk along the box finds which edge it is on.
        e[axis] = bound
        e[1 - axis] = min(max(e[1 - axis], box[1 - axis]), box[3 - axis])
        return q, e

    (q1, e1), (q2, e2) = seam(i1), seam(i2)
    a, b = int(hull[i1]), int(hull[i2])

    def chain(i: int, j: int) -> list:  # ring vertices after edge i up to the start of edge j
        out, k = [], (i + 1) % n
        while True:
            out.append(ring[k])
            if k == j:
                return out
            k = (k + 1) % n

    piece1 = [q1, *chain(a, b), q2, e2, *_box_walk(e2, e1, box), e1]
    piece2 = [q2, *chain(b, a), q1, e1, *_box_walk(e1, e2, box), e2]
    return [np.array(p, dtype=float) for p in (piece1, piece2)]


class PyvisgraphPeer(Peer):
    """pyvisgraph's visibility graph, built over every obstacle vertex.

    pyvisgraph plans in the unbounded plane among obstacle polygons. The holes of the map's
    only free component are its obstacles; when the component's outer ring is convex that is
    all (a shortest path between two points of a convex region never leaves it). Otherwise
    the outside of the ring, out to a margin longer than any path in the map, is added as two
    obstacles (see ``_outside_pieces``); a ring with fewer than two edges on its convex hull
    is refused. Its ray casting assumes every coordinate is below its ``INF`` (10000), so a
    map (with that margin) reaching beyond is refused too; its collinearity test rounds at an
    absolute 1e-10, so a map drawn at a tiny scale is beyond it. No options; it exposes no
    expansion count; ``extra["graph_edges"]`` is the size of its visibility graph. Its build
    is pure Python and quadratic or worse in the vertices: slow on big maps.
    """

    name = "pyvisgraph"
    kind = "polygon"
    module = "pyvisgraph"
    defaults: ClassVar[dict[str, Any]] = {}

    def _build(self) -> None:
        import pyvisgraph as vg
        from pyvisgraph.visible_vertices import INF

        part = _one_component(self.space, self.name)
        outer = _ring(part.exterior.coords)
        polygons = [_ring(r.coords) for r in part.interiors]
        if len(_hull_edges(outer)) < len(outer):
            xmin, ymin, xmax, ymax = self.space.bounds
            # Longer than any shortest path in the map: the straight line, plus at most
            # once around every ring it runs into.
            margin = math.hypot(xmax - xmin, ymax - ymin) + part.exterior.length \
                + sum(r.length for r in part.interiors)
            polygons = _outside_pieces(outer, margin, self.name) + polygons
        reach = max(float(p[:, 0].max()) for p in [outer, *polygons])
        if reach >= INF:
            raise InvalidOptionError(
                f"the {self.name} peer needs x coordinates below {INF} (its ray casting ends "
                f"there); this map reaches {reach:g}"
                + ("" if reach == float(outer[:, 0].max()) else
                   " with the obstacles that close off its non-convex boundary"))
        self._vg = vg
        self.graph = vg.VisGraph()
        self.graph.build([[vg.Point(x, y) for x, y in p.tolist()] for p in polygons],
                         status=False)
        self._edges = len(self.graph.visgraph.edges)

    def query(self, start: Any, goal: Any) -> PeerAnswer:
        s, t = _ends(self.space, start, goal)
        extra = {"graph_edges": self._edges}
        try:
            path = self.graph.shortest_path(self._vg.Point(*s), self._vg.Point(*t))
        except KeyError:  # its Dijkstra walks back from a goal it never reached
            return PeerAnswer(None, 0, extra)
        return PeerAnswer(_exact_ends([(p.x, p.y) for p in path], s, t), 0, extra)


# -- grid peers -----------------------------------------------------------------------------

def _rule(connectivity: Any, corner_cutting: Any) -> MovementRule:
    return MovementRule(connectivity=connectivity, corner_cutting=corner_cutting)


def _grid_path(grid: OccupancyGrid, s: np.ndarray, cells: np.ndarray,
               t: np.ndarray) -> np.ndarray:
    """The exact start, the centres of ``cells`` (row, col), the exact goal, as the
    toolkit's grid planners build it (repeated points dropped)."""
    path = np.vstack([s, grid.cell_to_world(np.asarray(cells).reshape(-1, 2)), t])
    keep = np.ones(len(path), bool)
    keep[1:] = np.any(path[1:] != path[:-1], axis=1)
    return path[keep] if keep.sum() >= 2 else np.vstack([s, t])


class W9PathfindingPeer(Peer):
    """w9-pathfinding's C++ searches on the grid.

    Parameters
    ----------
    grid : OccupancyGrid
    algorithm : str, default "astar"
        ``"astar"``, ``"bi_astar"``, ``"dijkstra"``, ``"bi_dijkstra"`` (optimal),
        ``"bfs"``, ``"bi_bfs"`` (fewest steps), ``"dfs"``, ``"gbs"`` (greedy best-first);
        its IDA* is left out: it needs a cost cap per query.
    connectivity : {4, 8}, default 8
    corner_cutting : bool, default False
        As :class:`gridbridge.MovementRule`: diagonal steps cost sqrt(2).

    Notes
    -----
    It exposes no expansion count, so ``expansions`` is 0.
    """

    name = "w9-pathfinding"
    kind = "grid"
    module = "w9_pathfinding"
    defaults: ClassVar[dict[str, Any]] = {"algorithm": "astar", "connectivity": 8,
                                          "corner_cutting": False}
    ALGORITHMS: ClassVar[dict[str, str]] = {
        "astar": "AStar", "bi_astar": "BiAStar", "dijkstra": "Dijkstra",
        "bi_dijkstra": "BiDijkstra", "bfs": "BFS", "bi_bfs": "BiBFS", "dfs": "DFS",
        "gbs": "GBS"}

    def _build(self, algorithm: str, connectivity: int, corner_cutting: bool) -> None:
        from w9_pathfinding import pf
        from w9_pathfinding.envs import DiagonalMovement, Grid

        check_choice("algorithm", algorithm, tuple(self.ALGORITHMS))
        rule = _rule(connectivity, corner_cutting)
        diagonal = (DiagonalMovement.never if rule.connectivity == 4
                    else DiagonalMovement.if_at_most_one_obstacle if rule.corner_cutting
                    else DiagonalMovement.only_when_no_obstacle)
        # Its weights are the cost of entering a cell, -1 for a blocked one; rows are y.
        weights = np.where(self.space.blocked, -1.0, 1.0).tolist()
        self.env = Grid(weights, diagonal_movement=diagonal,
                        diagonal_movement_cost_multiplier=SQRT2)
        self.finder = getattr(pf, self.ALGORITHMS[algorithm])(self.env)

    def query(self, start: Any, goal: Any) -> PeerAnswer:
        grid = self.space
        (s, (sr, sc)), (t, (tr, tc)) = grid.check_point(start, "start"), \
            grid.check_point(goal, "goal")
        nodes = self.finder.find_path((sc, sr), (tc, tr))  # its nodes are (x, y) = (col, row)
        if not nodes:
            return PeerAnswer(None, 0, {})
        cells = np.array([(y, x) for x, y in nodes], dtype=np.int64)
        return PeerAnswer(_grid_path(grid, s, cells, t), 0, {})


class PythonPathfindingPeer(Peer):
    """python-pathfinding's pure-Python searches on the grid (slow on big grids).

    Parameters
    ----------
    grid : OccupancyGrid
    algorithm : str, default "astar"
        ``"astar"``, ``"dijkstra"`` (optimal), ``"bi_astar"``, ``"best_first"``,
        ``"breadth_first"``.
    connectivity : {4, 8}, default 8
    corner_cutting : bool, default False
        As :class:`gridbridge.MovementRule`: diagonal steps cost sqrt(2).

    Notes
    -----
    ``expansions`` is its own count of search iterations (``runs``), one per node taken
    from the open list.
    """

    name = "python-pathfinding"
    kind = "grid"
    module = "pathfinding"
    defaults: ClassVar[dict[str, Any]] = {"algorithm": "astar", "connectivity": 8,
                                          "corner_cutting": False}
    ALGORITHMS: ClassVar[dict[str, tuple[str, str]]] = {
        "astar": ("a_star", "AStarFinder"), "dijkstra": ("dijkstra", "DijkstraFinder"),
        "bi_astar": ("bi_a_star", "BiAStarFinder"), "best_first": ("best_first", "BestFirst"),
        "breadth_first": ("breadth_first", "BreadthFirstFinder")}

    def _build(self, algorithm: str, connectivity: int, corner_cutting: bool) -> None:
        from pathfinding.core.diagonal_movement import DiagonalMovement
        from pathfinding.core.grid import Grid

        check_choice("algorithm", algorithm, tuple(self.ALGORITHMS))
        rule = _rule(connectivity, corner_cutting)
        diagonal = (DiagonalMovement.never if rule.connectivity == 4
                    else DiagonalMovement.if_at_most_one_obstacle if rule.corner_cutting
                    else DiagonalMovement.only_when_no_obstacle)
        module, cls = self.ALGORITHMS[algorithm]
        finder = getattr(importlib.import_module(f"pathfinding.finder.{module}"), cls)
        self.finder = finder(diagonal_movement=diagonal)
        # One grid for every query: its finders reset the nodes' search state themselves
        # (the grid's dirty flag), which costs no more than building it anew.
        self.env = Grid(matrix=np.where(self.space.blocked, 0, 1).tolist())

    def query(self, start: Any, goal: Any) -> PeerAnswer:
        grid = self.space
        (s, (sr, sc)), (t, (tr, tc)) = grid.check_point(start, "start"), \
            grid.check_point(goal, "goal")
        nodes, runs = self.finder.find_path(self.env.node(sc, sr), self.env.node(tc, tr),
                                            self.env)
        if not nodes:
            return PeerAnswer(None, int(runs), {})
        cells = np.array([(n.y, n.x) for n in nodes], dtype=np.int64)
        return PeerAnswer(_grid_path(grid, s, cells, t), int(runs), {})


class ScipyDijkstraPeer(Peer):
    """scipy's Dijkstra (``scipy.sparse.csgraph.dijkstra``) on the grid's graph: the whole
    cost-to-goal field from the goal, then the path down its predecessors: the sparse-graph
    counterpart of a distance transform's field.

    Parameters
    ----------
    grid : OccupancyGrid
    connectivity : {4, 8}, default 8
    corner_cutting : bool, default False
        As :class:`gridbridge.MovementRule`: diagonal steps cost sqrt(2).

    Notes
    -----
    ``expansions`` is the number of cells the field reached.
    """

    name = "scipy-dijkstra"
    kind = "grid"
    module = "scipy.sparse.csgraph"
    defaults: ClassVar[dict[str, Any]] = {"connectivity": 8, "corner_cutting": False}

    def _build(self, connectivity: int, corner_cutting: bool) -> None:
        from scipy.sparse import csr_matrix

        src, dst, cost = _rule(connectivity, corner_cutting).edges(self.space.blocked)
        n = self.space.blocked.size
        # Both directions: csgraph reads a matrix as directed unless told otherwise, and
        # the undirected mode costs a symmetrisation per call.
        self.graph = csr_matrix((np.concatenate([cost, cost]),
                                 (np.concatenate([src, dst]), np.concatenate([dst, src]))),
                                shape=(n, n))

    def query(self, start: Any, goal: Any) -> PeerAnswer:
        from scipy.sparse.csgraph import dijkstra

        grid = self.space
        (s, (sr, sc)), (t, (tr, tc)) = grid.check_point(start, "start"), \
            grid.check_point(goal, "goal")
        cols = grid.blocked.shape[1]
        dist, pred = dijkstra(self.graph, indices=tr * cols + tc, return_predecessors=True)
        reached = int(np.isfinite(dist).sum())
        u = sr * cols + sc
        if not np.isfinite(dist[u]):
            return PeerAnswer(None, reached, {})
        cells = [u]
        while cells[-1] != tr * cols + tc:
            cells.append(int(pred[cells[-1]]))
        flat = np.array(cells, dtype=np.int64)
        return PeerAnswer(_grid_path(grid, s, np.column_stack([flat // cols, flat % cols]), t),
                          reached, {})


# -- OMPL -----------------------------------------------------------------------------------

_MOTION_VALIDATOR: Any = None


def _motion_validator_class(ob: Any) -> type:
    """A MotionValidator whose test is the map's exact segment test (made once, on first
    use: its base class exists only once OMPL is imported)."""
    global _MOTION_VALIDATOR
    if _MOTION_VALIDATOR is None:
        class ExactMotionValidator(ob.MotionValidator):
            def __init__(self, si: Any, pmap: PolygonMap, counts: dict[str, int]) -> None:
                super().__init__(si)
                self.pmap, self.counts = pmap, counts

            def checkMotion(self, a: Any, b: Any) -> bool:  # noqa: N802 (OMPL's name)
                self.counts["motion_checks"] += 1
                return bool(self.pmap.segments_free((a[0], a[1]), (b[0], b[1]))[0])

        _MOTION_VALIDATOR = ExactMotionValidator
    return _MOTION_VALIDATOR


class OmplPeer(Peer):
    """OMPL's sampling-based planners (RRT*, PRM or PRM*) in the map's bounding box.

    Parameters
    ----------
    pmap : PolygonMap
    planner : {"rrtstar", "prm", "prmstar"}, default "rrtstar"
        RRT* starts a new tree for every query; PRM and PRM* keep their roadmap from query to
        query (only the query is cleared), so they are used as the multi-query planners
        they are.
    time_limit : float, default 1.0
        Seconds of ``solve`` per query (> 0). RRT* and PRM* use all of it (they improve
        their solution until then); PRM stops at its first solution.
    simplify : bool, default True
        Run OMPL's path simplifier on a solution.
    seed : int, default 0
        OMPL's seed (``ompl.util.RNG.setSeed(seed + 1)``: it ignores 0), set just before the
        planner is made. Runs are reproducible only as far as a time-limited search is: the
        number of samples depends on the machine's speed.

    Notes
    -----
    The state validity test is :meth:`~polyplan.PolygonMap.contains` and the motion test is
    :meth:`~polyplan.PolygonMap.segments_free` itself (a Python ``MotionValidator``), so no
    edge of a roadmap or tree cuts a corner. Every returned path is still checked segment by
    segment; one that fails (the simplifier's smoothing may test motions another way) is
    returned as no path with ``extra["invalid_segments"]``. A path is returned only when
    OMPL has an exact solution. ``extra`` holds ``vertices`` and ``edges`` of the planner's
    tree or roadmap after the query, ``state_checks`` and ``motion_checks`` (cumulative, as
    the roadmap is) and ``solve_s``, OMPL's own solve time; ``expansions`` is 0. Building
    one lowers OMPL's process-wide log level to warnings (``ompl.util.setLogLevel``).
    """

    name = "ompl"
    kind = "polygon"
    module = "ompl.geometric"
    defaults: ClassVar[dict[str, Any]] = {"planner": "rrtstar", "time_limit": 1.0,
                                          "simplify": True, "seed": 0}

    def _build(self, planner: str, time_limit: float, simplify: bool, seed: int) -> None:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou

        self._planner_name = check_choice("planner", planner, ("rrtstar", "prm", "prmstar"))
        self._time_limit = check_number("time_limit", time_limit, above=0)
        self._simplify = check_flag("simplify", simplify)
        seed = check_int("seed", seed, minimum=0)
        if seed > 2**32 - 2:
            raise option_error("seed", "an integer from 0 to 4294967294", seed)
        self._ob = ob
        pmap = self.space
        xmin, ymin, xmax, ymax = pmap.bounds
        space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, xmin)
        bounds.setLow(1, ymin)
        bounds.setHigh(0, xmax)
        bounds.setHigh(1, ymax)
        space.setBounds(bounds)
        self.si = si = ob.SpaceInformation(space)
        counts = self._counts = {"state_checks": 0, "motion_checks": 0}

        def valid(state: Any) -> bool:
            counts["state_checks"] += 1
            return bool(pmap.contains((state[0], state[1]))[0])

        si.setStateValidityChecker(valid)
        self._validator = _motion_validator_class(ob)(si, pmap, counts)
        si.setMotionValidator(self._validator)
        # Its default level logs every solve and simplification, which would drown a
        # benchmark's output; warnings and errors still show.
        if ou.getLogLevel().value < ou.LogLevel.LOG_WARN.value:
            ou.setLogLevel(ou.LogLevel.LOG_WARN)
        # OMPL logs an error when it is seeded after its first generator exists, yet still
        # seeds the generators made afterwards, which is what this needs.
        level = ou.getLogLevel()
        ou.setLogLevel(ou.LogLevel.LOG_NONE)
        try:
            ou.RNG.setSeed(seed + 1)
        finally:
            ou.setLogLevel(level)
        self.ss = og.SimpleSetup(si)
        self.planner = {"prm": og.PRM, "prmstar": og.PRMstar,
                        "rrtstar": og.RRTstar}[self._planner_name](si)
        self.ss.setPlanner(self.planner)
        self._start, self._goal = si.allocState(), si.allocState()
        self.ss.setStartAndGoalStates(self._start, self._goal)
        self.ss.setup()

    def query(self, start: Any, goal: Any) -> PeerAnswer:
        pmap = self.space
        s, t = _ends(pmap, start, goal)
        if self._planner_name in ("prm", "prmstar"):
            self.planner.clearQuery()
        else:
            self.ss.clear()
        # Solutions of the previous query would otherwise count as this one's.
        self.ss.getProblemDefinition().clearSolutionPaths()
        self._start[0], self._start[1] = float(s[0]), float(s[1])
        self._goal[0], self._goal[1] = float(t[0]), float(t[1])
        self.ss.setStartAndGoalStates(self._start, self._goal)
        self.ss.solve(self._time_limit)
        exact = self.ss.haveExactSolutionPath()
        extra: dict[str, Any] = {"solve_s": float(self.ss.getLastPlanComputationTime())}
        path = None
        if exact:
            if self._simplify:
                self.ss.simplifySolution()
            states = self.ss.getSolutionPath().getStates()
            path = np.array([(st[0], st[1]) for st in states], dtype=float).reshape(-1, 2)
            tol = pmap.tolerance
            if len(path) < 1 or np.hypot(*(path[0] - s)) > tol \
                    or np.hypot(*(path[-1] - t)) > tol:
                extra["invalid_ends"] = 1
                path = None
            else:
                path = _exact_ends(path, s, t)
                bad = ~pmap.segments_free(path[:-1], path[1:])
                if bad.any():
                    extra["invalid_segments"] = int(bad.sum())
                    path = None
        data = self._ob.PlannerData(self.si)
        self.ss.getPlannerData(data)
        extra.update(vertices=int(data.numVertices()), edges=int(data.numEdges()),
                     **self._counts)
        return PeerAnswer(path, 0, extra)


PEERS: dict[str, type[Peer]] = {cls.name: cls for cls in (
    ExtremityPathfinderPeer, PyvisgraphPeer, W9PathfindingPeer, PythonPathfindingPeer,
    ScipyDijkstraPeer, OmplPeer)}
"""Peer name -> class."""


def peer_class(name: str) -> type[Peer]:
    """The class of peer ``name``, once its library imports.

    Raises
    ------
    InvalidOptionError
        For an unknown name; the message lists the known ones.
    PeerUnavailable
        When the peer's module cannot be imported; ``reason`` is one line,
        ``'<name>: not installed (pip install "polyplan[bench]")'`` or the import error's
        first line.

    Examples
    --------
    >>> peer_class("astar")
    Traceback (most recent call last):
    ...
    polyplan.errors.InvalidOptionError: unknown peer 'astar'; choose one of [...]
    """
    try:
        cls = PEERS[name]
    except (KeyError, TypeError):
        raise InvalidOptionError(f"unknown peer {name!r}; choose one of {list(PEERS)}") \
            from None
    _import(cls)
    return cls


def available() -> dict[str, str | None]:
    """Every peer's name -> None when it can be used, else the one-line reason.

    Examples
    --------
    >>> sorted(available()) == sorted(PEERS)
    True
    """
    out: dict[str, str | None] = {}
    for name in PEERS:
        try:
            peer_class(name)
        except PeerUnavailable as exc:
            out[name] = exc.reason
        else:
            out[name] = None
    return out
