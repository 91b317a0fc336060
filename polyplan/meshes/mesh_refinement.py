"""Navigation-mesh refinement: a fast approximate shortest path from precomputed distances.

Faigl (2010), as the lectures give it next to the exact planners. For a goal, the exact
shortest-path distance ``D(v)`` from every map vertex to it and the next vertex on that path
are computed once (:class:`~polyplan.GoalField`'s field: Dijkstra from the goal over the
visibility graph, cached per goal). A query then

1. locates the start's cell in a convex partition of free space (the navigation mesh);
2. takes as first estimate the best of that cell's corners, ``min |s - v| + D(v)``: the cell
   is convex, so the start sees every one of them without a test;
3. refines the estimate by ray shooting: it walks the vertex sequence from that corner to
   the goal and, while the start sees the next vertex of it, skips the one before; from the
   last vertex it sees, the rest of the sequence is that vertex's own shortest path.

So a query costs one point location, a pass over a few corners and a few segment tests: no
search. The answer is never shorter than the optimum and equal to it whenever the optimal
path's first turn is at a corner of the start's cell or at one the start sees along the
estimated sequence; it can be longer when the best first turn is a corner of another cell
(the ratio is measured in the benchmark suites). A start whose cell has no corner that
points into free space, or whose corners cannot reach the goal, is answered by the exact
field query instead (``stats.extra["fallback"]``); a goal in the start's cell or in sight
gives the straight segment.
"""

from __future__ import annotations

import time
from typing import Any, ClassVar

import numba as nb
import numpy as np

from polyplan.core import BuildStats, Plan, check_int, check_xy
from polyplan.kernels.paths import end_path
from polyplan.kernels.segments import SegmentArrays, segment_blocked
from polyplan.maps import PolygonMap
from polyplan.meshes.mesh_planner import MeshPlanner
from polyplan.meshes.navmesh import NavMesh
from polyplan.meshes.point_location import locate_point
from polyplan.planning import register
from polyplan.roadmaps.goal_field import GoalField

__all__ = ["MeshRefinement"]


@nb.njit(cache=True)
def _refine(sx, sy, cand, pos, D, pred, gx, gy, seg):
    """The refined path from ``s`` to the goal (graph id ``k = len(pos)``, at ``(gx, gy)``):
    returns ``((path, length), tests, straight)``; ``path`` is empty when no candidate
    reaches the goal.

    ``cand`` are the graph nodes at the corners of the start's cell; ``pred`` walks a node's
    shortest path to the goal. The path is ``s``, the nodes from the last one ``s`` sees
    along the best candidate's sequence, the goal (the straight segment when ``s`` sees the
    goal)."""
    k = pos.shape[0]
    if not segment_blocked(seg, sx, sy, gx, gy):
        return end_path(sx, sy, pos, pred, k, gx, gy), 1, True
    best = np.inf
    a = -1
    for i in range(cand.shape[0]):
        c = cand[i]
        if not np.isfinite(D[c]):
            continue
        dx, dy = pos[c, 0] - sx, pos[c, 1] - sy
        f = np.sqrt(dx * dx + dy * dy) + D[c]
        if f < best:
            best = f
            a = c
    if a < 0:
        return (np.empty((0, 2)), np.inf), 1, False
    # Walk on while the start sees the next vertex (the goal after the last one).
    u = a
    tests = 0
    for _ in range(k):
        v = pred[u]
        tests += 1
        if v == k:
            if not segment_blocked(seg, sx, sy, gx, gy):
                u = k
            break
        if segment_blocked(seg, sx, sy, pos[v, 0], pos[v, 1]):
            break
        u = v
    return end_path(sx, sy, pos, pred, u, gx, gy), tests, u == k


@nb.njit(cache=True)
def _answer(sx, sy, x0, y0, inv_w, inv_h, nx, ny, ptr, bcells, vertices, flat, start, tol,
            cell_ptr, cell_nodes, pos, D, pred, gx, gy, edges, cells, items, grid, seg_tol):
    """A whole query after the checks: ``(start cell, path, length, tests, generated)``;
    the cell is -1 when no cell holds the start, the path empty when the exact field must
    answer (see the module). The arguments are the start, the :class:`Locator`'s fields,
    the cells' corner nodes, the goal's field and the :class:`SegmentArrays`' fields, one by
    one: numba reads a tuple's fields at about twice the cost of plain arguments."""
    cs = locate_point(x0, y0, inv_w, inv_h, nx, ny, ptr, bcells, vertices, flat, start, tol,
                      sx, sy)
    if cs < 0:
        return cs, np.empty((0, 2)), np.inf, 0, 0
    seg = SegmentArrays(edges, cells, items, grid, seg_tol)
    cand = cell_nodes[cell_ptr[cs]:cell_ptr[cs + 1]]
    (path, length), tests, straight = _refine(sx, sy, cand, pos, D, pred, gx, gy, seg)
    # The straight segment generates nothing; a refined path came from the corners.
    return cs, path, length, tests, 0 if straight else cand.shape[0]


@register
class MeshRefinement(MeshPlanner):
    """Approximate shortest paths in microseconds from per-goal distances (see the module).

    Parameters
    ----------
    pmap : PolygonMap
    mesh : NavMesh, optional
        A convex partition of ``pmap``'s free space; the default is the merged constrained
        Delaunay triangulation (:meth:`NavMesh.for_planner`).
    cache_size : int, default 16
        How many goals' fields to keep (the cache of its :class:`~polyplan.GoalField`).

    Attributes
    ----------
    mesh : NavMesh
    field : GoalField
        The exact field planner whose per-goal cache it shares: a goal's distances are
        computed once for both.
    build_stats : BuildStats

    Notes
    -----
    The stats of a query carry ``visibility_checks`` (segment tests of the refinement),
    ``field_cached``, ``start_cell`` and ``fallback`` (True when the exact field query
    answered, see the module).

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> mr = polyplan.MeshRefinement(pmap)
    >>> res = mr.query((2.0, 2.0), (27.0, 17.0))
    >>> best = polyplan.VisibilityGraph(pmap).query((2.0, 2.0), (27.0, 17.0))
    >>> res.status, bool(best.length - 1e-9 <= res.length < 1.05 * best.length)
    (<Status.SOLVED: 'solved'>, True)
    """

    name: ClassVar[str] = "mesh_refinement"
    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = True
    incremental: ClassVar[bool] = False
    symmetric: ClassVar[bool] = False  # it refines towards the goal whose field it has

    def __init__(self, pmap: PolygonMap, *, mesh: NavMesh | None = None,
                 cache_size: int = 16) -> None:
        super().__init__(pmap)
        cache_size = check_int("cache_size", cache_size, minimum=1)
        t0 = time.perf_counter()
        self.mesh = NavMesh.for_planner(pmap, mesh)
        self.field = GoalField(pmap, cache_size=cache_size)
        vg = self.field._vg
        # The graph node at each mesh vertex (-1 where the vertex is not a node): mesh and
        # map vertices are matched by their coordinates.
        node_at = {(float(x), float(y)): a for a, (x, y) in
                   enumerate(vg.arrays.pos.tolist())}
        node_of = np.array([node_at.get((float(x), float(y)), -1)
                            for x, y in self.mesh.vertices.tolist()], dtype=np.int64)
        ptr = [0]
        nodes: list[int] = []
        for cell in self.mesh.cells:
            here = node_of[cell]
            nodes.extend(here[here >= 0].tolist())
            ptr.append(len(nodes))
        self._cell_ptr = np.array(ptr, dtype=np.int64)
        self._cell_nodes = np.array(nodes, dtype=np.int64)
        # What the query kernel reads, looked up once: a query is a few microseconds.
        self._locator = self.mesh.locator
        self._pos = vg.arrays.pos
        self._seg = pmap.segment_index.arrays
        self.build_stats = BuildStats.since(t0, nodes=vg.arrays.n,
                                            edges=self.field.build_stats.edges,
                                            cells=self.mesh.n_cells)

    def __repr__(self) -> str:
        return f"MeshRefinement({self.pmap!r}) with {self.mesh!r}"

    def _check_ends(self, start: Any, goal: Any) -> tuple[np.ndarray, np.ndarray]:
        # The start is located (and so checked) by the kernel. A cached goal is its field's
        # own checked array (the same floats); any other goal is checked when its field is
        # built, in _plan.
        s = check_xy(start, "start")
        entry = self.field._cached(goal)
        return s, (entry.goal if entry is not None else check_xy(goal, "goal"))

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int) -> Plan:
        entry, cached = self.field._field_of(t)
        sx, sy = s.tolist()
        gx, gy = t.tolist()
        # A goal in the start's cell is in sight, so only the start is located.
        cs, path, length, tests, generated = _answer(
            sx, sy, *self._locator, self._cell_ptr, self._cell_nodes, self._pos,
            entry.arrays.D, entry.pred, gx, gy, *self._seg)
        if cs < 0:
            # In no cell: this raises, and asks the map to say where the start lies.
            self.mesh.locate_ends(s, t, self.pmap)
        extra: dict[str, Any] = {"field_cached": cached, "start_cell": cs, "fallback": False,
                                 "visibility_checks": tests}
        if len(path) == 0:
            exact = self.field._plan(s, t, budget)
            extra["fallback"] = True
            extra["visibility_checks"] = exact.extra.get("visibility_checks", 0)
            return Plan(exact.status, exact.path, exact.expansions, exact.generated, extra,
                        exact.length)
        return Plan.from_kernel(path, length, 0, generated, extra)
