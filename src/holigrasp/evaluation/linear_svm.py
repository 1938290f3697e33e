"""A binary linear SVM with liblinear's objective, solved by Newton's method: the protocol's SVM baseline.

scikit-learn's ``LinearSVC`` (the thesis used LibSVM's linear SVM through scikit-learn)
minimises, for labels y_i ∈ {−1, +1} and x̃_i = [x_i, 1] (the intercept as a feature of scale 1,
penalised like the weights),

    f(w̃) = ½ ‖w̃‖² + C Σ_i max(0, 1 − y_i w̃·x̃_i)²                  (squared hinge, l2 penalty)

which is piecewise quadratic and strictly convex. On the active set A (1 − y_i w̃·x̃_i > 0) it
is the quadratic with Hessian H = I + 2C X̃_Aᵀ X̃_A, so a Newton step solves H p = −∇f exactly
(a Cholesky factor of H, D + 1 ≤ a few hundred, or with fewer active rows than that of the
Woodbury identity's smaller system, :func:`newton_direction`) and the method stops after a handful of steps once
A no longer changes: the finite Newton method of Keerthi & DeCoste (JMLR 2005), here with an
Armijo backtracking line search for its convergence guarantee. On the grasp features (1,030 ×
407, classes far from separable) L-BFGS needed 350 iterations (0.2 s) to reach a relative
objective change of 10⁻⁶, liblinear's solvers 0.2–5 s; Newton reaches a gradient 10⁻⁸ times the
initial one in about ten steps (tested against ``LinearSVC`` with a tight tolerance).
"""

from __future__ import annotations

from numbers import Real

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import check_is_fitted, validate_data


def squared_hinge_objective(w: np.ndarray, X1: np.ndarray, y: np.ndarray, C: float) -> tuple[float, np.ndarray]:
    """Value and gradient of the objective (module docstring) at w̃ for X̃ = [X, 1] and y ∈ {−1, +1}."""
    slack = np.maximum(1.0 - y * (X1 @ w), 0.0)  # inactive samples contribute exact zeros: no row copies
    value = 0.5 * float(w @ w) + C * float(slack @ slack)
    grad = w - 2.0 * C * ((slack * y) @ X1)
    return value, grad


def newton_direction(active: np.ndarray, grad: np.ndarray, C: float) -> np.ndarray:
    """H⁻¹ ∇f for H = I + 2C X̃_Aᵀ X̃_A, the Hessian on the active rows ``active`` (m, D + 1).

    With fewer active rows than columns (the protocols' splits: about 150 rows of 235 columns
    without PCA) the Woodbury identity solves the m × m system instead of the (D + 1)-square one:
    H⁻¹ g = g − 2C X̃_Aᵀ (I + 2C X̃_A X̃_Aᵀ)⁻¹ X̃_A g, both matrices symmetric positive definite
    with eigenvalues ≥ 1, so either Cholesky factor is as well conditioned as the other.
    """
    m, width = active.shape
    if 0 < m < width:
        gram = 2.0 * C * (active @ active.T)
        gram[np.diag_indices_from(gram)] += 1.0
        return grad - 2.0 * C * (active.T @ cho_solve(cho_factor(gram, lower=True), active @ grad))
    hessian = 2.0 * C * (active.T @ active)
    hessian[np.diag_indices_from(hessian)] += 1.0
    return cho_solve(cho_factor(hessian, lower=True), grad)


class SquaredHingeSVC(ClassifierMixin, BaseEstimator):
    """Binary linear SVM (squared hinge, l2 penalty, penalised intercept), the objective of ``LinearSVC``.

    Parameters
    ----------
    C : float, default=1.0
    tol : float, default=1e-8   Newton stops when the gradient's norm is below this times its norm at w̃ = 0.
    max_iter : int, default=100  Newton steps at most.

    Attributes
    ----------
    coef_ : (1, D); intercept_ : (1,); classes_ : the two labels; n_iter_ : Newton steps.
    """

    _parameter_constraints: dict = {
        "C": [Interval(Real, 0, None, closed="neither")],
        "tol": [Interval(Real, 0, None, closed="left")],
        "max_iter": [Interval(Real, 1, None, closed="left")],
    }

    def __init__(self, C=1.0, *, tol=1e-8, max_iter=100):
        self.C = C
        self.tol = tol
        self.max_iter = max_iter

    def fit(self, X, y):
        self._validate_params()
        X, y = validate_data(self, X, y, dtype=np.float64)
        self.classes_, y_idx = np.unique(y, return_inverse=True)
        if len(self.classes_) != 2:
            raise ValueError(f"SquaredHingeSVC is binary; y has {len(self.classes_)} classes")
        signs = np.where(y_idx == 1, 1.0, -1.0)
        X1 = np.hstack([X, np.ones((len(X), 1))])
        w, C = np.zeros(X1.shape[1]), float(self.C)
        value, grad = squared_hinge_objective(w, X1, signs, C)
        stop = self.tol * np.linalg.norm(grad)
        self.n_iter_ = 0
        while np.linalg.norm(grad) > stop and self.n_iter_ < self.max_iter:
            self.n_iter_ += 1
            step = -newton_direction(X1[signs * (X1 @ w) < 1.0], grad, C)
            slope, t = float(grad @ step), 1.0
            while True:  # Armijo backtracking: the full step is taken once the active set has settled
                candidate = w + t * step
                new_value, new_grad = squared_hinge_objective(candidate, X1, signs, C)
                if new_value <= value + 1e-4 * t * slope or t < 1e-12:
                    break
                t *= 0.5
            w, value, grad = candidate, new_value, new_grad
        self.coef_, self.intercept_ = w[None, :-1], w[-1:]
        return self

    def decision_function(self, X):
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        return X @ self.coef_[0] + self.intercept_[0]

    def predict(self, X):
        return self.classes_[(self.decision_function(X) > 0).astype(int)]
