"""RLMCA, LMNN and CGPLVM as scikit-learn users meet them: its estimator checks, y required, output names, warnings."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
from sklearn.datasets import load_iris, load_wine
from sklearn.utils.estimator_checks import parametrize_with_checks

from holigrasp.gplvm.cgplvm import CGPLVM
from holigrasp.metric.lmnn import LMNN
from holigrasp.metric.rlmca import RLMCA


@parametrize_with_checks([RLMCA(n_components=2, max_iter=30), LMNN(max_iter=30),
                          CGPLVM(n_clusters=2, n_inducing=4, n_restarts=1, max_iter=50)])  # fmt: skip
def test_scikit_learn_estimator_checks(estimator, check):
    """Each of scikit-learn's checks raises (an AssertionError or the estimator's own error) when it fails.

    CGPLVM passes all of them, ``check_methods_subset_invariance`` included: ``transform`` optimises
    every new point on its own (:mod:`holigrasp.gplvm.cgplvm`)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check(estimator)


@pytest.mark.parametrize("estimator", [RLMCA(n_components=2), LMNN()], ids=["RLMCA", "LMNN"])
def test_y_is_required(estimator):
    X, _ = load_iris(return_X_y=True)
    with pytest.raises(ValueError, match=f"This {type(estimator).__name__} estimator requires y to be passed"):
        estimator.fit(X, None)


@pytest.mark.parametrize(("estimator", "names"), [(RLMCA(n_components=2), ["rlmca0", "rlmca1"]),
                                                  (LMNN(), ["lmnn0", "lmnn1", "lmnn2", "lmnn3"])])  # fmt: skip
def test_pandas_output_names_the_projected_features(estimator, names):
    X, y = load_iris(return_X_y=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = estimator.set_output(transform="pandas").fit(X, y).transform(X)
    assert out.columns.tolist() == names == estimator.get_feature_names_out().tolist()
    np.testing.assert_allclose(out.to_numpy(), X @ estimator.components_.T)


START = np.random.default_rng(0).normal(size=(2, 3))


@pytest.mark.parametrize(("estimator", "outcome"), [(RLMCA(n_components=2, init=START), "the transform is its initial value"),
                                                    (LMNN(), "M is the identity")])  # fmt: skip
def test_constant_data_is_named_and_the_fit_returns_what_the_warning_says(estimator, outcome):
    y = np.arange(40) % 2
    with pytest.warns(
        UserWarning, match=re.escape(f"every feature of X is constant, so the data carry no distances; {outcome}")
    ):
        estimator.fit(np.ones((40, 3)), y)
    if isinstance(estimator, RLMCA):
        np.testing.assert_array_equal(estimator.components_, START)
    else:
        np.testing.assert_array_equal(estimator.metric_, np.eye(3))


def test_one_feature_and_too_small_classes_are_named():
    X = 3 * np.random.default_rng(0).uniform(size=(10, 1))
    with pytest.raises(ValueError, match=re.escape("(X has 10 samples of 1 feature(s))")):
        LMNN().fit(X, X[:, 0].astype(int))


@pytest.mark.parametrize(("Y", "k"), [(np.ones((40, 3)), 3), (load_wine().data[:60], 2)], ids=["constant", "unscaled"])
def test_cgplvm_warns_when_it_finds_fewer_clusters_than_asked(Y, k):
    """Issue 11's cases: constant data, and Wine unscaled (one feature's scale dwarfs the rest)."""
    with pytest.warns(UserWarning, match=f"CGPLVM found 1 of the {k} clusters asked for"):
        model = CGPLVM(k, n_inducing=2 * k, n_restarts=1, max_iter=50, random_state=0).fit(Y)
    assert len(np.unique(model.labels_)) == 1
