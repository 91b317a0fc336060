"""A monotonic clock that compiled code can read: the step times of a compiled navigation loop.

:func:`gridbridge.navigate` times each planning step. When the whole loop runs inside one
numba function (see :mod:`~gridbridge.replanning.robot`), no Python clock is in reach, and
leaving the loop to read one would cost the microseconds per step that compiling it saves.
:func:`monotonic_ns` calls the C library's ``clock_gettime`` on ``CLOCK_MONOTONIC`` (the clock
behind :func:`time.perf_counter` on Linux), about 50 ns a call. Where the platform has no such
clock (:data:`HAVE_CLOCK` is False, e.g. Windows), it returns 0 and the navigation loop runs
one step per call, timed in Python.

Examples
--------
>>> import numba as nb
>>> @nb.njit
... def elapsed():
...     t0 = monotonic_ns()
...     return monotonic_ns() - t0
>>> HAVE_CLOCK, elapsed() >= 0
(True, True)
"""

from __future__ import annotations

import time

from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic

__all__ = ["HAVE_CLOCK", "monotonic_ns"]

#: Whether :func:`monotonic_ns` reads a clock on this platform (else it returns 0).
HAVE_CLOCK: bool = hasattr(time, "CLOCK_MONOTONIC") and hasattr(time, "clock_gettime")

# The clock's id differs between platforms (1 on Linux, 6 on macOS); the compiled code holds
# it as a constant, which numba's cache keeps per machine like the rest of the code.
_CLOCK_ID = time.CLOCK_MONOTONIC if HAVE_CLOCK else 0


@intrinsic
def monotonic_ns(typingctx):
    """Nanoseconds of ``CLOCK_MONOTONIC`` (int64; 0 when :data:`HAVE_CLOCK` is False), for
    compiled code: differences of two calls are elapsed times."""
    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        if not HAVE_CLOCK:
            return ir.Constant(i64, 0)
        # struct timespec {time_t tv_sec; long tv_nsec;}: two 64-bit integers on the 64-bit
        # platforms numba supports.
        timespec = ir.LiteralStructType([i64, i64])
        fnty = ir.FunctionType(ir.IntType(32), [ir.IntType(32), timespec.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
        ts = cgutils.alloca_once(builder, timespec)
        builder.call(fn, [ir.Constant(ir.IntType(32), _CLOCK_ID), ts])
        sec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 0))
        nsec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 1))
        return builder.add(builder.mul(sec, ir.Constant(i64, 1_000_000_000)), nsec)

    return types.int64(), codegen
