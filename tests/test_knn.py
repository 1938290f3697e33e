"""The protocols' kNN classifier against scikit-learn's KNeighborsClassifier on the same input."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.datasets import load_wine
from sklearn.neighbors import KNeighborsClassifier
from sklearn.preprocessing import StandardScaler

from holigrasp.evaluation.knn import KNearestClassifier


@pytest.mark.parametrize(("classes", "dim", "k"), [(2, 3, 3), (2, 20, 3), (3, 5, 1), (4, 2, 5), (5, 40, 4)])
def test_predictions_equal_scikit_learns(classes, dim, k):
    rng = np.random.default_rng(classes * 100 + dim)
    y = rng.integers(0, classes, 300)
    X = rng.normal(size=(300, dim)) + 0.8 * y[:, None]
    labels = np.array(["a", "b", "c", "d", "e"])[y]  # any label type, ties in the vote (k = 4) to the smallest
    ours = KNearestClassifier(k).fit(X[:200], labels[:200]).predict(X[200:])
    theirs = KNeighborsClassifier(k).fit(X[:200], labels[:200]).predict(X[200:])
    np.testing.assert_array_equal(ours, theirs)


def test_on_a_real_dataset():
    X, y = load_wine(return_X_y=True)
    X = StandardScaler().fit_transform(X)
    ours = KNearestClassifier(3).fit(X[::2], y[::2]).predict(X[1::2])
    np.testing.assert_array_equal(ours, KNeighborsClassifier(3).fit(X[::2], y[::2]).predict(X[1::2]))


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="only 2 training points"):
        KNearestClassifier(3).fit(np.zeros((2, 2)), [0, 1])
    with pytest.raises(ValueError, match="one label per row"):
        KNearestClassifier(1).fit(np.zeros((3, 2)), [0, 1])
    with pytest.raises(ValueError, match="fitted on 2 features"):
        KNearestClassifier(1).fit(np.zeros((3, 2)), [0, 1, 1]).predict(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="n_neighbors"):
        KNearestClassifier(0).fit(np.zeros((3, 2)), [0, 1, 1])
