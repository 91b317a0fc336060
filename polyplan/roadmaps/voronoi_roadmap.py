"""Maximum-clearance paths on a polygon map: the generalised Voronoi diagram as a roadmap.

The generalised Voronoi diagram (GVD) of the free space is the set of points whose nearest
boundary point is not unique: they are equidistant from two or more obstacles or boundary
pieces. It is a one-dimensional retract of the free space (every free component holds one
connected piece of it), and a path along it keeps the largest clearance the map allows
(Choset & Burdick; LaValle, *Planning Algorithms*, §6.2.3).

Method. Polygonal maps have straight edges, whose GVD consists of line segments and parabolic
arcs. It is computed here from a sampling of the boundary: ``scipy.spatial.Voronoi`` (qhull)
gives the Voronoi diagram of the samples, and of its ridges only those are kept that

1. are finite,
2. separate two samples of *different* boundary pieces: different rings, or samples more
   than two places apart along one ring (neighbouring samples of one edge, or of the two
   edges at a corner, are separated by a ridge that only cuts across the boundary),
3. have both end points strictly inside free space, at most twice as far from their
   generating samples as from the nearest boundary point (farther, the samples near the
   point are too sparse for it to mean anything: see the spikes below), and are free
   segments (the map's exact blocking predicate, :attr:`~polyplan.PolygonMap.segment_index`).

Sampling. The samples need to be dense only where the diagram comes close to the boundary.
Every vertex is a sample; along an edge the spacing at a point ``p`` is the smallest of

* ``r_free(p)``, the radius of the largest disc that touches the edge at ``p`` from the free
  side without crossing another edge (about the clearance of the diagram next to ``p``), or
  ``0.35 r_free(p)`` where that disc touches a facing wall parallel to the edge (within 11
  degrees) between its ends: there the diagram is a mid line of constant clearance, every
  point of it a bottleneck, and the sampled ridges zigzag about it by up to ``h**2 / (8 w)``
  (spacing ``h``, gap ``w``), which is a clearance loss of at most ``0.35**2 / 16 < 0.8 %``;
* ``3 r_solid(p)``, the same disc radius on the obstacle side (half the thickness of a thin
  wall, whose far side would otherwise claim part of the near side's diagram);
* ``resolution``,

and at least ``resolution / 64``. The two neighbours of an edge on its ring count only across
a free wedge under 90 degrees (elsewhere their corner ends the diagram, it is no passage). The
spacing may grow by at most half the distance
along the ring (so a long edge does not jump past the one spot where another comes close), and
the samples are placed where the integral of its inverse passes even steps, so an edge far
from everything gets a sample every ``resolution`` and one across a narrow gap a few per gap
width. Where a vertex of one piece faces an edge of another across a bottleneck (it comes
closest to the edge's line there, in sight of its foot), the foot is a sample too: the ridge
between vertex and foot is then the exact perpendicular bisector, so the bottleneck clearance
is exact however sparse the samples around it. At the tip of a sharp spike (an obstacle angle
under 90 degrees) no sample but the tip lies where the spike is thinner than the spacing over
``2 sqrt(3)``: a sample there would claim a strip of the far side's free space through the
spike. On the shipped cluttered map this gives about 10k samples where a uniform spacing that
resolves its narrowest gap needs 42k.

The default ``resolution`` is ``extent / 100`` (:func:`default_resolution`). A passage that
still falls apart (or a slot inside one ring) is caught: the build checks that every free
component holds exactly one connected piece of the roadmap and halves all spacings (up to
three times) when not, then keeps the largest piece per component.

Clearance. Every node carries its clearance (distance to the nearest boundary point) as node
attribute ``"clearance"``, every edge the minimum clearance along it; both are exact
distances to the boundary segments, computed by compiled kernels over the map's edge grid.

Query. A visible goal is reached by the straight segment (the planner is any-angle). Otherwise
start and goal are *retracted* onto the diagram along the clearance gradient: from the point,
move straight away from its nearest boundary point (for a point on the boundary: along the
inward normal of its edge, or the bisector of the free wedge at its vertex) until the ray
meets a roadmap edge; the leg must be free, else the point is joined to the nearest visible
roadmap node. The search then runs in two steps on the graph layer (an
:class:`~polyplan.planning.roadmap.Overlay`, no graph copies): the widest roadmap route (the largest
bottleneck clearance, read off a maximum spanning forest built once), and the shortest route
over edges at least that wide (A*). The path is start -> retraction -> roadmap nodes ->
retraction -> goal.
"""

from __future__ import annotations

import math
import time
from typing import Any, ClassVar

import networkx as nx
import numba as nb
import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, minimum_spanning_tree
from scipy.spatial import QhullError, Voronoi, cKDTree

from polyplan.core import BuildStats, Plan, Status, check_number
from polyplan.errors import InvalidOptionError
from polyplan.kernels.arrays import append
from polyplan.kernels.segments import clamped_cell, segment_blocked
from polyplan.maps import PolygonMap
from polyplan.planning import PolygonPlanner, register
from polyplan.planning.roadmap import Overlay, RoadmapArrays, make_roadmap, search

__all__ = ["VoronoiRoadmap", "default_resolution"]

# Ridges between samples at most this many places apart on one ring only cut across the
# boundary next to the edge or corner that both samples belong to.
_NEAR = 2
# The diagram of a free component that fell apart is rebuilt at half the spacing this often.
_REFINE = 3
# Beyond this many boundary samples qhull and the ridge tests take minutes, not seconds.
_MAX_SAMPLES = 2_000_000
# Spacing per unit of free-side disc radius across a wall that runs parallel (within about
# 11 degrees): the sampled ridges zigzag about the mid line and lose up to _PARALLEL**2 / 16
# of the clearance all along it.
_PARALLEL = 0.35
_PARALLEL_SIN = 0.2
# The same across anything else: there the narrowest place is a vertex facing an edge or a
# vertex, whose foot is a sample, so the bottleneck is exact however sparse the samples.
_FREE = 1.0
# Spacing per unit of obstacle-side disc radius: at 1.5 times a thin wall's thickness its far
# side cannot reach through it into the near side's diagram (up to 2 sqrt(3) times it can,
# but only within a strip along the wall that the ridge reach test drops).
_SOLID = 3.0
# A ridge vertex farther than this many times its clearance from its generating samples is
# an artefact of sparse samples, not a point of the diagram.
_REACH = 2.0
# How fast the spacing may grow along a ring, per unit of length.
_SLOPE = 0.5
# The finest spacing, as a fraction of the largest (it binds only where two rings touch).
_FLOOR = 1.0 / 64.0
# Default largest spacing, and the coarsest one allowed, as fractions of the map's extent.
_DEFAULT = 1.0 / 100.0
_COARSEST = 1.0 / 20.0


def default_resolution(pmap: PolygonMap) -> float:
    """The largest boundary sample spacing :class:`VoronoiRoadmap` uses by default.

    ``extent / 100``, where ``extent`` is the larger side of the map's bounding box; the
    spacing is finer wherever a passage or a wall is narrow (see the module notes).

    Parameters
    ----------
    pmap : PolygonMap

    Returns
    -------
    float
        Map units.

    Examples
    --------
    >>> import polyplan
    >>> default_resolution(polyplan.datasets.load("office"))
    0.3
    """
    xmin, ymin, xmax, ymax = pmap.bounds
    return max(xmax - xmin, ymax - ymin) * _DEFAULT


# -- boundary sampling ----------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def _disc_at(lam, a0, b, dw, dd, tol):
    """Radius of the disc tangent at p that passes through the segment point at ``lam``."""
    d = a0 + lam * b
    if d <= tol:
        return np.inf
    return (dd + 2.0 * lam * dw + lam * lam) / (2.0 * d)


@nb.njit(cache=True)
def _disc_radius(px, py, nx_, ny_, qx, qy, rx, ry, tol):
    """Radius of the largest disc with centre ``p + r n`` (``n`` unit) whose interior misses
    the segment q -> r: the smallest over the segment of ``|x - p|**2 / (2 (x - p) . n)``;
    and whether the disc touches the segment between its ends rather than at one.

    Along the segment that ratio has its minimum at an end or where its derivative vanishes,
    a quadratic in the segment parameter.
    """
    wx, wy = rx - qx, ry - qy
    ell = math.hypot(wx, wy)
    dx, dy = qx - px, qy - py
    a0 = dx * nx_ + dy * ny_
    dd = dx * dx + dy * dy
    if ell <= tol:
        return _disc_at(0.0, a0, 0.0, 0.0, dd, tol), False
    wx, wy = wx / ell, wy / ell
    b = wx * nx_ + wy * ny_
    dw = dx * wx + dy * wy
    best = min(_disc_at(0.0, a0, b, dw, dd, tol), _disc_at(ell, a0, b, dw, dd, tol))
    inner = False
    c0 = 2.0 * a0 * dw - b * dd
    if abs(b) > 1e-12:
        disc = a0 * a0 - b * c0
        if disc >= 0.0:
            s = math.sqrt(disc)
            for lam in ((-a0 + s) / b, (-a0 - s) / b):
                if 0.0 < lam < ell:
                    r = _disc_at(lam, a0, b, dw, dd, tol)
                    if r < best:
                        best, inner = r, True
    elif abs(a0) > tol:
        lam = -c0 / (2.0 * a0)
        if 0.0 < lam < ell:
            r = _disc_at(lam, a0, b, dw, dd, tol)
            if r < best:
                best, inner = r, True
    return best, inner


@nb.njit(cache=True)
def _wanted_spacing(v, nxt, prv, cptr, cand, cdist, seg, beta, beta_par, gamma, h_lo, h_hi,
                    tol):
    """The spacing each edge wants at its evaluation points, and its knots (feet of the
    vertices it faces at a bottleneck), both as CSR over the edges: ``(eptr, xs, h)`` with
    ``xs`` sorted distances from the edge's start, and ``(kptr, kx)``.

    ``cand[cptr[i]:cptr[i + 1]]`` are the edges near edge ``i``, ``cdist`` their distances.
    """
    # A disc of radius r reaches no farther than 2 r: edges beyond these distances cannot
    # bring the spacing below h_hi.
    reach_free, reach_solid = 2.0 * h_hi / beta, 2.0 * h_hi / gamma
    step = h_hi / 4.0
    n_v = v.shape[0]
    eptr = np.zeros(n_v + 1, np.int64)
    kptr = np.zeros(n_v + 1, np.int64)
    xs_all = np.empty(8 * n_v)
    h_all = np.empty(8 * n_v)
    kx = np.empty(n_v)
    m = 0
    mk = 0
    for i in range(n_v):
        ax, ay = v[i, 0], v[i, 1]
        j1 = nxt[i]
        ux, uy = v[j1, 0] - ax, v[j1, 1] - ay
        le = math.hypot(ux, uy)
        ux, uy = ux / le, uy / le
        nx_, ny_ = -uy, ux  # free space lies left of every edge
        lo, hi = cptr[i], cptr[i + 1]
        k_uni = int(math.ceil(le / step))
        xs = np.empty(k_uni + 1 + (hi - lo))
        for k in range(k_uni + 1):
            xs[k] = le * k / k_uni
        n_x = k_uni + 1
        for c in range(lo, hi):
            j = cand[c]
            if j == i or j == j1:
                continue
            qx, qy = v[j, 0], v[j, 1]
            x = (qx - ax) * ux + (qy - ay) * uy
            if x <= h_lo or x >= le - h_lo:
                continue
            xs[n_x] = x
            n_x += 1
            d = (qx - ax) * nx_ + (qy - ay) * ny_
            if d <= tol:
                continue
            # A vertex that comes closest to this edge's line (or ends a parallel run) in
            # sight of its foot: a bottleneck, whose exact bisector needs the foot itself.
            p, q = prv[j], nxt[j]
            dp = (v[p, 0] - ax) * nx_ + (v[p, 1] - ay) * ny_
            dq = (v[q, 0] - ax) * nx_ + (v[q, 1] - ay) * ny_
            if dp < d - tol and dq < d - tol:
                continue
            if segment_blocked(seg, qx, qy, ax + x * ux, ay + x * uy):
                continue
            kx = append(kx, mk, x)
            mk += 1
        kptr[i + 1] = mk
        xs = np.sort(xs[:n_x])
        # 0: the edge itself or a neighbour, 1: any other edge, 2: a wall that faces this
        # one in parallel (it runs the other way round: free space lies left of both), 3: a
        # neighbour across a free wedge under 90 degrees, whose sides are a passage too.
        p0 = prv[i]
        ix, iy = ax - v[p0, 0], ay - v[p0, 1]
        wedge_a = ix * uy - iy * ux > 0.0 and ix * ux + iy * uy < 0.0
        ox, oy = v[nxt[j1], 0] - v[j1, 0], v[nxt[j1], 1] - v[j1, 1]
        wedge_b = ux * oy - uy * ox > 0.0 and ux * ox + uy * oy < 0.0
        kind = np.ones(hi - lo, np.int64)
        for c in range(lo, hi):
            j = cand[c]
            if j == i or j == p0 or j == j1:
                kind[c - lo] = 3 if (j == p0 and wedge_a) or (j == j1 and wedge_b) else 0
                continue
            wx, wy = v[nxt[j], 0] - v[j, 0], v[nxt[j], 1] - v[j, 1]
            if abs(wx * nx_ + wy * ny_) < _PARALLEL_SIN * math.hypot(wx, wy) \
                    and wx * ux + wy * uy < 0.0:
                kind[c - lo] = 2
        for k in range(n_x):
            px, py = ax + xs[k] * ux, ay + xs[k] * uy
            r_free, r_par, r_solid = np.inf, np.inf, np.inf
            for c in range(lo, hi):
                if kind[c - lo] == 0:
                    continue
                j = cand[c]
                qx, qy, rx, ry = v[j, 0], v[j, 1], v[nxt[j], 0], v[nxt[j], 1]
                if kind[c - lo] == 3:
                    r_free = min(r_free,
                                 _disc_radius(px, py, nx_, ny_, qx, qy, rx, ry, tol)[0])
                    continue
                if cdist[c] <= reach_solid:
                    r_solid = min(r_solid,
                                  _disc_radius(px, py, -nx_, -ny_, qx, qy, rx, ry, tol)[0])
                if kind[c - lo] == 1 and cdist[c] > reach_free:
                    continue
                r, inner = _disc_radius(px, py, nx_, ny_, qx, qy, rx, ry, tol)
                # Touching a parallel wall between its ends, the disc sits on a straight
                # stretch of the diagram of constant clearance: every point of it is a
                # bottleneck. Touching a corner, the diagram is a parabola whose narrowest
                # point is the corner's foot, a sample.
                if inner and kind[c - lo] == 2:
                    r_par = min(r_par, r)
                else:
                    r_free = min(r_free, r)
            want = min(beta * r_free, beta_par * r_par, gamma * r_solid)
            xs_all = append(xs_all, m, xs[k])
            h_all = append(h_all, m, min(max(want, h_lo), h_hi))
            m += 1
        eptr[i + 1] = m
    return eptr, xs_all[:m], h_all[:m], kptr, kx[:mk]


@nb.njit(cache=True)
def _ring_envelope(nxt, eptr, xs, h):
    """Lower ``h`` in place to its envelope of slope ``_SLOPE`` along every ring, across its
    corners too (a corner sample is one point of both its edges)."""
    n_v = nxt.shape[0]
    first = 0
    while first < n_v:
        last = first
        while nxt[last] != first:
            last += 1
        # Twice round the ring carries a small spacing past its start in both directions.
        carry = np.inf
        for _ in range(2):
            for i in range(first, last + 1):
                lo, hi = eptr[i], eptr[i + 1]
                h[lo] = min(h[lo], carry)
                for k in range(lo + 1, hi):
                    h[k] = min(h[k], h[k - 1] + _SLOPE * (xs[k] - xs[k - 1]))
                carry = h[hi - 1]
        carry = np.inf
        for _ in range(2):
            for i in range(last, first - 1, -1):
                lo, hi = eptr[i], eptr[i + 1]
                h[hi - 1] = min(h[hi - 1], carry)
                for k in range(hi - 2, lo - 1, -1):
                    h[k] = min(h[k], h[k + 1] + _SLOPE * (xs[k + 1] - xs[k]))
                carry = h[lo]
        first = last + 1


@nb.njit(cache=True)
def _place_samples(nxt, eptr, xs, h, kptr, kx, bare, h_lo):
    """Samples along every edge, in ring order: (edge id, distance from its start).

    The edge's first vertex is a sample, then the points where the integral of 1 / spacing
    passes even steps, piece by piece between the knots, so that every knot is a sample;
    except that no sample but the vertex lies closer than ``bare[c]`` to vertex ``c``.
    """
    n_v = eptr.shape[0] - 1
    out_e = np.empty(4 * n_v, np.int64)
    out_x = np.empty(4 * n_v)
    m = 0
    for i in range(n_v):
        out_e = append(out_e, m, i)
        out_x = append(out_x, m, 0.0)
        m += 1
        lo, hi = eptr[i], eptr[i + 1]
        xe, he = xs[lo:hi], h[lo:hi]
        le = xe[-1]
        if le <= h_lo:
            continue
        x0, x_end = bare[i], le - bare[nxt[i]]
        phi = np.zeros(hi - lo)
        for k in range(1, hi - lo):
            phi[k] = phi[k - 1] + 0.5 * (xe[k] - xe[k - 1]) * (1.0 / he[k] + 1.0 / he[k - 1])
        ks = np.sort(kx[kptr[i]:kptr[i + 1]])
        n_k = ks.shape[0]
        last = 0.0
        for k in range(n_k + 1):
            if k < n_k:
                x1 = ks[k]
                if x1 - last < h_lo or le - x1 < h_lo:
                    continue  # a knot too close to the last sample or to the edge's end
            else:
                x1 = le
            f0 = np.interp(last, xe, phi)
            f1 = np.interp(x1, xe, phi)
            n = max(1, int(math.ceil(f1 - f0 - 1e-9)))
            for s in range(1, n + 1 if k < n_k else n):
                x = x1 if s == n else np.interp(f0 + (f1 - f0) * s / n, phi, xe)
                if x0 <= x <= x_end:
                    out_e = append(out_e, m, i)
                    out_x = append(out_x, m, x)
                    m += 1
            last = x1
    return out_e[:m], out_x[:m]


def _bare_tips(pmap: PolygonMap, h_tip: np.ndarray) -> np.ndarray:
    """How far from each vertex the other samples keep off: only at the tip of a sharp
    spike (an obstacle angle under 90 degrees), else 0.

    A spike of angle ``a`` is ``2 t tan(a / 2)`` thick at distance ``t`` from its tip. A
    sample on one side claims, through the spike, a strip of free space along the other side
    whose width grows as the spike gets thinner than the other side's spacing; while the
    spike is at least ``spacing / (2 sqrt(3))`` thick the strip is narrower than the spike
    and the ridge reach test drops it. Closer to the tip the tip vertex, a sample of both
    sides, does without them.
    """
    v, prv, nxt = pmap.vertices, pmap.vertex_prev, pmap.vertex_next
    a, b = v[prv] - v, v[nxt] - v
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    angle = np.arctan2(np.abs(cross), (a * b).sum(axis=1))
    # Free space lies left of every edge: a right turn is a corner of the obstacle.
    spike = (cross > 0) & (angle < 0.5 * np.pi)
    bare = np.zeros(len(v))
    ends = np.minimum(np.hypot(*a.T), np.hypot(*b.T))
    with np.errstate(divide="ignore"):
        want = h_tip / (4.0 * math.sqrt(3.0) * np.tan(0.5 * angle))
    bare[spike] = np.minimum(want[spike], 0.45 * ends[spike])
    return bare


@nb.njit(cache=True)
def _near_edges(v, nxt, start, items, grid, reach):
    """For every edge, the edges within ``reach`` of it and their distances, as CSR
    ``(cptr, cand, dist)``, from the cells of the map's edge grid around it."""
    x0, y0, cw, ch = grid[0], grid[1], grid[2], grid[3]
    gx, gy = int(grid[4]), int(grid[5])
    n_v = v.shape[0]
    cptr = np.zeros(n_v + 1, np.int64)
    cand = np.empty(16 * n_v, np.int64)
    dist = np.empty(16 * n_v)
    seen = np.full(n_v, -1, np.int64)
    m = 0
    for i in range(n_v):
        ax, ay, bx, by = v[i, 0], v[i, 1], v[nxt[i], 0], v[nxt[i], 1]
        c0 = clamped_cell(min(ax, bx) - reach, x0, cw, gx)
        c1 = clamped_cell(max(ax, bx) + reach, x0, cw, gx)
        r0 = clamped_cell(min(ay, by) - reach, y0, ch, gy)
        r1 = clamped_cell(max(ay, by) + reach, y0, ch, gy)
        for cy in range(r0, r1 + 1):
            for cx in range(c0, c1 + 1):
                c = cy * gx + cx
                for q in range(start[c], start[c + 1]):
                    j = items[q]
                    if seen[j] == i:
                        continue
                    seen[j] = i
                    d = _segment_distance(ax, ay, bx, by, v[j, 0], v[j, 1], v[nxt[j], 0],
                                          v[nxt[j], 1])
                    if d <= reach:
                        cand = append(cand, m, j)
                        dist = append(dist, m, d)
                        m += 1
        cptr[i + 1] = m
    return cptr, cand[:m], dist[:m]


def _check_sample_count(pmap: PolygonMap, resolution: float, count: float) -> None:
    if count > _MAX_SAMPLES:
        v = pmap.vertices
        perimeter = float(np.hypot(*(v[pmap.vertex_next] - v).T).sum())
        raise InvalidOptionError(
            f"resolution {resolution!r} needs {int(count)} boundary samples (more than "
            f"{_MAX_SAMPLES}); use a resolution of at least {perimeter / _MAX_SAMPLES:.3g}"
        )


def _sample_rings(pmap: PolygonMap, h_max: float, scale: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Adaptive boundary samples: points, ring id, place along the ring, ring size."""
    v, nxt = pmap.vertices, pmap.vertex_next
    length = np.hypot(*(v[nxt] - v).T)
    # Every edge holds at least one sample per largest spacing: refuse early what cannot fit.
    _check_sample_count(pmap, h_max, float(np.ceil(length / (h_max * scale)).sum()))
    # A disc of radius r touching p meets no point farther than 2 r from p, and radii beyond
    # h_max / beta no longer change the spacing.
    reach = 2.0 * h_max / min(_FREE, _PARALLEL, _SOLID)
    v_, nxt_, prv_, start, items, grid = _grid_args(pmap)
    cptr, cand, cdist = _near_edges(v_, nxt_, start, items, grid, reach)
    h_hi = h_max * scale
    h_lo = h_hi * _FLOOR
    eptr, xs, h, kptr, kx = _wanted_spacing(
        v_, nxt_, prv_, cptr, cand, cdist, pmap.segment_index.arrays, _FREE * scale,
        _PARALLEL * scale, _SOLID * scale, h_lo, h_hi, pmap.tolerance)
    _ring_envelope(nxt_, eptr, xs, h)
    edge, x = _place_samples(nxt_, eptr, xs, h, kptr, kx, _bare_tips(pmap, h[eptr[:-1]]),
                             h_lo)
    _check_sample_count(pmap, h_max, len(edge))
    seg = v[nxt[edge]] - v[edge]
    pts = v[edge] + (x / np.maximum(length[edge], 1e-300))[:, None] * seg
    # Vertices of one ring are stored in ring order, and samples follow their edges.
    s_ring = pmap.vertex_ring[edge]
    ring_size = np.bincount(s_ring)
    ring_first = np.cumsum(ring_size) - ring_size
    place = np.arange(len(edge)) - ring_first[s_ring]
    return pts, s_ring, place, ring_size


# -- exact clearance over the map's edge grid -------------------------------------------------


@nb.njit(cache=True, inline="always")
def _point_edge(px, py, ax, ay, bx, by):
    """Distance from p to segment a-b, and the parameter of the nearest point (in [0, 1])."""
    ux, uy = bx - ax, by - ay
    ll = ux * ux + uy * uy
    t = 0.0
    if ll > 0.0:
        t = min(max(((px - ax) * ux + (py - ay) * uy) / ll, 0.0), 1.0)
    return math.hypot(px - ax - t * ux, py - ay - t * uy), t


@nb.njit(cache=True)
def _clearance_points(v, nxt, prv, start, items, grid, X):
    """Distance of each point to the nearest boundary edge, and whether the point lies on the
    free side of it (at the nearest edge, or in the free wedge of the nearest vertex)."""
    x0, y0, cw, ch = grid[0], grid[1], grid[2], grid[3]
    gx, gy = int(grid[4]), int(grid[5])
    cell = min(cw, ch)
    n = X.shape[0]
    dist = np.empty(n)
    free = np.zeros(n, np.bool_)
    for k in range(n):
        px, py = X[k, 0], X[k, 1]
        ix = clamped_cell(px, x0, cw, gx)
        iy = clamped_cell(py, y0, ch, gy)
        best, be, bt = np.inf, -1, 0.0
        ring = 0
        while True:
            for cy in range(max(iy - ring, 0), min(iy + ring, gy - 1) + 1):
                edge_row = cy == iy - ring or cy == iy + ring
                cx = max(ix - ring, 0)
                while cx <= min(ix + ring, gx - 1):
                    c = cy * gx + cx
                    for q in range(start[c], start[c + 1]):
                        e = items[q]
                        j = nxt[e]
                        d, t = _point_edge(px, py, v[e, 0], v[e, 1], v[j, 0], v[j, 1])
                        if d < best:
                            best, be, bt = d, e, t
                    # Inner rows of the ring hold only its two end cells.
                    if edge_row or cx == ix + ring:
                        cx += 1
                    else:
                        cx = ix + ring
            # Cells beyond this ring are farther than ring * cell from the point.
            if best <= ring * cell or ring > gx + gy:
                break
            ring += 1
        dist[k] = best
        if be < 0:
            continue
        if 0.0 < bt < 1.0:
            j = nxt[be]
            free[k] = ((v[j, 0] - v[be, 0]) * (py - v[be, 1])
                       - (v[j, 1] - v[be, 1]) * (px - v[be, 0])) > 0.0
            continue
        c = be if bt <= 0.0 else nxt[be]
        p, d = prv[c], nxt[c]
        cx_, cy_ = v[c, 0], v[c, 1]
        left_in = ((cx_ - v[p, 0]) * (py - v[p, 1]) - (cy_ - v[p, 1]) * (px - v[p, 0])) > 0.0
        left_out = ((v[d, 0] - cx_) * (py - cy_) - (v[d, 1] - cy_) * (px - cx_)) > 0.0
        turn = (cx_ - v[p, 0]) * (v[d, 1] - cy_) - (cy_ - v[p, 1]) * (v[d, 0] - cx_)
        # A left turn leaves a free wedge under 180 degrees (inside both edge lines), a right
        # turn one over 180 degrees (outside the obstacle's wedge: left of either line).
        free[k] = (left_in and left_out) if turn > 0.0 else (left_in or left_out)
    return dist, free


@nb.njit(cache=True, inline="always")
def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


@nb.njit(cache=True)
def _segment_distance(ax, ay, bx, by, ex, ey, fx, fy):
    """Distance between segments a-b and e-f."""
    o1 = _orient(ax, ay, bx, by, ex, ey)
    o2 = _orient(ax, ay, bx, by, fx, fy)
    o3 = _orient(ex, ey, fx, fy, ax, ay)
    o4 = _orient(ex, ey, fx, fy, bx, by)
    if o1 * o2 < 0.0 and o3 * o4 < 0.0:
        return 0.0
    return min(_point_edge(ax, ay, ex, ey, fx, fy)[0], _point_edge(bx, by, ex, ey, fx, fy)[0],
               _point_edge(ex, ey, ax, ay, bx, by)[0], _point_edge(fx, fy, ax, ay, bx, by)[0])


@nb.njit(cache=True)
def _clearance_segments(v, nxt, start, items, grid, A, B, bound):
    """Minimum clearance along each segment ``A[i] -> B[i]``, given an upper bound of it
    (the smaller end point clearance): only edges within the bound can lower it."""
    x0, y0, cw, ch = grid[0], grid[1], grid[2], grid[3]
    gx, gy = int(grid[4]), int(grid[5])
    out = np.empty(A.shape[0])
    for k in range(A.shape[0]):
        ax, ay, bx, by = A[k, 0], A[k, 1], B[k, 0], B[k, 1]
        best = bound[k]
        c0 = clamped_cell(min(ax, bx) - best, x0, cw, gx)
        c1 = clamped_cell(max(ax, bx) + best, x0, cw, gx)
        r0 = clamped_cell(min(ay, by) - best, y0, ch, gy)
        r1 = clamped_cell(max(ay, by) + best, y0, ch, gy)
        for cy in range(r0, r1 + 1):
            for cx in range(c0, c1 + 1):
                c = cy * gx + cx
                for q in range(start[c], start[c + 1]):
                    e = items[q]
                    j = nxt[e]
                    best = min(best, _segment_distance(ax, ay, bx, by, v[e, 0], v[e, 1],
                                                       v[j, 0], v[j, 1]))
        out[k] = best
    return out


class _Walls:
    """The boundary edges of the free space in an STRtree: exact clearance queries."""

    def __init__(self, pmap: PolygonMap) -> None:
        v = pmap.vertices
        self.a = np.ascontiguousarray(v)
        self.b = np.ascontiguousarray(v[pmap.vertex_next])
        self.tree = shapely.STRtree(shapely.linestrings(np.stack([self.a, self.b], axis=1)))

    def distance(self, geoms: np.ndarray) -> np.ndarray:
        """Distance of each geometry to the nearest boundary edge."""
        out = np.full(len(geoms), np.inf)
        if len(geoms):
            idx, dist = self.tree.query_nearest(geoms, return_distance=True, all_matches=False)
            np.minimum.at(out, idx[0], dist)
        return out

    def points(self, xy: np.ndarray) -> np.ndarray:
        return self.distance(shapely.points(np.asarray(xy, dtype=float).reshape(-1, 2)))

    def segments(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Minimum clearance along each segment a[i] -> b[i] (zero-length ones included)."""
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        out = np.minimum(self.points(a), self.points(b))
        long = np.any(a != b, axis=1)
        if long.any():
            lines = shapely.linestrings(np.stack([a[long], b[long]], axis=1))
            out[long] = np.minimum(out[long], self.distance(lines))
        return out

    def nearest(self, p: np.ndarray) -> tuple[int, np.ndarray]:
        """Index of the nearest boundary edge and the nearest point on it."""
        idx = self.tree.query_nearest(shapely.points(p), all_matches=False)
        j = int(idx[0]) if np.ndim(idx) == 1 else int(idx[1, 0])
        a, b = self.a[j], self.b[j]
        e = b - a
        t = min(max(float(np.dot(p - a, e) / max(np.dot(e, e), 1e-300)), 0.0), 1.0)
        return j, a + t * e


def _voronoi(points: np.ndarray) -> Voronoi:
    try:
        return Voronoi(points)
    except QhullError:
        # Degenerate input (e.g. a ring whose samples are all collinear up to rounding):
        # joggling perturbs it by a relative 1e-11, far below the map's tolerance.
        return Voronoi(points, qhull_options="Qbb Qc Qz QJ")


@nb.njit(cache=True)
def _root_forest(indptr, indices, clear, n):
    """Root every tree of a forest: parent, depth, clearance of the edge up, tree label."""
    parent = np.full(n, -1, np.int64)
    depth = np.zeros(n, np.int64)
    up = np.full(n, np.inf)
    comp = np.full(n, -1, np.int64)
    stack = np.empty(max(n, 1), np.int64)
    label = 0
    for root in range(n):
        if comp[root] >= 0:
            continue
        comp[root] = label
        stack[0] = root
        top = 1
        while top > 0:
            top -= 1
            u = stack[top]
            for q in range(indptr[u], indptr[u + 1]):
                w = indices[q]
                if comp[w] < 0:
                    comp[w] = label
                    parent[w] = u
                    depth[w] = depth[u] + 1
                    up[w] = clear[q]
                    stack[top] = w
                    top += 1
        label += 1
    return parent, depth, up, comp


@nb.njit(cache=True)
def _bottleneck(a, b, parent, depth, up, comp):
    """Smallest edge clearance on the forest path a..b (-1 if in different trees).

    In a maximum spanning forest this is the largest bottleneck of any graph path.
    """
    if comp[a] != comp[b]:
        return -1.0
    m = np.inf
    while depth[a] > depth[b]:
        m = min(m, up[a])
        a = parent[a]
    while depth[b] > depth[a]:
        m = min(m, up[b])
        b = parent[b]
    while a != b:
        m = min(m, up[a], up[b])
        a = parent[a]
        b = parent[b]
    return m


def _grid_args(pmap: PolygonMap) -> tuple:
    """The ring arrays and the edge grid of the map's segment index, as the kernels take
    them: ``(vertices, nxt, prv, start, items, grid)``; edge ``i`` runs from vertex ``i``."""
    seg = pmap.segment_index.arrays
    return (np.ascontiguousarray(pmap.vertices, dtype=float),
            np.ascontiguousarray(pmap.vertex_next, dtype=np.int64),
            np.ascontiguousarray(pmap.vertex_prev, dtype=np.int64),
            seg.start, seg.items, seg.grid)


def _diagram(pmap: PolygonMap, h_max: float, scale: float) -> dict[str, Any]:
    """Nodes, edges and node clearances of the sampled GVD (spacings times ``scale``)."""
    pts, ring, place, ring_size = _sample_rings(pmap, h_max, scale)
    vor = _voronoi(pts)
    rv = np.asarray(vor.ridge_vertices, dtype=np.int64).reshape(-1, 2)
    ra, rb = vor.ridge_points[:, 0], vor.ridge_points[:, 1]
    apart = np.abs(place[ra] - place[rb])
    apart = np.minimum(apart, ring_size[ring[ra]] - apart)
    keep = (rv >= 0).all(axis=1) & ((ring[ra] != ring[rb]) | (apart > _NEAR))
    rv, gen = rv[keep], ra[keep]
    used, first = np.unique(rv, return_index=True)
    xy = vor.vertices[used]
    # Most Voronoi vertices of the samples lie inside obstacles or far outside the map.
    box = pmap.bounds
    near = (xy[:, 0] >= box[0]) & (xy[:, 0] <= box[2]) & (xy[:, 1] >= box[1]) \
        & (xy[:, 1] <= box[3])
    v, nxt, prv, start, items, grid = _grid_args(pmap)
    clear = np.zeros(len(used))
    free = np.zeros(len(used), bool)
    clear[near], free[near] = _clearance_points(v, nxt, prv, start, items, grid,
                                                np.ascontiguousarray(xy[near]))
    # A vertex on the boundary belongs to no passage; one strictly inside is in closed free
    # space, which is what the blocking predicate asks of its end points.
    inside = free & (clear > pmap.tolerance)
    # A ridge vertex is as far from its generating samples as from the nearest boundary
    # point, up to the spacing there (a factor of about 1.15 at most at the spacing rule).
    # Much farther, the samples near it are too sparse for the diagram to mean anything: the
    # far side of a thin spike or wall claiming a strip along its near side.
    reach = np.hypot(*(xy - pts[np.repeat(gen, 2)[first]]).T)
    inside &= reach <= _REACH * clear + pmap.tolerance
    local = np.full(len(vor.vertices), -1, np.int64)
    local[used] = np.arange(len(used))
    e = local[rv]
    e = e[inside[e[:, 0]] & inside[e[:, 1]]]
    e = e[e[:, 0] != e[:, 1]]
    e = np.unique(np.sort(e, axis=1), axis=0) if len(e) else e.reshape(0, 2)
    if len(e):
        e = e[pmap.segment_index.free(xy[e[:, 0]], xy[e[:, 1]])]
    nodes = np.unique(e)
    remap = np.full(len(used), -1, np.int64)
    remap[nodes] = np.arange(len(nodes))
    return {
        "pos": xy[nodes], "edges": remap[e], "node_clear": clear[nodes],
        "samples": len(pts), "voronoi_vertices": len(vor.vertices),
        "ridges": len(vor.ridge_points),
    }


def _pieces_per_component(pmap: PolygonMap, pos: np.ndarray, labels: np.ndarray,
                          n_labels: int) -> np.ndarray:
    """Free-component index of each roadmap piece (all nodes of a piece share one)."""
    rep = np.zeros(n_labels, np.int64)
    rep[labels[::-1]] = np.arange(len(labels))[::-1]
    pts = shapely.points(pos[rep])
    where = np.full(n_labels, -1, np.int64)
    for i, comp in enumerate(pmap.components):
        hit = shapely.intersects(comp, pts)
        where[hit & (where < 0)] = i
    return where


@register
class VoronoiRoadmap(PolygonPlanner):
    """Maximum-clearance paths along the generalised Voronoi diagram of the free space.

    The diagram comes from the Voronoi diagram of boundary samples whose spacing adapts to
    the map, dense only where the diagram comes close to the boundary: every vertex is a
    sample; along an edge the spacing is about the local clearance of the diagram (the
    radius of the largest free disc touching the edge there), a third of it between
    parallel walls (where every point of the mid line is a bottleneck), at most 1.5 times
    the thickness of a thin wall behind the edge, never above ``resolution`` and never
    growing faster than half the distance along the ring. So a long edge far from everything
    gets a sample every ``resolution``, and one across a narrow gap a few per gap width.
    Where a vertex faces an edge across a bottleneck, the vertex's foot on the edge is a
    sample too, which makes the bottleneck clearance exact; the tip of a sharp spike keeps
    other samples off, so that samples do not see through the spike. See the module notes.

    Parameters
    ----------
    pmap : PolygonMap
        The map; it is not copied.
    resolution : float, optional
        Largest spacing of the boundary samples, in map units (> 0). Default
        :func:`default_resolution` (``extent / 100``); at most ``extent / 20`` is used. Near
        other boundaries the spacing is finer (down to ``resolution / 64``); the build
        halves every spacing when the diagram of a free component falls apart, so
        ``build_stats.extra["resolution"]`` (the largest spacing used) may be smaller.

    Attributes
    ----------
    graph : networkx.Graph
        Frozen roadmap: node ``"pos"``, ``"kind"`` = ``"voronoi"``, ``"clearance"``; edge
        ``"weight"`` = length, ``"clearance"`` = minimum clearance along the edge.
    build_stats : BuildStats
        Build time, graph size, and ``resolution`` (largest spacing used), ``samples``,
        ``voronoi_vertices``, ``ridges``, ``refinements``, ``pruned_nodes``.

    Raises
    ------
    InvalidOptionError
        For a resolution that is not a finite number > 0, or so small that the sampling
        would not fit in memory.

    Notes
    -----
    A query returns the path start -> retraction -> roadmap -> retraction -> goal (or the
    straight segment when the goal is in sight), or ``NO_PATH`` when start and goal lie in
    different free components; ``max_expansions`` bounds the A* expansions. Its
    ``stats.extra`` holds ``min_clearance`` (over the whole path), ``roadmap_clearance``
    (over the part between the two retraction points; the whole path's for a straight
    segment), ``start_link`` / ``goal_link`` (``"gradient"``, ``"node"`` or ``"direct"``),
    ``width`` (the bottleneck clearance of the route) and ``visibility_checks``.

    Examples
    --------
    >>> import polyplan
    >>> pmap = polyplan.datasets.load("office")
    >>> vr = polyplan.VoronoiRoadmap(pmap)
    >>> res = vr.query((2.0, 2.0), (27.0, 17.0))
    >>> res.status
    <Status.SOLVED: 'solved'>
    >>> vg = polyplan.VisibilityGraph(pmap).query((2.0, 2.0), (27.0, 17.0))
    >>> bool(res.length >= vg.length)
    True
    >>> bool(res.stats.extra["roadmap_clearance"] > 0)
    True
    """

    name: ClassVar[str] = "voronoi_roadmap"
    optimal: ClassVar[bool] = False
    any_angle: ClassVar[bool] = True
    incremental: ClassVar[bool] = False

    def __init__(self, pmap: PolygonMap, *, resolution: float | None = None) -> None:
        super().__init__(pmap)
        res = check_number("resolution", resolution, above=0, allow_none=True,
                           fix="give the boundary sample spacing in map units, or None for "
                               "the default")
        t0 = time.perf_counter()
        self.resolution = default_resolution(pmap) if res is None else res
        xmin, ymin, xmax, ymax = pmap.bounds
        # Coarser than this no map's walls hold enough samples for a connected diagram, and
        # the search for the edges near each edge would take all pairs.
        h_max = min(self.resolution, _COARSEST * max(xmax - xmin, ymax - ymin))
        self._walls = _Walls(pmap)
        scale = 1.0
        refinements = 0
        while True:
            d = _diagram(pmap, h_max, scale)
            n = len(d["pos"])
            csr = coo_matrix((np.ones(len(d["edges"])), (d["edges"][:, 0], d["edges"][:, 1])),
                             shape=(n, n)).tocsr()
            n_labels, labels = connected_components(csr, directed=False)
            where = _pieces_per_component(pmap, d["pos"], labels, n_labels)
            pieces = np.bincount(where[where >= 0], minlength=len(pmap.components))
            if (pieces == 1).all() or refinements >= _REFINE:
                break
            try:
                # Only to hit the sample cap before qhull does.
                _check_sample_count(pmap, h_max, d["samples"] * 2.0)
            except InvalidOptionError:
                break
            scale /= 2
            refinements += 1
        pos, edges, node_clear = d["pos"], d["edges"], d["node_clear"]
        # Keep the largest piece per free component: a stray piece would strand a query
        # whose retraction lands on it.
        size = np.bincount(labels, minlength=n_labels)
        best = {}
        for lab in np.argsort(-size, kind="stable"):
            best.setdefault(int(where[lab]), int(lab))
        keep_label = np.zeros(n_labels, bool)
        keep_label[[lab for comp, lab in best.items() if comp >= 0]] = True
        keep = keep_label[labels]
        remap = np.full(n, -1, np.int64)
        remap[keep] = np.arange(int(keep.sum()))
        pruned = int(n - keep.sum())
        pos, node_clear = pos[keep], node_clear[keep]
        edges = remap[edges[keep[edges[:, 0]]]]
        v, nxt, _, start, items, grid = _grid_args(pmap)
        a, b = pos[edges[:, 0]], pos[edges[:, 1]]
        edge_clear = _clearance_segments(
            v, nxt, start, items, grid, np.ascontiguousarray(a), np.ascontiguousarray(b),
            np.minimum(node_clear[edges[:, 0]], node_clear[edges[:, 1]]))
        self._edges = edges
        self._edge_clear = edge_clear
        # Python floats: make_roadmap then skips a numpy scalar conversion per node.
        self.graph = make_roadmap(pos, edges, kind="voronoi",
                                  attrs={"clearance": node_clear.tolist()})
        # Edge data dicts stay writable on a frozen graph; this is still part of the build.
        nx.set_edge_attributes(self.graph, dict(zip(
            zip(edges[:, 0].tolist(), edges[:, 1].tolist(), strict=True),
            edge_clear.tolist(), strict=True)), "clearance")
        self._arrays = RoadmapArrays.from_edges(pos, edges)
        # Edge ids ride through the same CSR construction, so clearances line up with it.
        ids = RoadmapArrays.from_edges(pos, edges, np.arange(len(edges), dtype=float))
        self._csr_clear = edge_clear[ids.weights.astype(np.int64)]
        self._csr_clear.setflags(write=False)
        self._forest = self._max_spanning_forest(len(pos), edges, edge_clear)
        self._edge_tree = shapely.STRtree(
            shapely.linestrings(np.stack([a, b], axis=1))
        ) if len(edges) else None
        self._kd = cKDTree(pos) if len(pos) else None
        self._ray_length = 2.0 * math.hypot(xmax - xmin, ymax - ymin)
        self.build_stats = BuildStats(
            time_s=time.perf_counter() - t0,
            nodes=len(pos),
            edges=len(edges),
            extra={"resolution": h_max * scale, "samples": d["samples"],
                   "voronoi_vertices": d["voronoi_vertices"], "ridges": d["ridges"],
                   "refinements": refinements, "pruned_nodes": pruned},
        )

    @staticmethod
    def _max_spanning_forest(n: int, edges: np.ndarray, clear: np.ndarray):
        if n == 0:
            return None
        # Integer ranks as weights: exact, positive (csgraph drops explicit zeros), and the
        # edge id can be read back, so no clearance is ever rounded on the way.
        order = np.argsort(-clear, kind="stable")
        rank = np.empty(len(order), np.int64)
        rank[order] = np.arange(len(order))
        m = coo_matrix(((rank + 1).astype(float), (edges[:, 0], edges[:, 1])),
                       shape=(n, n)).tocsr()
        tree = minimum_spanning_tree(m)
        tree = (tree + tree.T).tocsr()
        edge_of = order[tree.data.astype(np.int64) - 1]
        return _root_forest(tree.indptr.astype(np.int64), tree.indices.astype(np.int64),
                            clear[edge_of], n)

    def __repr__(self) -> str:
        return (f"VoronoiRoadmap({self.pmap!r}, resolution={self.resolution:g}) with "
                f"{self.build_stats.nodes} nodes, {self.build_stats.edges} edges")

    # -- retraction -----------------------------------------------------------------------

    def _gradient(self, p: np.ndarray) -> np.ndarray:
        """Unit direction in which clearance grows fastest at p (inward on the boundary)."""
        j, q = self._walls.nearest(p)
        dist = float(np.hypot(*(p - q)))
        if dist > self.pmap.tolerance:
            return (p - q) / dist
        a, b = self._walls.a[j], self._walls.b[j]
        tol = self.pmap.tolerance
        if np.hypot(*(p - a)) <= tol or np.hypot(*(p - b)) <= tol:
            i = j if np.hypot(*(p - a)) <= tol else int(self.pmap.vertex_next[j])
            v = self.pmap.vertices
            c, nx_, pv = v[i], v[self.pmap.vertex_next[i]], v[self.pmap.vertex_prev[i]]
            # Free space runs counter-clockwise from the next edge to the previous one.
            a_n = math.atan2(nx_[1] - c[1], nx_[0] - c[0])
            a_p = math.atan2(pv[1] - c[1], pv[0] - c[0])
            ang = a_n + ((a_p - a_n) % (2 * math.pi)) / 2
            return np.array([math.cos(ang), math.sin(ang)])
        e = (b - a) / float(np.hypot(*(b - a)))
        return np.array([-e[1], e[0]])  # free space lies left of every edge

    def _retract(self, p: np.ndarray) -> tuple[str, np.ndarray | None, int, int]:
        """Where p joins the roadmap: ("gradient", point, edge), ("node", None, node) or
        ("none", None, -1), and the number of visibility checks made."""
        checks = 0
        if self._edge_tree is not None:
            d = self._gradient(p)
            far = p + self._ray_length * d
            cand = self._edge_tree.query(shapely.linestrings([p, far]), predicate="intersects")
            if len(cand):
                pos = self._arrays.pos
                a, b = pos[self._edges[cand, 0]], pos[self._edges[cand, 1]]
                e = b - a
                ap = a - p
                den = d[0] * e[:, 1] - d[1] * e[:, 0]
                ok = np.abs(den) > 1e-12 * np.hypot(e[:, 0], e[:, 1])
                den = np.where(ok, den, 1.0)
                s = (ap[:, 0] * e[:, 1] - ap[:, 1] * e[:, 0]) / den
                s = np.where(ok & (s >= 0), s, np.inf)
                k = int(np.argmin(s))
                if math.isfinite(s[k]):
                    r = p + s[k] * d
                    checks += 1
                    if self.pmap.segments_free(p, r)[0]:
                        return "gradient", r, int(cand[k]), checks
        if self._kd is not None:
            n = self._arrays.n
            k = min(8, n)
            while True:
                _, ids = self._kd.query(p, k=k)
                ids = np.atleast_1d(ids)
                free = self.pmap.segments_free(np.broadcast_to(p, (len(ids), 2)),
                                               self._arrays.pos[ids])
                checks += len(ids)
                if free.any():
                    return "node", None, int(ids[int(np.argmax(free))]), checks
                if k >= n:
                    break
                k = min(8 * k, n)
        return "none", None, -1, checks

    # -- query ----------------------------------------------------------------------------

    def _plan(self, s: np.ndarray, t: np.ndarray, budget: int) -> Plan:
        if self.pmap.segments_free(s, t)[0]:
            c = float(self._walls.segments(s, t)[0])
            return Plan.straight(s, t, visibility_checks=1, start_link="direct",
                                 goal_link="direct", min_clearance=c, roadmap_clearance=c)
        how_s, r_s, at_s, n_s = self._retract(s)
        how_t, r_t, at_t, n_t = self._retract(t)
        checks = 1 + n_s + n_t
        extra: dict[str, Any] = {"start_link": how_s, "goal_link": how_t,
                                 "visibility_checks": checks}
        if how_s == "none" or how_t == "none":
            return self._fail(Status.NO_PATH, extra)
        points = [s, t]
        entries = []  # per end: (overlay ids joined to the roadmap, [(node, clearance)])
        for k, (how, r, at) in enumerate(((how_s, r_s, at_s), (how_t, r_t, at_t))):
            if how == "gradient":
                points.append(r)
                u, v = (int(x) for x in self._edges[at])
                # Each half of the edge met keeps its own clearance: the whole edge's minimum
                # may lie on the half the path does not take.
                c_u, c_v = self._walls.segments(np.array([r, r]), self._arrays.pos[[u, v]])
                entries.append((len(points) - 1, [(u, float(c_u)), (v, float(c_v))]))
            else:
                entries.append((k, [(at, math.inf)]))
        parent, depth, up, comp = self._forest
        # The widest route: max over entry pairs of the weakest link on the forest path.
        width = -1.0
        for a, ca in entries[0][1]:
            for b, cb in entries[1][1]:
                width = max(width, min(ca, cb, _bottleneck(a, b, parent, depth, up, comp)))
        same_edge = how_s == how_t == "gradient" and at_s == at_t
        if same_edge:
            width = max(width, float(self._walls.segments(r_s, r_t)[0]))
        if width < 0:
            return self._fail(Status.NO_PATH, extra)
        base = self._arrays
        narrow = base.with_weights(np.where(self._csr_clear >= width, base.weights, np.inf))
        overlay = Overlay(narrow, points)
        for k, (how, at) in enumerate(((how_s, at_s), (how_t, at_t))):
            if how == "gradient":
                ov = entries[k][0]
                overlay.link(k, [overlay.node(ov)])
                # The half of the edge met that is narrower than the route stays closed,
                # as every roadmap edge that narrow is.
                overlay.link(ov, [node for node, c in entries[k][1] if c >= width])
            else:
                overlay.link(k, [at])
        if same_edge:
            overlay.link(entries[0][0], [overlay.node(entries[1][0])])
        out = search(narrow, overlay.node(0), overlay.node(1), overlay=overlay,
                     max_expansions=budget)
        extra["width"] = width
        if out.status is not Status.SOLVED:
            return self._fail(out.status, extra, out.expansions, out.generated)
        path = overlay.position(out.nodes)
        path[0], path[-1] = s, t
        seg = self._path_clearance(out.nodes, path)
        extra["min_clearance"] = float(seg.min())
        extra["roadmap_clearance"] = float(seg[1:-1].min()) if len(seg) > 2 else \
            float(self._walls.points(path[1:-1]).min())
        return Plan(Status.SOLVED, path, out.expansions, out.generated, extra)

    def _path_clearance(self, ids: list[int], path: np.ndarray) -> np.ndarray:
        """Minimum clearance of each path segment; roadmap edges reuse the build's values."""
        base = self._arrays
        out = np.empty(len(path) - 1)
        legs = []
        for k, (u, v) in enumerate(zip(ids[:-1], ids[1:], strict=True)):
            if u < base.n and v < base.n:
                lo, hi = base.indptr[u], base.indptr[u + 1]
                out[k] = self._csr_clear[lo + int(np.flatnonzero(base.indices[lo:hi] == v)[0])]
            else:
                legs.append(k)
        if legs:
            legs_a = np.array(legs)
            out[legs_a] = self._walls.segments(path[legs_a], path[legs_a + 1])
        return out

    @staticmethod
    def _fail(status: Status, extra: dict, expansions: int = 0, generated: int = 0) -> Plan:
        extra.update(min_clearance=math.nan, roadmap_clearance=math.nan)
        return Plan(status, None, expansions, generated, extra)
