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

from polyplan.core import BuildStats, Plan, Status, check_int
from polyplan.kernels.segments import segment_blocked
from polyplan.maps import PolygonMap
from polyplan.meshes.mesh_planner import MeshPlanner
from polyplan.meshes.navmesh import NavMesh
from polyplan.planning import register
from polyplan.roadmaps.goal_field import GoalField

__all__ = ["MeshRefinement"]


@nb.njit(cache=True)
def _refine(sx, sy, cand, pos, D, pred, k, gx, gy, seg, chain):
    """The refined vertex sequence from ``s``: returns ``(first, m, tests)`` where the path is
    ``s``, ``pos[chain[first:m]]``, the goal (the straight segment when ``first == m``, as
    when the start sees the goal); ``m == -1`` when no candidate reaches the goal.

    ``cand`` are the graph nodes at the corners of the start's cell; ``pred`` walks a node's
    shortest path to the goal (id ``k``)."""
    if not segment_blocked(seg, sx, sy, gx, gy):
        return 0, 0, 1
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
        return 0, -1, 1
    m = 0
    u = a
    while u != k and m < chain.shape[0]:
        chain[m] = u
        m += 1
        u = pred[u]
    # Walk on while the start sees the next vertex (the goal after the last one).
    first = 0
    tests = 0
    while first < m:
        if first + 1 < m:
            nx, ny = pos[chain[first + 1], 0], pos[chain[first + 1], 1]
        else:
            nx, ny = gx, gy
        tests += 1
        if segment_blocked(seg, sx, sy, nx, ny):
            break
        first += 1
    return first, m, tests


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
        self.build_stats = BuildStats.since(t0, nodes=vg.arrays.n,
                                            edges=self.field.build_stats.edges,
                                            cells=self.mesh.n_cells)

    def __repr__(self) -> str:
        return f"MeshRefinement({self.pmap!r}) with {self.mesh!r}"

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int) -> Plan:
        # The goal is checked by its field (when it is built; a cached goal is the same
        # floats), and a goal in the start's cell is in sight: only the start is located.
        entry, cached = self.field._field_of(t)
        cs = int(self.mesh.locate(s)[0])
        if cs < 0:
            # In no cell: this raises, and asks the map to say where the start lies.
            self.mesh.locate_ends(s, t, self.pmap)
        extra: dict[str, Any] = {"field_cached": cached, "start_cell": cs, "fallback": False}
        fa = entry.arrays
        vg = self.field._vg
        cand = self._cell_nodes[self._cell_ptr[cs]:self._cell_ptr[cs + 1]]
        # A query's own scratch: the planner never changes but for the fields' cache.
        chain = np.empty(vg.arrays.n + 1, np.int64)
        first, m, tests = _refine(float(s[0]), float(s[1]), cand, vg.arrays.pos, fa.D,
                                  entry.pred, vg.arrays.n, fa.gx, fa.gy,
                                  self.pmap.segment_index.arrays, chain)
        extra["visibility_checks"] = int(tests)
        if m < 0:
            exact = self.field._plan(s, t, budget)
            extra["fallback"] = True
            extra["visibility_checks"] = exact.extra.get("visibility_checks", 0)
            return Plan(exact.status, exact.path, exact.expansions, exact.generated, extra)
        if first == m:
            return Plan.straight(s, t, **extra)
        pts = vg.arrays.pos[chain[first:m]]
        if pts[0, 0] == s[0] and pts[0, 1] == s[1]:
            pts = pts[1:]  # the start is that corner itself
        path = np.concatenate([s.reshape(1, 2), pts, t.reshape(1, 2)])
        return Plan(Status.SOLVED, path, 0, int(len(cand)), extra)
