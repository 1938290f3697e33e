"""RLMCA against finite differences, toy problems with known answers, and its error messages."""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.optimize import approx_fprime
from sklearn.datasets import load_iris
from sklearn.preprocessing import StandardScaler

from holigrasp.metric.kernels import margin_loss_grad
from holigrasp.metric.rlmca import (
    RLMCA,
    column_shrink,
    margin_pair_weights,
    pair_weighted_gradient,
    rlmca_knn,
    rlmca_loss_grad,
    smooth_hinge,
    squared_distances,
    target_neighbours,
)

pytestmark = pytest.mark.unit


def problem(seed, n=36, dim=5, classes=3):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, dim))
    y = np.repeat(np.arange(classes), n // classes)
    return X, y, rng


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("lam", [0.0, 2.5])
@pytest.mark.parametrize("balanced", [False, True])
@pytest.mark.parametrize("loss", ["smooth_hinge", "hinge"])
def test_gradient_matches_finite_differences(seed, lam, balanced, loss):
    X, y, rng = problem(seed)
    y[:4] = 0  # unbalance the classes a little
    targets = target_neighbours(X, y, 3)
    weights = len(y) / np.bincount(y)[y] if balanced else np.ones(len(y))
    L = rng.normal(size=(2, X.shape[1]))
    args = (X, targets, y, weights, 0.7, lam, 2, loss)
    analytic = rlmca_loss_grad(L.ravel(), *args)[1]
    numeric = approx_fprime(L.ravel(), lambda flat: rlmca_loss_grad(flat, *args)[0], 1e-7)
    assert np.linalg.norm(numeric - analytic) / np.linalg.norm(analytic) < 1e-5


def test_loss_of_a_worked_example():
    """Two points per class on a line, L = [1]: pulls and one violated margin by hand."""
    X = np.array([[0.0], [1.0], [1.5], [3.0]])
    y = np.array([0, 0, 1, 1])
    targets = target_neighbours(X, y, 1)  # 0<->1, 2<->3
    assert targets.ravel().tolist() == [1, 0, 3, 2]
    value, _ = rlmca_loss_grad(np.array([1.0]), X, targets, y, np.ones(4), 1.0, 0.0, 1)
    d = lambda a, b: (X[a, 0] - X[b, 0]) ** 2  # noqa: E731
    pull = d(0, 1) + d(1, 0) + d(2, 3) + d(3, 2)
    margins = [
        d(i, j) - d(i, imp) + 1 for i, j in ((0, 1), (1, 0), (2, 3), (3, 2)) for imp in ((2, 3) if i < 2 else (0, 1))
    ]
    assert value == pytest.approx(pull + smooth_hinge(np.array(margins))[0].sum())


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("loss", ["smooth_hinge", "hinge"])
@pytest.mark.parametrize(("classes", "d", "scale"), [(2, 3, 1.0), (3, 3, 1.0), (2, 1, 1.0), (4, 2, 1.0), (2, 5, 1.0),
                                                       (3, 3, 0.05), (2, 3, 8.0)])  # fmt: skip
def test_compiled_kernel_equals_the_numpy_pair_weights(seed, loss, classes, d, scale):
    """The numba kernel against the N x N reference (margin_pair_weights + pair_weighted_gradient).

    Scales from every pair within reach (0.05: one grid cell holds everything) to few (8: the
    grid's cell cap binds); a far outlier stretches one axis of the grid."""
    X, y, rng = problem(seed, n=120, dim=6, classes=classes)
    targets = target_neighbours(X, y, 3)
    weights = len(y) / np.bincount(y)[y]
    Z = scale * X @ rng.normal(size=(d, X.shape[1])).T
    Z[0] += 1e3 * scale
    value, grad_z = margin_loss_grad(Z, targets, y, weights, 1.0, 0.7, loss)
    ref_value, A = margin_pair_weights(squared_distances(Z), targets, y[:, None] != y[None, :], weights, 1.0, 0.7, loss)
    degree = A.sum(1) + A.sum(0)
    ref_grad_z = 2.0 * (degree[:, None] * Z - A @ Z - A.T @ Z)  # 2 S Z, S = diag(A1 + A'1) - A - A'
    assert value == pytest.approx(ref_value, rel=1e-12)
    np.testing.assert_allclose(grad_z, ref_grad_z, rtol=1e-9, atol=1e-9 * np.abs(ref_grad_z).max())
    np.testing.assert_allclose(grad_z.T @ X, pair_weighted_gradient(Z, X, A), rtol=1e-9,
                               atol=1e-9 * np.abs(ref_grad_z).max())  # fmt: skip


def test_smooth_hinge_is_continuous_and_differentiable():
    z = np.array([-1.0, 0.0, 0.5, 1.0 - 1e-9, 1.0, 2.0])
    value, slope = smooth_hinge(z)
    np.testing.assert_allclose(value, [0.0, 0.0, 0.125, 0.5, 0.5, 1.5], atol=1e-8)
    np.testing.assert_allclose(slope, [0.0, 0.0, 0.5, 1.0, 1.0, 1.0], atol=1e-8)


def test_column_shrink_is_the_group_lasso_prox():
    L = np.array([[3.0, 0.1], [4.0, 0.0]])  # column norms 5 and 0.1
    np.testing.assert_allclose(column_shrink(L, 1.0), [[2.4, 0.0], [3.2, 0.0]])


def informative_and_noise(seed=0, n=120):
    rng = np.random.default_rng(seed)
    y = rng.integers(0, 2, n)
    informative = np.c_[2.0 * y + rng.normal(0, 0.5, n), y + rng.normal(0, 0.5, n)]
    X = np.c_[informative, rng.normal(size=(n, 8))]
    return (X - X.mean(0)) / X.std(0), y


def test_rlmca_zeroes_noise_columns_and_lmca_does_not():
    X, y = informative_and_noise()
    lmca = RLMCA(n_components=2, lam=0.0, random_state=0).fit(X, y)
    rlmca = RLMCA(n_components=2, lam=5000.0, random_state=0).fit(X, y)
    assert lmca.nonzero_columns()[2:].sum() == 8  # every noise column carries weight
    assert rlmca.nonzero_columns()[2:].sum() == 0 and rlmca.nonzero_columns()[0]
    assert (rlmca.column_magnitudes()[2:] == 0).all()  # exactly zero, not merely small
    assert rlmca.converged_ and lmca.converged_


def test_knn_pipeline_classifies_iris():
    X, y = load_iris(return_X_y=True)
    X = StandardScaler().fit_transform(X)
    model = rlmca_knn(n_components=2, k=3, random_state=0).fit(X[::2], y[::2])
    assert model.score(X[1::2], y[1::2]) > 0.9
    assert model[0].transform(X).shape == (150, 2) and model[0].components_.shape == (2, 4)


@pytest.mark.parametrize("balanced", [True, False])
def test_fit_weighs_each_point_by_n_over_its_class_size(balanced, monkeypatch):
    """Eq. 13: the objective fit minimises gets w_i = N / N_{y_i} (30 and 10 members: 4/3 and 4), or 1."""
    import holigrasp.metric.rlmca as module

    seen = []
    loss_grad, compiled = module.rlmca_loss_grad, module.proximal_margin

    def spy(flat_L, X, targets, labels, weights, *rest):
        seen.append(np.array(weights))
        return loss_grad(flat_L, X, targets, labels, weights, *rest)

    def compiled_spy(L0, X, targets, labels, weights, *rest):  # the same objective, compiled
        seen.append(np.array(weights))
        return compiled(L0, X, targets, labels, weights, *rest)

    monkeypatch.setattr(module, "rlmca_loss_grad", spy)
    monkeypatch.setattr(module, "proximal_margin", compiled_spy)
    X, y = informative_and_noise(n=40)
    y = np.r_[np.zeros(30, int), np.ones(10, int)]
    RLMCA(n_components=2, lam=1.0, balanced=balanced, max_iter=5, random_state=0).fit(X, y)
    expected = np.where(y == 0, 40 / 30, 40 / 10) if balanced else np.ones(40)
    assert seen and all(np.array_equal(w, expected) for w in seen)


def test_same_seed_same_transform():
    X, y = informative_and_noise()
    a = RLMCA(random_state=3).fit(X, y).components_
    np.testing.assert_array_equal(a, RLMCA(random_state=3).fit(X, y).components_)


@pytest.mark.parametrize("grouped", [False, True])
def test_target_neighbours_are_the_nearest_of_the_class_by_a_point_by_point_search(grouped):
    """Against scikit-learn's NearestNeighbors, one point at a time: other groups first when grouped."""
    from sklearn.neighbors import NearestNeighbors

    X, y, rng = problem(5, n=90, dim=4, classes=3)
    groups = rng.integers(0, 12, len(y)) if grouped else None
    if grouped:  # class 0 all in group 0 but two points: the rest have 2 other-group targets, the third their own
        groups[(y == 0)] = 0
        groups[np.flatnonzero(y == 0)[:2]] = 1
    targets = target_neighbours(X, y, 3, groups)
    for i in range(len(y)):
        same = np.flatnonzero((y == y[i]) & (np.arange(len(y)) != i))
        tiers = [same] if groups is None else [same[groups[same] != groups[i]], same[groups[same] == groups[i]]]
        expected = []
        for tier in tiers:
            need = min(3 - len(expected), len(tier))
            if need:
                found = NearestNeighbors(n_neighbors=need).fit(X[tier]).kneighbors(X[i : i + 1])[1][0]
                expected += tier[found].tolist()
        assert targets[i].tolist() == expected, i


def test_precomputed_targets_give_the_same_fit():
    X, y = informative_and_noise()
    groups = np.arange(len(y)) // 4
    targets = target_neighbours(X, y, 3, groups)
    a = RLMCA(lam=2.0, max_iter=30, random_state=3).fit(X, y, groups=groups).components_
    np.testing.assert_array_equal(a, RLMCA(lam=2.0, max_iter=30, random_state=3).fit(X, y, targets=targets).components_)


@pytest.mark.parametrize(
    "bad, message",
    [
        (lambda t, y: t[:, :2], "targets must be an"),
        (lambda t, y: t + len(y), "targets index outside"),
        (lambda t, y: np.where(np.arange(len(y))[:, None] == 0, 0, t), "another point of the same class"),
        (lambda t, y: np.roll(t, 1, axis=0), "another point of the same class"),
    ],
)  # fmt: skip
def test_bad_precomputed_targets(bad, message):
    X, y = informative_and_noise()
    with pytest.raises(ValueError, match=message):
        RLMCA().fit(X, y, targets=bad(target_neighbours(X, y, 3), y))


@pytest.mark.parametrize(
    "make, estimator, message",
    [
        (lambda X, y: (X, np.r_[np.zeros(len(y) - 3), np.ones(3)]), RLMCA(k=3),
         "class 1.0 has 3 members; k=3 target neighbours need at least 4"),
        (lambda X, y: (X, y), RLMCA(n_components=11), "n_components (11) cannot be greater than X's 10 feature(s)"),
        (lambda X, y: (np.where(np.eye(*X.shape, dtype=bool), np.nan, X), y), RLMCA(), "Input X contains NaN"),
        (lambda X, y: (X, np.zeros(len(y))), RLMCA(), "at least two classes"),
        (lambda X, y: (X, y), RLMCA(lam=-1.0), "The 'lam' parameter of RLMCA must be a float in the range [0.0, inf). Got -1.0"),
        (lambda X, y: (X, y), RLMCA(init=np.zeros((2, 3))), "init has shape (2, 3); expected (3, 10)"),
    ],
)  # fmt: skip
def test_clear_errors(make, estimator, message):
    X, y = make(*informative_and_noise())
    with pytest.raises(ValueError, match=re.escape(message)):
        estimator.fit(X, y)


def test_transform_is_the_product_on_every_input_form_and_refuses_what_validation_refuses(monkeypatch):
    """A C-ordered finite float64 array goes straight to X Lᵀ; other forms are validated first and give the same
    product; NaN, another width and no rows are refused with scikit-learn's messages."""
    import holigrasp.metric.rlmca as rlmca_module

    X, y, rng = problem(3)
    model = RLMCA(n_components=2, max_iter=20, random_state=0).fit(X, y)
    new = rng.normal(size=(7, X.shape[1]))
    validated = []
    validate = rlmca_module.validate_data
    monkeypatch.setattr(rlmca_module, "validate_data", lambda *a, **k: validated.append(1) or validate(*a, **k))
    assert np.array_equal(model.transform(new), new @ model.components_.T) and not validated
    for form in (np.asfortranarray(new), new.astype(np.float32), new.tolist()):
        assert np.array_equal(model.transform(form), np.asarray(form, dtype=np.float64) @ model.components_.T)
    assert len(validated) == 2  # the F-ordered array is plain; float32 and the list are validated
    for bad, message in ((np.where(new > 1.0, np.nan, new), "Input X contains NaN"),
                         (new[:, :3], "X has 3 features, but RLMCA is expecting 5 features as input"),
                         (new[:0], "Found array with 0 sample")):  # fmt: skip
        with pytest.raises(ValueError, match=re.escape(message)):
            model.transform(bad)
