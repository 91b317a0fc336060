"""Graphs as CSR arrays, and the compiled best-first search over them.

A roadmap's search view (:class:`polyplan.planning.roadmap.RoadmapArrays`) and a query's
overlay are both named tuples of four arrays, ``(indptr, indices, weights, pos)``: the
neighbours of id ``u`` are ``indices[indptr[u]:indptr[u + 1]]`` at ``weights`` of the same
slice, and ``pos`` holds the positions of the graph's own nodes. The overlay's ``indptr``
spans the base ids and its own (``base.n + k`` for overlay node ``k``), so one search runs
on both without a copy of the base graph.

:func:`csr_from_edges` is the only place an edge list becomes CSR arrays.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from polyplan.core.result import BUDGET_CODE, GROW_CODE, NO_PATH_CODE, SOLVED_CODE
from polyplan.kernels.heap import heap_new, heap_pop, heap_push

__all__ = ["csr_from_edges", "best_first", "search_capacity"]


def csr_from_edges(n: int, src: np.ndarray, dst: np.ndarray,
                   weights: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """CSR ``(indptr, indices, weights)`` of an undirected graph on ids ``0..n-1``.

    Parameters
    ----------
    n : int
        Number of ids.
    src, dst : int arrays of shape (m,)
        The edges, each given once; both directions are stored.
    weights : float array of shape (m,)

    Examples
    --------
    >>> indptr, indices, w = csr_from_edges(3, np.array([0, 1]), np.array([1, 2]),
    ...                                     np.array([1.0, 2.0]))
    >>> indptr.tolist(), indices.tolist(), w.tolist()
    ([0, 1, 3, 4], [1, 2, 0, 1], [1.0, 2.0, 1.0, 2.0])
    """
    src = np.asarray(src, dtype=np.int64).reshape(-1)
    dst = np.asarray(dst, dtype=np.int64).reshape(-1)
    w = np.asarray(weights, dtype=float).reshape(-1)
    s2, d2, w2 = np.concatenate([src, dst]), np.concatenate([dst, src]), np.concatenate([w, w])
    order = np.argsort(s2, kind="stable")
    indptr = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(s2, minlength=n), out=indptr[1:])
    return indptr, d2[order], w2[order]


@nb.njit(cache=True, inline="always")
def _xy(base, extra, v):
    nb_ = base.pos.shape[0]
    if v < nb_:
        return base.pos[v, 0], base.pos[v, 1]
    return extra.pos[v - nb_, 0], extra.pos[v - nb_, 1]


# Inlined, and it never replaces the heap: a heap variable reassigned inside the search
# loop costs reference counting on every expansion (measured: a third of the search time on
# a 35k-node portal graph). A full heap stops the search with GROW_CODE instead.
@nb.njit(cache=True, inline="always")
def _relax(u, gu, lo, hi, indices, weights, g, parent, closed, heap, size, tx, ty, base,
           extra, use_h):
    pushed = 0
    for q in range(lo, hi):
        v = indices[q]
        if closed[v]:
            continue
        gv = gu + weights[q]
        if gv < g[v]:
            if size == heap.shape[0]:
                return size, pushed, True
            g[v] = gv
            parent[v] = u
            h = 0.0
            if use_h:
                vx, vy = _xy(base, extra, v)
                h = math.hypot(vx - tx, vy - ty)
            size = heap_push(heap, size, gv + h, gv, v)
            pushed += 1
    return size, pushed, False


@nb.njit(cache=True)
def best_first(base, extra, source, target, use_h, max_exp, capacity):
    """A* (``use_h``: Euclidean distance to ``target``) or Dijkstra from ``source`` over a
    base graph and an overlay, with an open list of ``capacity`` entries.

    With ``target < 0`` it runs until the open list is empty (the full distance field).
    Edge weights must be at least the Euclidean distance of their ends for A* to be exact.

    Returns
    -------
    g, parent, expansions, generated, code
        Costs (``inf`` where unreached), parents (-1 at the source and unreached ids), the
        counters, and the status code (:data:`~polyplan.core.result.SOLVED_CODE`, ...), or
        :data:`~polyplan.core.result.GROW_CODE` when the open list ran out of room: then
        nothing else is meaningful, and the caller runs the search again with more
        (:func:`search_capacity` gives the first capacity to try).
    """
    nbase = base.pos.shape[0]
    n = nbase + extra.pos.shape[0]
    g = np.full(n, np.inf)
    parent = np.full(n, -1, np.int64)
    closed = np.zeros(n, np.bool_)
    tx = ty = 0.0
    if target >= 0:
        tx, ty = _xy(base, extra, target)
    g[source] = 0.0
    heap = heap_new(capacity)
    size = heap_push(heap, 0, 0.0, 0.0, source)
    expansions = 0
    generated = 1
    code = NO_PATH_CODE
    while size > 0:
        u, gu, size = heap_pop(heap, size)
        if closed[u] or gu > g[u]:
            continue  # stale entry: lazy deletion instead of a decrease-key
        closed[u] = True
        expansions += 1
        if u == target:
            code = SOLVED_CODE
            break
        if max_exp >= 0 and expansions >= max_exp:
            code = BUDGET_CODE
            break
        if u < nbase:
            size, p, full = _relax(u, gu, base.indptr[u], base.indptr[u + 1], base.indices,
                                   base.weights, g, parent, closed, heap, size, tx, ty, base,
                                   extra, use_h)
            generated += p
            if full:
                return g, parent, expansions, generated, GROW_CODE
        size, p, full = _relax(u, gu, extra.indptr[u], extra.indptr[u + 1], extra.indices,
                               extra.weights, g, parent, closed, heap, size, tx, ty, base,
                               extra, use_h)
        generated += p
        if full:
            return g, parent, expansions, generated, GROW_CODE
    return g, parent, expansions, generated, code


def search_capacity(base, extra) -> int:
    """The open list a search over ``base`` and ``extra`` gets first: room for every node
    once (lazy deletion can hold a node more than once, which then costs a rerun)."""
    return max(64, base.pos.shape[0] + extra.pos.shape[0] + 16)
