"""The protocols' k-nearest-neighbour classifier: scikit-learn's ``KNeighborsClassifier(k)`` vote, computed directly.

Every protocol split fits and queries a kNN classifier dozens of times on a few hundred points
(each cross-validation fold and setting of RLMCA, each PCA dimension of the kNN baseline). At
that size scikit-learn's estimator spends its time on validation, index building and
``scipy.stats.mode``: a quarter of the ``affordances`` stage. This is the same classifier —
Euclidean distance, uniform weights, the k nearest training points vote, a tied vote goes to the
smallest class (scikit-learn's mode) — as one distance matrix and a vote count.
``tests/test_knn.py`` checks the predictions against scikit-learn's on the same input. Among
training points tied at exactly the k-th distance the choice is ``np.argpartition``'s, which
may differ from scikit-learn's tree.
"""

from __future__ import annotations

from numbers import Integral

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.utils._param_validation import Interval
from sklearn.utils.validation import check_is_fitted


class KNearestClassifier(ClassifierMixin, BaseEstimator):
    """Majority vote of the ``n_neighbors`` nearest training points (Euclidean), ties to the smallest class.

    Attributes
    ----------
    classes_ : (C,) the labels. The training points are kept as given (no index).
    """

    _parameter_constraints: dict = {"n_neighbors": [Interval(Integral, 1, None, closed="left")]}

    def __init__(self, n_neighbors=3):
        self.n_neighbors = n_neighbors

    def fit(self, X, y):
        self._validate_params()
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or len(X) != len(y):
            raise ValueError(f"X must be (N, D) with one label per row; got X {X.shape} and {len(y)} labels")
        if len(X) < self.n_neighbors:
            raise ValueError(f"{self.n_neighbors} neighbours asked for but only {len(X)} training points")
        self.classes_, self.codes_ = np.unique(y, return_inverse=True)
        self.points_, self.norms_ = X, (X**2).sum(1)
        self.n_features_in_ = X.shape[1]
        return self

    def predict(self, X):
        check_is_fitted(self)
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != self.n_features_in_:
            raise ValueError(f"X has shape {X.shape}; the classifier was fitted on {self.n_features_in_} features")
        dist = (X**2).sum(1)[:, None] - 2.0 * X @ self.points_.T + self.norms_[None, :]
        nearest = np.argpartition(dist, self.n_neighbors - 1, axis=1)[:, : self.n_neighbors]
        votes = np.zeros((len(X), len(self.classes_)))
        np.add.at(votes, (np.arange(len(X))[:, None], self.codes_[nearest]), 1.0)
        return self.classes_[votes.argmax(1)]  # the first maximum: the smallest tied class
