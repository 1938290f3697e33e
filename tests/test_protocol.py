"""The evaluation protocol: splits, cross-validated RLMCA and baselines on problems with known answers."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.metrics import f1_score
from sklearn.model_selection import StratifiedKFold

from holigrasp.evaluation.protocol import (
    ProtocolSettings,
    StandardisedFolds,
    _folds,
    _rlmca,
    cross_validate_transform,
    evaluate_baseline,
    evaluate_rlmca,
    f1_positive,
    fold_targets,
    splits,
    start_seed,
)

pytestmark = pytest.mark.unit
SETTINGS = ProtocolSettings(k=3, n_components=2, c_grid=(1.0,), lam_per_pair_grid=(0.0, 1.0), cv_folds=3, max_iter=60,
                            max_iter_cv=20, tol=1e-4, pca_grid=(0, 2), svm_c=1.0)  # fmt: skip


def grouped_problem(seed=0, objects=30, views=3, noise_dims=6):
    """Objects with ``views`` captures each; the label is a threshold on one informative feature of the object."""
    rng = np.random.default_rng(seed)
    centre = rng.normal(size=objects)
    label = (centre > 0.3).astype(int)
    groups = np.repeat([f"obj{i:02d}" for i in range(objects)], views)
    y = np.repeat(label, views)
    signal = np.repeat(centre, views) + rng.normal(0, 0.1, len(y))
    X = np.c_[signal + 2.0 * y, rng.normal(size=(len(y), noise_dims))]
    return X, y, groups


def test_random_splits_are_stratified_and_disjoint():
    X, y, groups = grouped_problem()
    out = splits(y, groups, "random", 5, 0.3, seed=1)
    assert len(out) == 5
    for train, test in out:
        assert not set(train) & set(test) and len(train) + len(test) == len(y)
        assert abs(y[test].mean() - y.mean()) < 0.1
    assert [t.tolist() for t, _ in out] == [t.tolist() for t, _ in splits(y, groups, "random", 5, 0.3, seed=1)]


def test_instance_splits_hold_out_whole_objects():
    X, y, groups = grouped_problem()
    for train, test in splits(y, groups, "instance", 5, 0.3, seed=2):
        assert not set(groups[train]) & set(groups[test])
        assert 0 < y[test].sum() < len(test)


def test_category_splits_hold_out_whole_categories_even_when_every_category_has_positives():
    """Grasps of 12 categories whose labels are mixed within each category (as task labels are)."""
    rng = np.random.default_rng(5)
    categories = np.repeat([f"cat{i}" for i in range(12)], 20)
    y = (rng.random(len(categories)) < np.repeat(rng.uniform(0.1, 0.9, 12), 20)).astype(int)
    for train, test in splits(y, categories, "category", 5, 0.3, seed=6):
        assert not set(categories[train]) & set(categories[test])
        assert len(set(categories[test])) in (3, 4) and 0 < y[test].sum() < len(test)


def test_unknown_split_mode():
    X, y, groups = grouped_problem()
    with pytest.raises(ValueError, match="split mode 'views' is not one of random, instance, category"):
        splits(y, groups, "views", 1, 0.3, 0)


@pytest.mark.parametrize("grouped", [False, True])
def test_rlmca_protocol_learns_the_informative_feature(grouped):
    X, y, groups = grouped_problem()
    train, test = splits(y, groups, "instance" if grouped else "random", 1, 0.3, seed=3)[0]
    result = evaluate_rlmca(X, y, train, test, groups, SETTINGS, grouped, seed=0)
    assert result["f1"] > 0.9 and result["accuracy"] > 0.9
    assert result["lam_per_pair"] in SETTINGS.lam_per_pair_grid and result["components"].shape == (2, X.shape[1])
    assert result["cv_fits"] == SETTINGS.cv_folds * len(SETTINGS.lam_per_pair_grid)
    assert 0 <= result["cv_unconverged"] <= result["cv_fits"] and isinstance(result["converged"], bool)
    magnitudes = np.linalg.norm(result["components"], axis=0)
    assert magnitudes.argmax() == 0


def test_final_fit_starts_from_the_best_scoring_cross_validation_transform(monkeypatch):
    """§3.d.1: every CV fit starts from its own random L; the final fit starts from the one fold model that scored best.

    Each CV model is rescored here from its own transform (a 3-NN on its fold's standardised rows). The
    random starts are read back from the fitted estimators' seeds: no two CV fits share one."""
    from sklearn.neighbors import KNeighborsClassifier

    from holigrasp.metric.rlmca import RLMCA

    fits = []
    original = RLMCA.fit

    def spy(self, X, y, **kwargs):
        init = self.init if isinstance(self.init, str) else self.init.copy()
        out = original(self, X, y, **kwargs)
        fits.append((init, X, y, self.components_.copy(), self.random_state, self.lam, len(y)))
        return out

    monkeypatch.setattr(RLMCA, "fit", spy)
    X, y, groups = grouped_problem(seed=4)
    train, test = splits(y, groups, "random", 1, 0.3, seed=5)[0]
    evaluate_rlmca(X, y, train, test, groups, SETTINGS, False, seed=0)
    *cv, final = fits
    assert all(init == "random" for init, *_ in cv) and len(cv) == SETTINGS.cv_folds * len(SETTINGS.lam_per_pair_grid)
    assert len({fit[4] for fit in cv}) == len(cv)  # a random start per setting and fold
    # lambda per weighted target pair: k * N * 2 classes on each fit's own training rows, fold and final alike
    for *_, lam, n in [*cv, final]:
        assert lam in {p * SETTINGS.k * n * 2 for p in SETTINGS.lam_per_pair_grid}
    prepared = StandardisedFolds(X[train], _folds(y[train], groups[train], SETTINGS.cv_folds, 0, False))
    scores = []
    for index, (_, _, _, L, *_) in enumerate(cv):  # fold-major: the settings of fold 0, then of fold 1 ...
        f = index // len(SETTINGS.lam_per_pair_grid)
        A, B = prepared.scaled(f)
        a, b = prepared.folds[f]
        guess = KNeighborsClassifier(3).fit(A @ L.T, y[train][a]).predict(B @ L.T)
        scores.append(f1_score(y[train][b], guess))
    settings = len(SETTINGS.lam_per_pair_grid)
    tied = [i for i, v in enumerate(scores) if v == max(scores)]
    best = min(tied, key=lambda i: (i % settings, i // settings))  # ties: the earlier setting, then the earlier fold
    np.testing.assert_array_equal(final[0], cv[best][3])


@pytest.mark.parametrize("kind, floor", [("knn", 0.7), ("svm", 0.85)])  # kNN suffers from the 6 noise dimensions
def test_baselines(kind, floor):
    X, y, groups = grouped_problem()
    train, test = splits(y, groups, "random", 1, 0.3, seed=4)[0]
    result = evaluate_baseline(X, y, train, test, groups, kind, SETTINGS, False, seed=0)
    assert result["f1"] > floor and result["pca_dim"] in SETTINGS.pca_grid


def test_too_few_positives_is_a_clear_error():
    X, y, groups = grouped_problem()
    y = np.zeros_like(y)
    y[:5] = 1
    train, test = np.arange(3, len(y)), np.arange(3)
    with pytest.raises(ValueError, match="the training part has 2 positives .* needs at least 4 of each"):
        evaluate_rlmca(X, y, train, test, groups, SETTINGS, False, seed=0)


def test_f1_from_counts_is_scikit_learns_to_the_bit():
    rng = np.random.default_rng(3)
    for n in (1, 7, 50, 333):
        truth, guess = rng.integers(0, 2, n), rng.integers(0, 2, n)
        assert f1_positive(truth, guess) == f1_score(truth, guess, zero_division=0.0)
    nothing = np.zeros(5, int)
    assert f1_positive(nothing, nothing) == f1_score(nothing, nothing, zero_division=0.0) == 0.0


def test_sharing_the_standardised_folds_gives_what_each_whole_pipeline_fit_gives():
    """The reference: every setting's whole pipeline (scaler included) fitted on each fold's raw rows."""
    X, y, groups = grouped_problem(seed=4)
    train = np.arange(len(y))
    folds = list(StratifiedKFold(3, shuffle=True, random_state=0).split(X, y))
    grid = [{"c": c, "lam_per_pair": lam} for c in (0.5, 2.0) for lam in (0.0, 1.0)]

    def make(setting, labels, start):
        return _rlmca(SETTINGS, setting["c"], setting["lam_per_pair"], labels, "random", SETTINGS.max_iter_cv, start)

    targets = fold_targets(y, SETTINGS.k)
    cv = cross_validate_transform(make, grid, X, y, folds, f1_positive, lambda _: True, targets, seed=7)
    chosen, score = cv.chosen, cv.score
    pooled = []
    for s, setting in enumerate(grid):
        truth, pred = [], []
        for f, (a, b) in enumerate(folds):
            model = make(setting, y[a], start_seed(7, s, f)).fit(X[a], y[a])
            truth.append(y[b])
            pred.append(model.predict(X[b]))
        pooled.append(f1_positive(np.concatenate(truth), np.concatenate(pred)))
    assert chosen == int(np.argmax(pooled)) and score == max(pooled)
    prepared = StandardisedFolds(X[train], folds)
    for f, (a, b) in enumerate(folds):
        whole = make(grid[0], y[a], 0).fit(X[a], y[a])
        A, B = prepared.scaled(f)
        rest = make(grid[0], y[a], 0)[1:].fit(A, y[a], rlmca__targets=targets(A, a))
        assert np.array_equal(whole[-2].components_, rest[-2].components_)
        assert np.array_equal(whole.predict(X[b]), rest.predict(B))
