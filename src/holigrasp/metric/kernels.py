"""Compiled (numba) large-margin objective of a projection, for RLMCA (thesis eq. 10 / eq. 42).

For projected points Z = X Lᵀ (N × d), target neighbours N_k(i) and class labels,

    f(Z) = pull Σ_i w_i Σ_{j ∈ N_k(i)} d_ij + push Σ_i w_i Σ_{j ∈ N_k(i)} Σ_{l: y_l ≠ y_i} h(d_ij − d_il + 1)

with d_ab = ‖z_a − z_b‖². :func:`margin_loss_grad` returns f and ∂f/∂Z (N × d); the gradient
with respect to L is then ``(∂f/∂Z)ᵀ X``. It is the same objective and gradient as
:func:`holigrasp.metric.rlmca.margin_pair_weights` followed by ``pair_weighted_gradient`` (the
NumPy reference, which the tests compare it with), computed in one pass over the impostor
pairs without N × N arrays. A pair (i, l) with d_il ≥ max_j d_ij + 1 has every margin ≤ 0,
where h = h' = 0, so it can be skipped and the result stays exact.

Which pairs are visited: the points are binned on a grid over the two coordinates of widest
spread (one when d = 1), cells of side half the median reach √(max_j d_ij + 1) (at most
:data:`MAX_CELLS` per axis), and sorted by (class, grid row, grid column) with a counting sort.
For point i only the cells of the other classes within its reach on both axes are visited: a
row of cells is one contiguous block of the sorted points. Once the projection separates the
classes that square holds a small share of the impostors (a window along a single coordinate
held 60 % of them on the grasp features, where 7–10 % lie within reach). The loops run in a
fixed order, so the result is deterministic; the summation order differs from the reference's,
so the two agree to rounding, not bit for bit. ``smooth`` selects the smooth hinge (½z² on
(0, 1), z − ½ above) over [z]₊.
"""

from __future__ import annotations

import numba
import numpy as np

CELL_SIDE = 0.5  # grid cells of this share of the median reach (on the grasp features 0.5 beat 0.25 and 1-3)
MAX_CELLS = 64  # grid cells per axis at most: bounds the offset table when a few points lie far out


@numba.njit(cache=True, nogil=True)
def _distances(ZT, zi, start, stop, out):  # pragma: no cover - compiled
    """out[:stop − start] = squared distances of the point zi (d,) to columns start … stop − 1 of ZT (d × N)."""
    count = stop - start
    for m in range(count):
        out[m] = 0.0
    for a in range(ZT.shape[0]):
        row = ZT[a]
        za = zi[a]
        for m in range(count):
            diff = row[start + m] - za
            out[m] += diff * diff


@numba.njit(cache=True, nogil=True)
def _cell(x, low, size, count):  # pragma: no cover - compiled
    """Grid cell of coordinate x on an axis starting at ``low`` with ``count`` cells of ``size``, clipped."""
    c = int(np.floor((x - low) / size))
    return min(max(c, 0), count - 1)


@numba.njit(cache=True, nogil=True)
def _axis(values, size):  # pragma: no cover - compiled
    """(low, cell size, cell count) of one grid axis over ``values``: cells of ``size``, at most MAX_CELLS."""
    low, high = values.min(), values.max()
    size = max(size, (high - low) / MAX_CELLS, 1e-300)
    return low, size, min(int((high - low) / size) + 1, MAX_CELLS)


@numba.njit(cache=True, nogil=True)
def _margin_loss_grad(Z, targets, labels, weights, pull, push, smooth, n_classes):  # pragma: no cover - compiled
    n, d = Z.shape
    k = targets.shape[1]
    grad = np.zeros((n, d))
    d_target = np.empty((n, k))
    reach = np.empty(n)
    value = 0.0
    for i in range(n):
        d_max = -np.inf
        for s in range(k):
            j = targets[i, s]
            dist = 0.0
            for a in range(d):
                diff = Z[i, a] - Z[j, a]
                dist += diff * diff
            d_target[i, s] = dist
            value += pull * weights[i] * dist
            d_max = max(d_max, dist)
        reach[i] = d_max + 1.0
    coef_target = np.empty(k)
    slope_sum = np.empty(k)
    if push > 0.0:
        # the grid: the two coordinates of widest spread, cells of half the median reach
        spread = np.empty(d)
        for a in range(d):
            spread[a] = Z[:, a].var()
        first = int(np.argmax(spread))
        spread[first] = -1.0
        second = int(np.argmax(spread)) if d > 1 else first
        side = CELL_SIDE * np.sqrt(np.median(reach))
        low0, size0, cells0 = _axis(Z[:, first], side)
        low1, size1, cells1 = (low0, size0, 1) if d == 1 else _axis(Z[:, second], side)
        # counting sort by (class, row, column): cell_start[key] … cell_start[key + 1] are its points
        key = np.empty(n, np.int64)
        cell_start = np.zeros(n_classes * cells0 * cells1 + 1, np.int64)
        for i in range(n):
            row = _cell(Z[i, first], low0, size0, cells0)
            col = _cell(Z[i, second], low1, size1, cells1) if d > 1 else 0
            key[i] = (labels[i] * cells0 + row) * cells1 + col
            cell_start[key[i] + 1] += 1
        for c in range(1, len(cell_start)):
            cell_start[c] += cell_start[c - 1]
        order = np.empty(n, np.int64)
        filled = cell_start[:-1].copy()
        for i in range(n):
            order[filled[key[i]]] = i
            filled[key[i]] += 1
        ZT = np.empty((d, n))  # sorted points, coordinate-major: a row of cells is a contiguous block
        for p in range(n):
            for a in range(d):
                ZT[a, p] = Z[order[p], a]
        scratch = np.empty(n)
    for i in range(n):
        for s in range(k):
            slope_sum[s] = 0.0
        if push > 0.0:
            hinge_sum = 0.0  # Σ over the impostors within reach and the targets of h: value gains push · w_i · it
            radius = np.sqrt(reach[i]) * (1.0 + 1e-9)  # a hair wide: every pair within reach is visited
            row_lo = _cell(Z[i, first] - radius, low0, size0, cells0)
            row_hi = _cell(Z[i, first] + radius, low0, size0, cells0)
            col_lo = _cell(Z[i, second] - radius, low1, size1, cells1) if d > 1 else 0
            col_hi = _cell(Z[i, second] + radius, low1, size1, cells1) if d > 1 else 0
            for c in range(n_classes):
                if c == labels[i]:
                    continue
                for row in range(row_lo, row_hi + 1):
                    base = (c * cells0 + row) * cells1
                    start, stop = cell_start[base + col_lo], cell_start[base + col_hi + 1]
                    if stop == start:
                        continue
                    _distances(ZT, Z[i], start, stop, scratch)  # vectorisable: contiguous rows of ZT
                    for p in range(start, stop):
                        dist = scratch[p - start]
                        if dist >= reach[i]:
                            continue
                        pair_slope = 0.0
                        for s in range(k):
                            # branch-free hinge: slope = h'(margin); for the smooth one h = slope · (margin − slope / 2),
                            # which is ½ margin² on (0, 1) and margin − ½ above, bit for bit (margin − margin / 2 is exact)
                            margin = d_target[i, s] - dist + 1.0
                            if smooth:
                                slope = min(max(margin, 0.0), 1.0)
                                h = slope * (margin - 0.5 * slope)
                            else:
                                slope = 1.0 if margin > 0.0 else 0.0
                                h = slope * margin
                            hinge_sum += h
                            slope_sum[s] += slope
                            pair_slope += slope
                        if pair_slope != 0.0:
                            imp = order[p]
                            coef_l = 2.0 * push * weights[i] * pair_slope
                            for a in range(d):
                                g = coef_l * (Z[i, a] - Z[imp, a])
                                grad[i, a] -= g
                                grad[imp, a] += g
            value += push * weights[i] * hinge_sum
        for s in range(k):
            coef_target[s] = 2.0 * (pull + push * slope_sum[s]) * weights[i]
        for s in range(k):
            j = targets[i, s]
            for a in range(d):
                g = coef_target[s] * (Z[i, a] - Z[j, a])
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
    labels = np.ascontiguousarray(labels, dtype=np.int64)
    return _margin_loss_grad(
        np.ascontiguousarray(Z, dtype=np.float64), np.ascontiguousarray(targets, dtype=np.int64), labels,
        np.ascontiguousarray(weights, dtype=np.float64), float(pull), float(push), loss == "smooth_hinge",
        int(labels.max()) + 1,
    )  # fmt: skip
