"""Growable arrays inside compiled loops: a list of int64 that doubles its room when full.

A kernel keeps ``(buffer, count)`` and writes with :func:`append`, which returns the buffer
(a new one, twice as long, when ``count`` filled the old one); the caller keeps only
``buffer[:count]`` at the end.

Examples
--------
>>> import numpy as np
>>> from polyplan.kernels.arrays import append
>>> buf, n = np.empty(1, np.int64), 0
>>> for v in (4, 5, 6):
...     buf = append(buf, n, v)
...     n += 1
>>> buf[:n].tolist(), len(buf)
([4, 5, 6], 4)
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["append", "grown"]


@nb.njit(cache=True)
def grown(a, size):
    """A copy of ``a`` with room for ``size`` items (the first ``len(a)`` copied)."""
    out = np.empty(size, a.dtype)
    out[:a.shape[0]] = a
    return out


@nb.njit(cache=True, inline="always")
def append(buf, count, value):
    """``buf`` with ``value`` written at ``count``; a copy with twice the room first when
    ``buf`` is full (``count == len(buf)``)."""
    if count == buf.shape[0]:
        buf = grown(buf, max(2 * count, 1))
    buf[count] = value
    return buf
