"""The exact segment-blocking predicate over a uniform grid of boundary edges, compiled.

A segment is blocked when it meets the *interior* of an obstacle (or leaves the boundary);
touching a vertex, grazing an edge or running along it is allowed, because free space is
closed. For a segment whose end points lie in closed free space this happens exactly when

1. it crosses an edge properly (interiors of both meet at one point), or
2. it passes through, or starts at, a vertex and one of its rays from that vertex points
   strictly into the obstacle's wedge at that vertex, or
3. it starts on the open interior of an edge and heads strictly to the edge's obstacle side.

Rings are oriented with free space on the left of every edge ``c -> d``; each vertex ``c`` is
the start of exactly one edge, so storing its predecessor ``p`` with the edge gives the wedge.
Every "is this zero?" question is asked as a distance compared with one tolerance.

The edges are bucketed in a uniform grid; a segment walks its cells in order from its start
(Amanatides-Woo traversal) and stops at the first blocking edge, which keeps the test cheap
for the many long, blocked candidate segments of a visibility graph. The kernels take the
index as one :class:`SegmentArrays` (built by :class:`polyplan.maps.SegmentIndex`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

__all__ = ["SegmentArrays", "build_edge_grid", "clamped_cell", "edge_blocks", "first_blocking_edge",
           "segment_blocked", "segments_free"]


class SegmentArrays(NamedTuple):
    """The arrays of a segment index, as the compiled predicates take them.

    Attributes
    ----------
    edges : float ndarray of shape (E, 6)
        One row ``(cx, cy, dx, dy, px, py)`` per edge ``c -> d`` with ``p`` the vertex
        before ``c`` on its ring.
    start, items : int64 ndarrays
        The grid's buckets: the edges of cell ``k`` are ``items[start[k]:start[k + 1]]``.
    grid : float ndarray of shape (6,)
        ``(x0, y0, cell width, cell height, nx, ny)``.
    tol : float
        Absolute distance tolerance of every test.
    """

    edges: np.ndarray
    start: np.ndarray
    items: np.ndarray
    grid: np.ndarray
    tol: float


@nb.njit(cache=True)
def _ray_enters(cx, cy, px, py, dx, dy, rx, ry, tol):
    """Whether ray ``r`` from vertex ``c`` points strictly into the obstacle wedge at ``c``.

    The obstacle wedge runs counter-clockwise from ``p - c`` to ``d - c``.
    """
    ax, ay = px - cx, py - cy  # towards the previous vertex
    bx, by = dx - cx, dy - cy  # towards the next vertex
    la = math.hypot(ax, ay)
    lb = math.hypot(bx, by)
    # Signed distances of the point c + r from the two edge lines.
    s_a = (ax * ry - ay * rx) / la
    s_b = (rx * by - ry * bx) / lb
    if ax * by - ay * bx > 0.0:
        # Convex obstacle corner: inside iff strictly left of p-c and strictly right of d-c.
        return s_a > tol and s_b > tol
    # Reflex obstacle corner: the free wedge (from d-c to p-c) is convex; outside it is inside.
    return s_b > tol or s_a > tol


@nb.njit(cache=True)
def edge_blocks(ax, ay, bx, by, L, cx, cy, dx, dy, px, py, tol):
    """Whether boundary edge ``c -> d`` (``p`` the vertex before ``c`` on its ring) blocks
    the segment ``a -> b`` of length ``L``: a proper crossing, the segment entering the
    obstacle through vertex ``c``, or an end of the segment inside the edge with the rest of
    it on the obstacle's side; touching within ``tol`` is free. The one predicate behind every
    segment test here."""
    ux, uy = bx - ax, by - ay
    s1 = (ux * (cy - ay) - uy * (cx - ax)) / L
    s2 = (ux * (dy - ay) - uy * (dx - ax)) / L
    ex, ey = dx - cx, dy - cy
    le = math.hypot(ex, ey)
    s3 = (ex * (ay - cy) - ey * (ax - cx)) / le
    s4 = (ex * (by - cy) - ey * (bx - cx)) / le
    if abs(s1) <= tol:
        s1 = 0.0
    if abs(s2) <= tol:
        s2 = 0.0
    if abs(s3) <= tol:
        s3 = 0.0
    if abs(s4) <= tol:
        s4 = 0.0
    # 1. proper crossing
    if s1 * s2 < 0.0 and s3 * s4 < 0.0:
        return True
    # 2. vertex c lies on the segment
    if s1 == 0.0:
        t = (ux * (cx - ax) + uy * (cy - ay)) / L
        if t >= -tol and t <= L + tol:
            if t > tol:
                if _ray_enters(cx, cy, px, py, dx, dy, -ux, -uy, tol):
                    return True
            if t < L - tol:
                if _ray_enters(cx, cy, px, py, dx, dy, ux, uy, tol):
                    return True
    # 3. an end point lies on the open interior of the edge
    if s3 == 0.0 and s4 < 0.0:
        t = (ex * (ax - cx) + ey * (ay - cy)) / le
        if t > tol and t < le - tol:
            return True
    if s4 == 0.0 and s3 < 0.0:
        t = (ex * (bx - cx) + ey * (by - cy)) / le
        if t > tol and t < le - tol:
            return True
    return False


@nb.njit(cache=True, inline="always")
def clamped_cell(v, origin, size, n):
    """The index along one axis of the edge grid's cell that coordinate ``v`` falls in (cells
    of ``size`` from ``origin``, ``n`` of them), clamped to the grid: the one rule by which
    edges are bucketed and every kernel that walks the grid finds its cells."""
    return min(max(int(math.floor((v - origin) / size)), 0), n - 1)


@nb.njit(cache=True)
def build_edge_grid(ex0, ey0, ex1, ey1, x0, y0, cw, ch, nx, ny, tol):
    """Bucket edges ``(ex0, ey0) -> (ex1, ey1)`` (each grown by ``tol``) into the cells of
    an ``nx`` x ``ny`` grid of ``cw`` x ``ch`` cells from ``(x0, y0)``; returns
    ``(start, items)``."""
    m = ex0.shape[0]
    lo_x = np.empty(m, np.int64)
    hi_x = np.empty(m, np.int64)
    lo_y = np.empty(m, np.int64)
    hi_y = np.empty(m, np.int64)
    counts = np.zeros(nx * ny + 1, np.int64)
    for e in range(m):
        lo_x[e] = clamped_cell(min(ex0[e], ex1[e]) - tol, x0, cw, nx)
        hi_x[e] = clamped_cell(max(ex0[e], ex1[e]) + tol, x0, cw, nx)
        lo_y[e] = clamped_cell(min(ey0[e], ey1[e]) - tol, y0, ch, ny)
        hi_y[e] = clamped_cell(max(ey0[e], ey1[e]) + tol, y0, ch, ny)
        for iy in range(lo_y[e], hi_y[e] + 1):
            for ix in range(lo_x[e], hi_x[e] + 1):
                counts[iy * nx + ix + 1] += 1
    start = np.cumsum(counts)
    fill = start[:-1].copy()
    items = np.empty(start[-1], np.int64)
    for e in range(m):
        for iy in range(lo_y[e], hi_y[e] + 1):
            for ix in range(lo_x[e], hi_x[e] + 1):
                k = iy * nx + ix
                items[fill[k]] = e
                fill[k] += 1
    return start, items


@nb.njit(cache=True)
def _cell_first_blocker(seg, k, ax, ay, bx, by, L):
    E = seg.edges
    for q in range(seg.start[k], seg.start[k + 1]):
        e = seg.items[q]
        if edge_blocks(ax, ay, bx, by, L, E[e, 0], E[e, 1], E[e, 2], E[e, 3],
                       E[e, 4], E[e, 5], seg.tol):
            return e
    return -1


@nb.njit(cache=True)
def first_blocking_edge(seg, ax, ay, bx, by):
    """Index of the first edge, in walk order from ``a``, that blocks segment a-b; -1 if
    none does (end points in closed free space). The index tells Minimal Construct which
    ring to insert."""
    tol = seg.tol
    L = math.hypot(bx - ax, by - ay)
    if L <= tol:
        return -1
    grid = seg.grid
    x0, y0, cw, ch = grid[0], grid[1], grid[2], grid[3]
    nx, ny = int(grid[4]), int(grid[5])
    fx, fy = (ax - x0) / cw, (ay - y0) / ch
    gx, gy = (bx - x0) / cw, (by - y0) / ch
    ix = min(max(int(math.floor(fx)), 0), nx - 1)
    iy = min(max(int(math.floor(fy)), 0), ny - 1)
    jx = min(max(int(math.floor(gx)), 0), nx - 1)
    jy = min(max(int(math.floor(gy)), 0), ny - 1)
    dx, dy = gx - fx, gy - fy
    if dx > 0:
        sx, tdx, tmx = 1, 1.0 / dx, (ix + 1 - fx) / dx
    elif dx < 0:
        sx, tdx, tmx = -1, -1.0 / dx, (fx - ix) / -dx
    else:
        sx, tdx, tmx = 0, np.inf, np.inf
    if dy > 0:
        sy, tdy, tmy = 1, 1.0 / dy, (iy + 1 - fy) / dy
    elif dy < 0:
        sy, tdy, tmy = -1, -1.0 / dy, (fy - iy) / -dy
    else:
        sy, tdy, tmy = 0, np.inf, np.inf
    for _ in range(nx + ny + 2):
        e = _cell_first_blocker(seg, iy * nx + ix, ax, ay, bx, by, L)
        if e >= 0:
            return e
        if ix == jx and iy == jy:
            return -1
        if tmx < tmy:
            ix += sx
            tmx += tdx
        else:
            iy += sy
            tmy += tdy
        if ix < 0 or ix >= nx or iy < 0 or iy >= ny:
            break
    # Rounding walked the traversal off its path; the end cell is still owed a test.
    return _cell_first_blocker(seg, jy * nx + jx, ax, ay, bx, by, L)


@nb.njit(cache=True)
def segment_blocked(seg, ax, ay, bx, by):
    """Whether segment a-b meets an obstacle's interior (end points in closed free space)."""
    return first_blocking_edge(seg, ax, ay, bx, by) >= 0


@nb.njit(cache=True)
def segments_free(seg, A, B):
    """Bool array (N,): segment ``A[i] -> B[i]`` meets no obstacle's interior."""
    n = A.shape[0]
    out = np.empty(n, np.bool_)
    for i in range(n):
        out[i] = not segment_blocked(seg, A[i, 0], A[i, 1], B[i, 0], B[i, 1])
    return out
