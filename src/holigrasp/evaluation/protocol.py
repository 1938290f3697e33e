"""The evaluation protocol of thesis §4.f.2, reusable for affordances now and tasks later.

For one binary labelling y of the captures:

* splits: ``n_splits`` stratified 70/30 train/test splits, either at random over captures
  (the thesis) or with whole object instances held out (every view of a test instance is
  unseen in training; views of one instance on both sides flatter every method);
* within each training part: standardise; cross-validate ``cv_folds``-fold (grouped by
  instance in the held-out mode) over the grid of c and λ for RLMCA, and over the PCA
  dimension (0 = none) for the kNN and linear-SVM baselines; F1 of the pooled out-of-fold
  predictions picks the parameters;
* the initialisation protocol of §3.d.1: the cross-validation fits start from random
  transforms, and the final fit on the whole training part starts from the single
  cross-validation transform whose fold scored best (over all folds and parameters);
* scores on the test part: F1 of the positive class and accuracy.

A cross-validation fold whose training part has fewer than k + 1 members of a class cannot
train RLMCA and is left out of that parameter's pooled score; the choice is recorded.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from itertools import product

import numpy as np
from sklearn.decomposition import PCA
from sklearn.exceptions import ConvergenceWarning
from sklearn.metrics import accuracy_score, f1_score
from sklearn.model_selection import StratifiedGroupKFold, StratifiedKFold, StratifiedShuffleSplit
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import LinearSVC

from holigrasp.metric.rlmca import RLMCA


@dataclass(frozen=True)
class ProtocolSettings:
    """Hyper-parameters of the protocol (the ``affordances`` section of params.yaml)."""

    k: int
    n_components: int
    c_grid: tuple[float, ...]
    lam_grid: tuple[float, ...]
    cv_folds: int
    max_iter: int
    max_iter_cv: int
    tol: float
    pca_grid: tuple[int, ...]
    svm_c: float


def splits(y: np.ndarray, groups: np.ndarray, mode: str, n_splits: int, test_size: float, seed: int):
    """``n_splits`` (train, test) index pairs, stratified; ``mode`` is ``random`` or ``instance``."""
    if mode == "random":
        sss = StratifiedShuffleSplit(n_splits=n_splits, test_size=test_size, random_state=seed)
        return [(np.sort(a), np.sort(b)) for a, b in sss.split(np.zeros(len(y)), y)]
    if mode != "instance":
        raise ValueError(f"split mode {mode!r} is not one of random, instance")
    names, inverse = np.unique(groups, return_inverse=True)
    group_label = np.array([int(np.round(y[inverse == g].mean())) for g in range(len(names))])
    sss = StratifiedShuffleSplit(n_splits=n_splits, test_size=test_size, random_state=seed)
    out = []
    for g_train, _ in sss.split(np.zeros(len(names)), group_label):
        train = np.isin(inverse, g_train)
        out.append((np.nonzero(train)[0], np.nonzero(~train)[0]))
    return out


def _folds(y, groups, n_folds, seed, grouped):
    if grouped:
        return list(
            StratifiedGroupKFold(n_splits=n_folds, shuffle=True, random_state=seed).split(np.zeros(len(y)), y, groups)
        )
    return list(StratifiedKFold(n_splits=n_folds, shuffle=True, random_state=seed).split(np.zeros(len(y)), y))


def _scores(y_true, y_pred) -> dict[str, float]:
    return {"f1": float(f1_score(y_true, y_pred, zero_division=0.0)), "accuracy": float(accuracy_score(y_true, y_pred))}


def _rlmca(settings: ProtocolSettings, c: float, lam: float, init, max_iter: int, seed: int) -> Pipeline:
    model = RLMCA(n_components=settings.n_components, k=settings.k, c=c, lam=lam, init=init, max_iter=max_iter,
                  tol=settings.tol, random_state=seed)  # fmt: skip
    return Pipeline([("scale", StandardScaler()), ("rlmca", model), ("knn", KNeighborsClassifier(settings.k))])


def _trainable(y: np.ndarray, k: int) -> bool:
    return len(np.unique(y)) == 2 and np.bincount(y.astype(int)).min() >= k + 1


def cross_validate_transform(make, grid: list[dict], X, y, folds, score, trainable):
    """Pick a metric-learning setting by pooled out-of-fold ``score``; keep the best fold's transform.

    ``make(setting, y)`` builds a pipeline, to be fit on labels ``y``, whose second-to-last step
    has ``components_`` (the transform) and whose last step classifies; folds whose training part is not
    ``trainable(y)`` are skipped. Ties go to the earlier setting in ``grid``. Returns (index of
    the chosen setting, its pooled score, init) where init is the ``components_`` of the single
    fold model that scored best among the settings with the chosen setting's ``n_components``
    (the initialisation protocol of §3.d.1), or "random" when no fold could be trained.
    """
    best_fold = {}  # n_components -> (fold score, components)
    pooled = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for setting in grid:
            truth, pred = [], []
            for a, b in folds:
                if not trainable(y[a]):
                    continue
                model = make(setting, y[a]).fit(X[a], y[a])
                p = model.predict(X[b])
                truth.append(y[b])
                pred.append(p)
                fold_score = score(y[b], p)
                dim = setting.get("n_components")
                if fold_score > best_fold.get(dim, (-1.0, None))[0]:
                    best_fold[dim] = (fold_score, model[-2].components_)
            pooled.append(score(np.concatenate(truth), np.concatenate(pred)) if truth else -1.0)
    chosen = int(np.argmax(pooled))  # first maximum: the earlier setting wins ties
    init = best_fold.get(grid[chosen].get("n_components"), (None, "random"))[1]
    return chosen, float(pooled[chosen]), init


def _f1(y_true, y_pred) -> float:
    return float(f1_score(y_true, y_pred, zero_division=0.0))


def evaluate_rlmca(X, y, train, test, groups, settings: ProtocolSettings, grouped: bool, seed: int) -> dict:
    """Cross-validate c and λ, fit from the best fold's transform, score on the test part."""
    Xt, yt, gt = X[train], y[train], groups[train]
    if not _trainable(yt, settings.k):
        counts = np.bincount(yt.astype(int), minlength=2).tolist()
        raise ValueError(f"the training part has {counts[1]} positives and {counts[0]} negatives; "
                         f"RLMCA with k={settings.k} needs at least {settings.k + 1} of each")  # fmt: skip
    folds = _folds(yt, gt, settings.cv_folds, seed, grouped)
    grid = [{"c": c, "lam": lam} for c, lam in product(settings.c_grid, settings.lam_grid)]
    chosen, cv_f1, init = cross_validate_transform(
        lambda s, _: _rlmca(settings, s["c"], s["lam"], "random", settings.max_iter_cv, seed),
        grid, Xt, yt, folds, _f1, lambda labels: _trainable(labels, settings.k),
    )  # fmt: skip
    c_best, lam_best = grid[chosen]["c"], grid[chosen]["lam"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        final = _rlmca(settings, c_best, lam_best, init, settings.max_iter, seed).fit(Xt, yt)
    rlmca = final.named_steps["rlmca"]
    return {
        **_scores(y[test], final.predict(X[test])),
        "c": c_best, "lam": lam_best, "cv_f1": cv_f1,
        "nonzero_share": float(rlmca.nonzero_columns().mean()),
        "components": rlmca.components_,
    }  # fmt: skip


def evaluate_baseline(
    X, y, train, test, groups, kind: str, settings: ProtocolSettings, grouped: bool, seed: int
) -> dict:
    """kNN (k as RLMCA) or linear SVM with the PCA dimension (0 = none) chosen by cross-validation."""
    Xt, yt, gt = X[train], y[train], groups[train]
    folds = _folds(yt, gt, settings.cv_folds, seed, grouped)
    max_dim = min(X.shape[1], 20)

    def make(dim):
        steps = [("scale", StandardScaler())]
        if dim:
            steps.append(("pca", PCA(n_components=dim, random_state=seed)))
        clf = (
            KNeighborsClassifier(settings.k)
            if kind == "knn"
            else LinearSVC(C=settings.svm_c, random_state=seed, max_iter=10000)
        )
        return Pipeline([*steps, ("clf", clf)])

    dims = [d for d in settings.pca_grid if d <= max_dim and all(d <= len(a) for a, _ in folds)]
    pooled = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for dim in dims:
            truth, pred = [], []
            for a, b in folds:
                if len(np.unique(yt[a])) < 2:
                    continue
                truth.append(yt[b])
                pred.append(make(dim).fit(Xt[a], yt[a]).predict(Xt[b]))
            pooled[dim] = f1_score(np.concatenate(truth), np.concatenate(pred), zero_division=0.0) if truth else -1.0
        best = max(dims, key=lambda d: (pooled[d], -d))
        model = make(best).fit(Xt, yt)
    return {**_scores(y[test], model.predict(X[test])), "pca_dim": int(best), "cv_f1": float(pooled[best])}
