"""Minimal Construct: A* that discovers the visibility graph while it searches.

Missura, Lee and Behnke (IROS 2018). Instead of building the visibility graph of the
whole map, a query starts from the graph with the two nodes start and goal and the single,
untested edge between them, and runs A*. An edge is tested only when the node it leads to is
popped from the open list (lazily, like Lazy Theta*). When that test fails:

- the edge is removed and the node is re-parented to its cheapest *closed* neighbour (and
  pushed again with that cost); without this the node would be lost and the search would
  no longer be complete;
- the free-space ring that blocks the edge is *inserted*, once per query: its corners that
  point into free space become nodes, joined to every node already in the graph by the edges
  that are tangent at their corner ends (only those can lie on a shortest path). The edges
  are not tested now, only when a search reaches them. Each new corner gets its best closed
  neighbour as parent at once (FindParent), as if it had been in the graph all along.

**Closed nodes can be reopened.** The graph grows during the search, so plain A*'s rule
that a closed node keeps its cost breaks: a ring inserted late can hold a corner through
which a node closed *earlier* is reached more cheaply (the new corner's ``f`` may be below
the ``f`` at which that node was closed, because its parent is an old closed node). Without
reopening, that node, and every node whose best route runs through it, keeps too high a
cost: the paths about one query in 20,000 missed. So an expansion relaxes closed neighbours
too; a closed node that gets a lower cost is pushed again and expanded again when it is
popped. Each node keeps the cost and parent it was last *closed* with (its parent edge then
tested free) apart from its tentative ones: FindParent and the returned path use only those,
so a reopened node's untested new parent never leaks into a path.

**Large graphs are joined by a local scan.** Joining every new corner to every node costs
(new corners) x (nodes) per insertion: one ring of thousands of corners (the outer wall of
a game map) makes millions of edges, nearly all blocked, and each blocked one costs a line
test and a re-parenting. Once the graph would exceed ``scan_above`` nodes, edges are no
longer made when a ring is inserted; instead every node that is expanded is joined to the
corners it *sees*, found by one shadow-casting scan (:func:`_scan`) from the node over the
map's edge grid (and a pyramid of blocks of cells above it, so that open ground costs
little): cells are visited in order of distance, every boundary edge met casts its angular
shadow once all of it is nearer than what it could hide, and what lies in shadow is
skipped. So the work per expansion is bounded by the region the node sees, not by the size
of the rings; the scan errs only towards reporting too much (shadows are shrunk by a
margin), and what it reports is still tested lazily. Two more bounds keep it small. A
shortest path bends round a corner, so from a corner reached from ``p`` only the half-plane
beyond the line ``p``-corner on the obstacle's side is scanned. And a scan reaches only
corners whose ``f`` through the node is at most a bound a little above the node's own (as
far above as the search's ``f`` has risen so far); what lies beyond waits in the open list
under the least ``f`` it could give, and is scanned (with a bound four times as far above)
only if the search gets there. Nodes closed before the switch are scanned once at the
switch.

Why this is optimal. Call a node *settled* when it is closed and has no lower cost pending.
Every settled node ``u`` and every node ``v`` it may connect to satisfy
``g(v) <= g_closed(u) + |uv|``, or ``u``'s pending scan, whose key is a lower bound of
``g_closed(u) + |uv| + h(v)``, is still in the open list: the expansion that settled ``u``
relaxed its edges (or scanned), an inserted corner's FindParent looks at every closed
neighbour, and a re-parented node takes the cheapest closed neighbour, whose edges all stay
in its list (a settled neighbour that did not improve it is covered by its own closed cost,
which FindParent can always fall back to). Let ``I`` be the inserted rings (in the scanning
phase, all rings). Edges are removed only when a ring of ``I`` blocks them, so the shortest
path of the world made of ``I`` alone, never longer than the true one, runs along edges of
the graph (tangent at its corners, and bent round them). Walking it from the start, the
first node that is not settled has a cost at most its length along that path and is on the
open list (or its predecessor's pending scan is), so when the goal is popped its cost is at
most the optimum; its path is tested free, so it is the shortest path. (Settled nodes before
it lie on a shortest path with their closed cost, so their closed parents bend the path
round them as the walk does: the half-plane a scan skips holds none of its nodes.)

Everything a query grows (nodes, edges, the inserted rings, the scans' scratch) lives in
that query only; the planner itself holds the map's edge index, a per-ring and a per-cell
list of corners and the pyramid of cell counts, built in the constructor, and never
changes.
"""

from __future__ import annotations

import math
import time
from typing import ClassVar, NamedTuple

import numba as nb
import numpy as np

from polyplan.core import (
    BUDGET_CODE,
    NO_PATH_CODE,
    SOLVED_CODE,
    BuildStats,
    Plan,
    Status,
    check_int,
)
from polyplan.kernels.arrays import grown as _grown
from polyplan.kernels.geometry import tangent_at
from polyplan.kernels.heap import heap_grow, heap_new, heap_pop, heap_push
from polyplan.kernels.segments import first_blocking_edge
from polyplan.kernels.shadow_scan import MARGIN_TOLERANCES as _MARGIN_TOLERANCES
from polyplan.kernels.shadow_scan import Corners as _ScanCorners
from polyplan.kernels.shadow_scan import ScanScratch as _Scan
from polyplan.kernels.shadow_scan import View as _View
from polyplan.kernels.shadow_scan import grown_scan as _grown_scan
from polyplan.kernels.shadow_scan import new_scan as _new_scan
from polyplan.kernels.shadow_scan import scan as _scan
from polyplan.kernels.shadow_scan import scan_cells as _scan_cells
from polyplan.maps import PolygonMap
from polyplan.planning import PolygonPlanner, register

__all__ = ["MinimalConstruct"]

# Edge states of the lazy graph.
_UNKNOWN, _FREE, _BLOCKED = 0, 1, 2

#: Default of ``scan_above``: up to this many graph nodes, rings are joined as in the paper,
#: which is the cheaper way while the graph is small (the few small rings most queries on
#: small maps insert stay below it). Measured side by side on the shipped maps, random
#: worlds and vectorised Moving AI maps: 64 is as fast as 384 on the small maps and up to
#: 1.5x faster on the large ones, where joining the first rings to every node makes
#: thousands of blocked edges.
SCAN_ABOVE = 64


class _Corners(NamedTuple):
    """What the search needs of the map beyond its edge index, built by the constructor."""

    ring_of: np.ndarray  # (V,) ring of each vertex
    ring_ptr: np.ndarray  # (R + 1,) corners of ring r: corners[ring_ptr[r]:ring_ptr[r + 1]]
    corners: np.ndarray  # vertex ids of the corners that point into free space, by ring
    is_corner: np.ndarray  # (V,) bool


class _Options(NamedTuple):
    max_expansions: int  # -1 for no budget
    scan_above: int  # graph size from which expanded nodes are joined by a scan
    margin: float  # shadow margin in map units


class _Graph(NamedTuple):
    """The lazy graph of one query: nodes, half-edge lists and edge states.

    Half-edge ``h`` of node ``a``'s list leads to ``hto[h]`` along edge ``hedge[h]``; an edge
    made when a ring is joined has a half-edge at both ends, an edge found by a scan only at
    the node seen (the scanning node never needs it back). ``count`` is (nodes, half-edges,
    edges).
    """

    x: np.ndarray
    y: np.ndarray
    vert: np.ndarray  # map vertex of a corner node; -1 for start and goal
    g: np.ndarray  # tentative cost (via parent / pedge)
    gc: np.ndarray  # cost when last closed (inf if never closed)
    parent: np.ndarray
    pedge: np.ndarray
    pc: np.ndarray  # parent when last closed: its edge was tested free
    done: np.ndarray  # f up to which the node's scans have reported corners (-inf: none)
    pend: np.ndarray  # key of the node's pending rescan (inf: none); both made, like vnode,
    # when the query starts scanning
    head: np.ndarray
    vnode: np.ndarray  # (V,) node of a map vertex, -1 while it is not in the graph (made
    # when the query starts scanning; empty before)
    hto: np.ndarray
    hnext: np.ndarray
    hedge: np.ndarray
    state: np.ndarray
    count: np.ndarray


# -- the lazy graph ---------------------------------------------------------------------------


@nb.njit(cache=True)
def _new_graph(max_nodes, cap):
    return _Graph(np.empty(max_nodes), np.empty(max_nodes), np.full(max_nodes, -1, np.int64),
                  np.full(max_nodes, np.inf), np.full(max_nodes, np.inf),
                  np.full(max_nodes, -1, np.int64), np.full(max_nodes, -1, np.int64),
                  np.full(max_nodes, -1, np.int64), np.empty(0), np.empty(0),
                  np.full(max_nodes, -1, np.int64), np.empty(0, np.int64),
                  np.empty(2 * cap, np.int64),
                  np.empty(2 * cap, np.int64), np.empty(2 * cap, np.int64),
                  np.empty(cap, np.int8), np.zeros(3, np.int64))


@nb.njit(cache=True, inline="always")
def _room(G, half_edges, edges):
    """``G`` itself, or a copy with room for this many more half-edges and edges."""
    nh, ne = G.count[1], G.count[2]
    if nh + half_edges <= G.hto.shape[0] and ne + edges <= G.state.shape[0]:
        return G
    ch = max(2 * G.hto.shape[0], nh + half_edges)
    ce = max(2 * G.state.shape[0], ne + edges)
    return _Graph(G.x, G.y, G.vert, G.g, G.gc, G.parent, G.pedge, G.pc, G.done, G.pend,
                  G.head, G.vnode,
                  _grown(G.hto, ch, nh), _grown(G.hnext, ch, nh), _grown(G.hedge, ch, nh),
                  _grown(G.state, ce, ne), G.count)


@nb.njit(cache=True, inline="always")
def _add_node(G, vertex, x, y):
    k = G.count[0]
    G.x[k], G.y[k], G.vert[k] = x, y, vertex
    if vertex >= 0 and G.vnode.shape[0] > 0:
        G.vnode[vertex] = k
    G.count[0] = k + 1
    return k


@nb.njit(cache=True, inline="always")
def _new_edge(G):
    e = G.count[2]
    G.state[e] = _UNKNOWN
    G.count[2] = e + 1
    return e


@nb.njit(cache=True, inline="always")
def _link(G, a, b, e):
    """Put edge ``e`` to ``b`` into ``a``'s list (needs room, see :func:`_room`)."""
    h = G.count[1]
    G.hto[h], G.hnext[h], G.hedge[h] = b, G.head[a], e
    G.head[a] = h
    G.count[1] = h + 1


@nb.njit(cache=True)
def _find_parent(G, u):
    """Give node ``u`` the cheapest closed neighbour over edges not known to be blocked,
    costed by the neighbours' *closed* costs (what their tested paths are worth).

    Returns the new cost (``inf`` when no closed neighbour is left).
    """
    best = np.inf
    bp = -1
    be = -1
    h = G.head[u]
    while h >= 0:
        v = G.hto[h]
        e = G.hedge[h]
        if G.gc[v] < np.inf and G.state[e] != _BLOCKED:
            c = G.gc[v] + math.hypot(G.x[v] - G.x[u], G.y[v] - G.y[u])
            if c < best:
                best, bp, be = c, v, e
        h = G.hnext[h]
    G.g[u] = best
    G.parent[u] = bp
    G.pedge[u] = be
    return best


@nb.njit(cache=True)
def _join_ring(G, r, rings, mc, tol):
    """Insert ring ``r``'s corners as nodes, each joined to every node by the edges tangent
    at both ends (the paper's insertion); returns ``(G, first new node)``."""
    V, P, N = rings.vertices, rings.prev, rings.nxt
    lo, hi = mc.ring_ptr[r], mc.ring_ptr[r + 1]
    first = G.count[0]
    need = (hi - lo) * (first + hi - lo)
    G = _room(G, 2 * need, need)
    for q in range(lo, hi):
        c = mc.corners[q]
        cx, cy = V[c, 0], V[c, 1]
        pcx, pcy, ncx, ncy = V[P[c], 0], V[P[c], 1], V[N[c], 0], V[N[c], 1]
        k = _add_node(G, c, cx, cy)
        for w in range(k):
            wx, wy = G.x[w], G.y[w]
            if not tangent_at(wx, wy, cx, cy, pcx, pcy, ncx, ncy, tol):
                continue
            vw = G.vert[w]
            if vw >= 0 and not tangent_at(cx, cy, wx, wy, V[P[vw], 0], V[P[vw], 1],
                                          V[N[vw], 0], V[N[vw], 1], tol):
                continue
            e = _new_edge(G)
            _link(G, k, w, e)
            _link(G, w, k, e)
    return G, first


# -- the scan ---------------------------------------------------------------------------------


@nb.njit(cache=True)
def _start_scanning(G, rings):
    """What a query needs once it scans: the graph with its vertex-to-node map and scan
    bounds, and the scans' scratch."""
    vnode = np.full(rings.vertices.shape[0], -1, np.int64)
    for k in range(G.count[0]):
        if G.vert[k] >= 0:
            vnode[G.vert[k]] = k
    n = G.x.shape[0]
    G = _Graph(G.x, G.y, G.vert, G.g, G.gc, G.parent, G.pedge, G.pc, np.full(n, -np.inf),
               np.full(n, np.inf), G.head, vnode, G.hto, G.hnext, G.hedge, G.state, G.count)
    return G, _new_scan()


@nb.njit(cache=True, inline="always")
def _expand_by_scan(G, heap, size, u, key, fs, tx, ty, rings, mc, cells, seg, opts, sc,
                    inserted):
    """Relax, from closed node ``u``, the corners its scan reports (making nodes of new
    ones), and queue the rest of the scan; returns ``(G, heap, size, sc, pushed, rings newly
    in the graph)``.

    The first scan after ``u`` is closed (``key`` is -inf) reaches as far above ``u``'s ``f``
    as the search's ``f`` has risen so far (``fs`` is the start's), at least two cells;
    what lies beyond waits in the open list under the least ``f`` it could give (a lower
    bound, as any open entry), and each later scan of ``u`` reaches four times as far above
    ``f``. So a node sees as far as the search needs, and a scan is short where the search
    ends soon.
    """
    V = rings.vertices
    p = G.pc[u]
    fx, fy = (G.x[p], G.y[p]) if p >= 0 else (G.x[u], G.y[u])
    gu = G.gc[u]
    fu = gu + math.hypot(tx - G.x[u], ty - G.y[u])
    if key == -np.inf:
        # The search's f has risen by fu - fs since the start; it may well rise as much
        # again, so a node looks that far above its own f, and at least two cell diagonals
        # (a thin slice of what it sees: the ellipse round it and the goal).
        done, upto = -np.inf, fu + max(2.0 * math.hypot(seg.grid[2], seg.grid[3]), fu - fs)
    else:
        done = G.done[u]
        upto = fu + 4.0 * (max(done, key) - fu)
    view = _View(G.x[u], G.y[u], G.vert[u], fx, fy, tx, ty, gu, done, upto)
    while True:
        # The visibility graph's build makes the same call (same argument types, none a
        # literal), so the scan is compiled, and cached, once for both.
        k, nxt = _scan(view, rings, _ScanCorners(mc.is_corner), cells, seg, opts.margin, sc,
                       np.bool_(True), np.int64(-1))
        if k >= 0:
            break
        sc = _grown_scan(sc)
    G.done[u] = upto
    G.pend[u] = nxt
    if nxt < np.inf:
        # Keyed by its bound in both fields, so it is told from a node's entry (node < 0).
        if size == heap.shape[0]:
            heap = heap_grow(heap)
        size = heap_push(heap, size, nxt, nxt, -1 - u)
    G = _room(G, k, k)
    pushed = 0
    new_rings = 0
    for i in range(k):
        c = sc.out[i]
        if c < 0:
            v = 1
        else:
            v = G.vnode[c]
            if v < 0:
                v = _add_node(G, c, V[c, 0], V[c, 1])
                r = mc.ring_of[c]
                if not inserted[r]:
                    inserted[r] = True
                    new_rings += 1
        if v == u:
            continue
        d = gu + math.hypot(G.x[v] - G.x[u], G.y[v] - G.y[u])
        if d < G.g[v]:
            e = _new_edge(G)
            _link(G, v, u, e)
            G.g[v], G.parent[v], G.pedge[v] = d, u, e
            if size == heap.shape[0]:
                heap = heap_grow(heap)
            size = heap_push(heap, size, d + math.hypot(tx - G.x[v], ty - G.y[v]), d, v)
            pushed += 1
        elif not (G.gc[v] < np.inf and G.g[v] >= G.gc[v]):
            # Not better now, but the node is still open: should its parent edge turn out
            # blocked, FindParent must see u. (A settled node falls back to its own closed
            # cost, which is no more than this.)
            _link(G, v, u, _new_edge(G))
    return G, heap, size, sc, pushed, new_rings


# -- the search -------------------------------------------------------------------------------


@nb.njit(cache=True)
def _search(sx, sy, tx, ty, rings, mc, cells, seg, opts):
    tol = seg.tol
    G = _new_graph(2 + mc.corners.shape[0], 64)
    _add_node(G, -1, sx, sy)
    _add_node(G, -1, tx, ty)
    G.g[0] = 0.0
    inserted = np.zeros(mc.ring_ptr.shape[0] - 1, np.bool_)
    scanning = opts.scan_above == 0
    # Empty until the query scans (most small queries never do).
    sc = _Scan(np.empty((0, 3)), np.empty(0), np.empty(0), np.empty(0), np.empty(0),
               np.empty(0, np.int64), np.zeros(1, np.int64))
    if scanning:
        G, sc = _start_scanning(G, rings)
    else:
        e = _new_edge(G)
        _link(G, 0, 1, e)
        _link(G, 1, 0, e)
    blocked_edges = 0
    reparented = 0
    reopened = 0
    line_tests = 0
    n_rings = 0
    expansions = 0
    fs = math.hypot(tx - sx, ty - sy)
    heap = heap_new(64)
    size = heap_push(heap, 0, fs, 0.0, 0)
    generated = 1
    status = NO_PATH_CODE
    while size > 0:
        u, gk, size = heap_pop(heap, size)
        if u < 0:
            # The rest of a node's scan, due now (unless the node was closed again since).
            w = -1 - u
            if gk == G.pend[w]:
                G, heap, size, sc, pushed, fresh = _expand_by_scan(
                    G, heap, size, w, gk, fs, tx, ty, rings, mc, cells, seg, opts, sc, inserted)
                generated += pushed
                n_rings += fresh
            continue
        # Stale unless it carries the current cost (re-parenting can *raise* a cost, so an
        # older, cheaper entry must not pass for the current one), and useless unless that
        # cost is below the one the node was last closed with.
        if gk != G.g[u] or G.g[u] >= G.gc[u]:
            continue
        if u != 0:
            e = G.pedge[u]
            if G.state[e] == _UNKNOWN:
                p = G.parent[u]
                line_tests += 1
                b = first_blocking_edge(seg, G.x[p], G.y[p], G.x[u], G.y[u])
                if b < 0:
                    G.state[e] = _FREE
                else:
                    G.state[e] = _BLOCKED
                    blocked_edges += 1
                    r = mc.ring_of[b]
                    if not inserted[r]:
                        inserted[r] = True
                        n_rings += 1
                        big = (G.count[0] + mc.ring_ptr[r + 1] - mc.ring_ptr[r]
                               > opts.scan_above)
                        if not scanning and big:
                            # From here on nodes are joined by what they see. The nodes
                            # already closed were joined by the rings inserted so far;
                            # scanning them now joins them to everything they see.
                            scanning = True
                            G, sc = _start_scanning(G, rings)
                            for w in range(G.count[0]):
                                if G.gc[w] < np.inf:
                                    G, heap, size, sc, pushed, fresh = _expand_by_scan(
                                        G, heap, size, w, -np.inf, fs, tx, ty, rings, mc,
                                        cells, seg, opts, sc, inserted)
                                    generated += pushed
                                    n_rings += fresh
                        elif not scanning:
                            G, first = _join_ring(G, r, rings, mc, tol)
                            for k in range(first, G.count[0]):
                                gn = _find_parent(G, k)
                                if gn < np.inf:
                                    if size == heap.shape[0]:
                                        heap = heap_grow(heap)
                                    size = heap_push(
                                        heap, size,
                                        gn + math.hypot(tx - G.x[k], ty - G.y[k]), gn, k)
                                    generated += 1
                    gu = _find_parent(G, u)
                    # Never above the closed cost of a reopened node: its old parent is
                    # still closed and its edge still free.
                    if gu < G.gc[u]:
                        reparented += 1
                        if size == heap.shape[0]:
                            heap = heap_grow(heap)
                        size = heap_push(heap, size,
                                         gu + math.hypot(tx - G.x[u], ty - G.y[u]), gu, u)
                        generated += 1
                    continue
        if G.gc[u] < np.inf:
            reopened += 1
        G.gc[u] = G.g[u]
        G.pc[u] = G.parent[u]
        expansions += 1
        if u == 1:
            status = SOLVED_CODE
            break
        if opts.max_expansions >= 0 and expansions >= opts.max_expansions:
            status = BUDGET_CODE
            break
        if scanning:
            G, heap, size, sc, pushed, fresh = _expand_by_scan(
                G, heap, size, u, -np.inf, fs, tx, ty, rings, mc, cells, seg, opts, sc, inserted)
            generated += pushed
            n_rings += fresh
            continue
        gu = G.gc[u]
        h = G.head[u]
        while h >= 0:
            v = G.hto[h]
            e = G.hedge[h]
            if G.state[e] != _BLOCKED:
                gv = gu + math.hypot(G.x[v] - G.x[u], G.y[v] - G.y[u])
                # Closed nodes too: one closed before a ring was inserted may be reached
                # more cheaply through that ring's corners, and is then reopened.
                if gv < G.g[v]:
                    G.g[v], G.parent[v], G.pedge[v] = gv, u, e
                    if size == heap.shape[0]:
                        heap = heap_grow(heap)
                    size = heap_push(heap, size, gv + math.hypot(tx - G.x[v], ty - G.y[v]),
                                     gv, v)
                    generated += 1
            h = G.hnext[h]
    path_x = np.empty(0)
    path_y = np.empty(0)
    if status == SOLVED_CODE:
        # Along the parents the nodes were closed with: every such edge was tested free.
        k = 1
        u = 1
        while u != 0:
            u = G.pc[u]
            k += 1
        path_x = np.empty(k)
        path_y = np.empty(k)
        u = 1
        for i in range(k - 1, -1, -1):
            path_x[i], path_y[i] = G.x[u], G.y[u]
            u = G.pc[u]
    counters = np.array([expansions, generated, line_tests, n_rings, G.count[0],
                         G.count[2] - blocked_edges, blocked_edges, reparented, reopened,
                         sc.count[0]], np.int64)
    return status, path_x, path_y, counters


@register
class MinimalConstruct(PolygonPlanner):
    """Exact shortest paths by Minimal Construct: A* over a lazily discovered visibility graph.

    Nothing about visibility is precomputed: the constructor only lists the corners that
    point into free space per ring (the map's edge index, its
    :class:`~polyplan.maps.SegmentIndex`, does the segment tests). Each query grows its own
    graph from the start-goal edge, inserting an obstacle ring's corners only when an edge the
    search wants to use is blocked by it; once the graph is large, an expanded node is joined
    only to the corners it sees, found by a local scan (see the module notes), so one ring of
    thousands of corners costs what the search looks at, not its square. Lengths equal those
    of :class:`~polyplan.VisibilityGraph`; a query is fast when few obstacles stand between
    start and goal, and no build cost is paid for the rest of the map.

    Parameters
    ----------
    pmap : PolygonMap
        The map; it is not copied.
    scan_above : int, default 64
        Graph size (nodes, start and goal included) up to which an inserted ring's corners
        are joined to every node, as in the paper; a ring that would take the graph past it
        switches the query to joining each expanded node to the corners it sees. ``0``
        scans from the start. Lengths do not depend on it; speed does (joining is cheaper
        on small graphs, scanning bounds the work on large ones).

    Attributes
    ----------
    build_stats : BuildStats
        Build time; ``nodes`` and ``edges`` are 0 (there is no roadmap); ``extra`` holds
        ``obstacle_edges``, ``rings`` and ``corners`` (candidate nodes).

    Notes
    -----
    ``query(...).stats.extra`` counts ``line_tests`` (segment tests made),
    ``polygons_inserted`` (rings with corners in the graph, or blocking a tested edge),
    ``graph_nodes`` and ``graph_edges`` (size of the lazy graph reached, start and goal
    included, blocked edges removed), ``edges_blocked``, ``reparented`` (popped nodes whose
    parent edge was blocked and that found another closed neighbour), ``reopened`` (closed
    nodes closed again with a lower cost, after a later ring gave them a cheaper parent)
    and ``scans`` (visibility scans made, a node's deferred rest included).
    ``max_expansions`` bounds the nodes closed (pops whose parent edge turns out blocked do
    not count).

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> mc = polyplan.MinimalConstruct(pmap)
    >>> res = mc.query((2.0, 2.0), (27.0, 17.0))
    >>> vg = polyplan.VisibilityGraph(pmap).query((2.0, 2.0), (27.0, 17.0))
    >>> res.status, abs(res.length - vg.length) < 1e-9
    (<Status.SOLVED: 'solved'>, True)
    >>> res.stats.extra["polygons_inserted"] <= len(pmap.obstacles) + 1
    True
    >>> scanned = polyplan.MinimalConstruct(pmap, scan_above=0).query((2.0, 2.0), (27.0, 17.0))
    >>> abs(scanned.length - vg.length) < 1e-9, scanned.stats.extra["scans"] > 0
    (True, True)
    """

    name: ClassVar[str] = "minimal_construct"
    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = True
    incremental: ClassVar[bool] = False

    def __init__(self, pmap: PolygonMap, *, scan_above: int = SCAN_ABOVE) -> None:
        super().__init__(pmap)
        self.scan_above = check_int("scan_above", scan_above, minimum=0)
        t0 = time.perf_counter()
        ring = np.ascontiguousarray(pmap.vertex_ring, dtype=np.int64)
        n_rings = int(ring.max()) + 1 if len(ring) else 0
        is_corner = np.ascontiguousarray(pmap.convex, dtype=np.bool_)
        # Vertices are stored ring by ring, so a stable selection keeps each ring's corners
        # contiguous: a CSR list of the corners to insert per ring.
        corners = np.flatnonzero(is_corner).astype(np.int64)
        ring_ptr = np.zeros(n_rings + 1, np.int64)
        np.cumsum(np.bincount(ring[corners], minlength=n_rings), out=ring_ptr[1:])
        corners = corners[np.argsort(ring[corners], kind="stable")]
        for a in (corners, ring_ptr, is_corner):
            a.setflags(write=False)
        self._corners = _Corners(ring, ring_ptr, corners, is_corner)
        self._margin = _MARGIN_TOLERANCES * pmap.tolerance
        self._cells = _scan_cells(pmap.ring_arrays.vertices, corners,
                                  pmap.segment_index.arrays)
        self.build_stats = BuildStats.since(t0, obstacle_edges=len(ring), rings=n_rings,
                                            corners=len(corners))

    def __repr__(self) -> str:
        return (f"MinimalConstruct({self.pmap!r}, scan_above={self.scan_above}) with "
                f"{self.build_stats.extra['corners']} candidate corners")

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int) -> Plan:
        opts = _Options(budget, self.scan_above, self._margin)
        status, px, py, c = _search(float(s[0]), float(s[1]), float(t[0]), float(t[1]),
                                    self.pmap.ring_arrays, self._corners, self._cells,
                                    self.pmap.segment_index.arrays, opts)
        (expansions, generated, tests, rings, nodes, edges, blocked, reparented, reopened,
         scans) = (int(v) for v in c)
        extra = {"line_tests": tests, "polygons_inserted": rings, "graph_nodes": nodes,
                 "graph_edges": edges, "edges_blocked": blocked, "reparented": reparented,
                 "reopened": reopened, "scans": scans}
        path = np.column_stack([px, py]) if status == SOLVED_CODE else None
        return Plan(Status.from_code(status), path, expansions, generated, extra)
