"""The growable-buffer copies of the compiled kernels against numpy slicing."""

import numpy as np
import pytest

from polyplan.kernels.arrays import append, grown, put


@pytest.mark.parametrize("shape", [(7,), (7, 3), (7, 1)])
@pytest.mark.parametrize("used", [0, 1, 4, 7])
def test_grown_keeps_the_first_rows(shape, used):
    a = np.random.default_rng(used).random(shape)
    out = grown(a, 2 * shape[0] + 1, used)
    assert out.shape == (2 * shape[0] + 1,) + shape[1:]
    assert out.dtype == a.dtype
    np.testing.assert_array_equal(out[:used], a[:used])


def test_grown_of_an_empty_buffer_and_int_rows():
    out = grown(np.empty((0, 4), np.int64), 3, 0)
    assert out.shape == (3, 4) and out.dtype == np.int64
    a = np.arange(12, dtype=np.int64).reshape(6, 2)
    np.testing.assert_array_equal(grown(a, 6, 6), a)


def test_put_writes_from_an_index():
    dst = np.zeros(10, np.int64)
    put(dst, 3, np.array([5, 6, 7], np.int64))
    assert dst.tolist() == [0, 0, 0, 5, 6, 7, 0, 0, 0, 0]
    put(dst, 9, np.empty(0, np.int64))
    assert dst.tolist() == [0, 0, 0, 5, 6, 7, 0, 0, 0, 0]


def test_append_doubles_and_keeps_order():
    buf, n = np.empty(1, np.int64), 0
    for v in range(9):
        buf = append(buf, n, v)
        n += 1
    assert buf[:n].tolist() == list(range(9)) and len(buf) == 16
