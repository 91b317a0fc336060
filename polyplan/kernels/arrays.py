"""Growable arrays inside compiled loops: buffers that double their room when full.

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

__all__ = ["append", "grown", "put"]


@nb.njit(cache=True)
def grown(a, size, used):
    """A new array with room for ``size`` rows holding the first ``used`` rows of ``a`` (a
    1-D array, or a C-contiguous array of rows), to replace a full buffer."""
    out = np.empty((size,) + a.shape[1:], a.dtype)
    # Element by element over the flat buffers: a slice assignment would compile numba's
    # shape-mismatch error and its string formatting (seconds of a first run's compile in
    # each process that grows a buffer) for a copy that cannot fail.
    src = a.reshape(-1)
    dst = out.reshape(-1)
    width = src.shape[0] // max(a.shape[0], 1)
    for i in range(used * width):
        dst[i] = src[i]
    return out


@nb.njit(cache=True)
def put(dst, at, src):
    """Write the 1-D array ``src`` into ``dst`` from index ``at`` on, element by element
    (a slice assignment would compile numba's shape-mismatch error, see :func:`grown`)."""
    for i in range(src.shape[0]):
        dst[at + i] = src[i]


@nb.njit(cache=True, inline="always")
def append(buf, count, value):
    """``buf`` with ``value`` written at ``count``; a copy with twice the room first when
    ``buf`` is full (``count == len(buf)``)."""
    if count == buf.shape[0]:
        buf = grown(buf, max(2 * count, 1), count)
    buf[count] = value
    return buf
