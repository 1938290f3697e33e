"""LMNN / Diag-LMNN (thesis eq. 6–9, Alg. 1) against finite differences, a toy problem and a peer."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.datasets import load_iris
from sklearn.model_selection import train_test_split
from sklearn.neighbors import KNeighborsClassifier
from sklearn.preprocessing import StandardScaler

from holigrasp.metric.lmnn import LMNN, lmnn_loss_grad, mahalanobis_distances, project_psd
from holigrasp.metric.rlmca import target_neighbours

pytestmark = pytest.mark.unit


def noisy_problem(seed=0, n=90, noise_dims=4, noise_scale=3.0):
    """Two informative features separate three classes; the noise features dominate Euclidean distance."""
    rng = np.random.default_rng(seed)
    y = np.repeat(np.arange(3), n // 3)
    centres = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 2.0]])
    informative = centres[y] + rng.normal(0, 0.35, size=(n, 2))
    noise = rng.normal(0, noise_scale, size=(n, noise_dims))
    return np.hstack([informative, noise]), y


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("balanced", [False, True])
def test_gradient_matches_finite_differences(seed, balanced):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(30, 4))
    y = np.repeat(np.arange(3), 10)
    y[:3] = 1
    targets = target_neighbours(X, y, 3)
    weights = len(y) / np.bincount(y)[y] if balanced else np.ones(len(y))
    B = rng.normal(size=(4, 4))
    M = B @ B.T / 4
    args = (X, targets, y[:, None] != y[None, :], weights, 0.5)
    analytic = lmnn_loss_grad(M, *args)[1]
    eps = 1e-6
    directions = [(lambda S: S + S.T)(rng.normal(size=(4, 4))) for _ in range(8)]  # M stays symmetric
    numeric = np.array([
        (lmnn_loss_grad(M + eps * S, *args)[0] - lmnn_loss_grad(M - eps * S, *args)[0]) / (2 * eps) for S in directions
    ])  # fmt: skip
    predicted = np.array([(analytic * S).sum() for S in directions])
    assert np.linalg.norm(numeric - predicted) / np.linalg.norm(predicted) < 1e-5
    np.testing.assert_allclose(analytic, analytic.T, atol=1e-10)


def test_mahalanobis_distances_match_the_definition():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(6, 3))
    B = rng.normal(size=(3, 3))
    M = B @ B.T
    brute = np.array([[(a - b) @ M @ (a - b) for b in X] for a in X])
    np.testing.assert_allclose(mahalanobis_distances(X, M), brute, atol=1e-10)


def test_psd_projection():
    rng = np.random.default_rng(2)
    S = rng.normal(size=(5, 5))
    S = S + S.T
    P = project_psd(S, diagonal=False)
    assert np.linalg.eigvalsh(P).min() > -1e-10
    values, vectors = np.linalg.eigh(S)  # the projection keeps the non-negative part of the spectrum
    np.testing.assert_allclose(P, (vectors * np.maximum(values, 0)) @ vectors.T, atol=1e-10)
    np.testing.assert_allclose(project_psd(P, diagonal=False), P, atol=1e-10)
    D = project_psd(S, diagonal=True)
    np.testing.assert_allclose(D, np.diag(np.maximum(np.diag(S), 0)))


@pytest.mark.parametrize("diagonal", [False, True])
def test_lmnn_learns_to_ignore_noise_features(diagonal):
    X, y = noisy_problem()
    Xt, Xs, yt, ys = train_test_split(X, y, test_size=0.4, stratify=y, random_state=0)
    euclid = KNeighborsClassifier(3).fit(Xt, yt).score(Xs, ys)
    model = LMNN(diagonal=diagonal).fit(Xt, yt)
    learned = KNeighborsClassifier(3).fit(model.transform(Xt), yt).score(model.transform(Xs), ys)
    assert learned > euclid + 0.15
    weights = np.diag(model.metric_)
    assert weights[:2].min() > 5 * weights[2:].max()
    # the loss went down from the identity, and L^T L reproduces M
    targets = target_neighbours(Xt, yt, 3)
    start = lmnn_loss_grad(np.eye(X.shape[1]), Xt, targets, yt[:, None] != yt[None, :], np.ones(len(yt)), 0.5)[0]
    assert model.loss_ < start
    np.testing.assert_allclose(model.components_.T @ model.components_, model.metric_, atol=1e-8)
    if diagonal:
        assert np.count_nonzero(model.metric_ - np.diag(np.diag(model.metric_))) == 0


def test_lmnn_matches_metric_learn_on_iris():
    """The peer (installed by the Makefile's setup, --no-deps, behind the compat shim) reaches the same accuracy."""
    from holigrasp.metric.compat import import_metric_learn

    ml = pytest.importorskip("metric_learn") and import_metric_learn()
    X, y = load_iris(return_X_y=True)
    ours, theirs = [], []
    for seed in range(3):
        Xt, Xs, yt, ys = train_test_split(X, y, test_size=0.3, stratify=y, random_state=seed)
        scaler = StandardScaler().fit(Xt)
        Xt, Xs = scaler.transform(Xt), scaler.transform(Xs)
        for model, out in ((LMNN(), ours), (ml.LMNN(n_neighbors=3, random_state=0), theirs)):
            model.fit(Xt, yt)
            out.append(KNeighborsClassifier(3).fit(model.transform(Xt), yt).score(model.transform(Xs), ys))
    assert abs(np.mean(ours) - np.mean(theirs)) < 0.03


@pytest.mark.parametrize(
    ("X", "y", "message"),
    [
        (np.zeros((6, 2)), np.zeros(6), "at least two classes"),
        (np.arange(12.0).reshape(6, 2), np.array([0, 0, 0, 0, 1, 1]), "class 1 has 2 members; k=3"),
        (np.array([[np.nan, 0]] * 8), np.repeat([0, 1], 4), "NaN"),
    ],
)
def test_bad_input_is_named(X, y, message):
    with pytest.raises(ValueError, match=message):
        LMNN(diagonal=True).fit(X, y)


def test_invalid_mu_is_rejected():
    X, y = noisy_problem()
    with pytest.raises(ValueError, match="mu"):
        LMNN(mu=1.5).fit(X, y)
