"""Polyanya: optimal any-angle search on a navigation mesh (Cui, Harabor, Grastien 2017).

A search node is a *root* (the last turning point of a path, or the start) and an
*interval* ``[L, R]`` on an edge of the node's *next cell*: every point of the interval is
visible from the root, and ``g`` is the cost of reaching the root. Expanding a node projects
the interval through the next cell (the wedge from the root through the interval, clipped to
the cell), giving one *observable* successor per portal the wedge meets, with the same root.
Turning points are corners of the free space (mesh vertices where the free angle on one side
of the walls is at least pi); a corner the wedge reaches becomes a new root, and a root node
is expanded into every cell of the fan around it that is joined to the cell it was reached
from through portals (never through a weld, where two obstacles touch at a vertex). This is
a superset of Polyanya's *non-observable* successors, so the search stays complete.

The heuristic is the length of the shortest path from the root through the interval to the
goal (the goal reflected across the interval's line when it lies on the root's side); it is
exact once the next cell holds the goal, so the first such node popped ends the search.
Pruning is at root level: a root is kept only with the best ``g`` seen for it. Two of the
paper's improvements cut the work on large meshes: dead ends (here whole regions of cells
that hang off the rest of the mesh by one portal, found once at build time) are entered only
when they hold the goal, and a node with a single interval successor has that successor
expanded at once instead of through the open list, when it is no worse than the best node
there.

``query(..., trace=True)`` also returns the nodes expanded, in order, for drawing.

Robustness (see PITFALLS, "Polyanya"): interval end points within ``1e-9`` of an edge's end
are snapped onto the vertex, zero-width intervals (slivers) are dropped, an edge collinear
with the root spawns no interval (its end points are reached as turning points instead). A
start (or goal) within the mesh's tolerance of a portal or a vertex lies in every cell
around it, as the paper's start rule has it; point location alone finds one cell when the
point misses the portal by an ulp, and the portal, collinear with the start, would then open
nothing into the cell across.

The compiled search takes three named tuples of arrays: the mesh's tables
(:class:`~polyplan.meshes.analysis.MeshTables`, built once per planner), the query's goal,
and the search's state. Nodes live in a pool of rows that grows by doubling; the open list
is the one heap of :mod:`polyplan.kernels.heap` over node ids, so on ``f`` equal within
rounding the node of larger ``g`` leaves first. Every kernel is compiled with
``error_model="numpy"`` (guarded divisions, no Python exceptions) and the per-expansion
helpers are inlined into the loop, which never rebinds the state: numba counts references
to every array of a tuple argument at each call that could raise, and those counts would
cost more than the search itself.
"""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar, NamedTuple

import numba as nb
import numpy as np

from polyplan.core import (
    BUDGET_CODE,
    NO_PATH_CODE,
    SOLVED_CODE,
    BuildStats,
    Plan,
    PlanResult,
    Status,
    check_flag,
)
from polyplan.kernels.arrays import grown
from polyplan.kernels.heap import first as leaves_first
from polyplan.kernels.heap import heap_new, heap_pop, heap_push, heap_top
from polyplan.maps import PolygonMap
from polyplan.meshes.analysis import MeshTables, mesh_tables
from polyplan.meshes.mesh_planner import MeshPlanner
from polyplan.meshes.navmesh import NavMesh
from polyplan.planning import register

__all__ = ["Polyanya"]

_S_EPS = 1e-9  # snapping / sliver threshold on the edge parameter
_SIN_TOL = 1e-9  # tolerance of the wedge test, as a sine

# The cell field of a node that is not an interval: a turning point to expand into its fan,
# and the goal seen from the root (the node that ends the search when popped).
_TURN, _GOAL = -1, -2

# The search's code for "the pool is full": grow the state and go on (not a status).
_FULL = -1


class _Query(NamedTuple):
    """What one query adds to the mesh tables."""

    gx: float
    gy: float
    is_goal: np.ndarray  # (C,) bool: the cells holding the goal
    goal_tin: np.ndarray  # their Euler-tour numbers in the dead-end forest


class _Search(NamedTuple):
    """The growing state of one search: the open list and a pool of nodes and roots.

    Node ``i`` is ``value[i] = (g, lx, ly, rx, ry)``, ``link[i] = (root, root key, cell,
    edge)``: the cost ``g`` of reaching the root, the interval ``[L, R]`` (left and right as
    seen from the root) on the entry edge of ``cell``. A node whose cell is ``_TURN`` holds
    the wedge of its turning point instead of an interval (right ray, left ray) and the
    wedge's side in ``edge``. The heap holds ``(f, g, node)``. Every array has room for the
    same number of rows; ``sizes`` holds ``(heap entries, nodes, roots, expansions, held
    node)``, the counts and the search loop's own variables.
    """

    heap: np.ndarray  # (cap, 3) float
    value: np.ndarray  # (cap, 5) float
    link: np.ndarray  # (cap, 4) int64
    roots: np.ndarray  # (cap, 2) float: turning points, the start first
    root_parent: np.ndarray  # (cap,) int64
    best: np.ndarray  # (K,) float: the best g of each root key
    sizes: np.ndarray  # (5,) int64


# -- the compiled search ---------------------------------------------------------------


@nb.njit(cache=True, error_model="numpy")
def _new_search(capacity, n_keys):
    sizes = np.zeros(5, np.int64)
    sizes[4] = -1
    return _Search(heap_new(capacity), np.empty((capacity, 5)),
                   np.empty((capacity, 4), np.int64), np.empty((capacity, 2)),
                   np.empty(capacity, np.int64), np.full(n_keys, np.inf), sizes)


@nb.njit(cache=True, error_model="numpy")
def _grow(st, need):
    """A copy of the state with room for more than ``need`` new rows, doubling. One
    expansion makes at most a number of nodes (and roots) known from the mesh, so the loop
    makes room before each and the helpers write rows without checks."""
    cap = st.value.shape[0]
    while st.sizes[1] + need >= cap:
        cap *= 2
    h, n, r = st.sizes[0], st.sizes[1], st.sizes[2]
    return _Search(grown(st.heap, cap, h), grown(st.value, cap, n), grown(st.link, cap, n),
                   grown(st.roots, cap, r), grown(st.root_parent, cap, r), st.best, st.sizes)


@nb.njit(cache=True, error_model="numpy")
def _node(st, g, lx, ly, rx, ry, root, key, cell, edge):
    """Write a node into the pool; returns its id."""
    i = st.sizes[1]
    st.sizes[1] = i + 1
    v, ln = st.value, st.link
    v[i, 0], v[i, 1], v[i, 2], v[i, 3], v[i, 4] = g, lx, ly, rx, ry
    ln[i, 0], ln[i, 1], ln[i, 2], ln[i, 3] = root, key, cell, edge
    return i


@nb.njit(cache=True, error_model="numpy")
def _push(st, f, g, i):
    """Put node ``i`` on the open list at ``(f, g)``."""
    st.sizes[0] = heap_push(st.heap, st.sizes[0], f, g, i)


@nb.njit(cache=True, error_model="numpy")
def _behind(heap, size, f):
    """Whether a node of cost ``f`` would leave a heap of ``size`` entries after its first
    entry even on a tie (as if its ``g`` were the largest)."""
    if size == 0:
        return False
    top_f, top_g, _ = heap_top(heap)
    return leaves_first(top_f, top_g, f, np.inf)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _through(rx, ry, lx, ly, qx, qy, gx, gy):
    """The shortest path from root r through the interval [L, R] (L = l, R = q) to g: its
    length, and where it bends (0 nowhere, 1 at L, 2 at R)."""
    ux, uy = gx - rx, gy - ry
    if (qx - rx) * uy - (qy - ry) * ux >= 0.0 and (lx - rx) * uy - (ly - ry) * ux <= 0.0:
        return math.hypot(ux, uy), 0
    a = math.hypot(lx - rx, ly - ry) + math.hypot(gx - lx, gy - ly)
    b = math.hypot(qx - rx, qy - ry) + math.hypot(gx - qx, gy - qy)
    if a <= b:
        return a, 1
    return b, 2


@nb.njit(cache=True, error_model="numpy", inline="always")
def _h(rx, ry, lx, ly, qx, qy, gx, gy):
    """Polyanya's heuristic: :func:`_through`, with the goal mirrored across the interval's
    line when it lies on the root's side (a path must cross the line to come back)."""
    dx, dy = lx - qx, ly - qy
    sr = dx * (ry - qy) - dy * (rx - qx)
    sg = dx * (gy - qy) - dy * (gx - qx)
    if sr * sg > 0.0:
        d2 = dx * dx + dy * dy
        t = ((gx - qx) * dx + (gy - qy) * dy) / d2
        fx, fy = qx + t * dx, qy + t * dy
        gx, gy = 2.0 * fx - gx, 2.0 * fy - gy
    return _through(rx, ry, lx, ly, qx, qy, gx, gy)[0]


@nb.njit(cache=True, error_model="numpy", inline="always")
def _keep(lo, hi, a, b):
    """``[lo, hi]`` cut to the parameters s with ``a + s b >= 0``; empty when hi < lo."""
    if b > 0.0:
        return max(lo, -a / b), hi
    if b < 0.0:
        return lo, min(hi, -a / b)
    if a < 0.0:
        return 1.0, -1.0
    return lo, hi


@nb.njit(cache=True, error_model="numpy", inline="always")
def _clip(rx, ry, px, py, ex, ey, bx, by, ax, ay):
    """Parameter range [lo, hi] of the edge p + s e inside the wedge (right ray b, left ray
    a) from r, snapped; hi < lo when empty or a sliver."""
    wx, wy = px - rx, py - ry
    # Left of the right ray, right of the left ray.
    lo, hi = _keep(0.0, 1.0, bx * wy - by * wx, bx * ey - by * ex)
    lo, hi = _keep(lo, hi, ay * wx - ax * wy, ay * ex - ax * ey)
    if hi < lo:
        return 1.0, -1.0
    if lo <= _S_EPS:
        lo = 0.0
    if hi >= 1.0 - _S_EPS:
        hi = 1.0
    if hi - lo <= _S_EPS:
        return 1.0, -1.0
    return lo, hi


@nb.njit(cache=True, error_model="numpy", inline="always")
def _interval(rx, ry, px, py, qx, qy, cone, bx, by, ax, ay, tol):
    """The part ``(L, R)`` of the edge p -> q that root r sees: all of it, or with ``cone``
    the part inside the wedge (right ray b, left ray a). Returns ``(ok, Lx, Ly, Rx, Ry)``;
    not ok when the edge lies on a line through r (its ends are reached as turning points
    instead) or the wedge misses it. An end snapped onto the edge's end is that vertex, bit
    for bit."""
    ex, ey = qx - px, qy - py
    if abs(ex * (py - ry) - ey * (px - rx)) <= tol * math.hypot(ex, ey):
        return False, 0.0, 0.0, 0.0, 0.0
    if not cone:
        return True, qx, qy, px, py
    lo, hi = _clip(rx, ry, px, py, ex, ey, bx, by, ax, ay)
    if hi < lo:
        return False, 0.0, 0.0, 0.0, 0.0
    Lx, Ly = (qx, qy) if hi == 1.0 else (px + hi * ex, py + hi * ey)
    Rx, Ry = (px, py) if lo == 0.0 else (px + lo * ex, py + lo * ey)
    return True, Lx, Ly, Rx, Ry


@nb.njit(cache=True, error_model="numpy")
def _dead_end(m, q, c, d):
    """Whether stepping from cell c into cell d enters a dead end without the goal."""
    dead = m.parent[d] == c
    j = 0
    while dead and j < q.goal_tin.shape[0]:
        dead = not m.tin[d] <= q.goal_tin[j] < m.tout[d]
        j += 1
    return dead


@nb.njit(cache=True, error_model="numpy", inline="always")
def _project(m, q, st, ri, rk, g, c, skip, cone, wedge, hold):
    """The interval successors of a node through cell c: one per portal (but edge ``skip``)
    the root sees, within ``wedge`` with ``cone``. Each is pushed, except with ``hold`` the
    first, when it is the only one. Returns ``(count, first node, its f)``."""
    rx, ry = st.roots[ri, 0], st.roots[ri, 1]
    bx, by, ax, ay = wedge
    s0 = m.cell_start[c]
    n = m.cell_start[c + 1] - s0
    count = 0
    head = -1
    f_head = 0.0
    for j in range(n):
        e = s0 + j
        d = m.neighbour[e]
        if d < 0 or j == skip or _dead_end(m, q, c, d):
            continue
        e2 = s0 + (j + 1) % n
        ok, Lx, Ly, Rx, Ry = _interval(rx, ry, m.x[e], m.y[e], m.x[e2], m.y[e2], cone, bx, by,
                                       ax, ay, m.tol)
        if not ok:
            continue
        f = g + _h(rx, ry, Lx, Ly, Rx, Ry, q.gx, q.gy)
        i = _node(st, g, Lx, Ly, Rx, Ry, ri, rk, d, m.reverse[e])
        if count == 0 and hold:
            head, f_head = i, f
        else:
            if count == 1 and hold:
                _push(st, f_head, g, head)
            _push(st, f, g, i)
        count += 1
    return count, head, f_head


@nb.njit(cache=True, error_model="numpy", inline="always")
def _turn(m, q, st, ri, g, c, cone, wedge):
    """The corners of cell c the root sees (within ``wedge`` with ``cone``) that a shortest
    path may bend at, as new roots, each kept only when it improves its key's best g."""
    rx, ry = st.roots[ri, 0], st.roots[ri, 1]
    bx, by, ax, ay = wedge
    tol = m.tol
    s0 = m.cell_start[c]
    n = m.cell_start[c + 1] - s0
    la, lb = math.hypot(ax, ay), math.hypot(bx, by)
    W = m.walls
    for i in range(n):
        e = s0 + i
        if not m.corner[e]:
            continue
        vx, vy = m.x[e], m.y[e]
        ux, uy = vx - rx, vy - ry
        dd = math.hypot(ux, uy)
        if dd <= tol:
            continue
        if cone:
            if bx * uy - by * ux < -_SIN_TOL * lb * dd or ax * uy - ay * ux > _SIN_TOL * la * dd:
                continue
        k = m.root_key[e]
        sig = 0
        if m.has_walls[k]:
            sp = (ux * (W[k, 1] - ry) - uy * (W[k, 0] - rx)) / dd
            sq = (ux * (W[k, 3] - ry) - uy * (W[k, 2] - rx)) / dd
            if (sp > tol and sq < -tol) or (sp < -tol and sq > tol):
                continue
            if sp > tol or sq > tol:
                sig = 1
            elif sp < -tol or sq < -tol:
                sig = -1
        g2 = g + dd
        if g2 < st.best[k] - 1e-12 * g2:
            st.best[k] = g2
            c0, c1, c2, c3 = ux, uy, 0.0, 0.0
            if sig != 0:
                a1x, a1y = W[k, 0] - vx, W[k, 1] - vy
                a2x, a2y = W[k, 2] - vx, W[k, 3] - vy
                t1 = sig * math.atan2(ux * a1y - uy * a1x, ux * a1x + uy * a1y)
                t2 = sig * math.atan2(ux * a2y - uy * a2x, ux * a2x + uy * a2y)
                if t1 <= t2:
                    wx, wy = a1x, a1y
                else:
                    wx, wy = a2x, a2y
                if sig > 0:
                    c0, c1, c2, c3 = ux, uy, wx, wy
                else:
                    c0, c1, c2, c3 = wx, wy, ux, uy
            r = st.sizes[2]
            st.sizes[2] = r + 1
            st.roots[r, 0], st.roots[r, 1] = vx, vy
            st.root_parent[r] = ri
            node = _node(st, g2, c0, c1, c2, c3, r, k, _TURN, sig)
            _push(st, g2 + math.hypot(q.gx - vx, q.gy - vy), g2, node)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _expand(m, q, st, i, start_cells):
    """Expand node ``i``: an interval node through its cell (not back across its entry
    edge), in the wedge from its root over the interval; a turning point into its fan, in
    its wedge if walls bound it (the start's node into ``start_cells``, without one),
    seeing the goal there.

    Returns ``(count, first, f)`` of an interval node's interval successors: the first is
    left off the heap when it is the only one, for the caller to hold.
    """
    g = st.value[i, 0]
    ri, rk, c, k = st.link[i, 0], st.link[i, 1], st.link[i, 2], st.link[i, 3]
    rx, ry = st.roots[ri, 0], st.roots[ri, 1]
    lx, ly, qx, qy = st.value[i, 1], st.value[i, 2], st.value[i, 3], st.value[i, 4]
    interval = c >= 0
    if interval:
        lo, hi, skip, cone = 0, 1, k, True
        wedge = (qx - rx, qy - ry, lx - rx, ly - ry)
    else:
        lo, hi, skip, cone = 0, start_cells.shape[0], -1, k != 0
        if rk >= 0:
            lo, hi = m.fan_start[rk], m.fan_start[rk + 1]
        wedge = (lx, ly, qx, qy)
    count, head, f_head = 0, -1, 0.0
    for j in range(lo, hi):
        # No array variable picks the cells: each would be reference-counted per expansion.
        cell = c if interval else m.fan_cells[j] if rk >= 0 else start_cells[j]
        if not interval and q.is_goal[cell]:
            goal = _node(st, g, 0.0, 0.0, 0.0, 0.0, ri, rk, _GOAL, 0)
            _push(st, g + math.hypot(q.gx - rx, q.gy - ry), g, goal)
        _turn(m, q, st, ri, g, cell, cone, wedge)
        count, head, f_head = _project(m, q, st, ri, rk, g, cell, skip, cone, wedge, interval)
    return count, head, f_head


@nb.njit(cache=True, error_model="numpy")
def _path(st, ri, bx, by, bend, gx, gy):
    m = 0
    i = ri
    while i >= 0:
        m += 1
        i = st.root_parent[i]
    extra = 1 if bend else 0
    out = np.empty((m + extra + 1, 2))
    i = ri
    k = m - 1
    while i >= 0:
        out[k, 0], out[k, 1] = st.roots[i, 0], st.roots[i, 1]
        k -= 1
        i = st.root_parent[i]
    if bend:
        out[m, 0], out[m, 1] = bx, by
    out[m + extra, 0], out[m + extra, 1] = gx, gy
    return out


@nb.njit(cache=True, error_model="numpy")
def _trace_rows(st, expanded):
    """``(root x, y, left x, y, right x, y, cell)`` of each expanded node; a turning point's
    interval is its root."""
    out = np.empty((len(expanded), 7))
    for j in range(len(expanded)):
        i = expanded[j]
        r = st.link[i, 0]
        c = st.link[i, 2]
        out[j, 0], out[j, 1] = st.roots[r, 0], st.roots[r, 1]
        if c == _TURN:
            out[j, 2], out[j, 3], out[j, 4], out[j, 5] = out[j, 0], out[j, 1], out[j, 0], \
                out[j, 1]
        else:
            for q in range(4):
                out[j, 2 + q] = st.value[i, 1 + q]
        out[j, 6] = c
    return out


@nb.njit(cache=True, error_model="numpy")
def _goal_path(st, q, i):
    """The path of goal node ``i``: through its root's chain, bent at an end of its
    interval when the goal is not in sight through it."""
    ri, c = st.link[i, 0], st.link[i, 2]
    rx, ry = st.roots[ri, 0], st.roots[ri, 1]
    lx, ly, qx, qy = st.value[i, 1], st.value[i, 2], st.value[i, 3], st.value[i, 4]
    bend = 0 if c == _GOAL else _through(rx, ry, lx, ly, qx, qy, q.gx, q.gy)[1]
    if bend == 1:
        return _path(st, ri, lx, ly, 1, q.gx, q.gy)
    if bend == 2:
        return _path(st, ri, qx, qy, 1, q.gx, q.gy)
    return _path(st, ri, 0.0, 0.0, 0, q.gx, q.gy)


@nb.njit(cache=True, error_model="numpy")
def _run(m, q, st, start_cells, budget, bound, trace, expanded):
    """Run the search until it ends, or until the pool has fewer than ``bound`` free rows.

    Returns ``(code, node)``: a status code and the goal node (-1 unless solved), or
    ``_FULL`` to be called again once the state has grown. The loop's own variables live
    in ``st.sizes`` between calls; ``st`` is never rebound here, so no reference counting
    runs per expansion.
    """
    expansions, held = st.sizes[3], st.sizes[4]
    code, goal = NO_PATH_CODE, -1
    while held >= 0 or st.sizes[0] > 0:
        if st.sizes[1] + bound >= st.value.shape[0]:
            code = _FULL
            break
        # A node whose expansion gave a single interval (a corridor cell) is expanded next
        # without a trip through the heap (after Cui et al.'s intermediate pruning). The
        # search only ends on popping a goal node, so a successor in a goal cell always goes
        # onto the heap.
        if held >= 0:
            i = held
            held = -1
        else:
            i, _, size = heap_pop(st.heap, st.sizes[0])
            st.sizes[0] = size
        g, rk, c = st.value[i, 0], st.link[i, 1], st.link[i, 2]
        if rk >= 0 and g > st.best[rk]:
            continue
        if c == _GOAL or (c >= 0 and q.is_goal[c]):
            code, goal = SOLVED_CODE, i
            break
        if rk >= 0 or c >= 0:  # the start's own node is no expansion of the search
            if budget >= 0 and expansions >= budget:
                code = BUDGET_CODE
                break
            expansions += 1
            if trace:
                expanded.append(i)
        count, head, f_head = _expand(m, q, st, i, start_cells)
        if c >= 0 and count == 1:
            # Only when it would be popped next anyway (up to ties): a corridor then costs
            # no heap operations, and the search expands the nodes it would otherwise.
            # Held regardless of f, it expands many nodes no best-first order would reach.
            if q.is_goal[st.link[head, 2]] or _behind(st.heap, st.sizes[0], f_head):
                _push(st, f_head, g, head)
            else:
                held = head
    st.sizes[3], st.sizes[4] = expansions, held
    return code, goal


@nb.njit(cache=True, error_model="numpy", inline="always")
def _near_segment(px, py, ax, ay, bx, by, tol):
    """Whether point p lies within ``tol`` of the segment a -> b."""
    ex, ey = bx - ax, by - ay
    d2 = ex * ex + ey * ey
    t = ((px - ax) * ex + (py - ay) * ey) / d2 if d2 > 0.0 else 0.0
    t = min(1.0, max(0.0, t))
    return math.hypot(px - (ax + t * ex), py - (ay + t * ey)) <= tol


@nb.njit(cache=True, error_model="numpy")
def _cells_around(m, px, py, hits):
    """The cells a query's end lies in, up to the mesh's tolerance: the cells point location
    found (``hits``), and every cell reached from them across a portal that passes within
    ``m.tol`` of p.

    An end on (or within the tolerance of) a portal, or on a vertex, is the root of
    intervals into every cell around it (Cui et al.'s start rule). Point location finds only
    the cell it falls in when it misses the portal by an ulp, and from there the portal lies
    on a line through the root and opens no interval, so the cell across would be reached
    only around the portal's ends, or not at all. Walking across portals rather than taking
    every cell near p keeps the two sides of a weld (obstacles touching at a vertex) apart,
    as the search does.
    """
    out = [hits[0]]
    for i in range(1, hits.shape[0]):
        out.append(hits[i])
    k = 0
    while k < len(out):
        c = out[k]
        k += 1
        s0, s1 = m.cell_start[c], m.cell_start[c + 1]
        for e in range(s0, s1):
            d = m.neighbour[e]
            # A linear scan: an end has a handful of cells around it.
            if d < 0 or d in out:
                continue
            e2 = e + 1 if e + 1 < s1 else s0
            if _near_segment(px, py, m.x[e], m.y[e], m.x[e2], m.y[e2], m.tol):
                out.append(d)
    return np.array(out, dtype=np.int64)


@nb.njit(cache=True, error_model="numpy")
def _search(m, sx, sy, s_hits, gx, gy, g_hits, budget, trace, bound):
    start_cells = _cells_around(m, sx, sy, s_hits)
    # The goal likewise: a node entering any cell around it can end the search.
    goal_cells = _cells_around(m, gx, gy, g_hits)
    is_goal = np.zeros(m.cell_start.shape[0] - 1, np.bool_)
    is_goal[goal_cells] = True
    q = _Query(gx, gy, is_goal, m.tin[goal_cells])
    need = 1
    for c in start_cells:
        need += 2 * (m.cell_start[c + 1] - m.cell_start[c]) + 1
    bound = max(bound, need)
    st = _new_search(max(1024, 2 * bound), m.fan_start.shape[0] - 1)
    # The start is root 0, of no key; its node, a turning point without a wedge, is
    # expanded first, into the start's cells.
    st.roots[0, 0], st.roots[0, 1] = sx, sy
    st.root_parent[0] = -1
    st.sizes[2] = 1
    st.sizes[4] = _node(st, 0.0, 0.0, 0.0, 0.0, 0.0, 0, -1, _TURN, 0)
    # Expanded nodes, recorded only on request: one branch per expansion otherwise.
    expanded = [0]
    expanded.pop()
    code, goal = _run(m, q, st, start_cells, budget, bound, trace, expanded)
    while code == _FULL:
        st = _grow(st, bound)
        code, goal = _run(m, q, st, start_cells, budget, bound, trace, expanded)
    path = _goal_path(st, q, goal) if code == SOLVED_CODE else np.empty((0, 2))
    # The start's node was no node of the search either.
    return code, path, st.sizes[3], st.sizes[1] - 1, _trace_rows(st, expanded)


@register
class Polyanya(MeshPlanner):
    """Optimal any-angle shortest paths on a navigation mesh (Polyanya).

    Parameters
    ----------
    pmap : PolygonMap
    mesh : NavMesh, optional
        The cells to search, covering ``pmap``'s free space: any convex cells that meet edge
        to edge (Polyanya's own meshes, trapezoids, triangles); by default
        ``NavMesh.from_pmap(pmap)``. A mesh whose area or bounds differ from the free
        space's raises :class:`~polyplan.InvalidMapError` (:meth:`NavMesh.for_planner`).

    Attributes
    ----------
    mesh : NavMesh
    build_stats : BuildStats
        ``extra["cells"]`` and ``extra["corners"]``, the turning points of the mesh.

    Examples
    --------
    >>> import polyplan
    >>> from polyplan.meshes.polyanya import Polyanya
    >>> pmap = polyplan.datasets.load("office")
    >>> res = Polyanya(pmap).query((2.0, 2.0), (27.0, 17.0))
    >>> best = polyplan.VisibilityGraph(pmap).query((2.0, 2.0), (27.0, 17.0))
    >>> bool(abs(res.length - best.length) <= 1e-9 * best.length)
    True
    """

    name: ClassVar[str] = "polyanya"
    optimal: ClassVar[bool] = True
    any_angle: ClassVar[bool] = True
    incremental: ClassVar[bool] = False

    def __init__(self, pmap: PolygonMap, *, mesh: NavMesh | None = None) -> None:
        super().__init__(pmap)
        t0 = time.perf_counter()
        self.mesh = NavMesh.for_planner(pmap, mesh)
        self._tables: MeshTables = mesh_tables(self.mesh)
        t = self._tables
        # The most nodes one expansion makes: a turning point's fan, per cell the goal node,
        # an interval per portal and a root per corner (an interval node makes fewer).
        sizes = np.diff(t.cell_start)
        fans = np.add.reduceat(2 * sizes[t.fan_cells] + 1, t.fan_start[:-1]) \
            if t.n_keys else np.zeros(1, np.int64)
        self._bound = int(fans.max())
        self.build_stats = BuildStats.since(
            t0, nodes=len(self.mesh.vertices), edges=len(t.x), cells=self.mesh.n_cells,
            corners=t.n_corners)

    def __repr__(self) -> str:
        return f"Polyanya({self.pmap!r}) with {self.mesh!r}"

    # -- the search --------------------------------------------------------------------------

    def query(self, start: Any, goal: Any, *, max_expansions: int | None = None,
              trace: bool = False) -> PlanResult:
        """Shortest path from ``start`` to ``goal``.

        The search itself is compiled with numba.

        Parameters
        ----------
        start, goal : (x, y)
            Points in the closed free space.
        max_expansions : int, optional
            Stop with ``Status.BUDGET_EXHAUSTED`` after this many node expansions.
        trace : bool, default False
            Also record the search nodes expanded, in expansion order, in ``stats.extra``:
            ``"expanded"``, a float ndarray of shape (N, 6), one row ``(root_x, root_y,
            left_x, left_y, right_x, right_y)`` per node (the root and the interval's end
            points, left and right as seen from the root), and ``"expanded_cells"``, an int
            ndarray of shape (N,), the cell each interval opens into. A node whose cell is -1
            is a turning point expanded into the cells around it; its interval is the root
            itself. N equals ``stats.expansions``; a query answered by the straight segment
            expands nothing (N = 0).

        Returns
        -------
        PlanResult
            ``SOLVED`` with the shortest path (the straight segment when start sees goal),
            or ``NO_PATH``.

        Examples
        --------
        >>> import polyplan
        >>> pa = Polyanya(polyplan.datasets.load("office"))
        >>> res = pa.query((2.0, 2.0), (27.0, 17.0), trace=True)
        >>> nodes = res.stats.extra["expanded"]
        >>> nodes.shape == (res.stats.expansions, 6)
        True
        """
        return self._query(start, goal, max_expansions, trace=check_flag("trace", trace))

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int, trace: bool = False) -> Plan:
        sx, sy = float(s[0]), float(s[1])
        gx, gy = float(t[0]), float(t[1])
        extra: dict[str, Any] = {}
        if trace:
            extra["expanded"] = np.empty((0, 6))
            extra["expanded_cells"] = np.empty(0, dtype=np.int64)
        _, hits = self.mesh.locate_ends(s, t, self.pmap)
        if (sx, sy) == (gx, gy) or self.pmap.segments_free(s, t)[0]:
            return Plan.straight(s, t, **extra)
        code, pts, exp, gen, rows = _search(
            self._tables, sx, sy, np.array(hits[0], dtype=np.int64), gx, gy,
            np.array(hits[1], dtype=np.int64), budget, bool(trace), self._bound)
        if trace:
            extra["expanded"] = rows[:, :6].copy()
            extra["expanded_cells"] = rows[:, 6].astype(np.int64)
        status = Status.from_code(code)
        path = np.array(pts, dtype=float).reshape(-1, 2) if status is Status.SOLVED else None
        return Plan(status, path, int(exp), int(gen), extra)
