"""The one open list of every compiled search: an array heap with rounding-tolerant ties.

One float array of shape (capacity, 3) holds ``(f, g, node)`` per entry, so a comparison
touches one cache line instead of three arrays. An entry leaves first when its ``f`` is
smaller; on equal ``f`` the larger ``g`` leaves first: on open ground many nodes share the
optimal ``f``, and taking the deepest one first finishes along the path instead of widening
the band of equal-``f`` nodes.

``f`` values count as equal within rounding (see :func:`first`): costs sum segment lengths
(or 1s and sqrt(2)s) in different orders along different paths, so mathematically equal
``f`` differ in their last bits, and an exact comparison would let that noise, not ``g``,
break the tie. The tolerance, ``1e-12`` of the values, is far below the smallest difference
of two distinct path costs the searches meet (on grids, ``a + b sqrt(2)`` differ by about
``1e-4`` at 512 x 512), so no true order changes.

Entries are never updated in place: an improved node is pushed again and the stale entry is
skipped when it surfaces (lazy deletion), which is cheaper than a decrease-key with a
position map. Searches that order by another pair of keys store them as ``(f, g)``: D* Lite
stores ``(k1, -k2)`` so that the smaller ``k2`` leaves first.

Examples
--------
>>> heap = heap_new(4)
>>> size = 0
>>> for f, g, node in ((3.0, 1.0, 7), (2.0, 0.5, 8), (2.0, 1.5, 9)):
...     heap = heap_room(heap, size)
...     size = heap_push(heap, size, f, g, node)
>>> order = []
>>> while size:
...     node, g, size = heap_pop(heap, size)
...     order.append(int(node))
>>> order
[9, 8, 7]
"""

from __future__ import annotations

import numba as nb
import numpy as np

from polyplan.kernels.arrays import grown

__all__ = ["heap_new", "heap_grow", "heap_room", "heap_push", "heap_pop", "heap_top", "first"]


@nb.njit(cache=True)
def heap_new(capacity):
    """An empty heap with room for ``capacity`` entries (at least 16)."""
    return np.empty((max(capacity, 16), 3), np.float64)


@nb.njit(cache=True)
def heap_grow(heap):
    """A copy of the heap with twice the room."""
    return grown(heap, 2 * heap.shape[0], heap.shape[0])


@nb.njit(cache=True, inline="always")
def heap_room(heap, size):
    """The heap itself, or a copy with twice the room when all ``size`` rows are taken;
    call it before :func:`heap_push`, which needs a free row (growing replaces the array)."""
    if size < heap.shape[0]:
        return heap
    return heap_grow(heap)


@nb.njit(cache=True, inline="always")
def first(f1, g1, f2, g2):
    """Whether entry ``(f1, g1)`` leaves the heap before ``(f2, g2)``: smaller ``f``, and on
    ``f`` equal within ``1e-12`` of the values, larger ``g``. ``f`` must be finite."""
    tol = 1e-12 * (abs(f1) + abs(f2) + 1.0)
    if f1 < f2 - tol:
        return True
    if f2 < f1 - tol:
        return False
    return g1 > g2


@nb.njit(cache=True, inline="always")
def heap_push(heap, size, f, g, node):
    """Insert ``(f, g, node)`` into a heap of ``size`` entries; returns the new size. The
    heap needs a free row (:func:`heap_room`)."""
    i = size
    while i > 0:
        p = (i - 1) >> 1
        pf = heap[p, 0]
        if first(f, g, pf, heap[p, 1]):
            heap[i, 0] = pf
            heap[i, 1] = heap[p, 1]
            heap[i, 2] = heap[p, 2]
            i = p
        else:
            break
    heap[i, 0] = f
    heap[i, 1] = g
    heap[i, 2] = node
    return size + 1


@nb.njit(cache=True, inline="always")
def heap_top(heap):
    """``(f, g, node)`` of the first entry of a non-empty heap, which stays in it."""
    return heap[0, 0], heap[0, 1], np.int64(heap[0, 2])


@nb.njit(cache=True, inline="always")
def heap_pop(heap, size):
    """Remove the first entry of a non-empty heap; returns ``(node, g, new size)``."""
    node = np.int64(heap[0, 2])
    g_top = heap[0, 1]
    size -= 1
    if size > 0:
        # The last entry drops into the hole at the root, which moves down one level per
        # step (one write per level instead of a swap).
        f = heap[size, 0]
        g = heap[size, 1]
        x = heap[size, 2]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            right = child + 1
            if right < size and first(heap[right, 0], heap[right, 1], heap[child, 0],
                                      heap[child, 1]):
                child = right
            cf = heap[child, 0]
            if first(cf, heap[child, 1], f, g):
                heap[i, 0] = cf
                heap[i, 1] = heap[child, 1]
                heap[i, 2] = heap[child, 2]
                i = child
            else:
                break
        heap[i, 0] = f
        heap[i, 1] = g
        heap[i, 2] = x
    return node, g_top, size
