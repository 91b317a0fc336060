"""Reading a path back out of a search: the walk along a parent array, or along the
predecessors of a goal field."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["trace_parents", "end_path"]


@nb.njit(cache=True)
def trace_parents(parent, goal):
    """Ids from the root of ``goal``'s parent chain to ``goal`` (the root's parent is -1).

    Examples
    --------
    >>> trace_parents(np.array([-1, 0, 1, 1]), 3).tolist()
    [0, 1, 3]
    """
    k = 1
    u = goal
    while parent[u] >= 0:
        u = parent[u]
        k += 1
    out = np.empty(k, np.int64)
    u = goal
    for i in range(k - 1, -1, -1):
        out[i] = u
        u = parent[u]
    return out


@nb.njit(cache=True)
def end_path(sx, sy, pos, pred, u, gx, gy):
    """The world path from ``s`` through node ``u``'s chain of ``pred`` to the goal, and its
    length: ``s``, ``pos[u]``, ``pos[pred[u]]``, ... up to the goal, whose id is
    ``k = len(pos)``, then the goal ``(gx, gy)``; just ``s`` and the goal when ``u == k``.
    ``pos[u]`` is left out when it is ``s`` itself (a start on a node).

    The ends are the exact floats given, and the array is new: a result may keep it.

    Examples
    --------
    >>> pos = np.array([[1.0, 0.0], [1.0, 1.0]])
    >>> path, length = end_path(0.0, 0.0, pos, np.array([1, 2]), 0, 2.0, 1.0)
    >>> path.tolist(), length
    ([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 1.0]], 3.0)
    """
    k = pos.shape[0]
    n = 2
    v = u
    while v != k and v >= 0 and n <= k + 1:  # D falls along pred: it ends at the goal
        n += 1
        v = pred[v]
    if u != k and pos[u, 0] == sx and pos[u, 1] == sy:
        n -= 1
        u = pred[u]
    out = np.empty((n, 2))
    out[0, 0] = sx
    out[0, 1] = sy
    v = u
    for i in range(1, n - 1):
        out[i, 0] = pos[v, 0]
        out[i, 1] = pos[v, 1]
        v = pred[v]
    out[n - 1, 0] = gx
    out[n - 1, 1] = gy
    length = 0.0
    for i in range(1, n):
        length += math.hypot(out[i, 0] - out[i - 1, 0], out[i, 1] - out[i - 1, 1])
    return out, length
