"""Affinity Propagation, scikit-learn's algorithm with each iteration's message passing compiled.

The clustering protocol (:mod:`holigrasp.gplvm.protocol`) fits Affinity Propagation (Frey and
Dueck 2007; thesis Table 0.5) hundreds of times per ``uci_clustering`` split, up to 400 iterations
on up to 700 points at damping 0.97. scikit-learn's ``_affinity_propagation`` spends each iteration
in about a dozen NumPy passes over the n × n messages, each allocating or sweeping the whole
matrix; :func:`_pass_messages` does each iteration in one sweep over the rows, with the same
operations in the same order, so the exemplars, the labels and the iteration counts equal
scikit-learn's (``tests/test_affinity_propagation.py``; scikit-learn does not expose its messages):

* responsibilities ``r(i, k) ← s(i, k) − max_{k' ≠ k} (a(i, k') + s(i, k'))``, the first arg-max
  taken as scikit-learn's ``np.argmax``;
* availabilities ``a(i, k) ← min(0, r(k, k) + Σ_{i' ∉ {i, k}} max(0, r(i', k)))`` and
  ``a(k, k) ← Σ_{i' ≠ k} max(0, r(i', k))``, the column sums accumulated row by row as NumPy's
  ``sum(axis=0)`` does on a C-ordered matrix;
* both damped, ``m ← λ m + (1 − λ) m_new``, written as scikit-learn writes it;
* convergence when the exemplar set has stayed the same for ``convergence_iter`` iterations.

Everything else — the preference (the median similarity), the tiny random perturbation of the
similarities that breaks ties, the final refinement of exemplars and the warnings — is
scikit-learn's code path, unchanged; prediction is ``AffinityPropagation.predict`` (nearest exemplar).
"""

from __future__ import annotations

import warnings

import numba
import numpy as np
from sklearn.cluster import AffinityPropagation
from sklearn.cluster._affinity_propagation import _equal_similarities_and_preferences
from sklearn.exceptions import ConvergenceWarning
from sklearn.metrics import euclidean_distances
from sklearn.utils import check_random_state
from sklearn.utils.validation import validate_data


@numba.njit(cache=True, nogil=True, inline="always")
def _positive(v):
    """``np.maximum(v, 0)``: 0 where ``v`` is −0 or negative."""
    return v if v > 0.0 else 0.0


@numba.njit(cache=True, nogil=True)
def _pass_messages(S, A, R, damping, max_iter, convergence_iter):
    """Damped message passing on similarities ``S`` (n, n) from messages ``A``, ``R`` (updated in place).

    Returns (exemplar flags (n,), iterations taken, whether it converged with at least one exemplar).

    One sweep over the rows does row i's availabilities of the previous iteration (their column
    sums are complete by then), reads row i's exemplar flag, and does row i's responsibilities of
    this iteration, adding them to this iteration's column sums in row order; so each matrix is
    read once per iteration. A sweep after convergence has updated ``R`` once more, which no
    output depends on. ``max(r, 0)`` and the clipping of availabilities treat −0 as
    ``np.maximum`` and ``np.clip`` do.
    """
    n = S.shape[0]
    keep = 1.0 - damping
    row = np.empty(n)  # a(i, ·) + s(i, ·)
    sums = np.zeros(n)  # Σ_i max(r(i, k), 0), r(k, k) itself, of the previous iteration
    new_sums = np.zeros(n)  # the same of this iteration
    history = np.zeros((n, convergence_iter))
    exemplar = np.zeros(n, dtype=np.bool_)
    for it in range(max_iter + 1):
        count = 0
        for i in range(n):
            if it > 0:  # availabilities of iteration it − 1
                old = A[i, i]
                for k in range(n):
                    minus_new = _positive(R[i, k]) - sums[k]
                    A[i, k] = A[i, k] * damping - (0.0 if minus_new < 0.0 else minus_new) * keep
                A[i, i] = old * damping - (R[i, i] - sums[i]) * keep
                exemplar[i] = A[i, i] + R[i, i] > 0.0
                history[i, (it - 1) % convergence_iter] = exemplar[i]
                count += exemplar[i]
            if it == max_iter:
                continue
            for k in range(n):  # responsibilities of iteration it
                row[k] = A[i, k] + S[i, k]
            arg = np.argmax(row)
            best = row[arg]
            row[arg] = -np.inf
            second = np.max(row)
            old = R[i, arg]
            for k in range(n):
                R[i, k] = R[i, k] * damping + (S[i, k] - best) * keep
            R[i, arg] = old * damping + (S[i, arg] - second) * keep
            if i == 0:
                for k in range(n):
                    new_sums[k] = _positive(R[0, k])
            else:
                for k in range(n):
                    new_sums[k] += _positive(R[i, k])
            new_sums[i] += R[i, i] - _positive(R[i, i])  # the diagonal counts r(i, i) itself; one term is 0, so exact
        if it > convergence_iter:  # iteration it − 1 ≥ convergence_iter: has the exemplar set settled?
            settled = 0
            for i in range(n):
                total = 0.0
                for j in range(convergence_iter):
                    total += history[i, j]
                settled += total == convergence_iter or total == 0.0
            if settled == n and count > 0:
                return exemplar, it, True
        sums, new_sums = new_sums, sums
    return exemplar, max_iter, False


def affinity_propagation(S: np.ndarray, preference: float, damping: float, max_iter: int = 200,
                         convergence_iter: int = 15, random_state=None) -> tuple[np.ndarray, np.ndarray, int]:  # fmt: skip
    """(exemplar indices, labels (n,), iterations) of Affinity Propagation on similarities ``S`` (n, n).

    ``S`` is overwritten (its diagonal set to ``preference`` and perturbed), as scikit-learn's is, so a
    fitted model's ``affinity_matrix_`` is the same matrix as scikit-learn's.
    """
    n = S.shape[0]
    preference = np.asarray(preference)
    if n == 1 or _equal_similarities_and_preferences(S, preference):
        warnings.warn("All samples have mutually equal similarities. Returning arbitrary cluster center(s).",
                      stacklevel=3)  # fmt: skip
        if preference.flat[0] > S.flat[n - 1]:
            return np.arange(n), np.arange(n), 0
        return np.array([0]), np.array([0] * n), 0
    random_state = check_random_state(random_state)
    S.flat[:: (n + 1)] = preference
    S += (np.finfo(S.dtype).eps * S + np.finfo(S.dtype).tiny * 100) * random_state.standard_normal(size=(n, n))
    flags, n_iter, converged = _pass_messages(S, np.zeros((n, n)), np.zeros((n, n)), float(damping),
                                              int(max_iter), int(convergence_iter))  # fmt: skip
    exemplars = np.flatnonzero(flags)
    if not len(exemplars):
        warnings.warn("Affinity propagation did not converge and this model will not have any cluster centers.",
                      ConvergenceWarning, stacklevel=3)  # fmt: skip
        return np.array([], dtype=np.intp), np.array([-1] * n), n_iter
    if not converged:
        warnings.warn("Affinity propagation did not converge, this model may return degenerate cluster centers "
                      "and labels.", ConvergenceWarning, stacklevel=3)  # fmt: skip
    cluster = np.argmax(S[:, exemplars], axis=1)
    cluster[exemplars] = np.arange(len(exemplars))
    for k in range(len(exemplars)):  # refine each cluster's exemplar: the member most similar to the others
        members = np.asarray(cluster == k).nonzero()[0]
        exemplars[k] = members[np.argmax(np.sum(S[members[:, np.newaxis], members], axis=0))]
    cluster = np.argmax(S[:, exemplars], axis=1)
    cluster[exemplars] = np.arange(len(exemplars))
    labels = exemplars[cluster]
    centres = np.unique(labels)
    return centres, np.searchsorted(centres, labels), n_iter


class CompiledAffinityPropagation(AffinityPropagation):
    """scikit-learn's ``AffinityPropagation`` (Euclidean affinity) fitted by :func:`affinity_propagation`."""

    def fit(self, X, y=None):
        self._validate_params()  # scikit-learn's parameter constraints (damping in [0.5, 1), max_iter >= 1, ...)
        if self.affinity != "euclidean":
            raise ValueError(f"CompiledAffinityPropagation takes affinity='euclidean' only, not {self.affinity!r}")
        X = validate_data(self, X, dtype=np.float64)
        self.affinity_matrix_ = -euclidean_distances(X, squared=True)
        preference = np.median(self.affinity_matrix_) if self.preference is None else self.preference
        self.cluster_centers_indices_, self.labels_, self.n_iter_ = affinity_propagation(
            self.affinity_matrix_, preference, self.damping, self.max_iter, self.convergence_iter,
            self.random_state)  # fmt: skip
        self.cluster_centers_ = X[self.cluster_centers_indices_].copy()
        return self
