"""The Newton linear SVM against scikit-learn's LinearSVC (liblinear) on the same inputs, and its gradient."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import approx_fprime
from sklearn.datasets import load_breast_cancer
from sklearn.preprocessing import StandardScaler
from sklearn.svm import LinearSVC

from holigrasp.evaluation.linear_svm import SquaredHingeSVC, newton_direction, squared_hinge_objective

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("C", [0.01, 1.0])
def test_same_optimum_as_liblinear(C):
    X, y = load_breast_cancer(return_X_y=True)
    X = StandardScaler().fit_transform(X)
    ours = SquaredHingeSVC(C=C, tol=1e-12).fit(X, y)
    peer = LinearSVC(C=C, dual=False, tol=1e-10, max_iter=100000).fit(X, y)
    X1, signs = np.hstack([X, np.ones((len(X), 1))]), np.where(y == 1, 1.0, -1.0)
    value = {m: squared_hinge_objective(np.r_[m.coef_[0], m.intercept_], X1, signs, C)[0] for m in (ours, peer)}
    assert value[ours] == pytest.approx(value[peer], rel=1e-7)  # the optimum is flat: compare the objective
    np.testing.assert_allclose(ours.coef_, peer.coef_, atol=1e-3)
    np.testing.assert_allclose(ours.intercept_, peer.intercept_, atol=1e-3)
    assert (ours.predict(X) == peer.predict(X)).mean() == 1.0


def test_gradient_matches_finite_differences():
    rng = np.random.default_rng(0)
    X1 = np.hstack([rng.normal(size=(40, 5)), np.ones((40, 1))])
    y = np.where(rng.random(40) < 0.5, 1.0, -1.0)
    w = rng.normal(size=6) * 0.3
    analytic = squared_hinge_objective(w, X1, y, 0.7)[1]
    numeric = approx_fprime(w, lambda v: squared_hinge_objective(v, X1, y, 0.7)[0], 1e-7)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-5, atol=1e-6)


def test_labels_keep_their_values_and_more_than_two_classes_is_an_error():
    X = np.array([[0.0], [1.0], [2.0], [3.0]])
    model = SquaredHingeSVC().fit(X, np.array(["no", "no", "yes", "yes"]))
    assert model.predict([[0.0], [3.0]]).tolist() == ["no", "yes"]
    with pytest.raises(ValueError, match="binary; y has 3 classes"):
        SquaredHingeSVC().fit(X, np.array([0, 1, 2, 2]))


@pytest.mark.parametrize("rows", [0, 1, 30, 119, 120, 200])
def test_newton_direction_solves_the_hessian_system(rows):
    """Woodbury's m × m system (fewer active rows than columns) and the Hessian's own: both H⁻¹g, H built densely."""
    rng = np.random.default_rng(rows)
    active, grad, C = rng.normal(size=(rows, 120)), rng.normal(size=120), 0.7
    hessian = np.eye(120) + 2.0 * C * active.T @ active
    np.testing.assert_allclose(newton_direction(active, grad, C), np.linalg.solve(hessian, grad), rtol=1e-9, atol=1e-12)


def test_wide_data_same_optimum_as_liblinear():
    """More features than samples, as the protocols' splits without PCA: the Woodbury steps reach liblinear's optimum."""
    rng = np.random.default_rng(3)
    X = rng.normal(size=(80, 235))
    y = (X[:, :3].sum(1) + 0.5 * rng.normal(size=80) > 0).astype(int)
    ours = SquaredHingeSVC(C=1.0, tol=1e-12).fit(X, y)
    peer = LinearSVC(C=1.0, dual=True, tol=1e-12, max_iter=200000).fit(X, y)
    X1, signs = np.hstack([X, np.ones((len(X), 1))]), np.where(y == 1, 1.0, -1.0)
    value = {m: squared_hinge_objective(np.r_[m.coef_[0], m.intercept_], X1, signs, 1.0)[0] for m in (ours, peer)}
    assert value[ours] == pytest.approx(value[peer], rel=1e-7)
    np.testing.assert_allclose(ours.coef_, peer.coef_, atol=1e-4)
