"""The numba replicas of NumPy's arithmetic against NumPy itself, bit for bit, on random shapes and values."""

from __future__ import annotations

import numpy as np
import pytest

from holigrasp.numpy_exact import AVAILABLE, DGEMM, column_norms, matmul_abt, matmul_atb, pairwise_sum

pytestmark = pytest.mark.unit


def values(rng, shape):
    """Values spread over many magnitudes, so a different order of the sums shows in the last bits."""
    return rng.standard_normal(shape) * 10.0 ** rng.uniform(-6, 6, shape)


@pytest.mark.parametrize("n", [0, 1, 7, 8, 9, 15, 16, 127, 128, 129, 135, 234, 255, 256, 257, 702, 1221, 5000, 20001])
def test_pairwise_sum_is_numpy_sum(n):
    rng = np.random.default_rng(n)
    for _ in range(20):
        a = values(rng, n)
        assert pairwise_sum(a) == a.sum()
    if n % 3 == 0 and n:  # a 2-D C-ordered array sums as its flattened values
        M = values(rng, (3, n // 3))
        assert pairwise_sum(M) == M.sum()


def test_pairwise_sum_differs_from_a_plain_loop():
    """The cases above can tell the orders apart: a sequential sum differs from NumPy's on most of these arrays."""
    rng = np.random.default_rng(0)
    arrays = [values(rng, 702) for _ in range(20)]
    assert sum(float(np.cumsum(a)[-1]) != a.sum() for a in arrays) >= 10
    assert all(pairwise_sum(a) == a.sum() for a in arrays)


@pytest.mark.parametrize("shape", [(1, 5), (2, 2), (3, 234), (5, 17), (3, 1221)])
def test_column_norms_are_numpys(shape):
    rng = np.random.default_rng(shape[1])
    for _ in range(10):
        M = values(rng, shape)
        np.testing.assert_array_equal(column_norms(M), np.linalg.norm(M, axis=0))


@pytest.mark.skipif(not AVAILABLE, reason="NumPy's BLAS is not the OpenBLAS of its wheel")
def test_products_are_numpys_matmul():
    """``A @ B.T`` and ``A.T @ B`` through NumPy's cblas_dgemm: equal to NumPy's ``@``, including 2-wide shapes."""
    rng = np.random.default_rng(1)
    shapes = [(2, 2, 2), (3, 150, 234), (2, 300, 3), (7, 2, 2), *(tuple(rng.integers(2, 260, 3)) for _ in range(60))]
    for m, n, k in shapes:
        A, B = values(rng, (m, k)), values(rng, (n, k))
        np.testing.assert_array_equal(matmul_abt(A, B, DGEMM), A @ B.T)
        A, B = values(rng, (k, m)), values(rng, (k, n))
        np.testing.assert_array_equal(matmul_atb(A, B, DGEMM), A.T @ B)


@pytest.mark.skipif(not AVAILABLE, reason="NumPy's BLAS is not the OpenBLAS of its wheel")
def test_products_refuse_other_orders_and_mismatched_shapes():
    """BLAS reads the raw buffers: an F-ordered or transposed view, or a wrong inner size, is an error, not garbage."""
    A, B = np.ones((3, 5)), np.ones((4, 5))
    with pytest.raises(ValueError, match="C-ordered"):
        matmul_abt(np.asfortranarray(A), B, DGEMM)
    with pytest.raises(ValueError, match="C-ordered"):
        matmul_atb(A.T, B.T, DGEMM)
    with pytest.raises(ValueError, match="inner dimensions"):
        matmul_abt(A, np.ones((4, 6)), DGEMM)
    with pytest.raises(ValueError, match="inner dimensions"):
        matmul_atb(A, np.ones((4, 5)), DGEMM)
