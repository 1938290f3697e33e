"""NumPy's arithmetic inside numba code, bit for bit: its matrix products, its pairwise sum, its column norms.

A compiled loop that replaces NumPy calls keeps the results of the NumPy code it replaces only
if every operation rounds as NumPy's does. Three are not numba's own:

* ``A @ B.T`` and ``A.T @ B`` of C-ordered float64 matrices with every dimension at least 2:
  NumPy's matmul calls ``cblas_dgemm`` (row-major, with the transposition flags and leading
  dimensions that ``numpy/_core/src/umath/matmul.c.src`` derives from the strides), in the
  OpenBLAS that the NumPy wheel ships. :func:`matmul_abt` and :func:`matmul_atb` make that
  same call in that same library (its address, found through ctypes, called from the compiled
  code), so the products are NumPy's on every CPU,
  whatever kernel OpenBLAS picks for it. numba's own ``@`` goes to SciPy's OpenBLAS, another
  build and version. With a dimension of 1 NumPy takes other paths (gemv, dot, plain loops),
  which these functions do not follow: callers keep those shapes in NumPy.
* ``a.sum()`` of a contiguous float64 array: NumPy's pairwise summation (eight accumulators on
  blocks of at most 128, halves split at multiples of 8), :func:`pairwise_sum`.
* ``np.linalg.norm(M, axis=0)``: the squares added row by row, then the square root,
  :func:`column_norms`.

:data:`AVAILABLE` is False (and :data:`DGEMM` 0) when NumPy's BLAS is not the bundled OpenBLAS with the
``scipy_cblas_dgemm64_`` symbol (a NumPy built against MKL or a system BLAS, say); callers then
run their NumPy code instead. ``tests/test_numpy_exact.py`` compares each function with NumPy on
random shapes.
"""

from __future__ import annotations

import ctypes
import glob
import os

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

_ROW_MAJOR, _NO_TRANS, _TRANS = 101, 111, 112  # CBLAS enum values
_PAIRWISE_BLOCK = 128  # NumPy's PW_BLOCKSIZE


def _numpy_dgemm_address() -> int:
    """Address of ``cblas_dgemm`` in the OpenBLAS of NumPy's wheel (ILP64), or 0 when NumPy uses another BLAS."""
    libraries = glob.glob(os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs", "libscipy_openblas64_*"))
    if len(libraries) != 1:
        return 0
    try:
        function = ctypes.CDLL(libraries[0]).scipy_cblas_dgemm64_  # the library NumPy has already loaded
    except (OSError, AttributeError):
        return 0
    return ctypes.cast(function, ctypes.c_void_p).value or 0


DGEMM = _numpy_dgemm_address()  # passed to the compiled functions at run time: a baked-in address could not be cached
AVAILABLE = DGEMM != 0


@intrinsic
def _dgemm(typingctx, address, trans_a, trans_b, m, n, k, a, lda, b, ldb, c, ldc):
    """``cblas_dgemm(RowMajor, trans_a, trans_b, m, n, k, 1, a, lda, b, ldb, 0, c, ldc)`` at ``address``."""
    signature = types.void(*[types.int64] * 12)

    def codegen(context, builder, sig, args):
        i32, i64, f64, pointer = ir.IntType(32), ir.IntType(64), ir.DoubleType(), ir.IntType(8).as_pointer()
        kind = ir.FunctionType(ir.VoidType(), [i32, i32, i32, i64, i64, i64, f64, pointer, i64, pointer, i64, f64,
                                               pointer, i64])  # fmt: skip
        at, ta, tb, m_, n_, k_, a_, lda_, b_, ldb_, c_, ldc_ = args
        builder.call(builder.inttoptr(at, kind.as_pointer()), [
            ir.Constant(i32, _ROW_MAJOR), builder.trunc(ta, i32), builder.trunc(tb, i32), m_, n_, k_,
            ir.Constant(f64, 1.0), builder.inttoptr(a_, pointer), lda_, builder.inttoptr(b_, pointer), ldb_,
            ir.Constant(f64, 0.0), builder.inttoptr(c_, pointer), ldc_,
        ])  # fmt: skip
        return context.get_dummy_value()

    return signature, codegen


@numba.njit(cache=True, nogil=True)
def _product(A, B, m, n, k, trans_a, trans_b, dgemm):  # pragma: no cover - compiled
    """The (m, n) product of C-ordered A and B with the row-major flags and leading dimensions NumPy passes.

    BLAS reads the raw buffers: an array in another order, or sizes that do not match, would be read
    wrongly or out of bounds, so both are refused (ValueError) before the call."""
    if not (A.flags.c_contiguous and B.flags.c_contiguous):
        raise ValueError("numpy_exact products need C-ordered arrays")
    if A.size != m * k or B.size != k * n:
        raise ValueError("numpy_exact products: the inner dimensions do not match")
    out = np.empty((m, n))
    _dgemm(dgemm, trans_a, trans_b, m, n, k, A.ctypes.data, A.shape[1], B.ctypes.data, B.shape[1], out.ctypes.data, n)
    return out


@numba.njit(cache=True, nogil=True)
def matmul_abt(A, B, dgemm):  # pragma: no cover - compiled
    """``A @ B.T`` as NumPy computes it: A (m, k) and B (n, k) C-ordered, m, n, k ≥ 2, ``dgemm`` = :data:`DGEMM`;
    returns (m, n)."""
    return _product(A, B, A.shape[0], B.shape[0], A.shape[1], _NO_TRANS, _TRANS, dgemm)


@numba.njit(cache=True, nogil=True)
def matmul_atb(A, B, dgemm):  # pragma: no cover - compiled
    """``A.T @ B`` as NumPy computes it: A (k, m) and B (k, n) C-ordered, m, n, k ≥ 2, ``dgemm`` = :data:`DGEMM`;
    returns (m, n)."""
    return _product(A, B, A.shape[1], B.shape[1], A.shape[0], _TRANS, _NO_TRANS, dgemm)


@numba.njit(cache=True, nogil=True)
def _pairwise_block(a, start, n):  # pragma: no cover - compiled
    """NumPy's sum of a[start : start + n] for n ≤ 128: in order below 8, else eight interleaved accumulators."""
    if n < 8:
        res = 0.0
        for i in range(start, start + n):
            res += a[i]
        return res
    r = a[start : start + 8].copy()
    i = 8
    while i < n - n % 8:
        for j in range(8):
            r[j] += a[start + i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += a[start + i]
        i += 1
    return res


@numba.njit(cache=True, nogil=True)
def _half(n):  # pragma: no cover - compiled
    half = n // 2
    return half - half % 8  # NumPy splits at a multiple of its unroll factor


@numba.njit(cache=True, nogil=True)
def _pairwise(a, start, n):  # pragma: no cover - compiled
    """NumPy's ``pairwise_sum``: blocks of at most 128, halves added recursively (the recursion kept on a stack,
    since numba cannot cache a recursive function)."""
    starts, sizes = np.empty(64, np.int64), np.empty(64, np.int64)
    left = np.empty(64)  # the finished left half's sum, once stage is 2
    stage = np.zeros(64, np.int64)  # 1: summing the left half, 2: the right half
    depth = 0
    starts[0], sizes[0] = start, n
    while True:
        if sizes[depth] > _PAIRWISE_BLOCK:  # descend into the left half
            stage[depth] = 1
            starts[depth + 1], sizes[depth + 1], stage[depth + 1] = starts[depth], _half(sizes[depth]), 0
            depth += 1
            continue
        value = _pairwise_block(a, starts[depth], sizes[depth])
        depth -= 1
        while depth >= 0 and stage[depth] == 2:  # both halves done: add them, return to the parent
            value = left[depth] + value
            depth -= 1
        if depth < 0:
            return value
        left[depth], stage[depth] = value, 2  # the left half done: the right half next
        half = _half(sizes[depth])
        starts[depth + 1], sizes[depth + 1], stage[depth + 1] = starts[depth] + half, sizes[depth] - half, 0
        depth += 1


@numba.njit(cache=True, nogil=True)
def pairwise_sum(a):  # pragma: no cover - compiled
    """``a.sum()`` of a C-ordered float64 array (any shape) as NumPy adds it: pairwise, on the flattened values."""
    flat = a.ravel()
    return 0.0 + _pairwise(flat, 0, flat.size)  # NumPy starts the reduction from add's identity


@numba.njit(cache=True, nogil=True)
def column_norms(M):  # pragma: no cover - compiled
    """``np.linalg.norm(M, axis=0)`` of a C-ordered (d, D) float64 matrix: Σ_a M[a, j]² row by row, then √."""
    d, dim = M.shape
    out = np.zeros(dim)
    for a in range(d):
        for j in range(dim):
            out[j] += M[a, j] * M[a, j]
    return np.sqrt(out)
