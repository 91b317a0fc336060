"""Shortest paths that keep a clearance from every obstacle: the tangent graph of corner circles.

Among the paths that stay at least ``c`` away from every obstacle and from the boundary, the
shortest is made of straight segments tangent to circles of radius ``c`` centred at the
corners that point into free space, and of arcs of those circles (the visibility graph of the
obstacles grown by ``c``, with exact arcs instead of the polygons that ``buffer`` would give).
The graph built here has

- one node per tangent point on a corner circle,
- a *tangent edge* for every common tangent of two corner circles (outer tangents, which
  include the edges offset by ``c``, and cross tangents) that keeps distance ``c`` from every
  edge of the map, and
- an *arc edge* between consecutive tangent points of one circle, inside the corner's free
  angular range, whose length is ``c`` times the angle.

Clearance tests are exact distances from segments to the map's edges (a shapely ``STRtree``
``dwithin`` query), not tests on a buffered map, whose chords would cut into the arcs.

Build cost. The candidate tangents are made corner by corner in one compiled pass: a pair of
circles is skipped unless the line of their centres lies within the cone of tangent
directions of both free ranges (widened by the angle ``asin(2c / L)`` between a cross
tangent and that line), the tangents of the pairs left are kept only if they touch both
circles in range and meet no obstacle (the segment index of the map), and only those are
stored. Memory is linear in the tangents kept, not in the pairs; time is quadratic in the
corners with a small constant (about 10 ns per pair): 0.45 s and a 9.5 MB ``tracemalloc`` peak
for the shipped floor plan grown for a 0.2 m robot (3,055 corners), 2.9 s and 25 MB for the
city map (3,972 corners; ``benchmarks/suites/clearance.toml``), where dense all-pairs arrays
took 4.2 GB and more than 23 GB on grown maps of 4,300 and 15,500 corners.

The returned path is a polyline: every arc is replaced by its circumscribed polygon (vertices
at radius ``c / cos(θ/2)``), so the path stays outside every corner circle and keeps the
clearance at every point. ``PlanResult.length`` is the polyline's length; the analytic length
(tangents plus arcs) is ``stats.extra["exact_length"]``.

Start and goal. A query point may itself lie closer than ``c`` to an obstacle (the contract
suite queries at vertices and on edges). The path then leaves it along a straight segment
that stays in free space; that first segment may be closer than ``c`` to obstacles only on
its initial stretch, before its first point of clearance ``c``; the same holds for the last
segment towards the goal. Every other point of the path keeps clearance ``c``. A start or
goal with clearance ``c`` or more gets a path with clearance ``c`` everywhere.

Narrow passages (``narrow="voronoi"``). A passage narrower than ``2 c`` is closed to the
graph above. With ``narrow="block"`` (the default) it stays closed and a query that needs it
gets ``NO_PATH``. With ``narrow="voronoi"`` the query first searches that same graph, so
whenever a path keeps the clearance the answer is exactly the ``"block"`` one; only when that
search finds no path does it search again on a union graph: the tangent graph plus the
*narrow part* of the :class:`~polyplan.VoronoiRoadmap` of the map (built once, on first use,
at its default resolution): its edges whose clearance is below ``c``. Every node of that part
with clearance ``c`` or more (a *junction*, where a passage opens into free ``c``-space) is
joined to the tangent points it sees on corner circles and to the other junctions by
segments that keep the clearance, the same test the tangent graph uses. The clearance
guarantee then cannot hold inside the narrow passages: there the path follows the Voronoi
diagram, the largest clearance available (within about the roadmap's resolution), and
``stats.extra["min_clearance"]`` reports the real minimum; ``stats.extra["voronoi_fallback"]``
says whether the path goes through such a passage. A Voronoi edge is straight between
diagram samples, so where its clearance drops below ``c`` the whole edge belongs to the
narrow part, and the path may come closer than ``c`` on the stretch of that edge before the
passage (always following the diagram, never closer than the passage itself). On the union
graph a query point closer than ``c`` to an obstacle (or with no other link) is also joined
to its nearest Voronoi nodes in plain sight.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import networkx as nx
import numba as nb
import numpy as np
import shapely
from scipy.spatial import cKDTree

from polyplan.core import BuildStats, Plan, Status, check_choice, check_number
from polyplan.kernels.arrays import grown
from polyplan.kernels.segments import segment_blocked
from polyplan.maps import PolygonMap
from polyplan.planning import PolygonPlanner, register
from polyplan.planning.roadmap import Overlay, RoadmapArrays, search
from polyplan.roadmaps.visibility_graph import VisibilityGraph
from polyplan.roadmaps.voronoi_roadmap import VoronoiRoadmap

__all__ = ["ClearancePlanner", "NARROW_POLICIES"]

#: Allowed values of ``narrow``: what happens in passages narrower than twice the clearance.
NARROW_POLICIES = ("block", "voronoi")

# Largest angle one chord of a polygonised arc spans. The circumscribed polygon is longer
# than the arc by about θ²/12 of the arc's length: 2e-4 here.
_ARC_STEP = math.pi / 64

# Angular slack (rad) of the tangent prefilter over the exact range test's 1e-9: it only
# has to be conservative, and a wider cone costs a few more exact tests.
_PREFILTER_SLACK = 1e-6


@nb.njit(cache=True)
def _line_interval(lo, hi, p0, dp, a, b):
    """Narrow [lo, hi] to the t where a <= p0 + t * dp <= b."""
    if dp == 0.0:
        if p0 < a or p0 > b:
            return 1.0, 0.0
        return lo, hi
    t1, t2 = (a - p0) / dp, (b - p0) / dp
    if t1 > t2:
        t1, t2 = t2, t1
    return max(lo, t1), min(hi, t2)


@nb.njit(cache=True)
def _capsule_interval(ax, ay, ux, uy, L, cx, cy, dx, dy, r):
    """The t in [0, L] where a + t u (u a unit vector) is closer than r to segment c-d.

    The capsule around c-d is convex, so the answer is one interval: the hull of the
    intervals cut by its two end disks and its rectangle. Empty when lo >= hi.
    """
    lo, hi = math.inf, -math.inf
    for qx, qy in ((cx, cy), (dx, dy)):
        t0 = (qx - ax) * ux + (qy - ay) * uy
        # The distance from the line as a cross product: |q - a|^2 - t0^2 would cancel.
        h = (qx - ax) * uy - (qy - ay) * ux
        if h * h < r * r:
            half = math.sqrt(r * r - h * h)
            lo, hi = min(lo, t0 - half), max(hi, t0 + half)
    ex, ey = dx - cx, dy - cy
    le = math.hypot(ex, ey)
    if le > 0.0:
        ex, ey = ex / le, ey / le
        s0 = (ax - cx) * ex + (ay - cy) * ey
        w0 = -(ax - cx) * ey + (ay - cy) * ex
        a_, b_ = _line_interval(-math.inf, math.inf, s0, ux * ex + uy * ey, 0.0, le)
        a_, b_ = _line_interval(a_, b_, w0, -ux * ey + uy * ex, -r, r)
        if a_ < b_:
            lo, hi = min(lo, a_), max(hi, b_)
    return max(lo, 0.0), min(hi, L)


@nb.njit(cache=True)
def _links_ok(A, B, head, tail, pair_seg, pair_edge, E, r, tol):
    """Which segments A[i]-B[i] keep distance r from every edge except where allowed.

    Closer than r is allowed only on an initial stretch (``head[i]``) that starts at A and
    on a final stretch (``tail[i]``) that ends at B. ``pair_seg`` (sorted) and ``pair_edge``
    list the edges that come within r of each segment.
    """
    m = A.shape[0]
    ok = np.ones(m, np.bool_)
    q = 0
    npairs = pair_seg.shape[0]
    los = np.empty(E.shape[0])
    his = np.empty(E.shape[0])
    for i in range(m):
        ux, uy = B[i, 0] - A[i, 0], B[i, 1] - A[i, 1]
        L = math.hypot(ux, uy)
        k = 0
        while q < npairs and pair_seg[q] == i:
            if L > 0.0:
                e = pair_edge[q]
                lo, hi = _capsule_interval(A[i, 0], A[i, 1], ux / L, uy / L, L, E[e, 0],
                                           E[e, 1], E[e, 2], E[e, 3], r)
                if hi - lo > tol:
                    los[k] = lo
                    his[k] = hi
                    k += 1
            q += 1
        if k == 0:
            continue
        order = np.argsort(los[:k])
        # Merge the close stretches and accept only one touching A and one touching B.
        cur_lo, cur_hi = los[order[0]], his[order[0]]
        good = True
        for j in range(1, k + 1):
            if j < k and los[order[j]] <= cur_hi + tol:
                cur_hi = max(cur_hi, his[order[j]])
                continue
            # Unless both ends may be close, the far end must be clear: the close stretch
            # is only the way out to free c-space.
            at_head = head[i] and cur_lo <= tol and (tail[i] or cur_hi < L - tol)
            at_tail = tail[i] and cur_hi >= L - tol and (head[i] or cur_lo > tol)
            if not (at_head or at_tail):
                good = False
                break
            if j < k:
                cur_lo, cur_hi = los[order[j]], his[order[j]]
        ok[i] = good
    return ok


@nb.njit(cache=True, inline="always")
def _in_free_range(px, py, cx, cy, a0, ext):
    """Whether point p on the circle centred at c lies in the free angular range that starts
    at ``a0`` and spans ``ext``, with the 1e-9 rad slack of ``ClearancePlanner._in_range``."""
    rel = (math.atan2(py - cy, px - cx) - a0) % (2 * math.pi)
    return rel <= ext + 1e-9 or rel >= 2 * math.pi - 1e-9


@nb.njit(cache=True, inline="always")
def _may_touch(along, L, root, cos_h, sin_h, c2):
    """Prefilter: can a tangent from a circle, leaving at angle <= asin(2c / L) to the line
    of the centres, touch it in its free range? ``along`` = |d . axis| for the axis of the
    range's tangent directions, ``root`` = sqrt(L^2 - 4c^2) (0 when L <= 2c)."""
    if root > 0.0:
        # |e . axis| >= cos(h + m) with sin m = 2c / L, multiplied by L.
        return along >= cos_h * root - sin_h * c2 - 1e-9 * L
    return along >= cos_h * L - 1e-9 * L


@nb.njit(cache=True)
def _tangent_candidates(C, a0, ext, axis, cos_h, sin_h, c, tol, seg):
    """Common tangents of every pair of corner circles (radius c, centres C) that touch both
    circles in their free ranges and meet no obstacle's interior.

    Per pair ``i < j`` (in that order): the two outer tangents, then, when the circles are
    apart (distance > 2c), the two cross tangents, with the arithmetic of the dense
    construction so that the points are the same to the bit. A cheap angular prefilter
    skips most pairs: the tangent directions at circle ``i`` lie within the half-width
    ``h`` (given as ``cos_h``, ``sin_h``) of ``±axis[i]``, and a tangent leaves at most
    asin(2c / L) off the line of the centres. The segment test assumes end points in free
    space; the caller drops the tangents with an end outside it, so the order does not
    matter. Returns ``(kind, ci, cj, pa, pb, tested)``: kind 0/1 outer tangents on the
    left/right of i -> j, 2/3 cross tangents, and the number of tangents that were in range
    (each got a segment test).
    """
    n = C.shape[0]
    cap = 4 * n + 16
    kind = np.empty(cap, np.int64)
    ci = np.empty(cap, np.int64)
    cj = np.empty(cap, np.int64)
    pa = np.empty((cap, 2))
    pb = np.empty((cap, 2))
    m = 0
    tested = 0
    c2 = 2 * c
    cand = np.empty((4, 4))
    for i in range(n):
        xi, yi = C[i, 0], C[i, 1]
        ax, ay, ch, sh = axis[i, 0], axis[i, 1], cos_h[i], sin_h[i]
        for j in range(i + 1, n):
            dx, dy = C[j, 0] - xi, C[j, 1] - yi
            # The prefilter runs on every pair: plain square roots, not hypot, whose care
            # for overflow costs more than the whole test.
            L2 = dx * dx + dy * dy
            Lq = math.sqrt(L2)
            root = math.sqrt(L2 - c2 * c2) if Lq > c2 else 0.0
            if not _may_touch(abs(dx * ax + dy * ay), Lq, root, ch, sh, c2):
                continue
            if not _may_touch(abs(dx * axis[j, 0] + dy * axis[j, 1]), Lq, root, cos_h[j],
                              sin_h[j], c2):
                continue
            L = math.hypot(dx, dy)
            if not L > 2 * tol:
                continue
            ex, ey = dx / L, dy / L
            nx_, ny_ = -ey, ex
            k = 0
            for side in (1.0, -1.0):
                # Outer tangents: the centres on one side (includes the edges offset by c).
                sc = side * c
                cand[k, 0] = xi + sc * nx_
                cand[k, 1] = yi + sc * ny_
                cand[k, 2] = C[j, 0] + sc * nx_
                cand[k, 3] = C[j, 1] + sc * ny_
                k += 1
            if L > c2:
                cosb = c2 / L
                sinb = math.sqrt(max(1 - cosb * cosb, 0.0))
                for side in (1.0, -1.0):
                    # Cross tangents pass between the circles, through the centres' midpoint.
                    ss = side * sinb
                    wx = cosb * ex + ss * nx_
                    wy = cosb * ey + ss * ny_
                    cand[k, 0] = xi + c * wx
                    cand[k, 1] = yi + c * wy
                    cand[k, 2] = C[j, 0] - c * wx
                    cand[k, 3] = C[j, 1] - c * wy
                    k += 1
            for q in range(k):
                if not _in_free_range(cand[q, 0], cand[q, 1], xi, yi, a0[i], ext[i]):
                    continue
                if not _in_free_range(cand[q, 2], cand[q, 3], C[j, 0], C[j, 1], a0[j],
                                      ext[j]):
                    continue
                tested += 1
                if segment_blocked(seg, cand[q, 0], cand[q, 1], cand[q, 2], cand[q, 3]):
                    continue
                if m == cap:
                    cap *= 2
                    kind = grown(kind, cap, m)
                    ci = grown(ci, cap, m)
                    cj = grown(cj, cap, m)
                    pa = grown(pa, cap, m)
                    pb = grown(pb, cap, m)
                kind[m] = q
                ci[m] = i
                cj[m] = j
                pa[m, 0] = cand[q, 0]
                pa[m, 1] = cand[q, 1]
                pb[m, 0] = cand[q, 2]
                pb[m, 1] = cand[q, 3]
                m += 1
    return kind[:m], ci[:m], cj[:m], pa[:m], pb[:m], tested


@dataclass(frozen=True)
class _Graph:
    """A search graph: nodes on corner circles first (in (circle, angle) order), then free
    nodes (Voronoi nodes of the narrow fallback), with ``node_circle`` = -1."""

    pos: np.ndarray
    node_circle: np.ndarray
    node_rel: np.ndarray
    circle_ptr: np.ndarray
    n_circ: int
    arrays: RoadmapArrays
    edges: np.ndarray
    weights: np.ndarray
    n_links: int
    n_arcs: int
    idmap: np.ndarray
    #: Free nodes that keep the clearance and end a narrow Voronoi edge (graph ids).
    junctions: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    #: KD tree over the free nodes (``None`` when there are none).
    kd: Any = None


@register
class ClearancePlanner(PolygonPlanner):
    """Shortest paths that keep a clearance from obstacles, with exact circular arcs.

    Parameters
    ----------
    pmap : PolygonMap
        The map; it is not copied.
    clearance : float, optional
        Distance to keep from every obstacle and from the boundary, in map units, >= 0.
        Default: 1 % of the larger side of the map's bounding box. 0 gives the visibility
        graph's paths.
    narrow : {"block", "voronoi"}, default "block"
        What happens to passages narrower than ``2 * clearance``: ``"block"`` closes them;
        ``"voronoi"`` lets a query that has no clearance-keeping path go through them along
        the Voronoi diagram (maximum clearance available, below ``clearance``: see the
        module docstring; ``stats.extra["min_clearance"]`` reports the real minimum).

    Attributes
    ----------
    clearance : float
    graph : networkx.Graph
        Frozen roadmap of tangent points: node ``"pos"``, ``"corner"`` (index into
        ``pmap.vertices`` of the circle's centre); edge ``"weight"`` = chord length (the
        roadmap convention), ``"length"`` = exact length, ``"arc"`` = whether it is an arc.
    build_stats : BuildStats
        Build time, graph size, ``tangents_tested``, ``arcs``.
    voronoi : VoronoiRoadmap or None
        With ``narrow="voronoi"``: the roadmap of the fallback, built with the planner.

    Notes
    -----
    See the module docstring for the graph and for the rule at start and goal points that
    lie closer than ``clearance`` to an obstacle. A query returns the polyline, or
    ``NO_PATH`` when no path keeps the clearance (with ``narrow="voronoi"``: when none
    exists even through narrow passages); ``max_expansions`` bounds each A* search (the
    ``narrow="voronoi"`` fallback runs a second one). ``stats.extra`` holds
    ``exact_length`` (tangents plus exact arcs, plus the Voronoi edges of a fallback path),
    ``min_clearance`` (distance of the returned polyline to the obstacles), ``clearance``
    and, with ``narrow="voronoi"``, ``voronoi_fallback`` (whether the path goes through a
    narrow passage; then ``min_clearance`` may be below ``clearance``).

    Examples
    --------
    >>> import polyplan
    >>> office = polyplan.datasets.load("office")
    >>> cp = polyplan.ClearancePlanner(office, clearance=0.3)
    >>> res = cp.query((2.0, 2.0), (27.0, 17.0))
    >>> res.status, res.stats.extra["min_clearance"] >= 0.3 - 1e-9
    (<Status.SOLVED: 'solved'>, True)
    >>> vg = polyplan.VisibilityGraph(office).query((2.0, 2.0), (27.0, 17.0))
    >>> vg.length < res.stats.extra["exact_length"] <= res.length
    True
    """

    name: ClassVar[str] = "clearance"
    optimal: ClassVar[bool] = False
    # A goal in sight is not reached by the straight segment when that segment passes too
    # close to an obstacle, so the any-angle promise of the contract does not hold.
    any_angle: ClassVar[bool] = False
    incremental: ClassVar[bool] = False

    def __init__(self, pmap: PolygonMap, *, clearance: float | None = None,
                 narrow: str = "block") -> None:
        super().__init__(pmap)
        self.narrow = check_choice("narrow", narrow, NARROW_POLICIES)
        c = check_number("clearance", clearance, minimum=0, allow_none=True,
                         fix="give the distance to keep from obstacles in map units")
        t0 = time.perf_counter()
        xmin, ymin, xmax, ymax = pmap.bounds
        self.clearance = 0.01 * max(xmax - xmin, ymax - ymin) if c is None else c
        self.voronoi = None
        self._union_graph: _Graph | None = None
        c = self.clearance
        # Tangent segments touch their circles at distance exactly c: the slack covers the
        # rounding of the tangent construction, relative to the map's coordinates.
        self._tol = 1e-9 * c + 1e-13 * max(xmax - xmin, ymax - ymin, 1.0)
        if c == 0:
            self._vg = VisibilityGraph(pmap)
            self.graph = self._vg.graph
            vs = self._vg.build_stats
            self.build_stats = BuildStats(time.perf_counter() - t0, vs.nodes, vs.edges,
                                          {"clearance": 0.0, **vs.extra})
            return
        self._vg = None
        V = pmap.vertices
        nxt, prv = pmap.vertex_next, pmap.vertex_prev
        self._E = np.ascontiguousarray(np.column_stack([V, V[nxt]]))
        self._tree = shapely.STRtree(shapely.linestrings(
            np.stack([V, V[nxt]], axis=1)))
        corners = np.flatnonzero(pmap.convex)
        self._corners = corners
        self._centres = np.ascontiguousarray(V[corners])
        d1 = V[corners] - V[prv[corners]]
        d2 = V[nxt[corners]] - V[corners]
        # Free space lies left of each edge: the corner's free angular range runs
        # counter-clockwise from the left normal of the next edge to that of the previous.
        a_next = np.arctan2(d2[:, 0], -d2[:, 1])
        a_prev = np.arctan2(d1[:, 0], -d1[:, 1])
        self._a0 = a_next
        self._ext = np.mod(a_prev - a_next, 2 * np.pi)
        tangents, tested = self._tangents()
        self._build_graph(tangents)
        if self.narrow == "voronoi":
            self._union_graph = self._union()
        self.build_stats = BuildStats.since(t0, nodes=len(self._pos),
                                            edges=self._arrays.indices.size // 2, clearance=c,
                                            tangents_tested=tested, arcs=self._n_arcs)

    def __repr__(self) -> str:
        return (f"ClearancePlanner({self.pmap!r}, clearance={self.clearance:g}) with "
                f"{self.build_stats.nodes} nodes, {self.build_stats.edges} edges")

    # -- geometry helpers ---------------------------------------------------------------

    def _rel_angle(self, circle: np.ndarray, pts: np.ndarray) -> np.ndarray:
        """Angle of points on corner circles, counter-clockwise from the free range's start."""
        d = pts - self._centres[circle]
        return np.mod(np.arctan2(d[:, 1], d[:, 0]) - self._a0[circle], 2 * np.pi)

    def _range_angle(self, circle: np.ndarray, pts: np.ndarray) -> np.ndarray:
        """:meth:`_rel_angle` of points in the free range, rounding snapped into [0, ext]."""
        rel = self._rel_angle(circle, pts)
        rel[rel > np.pi + self._ext[circle] / 2] = 0.0  # a hair before the range's start
        return np.minimum(rel, self._ext[circle])

    def _in_range(self, circle: np.ndarray, rel: np.ndarray) -> np.ndarray:
        eps = 1e-9
        return (rel <= self._ext[circle] + eps) | (rel >= 2 * np.pi - eps)

    def _clear(self, a: np.ndarray, b: np.ndarray, *, head=None, tail=None) -> np.ndarray:
        """Which segments a[i]-b[i] keep the clearance (see :func:`_links_ok` for head/tail)."""
        m = len(a)
        if m == 0:
            return np.zeros(0, bool)
        r = self.clearance - self._tol
        lines = shapely.linestrings(np.stack([a, b], axis=1))
        # GEOS finds nothing near a zero-length line string, so those are tested as points.
        dot = np.all(a == b, axis=1)
        lines[dot] = shapely.points(a[dot])
        seg, edge = self._tree.query(lines, predicate="dwithin", distance=r)
        if head is None and tail is None:
            ok = np.ones(m, bool)
            ok[seg] = False
            return ok
        order = np.argsort(seg, kind="stable")
        head = np.zeros(m, bool) if head is None else np.broadcast_to(head, m).copy()
        tail = np.zeros(m, bool) if tail is None else np.broadcast_to(tail, m).copy()
        return _links_ok(np.ascontiguousarray(a, dtype=float),
                         np.ascontiguousarray(b, dtype=float), head, tail,
                         seg[order].astype(np.int64), edge[order].astype(np.int64), self._E,
                         r, self._tol)

    def _arc_points(self, circle: int, rel_a: float, rel_b: float) -> np.ndarray:
        """The circumscribed polyline of the arc from rel_a to rel_b, end points included."""
        ctr, c = self._centres[circle], self.clearance
        delta = rel_b - rel_a
        k = max(1, math.ceil(abs(delta) / _ARC_STEP - 1e-9))
        step = delta / k
        ang = self._a0[circle] + np.array(
            [rel_a, *(rel_a + step * (np.arange(k) + 0.5)), rel_b])
        rad = np.full(k + 2, c)
        rad[1:-1] = c / math.cos(step / 2)
        return ctr + np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])

    def _arcs_clear(self, circle: np.ndarray, rel_a: np.ndarray, rel_b: np.ndarray) -> np.ndarray:
        polys = [self._arc_points(int(i), float(x), float(y))
                 for i, x, y in zip(circle, rel_a, rel_b)]
        if not polys:
            return np.zeros(0, bool)
        owner = np.concatenate([np.full(len(p) - 1, j) for j, p in enumerate(polys)])
        a = np.concatenate([p[:-1] for p in polys])
        b = np.concatenate([p[1:] for p in polys])
        ok_piece = self._clear(a, b)
        ok = np.ones(len(polys), bool)
        ok[owner[~ok_piece]] = False
        return ok

    # -- build --------------------------------------------------------------------------

    def _tangents(self) -> tuple[tuple[np.ndarray, ...], int]:
        """Clear common tangents of pairs of corner circles: (circle, point) at both ends.

        The compiled pass (:func:`_tangent_candidates`) keeps only the tangents that touch
        both circles in their free ranges and meet no obstacle's interior, so memory grows
        with those, not with the number of pairs; the exact clearance test then runs on them.
        """
        seg = self.pmap.segment_index.arrays
        # Tangent directions at a circle are its free range turned by a right angle; the
        # slack on the half-width keeps the prefilter wider than the exact range test.
        mid = self._a0 + self._ext / 2
        axis = np.ascontiguousarray(np.column_stack([-np.sin(mid), np.cos(mid)]))
        half = np.minimum(self._ext / 2 + _PREFILTER_SLACK, np.pi / 2)
        kind, ci, cj, pa, pb, tested = _tangent_candidates(
            self._centres, self._a0, self._ext, axis, np.cos(half), np.sin(half),
            float(self.clearance), float(self._tol), seg)
        # The kernel emits pair by pair; the graph numbers its nodes in the order of the
        # dense construction (all outer tangents on one side, then the other, then the
        # cross tangents), and a stable sort by kind restores it.
        order = np.argsort(kind, kind="stable")
        ci, cj, pa, pb = ci[order], cj[order], pa[order], pb[order]
        # A tangent that leaves free space cannot keep the clearance; the exact distance
        # query (GEOS, far slower per segment) only sees the ones that stay free.
        ok = self.pmap.contains(pa) & self.pmap.contains(pb)
        ok[ok] = self._clear(pa[ok], pb[ok])
        return (ci[ok], cj[ok], pa[ok], pb[ok]), int(tested)

    def _build_graph(self, tangents) -> None:
        ci, cj, pa, pb = tangents
        m = len(ci)
        # The ends of each free range (on the edges offset by c) are nodes too: a query point
        # on an edge reaches free c-space through them when no tangent from it is clear.
        nc = len(self._centres)
        ends = np.concatenate([self._a0, self._a0 + self._ext])
        end_circle = np.concatenate([np.arange(nc), np.arange(nc)])
        end_pts = self._centres[end_circle] + self.clearance * np.column_stack(
            [np.cos(ends), np.sin(ends)])
        # A node must itself be clear, or a path could pass through it closer than c.
        hit, _ = self._tree.query(shapely.points(end_pts), predicate="dwithin",
                                  distance=self.clearance - self._tol)
        clear = np.ones(len(end_pts), bool)
        clear[hit] = False
        clear[clear] = self.pmap.contains(end_pts[clear])
        circle = np.concatenate([ci, cj, end_circle[clear]]).astype(np.int64)
        pts = np.concatenate([pa, pb, end_pts[clear]])
        pairs = np.column_stack([np.arange(m), m + np.arange(m)])
        # Kept for the union with the Voronoi roadmap (narrow="voronoi").
        self._raw = (circle, pts, pairs)
        g = self._assemble(circle, pts, np.empty((0, 2)), pairs)
        self._g = g
        self._node_circle, self._node_rel = g.node_circle, g.node_rel
        self._pos, self._circle_ptr, self._arrays = g.pos, g.circle_ptr, g.arrays
        self._pos.setflags(write=False)
        self._n_arcs = g.n_arcs
        edges, weights = g.edges, g.weights
        graph = nx.Graph()
        for k, (x, y) in enumerate(self._pos.tolist()):
            graph.add_node(k, pos=(x, y), corner=int(self._corners[self._node_circle[k]]))
        chord = np.hypot(*(self._pos[edges[:, 0]] - self._pos[edges[:, 1]]).T)
        for k, ((u, v), w, ch) in enumerate(zip(edges.tolist(), weights.tolist(),
                                                chord.tolist())):
            graph.add_edge(u, v, weight=ch, length=w, arc=k >= g.n_links)
        self.graph = nx.freeze(graph)

    def _assemble(self, circle: np.ndarray, pts: np.ndarray, free_pos: np.ndarray,
                  pairs: np.ndarray) -> _Graph:
        """Search graph of points on corner circles (merged per (circle, angle)), free
        nodes, straight links ``pairs`` (indices into ``pts`` then ``free_pos``) and the
        clear arcs between neighbouring points of each circle."""
        rel = self._range_angle(circle, pts)
        # One node per distinct (circle, angle): offset edges of collinear corners share them.
        order = np.lexsort((rel, circle))
        same = np.zeros(len(order), bool)
        same[1:] = (circle[order][1:] == circle[order][:-1]) & \
            (np.diff(rel[order]) <= 1e-12)
        node_of_sorted = np.cumsum(~same) - 1
        node = np.empty(len(order), np.int64)
        node[order] = node_of_sorted
        first = order[~same]
        node_circle = circle[first]
        node_rel = rel[first]
        ang = self._a0[node_circle] + node_rel
        on_circle = self._centres[node_circle] + self.clearance * np.column_stack(
            [np.cos(ang), np.sin(ang)])
        n_circ = len(first)
        idmap = np.concatenate([node, n_circ + np.arange(len(free_pos))]).astype(np.int64)
        pos = np.concatenate([on_circle, np.asarray(free_pos, float).reshape(-1, 2)])
        links = idmap[np.asarray(pairs, np.int64).reshape(-1, 2)]
        links = links[links[:, 0] != links[:, 1]]
        link_w = np.hypot(*(pos[links[:, 0]] - pos[links[:, 1]]).T)
        # Nodes are numbered in (circle, angle) order, so arc candidates are neighbours.
        circle_ptr = np.searchsorted(node_circle, np.arange(len(self._centres) + 1))
        a_ids = np.flatnonzero(node_circle[1:] == node_circle[:-1])
        arc_ok = self._arcs_clear(node_circle[a_ids], node_rel[a_ids], node_rel[a_ids + 1])
        a_ids = a_ids[arc_ok]
        arc_edges = np.column_stack([a_ids, a_ids + 1])
        arc_w = self.clearance * (node_rel[a_ids + 1] - node_rel[a_ids])
        edges = np.concatenate([links, arc_edges]).astype(np.int64)
        weights = np.concatenate([link_w, arc_w])
        n_free = len(free_pos)
        return _Graph(
            pos=pos,
            node_circle=np.concatenate([node_circle, np.full(n_free, -1)]).astype(np.int64),
            node_rel=np.concatenate([node_rel, np.zeros(n_free)]),
            circle_ptr=circle_ptr, n_circ=n_circ,
            arrays=RoadmapArrays.from_edges(pos, edges, weights),
            edges=edges, weights=weights, n_links=len(links), n_arcs=len(a_ids),
            idmap=idmap,
        )

    # -- query --------------------------------------------------------------------------

    def _point_tangents(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tangent points from p to every corner circle it lies outside of, in range."""
        C, c = self._centres, self.clearance
        d = C - p
        D = np.hypot(d[:, 0], d[:, 1])
        out = D > c * (1 + 1e-12)
        idx = np.flatnonzero(out)
        # Seen from the centre, the tangent points lie acos(c / D) either side of p.
        back = np.arctan2(-d[idx, 1], -d[idx, 0])
        beta = np.arccos(c / D[idx])
        circ = np.concatenate([idx, idx])
        ang = np.concatenate([back + beta, back - beta])
        pts = C[circ] + c * np.column_stack([np.cos(ang), np.sin(ang)])
        ok = self._in_range(circ, self._rel_angle(circ, pts))
        return circ[ok], pts[ok]

    def _attach(self, g: _Graph, p: np.ndarray, near: bool):
        """Links from p: tangent points on circles, plus every roadmap node when p lies
        closer than the clearance to an obstacle (so it can get out of a corner). On the
        union graph also the junctions in clear sight, and, for a p closer than the
        clearance or with no other link, the nearest Voronoi nodes in plain sight."""
        circ, pts = self._point_tangents(p)
        ids = [np.arange(g.n_circ)] if near else []
        ids.append(g.junctions)
        ids = np.concatenate(ids).astype(np.int64)
        targets = np.concatenate([pts, g.pos[ids]])
        src = np.broadcast_to(p, targets.shape)
        ok = self.pmap.segments_free(src, targets)
        ok[ok] = self._clear(src[ok], targets[ok], head=True)
        k = len(pts)
        nodes = ids[ok[k:]]
        if g.kd is not None and (near or not ok.any()):
            n_free = len(g.pos) - g.n_circ
            _, nearest = g.kd.query(p, k=min(8, n_free))
            nearest = g.n_circ + np.atleast_1d(nearest).astype(np.int64)
            seen = self.pmap.segments_free(np.broadcast_to(p, (len(nearest), 2)),
                                           g.pos[nearest])
            nodes = np.unique(np.concatenate([nodes, nearest[seen]]))
        return circ[ok[:k]], pts[ok[:k]], nodes

    def _union(self) -> _Graph | None:
        """The clearance graph joined with the narrow part of the Voronoi roadmap (``None``
        when no Voronoi edge is narrower than the clearance); built with the planner."""
        c = self.clearance
        vr = VoronoiRoadmap(self.pmap)
        self.voronoi = vr
        vg = vr.graph
        narrow = np.array([(u, v) for u, v, ec in vg.edges(data="clearance") if ec < c],
                          dtype=np.int64).reshape(-1, 2)
        if not len(narrow):
            return None
        nodes = np.unique(narrow)
        local = np.full(vg.number_of_nodes(), -1, np.int64)
        local[nodes] = np.arange(len(nodes))
        vpos = np.array([vg.nodes[int(u)]["pos"] for u in nodes], dtype=float)
        vclear = np.array([vg.nodes[int(u)]["clearance"] for u in nodes], dtype=float)
        jloc = np.flatnonzero(vclear >= c)
        # Junction -> tangent points on corner circles, kept where the segment keeps c.
        jc, jp, jo = [], [], []
        for k in jloc:
            circ, pts = self._point_tangents(vpos[k])
            src = np.broadcast_to(vpos[k], pts.shape)
            ok = self.pmap.segments_free(src, pts)
            ok[ok] = self._clear(src[ok], pts[ok])
            jc.append(circ[ok])
            jp.append(pts[ok])
            jo.append(np.full(int(ok.sum()), k))
        jc = np.concatenate(jc).astype(np.int64) if jc else np.empty(0, np.int64)
        jp = np.concatenate(jp) if jp else np.empty((0, 2))
        jo = np.concatenate(jo).astype(np.int64) if jo else np.empty(0, np.int64)
        # Junction <-> junction where the straight segment keeps c (no corner in between).
        iu, ju = np.triu_indices(len(jloc), 1)
        iu, ju = jloc[iu], jloc[ju]
        ok = self.pmap.segments_free(vpos[iu], vpos[ju]) if len(iu) else np.zeros(0, bool)
        ok[ok] = self._clear(vpos[iu[ok]], vpos[ju[ok]])
        circle, pts, pairs = self._raw
        n_pts = len(circle) + len(jc)
        all_pairs = np.concatenate([
            pairs,
            np.column_stack([len(circle) + np.arange(len(jc)), n_pts + jo]),
            np.column_stack([n_pts + iu[ok], n_pts + ju[ok]]),
            n_pts + local[narrow],
        ]).astype(np.int64)
        g = self._assemble(np.concatenate([circle, jc]).astype(np.int64),
                           np.concatenate([pts, jp]), vpos, all_pairs)
        return replace(g, junctions=g.n_circ + jloc, kd=cKDTree(vpos))

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int) -> Plan:
        fb = {"voronoi_fallback": False} if self.narrow == "voronoi" else {}
        if self._vg is not None:
            res = self._vg.query(s, t, max_expansions=None if budget < 0 else budget)
            extra = {**res.stats.extra, "clearance": 0.0, **fb}
            if res.ok:
                extra.update(exact_length=res.length,
                             min_clearance=self._min_clearance(res.path))
            return Plan(res.status, res.path if res.ok else None, res.stats.expansions,
                        res.stats.generated, extra)
        if np.array_equal(s, t):
            return Plan.straight(s, t, exact_length=0.0, clearance=self.clearance,
                                 min_clearance=self._min_clearance(np.array([s])), **fb)
        near = [self._min_clearance(np.array([p])) < self.clearance for p in (s, t)]
        direct = self.pmap.segments_free(s, t)[0] and self._clear(
            s[None], t[None], head=near[0], tail=near[1])[0]
        if direct:
            return Plan.straight(s, t, exact_length=float(math.dist(s, t)),
                                 clearance=self.clearance,
                                 min_clearance=self._min_clearance(np.array([s, t])), **fb)
        out, path, extra = self._solve(self._g, s, t, near, budget)
        expansions, generated = out.expansions, out.generated
        if out.status is Status.NO_PATH and self._union_graph is not None:
            out, path, extra = self._solve(self._union_graph, s, t, near, budget)
            expansions += out.expansions
            generated += out.generated
            fb["voronoi_fallback"] = out.status is Status.SOLVED
        extra.update(fb)
        if out.status is Status.SOLVED:
            extra.update(exact_length=out.cost, min_clearance=self._min_clearance(path))
        return Plan(out.status, path, expansions, generated, extra)

    def _solve(self, g: _Graph, s: np.ndarray, t: np.ndarray, near, budget: int):
        """Attach start and goal to graph g and search: (outcome, polyline or None, extra)."""
        sc, sp, sn = self._attach(g, s, near[0])
        tc, tp, tn = self._attach(g, t, near[1])
        # Overlay nodes: 0 = start, 1 = goal, then the start's and the goal's tangent points.
        q_circ = np.concatenate([sc, tc]).astype(np.int64)
        q_pts = np.concatenate([sp, tp])
        q_rel = self._range_angle(q_circ, q_pts)
        overlay = Overlay(g.arrays, np.concatenate([[s, t], q_pts]))
        base_n = g.arrays.n
        overlay.link(0, np.concatenate([base_n + 2 + np.arange(len(sc)), sn]))
        overlay.link(1, np.concatenate([base_n + 2 + len(sc) + np.arange(len(tc)), tn]))
        src, dst, w = self._arc_links(g, q_circ, q_rel, base_n + 2)
        overlay.link_pairs(src, dst, w)
        out = search(g.arrays, overlay.node(0), overlay.node(1), overlay=overlay,
                     max_expansions=budget)
        extra = {"clearance": self.clearance, "start_links": len(sc) + len(sn),
                 "goal_links": len(tc) + len(tn)}
        if out.status is not Status.SOLVED:
            return out, None, extra
        node_circ = np.concatenate([g.node_circle, [-1, -1], q_circ])
        node_rel = np.concatenate([g.node_rel, [0.0, 0.0], q_rel])
        path = self._polyline(out.nodes, overlay, node_circ, node_rel)
        path[0], path[-1] = s, t
        return out, path, extra

    def _arc_links(self, g: _Graph, q_circ: np.ndarray, q_rel: np.ndarray, first_id: int):
        """Arc edges joining each query tangent point to its neighbours on its circle
        (roadmap nodes or other query points), where the arc keeps the clearance."""
        src, dst, cir, ra, rb = [], [], [], [], []
        for ci in np.unique(q_circ):
            lo, hi = g.circle_ptr[ci], g.circle_ptr[ci + 1]
            mine = np.flatnonzero(q_circ == ci)
            ids = np.concatenate([np.arange(lo, hi), first_id + mine])
            rel = np.concatenate([g.node_rel[lo:hi], q_rel[mine]])
            is_q = np.concatenate([np.zeros(hi - lo, bool), np.ones(len(mine), bool)])
            order = np.argsort(rel, kind="stable")
            ids, rel, is_q = ids[order], rel[order], is_q[order]
            pair = np.flatnonzero(is_q[1:] | is_q[:-1])
            src.append(ids[pair])
            dst.append(ids[pair + 1])
            cir.append(np.full(len(pair), ci))
            ra.append(rel[pair])
            rb.append(rel[pair + 1])
        if not src:
            return np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0)
        src, dst, cir, ra, rb = (np.concatenate(a) for a in (src, dst, cir, ra, rb))
        ok = self._arcs_clear(cir, ra, rb)
        return src[ok], dst[ok], self.clearance * (rb[ok] - ra[ok])

    def _polyline(self, nodes: list[int], overlay: Overlay, node_circ: np.ndarray,
                  node_rel: np.ndarray) -> np.ndarray:
        pos = overlay.position(nodes)
        parts = [pos[:1]]
        for k in range(1, len(nodes)):
            u, v = nodes[k - 1], nodes[k]
            if node_circ[u] >= 0 and node_circ[u] == node_circ[v]:
                a, b = node_rel[u], node_rel[v]
                # Polygonise from the smaller angle so both directions give the same points.
                pts = self._arc_points(int(node_circ[u]), min(a, b), max(a, b))
                if a > b:
                    pts = pts[::-1]
                parts.append(pts[1:-1])
            parts.append(pos[k:k + 1])
        path = np.concatenate(parts)
        keep = np.ones(len(path), bool)
        keep[1:] = np.any(path[1:] != path[:-1], axis=1)
        keep[-1] = True
        path = path[keep]
        return path if len(path) >= 2 else np.array([path[0], path[-1]])

    def _min_clearance(self, path: np.ndarray) -> float:
        geom = shapely.points(path[0]) if len(path) == 1 else shapely.linestrings(path)
        return float(shapely.distance(geom, self.pmap.free_space.boundary))
