"""LMNN and Diag-LMNN: Large Margin Nearest Neighbour on the Mahalanobis matrix (thesis §3.c, eq. 6–9, Alg. 1).

Learns a positive semidefinite D × D matrix ``M`` (the thesis's A, eq. 3) minimising

    ε(M) = (1 − µ) Σ_i Σ_{j ∈ N_k(i)} w_i d_M(x_i, x_j)
         + µ Σ_i Σ_{j ∈ N_k(i)} Σ_l w_i y_il [1 + d_M(x_i, x_j) − d_M(x_i, x_l)]₊          (eq. 6)

with ``d_M(x, z) = (x − z) M (x − z)ᵀ``, the k target neighbours fixed in the input space and
``y_il = 1`` for points of different classes. The class weights ``w_i = N / N_{y_i}`` of eq. 13
are optional (``balanced``; off by default, the original LMNN). ``diagonal=True`` is Diag-LMNN
(§3.c.1): ``M = diag(m)``, ``m ≥ 0``, whose entries are feature weights.

The optimiser is Algorithm 1: gradient descent on M from M = I, each step projected onto the
PSD cone (eigenvalues clipped at 0; for the diagonal, entries clipped at 0), the step size
grown by 1.01 after a step that lowered ε and halved otherwise. Choices the thesis leaves open:

* a step that raises ε is rejected (Weinberger's reference code does the same), so ε never
  increases;
* the first step size is ``0.1 ‖M₀‖_F / ‖∇ε(M₀)‖_F`` rather than the fixed 1e-6 of Alg. 1, which
  depends on the scale of the data; the 1.01/0.5 rule adapts it from there;
* the gradient (eq. 8) is recomputed densely from the N × N pair weights of
  :func:`holigrasp.metric.rlmca.margin_pair_weights` instead of the active-set update of eq. 9:
  ``Σ A_ij (x_i − x_j)ᵀ(x_i − x_j) = Xᵀ S X`` costs O(kN² + N D²) per step, with no Python-level
  triplet sets to maintain;
* it stops when an accepted step lowers ε by less than ``tol`` (relative), or the step size
  falls below 1e-12 of its first value.

``components_`` is ``L = Δ₊^{1/2} Vᵀ`` with ``M = V Δ Vᵀ``, so ``transform`` gives the space in which
Euclidean distance is d_M, and the column norms of L (``√M_jj``) are comparable with RLMCA's
(``transform``, ``column_magnitudes`` and ``nonzero_columns`` are shared with it).
"""

from __future__ import annotations

import warnings
from numbers import Integral, Real

import numpy as np
from sklearn.base import BaseEstimator, _fit_context
from sklearn.exceptions import ConvergenceWarning
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import validate_data

from holigrasp.metric.rlmca import (
    LinearTransformMixin,
    margin_pair_weights,
    neighbour_classes,
    pair_weighted_gradient,
    target_neighbours,
    warn_if_constant,
)


def mahalanobis_distances(X: np.ndarray, M: np.ndarray) -> np.ndarray:
    """(N, N) ``d_M(x_i, x_j)`` for a symmetric (D, D) M."""
    XM = X @ M
    sq = (XM * X).sum(1)
    return np.maximum(sq[:, None] + sq[None, :] - 2.0 * XM @ X.T, 0.0)


def lmnn_loss_grad(
    M: np.ndarray, X: np.ndarray, targets: np.ndarray, impostor_mask: np.ndarray, weights: np.ndarray, mu: float
) -> tuple[float, np.ndarray]:
    """ε(M) of eq. 6 and its gradient eq. 8, ``Σ_pairs A_ij C_ij`` (D × D), for (D, D) M."""
    value, A = margin_pair_weights(mahalanobis_distances(X, M), targets, impostor_mask, weights, 1.0 - mu, mu, "hinge")
    return value, 0.5 * pair_weighted_gradient(X, X, A)  # pair_weighted_gradient(X, X, A) = 2 Xᵀ S X


def project_psd(M: np.ndarray, diagonal: bool) -> np.ndarray:
    """The nearest PSD matrix (eigenvalues clipped at 0); for Diag-LMNN, the diagonal clipped at 0."""
    if diagonal:
        return np.diag(np.maximum(np.diag(M), 0.0))
    values, vectors = np.linalg.eigh(0.5 * (M + M.T))
    return (vectors * np.maximum(values, 0.0)) @ vectors.T


class LMNN(LinearTransformMixin, BaseEstimator):
    """Large Margin Nearest Neighbour (thesis eq. 6, Algorithm 1), full or diagonal.

    Parameters
    ----------
    k : int, default=3
        Target neighbours per point.
    mu : float in (0, 1), default=0.5
        µ, the weight of the impostor term against the pull term (Alg. 1: 0.5).
    diagonal : bool, default=False
        Diag-LMNN: learn only the diagonal of M, a non-negative weight per feature.
    balanced : bool, default=False
        Class weights w_i = N / N_{y_i} (eq. 13).
    max_iter : int, default=1000
    tol : float, default=1e-7
        Relative decrease of ε below which an accepted step ends the descent.
    zero_tol : float, default=1e-3
        A column of L counts as zero below ``zero_tol`` times the largest column norm.

    Attributes
    ----------
    metric_ : (D, D) M. components_ : (D, D) L with LᵀL = M. n_iter_, converged_, loss_.
    """

    _parameter_constraints: dict = {
        "k": [Interval(Integral, 1, None, closed="left")],
        "mu": [Interval(Real, 0, 1, closed="neither")],
        "diagonal": ["boolean"],
        "balanced": ["boolean"],
        "max_iter": [Interval(Integral, 1, None, closed="left")],
        "tol": [Interval(Real, 0, None, closed="left")],
        "zero_tol": [Interval(Real, 0, 1, closed="both")],
    }

    def __init__(self, *, k=3, mu=0.5, diagonal=False, balanced=False, max_iter=1000, tol=1e-7, zero_tol=1e-3):
        self.k = k
        self.mu = mu
        self.diagonal = diagonal
        self.balanced = balanced
        self.max_iter = max_iter
        self.tol = tol
        self.zero_tol = zero_tol

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, y):
        """Learn M from (N, D) data X and labels y."""
        X, y = validate_data(self, X, y, ensure_min_samples=2, dtype=np.float64)
        n, dim = X.shape
        method = "Diag-LMNN" if self.diagonal else "LMNN"
        classes, y_idx, counts = neighbour_classes(y, self.k, method, X)
        warn_if_constant(X, method, "M is the identity")
        targets = target_neighbours(X, y_idx, self.k)
        impostors = y_idx[:, None] != y_idx[None, :]
        weights = (n / counts[y_idx]) if self.balanced else np.ones(n)

        def objective(M):
            value, grad = lmnn_loss_grad(M, X, targets, impostors, weights, float(self.mu))
            return value, (np.diag(np.diag(grad)) if self.diagonal else grad)

        M = np.eye(dim)
        value, grad = objective(M)
        step = 0.1 * np.linalg.norm(M) / max(np.linalg.norm(grad), 1e-300)
        min_step = 1e-12 * step
        self.converged_ = False
        for iteration in range(1, self.max_iter + 1):
            self.n_iter_ = iteration
            candidate = project_psd(M - step * grad, self.diagonal)
            cand_value, cand_grad = objective(candidate)
            if cand_value <= value:
                decrease = value - cand_value
                M, value, grad = candidate, cand_value, cand_grad
                step *= 1.01
                if decrease <= self.tol * max(abs(value), 1.0):
                    self.converged_ = True
                    break
            else:
                step *= 0.5
                if step < min_step:
                    self.converged_ = True
                    break
        if not self.converged_:
            warnings.warn(f"{method} did not converge in {self.max_iter} iterations", ConvergenceWarning, stacklevel=2)
        self.metric_ = M
        self.loss_ = float(value)
        values, vectors = np.linalg.eigh(M)
        self.components_ = (vectors * np.sqrt(np.maximum(values, 0.0))).T[::-1]
        self.classes_ = classes
        return self
