"""The metric-learning checks of thesis §3.d.3 and §3.e.1 on UCI data (Tables 0.1, 0.3, 0.4).

For one dataset and one random stratified 70/30 split, standardised on the training part:

* Table 0.3/0.4 methods, each followed by a k-NN classifier (k = 3 as the metric):
  ``lmca`` (RLMCA with λ = 0; c and the projection dimension d cross-validated),
  ``lmca_od`` (d = D; c cross-validated), ``rlmca`` (d and λ cross-validated at the c LMCA
  chose, which halves the grid), ``lmnn`` and
  ``diag_lmnn`` (:class:`holigrasp.metric.lmnn.LMNN`, µ = 0.5 as Alg. 1, nothing to tune).
  The d grid is ``ceil(f · D)`` for the fractions ``dim_fractions``; λ is given per weighted
  target pair, ``λ = lam_per_pair · k Σ_i w_i``, because the data terms of eq. 42 grow with the
  number of (weighted) pairs and a fixed λ would mean less on Vowel than on Iris (the rule of the
  affordance protocol, :func:`holigrasp.evaluation.protocol.pair_scale`). Cross-validation is
  ``cv_folds``-fold stratified on the training part, scored by pooled out-of-fold accuracy; each
  fold fit starts from its own random transform and the final fit from the best fold's (§3.d.1).
  LMCA and RLMCA use the class weights of eq. 13 (the thesis's extension; the UCI classes are nearly balanced except
  Balance's B); LMNN is the original, unweighted.
* Table 0.1: one class drawn at random per split is kept and every other class merged into
  the rest; LMCA balanced and unbalanced (c and d cross-validated by the F1 of the kept
  class) scored by that F1 and the accuracy.

Reported per split and method: accuracy (or F1), the projection dimension d, the number of
zero columns of L (column norm below ``zero_tol`` of the largest), the final fit's iterations and
whether it converged, and the cross-validation fits with how many stopped at ``max_iter_cv``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from itertools import product

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.model_selection import StratifiedKFold
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler

from holigrasp.evaluation.knn import KNearestClassifier
from holigrasp.evaluation.protocol import (
    CrossValidation,
    StandardisedFolds,
    accuracy,
    cross_validate_transform,
    f1_positive,
    fold_targets,
    pair_scale,
)
from holigrasp.metric.lmnn import LMNN
from holigrasp.metric.rlmca import RLMCA

METHODS = ("lmca", "lmca_od", "rlmca", "lmnn", "diag_lmnn")
BALANCING = ("balanced", "unbalanced")


@dataclass(frozen=True)
class UciSettings:
    """Hyper-parameters of the UCI checks (the ``uci`` section of params.yaml)."""

    k: int
    cv_folds: int
    c_grid: tuple[float, ...]
    lam_per_pair_grid: tuple[float, ...]
    dim_fractions: tuple[float, ...]
    mu: float
    max_iter: int
    max_iter_cv: int
    tol: float
    zero_tol: float


def projection_dims(dim: int, fractions) -> list[int]:
    """The d grid: ``ceil(f · D)`` for each fraction, without repeats, ascending."""
    return sorted({max(1, min(dim, math.ceil(f * dim - 1e-9))) for f in fractions})


def _trainable(k):
    return lambda labels: np.unique(labels, return_counts=True)[1].min() >= k + 1 and len(np.unique(labels)) > 1


def _pipeline(transform, k: int) -> Pipeline:
    return Pipeline([("scale", StandardScaler()), ("metric", transform), ("knn", KNearestClassifier(k))])


def _lmca(settings: UciSettings, balanced: bool, init="random", max_iter=None):
    def make(setting, y, random_state):
        lam = setting.get("lam_per_pair", 0.0) * pair_scale(y, settings.k)
        model = RLMCA(n_components=setting["n_components"], k=settings.k, c=setting["c"], lam=lam,
                      balanced=balanced, init=init, max_iter=max_iter or settings.max_iter_cv, tol=settings.tol,
                      zero_tol=settings.zero_tol, random_state=random_state)  # fmt: skip
        return _pipeline(model, settings.k)

    return make


def _fit_selected(X, y, prepared: StandardisedFolds, grid, settings: UciSettings, seed: int, balanced: bool,
                  score) -> tuple[Pipeline, dict, CrossValidation]:  # fmt: skip
    """Cross-validate over ``grid`` with the cheap fits (each from its own random start), then fit the chosen
    setting from the best fold's L."""
    targets = fold_targets(y, settings.k)
    cv = cross_validate_transform(_lmca(settings, balanced), grid, X, y, prepared.folds, score,
                                  _trainable(settings.k), targets, prepared, seed)  # fmt: skip
    with warnings.catch_warnings():  # convergence is recorded in the rows instead
        warnings.simplefilter("ignore", ConvergenceWarning)
        final = _lmca(settings, balanced, cv.init, settings.max_iter)(grid[cv.chosen], y, seed)
        final.fit(X, y, metric__targets=targets(StandardScaler().fit_transform(X), np.arange(len(y))))
        return final, grid[cv.chosen], cv


def _outcome(model: Pipeline, cv: CrossValidation | None = None) -> dict:
    """Dimension and zero columns of the fitted transform, its optimiser outcome and the cross-validation's."""
    transform = model.named_steps["metric"]
    return {"dimension": int(transform.components_.shape[0]), "zero_columns": int((~transform.nonzero_columns()).sum()),
            "n_iter": int(transform.n_iter_), "converged": bool(transform.converged_),
            "cv_fits": 0 if cv is None else cv.fits, "cv_unconverged": 0 if cv is None else cv.unconverged}  # fmt: skip


def evaluate_methods(X, y, train, test, settings: UciSettings, seed: int) -> list[dict]:
    """Table 0.3/0.4 rows (method, accuracy, dimension, zero_columns) for one split."""
    Xt, yt = X[train], y[train]
    folds = list(StratifiedKFold(settings.cv_folds, shuffle=True, random_state=seed).split(Xt, yt))
    prepared = StandardisedFolds(Xt, folds)  # standardised once for the three cross-validations
    dim = X.shape[1]
    dims = projection_dims(dim, settings.dim_fractions)
    models, chosen, cvs = {}, {}, {}
    for name, grid in (
        ("lmca", [{"c": c, "n_components": d} for d, c in product(dims, settings.c_grid)]),
        ("lmca_od", [{"c": c, "n_components": dim} for c in settings.c_grid]),
    ):
        models[name], chosen[name], cvs[name] = _fit_selected(Xt, yt, prepared, grid, settings, seed, True, accuracy)
    grid = [{"c": chosen["lmca"]["c"], "n_components": d, "lam_per_pair": rel}
            for d, rel in product(dims, settings.lam_per_pair_grid)]  # fmt: skip
    models["rlmca"], _, cvs["rlmca"] = _fit_selected(Xt, yt, prepared, grid, settings, seed, True, accuracy)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for name, diagonal in (("lmnn", False), ("diag_lmnn", True)):
            lmnn = LMNN(k=settings.k, mu=settings.mu, diagonal=diagonal, max_iter=settings.max_iter * 5,
                        zero_tol=settings.zero_tol)  # fmt: skip
            models[name] = _pipeline(lmnn, settings.k).fit(Xt, yt)
    return [
        {
            "method": name,
            "accuracy": accuracy(y[test], models[name].predict(X[test])),
            **_outcome(models[name], cvs.get(name)),
        }  # fmt: skip
        for name in METHODS
    ]


def evaluate_balancing(X, y, train, test, kept, settings: UciSettings, seed: int) -> list[dict]:
    """Table 0.1 rows (balancing, f1, accuracy, dimension) for one split, class ``kept`` against the rest."""
    binary = (y == kept).astype(int)
    Xt, yt = X[train], binary[train]
    prepared = StandardisedFolds(Xt, list(StratifiedKFold(settings.cv_folds, shuffle=True,
                                                          random_state=seed).split(Xt, yt)))  # fmt: skip
    grid = [{"c": c, "n_components": d} for d, c in product(projection_dims(X.shape[1], settings.dim_fractions),
                                                            settings.c_grid)]  # fmt: skip

    rows = []
    for balancing in BALANCING:
        model, _, cv = _fit_selected(Xt, yt, prepared, grid, settings, seed, balancing == "balanced", f1_positive)
        pred = model.predict(X[test])
        rows.append({"balancing": balancing, "f1": f1_positive(binary[test], pred),
                     "accuracy": accuracy(binary[test], pred), **_outcome(model, cv)})  # fmt: skip
    return rows
