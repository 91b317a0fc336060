"""Point location in a navigation mesh: a bucket grid over the cells and compiled tests.

The mesh's bounding box is cut into about as many square-ish buckets as there are cells;
each bucket lists, in increasing order, the cells whose bounding box (grown by the location
tolerance) overlaps it. A point is tested only against the cells of its own bucket: first
for containment in the closed convex cell (every edge's orientation test at least zero,
where a test within its rounding error bound counts as zero, so a point on a shared edge or
vertex is in every cell around it), and when no cell holds it, for a distance of at most the
tolerance to a cell. That is the rule :meth:`NavMesh.locate` documents; locating the two
ends of a query costs a few microseconds, where a spatial-tree query of shapely points cost
about fifty.

Examples
--------
>>> import numpy as np
>>> verts = np.array([(0, 0), (2, 0), (2, 2), (0, 2)], float)
>>> flat, start = np.array([0, 1, 2, 0, 2, 3]), np.array([0, 3, 6])
>>> loc = build_locator(verts, flat, start, 1e-9)
>>> best, ptr, hits = locate_points(loc, np.array([[1.5, 0.5], [1.0, 1.0], [3.0, 3.0]]))
>>> best.tolist(), hits[ptr[1]:ptr[2]].tolist()
([0, 0, -1], [0, 1])
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from polyplan.kernels.arrays import grown

__all__ = ["Locator", "build_locator", "locate_points", "locate_point"]

# Relative error bound of a 2-D orientation determinant in doubles (Shewchuk's first
# static filter, rounded up): below it the sign is not known, and the point counts as on
# the edge's line.
_ORIENT_EPS = 3.4e-16


class Locator(NamedTuple):
    """The bucket grid of a mesh and the cell table its tests read."""

    x0: float
    y0: float
    inv_w: float  #: buckets per map unit along x
    inv_h: float
    nx: int
    ny: int
    ptr: np.ndarray  #: int (nx * ny + 1,): bucket b lists cells[ptr[b]:ptr[b + 1]]
    cells: np.ndarray  #: int: cell ids, increasing within each bucket
    vertices: np.ndarray  #: float (V, 2)
    flat: np.ndarray  #: int: the cells' vertex ids, cell after cell
    start: np.ndarray  #: int (n_cells + 1,): cell c is flat[start[c]:start[c + 1]]
    tol: float


def build_locator(vertices: np.ndarray, flat: np.ndarray, start: np.ndarray,
                  tol: float) -> Locator:
    """The :class:`Locator` of a mesh given as its vertex table and its cell table
    (counter-clockwise convex cells), locating to ``tol``."""
    n = len(start) - 1
    if n <= 0:
        empty = np.zeros(1, np.int64)
        return Locator(0.0, 0.0, 1.0, 1.0, 1, 1, np.zeros(2, np.int64), empty[:0],
                       np.asarray(vertices, float), flat, start, tol)
    pts = vertices[flat]
    owner = np.repeat(np.arange(n), np.diff(start))
    lo = np.full((n, 2), np.inf)
    hi = np.full((n, 2), -np.inf)
    np.minimum.at(lo, owner, pts)
    np.maximum.at(hi, owner, pts)
    lo -= tol
    hi += tol
    x0, y0 = lo.min(axis=0)
    x1, y1 = hi.max(axis=0)
    w, h = max(x1 - x0, tol), max(y1 - y0, tol)
    # About one bucket per cell, in the box's aspect ratio.
    nx = max(1, min(4096, int(round(np.sqrt(n * w / h)))))
    ny = max(1, min(4096, int(round(n / nx))))
    inv_w, inv_h = nx / w, ny / h
    ix0 = np.clip(((lo[:, 0] - x0) * inv_w).astype(np.int64), 0, nx - 1)
    ix1 = np.clip(((hi[:, 0] - x0) * inv_w).astype(np.int64), 0, nx - 1)
    iy0 = np.clip(((lo[:, 1] - y0) * inv_h).astype(np.int64), 0, ny - 1)
    iy1 = np.clip(((hi[:, 1] - y0) * inv_h).astype(np.int64), 0, ny - 1)
    ptr, cells = _fill_buckets(ix0, ix1, iy0, iy1, nx, ny)
    return Locator(float(x0), float(y0), float(inv_w), float(inv_h), nx, ny, ptr, cells,
                   np.ascontiguousarray(vertices, dtype=np.float64),
                   np.ascontiguousarray(flat, dtype=np.int64),
                   np.ascontiguousarray(start, dtype=np.int64), float(tol))


@nb.njit(cache=True)
def _fill_buckets(ix0, ix1, iy0, iy1, nx, ny):
    count = np.zeros(nx * ny + 1, np.int64)
    for c in range(ix0.shape[0]):
        for iy in range(iy0[c], iy1[c] + 1):
            for ix in range(ix0[c], ix1[c] + 1):
                count[iy * nx + ix + 1] += 1
    ptr = np.cumsum(count)
    fill = ptr[:-1].copy()
    cells = np.empty(ptr[-1], np.int64)
    for c in range(ix0.shape[0]):  # cells in increasing order, so each bucket is sorted
        for iy in range(iy0[c], iy1[c] + 1):
            for ix in range(ix0[c], ix1[c] + 1):
                b = iy * nx + ix
                cells[fill[b]] = c
                fill[b] += 1
    return ptr, cells


@nb.njit(cache=True, inline="always")
def _holds(vertices, flat, lo, hi, px, py):
    """Whether the closed convex counter-clockwise cell ``flat[lo:hi]`` holds the point."""
    for i in range(lo, hi):
        a = flat[i]
        b = flat[i + 1] if i + 1 < hi else flat[lo]
        ax, ay = vertices[a, 0], vertices[a, 1]
        left = (vertices[b, 0] - ax) * (py - ay)
        right = (vertices[b, 1] - ay) * (px - ax)
        if left - right < -_ORIENT_EPS * (abs(left) + abs(right)):
            return False
    return True


@nb.njit(cache=True, inline="always")
def _near(vertices, flat, lo, hi, px, py, tol):
    """Whether the point lies within ``tol`` of the boundary of cell ``flat[lo:hi]``."""
    t2 = tol * tol
    for i in range(lo, hi):
        a = flat[i]
        b = flat[i + 1] if i + 1 < hi else flat[lo]
        ax, ay = vertices[a, 0], vertices[a, 1]
        dx, dy = vertices[b, 0] - ax, vertices[b, 1] - ay
        L = dx * dx + dy * dy
        t = 0.0 if L == 0.0 else ((px - ax) * dx + (py - ay) * dy) / L
        t = min(1.0, max(0.0, t))
        ex, ey = ax + t * dx - px, ay + t * dy - py
        if ex * ex + ey * ey <= t2:
            return True
    return False


@nb.njit(cache=True, inline="always")
def _bucket(x0, y0, inv_w, inv_h, nx, ny, px, py):
    """The bucket of point ``(px, py)``, -1 outside the grid."""
    fx = (px - x0) * inv_w
    fy = (py - y0) * inv_h
    if fx >= 0.0 and fy >= 0.0 and fx < nx + 1e-9 and fy < ny + 1e-9:
        return min(int(fy), ny - 1) * nx + min(int(fx), nx - 1)
    return -1


@nb.njit(cache=True)
def locate_point(x0, y0, inv_w, inv_h, nx, ny, ptr, bcells, vertices, flat, start, tol,
                 px, py):
    """The smallest cell holding one point, -1 for none: ``best`` of :func:`locate_points`,
    for a kernel that locates its own point (a :class:`Locator`'s fields, then the point)."""
    b = _bucket(x0, y0, inv_w, inv_h, nx, ny, px, py)
    if b < 0:
        return -1
    # The bucket lists its cells in increasing order, so the first hit is the smallest.
    for j in range(ptr[b], ptr[b + 1]):
        c = bcells[j]
        if _holds(vertices, flat, start[c], start[c + 1], px, py):
            return c
    for j in range(ptr[b], ptr[b + 1]):
        c = bcells[j]
        if _near(vertices, flat, start[c], start[c + 1], px, py, tol):
            return c
    return -1


@nb.njit(cache=True)
def _locate(x0, y0, inv_w, inv_h, nx, ny, ptr, bcells, vertices, flat, start, tol, pts):
    n = pts.shape[0]
    best = np.full(n, -1, np.int64)
    hptr = np.zeros(n + 1, np.int64)
    hits = np.empty(8 * n + 8, np.int64)
    k = 0
    for i in range(n):
        px, py = pts[i, 0], pts[i, 1]
        b = _bucket(x0, y0, inv_w, inv_h, nx, ny, px, py)
        if b >= 0:
            first = k
            for pass_ in range(2):
                for j in range(ptr[b], ptr[b + 1]):
                    c = bcells[j]
                    lo, hi = start[c], start[c + 1]
                    ok = _holds(vertices, flat, lo, hi, px, py) if pass_ == 0 else \
                        _near(vertices, flat, lo, hi, px, py, tol)
                    if ok:
                        if k == hits.shape[0]:
                            hits = grown(hits, 2 * k, k)
                        hits[k] = c
                        k += 1
                if k > first:
                    break
            if k > first:
                best[i] = hits[first]
        hptr[i + 1] = k
    return best, hptr, hits[:k]


def locate_points(loc: Locator, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Locate float points ``pts`` of shape (N, 2): ``(best, ptr, hits)``, where ``best[i]``
    is the smallest cell holding point ``i`` (-1 for none) and ``hits[ptr[i]:ptr[i + 1]]``
    every cell holding it, in increasing order."""
    return _locate(loc.x0, loc.y0, loc.inv_w, loc.inv_h, loc.nx, loc.ny, loc.ptr, loc.cells,
                   loc.vertices, loc.flat, loc.start, loc.tol, pts)
