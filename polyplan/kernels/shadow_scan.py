"""The shadow-casting visibility scan over a map's edge grid, compiled.

From a point or corner ``o``, :func:`scan` lists the corners ``o`` may see. The cells of the
edge grid (:class:`~polyplan.kernels.segments.SegmentArrays`), and a pyramid of blocks of
cells above them (:class:`ScanCells`, made by :func:`scan_cells`), are visited in order of
distance from ``o``; every boundary edge met casts its angular shadow once all of it is
nearer than what it could hide, and what lies in shadow is skipped. So a scan costs what
``o`` sees, not the size of the map. Shadows are shrunk by a margin
(:data:`MARGIN_TOLERANCES` tolerances), so the scan errs only towards reporting too much:
what it reports must still be confirmed by the exact segment test of
:mod:`polyplan.kernels.segments`, and a corner that ``o`` sees is never left out.

Two planners run it: Minimal Construct joins each node it expands to the corners the node
sees, within a bound on ``f`` (:class:`View`), and the visibility graph builds each
corner's row of its edges with one unbounded scan from the corner.

Examples
--------
>>> import numpy as np, polyplan
>>> from polyplan.kernels.shadow_scan import Corners, View, new_scan, scan, scan_cells
>>> pmap = polyplan.PolygonMap([(0, 0), (10, 0), (10, 10), (0, 10)],
...                            [[(4, 4), (6, 4), (6, 6), (4, 6)]])
>>> corners = np.flatnonzero(pmap.convex)
>>> seg, rings = pmap.segment_index.arrays, pmap.ring_arrays
>>> cells = scan_cells(rings.vertices, corners, seg)
>>> o = (1.0, 5.0)  # a point, not a corner: ov = -1, and no goal (t = o, done = -inf)
>>> view = View(o[0], o[1], -1, o[0], o[1], o[0], o[1], 0.0, -np.inf, np.inf)
>>> sc = new_scan()
>>> n, _ = scan(view, rings, Corners(pmap.convex), cells, seg, 1e5 * pmap.tolerance, sc)
>>> sorted(rings.vertices[c].tolist() for c in sc.out[:n] if c >= 0)
[[4.0, 4.0], [4.0, 6.0]]
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from polyplan.kernels.arrays import grown
from polyplan.kernels.geometry import tangent_at
from polyplan.kernels.heap import heap_grow, heap_new, heap_pop, heap_push
from polyplan.kernels.segments import clamped_cell

__all__ = ["MARGIN_TOLERANCES", "Corners", "ScanCells", "ScanScratch", "View", "grown_scan",
           "new_scan", "scan", "scan_cells"]

# Event kinds of a scan, stored as the heap's second key: on equal distance the larger
# leaves first, so a shadow that is due is cast before the cell or corner it may hide.
_PIECE, _CELL, _ITEM = 2.0, 1.0, 0.0

#: The scans' margin, in tolerances: shadows are shrunk, and delayed, by this many, far
#: enough from every contact the exact predicate calls free (grazing a corner, running along
#: an edge) that rounding cannot turn a free segment into a shadowed one. 1e5 tolerances is
#: 1e-4 of the extent; a ray that crosses a shadowing edge then does so at an angle whose
#: sine is at least 1e-4, so its end lies more than 1e-8 of the extent (ten tolerances) past
#: the edge's line.
MARGIN_TOLERANCES = 1e5

# How far (in pseudo-angle) a shadow reaches past a vertex through which every ray enters
# the obstacle: a thousand times the rounding of a direction, and far below the angle
# (tolerance / extent) at which a segment could pass such a vertex on the free side.
_HAIR = 1e-12


class Corners(NamedTuple):
    """What :func:`scan` needs to know of the vertices beyond the rings (any named tuple with
    this field will do: Minimal Construct passes its own)."""

    is_corner: np.ndarray  # (V,) bool: the vertex is a corner that points into free space


class ScanCells(NamedTuple):
    """The corners by cell of the edge index, and a pyramid of blocks over its cells: what
    the scans walk (made by :func:`scan_cells`, in linear time)."""

    ptr: np.ndarray  # (cells + 1,) the corners in cell k are corners[ptr[k]:ptr[k + 1]]
    corners: np.ndarray
    blocks: np.ndarray  # edges and corners in each block of 2^l x 2^l cells, level by level:
    off: np.ndarray  # level l holds blocks[off[l]:off[l + 1]], rows of w[l] blocks; the
    w: np.ndarray  # top level is one block


class View(NamedTuple):
    """One scan's question: what does ``o`` (map vertex ``ov``, or -1), reached from ``f``
    at cost ``g``, see whose ``f`` through ``o`` (``g + |oc| + |ct|``) lies in
    ``(done, upto]``?"""

    ox: float
    oy: float
    ov: int
    fx: float
    fy: float
    tx: float
    ty: float
    g: float
    done: float
    upto: float


class ScanScratch(NamedTuple):
    """Scratch of the visibility scans of one query (reused from scan to scan, and grown
    by :func:`grown_scan` when a scan runs out of room). Make it with :func:`new_scan`: a
    scan seeds its events and shadows before it checks for room, so it needs at least that
    much."""

    events: np.ndarray  # the scan's heap of blocks, shadows and corners
    pa: np.ndarray  # shadow of piece i: the counter-clockwise arc from pa[i] ...
    pb: np.ndarray  # ... to pb[i]
    lo: np.ndarray  # the shadow cast so far: disjoint intervals [lo[i], hi[i]], sorted (a
    # direction strictly inside one is dark)
    hi: np.ndarray
    out: np.ndarray  # corners seen (vertex ids; -1 is the goal)
    count: np.ndarray  # (scans made,)


# -- the shadow: a sorted set of disjoint open intervals of direction --------------------------
# Directions are *pseudo-angles* in [0, 4): monotone in the true angle counter-clockwise
# from +x (so every order and containment test is the same), without a trigonometric call.


@nb.njit(cache=True, inline="always")
def _ang(dx, dy):
    """Pseudo-angle of direction ``(dx, dy)`` in [0, 4); it grows at most as fast as the
    true angle (at least half as fast), so shrinking an arc by ``d`` in it shrinks the true
    arc by at least ``d``."""
    s = abs(dx) + abs(dy)
    if s == 0.0:
        return 0.0
    r = dx / s
    return 1.0 - r if dy >= 0.0 else 3.0 + r


@nb.njit(cache=True, inline="always")
def _lower_bound(arr, k, a):
    """The first index ``i < k`` with ``arr[i] >= a`` (``k`` if none) in sorted ``arr``."""
    i, j = 0, k
    while i < j:
        mid = (i + j) >> 1
        if arr[mid] < a:
            i = mid + 1
        else:
            j = mid
    return i


@nb.njit(cache=True, inline="always")
def _inside(lo, hi, k, a, b):
    """Whether ``[a, b]`` lies strictly inside one interval of the set."""
    i = _lower_bound(lo, k, a)
    return i > 0 and hi[i - 1] > b


@nb.njit(cache=True, inline="always")
def _arc_inside(lo, hi, k, a, b):
    """Whether the counter-clockwise arc from ``a`` to ``b`` lies strictly inside the set."""
    if a <= b:
        return _inside(lo, hi, k, a, b)
    return _inside(lo, hi, k, a, 4.0) and _inside(lo, hi, k, 0.0, b)


@nb.njit(cache=True, inline="always")
def _in_arc(t, a, b):
    """Whether direction ``t`` lies strictly inside the counter-clockwise arc from a to b."""
    if a <= b:
        return a < t < b
    return t > a or t < b


@nb.njit(cache=True)
def _add_interval(lo, hi, k, a, b):
    """Add the interval ``[a, b]`` to the set, merging what it overlaps or touches; returns
    the new size (the arrays need a free slot).

    Touching intervals merge because the end of a shadow is itself dark: a piece's end is
    a point inside an edge or a vertex where a ray enters the obstacle. Merged, the
    directions between two pieces that meet leave no thin ray of light behind a wall. The
    tests stay strict (a direction on an interval's end counts as lit), which errs towards
    light.
    """
    first = _lower_bound(hi, k, a)
    last = first
    while last < k and lo[last] <= b:
        a = min(a, lo[last])
        b = max(b, hi[last])
        last += 1
    if last == first:
        for q in range(k, first, -1):
            lo[q] = lo[q - 1]
            hi[q] = hi[q - 1]
        lo[first], hi[first] = a, b
        return k + 1
    lo[first], hi[first] = a, b
    gone = last - first - 1
    if gone:
        for q in range(last, k):
            lo[q - gone] = lo[q]
            hi[q - gone] = hi[q]
    return k - gone


@nb.njit(cache=True)
def _add_arc(lo, hi, k, a, b):
    """Add the counter-clockwise arc from ``a`` to ``b`` (the arrays need two free slots);
    one across the seam at 0 is split, its halves reaching past the seam so that the strict
    tests hold on it. Returns the new size."""
    if a <= b:
        return _add_interval(lo, hi, k, a, b)
    k = _add_interval(lo, hi, k, a, 5.0)
    return _add_interval(lo, hi, k, -1.0, b)


@nb.njit(cache=True)
def _cell_arc(ox, oy, xl, xh, yl, yh):
    """The directions from ``o`` (outside the rectangle) that meet it: the counter-clockwise
    arc from its clockwise-most corner to its counter-clockwise-most one."""
    if ox < xl:
        if oy < yl:
            return _ang(xh - ox, yl - oy), _ang(xl - ox, yh - oy)
        if oy > yh:
            return _ang(xl - ox, yl - oy), _ang(xh - ox, yh - oy)
        return _ang(xl - ox, yl - oy), _ang(xl - ox, yh - oy)
    if ox > xh:
        if oy < yl:
            return _ang(xh - ox, yh - oy), _ang(xl - ox, yl - oy)
        if oy > yh:
            return _ang(xl - ox, yh - oy), _ang(xh - ox, yl - oy)
        return _ang(xh - ox, yh - oy), _ang(xh - ox, yl - oy)
    if oy < yl:
        return _ang(xh - ox, yl - oy), _ang(xl - ox, yl - oy)
    return _ang(xl - ox, yh - oy), _ang(xh - ox, yh - oy)


# -- the scan ---------------------------------------------------------------------------------


@nb.njit(cache=True)
def new_scan():
    """Fresh scratch for scans, with the least room a scan needs (reuse it from scan to
    scan)."""
    return ScanScratch(heap_new(256), np.empty(64), np.empty(64), np.empty(32), np.empty(32),
                 np.empty(64, np.int64), np.zeros(1, np.int64))


@nb.njit(cache=True)
def grown_scan(sc):
    """The scratch with twice the room in each buffer (a scan that ran out of room is run
    again on it)."""
    return ScanScratch(heap_grow(sc.events), _doubled(sc.pa), _doubled(sc.pb),
                       _doubled(sc.lo), _doubled(sc.hi), _doubled(sc.out), sc.count)


@nb.njit(cache=True)
def _doubled(a):
    return grown(a, 2 * a.shape[0], a.shape[0])


@nb.njit(cache=True)
def _gap2(ox, oy, xl, xh, yl, yh):
    """Squared distance from ``o`` to the rectangle (0 inside)."""
    dx = max(xl - ox, ox - xh, 0.0)
    dy = max(yl - oy, oy - yh, 0.0)
    return dx * dx + dy * dy


@nb.njit(cache=True)
def scan_cells(V, corners, seg):
    """The :class:`ScanCells` of a map: its corners bucketed by the edge grid's cells (floor of
    the offset, clamped, as the scan's cells), and the edges and corners summed over blocks
    of 2 x 2, 4 x 4, ... cells, up to one block."""
    grid = seg.grid
    x0, y0, cw, ch = grid[0], grid[1], grid[2], grid[3]
    nx, ny = int(grid[4]), int(grid[5])
    m = corners.shape[0]
    cell = np.empty(m, np.int64)
    ptr = np.zeros(nx * ny + 1, np.int64)
    for i in range(m):
        c = corners[i]
        ix = clamped_cell(V[c, 0], x0, cw, nx)
        iy = clamped_cell(V[c, 1], y0, ch, ny)
        cell[i] = iy * nx + ix
        ptr[cell[i] + 1] += 1
    for k in range(nx * ny):
        ptr[k + 1] += ptr[k]
    fill = ptr[:-1].copy()
    items = np.empty(m, np.int64)
    for i in range(m):
        items[fill[cell[i]]] = corners[i]
        fill[cell[i]] += 1
    levels = 1
    w, h = nx, ny
    while w * h > 1:
        w, h = (w + 1) // 2, (h + 1) // 2
        levels += 1
    off = np.zeros(levels + 1, np.int64)
    bw = np.empty(levels, np.int64)
    w, h = nx, ny
    for lv in range(levels):
        bw[lv] = w
        off[lv + 1] = off[lv] + w * h
        w, h = (w + 1) // 2, (h + 1) // 2
    blocks = np.zeros(off[levels], np.int64)
    for k in range(nx * ny):
        blocks[k] = seg.start[k + 1] - seg.start[k] + ptr[k + 1] - ptr[k]
    h = ny
    for lv in range(1, levels):
        for cy in range(h):
            for cx in range(bw[lv - 1]):
                blocks[off[lv] + (cy // 2) * bw[lv] + cx // 2] += \
                    blocks[off[lv - 1] + cy * bw[lv - 1] + cx]
        h = (h + 1) // 2
    return ScanCells(ptr, items, blocks, off, bw)


@nb.njit(cache=True)
def _end_on(E, e, ox, oy, margin):
    """Whether edge ``e`` casts no shadow from ``o``: shorter than two margins, or its line
    within the margin of ``o``."""
    ex, ey = E[e, 2] - E[e, 0], E[e, 3] - E[e, 1]
    L = math.sqrt(ex * ex + ey * ey)
    return L <= 2.0 * margin or abs(ex * (oy - E[e, 1]) - ey * (ox - E[e, 0])) <= margin * L


@nb.njit(cache=True)
def scan(view, rings, mc, cells, seg, margin, sc, bitangent=True, after=-1):
    """The corners (and the goal ``t``) that ``o`` may see, tangent at both ends and, for a
    corner ``o`` reached from ``f``, on the side of the line ``f -> o`` that a shortest path
    through ``o`` goes on to.

    ``rings`` is the map's :class:`~polyplan.kernels.visibility.RingArrays`, ``mc`` holds
    ``is_corner`` (:class:`Corners`), ``cells`` lists the candidates per cell
    (:func:`scan_cells`), ``seg`` is the edge grid and ``sc`` the scratch (:func:`new_scan`).
    With ``bitangent=False`` every candidate in ``cells`` that ``o`` may see is reported,
    tangent or not (the obstacle's wedge at ``o`` is then not darkened either: its argument
    rests on the tangent test); with ``f = o`` no half-plane is cut, and with ``t = o`` and
    ``done = -inf`` the "goal" is ``o`` itself (reported as -1 unless dark: skip it). Only
    candidates with a vertex id above ``after`` are reported (a build that scans from every
    vertex needs each pair once).

    The cells of the edge grid, and the blocks of 2 x 2, 4 x 4, ... cells above them
    (:attr:`ScanCells.blocks`), are visited in order of their distance from ``o``; a block
    is opened into its four quarters, skipping those that hold no edge and no corner, so
    open ground costs little. Each boundary edge in a visited cell, clipped to the cell, is
    a *piece* that blocks every ray crossing it: it casts the arc of directions it covers as
    shadow, but only from the distance at which all of it is nearer than what it could
    hide. A block whose directions all lie in shadow is not opened; a corner is reported
    when its direction is lit once everything nearer has cast its shadow. So a point seen
    from ``o`` is never dropped: a shadow over it would be an edge crossing the segment to
    it.

    Shadows are conservative: a piece is shortened by ``margin`` at a corner (rays may graze
    corners) and not used at all when its line passes within ``margin`` of ``o`` (an edge
    seen end-on, or the edges at ``o``); piece ends are themselves dark (inside an edge, or a
    vertex through which a ray enters the obstacle), so pieces that meet merge. At a corner
    origin (vertex ``ov``) two arcs are dark from the start: the obstacle's own wedge,
    shrunk by the tangent test's tolerance (a corner in it fails that test anyway), and the
    half-plane a shortest path cannot turn into (it would cut the corner); a goal nearer
    than the corner's edges is not hidden by the wedge (it may lie on one of them).

    Only what could improve the search up to ``view.upto`` is looked at: a block is not
    opened, nor a corner reported, whose least possible ``f`` through ``o`` exceeds it (nor,
    then, anything behind it: along a ray ``f`` only grows), and what was reported up to
    ``view.done`` is not reported again.

    Returns ``(number seen, least f left unseen or inf)``; the seen vertex ids are
    ``sc.out[:number]``. A number of -1 means a buffer of ``sc`` ran out of room: run the
    scan again on :func:`grown_scan`'s copy. (The buffers are never grown inside the loop:
    numba would then count references to every reassigned array on each pass, which costs
    as much as the rest of the work on an event.)
    """
    ox, oy, ov, fx, fy, tx, ty = (view.ox, view.oy, view.ov, view.fx, view.fy, view.tx,
                                  view.ty)
    g0, done, upto = view.g, view.done, view.upto
    dot = math.sqrt((tx - ox) ** 2 + (ty - oy) ** 2)
    nxt = np.inf
    V, P, N = rings.vertices, rings.prev, rings.nxt
    E = seg.edges
    grid = seg.grid
    x0, y0, cw, ch = grid[0], grid[1], grid[2], grid[3]
    nx, ny = int(grid[4]), int(grid[5])
    tol = seg.tol
    is_corner = mc.is_corner
    start, items = seg.start, seg.items
    cptr, ccorners = cells.ptr, cells.corners
    count, b_off, b_w = cells.blocks, cells.off, cells.w
    top = b_off.shape[0] - 2
    ev = sc.events
    pa, pb, lo, hi, out = sc.pa, sc.pb, sc.lo, sc.hi, sc.out
    nev = 0
    npc = 0
    nsh = 0
    nout = 0
    wedge = False
    wa = wb = 0.0
    reach = 0.0
    if ov >= 0:
        px, py = V[P[ov], 0] - ox, V[P[ov], 1] - oy
        qx, qy = V[N[ov], 0] - ox, V[N[ov], 1] - oy
        lp, lq = math.sqrt(px * px + py * py), math.sqrt(qx * qx + qy * qy)
        reach = max(lp, lq)
        if bitangent and lp > 16.0 * tol and lq > 16.0 * tol:
            # The obstacle runs counter-clockwise from the ray to the previous vertex to
            # the ray to the next one (less than pi at a corner). Inside it by more than
            # asin(2 tol / length), both neighbours are over 2 tol off the line: not
            # tangent. The turn by d = 1.01 * 2 tol / length, done to first order, turns by
            # atan(d), which still exceeds that asin for lengths over 16 tol.
            dp = 2.02 * tol / lp + 1e-12
            dq = 2.02 * tol / lq + 1e-12
            # The sine of the wedge's angle (below pi) exceeds dp + dq: it is not empty.
            if px * qy - py * qx > (dp + dq) * lp * lq:
                wedge = True
                wa = _ang(px - py * dp, py + px * dp)
                wb = _ang(qx + qy * dq, qy - qx * dq)
                nsh = _add_arc(lo, hi, nsh, wa, wb)
        ix, iy = ox - fx, oy - fy
        li = math.sqrt(ix * ix + iy * iy)
        if li > tol:
            # The side of the incoming line that holds the ring's neighbours (one closed
            # side, the edge being tangent) is where a shortest path goes on to.
            sp = (ix * py - iy * px) / li
            sq = (ix * qy - iy * qx) / li
            side = sp if abs(sp) > abs(sq) else sq
            if abs(side) > tol:
                a_in, a_back = _ang(ix, iy), _ang(-ix, -iy)
                if side > 0.0:
                    ta, tb = a_back + 1e-9, a_in - 1e-9
                else:
                    ta, tb = a_in + 1e-9, a_back - 1e-9
                ta -= 4.0 if ta >= 4.0 else 0.0
                tb += 4.0 if tb < 0.0 else 0.0
                nsh = _add_arc(lo, hi, nsh, ta, tb)
    if g0 + dot > done:
        nev = heap_push(ev, nev, dot * dot, _ITEM, -1)
    # A block is (level, index) packed as index * 32 + level.
    nev = heap_push(ev, nev, 0.0, _CELL, top)
    while nev > 0:
        node, kind, nev = heap_pop(ev, nev)
        if kind == _PIECE:
            if nsh + 2 > lo.shape[0]:
                return -1, nxt
            nsh = _add_arc(lo, hi, nsh, pa[node], pb[node])
            continue
        if kind == _ITEM:
            if node < 0:
                th = _ang(tx - ox, ty - oy)
                # A goal nearer than the corner's edges may lie within the tolerance of one
                # of them, where the wedge is not dark: only pieces hide it there.
                hidden = _inside(lo, hi, nsh, th, th) and not (
                    wedge and dot < reach and _in_arc(th, wa, wb))
            else:
                th = _ang(V[node, 0] - ox, V[node, 1] - oy)
                hidden = _inside(lo, hi, nsh, th, th)
            if not hidden:
                if nout == out.shape[0]:
                    return -1, nxt
                out[nout] = node
                nout += 1
            continue
        level, k = node & 31, node >> 5
        side = 1 << level
        bx, by = k % b_w[level], k // b_w[level]
        xl = x0 + bx * side * cw - margin
        xh = x0 + min((bx + 1) * side, nx) * cw + margin
        yl = y0 + by * side * ch - margin
        yh = y0 + min((by + 1) * side, ny) * ch + margin
        if _gap2(ox, oy, xl, xh, yl, yh) > 0.0:
            c1, c2 = _cell_arc(ox, oy, xl, xh, yl, yh)
            if _arc_inside(lo, hi, nsh, c1, c2):
                continue
        # Open the block into its quarters. The quarter holding o is due at once (distance
        # 0), so it is opened here rather than queued, down to o's cell.
        while level > 0:
            cl = level - 1
            half = side >> 1
            inner = -1
            for dy in range(2):
                cy_ = 2 * by + dy
                if cy_ * half >= ny:
                    break
                for dx in range(2):
                    cx_ = 2 * bx + dx
                    if cx_ * half >= nx:
                        break
                    j = cy_ * b_w[cl] + cx_
                    if count[b_off[cl] + j] == 0:
                        continue
                    jxl = x0 + cx_ * half * cw - margin
                    jxh = x0 + min((cx_ + 1) * half, nx) * cw + margin
                    jyl = y0 + cy_ * half * ch - margin
                    jyh = y0 + min((cy_ + 1) * half, ny) * ch + margin
                    r2 = _gap2(ox, oy, jxl, jxh, jyl, jyh)
                    if r2 == 0.0 and inner < 0:
                        inner = j
                        continue
                    if upto < np.inf:
                        lb = g0 + max(dot, math.sqrt(r2)
                                      + math.sqrt(_gap2(tx, ty, jxl, jxh, jyl, jyh)))
                        if lb > upto:
                            nxt = min(nxt, lb)
                            continue
                    # Dark already (shadows only grow): never queued.
                    if r2 > 0.0:
                        c1, c2 = _cell_arc(ox, oy, jxl, jxh, jyl, jyh)
                        if _arc_inside(lo, hi, nsh, c1, c2):
                            continue
                    if nev == ev.shape[0]:
                        return -1, nxt
                    nev = heap_push(ev, nev, r2, _CELL, j * 32 + cl)
            if inner < 0:
                break
            level, k, side = cl, inner, half
            bx, by = k % b_w[level], k // b_w[level]
        if level > 0:
            continue
        xl = x0 + bx * cw - margin
        xh = x0 + (bx + 1) * cw + margin
        yl = y0 + by * ch - margin
        yh = y0 + (by + 1) * ch + margin
        for q in range(start[k], start[k + 1]):
            e = items[q]
            ax, ay, bx_, by_ = E[e, 0], E[e, 1], E[e, 2], E[e, 3]
            # Bucketed by its bounding box, an edge may miss the cell.
            if max(ax, bx_) < xl or min(ax, bx_) > xh or max(ay, by_) < yl \
                    or min(ay, by_) > yh:
                continue
            ex, ey = bx_ - ax, by_ - ay
            L = math.sqrt(ex * ex + ey * ey)
            # None whose line passes within the margin of o: seen end-on, it darkens
            # nothing a margin could not let through.
            if _end_on(E, e, ox, oy, margin):
                continue
            # Clip to the (grown) cell, so that the pieces of one edge overlap.
            t0, t1 = 0.0, 1.0
            if not (xl <= ax <= xh and yl <= ay <= yh and xl <= bx_ <= xh and yl <= by_ <= yh):
                if ex != 0.0:
                    u0, u1 = (xl - ax) / ex, (xh - ax) / ex
                    t0, t1 = max(t0, min(u0, u1)), min(t1, max(u0, u1))
                if ey != 0.0:
                    u0, u1 = (yl - ay) / ey, (yh - ay) / ey
                    t0, t1 = max(t0, min(u0, u1)), min(t1, max(u0, u1))
            # Rays may graze a corner, or run on along a wall seen end-on, so a piece stops
            # short of such a vertex; through any other vertex a ray enters the obstacle,
            # so the pieces there join.
            # A ray through any other vertex enters the obstacle (the free side there is a
            # wedge below pi), so the pieces there join; where the edge beyond casts no
            # shadow (seen end-on: a ray runs along it to the vertex), the vertex's own
            # direction must still be dark, so the arc reaches a hair past it.
            hair0 = hair1 = 0.0
            if t0 <= 0.0:
                if is_corner[e]:
                    t0 = margin / L
                else:
                    hair0 = _HAIR
            if t1 >= 1.0:
                if is_corner[N[e]]:
                    t1 = 1.0 - margin / L
                else:
                    hair1 = _HAIR
            if t1 <= t0:
                continue
            ux, uy = ax + t0 * ex - ox, ay + t0 * ey - oy
            wx, wy = ax + t1 * ex - ox, ay + t1 * ey - oy
            a1, a2 = _ang(ux, uy), _ang(wx, wy)
            if ux * wy - uy * wx < 0.0:
                a1, a2 = a2, a1
                hair0, hair1 = hair1, hair0
            a1 -= hair0
            a2 += hair1
            a1 += 4.0 if a1 < 0.0 else 0.0
            a2 -= 4.0 if a2 >= 4.0 else 0.0
            if _arc_inside(lo, hi, nsh, a1, a2):
                continue  # dark already: it can darken nothing more
            if npc == pa.shape[0]:
                return -1, nxt
            pa[npc], pb[npc] = a1, a2
            due = math.sqrt(max(ux * ux + uy * uy, wx * wx + wy * wy)) + margin
            if nev == ev.shape[0]:
                return -1, nxt
            nev = heap_push(ev, nev, due * due, _PIECE, npc)
            npc += 1
        for q in range(cptr[k], cptr[k + 1]):
            c = ccorners[q]
            if c <= after or c == ov:
                continue
            vx, vy = V[c, 0], V[c, 1]
            d2 = (vx - ox) ** 2 + (vy - oy) ** 2
            fc = g0 + math.sqrt(d2) + math.sqrt((tx - vx) ** 2 + (ty - vy) ** 2)
            if fc <= done:
                continue
            if fc > upto:
                nxt = min(nxt, fc)
                continue
            if bitangent:
                if not tangent_at(ox, oy, vx, vy, V[P[c], 0], V[P[c], 1], V[N[c], 0],
                                  V[N[c], 1], tol):
                    continue
                if ov >= 0 and not tangent_at(vx, vy, ox, oy, V[P[ov], 0], V[P[ov], 1],
                                              V[N[ov], 0], V[N[ov], 1], tol):
                    continue
            if nev == ev.shape[0]:
                return -1, nxt
            nev = heap_push(ev, nev, d2, _ITEM, c)
    sc.count[0] += 1
    return nout, nxt
