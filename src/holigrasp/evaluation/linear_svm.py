"""A binary linear SVM with liblinear's objective, solved by L-BFGS: the protocol's SVM baseline.

scikit-learn's ``LinearSVC`` (the thesis used LibSVM's linear SVM through scikit-learn)
minimises, for labels y_i ∈ {−1, +1} and x̃_i = [x_i, 1] (the intercept as a feature of scale 1,
penalised like the weights),

    ½ ‖w̃‖² + C Σ_i max(0, 1 − y_i w̃·x̃_i)²                        (squared hinge, l2 penalty)

which is smooth (its gradient is continuous), so L-BFGS solves it in a few dozen matrix-vector
products. On the grasp features (1,250 × 400, classes far from separable) liblinear's solvers
took 0.2–5 s per fit; this takes tens of milliseconds and reaches the same optimum (tested
against ``LinearSVC`` with a tight tolerance).
"""

from __future__ import annotations

from numbers import Real

import numpy as np
from scipy.optimize import minimize
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import check_is_fitted, validate_data


def squared_hinge_objective(w: np.ndarray, X1: np.ndarray, y: np.ndarray, C: float) -> tuple[float, np.ndarray]:
    """Value and gradient of the objective (module docstring) at w̃ for X̃ = [X, 1] and y ∈ {−1, +1}."""
    slack = np.maximum(1.0 - y * (X1 @ w), 0.0)  # inactive samples contribute exact zeros: no row copies
    value = 0.5 * float(w @ w) + C * float(slack @ slack)
    grad = w - 2.0 * C * ((slack * y) @ X1)
    return value, grad


class SquaredHingeSVC(ClassifierMixin, BaseEstimator):
    """Binary linear SVM (squared hinge, l2 penalty, penalised intercept), the objective of ``LinearSVC``.

    Parameters
    ----------
    C : float, default=1.0
    tol : float, default=1e-6   L-BFGS stops when an iteration lowers the objective by less than this (relative).
    max_iter : int, default=1000

    Attributes
    ----------
    coef_ : (1, D); intercept_ : (1,); classes_ : the two labels; n_iter_ : L-BFGS iterations.
    """

    _parameter_constraints: dict = {
        "C": [Interval(Real, 0, None, closed="neither")],
        "tol": [Interval(Real, 0, None, closed="left")],
        "max_iter": [Interval(Real, 1, None, closed="left")],
    }

    def __init__(self, C=1.0, *, tol=1e-6, max_iter=1000):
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
        result = minimize(squared_hinge_objective, np.zeros(X1.shape[1]), args=(X1, signs, float(self.C)), jac=True,
                          method="L-BFGS-B", options={"maxiter": int(self.max_iter), "ftol": self.tol, "gtol": 1e-8})  # fmt: skip
        self.coef_, self.intercept_ = result.x[None, :-1], result.x[-1:]
        self.n_iter_ = int(result.nit)
        return self

    def decision_function(self, X):
        check_is_fitted(self)
        X = validate_data(self, X, reset=False, dtype=np.float64)
        return X @ self.coef_[0] + self.intercept_[0]

    def predict(self, X):
        return self.classes_[(self.decision_function(X) > 0).astype(int)]
