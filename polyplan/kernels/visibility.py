"""Visibility between corners of the free space, compiled: the visibility graph's kernels.

A corner is a vertex of the free space's rings; with ``reduced`` only the corners that
point into free space are nodes, and a pair of them is joined only when the line between
them is tangent at both ends (:func:`~polyplan.kernels.geometry.tangent_at`): a shortest
path never uses any other edge. Visibility itself is the exact segment predicate of
:mod:`polyplan.kernels.segments`. The graph's build (:func:`visible_pairs`) does not test
every pair: a shadow-casting scan from each corner
(:mod:`polyplan.kernels.shadow_scan`) lists the few it may see, and only those are tested.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from polyplan.kernels.arrays import grown
from polyplan.kernels.geometry import tangent_at
from polyplan.kernels.segments import segment_blocked
from polyplan.kernels.shadow_scan import (
    Corners,
    View,
    grown_scan,
    new_scan,
    scan,
    scan_cells,
)

__all__ = ["RingArrays", "visible_pairs", "visible_from"]


class RingArrays(NamedTuple):
    """The vertices of a map's rings as the kernels take them
    (:attr:`polyplan.PolygonMap.ring_arrays`).

    Attributes
    ----------
    vertices : float ndarray of shape (V, 2)
        Oriented so that free space lies left of ``vertices[i] -> vertices[nxt[i]]``.
    prev, nxt : int64 ndarrays of shape (V,)
        The neighbours of each vertex on its ring.
    """

    vertices: np.ndarray
    prev: np.ndarray
    nxt: np.ndarray


@nb.njit(cache=True, inline="always")
def _tangent_at_corner(rings, x0, y0, i, tol):
    V, P, N = rings.vertices, rings.prev, rings.nxt
    return tangent_at(x0, y0, V[i, 0], V[i, 1], V[P[i], 0], V[P[i], 1], V[N[i], 0],
                      V[N[i], 1], tol)


@nb.njit(cache=True)
def visible_pairs(nodes, rings, reduced, seg, is_corner, margin):
    """The pairs ``(a, b)``, ``a < b``, of positions in ``nodes`` (vertex ids) whose
    corners see each other (and, with ``reduced``, are bitangent); returns
    ``(pairs (m, 2) sorted by a then b, segment tests made)``.

    ``nodes`` must be increasing. One shadow-casting scan from each node
    (:func:`~polyplan.kernels.shadow_scan.scan`, unbounded, over the nodes bucketed by cell)
    lists the later nodes it may see, tangent at both ends with ``reduced``; each is
    confirmed by the exact segment test, from the earlier node. The scan never leaves out a
    node that is seen, and rarely reports one that is not, so the pairs are those of testing
    every (bitangent) pair, at a cost bounded by what each node sees. (That takes a
    validated map, whose vertices lie more than ten tolerances apart: a node nearer than the
    margin is seen before any shadow is cast, but the obstacle's wedge at a corner is dark
    from the start.) ``is_corner`` (bool (V,)) marks the corners that point into free space
    and ``margin`` is the scans' margin in map units
    (:data:`~polyplan.kernels.shadow_scan.MARGIN_TOLERANCES` tolerances).
    """
    V = rings.vertices
    k = nodes.shape[0]
    for a in range(1, k):
        if nodes[a] <= nodes[a - 1]:
            raise ValueError("visible_pairs: nodes must be vertex ids in increasing order")
    cells = scan_cells(V, nodes, seg)
    flags = Corners(is_corner)
    sc = new_scan()
    pos_of = np.full(V.shape[0], -1, np.int64)
    for a in range(k):
        pos_of[nodes[a]] = a
    row = np.empty(64, np.int64)
    out = np.empty((4 * k + 16, 2), np.int64)
    m = 0
    tests = 0
    for a in range(k):
        i = nodes[a]
        xi, yi = V[i, 0], V[i, 1]
        view = View(xi, yi, i, xi, yi, xi, yi, 0.0, -np.inf, np.inf)
        while True:
            # Nodes are in vertex order: the scan reports only those after a.
            n, _ = scan(view, rings, flags, cells, seg, margin, sc, reduced, i)
            if n >= 0:
                break
            sc = grown_scan(sc)
        if row.shape[0] < n:
            row = np.empty(2 * n, np.int64)
        r = 0
        for q in range(n):
            c = sc.out[q]
            if c < 0:
                continue
            row[r] = pos_of[c]
            r += 1
        row[:r].sort()
        if m + r > out.shape[0]:
            out = grown(out, max(2 * out.shape[0], m + r), m)
        for q in range(r):
            b = row[q]
            j = nodes[b]
            tests += 1
            if segment_blocked(seg, xi, yi, V[j, 0], V[j, 1]):
                continue
            out[m, 0] = a
            out[m, 1] = b
            m += 1
    return out[:m], tests


@nb.njit(cache=True)
def visible_from(x, y, nodes, rings, reduced, seg):
    """Positions in ``nodes`` whose corners the free point ``(x, y)`` sees (with
    ``reduced``, only where the line is tangent at the corner); returns
    ``(positions, tests made)``."""
    V = rings.vertices
    k = nodes.shape[0]
    seen = np.empty(k, np.int64)
    m = 0
    tests = 0
    for a in range(k):
        i = nodes[a]
        if reduced and not _tangent_at_corner(rings, x, y, i, seg.tol):
            continue
        tests += 1
        if not segment_blocked(seg, x, y, V[i, 0], V[i, 1]):
            seen[m] = a
            m += 1
    return seen[:m], tests
