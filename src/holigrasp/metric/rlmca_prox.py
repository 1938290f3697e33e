"""RLMCA's proximal gradient (λ > 0) in one compiled call, with the NumPy loop's arithmetic bit for bit.

:func:`holigrasp.metric.rlmca.proximal_gradient` with :func:`holigrasp.metric.rlmca.rlmca_loss_grad`
as its smooth part spends about a third of its time on the Python around the compiled margin
kernel: some twenty small NumPy calls per evaluation (the column shrink, the penalty, the step's
sums, the reshapes). :func:`proximal_margin` runs the same iterations in numba: the same SpaRSA
steps, line search and stopping rule, each operation rounding as NumPy's does
(:mod:`holigrasp.numpy_exact`: NumPy's own ``cblas_dgemm`` for ``L Xᵀ`` and ``(∂f/∂Z)ᵀ X``, its
pairwise sums, its column norms; elementwise expressions in NumPy's order, which numba does not
fuse into FMAs). The transform, the iteration count and the objective are therefore the NumPy
loop's exactly (``tests/test_rlmca_prox.py``), so the protocols' outputs do not change. On the
affordance protocol's 24 sampled split jobs (one thread) the fits took 4.6 s with the NumPy loop
and 3.1 s compiled.

numba caches each compiled function by its own file only; :func:`holigrasp.numba_cache.key_on` adds
the files of :mod:`holigrasp.numpy_exact` and :mod:`holigrasp.metric.kernels`, whose code these
functions inline, so an edit of either compiles them again.
"""

from __future__ import annotations

import numba
import numpy as np

from holigrasp.metric.kernels import _margin_loss_grad
from holigrasp.numba_cache import key_on
from holigrasp.numpy_exact import column_norms, matmul_abt, matmul_atb, pairwise_sum

SUFFICIENT_DECREASE = 1e-4  # SpaRSA's sigma: the share of the quadratic model's decrease a step must achieve


@key_on(_margin_loss_grad, matmul_abt)
@numba.njit(cache=True, nogil=True)
def _smooth(L, X, targets, labels, weights, push, smooth, n_classes, dgemm):  # pragma: no cover - compiled
    """rlmca_loss_grad with λ = 0: the margin objective of L (d, D) and its (d, D) gradient."""
    Z = np.ascontiguousarray(matmul_abt(L, X, dgemm).T)  # (N, d): rlmca_loss_grad's (L @ X.T).T, made C-ordered
    value, grad_z = _margin_loss_grad(Z, targets, labels, weights, 1.0, push, smooth, n_classes)
    return value, matmul_atb(grad_z, X, dgemm)


@key_on(column_norms)
@numba.njit(cache=True, nogil=True)
def _shrink(L, g, step, threshold):  # pragma: no cover - compiled
    """column_shrink(L − step·g, threshold): each column scaled by max(0, 1 − threshold/‖column‖)."""
    V = L - step * g
    norms = column_norms(V)
    out = np.empty_like(V)
    for j in range(V.shape[1]):
        scale = 1.0 - threshold / (norms[j] if norms[j] > 0 else np.inf)
        scale = 0.0 if scale < 0.0 else scale  # np.maximum(0, scale), NaN kept
        for a in range(V.shape[0]):
            out[a, j] = V[a, j] * scale
    return out


@key_on(_margin_loss_grad, pairwise_sum)
@numba.njit(cache=True, nogil=True)
def _iterate(L, f, g, step, X, targets, labels, weights, push, smooth, n_classes, lam, max_iter, tol, memory,
             dgemm):  # pragma: no cover - compiled  # fmt: skip
    """proximal_gradient's loop from L with smooth value f, gradient g and first step ``step``."""
    current = f + lam * pairwise_sum(column_norms(L))
    history = np.empty(max_iter + 1)
    history[0] = current
    best, best_value = L, current
    for iteration in range(1, max_iter + 1):
        reference = history[max(0, iteration - memory) : iteration].max()
        while True:
            candidate = _shrink(L, g, step, step * lam)
            f_new, g_new = _smooth(candidate, X, targets, labels, weights, push, smooth, n_classes, dgemm)
            value = f_new + lam * pairwise_sum(column_norms(candidate))
            move = candidate - L
            squared = pairwise_sum(move * move)
            if value <= reference - SUFFICIENT_DECREASE * squared / (2 * step) or step < 1e-20:
                break
            step *= 0.5
        s_dot_y = pairwise_sum(move * (g_new - g))
        step = squared / s_dot_y if s_dot_y > 1e-30 else step * 2.0
        decrease = current - value
        L, g, current = candidate, g_new, value
        history[iteration] = value
        if value < best_value:
            best, best_value = L, value
        if 0 <= decrease <= tol * max(abs(value), 1.0):
            return best, iteration, True, best_value
    return best, max_iter, False, best_value


def proximal_margin(L0: np.ndarray, X: np.ndarray, targets: np.ndarray, labels: np.ndarray, weights: np.ndarray,
                    c: float, lam: float, loss: str, max_iter: int, tol: float, memory: int,
                    dgemm: int) -> tuple[np.ndarray, int, bool, float]:  # fmt: skip
    """``proximal_gradient(lambda flat: rlmca_loss_grad(flat, X, targets, labels, weights, c, 0.0, d, loss), L0,
    lam, max_iter, tol, memory)``, compiled; the same returns (flat L, iterations, converged, objective).

    X (N, D) C-ordered float64, L0 (d, D) with d, D ≥ 2 (the shapes whose products NumPy sends to
    ``cblas_dgemm``); ``dgemm``: :data:`holigrasp.numpy_exact.DGEMM`.
    """
    labels = np.ascontiguousarray(labels, dtype=np.int64)
    args = (X, np.ascontiguousarray(targets, dtype=np.int64), labels, np.ascontiguousarray(weights, dtype=np.float64),
            float(c), loss == "smooth_hinge", int(labels.max()) + 1)  # fmt: skip
    L = np.ascontiguousarray(L0, dtype=np.float64)
    f, g = _smooth(L, *args, dgemm)
    step = 1.0 / max(np.linalg.norm(g), 1e-12)  # the NumPy loop's first step, from NumPy's norm
    best, iterations, converged, value = _iterate(L.copy(), f, g, step, *args, float(lam), int(max_iter), float(tol),
                                                  int(memory), dgemm)  # fmt: skip
    return best.ravel(), int(iterations), bool(converged), float(value)
