"""Compiled (numba) large-margin objective of a projection, for RLMCA (thesis eq. 10 / eq. 42).

For projected points Z = X Lᵀ (N × d), target neighbours N_k(i) and class labels,

    f(Z) = pull Σ_i w_i Σ_{j ∈ N_k(i)} d_ij + push Σ_i w_i Σ_{j ∈ N_k(i)} Σ_{l: y_l ≠ y_i} h(d_ij − d_il + 1)

with d_ab = ‖z_a − z_b‖². :func:`margin_loss_grad` returns f and ∂f/∂Z (N × d); the gradient
with respect to L is then ``(∂f/∂Z)ᵀ X``. It is the same objective and gradient as
:func:`holigrasp.metric.rlmca.margin_pair_weights` followed by ``pair_weighted_gradient`` (the
NumPy reference, which the tests compare it with), computed in one pass over the impostor
pairs without N × N arrays: distances are formed on the fly from the d-dimensional rows of Z,
and a pair (i, l) is skipped as soon as d_il ≥ max_j d_ij + 1, where every margin is ≤ 0 and
h = h' = 0, so the result is exact. The points are sorted by class and along the coordinate of
widest spread, so each class is a contiguous block and only the impostors whose coordinate lies
within √(max_j d_ij + 1) of z_i's are visited (a window found by binary search): once the
projection separates the classes, that window holds a small share of them. The summation order
differs from the reference's, so the two agree to rounding, not bit for bit. The loops run in a fixed order: the result is deterministic. ``smooth`` selects the smooth hinge (½z² on (0, 1), z − ½ above) over [z]₊.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def _distances(ZT, i, start, stop, out):  # pragma: no cover - compiled
    """out[:stop − start] = squared distances of point i to points start … stop − 1 (ZT is d × N)."""
    count = stop - start
    for m in range(count):
        out[m] = 0.0
    for a in range(ZT.shape[0]):
        zi = ZT[a, i]
        row = ZT[a]
        for m in range(count):
            diff = row[start + m] - zi
            out[m] += diff * diff


@numba.njit(cache=True, nogil=True)
def _margin_loss_grad(Z, targets, labels, weights, pull, push, smooth, class_start):  # pragma: no cover - compiled
    """Rows of Z sorted by class, then by column 0 (the wrapper permutes); class c is rows class_start[c:c+2]."""
    n, d = Z.shape
    k = targets.shape[1]
    n_classes = len(class_start) - 1
    ZT = np.ascontiguousarray(Z.T)
    first = ZT[0]
    scratch = np.empty(n)
    grad = np.zeros((n, d))
    d_target = np.empty(k)
    coef_target = np.empty(k)
    value = 0.0
    for i in range(n):
        w = weights[i]
        d_max = -np.inf
        for s in range(k):
            j = targets[i, s]
            dist = 0.0
            for a in range(d):
                diff = Z[i, a] - Z[j, a]
                dist += diff * diff
            d_target[s] = dist
            coef_target[s] = pull * w
            value += pull * w * dist
            if dist > d_max:
                d_max = dist
        if push > 0.0:
            pw = push * w
            reach = d_max + 1.0
            half_width = np.sqrt(reach)
            for c in range(n_classes):
                if c == labels[i]:
                    continue
                lo, hi = class_start[c], class_start[c + 1]
                start = lo + np.searchsorted(first[lo:hi], first[i] - half_width)
                stop = lo + np.searchsorted(first[lo:hi], first[i] + half_width)
                _distances(ZT, i, start, stop, scratch)  # vectorisable: contiguous rows of Zᵀ
                for imp in range(start, stop):
                    dist = scratch[imp - start]
                    if dist >= reach:
                        continue
                    coef_l = 0.0
                    for s in range(k):
                        # branch-free hinge: slope = h'(margin); for the smooth one h = slope · (margin − slope / 2),
                        # which is ½ margin² on (0, 1) and margin − ½ above, bit for bit (margin − margin / 2 is exact)
                        margin = d_target[s] - dist + 1.0
                        if smooth:
                            slope = min(max(margin, 0.0), 1.0)
                            h = slope * (margin - 0.5 * slope)
                        else:
                            slope = 1.0 if margin > 0.0 else 0.0
                            h = slope * margin
                        value += pw * h
                        coef_target[s] += pw * slope
                        coef_l += pw * slope
                    if coef_l != 0.0:
                        for a in range(d):
                            g = 2.0 * coef_l * (Z[i, a] - Z[imp, a])
                            grad[i, a] -= g
                            grad[imp, a] += g
        for s in range(k):
            j = targets[i, s]
            for a in range(d):
                g = 2.0 * coef_target[s] * (Z[i, a] - Z[j, a])
                grad[i, a] += g
                grad[j, a] -= g
    return value, grad


def margin_loss_grad(
    Z: np.ndarray, targets: np.ndarray, labels: np.ndarray, weights: np.ndarray, pull: float, push: float, loss: str
) -> tuple[float, np.ndarray]:
    """Value and (N, d) gradient of the large-margin objective of projected points (module docstring).

    Parameters
    ----------
    Z : (N, d) projected points. targets : (N, k) int target-neighbour indices. labels : (N,) int
    class indices 0 … C−1. weights : (N,) w_i. pull, push : weights of the two terms (1 and c in
    eq. 42). loss : ``smooth_hinge`` or ``hinge``.
    """
    Z = np.asarray(Z, dtype=np.float64)
    labels = np.asarray(labels, dtype=np.int64)
    spread = int(np.argmax(Z.var(0)))  # windows along the widest coordinate prune most
    order = np.lexsort((Z[:, spread], labels))  # by class, then along that coordinate
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    columns = [spread, *(a for a in range(Z.shape[1]) if a != spread)]
    value, grad = _margin_loss_grad(
        np.ascontiguousarray(Z[order][:, columns]), np.ascontiguousarray(rank[np.asarray(targets)[order]]),
        np.ascontiguousarray(labels[order]), np.ascontiguousarray(np.asarray(weights, dtype=np.float64)[order]),
        float(pull), float(push), loss == "smooth_hinge", np.searchsorted(labels[order], np.arange(labels.max() + 2)),
    )  # fmt: skip
    out = np.empty_like(grad)
    out[order] = grad[:, np.argsort(columns)]
    return value, out
