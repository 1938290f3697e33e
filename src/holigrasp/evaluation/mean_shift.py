"""Flat-kernel mean shift, scikit-learn's ``MeanShift`` algorithm with every seed's step compiled.

The clustering protocol (:mod:`holigrasp.gplvm.protocol`) fits Mean Shift hundreds of times on
30–125 points; scikit-learn's ``MeanShift`` asks a ``NearestNeighbors`` index for each seed's
neighbours one query at a time, and its validation of every query made it a third of the
``uci_clustering`` stage. This is the same algorithm, step for step:

* seeds: ``sklearn.cluster.get_bin_seeds(X, bandwidth)`` (bin seeding, at least one point per
  bin), or every point;
* each seed moves to the mean of the points within ``bandwidth`` (Euclidean, inclusive) until it
  moves by at most 10⁻³ · bandwidth or has taken ``max_iter`` steps; a seed with no point within
  ``bandwidth`` is dropped;
* the converged means, each with the number of points within bandwidth of it, are ordered by
  (that number, the coordinates) descending; a mean within ``bandwidth`` of an earlier kept one
  is dropped;
* every point gets the label of its nearest centre.

The neighbours of all moving seeds are found with one NumPy distance matrix per step, and each
seed's step is compiled (:func:`_shift`): its mean sums the rows within reach in index order, as
``np.mean(X[within], axis=0)`` does for two or more columns (for one column NumPy sums pairwise, so
a 1-D mean can differ in the last bit), and its length is ``np.linalg.norm``'s BLAS dot, so the
means are a seed-by-seed NumPy climb's bit for bit. The centres and labels agree with
``MeanShift(bin_seeding=True, cluster_all=True)`` (``tests/test_mean_shift.py``): the labels
exactly, the centres to 10⁻¹² (scikit-learn sums each seed's neighbours in its ``NearestNeighbors``
index's order), up to distances tied with the bandwidth to the last bit. One difference by design: where no bin seed
has a point within ``bandwidth`` (scikit-learn raises "No point was within bandwidth"; it
happens in high dimensions, where the bins are far from the data), the points themselves are
the seeds, and each point has itself within reach.
"""

from __future__ import annotations

import numba
import numpy as np
from sklearn.cluster import get_bin_seeds

STOP = 1e-3  # a seed has converged when it moves by at most this share of the bandwidth (scikit-learn's)


def _squared_distances(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """(len(A), len(B)) squared Euclidean distances, summed coordinate by coordinate (no cancellation)."""
    return ((A[:, None, :] - B[None, :, :]) ** 2).sum(2)


@numba.njit(cache=True, nogil=True)
def _shift(X: np.ndarray, within: np.ndarray, means: np.ndarray, counts: np.ndarray, moving: np.ndarray,
           stop: float, last: bool) -> np.ndarray:  # fmt: skip
    """One step of the seeds ``moving``: each to the mean of its points ``within`` (rows of ``X`` in order,
    summed one after another as ``np.mean(X[within[row]], axis=0)`` sums them for two or more columns); the
    seeds still moving after it (moved by more than ``stop``, and not the ``last`` step)."""
    still = np.empty(len(moving), dtype=np.int64)
    n_still = 0
    for row in range(len(moving)):
        seed = moving[row]
        total = np.zeros(X.shape[1])
        n = 0
        for i in range(X.shape[0]):
            if within[row, i]:
                total += X[i]
                n += 1
        counts[seed] = n
        if n == 0:  # no point within reach: dropped, as scikit-learn's
            continue
        step = total / n - means[seed]
        means[seed] = total / n
        if np.sqrt(np.dot(step, step)) > stop and not last:  # np.linalg.norm's arithmetic (BLAS ddot)
            still[n_still] = seed
            n_still += 1
    return still[:n_still]


def climb(X: np.ndarray, seeds: np.ndarray, bandwidth: float, max_iter: int) -> tuple[np.ndarray, np.ndarray]:
    """(means (S, D), number of points within ``bandwidth`` of each (S,)) after every seed's climb; 0 = dropped."""
    means = np.array(seeds, dtype=np.float64)
    counts = np.zeros(len(means), dtype=np.int64)
    moving = np.arange(len(means))
    for step in range(max_iter + 1):
        if not len(moving):
            break
        within = _squared_distances(means[moving], X) <= bandwidth**2
        moving = _shift(X, within, means, counts, moving, STOP * bandwidth, step == max_iter)
    return means, counts


def distinct_centres(means: np.ndarray, counts: np.ndarray, bandwidth: float) -> np.ndarray:
    """The kept centres (C, D): by (count, coordinates) descending, each farther than ``bandwidth`` from those kept."""
    found = {tuple(m): int(c) for m, c in zip(means, counts, strict=True) if c > 0}  # equal means collapse
    ordered = np.array([m for m, _ in sorted(found.items(), key=lambda item: (item[1], item[0]), reverse=True)])
    close = _squared_distances(ordered, ordered) <= bandwidth**2
    unique = np.ones(len(ordered), dtype=bool)
    for i in range(len(ordered)):
        if unique[i]:
            unique[close[i]] = False
            unique[i] = True
    return ordered[unique]


def nearest(X: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """(N,) index of each row's nearest centre (the first of equals)."""
    return _squared_distances(X, centres).argmin(1)


def mean_shift(X: np.ndarray, bandwidth: float, bin_seeding: bool = True, max_iter: int = 300):
    """(centres (C, D), labels (N,)) of flat-kernel mean shift on (N, D) ``X`` (module docstring)."""
    X = np.asarray(X, dtype=np.float64)
    if not X.ndim == 2 or not len(X):
        raise ValueError(f"mean shift needs a non-empty (N, D) array; got shape {X.shape}")
    if not bandwidth > 0:
        raise ValueError(f"mean shift needs a positive bandwidth; got {bandwidth}")
    means, counts = climb(X, get_bin_seeds(X, bandwidth) if bin_seeding else X, bandwidth, max_iter)
    if not counts.any():  # no bin seed near the data: seed at every point
        means, counts = climb(X, X, bandwidth, max_iter)
    centres = distinct_centres(means, counts, bandwidth)
    return centres, nearest(X, centres)
