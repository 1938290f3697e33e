"""The evaluation protocol of thesis §4.f.2, reusable for affordances now and tasks later.

For one binary labelling y of the captures:

* splits: ``n_splits`` stratified 70/30 train/test splits, either at random over the samples
  (the thesis) or holding out whole groups: object instances (every view of a test instance is
  unseen in training; views of one instance on both sides flatter every method) or, for grasps,
  whole object categories (TaskGrasp's held-out-class split). Grouped splits stratify the
  groups by whether most of their samples are positive (unstratified when either kind has fewer
  than two groups);
* within each training part: standardise; cross-validate ``cv_folds``-fold (grouped by
  instance in the held-out mode) over the grid of c and λ for RLMCA, and over the PCA
  dimension (0 = none) for the kNN and linear-SVM baselines; F1 of the pooled out-of-fold
  predictions picks the parameters;
* the initialisation protocol of §3.d.1: every cross-validation fit starts from its own random
  transform (one draw per setting and fold, :func:`start_seed`), and the final fit on the whole
  training part starts from the single cross-validation transform whose fold scored best (over
  all folds and parameters), so the random starts compete;
* λ per weighted target pair (:func:`pair_scale`): the data terms of eq. 42 sum over the
  k Σ_i w_i weighted target pairs, so a fold's fit and the final fit on the whole training part
  (1 / (1 − 1/folds) times more pairs) weigh the column penalty alike — the rule of the UCI
  protocol as well;
* every RLMCA fit's convergence is kept: the rows count the cross-validation fits and how many
  stopped at ``max_iter_cv`` before the tolerance, and whether the final fit converged;
* scores on the test part: F1 of the positive class and accuracy; a uniform random classifier
  (the thesis's "Random" column of Table 0.11) as a floor where asked for.

:func:`split_jobs` and :func:`evaluate_split` run the whole protocol for one label, so the
``affordances`` and ``tasks`` stages share it; :func:`summary` makes their headline metrics.

A cross-validation fold whose training part has fewer than k + 1 members of a class cannot
train RLMCA and is left out of that parameter's pooled score; the choice is recorded.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from itertools import product

import numpy as np
import pandas as pd
from sklearn.decomposition import PCA
from sklearn.dummy import DummyClassifier
from sklearn.exceptions import ConvergenceWarning
from sklearn.model_selection import ShuffleSplit, StratifiedGroupKFold, StratifiedKFold, StratifiedShuffleSplit
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler

from holigrasp.evaluation.knn import KNearestClassifier
from holigrasp.evaluation.linear_svm import SquaredHingeSVC
from holigrasp.metric.rlmca import RLMCA, target_neighbours
from holigrasp.seeding import rng_for

GROUPED_MODES = ("instance", "category")


@dataclass(frozen=True)
class ProtocolSettings:
    """Hyper-parameters of the protocol (the ``affordances`` section of params.yaml)."""

    k: int
    n_components: int
    c_grid: tuple[float, ...]
    lam_per_pair_grid: tuple[float, ...]
    cv_folds: int
    max_iter: int
    max_iter_cv: int
    tol: float
    pca_grid: tuple[int, ...]
    svm_c: float


def settings_from(params) -> ProtocolSettings:
    """The protocol's hyper-parameters from a stage's params section (``affordances`` or ``tasks``)."""
    return ProtocolSettings(params.k, params.n_components, tuple(params.c_grid), tuple(params.lam_per_pair_grid),
                            params.cv_folds, params.max_iter, params.max_iter_cv, params.tol, tuple(params.pca_grid),
                            params.svm_c)  # fmt: skip


def splits(y: np.ndarray, groups: np.ndarray, mode: str, n_splits: int, test_size: float, seed: int):
    """``n_splits`` (train, test) index pairs, stratified.

    ``mode`` is ``random`` (over the samples) or one of :data:`GROUPED_MODES` (whole ``groups``
    held out: pass object ids for ``instance``, categories for ``category``).
    """
    if mode == "random":
        sss = StratifiedShuffleSplit(n_splits=n_splits, test_size=test_size, random_state=seed)
        return [(np.sort(a), np.sort(b)) for a, b in sss.split(np.zeros(len(y)), y)]
    if mode not in GROUPED_MODES:
        raise ValueError(f"split mode {mode!r} is not one of random, {', '.join(GROUPED_MODES)}")
    names, inverse = np.unique(groups, return_inverse=True)
    group_label = np.array([int(y[inverse == g].mean() >= 0.5) for g in range(len(names))])  # mostly positive
    if np.bincount(group_label, minlength=2).min() >= 2:
        sss = StratifiedShuffleSplit(n_splits=n_splits, test_size=test_size, random_state=seed)
    else:  # one kind of group is too rare to stratify on
        sss = ShuffleSplit(n_splits=n_splits, test_size=test_size, random_state=seed)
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


def _counts(y_true, y_pred) -> tuple[int, int, int]:
    """(true positives, false positives, false negatives) of 0/1 labels, positive = 1."""
    truth, guess = np.asarray(y_true) == 1, np.asarray(y_pred) == 1
    return int((truth & guess).sum()), int((~truth & guess).sum()), int((truth & ~guess).sum())


def f1_positive(y_true, y_pred) -> float:
    """F1 of the positive class, 0 when nothing is positive: 2 tp / (2 tp + fp + fn), scikit-learn's
    ``f1_score(..., zero_division=0)`` to the last bit (the same integers, one division), without its validation."""
    tp, fp, fn = _counts(y_true, y_pred)
    return 2 * tp / (2 * tp + fp + fn) if tp + fp + fn else 0.0


def accuracy(y_true, y_pred) -> float:
    """Share of equal labels: scikit-learn's ``accuracy_score`` to the last bit, without its validation."""
    return float(np.mean(np.asarray(y_true) == np.asarray(y_pred)))


def _scores(y_true, y_pred) -> dict[str, float]:
    return {"f1": f1_positive(y_true, y_pred), "accuracy": accuracy(y_true, y_pred)}


def pair_scale(y: np.ndarray, k: int) -> float:
    """``k Σ_i w_i`` with the class-balanced w_i = N / N_{y_i} of eq. 13: k times N times the number of classes.

    The weighted number of target pairs in eq. 42's data terms; λ = (λ per pair) × this scale.
    """
    _, counts = np.unique(y, return_counts=True)
    return float(k * len(y) * len(counts))


def start_seed(seed: int, setting: int, fold: int) -> int:
    """The random start of the cross-validation fit of grid setting ``setting`` on fold ``fold``."""
    return int(rng_for(seed, "cv-start", str(setting), str(fold)).integers(2**31))


def _rlmca(settings: ProtocolSettings, c: float, lam_per_pair: float, y: np.ndarray, init, max_iter: int,
           seed: int) -> Pipeline:  # fmt: skip
    """Standardise, RLMCA (λ = ``lam_per_pair`` × :func:`pair_scale` of the labels ``y`` it is fitted on), kNN."""
    model = RLMCA(n_components=settings.n_components, k=settings.k, c=c, lam=lam_per_pair * pair_scale(y, settings.k),
                  init=init, max_iter=max_iter, tol=settings.tol, random_state=seed)  # fmt: skip
    return Pipeline([("scale", StandardScaler()), ("rlmca", model), ("knn", KNearestClassifier(settings.k))])


def _trainable(y: np.ndarray, k: int) -> bool:
    return len(np.unique(y)) == 2 and np.bincount(y.astype(int)).min() >= k + 1


class StandardisedFolds:
    """The cross-validation folds of one training part, each fold's rows standardised once and shared.

    Fold f's training rows standardised on themselves, its test rows by the same scaler — what
    every pipeline that starts with a ``StandardScaler`` computes when fitted on the fold — and, on
    demand, both projected on the fold's leading principal components (the baselines' PCA grid).
    Every setting of RLMCA's grid and both baselines of a split read the same arrays instead of
    each refitting the scaler and the PCA: the same numbers, computed once.
    """

    def __init__(self, X: np.ndarray, folds: list[tuple[np.ndarray, np.ndarray]]):
        self.X, self.folds = X, folds
        self._scaled: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._projected: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}

    def scaled(self, f: int) -> tuple[np.ndarray, np.ndarray]:
        """(training rows, test rows) of fold ``f``, standardised by the training rows' scaler."""
        if f not in self._scaled:
            a, b = self.folds[f]
            scaler = StandardScaler().fit(self.X[a])
            self._scaled[f] = (scaler.transform(self.X[a]), scaler.transform(self.X[b]))
        return self._scaled[f]

    def projected(self, f: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`scaled` of fold ``f`` projected on the ``dim`` leading components of its training rows' PCA."""
        if (f, dim) not in self._projected:
            A, B = self.scaled(f)
            pca = PCA(n_components=dim, svd_solver="covariance_eigh").fit(A)
            self._projected[(f, dim)] = (pca.transform(A), pca.transform(B))
        return self._projected[(f, dim)]


@dataclass(frozen=True)
class CrossValidation:
    """What :func:`cross_validate_transform` found: the chosen setting and the start of the final fit."""

    chosen: int  # index of the chosen setting in the grid
    score: float  # its pooled out-of-fold score
    init: np.ndarray | str  # the best fold's components_, or "random" when no fold could be trained
    fits: int  # fold models fitted
    unconverged: int  # of those, the ones whose optimiser stopped at its iteration cap (``converged_`` False)


def cross_validate_transform(make, grid: list[dict], X, y, folds, score, trainable, targets=None, prepared=None,
                             seed: int = 0) -> CrossValidation:  # fmt: skip
    """Pick a metric-learning setting by pooled out-of-fold ``score``; keep the best fold's transform.

    ``make(setting, y, random_state)`` builds a pipeline, to be fit on labels ``y`` from the random
    start ``random_state`` (:func:`start_seed` of ``seed``, the setting and the fold), that starts with a
    ``StandardScaler``, whose second-to-last step has ``components_`` (the transform) and whose
    last step classifies; each fold is standardised once (``prepared``, a :class:`StandardisedFolds`
    of ``X`` and ``folds``, made here if not given) and the rest of every setting's pipeline is fit
    on it, which is what fitting the whole pipeline computes. Folds whose training part is not
    ``trainable(y)`` are skipped. ``targets(A, rows)``, optional, gives the target neighbours of a
    fold's standardised training rows ``A`` (``X[rows]`` standardised), computed once per fold and
    passed to every setting's fit (they do not depend on the setting). Ties go to the earlier
    setting in ``grid``. The returned init is the ``components_`` of the single fold model that
    scored best among the settings with the chosen setting's ``n_components`` (the initialisation
    protocol of §3.d.1; ties to the earlier setting, then the earlier fold).
    """
    prepared = StandardisedFolds(X, folds) if prepared is None else prepared
    if prepared.folds is not folds or prepared.X.shape != np.shape(X):
        raise ValueError("cross_validate_transform: prepared must standardise these folds of an X of this shape")
    best_fold = {}  # n_components -> (fold score, (setting, fold) order, components)
    fits = unconverged = 0
    truth = [[] for _ in grid]
    pred = [[] for _ in grid]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for f, (a, b) in enumerate(folds):
            if not trainable(y[a]):
                continue
            A, B = prepared.scaled(f)
            shared = None if targets is None else targets(A, a)
            for s, setting in enumerate(grid):
                model = make(setting, y[a], start_seed(seed, s, f))
                if not isinstance(model[0], StandardScaler):
                    raise TypeError(f"cross_validate_transform: the pipeline must start with a StandardScaler: {model}")
                rest = model[1:]  # the same step objects: fitting it fits the model's transform
                rest.fit(A, y[a], **({} if shared is None else {f"{rest.steps[-2][0]}__targets": shared}))
                fits += 1
                unconverged += not getattr(model[-2], "converged_", True)
                p = rest.predict(B)
                truth[s].append(y[b])
                pred[s].append(p)
                fold_score = score(y[b], p)
                dim = setting.get("n_components")
                held = best_fold.get(dim)
                if held is None or fold_score > held[0] or (fold_score == held[0] and (s, f) < held[1]):
                    best_fold[dim] = (fold_score, (s, f), model[-2].components_)
    pooled = [score(np.concatenate(t), np.concatenate(p)) if t else -1.0 for t, p in zip(truth, pred, strict=True)]
    chosen = int(np.argmax(pooled))  # first maximum: the earlier setting wins ties
    init = best_fold.get(grid[chosen].get("n_components"), (None, None, "random"))[2]
    return CrossValidation(chosen, float(pooled[chosen]), init, fits, unconverged)


def fold_targets(y, k: int, groups=None):
    """``(A, rows) -> (len(rows), k)`` target neighbours of ``A``, the rows standardised, as RLMCA's fit would find
    them (the pipelines standardise first)."""
    return lambda A, rows: target_neighbours(A, y[rows], k, None if groups is None else groups[rows])


def evaluate_rlmca(X, y, train, test, groups, settings: ProtocolSettings, grouped: bool, seed: int,
                   target_groups=None, prepared: StandardisedFolds | None = None) -> dict:  # fmt: skip
    """Cross-validate c and λ, fit from the best fold's transform, score on the test part.

    ``target_groups`` (all samples' objects), optional: RLMCA takes its target neighbours from
    other objects (:meth:`holigrasp.metric.rlmca.RLMCA.fit`). ``prepared``, optional: the
    training part's folds already standardised (:func:`evaluate_split` shares them with the baselines).
    """
    Xt, yt, gt = X[train], y[train], groups[train]
    if not _trainable(yt, settings.k):
        counts = np.bincount(yt.astype(int), minlength=2).tolist()
        raise ValueError(f"the training part has {counts[1]} positives and {counts[0]} negatives; "
                         f"RLMCA with k={settings.k} needs at least {settings.k + 1} of each")  # fmt: skip
    prepared = StandardisedFolds(Xt, _folds(yt, gt, settings.cv_folds, seed, grouped)) if prepared is None else prepared
    grid = [{"c": c, "lam_per_pair": lam} for c, lam in product(settings.c_grid, settings.lam_per_pair_grid)]
    targets = fold_targets(yt, settings.k, None if target_groups is None else target_groups[train])
    cv = cross_validate_transform(
        lambda s, labels, start: _rlmca(settings, s["c"], s["lam_per_pair"], labels, "random", settings.max_iter_cv,
                                        start),
        grid, Xt, yt, prepared.folds, f1_positive, lambda labels: _trainable(labels, settings.k), targets, prepared,
        seed,
    )  # fmt: skip
    best = grid[cv.chosen]
    with warnings.catch_warnings():  # convergence is recorded in the row instead
        warnings.simplefilter("ignore", ConvergenceWarning)
        final = _rlmca(settings, best["c"], best["lam_per_pair"], yt, cv.init, settings.max_iter, seed)
        final.fit(Xt, yt, rlmca__targets=targets(StandardScaler().fit_transform(Xt), np.arange(len(yt))))
    rlmca = final.named_steps["rlmca"]
    return {
        **_scores(y[test], final.predict(X[test])),
        "c": best["c"], "lam_per_pair": best["lam_per_pair"], "cv_f1": cv.score,
        "nonzero_share": float(rlmca.nonzero_columns().mean()),
        "cv_fits": cv.fits, "cv_unconverged": cv.unconverged, "n_iter": rlmca.n_iter_, "converged": rlmca.converged_,
        "components": rlmca.components_,
    }  # fmt: skip


def _classifier(kind: str, settings: ProtocolSettings):
    if kind == "knn":
        return KNearestClassifier(settings.k)
    return SquaredHingeSVC(C=settings.svm_c)  # LinearSVC's objective, solved by Newton's method


def evaluate_baseline(X, y, train, test, groups, kind: str, settings: ProtocolSettings, grouped: bool, seed: int,
                      prepared: StandardisedFolds | None = None) -> dict:  # fmt: skip
    """kNN (k as RLMCA) or linear SVM with the PCA dimension (0 = none) chosen by cross-validation.

    Per fold one PCA (eigendecomposition of the covariance) with the largest dimension of the grid is fitted and every
    smaller dimension takes its leading components, which equals fitting each dimension alone. ``prepared``,
    optional: the training part's folds already standardised and projected, shared by the methods of a split.
    """
    Xt, yt, gt = X[train], y[train], groups[train]
    prepared = StandardisedFolds(Xt, _folds(yt, gt, settings.cv_folds, seed, grouped)) if prepared is None else prepared
    folds = prepared.folds
    max_dim = min(X.shape[1], 20)
    dims = [d for d in settings.pca_grid if d <= max_dim and all(d <= len(a) for a, _ in folds)]
    truth, pred = [], {dim: [] for dim in dims}
    for f, (a, b) in enumerate(folds):
        if len(np.unique(yt[a])) < 2:
            continue
        A, B = prepared.scaled(f)
        if max(dims) > 0:
            PA, PB = prepared.projected(f, max(dims))
        truth.append(yt[b])
        for dim in dims:
            train_part, test_part = (A, B) if dim == 0 else (PA[:, :dim], PB[:, :dim])
            pred[dim].append(_classifier(kind, settings).fit(train_part, yt[a]).predict(test_part))
    pooled = {dim: f1_positive(np.concatenate(truth), np.concatenate(pred[dim])) if truth else -1.0
              for dim in dims}  # fmt: skip
    best = max(dims, key=lambda d: (pooled[d], -d))
    steps = [("scale", StandardScaler())] + (
        [("pca", PCA(n_components=best, svd_solver="covariance_eigh"))] if best else []
    )
    model = Pipeline([*steps, ("clf", _classifier(kind, settings))]).fit(Xt, yt)
    return {**_scores(y[test], model.predict(X[test])), "pca_dim": int(best), "cv_f1": float(pooled[best])}


def evaluate_random(y, train, test, seed: int) -> dict:
    """A classifier that says yes or no with equal probability, whatever the input (thesis Table 0.11)."""
    model = DummyClassifier(strategy="uniform", random_state=seed).fit(np.zeros((len(train), 1)), y[train])
    return _scores(y[test], model.predict(np.zeros((len(test), 1))))


@dataclass(frozen=True)
class SplitJob:
    """One (label, split mode, split) of the protocol; ``methods`` among knn, rlmca, svm, random."""

    X: np.ndarray
    y: np.ndarray
    groups: np.ndarray
    label: str
    mode: str
    index: int
    train: np.ndarray
    test: np.ndarray
    settings: ProtocolSettings
    seed: int
    methods: tuple[str, ...]
    target_groups: np.ndarray | None = None


def split_jobs(stage: str, label: str, X, y, groups_by_mode: dict[str, np.ndarray], n_splits: dict[str, int],
               test_size: float, base_seed: int, settings: ProtocolSettings, methods: tuple[str, ...],
               target_groups: np.ndarray | None = None) -> list[SplitJob]:  # fmt: skip
    """The jobs of one label: ``n_splits[mode]`` per mode in ``groups_by_mode`` (mode → the groups it holds out).

    Split seeds come from ``(base_seed, "splits", label, mode)``, fit seeds from
    ``(base_seed, stage, label, mode, split)``. ``target_groups``: see :func:`evaluate_rlmca`.
    """
    jobs = []
    for mode, groups in groups_by_mode.items():
        seed = int(rng_for(base_seed, "splits", label, mode).integers(2**31))
        for index, (train, test) in enumerate(splits(y, groups, mode, n_splits[mode], test_size, seed)):
            fit_seed = int(rng_for(base_seed, stage, label, mode, str(index)).integers(2**31))
            jobs.append(SplitJob(X, y, groups, label, mode, index, train, test, settings, fit_seed, methods,
                                 target_groups))  # fmt: skip
    return jobs


def evaluate_split(job: SplitJob) -> tuple[list[dict], np.ndarray]:
    """Every method of ``job`` on its split: result rows (``label``, ``mode``, ``split``, ``method``, scores,
    chosen parameters) and RLMCA's learned L. ValueError if RLMCA cannot be trained on the split."""
    grouped = job.mode in GROUPED_MODES
    Xt, yt, gt = job.X[job.train], job.y[job.train], job.groups[job.train]
    prepared = StandardisedFolds(Xt, _folds(yt, gt, job.settings.cv_folds, job.seed, grouped))  # shared by the methods
    base = {"label": job.label, "mode": job.mode, "split": job.index, "positives": int(job.y.sum()),
            "negatives": int(len(job.y) - job.y.sum())}  # fmt: skip
    rlmca = evaluate_rlmca(job.X, job.y, job.train, job.test, job.groups, job.settings, grouped, job.seed,
                           job.target_groups, prepared)  # fmt: skip
    components = rlmca.pop("components")
    rows = []
    for method in job.methods:
        if method == "rlmca":
            scores = rlmca
        elif method == "random":
            scores = evaluate_random(job.y, job.train, job.test, job.seed)
        else:
            scores = evaluate_baseline(job.X, job.y, job.train, job.test, job.groups, method, job.settings, grouped,
                                       job.seed, prepared)  # fmt: skip
        rows.append({**base, "method": method, **scores})
    return rows, components


def paired_margin(results: pd.DataFrame, label_column: str, baseline: str) -> tuple[float, float]:
    """RLMCA's F1 minus ``baseline``'s split by split: (mean, standard error) over the splits of one mode.

    Per split the difference is averaged over the labels first: the splits are the independent draws, while the
    labels of one split share its test objects. The standard error is NaN with a single split.
    """
    f1 = results.pivot_table(index=[label_column, "split"], columns="method", values="f1")
    by_split = (f1["rlmca"] - f1[baseline]).groupby(level="split").mean()
    se = by_split.std(ddof=1) / np.sqrt(len(by_split)) if len(by_split) > 1 else np.nan
    return float(by_split.mean()), float(se)


def summary(results: pd.DataFrame, methods: tuple[str, ...], label_column: str) -> dict:
    """Mean F1 and accuracy per method over labels and splits, per mode (the random mode also at the top level);
    per mode also RLMCA's F1 minus each baseline's, split by split (:func:`paired_margin`)."""

    def per_method(frame):
        out = {}
        for method in methods:
            part = frame[frame.method == method]
            out[method] = {"f1": round(float(part.f1.mean()), 6), "accuracy": round(float(part.accuracy.mean()), 6)}
        rlmca = frame[frame.method == "rlmca"]
        out["rlmca"]["nonzero_share"] = round(float(rlmca.nonzero_share.mean()), 6)
        out["rlmca"]["unconverged_final"] = int((~rlmca.converged.astype(bool)).sum())  # of len(rlmca) final fits
        out["rlmca"]["unconverged_cv"] = int(rlmca.cv_unconverged.sum())  # stopped at max_iter_cv
        out["rlmca"]["cv_fits"] = int(rlmca.cv_fits.sum())
        for baseline in (m for m in ("knn", "svm") if m in methods):
            mean, se = paired_margin(frame, label_column, baseline)
            out["rlmca"][f"minus_{baseline}"] = {"f1": round(mean, 6), "se": None if np.isnan(se) else round(se, 6)}
        return out

    modes = {mode: per_method(frame) for mode, frame in results.groupby("mode", sort=True)}
    top = modes.get("random", next(iter(modes.values())))
    return {
        **top,
        "by_mode": modes,
        f"{label_column}s": int(results[label_column].nunique()),
        "splits": int(results.split.nunique()),
    }
