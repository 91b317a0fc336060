"""Telling the processor which memory a compiled search will read next.

A search over precomputed tables (:class:`~gridbridge.JPSPlus`) spends most of an
expansion waiting for the records of the cells it generates: each lies in a different cache
line of an array of several megabytes. The addresses are all known as soon as the node's own
record is read, so :func:`prefetch` asks for every one of them first, and the loads overlap
instead of following one another (on the 512 x 512 Moving AI random map, 5-10 % off a JPS+
query, measured in alternating runs with and without it; no change on the maze and room
maps, where each record read waits for the one before).

Numba has no prefetch of its own; this is LLVM's ``llvm.prefetch`` intrinsic, which compiles
to one hint instruction (``prefetcht0`` on x86-64, ``prfm`` on ARM) and never faults.

Examples
--------
>>> import numba as nb
>>> import numpy as np
>>> @nb.njit
... def total(a, order):
...     s = 0.0
...     for i in range(order.size):
...         if i + 8 < order.size:
...             prefetch(a, order[i + 8])
...         s += a[order[i]]
...     return s
>>> a = np.arange(100.0)
>>> float(total(a, np.arange(100)[::-1].copy()))
4950.0
"""

from __future__ import annotations

from llvmlite import binding, ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["prefetch"]

_BYTE_POINTER = ir.IntType(8).as_pointer()
# The intrinsic is named after its pointer type: ``p0i8`` while LLVM had typed pointers
# (before LLVM 17, the numba releases up to 0.60), ``p0`` since.
_HINT = "llvm.prefetch.p0" if binding.llvm_version_info >= (17,) else "llvm.prefetch.p0i8"


@intrinsic
def prefetch(typingctx, arr, index):
    """Hint that element ``index`` of the 1-D array ``arr`` (any dtype, records too) will
    be read soon; it changes no value. ``index`` must lie in the array (it is not
    checked: the hint costs one instruction)."""
    if not (isinstance(arr, types.Array) and arr.ndim == 1 and isinstance(index, types.Integer)):
        return None

    def codegen(context, builder, signature, args):
        aryty, idxty = signature.args
        ary = context.make_array(aryty)(context, builder, args[0])
        idx = context.cast(builder, args[1], idxty, types.intp)
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [idx],
                                       wraparound=False, boundscheck=False)
        i32 = ir.IntType(32)
        # Arguments: address, 0 = a read, 3 = keep in every cache level, 1 = data.
        hint = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [_BYTE_POINTER, i32, i32, i32]),
            _HINT)
        builder.call(hint, [builder.bitcast(ptr, _BYTE_POINTER), i32(0), i32(3), i32(1)])
        return context.get_dummy_value()

    return types.void(arr, index), codegen
