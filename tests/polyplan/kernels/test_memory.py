"""The prefetch hint: it compiles for the arrays the searches prefetch from and changes no
value."""

import numba as nb
import numpy as np
import pytest
from numba.core.errors import TypingError

from gridbridge.planners.jps_plus import NODE
from polyplan.kernels.memory import prefetch


@nb.njit
def _gather(a, order):
    out = np.empty(order.size, a.dtype)
    for i in range(order.size):
        if i + 4 < order.size:
            prefetch(a, order[i + 4])
        out[i] = a[order[i]]
    return out


@nb.njit
def _record_costs(nodes, order):
    total = 0.0
    for i in range(order.size):
        prefetch(nodes, np.int32(order[i]))
        total += nodes[order[i]].g
    return total


@pytest.mark.parametrize("dtype", [np.float64, np.int16, np.uint8])
def test_prefetch_changes_no_value(dtype):
    a = (np.arange(1000) % 97).astype(dtype)
    order = np.random.default_rng(0).permutation(1000)
    np.testing.assert_array_equal(_gather(a, order), a[order])


def test_prefetch_on_search_records():
    nodes = np.zeros(50, NODE)
    nodes["g"] = np.arange(50) * 0.5
    order = np.arange(50)[::-1].copy()
    assert _record_costs(nodes, order) == pytest.approx(nodes["g"].sum())


def test_prefetch_rejects_a_2d_array():
    @nb.njit
    def two_d(a):
        prefetch(a, 0)

    with pytest.raises(TypingError):
        two_d(np.zeros((2, 2)))
