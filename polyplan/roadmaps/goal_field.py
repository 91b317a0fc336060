"""Precomputed goal fields: many exact shortest paths to one goal, and its shortest-path map.

When many queries share a goal (a robot fleet heading to one dock, a plot of every distance
to a target), the goal-specific part of the visibility-graph search can be done once. A
:class:`GoalField` builds the reduced visibility graph in its constructor; on the first query
to a goal it attaches the goal to the graph and runs Dijkstra from it, which gives the exact
shortest distance ``D(v)`` from every graph node ``v`` to the goal, and the predecessor of each
node on its shortest path. A query from a start ``s`` is then

* the straight segment when ``s`` sees the goal, and otherwise
* ``min |s - v| + D(v)`` over the graph nodes ``v`` that ``s`` is joined to (visible, with the
  line ``s -> v`` tangent at ``v``, as in :class:`~polyplan.VisibilityGraph`), followed by the
  predecessor chain from that ``v`` to the goal.

The minimum is found without testing every node: ``|s - v| + D(v)`` is a lower bound of the
path through ``v`` whether ``v`` is visible or not, so the candidates are taken in increasing
order of it and the first visible one is the answer. A compiled kernel takes them in rounds of
a growing bound, reading only the spatial buckets of nodes that the bound leaves room for, and
tests a candidate first against the few edges that blocked the ones before it (most hidden
candidates hide behind the same obstacle). The candidates, the distances and hence the lengths
are those of the visibility graph's own query, so the answer is the exact optimum.

:func:`shortest_path_map` labels free space by the last vertex a shortest path visits before
the goal, on a raster of sample points, and returns the labelled regions as polygons.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numba as nb
import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from polyplan.core import (
    BuildStats,
    GoalCache,
    Plan,
    Status,
    check_int,
    check_number,
    option_error,
)
from polyplan.core.validation import as_xy
from polyplan.kernels.geometry import tangent_at
from polyplan.kernels.paths import end_path
from polyplan.kernels.segments import (
    SegmentArrays,
    edge_blocks,
    first_blocking_edge,
    segment_blocked,
)
from polyplan.kernels.visibility import visible_from
from polyplan.maps import PolygonMap
from polyplan.planning import PolygonPlanner, register
from polyplan.planning.roadmap import Overlay, distances_from
from polyplan.roadmaps.visibility_graph import VisibilityGraph

__all__ = ["GoalField", "shortest_path_map"]


@nb.njit(cache=True)
def _predecessors(base, extra, D, k):
    """Next id towards the goal (overlay id ``k``) for each of the ``k`` base nodes, -1 when
    unreachable: the neighbour ``u`` that minimises ``D[u] + w(u, v)``, which is ``D[v]``."""
    pred = np.full(k, -1, np.int64)
    for v in range(k):
        if not np.isfinite(D[v]):
            continue
        best = np.inf
        for q in range(base.indptr[v], base.indptr[v + 1]):
            u = base.indices[q]
            c = D[u] + base.weights[q]
            if c < best:
                best = c
                pred[v] = u
        for q in range(extra.indptr[v], extra.indptr[v + 1]):
            u = extra.indices[q]
            c = D[u] + extra.weights[q]
            # Ties go to the goal itself: the straight last leg, as Dijkstra from it would.
            if c <= best:
                best = c
                pred[v] = u
    return pred


@nb.njit(cache=True)
def _last_before_goal(pred, k):
    """For each base node, the last node of its predecessor chain before the goal (id ``k``);
    -1 when unreachable. Chains are walked once each (memoised)."""
    last = np.full(k, -2, np.int64)
    stack = np.empty(k + 1, np.int64)
    for v in range(k):
        if last[v] != -2:
            continue
        m = 0
        u = v
        # D strictly decreases along pred (positive weights), so the walk ends.
        while u >= 0 and u < k and last[u] == -2 and m <= k:
            stack[m] = u
            m += 1
            if pred[u] == k:
                last[u] = u
                m -= 1
                break
            u = pred[u]
        if u < 0 or m > k:
            val = -1
        else:
            val = last[u]
        for j in range(m):
            last[stack[j]] = val
    return last


#: Graph nodes per spatial bucket of a field's candidates (see :func:`_best_node`): fewer
#: make more buckets to scan, more make looser bucket bounds.
_BUCKET_NODES = 8


def _buckets(pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A uniform grid of about ``len(pos) / _BUCKET_NODES`` square-ish buckets over the graph
    nodes: ``(bucket of each node, box (x0, y0, x1, y1) of each bucket's nodes)`` (an empty
    bucket's box is never read)."""
    k = len(pos)
    if k == 0:
        return np.zeros(0, np.int64), np.zeros((1, 4))
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    w, h = max(hi[0] - lo[0], 1e-12), max(hi[1] - lo[1], 1e-12)
    cells = max(1, k // _BUCKET_NODES)
    nx = max(1, min(cells, int(round(math.sqrt(cells * w / h)))))
    ny = max(1, cells // nx)
    ix = np.minimum(((pos[:, 0] - lo[0]) * (nx / w)).astype(np.int64), nx - 1)
    iy = np.minimum(((pos[:, 1] - lo[1]) * (ny / h)).astype(np.int64), ny - 1)
    bucket = iy * nx + ix
    box = np.empty((nx * ny, 4))
    box[:, :2], box[:, 2:] = np.inf, -np.inf
    np.minimum.at(box[:, :2], bucket, pos)
    np.maximum.at(box[:, 2:], bucket, pos)
    return bucket, box


class _FieldArrays(NamedTuple):
    """One goal's field as the query kernel reads it.

    The reachable nodes are grouped by spatial bucket and, within a bucket, listed by
    increasing ``D`` (a candidate's *position* ``q`` is its place in that list), so that a
    query reads the candidates it looks at from a few contiguous rows."""

    gx: float
    gy: float
    node: np.ndarray  # (n, 3) int: node id, end position of its bucket, its bucket's slot
    xyd: np.ndarray  # (n, 3): x, y and D of the candidate at each position
    first: np.ndarray  # (b,): first position of each non-empty bucket, by increasing least D
    box: np.ndarray  # (b, 4): (x0, y0, x1, y1) of the nodes of each bucket, same order
    D: np.ndarray  # (k + 1,): node distances to the goal; D[k] = 0 is the goal itself
    last: np.ndarray  # (k,): last node before the goal on each node's chain, -1 unreachable


@nb.njit(cache=True, inline="always")
def _box_gap(box, b, x, y):
    """The distance from ``(x, y)`` to box ``b``: a lower bound of ``|s - v|`` for each node
    of its bucket."""
    dx = max(box[b, 0] - x, 0.0, x - box[b, 2])
    dy = max(box[b, 1] - y, 0.0, y - box[b, 3])
    return math.sqrt(dx * dx + dy * dy)


#: Blocking edges a query remembers (see :func:`_blocked`): on the cluttered map 4 already
#: answer 89 % of the tests of blocked candidates.
_KNOWN = 8
#: The first bound of a query's candidates, over the straight distance to the goal, and
#: the factor from one bound to the next (see :func:`_best_node`).
_FIRST_BOUND = 1.1
_NEXT_BOUND = 1.25


@nb.njit(cache=True, inline="always")
def _blocked(seg, x, y, vx, vy, known, k):
    """:func:`segment_blocked` for the ``k``-th test of a query from ``(x, y)``, trying first
    the edges that blocked its last tests (``known``, a ring of edge ids, -1 unset):
    candidates hidden behind one obstacle are mostly blocked by one of a few of its edges,
    and testing one edge costs a fraction of walking the segment's grid cells."""
    E = seg.edges
    L = math.hypot(vx - x, vy - y)
    if L > seg.tol:
        for r in range(known.shape[0]):
            e = known[r]
            if e >= 0 and edge_blocks(x, y, vx, vy, L, E[e, 0], E[e, 1], E[e, 2], E[e, 3],
                                       E[e, 4], E[e, 5], seg.tol):
                return True
    e = first_blocking_edge(seg, x, y, vx, vy)
    if e >= 0:
        known[k % known.shape[0]] = e
    return e >= 0


@nb.njit(cache=True)
def _best_node(x, y, gx, gy, node, xyd, first, box, corner, seg, budget):
    """The node ``a`` minimising ``|s - v_a| + D[a]`` among those ``s = (x, y)`` is joined to
    (a field's arrays as :class:`_FieldArrays` names them; ``corner[a]`` holds the two ring
    neighbours of node ``a``'s vertex, ``(px, py, qx, qy)``, for the tangent test).

    ``f = |s - v| + D[v]`` is a lower bound of the path through ``v`` whether ``v`` is
    visible or not, so the first visible candidate (with the line tangent at it) in
    increasing order of ``f`` is the answer. The candidates are taken in rounds: round by
    round the bound ``hi`` grows (from a little over the straight distance to the goal,
    which no path beats) and the candidates with ``lo < f <= hi`` are sorted and tested,
    until one is visible. A round reads only the buckets whose bound (distance to their
    box plus their least ``D``) is at most ``hi``, and in each only the candidates whose
    ``D`` leaves room: the far ones are never looked at, and no heap entry is made.

    Returns ``(a, tests, pops, generated)``: ``pops`` counts the candidates tested,
    ``generated`` those whose ``f`` was measured; ``a`` is -3 when ``s`` sees the goal, -1
    when no candidate is visible and -2 when the budget of ``pops`` ran out first.
    """
    if not segment_blocked(seg, x, y, gx, gy):
        return -3, 1, 0, 0
    nb_ = first.shape[0]
    known = np.full(_KNOWN, -1, np.int64)
    gap = np.empty(nb_)  # distance to each bucket's box, measured once a round reaches it
    seen = 0
    fs = np.empty(node.shape[0])
    qs = np.empty(node.shape[0], np.int64)
    tests = 1
    pops = 0
    generated = 0
    lo = -1.0
    hi = _FIRST_BOUND * math.hypot(gx - x, gy - y)
    while True:
        k = 0
        beyond = np.inf  # the least bound left out of this round
        for j in range(nb_):
            q0 = first[j]
            least = xyd[q0, 2]
            if least > hi:  # and so is every later bucket's: they come by least D
                beyond = min(beyond, least)
                break
            if j == seen:
                gap[j] = _box_gap(box, j, x, y)
                seen += 1
            g = gap[j]
            for q in range(q0, node[q0, 1]):  # the bucket's candidates, by increasing D
                d = xyd[q, 2]
                if g + d > hi:
                    beyond = min(beyond, g + d)
                    break
                dx, dy = xyd[q, 0] - x, xyd[q, 1] - y
                f = math.sqrt(dx * dx + dy * dy) + d
                if f > hi:
                    beyond = min(beyond, f)
                elif f > lo:
                    fs[k] = f
                    qs[k] = q
                    k += 1
        generated += k
        for i in np.argsort(fs[:k], kind="mergesort"):
            q = qs[i]
            a = node[q, 0]
            vx, vy = xyd[q, 0], xyd[q, 1]
            # Cheap, and it rejects about half the candidates; only the rest need a test.
            if not tangent_at(x, y, vx, vy, corner[a, 0], corner[a, 1], corner[a, 2],
                              corner[a, 3], seg.tol):
                continue
            pops += 1
            tests += 1
            if not _blocked(seg, x, y, vx, vy, known, tests):
                return a, tests, pops, generated
            if budget >= 0 and pops >= budget:
                return -2, tests, pops, generated
        if beyond == np.inf:
            return -1, tests, pops, generated
        lo = hi
        hi = max(_NEXT_BOUND * hi, beyond)


@nb.njit(cache=True, inline="always")
def _best_of(x, y, fa, corner, seg, budget):
    return _best_node(x, y, fa.gx, fa.gy, fa.node, fa.xyd, fa.first, fa.box, corner, seg,
                      budget)


@nb.njit(cache=True)
def _answer(x, y, gx, gy, node, xyd, first, box, corner, edges, cells, items, grid, tol, pos,
            pred, budget):
    """A whole query after the checks: ``(a, tests, pops, generated, path, length)`` with
    ``a`` as :func:`_best_node` gives it and the path from ``s`` to the goal ``(gx, gy)``
    (empty unless ``a >= 0`` or ``a == -3``). The arrays come one by one, not in named
    tuples: a call costs a tenth of a microsecond per array, twice that per tuple field."""
    seg = SegmentArrays(edges, cells, items, grid, tol)
    a, tests, pops, generated = _best_node(x, y, gx, gy, node, xyd, first, box, corner, seg,
                                           budget)
    if a == -3:
        path, length = end_path(x, y, pos, pred, pos.shape[0], gx, gy)
    elif a < 0:
        path, length = np.empty((0, 2)), np.inf
    else:
        path, length = end_path(x, y, pos, pred, a, gx, gy)
    return a, tests, pops, generated, path, length


@nb.njit(cache=True)
def _label_points(pts, fa, corner, nodes, seg):
    """Per point (in closed free space): -1 when it sees the goal, else the map vertex index
    of the last vertex before the goal on its shortest path; -2 when unreachable."""
    n = pts.shape[0]
    out = np.empty(n, np.int64)
    for j in range(n):
        a, _, _, _ = _best_of(pts[j, 0], pts[j, 1], fa, corner, seg, -1)
        if a == -3:
            out[j] = -1
        else:
            out[j] = nodes[fa.last[a]] if a >= 0 and fa.last[a] >= 0 else -2
    return out


@nb.njit(cache=True)
def _distances_of_points(pts, fa, corner, pos, seg):
    n = pts.shape[0]
    out = np.empty(n)
    for j in range(n):
        x, y = pts[j, 0], pts[j, 1]
        a, _, _, _ = _best_of(x, y, fa, corner, seg, -1)
        if a == -3:
            out[j] = math.hypot(fa.gx - x, fa.gy - y)
        elif a < 0:
            out[j] = np.inf
        else:
            out[j] = math.hypot(pos[a, 0] - x, pos[a, 1] - y) + fa.D[a]
    return out


@dataclass
class _Field:
    """What one goal costs to precompute, kept in the planner's per-goal cache."""

    goal: np.ndarray  # (2,)
    arrays: _FieldArrays
    pred: np.ndarray  # (k,): next id towards the goal, k = the goal, -1 unreachable
    time_s: float
    #: What _answer takes after the start, bar the budget: gathered once, not per query.
    kernel_args: tuple = ()
    vertex_field: np.ndarray | None = None  # (V,), filled by GoalField.field on demand


@register
class GoalField(PolygonPlanner):
    """Exact shortest paths to a goal from any start, with the goal's distances cached.

    The reduced visibility graph is built once. The first query to a goal runs Dijkstra from
    the goal over it (the goal's *field*) and caches the result; later queries to the same
    goal cost one pass over the graph nodes and a few visibility tests, taken in increasing
    order of the lower bound ``|start - v| + D(v)``.

    Parameters
    ----------
    pmap : PolygonMap
        The map; it is not copied.
    cache_size : int, default 16
        How many goals' fields to keep; the least recently used one is dropped first.

    Attributes
    ----------
    graph : networkx.Graph
        The frozen reduced visibility graph (see :class:`~polyplan.VisibilityGraph`); node
        ``"vertex"`` is the index into ``pmap.vertices``.
    build_stats : BuildStats
        Build time and graph size (the visibility graph's).

    Notes
    -----
    ``query`` never changes the planner except for its per-goal cache. ``max_expansions``
    bounds the candidate nodes tested in one query (``stats.expansions``; ``generated``
    counts those whose bound was measured); the field itself (a full
    Dijkstra, done once per goal) is not charged to it. The stats of a query carry
    ``visibility_checks`` (segment tests made by the query), ``field_cached`` (whether the
    goal's field was cached before the query) and ``field_time_s`` (the field's build time).

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> gf = polyplan.GoalField(pmap)
    >>> vg = polyplan.VisibilityGraph(pmap)
    >>> first = gf.query((2.0, 2.0), (27.0, 17.0))
    >>> again = gf.query((3.0, 18.0), (27.0, 17.0))
    >>> first.stats.extra["field_cached"], again.stats.extra["field_cached"]
    (False, True)
    >>> abs(again.length - vg.query((3.0, 18.0), (27.0, 17.0)).length) < 1e-9
    True
    >>> gf.field((27.0, 17.0)).shape == (len(pmap.vertices),)
    True
    """

    name: ClassVar[str] = "goal_field"
    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = True
    incremental: ClassVar[bool] = False

    def __init__(self, pmap: PolygonMap, *, cache_size: int = 16) -> None:
        super().__init__(pmap)
        self.cache_size = check_int("cache_size", cache_size, minimum=1)
        t0 = time.perf_counter()
        self._vg = VisibilityGraph(pmap, reduced=True)
        self.graph = self._vg.graph
        self._bucket, self._box = _buckets(self._vg.arrays.pos)
        # The ring neighbours of each node's vertex, for the tangent test: one array instead
        # of three (and the node -> vertex table) among the query kernel's arguments.
        rings = pmap.ring_arrays
        at = self._vg.nodes
        self._corner = np.ascontiguousarray(np.hstack(
            [rings.vertices[rings.prev[at]], rings.vertices[rings.nxt[at]]]))
        self._seg = pmap.segment_index.arrays
        for arr in (self._bucket, self._box, self._corner):
            arr.setflags(write=False)
        # Per-goal cache (goal (x, y) -> _Field); the only state a query changes.
        self._fields = GoalCache(self.cache_size)
        vs = self._vg.build_stats
        self.build_stats = BuildStats.since(t0, nodes=vs.nodes, edges=vs.edges,
                                            pairs_tested=vs.extra["pairs_tested"],
                                            cache_size=self.cache_size)

    def __repr__(self) -> str:
        return (f"GoalField({self.pmap!r}) with {self.build_stats.nodes} nodes, "
                f"{len(self._fields)} cached goal(s)")

    # -- the per-goal field ---------------------------------------------------------------

    def _cached(self, goal: Any) -> _Field | None:
        """The cached field of exactly this goal, or None (also for a goal that is not a
        pair of finite numbers, which the caller's check then words)."""
        tp = type(goal)
        # The usual goals, a pair of floats or a checked array, are keys as they are or in
        # one step: the array route of as_xy costs more than the lookup. No key holds a NaN
        # or an infinity, so such a goal finds nothing and goes on to its check.
        if tp is tuple and len(goal) == 2 and type(goal[0]) is float \
                and type(goal[1]) is float:
            return self._fields.get(goal)
        if tp is np.ndarray and goal.shape == (2,) and goal.dtype == np.float64:
            return self._fields.get(tuple(goal.tolist()))
        g = as_xy(goal)
        return None if g is None else self._fields.get(tuple(g.tolist()))

    def _field_of(self, goal: Any, role: str = "goal") -> tuple[_Field, bool]:
        """The field of a goal (built and cached if needed) and whether it was cached."""
        entry = self._cached(goal)
        if entry is not None:
            return entry, True  # validated when it was built; exactly the same floats
        t = self.pmap.check_point(goal, role)
        entry = self._build_field(t)
        self._fields.put((float(t[0]), float(t[1])), entry)
        return entry, False

    def _build_field(self, t: np.ndarray) -> _Field:
        t0 = time.perf_counter()
        vg = self._vg
        base = vg.arrays
        k = base.n
        seen_t, _ = visible_from(float(t[0]), float(t[1]), vg.nodes, self.pmap.ring_arrays,
                                 True, self.pmap.segment_index.arrays)
        overlay = Overlay(base, [t])
        overlay.link(0, seen_t)
        D = distances_from(base, overlay.node(0), overlay=overlay)
        pred = _predecessors(base, overlay.arrays(), D, k)
        last = _last_before_goal(pred, k)
        # The reachable nodes by bucket, then by D; the buckets by their least D.
        bucket = self._bucket
        reach = np.flatnonzero(np.isfinite(D[:k]))
        cand = reach[np.lexsort((D[reach], bucket[reach]))]
        ptr = np.zeros(len(self._box) + 1, np.int64)
        np.cumsum(np.bincount(bucket[cand], minlength=len(self._box)), out=ptr[1:])
        filled = np.flatnonzero(ptr[1:] > ptr[:-1])
        order = filled[np.argsort(D[cand[ptr[filled]]], kind="stable")]
        slot = np.empty(len(self._box), np.int64)
        slot[order] = np.arange(len(order))
        cb = bucket[cand]
        node = np.ascontiguousarray(np.column_stack([cand, ptr[cb + 1], slot[cb]]),
                                    dtype=np.int64)
        xyd = np.ascontiguousarray(np.column_stack([base.pos[cand], D[cand]]))
        first = np.ascontiguousarray(ptr[order])
        box = np.ascontiguousarray(self._box[order])
        for arr in (D, pred, last, node, xyd, first, box):
            arr.setflags(write=False)
        goal = np.array(t, dtype=float)
        goal.setflags(write=False)
        arrays = _FieldArrays(float(t[0]), float(t[1]), node, xyd, first, box, D, last)
        seg = self._seg
        args = (arrays.gx, arrays.gy, node, xyd, first, box, self._corner, seg.edges, seg.start,
                seg.items, seg.grid, seg.tol, base.pos, pred)
        return _Field(goal, arrays, pred, time.perf_counter() - t0, args)

    def _kernel(self, kernel, pts: np.ndarray, entry: _Field, table: np.ndarray) -> np.ndarray:
        return kernel(np.ascontiguousarray(pts, dtype=float).reshape(-1, 2), entry.arrays,
                      self._corner, table, self._seg)

    def field(self, goal: Any) -> np.ndarray:
        """Shortest distance from every map vertex to ``goal`` (cached with the goal).

        Parameters
        ----------
        goal : (x, y)
            A point in the closed free space.

        Returns
        -------
        ndarray of shape (V,)
            Entry ``i`` is the length of the shortest path from ``pmap.vertices[i]`` to the
            goal, ``inf`` where the goal cannot be reached; read-only. For the graph nodes
            it is their Dijkstra distance (or the straight distance when they see the goal);
            the other vertices are answered like query starts.

        Examples
        --------
        >>> import polyplan
        >>> pmap = polyplan.datasets.load("office")
        >>> gf = polyplan.GoalField(pmap)
        >>> d = gf.field((27.0, 17.0))
        >>> bool(np.isfinite(d).all()), bool((d >= 0).all())
        (True, True)
        """
        entry, _ = self._field_of(goal)
        if entry.vertex_field is None:
            out = self._kernel(_distances_of_points, self.pmap.vertices, entry,
                               self._vg.arrays.pos)
            out.setflags(write=False)
            entry.vertex_field = out
        return entry.vertex_field

    def last_vertex(self, start: Any, goal: Any) -> int:
        """Index into ``pmap.vertices`` of the last vertex before ``goal`` on the shortest
        path from ``start``; -1 when ``start`` sees the goal, -2 when it cannot reach it."""
        entry, _ = self._field_of(goal)
        s = self.pmap.check_point(start, "start")
        return int(self._kernel(_label_points, s, entry, self._vg.nodes)[0])

    def labels(self, points: Any, goal: Any) -> np.ndarray:
        """:meth:`last_vertex` of many free points at once (``points`` of shape (N, 2), in
        the closed free space): int array (N,)."""
        entry, _ = self._field_of(goal)
        return self._kernel(_label_points, points, entry, self._vg.nodes)

    # -- queries --------------------------------------------------------------------------

    def _check_ends(self, start: Any, goal: Any) -> tuple[np.ndarray, np.ndarray]:
        s = as_xy(start)
        if s is None or not self._free(*s.tolist()):
            # The message for a bad start, or a point within the map's tolerance.
            s = self.pmap.check_point(start, "start")
        entry = self._cached(goal)
        return s, (entry.goal if entry is not None else self.pmap.check_point(goal, "goal"))

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int) -> Plan:
        # t is the cached goal's own array when _check_ends found it (checked already).
        entry, cached = self._field_of(t)
        sx, sy = s.tolist()
        a, tests, pops, generated, path, length = _answer(sx, sy, *entry.kernel_args, budget)
        extra = {"visibility_checks": tests, "field_cached": cached,
                 "field_time_s": entry.time_s}
        if a == -3:
            return Plan.from_kernel(path, length, 0, 0, extra)
        if a < 0:
            status = Status.BUDGET_EXHAUSTED if a == -2 else Status.NO_PATH
            return Plan(status, None, pops, generated, extra)
        return Plan.from_kernel(path, length, pops, generated, extra)


def shortest_path_map(
    pmap: PolygonMap,
    goal: Any,
    *,
    resolution: float | None = None,
    planner: GoalField | None = None,
) -> list[tuple[int, Polygon | MultiPolygon]]:
    """The shortest-path map of ``goal``, rasterised: free space split by last vertex.

    Every free point's shortest path to the goal ends with a straight leg from some vertex
    (or starts in sight of the goal). The points sharing that last vertex form one region.
    The regions are built from a grid of sample points, one per square cell of side
    ``resolution``: each sample is labelled with its exact last vertex (by the same kernel as
    :meth:`GoalField.query`), runs of equal labels along a row become boxes, and each label's
    boxes are merged and clipped to the free space.

    Parameters
    ----------
    pmap : PolygonMap
    goal : (x, y)
        A point in the closed free space.
    resolution : float, optional
        Side of the sampling cells in map units; default: the larger side of the map's
        bounding box / 128.
    planner : GoalField, optional
        A planner already built on ``pmap`` (its cached field of the goal is reused).

    Returns
    -------
    list of (int, Polygon or MultiPolygon)
        ``(vertex, region)`` pairs sorted by vertex: ``vertex`` indexes ``pmap.vertices``,
        or is ``-1`` for the region that sees the goal directly. Points that cannot reach the
        goal (other free components) belong to no region.

    Notes
    -----
    The true region boundaries are straight segments and hyperbolic arcs (where two
    paths tie); here they are accurate to the resolution only: a cell is wholly given the
    label of its centre, and cells whose centre is not in free space are left out, so slivers
    of free space thinner than a cell along obstacles may be missing. A sample on a tie gets
    the vertex reached first in the bound order.

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> regions = polyplan.shortest_path_map(pmap, (27.0, 17.0), resolution=0.5)
    >>> regions[0][0]
    -1
    >>> covered = sum(r.area for _, r in regions) / pmap.free_space.area
    >>> 0.9 < covered <= 1.0 + 1e-9
    True
    """
    if planner is None:
        planner = GoalField(pmap)
    elif not isinstance(planner, GoalField) or planner.pmap is not pmap:
        raise option_error("planner", "a GoalField built on this pmap, or None", planner)
    xmin, ymin, xmax, ymax = pmap.bounds
    res = check_number("resolution", resolution, above=0, allow_none=True,
                       fix="give the sample spacing in map units")
    if res is None:
        res = max(xmax - xmin, ymax - ymin) / 128.0
    nx = max(1, int(math.ceil((xmax - xmin) / res)))
    ny = max(1, int(math.ceil((ymax - ymin) / res)))
    xs = xmin + (np.arange(nx) + 0.5) * res
    ys = ymin + (np.arange(ny) + 0.5) * res
    X, Y = np.meshgrid(xs, ys)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    labels = np.full(len(pts), -2, np.int64)
    free = pmap.contains(pts)
    labels[free] = planner.labels(pts[free], goal)
    lab = labels.reshape(ny, nx)
    # Runs of one label along each row: far fewer boxes to merge than cells.
    change = np.ones((ny, nx), bool)
    change[:, 1:] = lab[:, 1:] != lab[:, :-1]
    r0, c0 = np.nonzero(change)
    run_lab = lab[r0, c0]
    ends = np.append(c0[1:], nx)
    row_end = np.append(r0[1:] != r0[:-1], True)
    c1 = np.where(row_end, nx, ends)
    keep = run_lab >= -1
    r0, c0, c1, run_lab = r0[keep], c0[keep], c1[keep], run_lab[keep]
    boxes = shapely.box(xmin + c0 * res, ymin + r0 * res, xmin + c1 * res,
                        ymin + (r0 + 1) * res)
    free_space = pmap.free_space
    out = []
    for v in np.unique(run_lab):
        region = shapely.intersection(shapely.union_all(boxes[run_lab == v]), free_space)
        region = _polygonal(region)
        if region is not None:
            out.append((int(v), region))
    return out


def _polygonal(geom: Any) -> Polygon | MultiPolygon | None:
    """The polygonal part of a clipping result (lines and points of contact dropped)."""
    if isinstance(geom, Polygon | MultiPolygon):
        return None if geom.is_empty else geom
    parts = [g for g in getattr(geom, "geoms", []) if isinstance(g, Polygon | MultiPolygon)]
    polys = [p for g in parts for p in (g.geoms if isinstance(g, MultiPolygon) else [g])]
    if not polys:
        return None
    return polys[0] if len(polys) == 1 else MultiPolygon(polys)
