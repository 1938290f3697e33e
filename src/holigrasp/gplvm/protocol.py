"""The clustering experiments of thesis §3.l (Tables 0.5, 0.7, 0.8): CGPLVM against GP-LVM and scikit-learn.

For one dataset and one random stratified split:

* **labelled, 30/70**: the parameters of every method are chosen by ``cv_folds``-fold
  cross-validation on the 30 % training part, scored by the AMI of (fold-training labels +
  predicted held-out labels) against the truth over the whole training part, as §3.l.1 does;
  the chosen setting is refitted on the training part;
* **unlabelled, 70/30**: no labels for selection. Baselines and GP-LVM are chosen by the
  Calinski–Harabasz index (CHI), CGPLVM by the AIC of eq. 41 (lowest), each averaged over a
  ``cv_folds``-fold cross-validation of the training part ("we again use five-fold
  cross-validation", §3.l) as the labelled experiment scores its folds: a fold's model is
  fitted on the fold's training rows and the CHI is that of (its training labels + its predicted
  held-out labels) over the whole training part; the AIC is the fold model's own. The folds are
  unstratified (no labels). ``unlabelled_cv_folds: 1`` fits each setting once on the whole
  training part instead (an unlabelled split in a third to a half of the time; README compares
  the two). CHI is computed on the standardised training data, one space for every method and
  setting. The chosen setting is refitted on the whole training part.

Both report the AMI of (training labels + predicted test labels) against the truth on train +
test, the AMI on the training part alone, and the training CHI. The AMI is eq. 61's, normalised
by the larger entropy (:mod:`holigrasp.evaluation.ami`), in the selection as in the scores;
scikit-learn's arithmetic-mean one is kept beside it (``ami_arithmetic``). Latent dimension settings:
``d2`` (PPCA to 2 dimensions for the baselines, q = 2 for the GP-LVMs) and ``d_ge2`` (the
baselines' PPCA dimension cross-validated in ``pca_grid``, 0 = none; q in ``latent_grid``).
Preprocessing (Table 0.5) is cross-validated (none or standardisation) for the baselines and, in
the labelled experiment, for the GP-LVMs too: standardising lifts Wine and hurts Iris
(BENCHMARKS.md, the GP-LVM gap). Without labels the GP-LVMs always standardise: with eq. 38 on
covariances CGPLVM's AIC (the log prior at the kernel's own variance) is not comparable across data
scales; the correlation prior is unit-free, but the rule stays (one preprocessing for both priors, and
the AIC picks β = 1 on every split either way).
Ward, Birch, GMM, MiniBatch k-means and the GP-LVMs get the true number of clusters (the thesis fixes it for the AMI comparison); Affinity Propagation and
Mean Shift find their own. Scikit-learn's Ward has no ``predict``: new points go to the nearest
training-cluster centroid. Mean Shift's bandwidth is ``estimate_bandwidth`` at the given quantile; it runs as
:mod:`holigrasp.evaluation.mean_shift` (scikit-learn's algorithm, its climb compiled), and Affinity
Propagation as :mod:`holigrasp.evaluation.affinity_propagation` (scikit-learn's, its message passing
compiled: the same labels bit for bit).
"""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, fields
from itertools import product

import numpy as np
import pyarrow as pa
from sklearn.base import BaseEstimator, ClusterMixin
from sklearn.cluster import AgglomerativeClustering, Birch, MiniBatchKMeans, estimate_bandwidth
from sklearn.decomposition import PCA
from sklearn.exceptions import ConvergenceWarning
from sklearn.mixture import GaussianMixture
from sklearn.model_selection import KFold, StratifiedKFold
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler

from holigrasp.evaluation.affinity_propagation import CompiledAffinityPropagation
from holigrasp.evaluation.ami import ami, ami_arithmetic
from holigrasp.evaluation.mean_shift import mean_shift, nearest
from holigrasp.gplvm.cgplvm import CGPLVM

METHODS = ("gplvm", "cgplvm", "ap", "ward", "birch", "gmm", "mbkm", "ms")
LATENT = ("d2", "d_ge2")
EXPERIMENTS = ("labelled_30_70", "unlabelled_70_30")
TRAIN_SIZE = {"labelled_30_70": 0.3, "unlabelled_70_30": 0.7}

# the tables of the ``uci_clustering`` stage
RESULTS = pa.schema([("experiment", pa.string()), ("latent", pa.string()), ("dataset", pa.string()),
                     ("split", pa.int32()), ("method", pa.string()), ("ami", pa.float64()),
                     ("ami_arithmetic", pa.float64()), ("ami_train", pa.float64()), ("chi_train", pa.float64()),
                     ("setting", pa.string())])  # fmt: skip
LATENT_POINTS = pa.schema([("dataset", pa.string()), ("kind", pa.string()), ("index", pa.int32()),
                           ("z1", pa.float64()), ("z2", pa.float64()), ("cluster", pa.int32()),
                           ("label", pa.string())])  # fmt: skip


@dataclass(frozen=True)
class ClusteringSettings:
    """Hyper-parameter grids (the ``uci_clustering`` section of params.yaml)."""

    cv_folds: int
    standardise_grid: tuple[bool, ...]
    pca_grid: tuple[int, ...]
    latent_grid: tuple[int, ...]
    inducing_per_cluster: tuple[int, ...]
    beta_grid: tuple[float, ...]
    prior: str  # CGPLVM's ``prior``: eq. 38 on K_MM's covariances or correlations
    ap_damping: tuple[float, ...]
    birch_threshold: tuple[float, ...]
    meanshift_quantile: tuple[float, ...]
    n_restarts: int
    max_iter: int
    unlabelled_cv_folds: int  # folds of the unlabelled experiment's selection (1 = one fit on the training part)

    @classmethod
    def of(cls, params) -> ClusteringSettings:
        """The grids of a ``uci_clustering`` section (:class:`holigrasp.schema.uci_clustering.ClusteringParams`),
        whose fields have these names."""
        values = (getattr(params, field.name) for field in fields(cls))
        return cls(*(tuple(v) if isinstance(v, list) else v for v in values))


class NearestCentroidWard(ClusterMixin, BaseEstimator):
    """Ward agglomerative clustering; ``predict`` sends a point to the nearest training-cluster centroid."""

    def __init__(self, n_clusters=3):
        self.n_clusters = n_clusters

    def fit(self, X, y=None):
        self.labels_ = AgglomerativeClustering(self.n_clusters, linkage="ward").fit_predict(X)
        self.centroids_ = np.stack([X[self.labels_ == c].mean(0) for c in range(self.labels_.max() + 1)])
        return self

    def predict(self, X):
        return ((X[:, None, :] - self.centroids_[None]) ** 2).sum(2).argmin(1)


class QuantileMeanShift(ClusterMixin, BaseEstimator):
    """Mean Shift with the bandwidth estimated at a quantile of the pairwise distances (Table 0.5).

    Flat kernel, bin seeding, every point labelled (:func:`holigrasp.evaluation.mean_shift.mean_shift`:
    scikit-learn's ``MeanShift`` algorithm, all seeds at once); where no bin seed lies near the data
    the points themselves are the seeds.
    """

    def __init__(self, quantile=0.3):
        self.quantile = quantile

    def fit(self, X, y=None):
        bandwidth = max(float(estimate_bandwidth(X, quantile=self.quantile)), 1e-6)
        self.cluster_centers_, self.labels_ = mean_shift(X, bandwidth)
        return self

    def predict(self, X):
        return nearest(np.asarray(X, dtype=np.float64), self.cluster_centers_)


def _clusterer(method: str, setting: dict, k: int, seed: int):
    if method == "ap":
        return CompiledAffinityPropagation(damping=setting["damping"], random_state=seed, max_iter=400)
    if method == "ward":
        return NearestCentroidWard(k)
    if method == "birch":
        return Birch(threshold=setting["threshold"], n_clusters=k)
    if method == "gmm":
        return GaussianMixture(k, covariance_type="full", random_state=seed, reg_covar=1e-5)
    if method == "mbkm":
        return MiniBatchKMeans(k, random_state=seed, n_init=3)
    if method == "ms":
        return QuantileMeanShift(setting["quantile"])
    raise ValueError(f"unknown clustering method {method!r}")


def preprocessing(setting: dict, seed: int) -> list[tuple[str, object]]:
    """The unfitted preprocessing steps of one setting: standardisation, then PPCA (the baselines' ``pca``)."""
    steps: list[tuple[str, object]] = [("scale", StandardScaler())] if setting["standardise"] else []
    if setting.get("pca"):
        steps.append(("pca", PCA(setting["pca"], random_state=seed)))
    return steps


def estimator(method: str, setting: dict, k: int, settings: ClusteringSettings, seed: int):
    """The unfitted clusterer of one setting (a GP-LVM or a scikit-learn method), without preprocessing."""
    if method in ("gplvm", "cgplvm"):
        return CGPLVM(k, n_components=setting["latent"], n_inducing=setting["inducing"], beta=setting["beta"],
                      prior=settings.prior, n_restarts=settings.n_restarts, max_iter=settings.max_iter,
                      random_state=seed)  # fmt: skip
    return _clusterer(method, setting, k, seed)


def build(method: str, setting: dict, k: int, settings: ClusteringSettings, seed: int) -> Pipeline:
    """A pipeline (preprocessing, PPCA, clusterer) or (standardise, GP-LVM) for one setting."""
    return Pipeline([*preprocessing(setting, seed), ("model", estimator(method, setting, k, settings, seed))])


def grid(method: str, latent: str, k: int, dim: int, settings: ClusteringSettings,
         experiment: str = "labelled_30_70") -> list[dict]:  # fmt: skip
    """The settings tried for one method, latent-dimension setting and experiment (Table 0.5 ranges)."""
    if method in ("gplvm", "cgplvm"):
        latents = [2] if latent == "d2" else [q for q in settings.latent_grid if q <= dim]
        betas = [0.0] if method == "gplvm" else list(settings.beta_grid)
        scalings = settings.standardise_grid if experiment == "labelled_30_70" else (True,)  # module docstring
        return [{"latent": q, "inducing": r * k, "beta": b, "standardise": s}
                for q, r, b, s in product(latents, settings.inducing_per_cluster, betas, scalings)]  # fmt: skip
    pcas = [min(2, dim)] if latent == "d2" else sorted({p for p in settings.pca_grid if p < dim})
    extra = {"ap": [{"damping": v} for v in settings.ap_damping],
             "birch": [{"threshold": v} for v in settings.birch_threshold],
             "ms": [{"quantile": v} for v in settings.meanshift_quantile]}.get(method, [{}])  # fmt: skip
    return [{"standardise": s, "pca": p, **e} for s, p, e in product(settings.standardise_grid, pcas, extra)]


def chi(Y_standardised: np.ndarray, labels: np.ndarray) -> float:
    """Calinski–Harabasz index; −∞ when the partition has one cluster or one point per cluster.

    Scikit-learn's ``calinski_harabasz_score`` operation for operation, so the same value bit for bit
    (tests/test_clustering_protocol.py), without its input validation: the unlabelled experiment scores a
    few hundred partitions per split, and the validation took longer than the sums.
    """
    classes, index = np.unique(labels, return_inverse=True)
    n_samples, n_labels = len(Y_standardised), len(classes)
    if not 1 < n_labels < n_samples:
        return -np.inf
    extra, intra = 0.0, 0.0
    mean = np.mean(Y_standardised, axis=0)
    for k in range(n_labels):
        cluster = Y_standardised[index == k]
        mean_k = np.mean(cluster, axis=0)
        extra += cluster.shape[0] * np.sum((mean_k - mean) ** 2)
        intra += np.sum((cluster - mean_k) ** 2)
    return float(1.0 if intra == 0.0 else extra * (n_samples - n_labels) / (intra * (n_labels - 1.0)))


class SplitFits:
    """Fits of one split, memoised: the ``d2`` settings reappear in the ``d_ge2`` grids, and every method and
    setting with the same preprocessing of the same rows shares one fitted preprocessing and one transform of
    each set of rows it predicts. The steps are deterministic, so this gives the labels a pipeline per setting
    gives: the clusterer is fitted on the steps' ``fit_transform`` output and predicts from their ``transform``
    output, as :class:`~sklearn.pipeline.Pipeline` does (PCA's two differ in the last bits)."""

    def __init__(self, k: int, settings: ClusteringSettings, seed: int):
        self.k, self.settings, self.seed = k, settings, seed
        self.models, self.preprocessed, self.transformed = {}, {}, {}

    def _preprocess(self, setting: dict, Y: np.ndarray, part: str) -> tuple[list, np.ndarray]:
        """(fitted preprocessing steps, their ``fit_transform`` of ``Y``) of ``setting``'s preprocessing on ``part``."""
        key = (part, setting["standardise"], setting.get("pca", 0))
        if key not in self.preprocessed:
            steps, Z = [step for _, step in preprocessing(setting, self.seed)], Y
            for step in steps:
                Z = step.fit_transform(Z)  # as Pipeline.fit does, step by step
            self.preprocessed[key] = steps, Z
        return self.preprocessed[key]

    def fit(self, method: str, setting: dict, Y: np.ndarray, part: str):
        """(fitted clusterer, training labels) of ``setting`` on ``Y``, named ``part`` (a fold or the training part)."""
        key = (method, json.dumps(setting, sort_keys=True), part)
        if key not in self.models:
            _, Z = self._preprocess(setting, Y, part)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                warnings.simplefilter("ignore", UserWarning)
                model = estimator(method, setting, self.k, self.settings, self.seed).fit(Z)
            labels = model.labels_ if hasattr(model, "labels_") else self._predict(model, setting, part, Y, "itself")
            self.models[key] = model, labels
        return self.models[key]

    def predict(self, method: str, setting: dict, part: str, Y: np.ndarray, rows: str) -> np.ndarray:
        """Labels of the rows ``Y`` (named ``rows`` within ``part``) by ``setting``'s clusterer fitted on ``part``."""
        model, _ = self.models[(method, json.dumps(setting, sort_keys=True), part)]
        return self._predict(model, setting, part, Y, rows)

    def _predict(self, model, setting: dict, part: str, Y: np.ndarray, rows: str) -> np.ndarray:
        key = (part, setting["standardise"], setting.get("pca", 0), rows)
        if key not in self.transformed:
            Z = Y
            for step in self.preprocessed[key[:3]][0]:
                Z = step.transform(Z)
            self.transformed[key] = Z
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            return model.predict(self.transformed[key])


def select_labelled(method, candidates, fits: SplitFits, Y, y) -> dict:
    """The setting with the best mean cross-validated AMI (first wins ties)."""
    folds = list(StratifiedKFold(fits.settings.cv_folds, shuffle=True, random_state=fits.seed).split(Y, y))
    scores = []
    for setting in candidates:
        fold_scores = []
        for i, (a, b) in enumerate(folds):
            _, labels = fits.fit(method, setting, Y[a], f"fold{i}")
            fold_scores.append(
                ami(np.r_[y[a], y[b]], np.r_[labels, fits.predict(method, setting, f"fold{i}", Y[b], "held-out")])
            )
        scores.append(float(np.mean(fold_scores)))
    return candidates[int(np.argmax(scores))]


def select_unlabelled(method, candidates, fits: SplitFits, Y) -> dict:
    """The setting with the best mean cross-validated CHI (baselines, GP-LVM) or lowest mean AIC (CGPLVM) over
    ``unlabelled_cv_folds`` folds; with one "fold" each setting is fitted once on all of ``Y``. First wins ties."""
    n_folds = fits.settings.unlabelled_cv_folds
    if n_folds == 1:
        folds = [(np.arange(len(Y)), np.arange(0))]
    else:
        folds = list(KFold(n_folds, shuffle=True, random_state=fits.seed).split(Y))
    standardised = StandardScaler().fit_transform(Y)
    scores = []
    for setting in candidates:
        fold_scores = []
        for i, (a, b) in enumerate(folds):
            part = "train" if n_folds == 1 else f"unlabelled-fold{i}"
            model, labels = fits.fit(method, setting, Y[a], part)
            if method == "cgplvm":
                fold_scores.append(-model.aic())
            else:
                guess = np.r_[labels, fits.predict(method, setting, part, Y[b], "held-out")] if len(b) else labels
                fold_scores.append(chi(standardised[np.r_[a, b]], guess))
        scores.append(float(np.mean(fold_scores)))
    return candidates[int(np.argmax(scores))]


def evaluate_split(experiment, Y, y, train, test, settings: ClusteringSettings, seed: int) -> list[dict]:
    """Rows (latent, method, ami, ami_train, chi_train, setting) for one split of one experiment."""
    k = len(np.unique(y))
    dim = Y.shape[1]
    Yt, yt = Y[train], y[train]
    standardised = StandardScaler().fit_transform(Yt)
    fits = SplitFits(k, settings, seed)
    rows = []
    for latent, method in product(LATENT, METHODS):
        candidates = grid(method, latent, k, dim, settings, experiment)
        if experiment == "labelled_30_70":
            setting = select_labelled(method, candidates, fits, Yt, yt)
        else:
            setting = select_unlabelled(method, candidates, fits, Yt)
        _, labels = fits.fit(method, setting, Yt, "train")
        truth, predicted = np.r_[yt, y[test]], np.r_[labels, fits.predict(method, setting, "train", Y[test], "test")]
        rows.append({
            "latent": latent, "method": method,
            "ami": ami(truth, predicted), "ami_arithmetic": ami_arithmetic(truth, predicted),
            "ami_train": ami(yt, labels),
            "chi_train": chi(standardised, labels),
            "setting": json.dumps(setting, sort_keys=True),
        })  # fmt: skip
    return rows


def _table(rows: str) -> dict:
    """Parse ``method: d2 iris wine vowel balance | d_ge2 iris wine vowel balance`` lines (AMI on train + test)."""
    out = {latent: {d: {} for d in ("iris", "wine", "vowel", "balance")} for latent in LATENT}
    for line in rows.strip().splitlines():
        method, values = line.split(":")
        for latent, part in zip(LATENT, values.split("|"), strict=True):
            for dataset, value in zip(("iris", "wine", "vowel", "balance"), part.split(), strict=True):
                out[latent][dataset][method.strip()] = float(value)
    return out


# Thesis Tables 0.7 (labelled, 30/70) and 0.8 (unlabelled, 70/30): mean AMI on train + test over 10 splits,
# for the four datasets available offline.
THESIS_AMI = {
    "labelled_30_70": _table("""
        gplvm: 0.75 0.79 0.39 0.21 | 0.75 0.77 0.39 0.22
        cgplvm: 0.77 0.83 0.43 0.25 | 0.74 0.82 0.37 0.22
        ap: 0.66 0.60 0.41 0.12 | 0.66 0.54 0.42 0.12
        ward: 0.76 0.75 0.40 0.14 | 0.76 0.78 0.43 0.14
        birch: 0.71 0.78 0.39 0.18 | 0.74 0.72 0.42 0.18
        gmm: 0.74 0.75 0.39 0.15 | 0.80 0.77 0.41 0.23
        mbkm: 0.75 0.82 0.42 0.20 | 0.81 0.84 0.44 0.28
        ms: 0.62 0.74 0.36 0.12 | 0.65 0.74 0.35 0.20
    """),
    "unlabelled_70_30": _table("""
        gplvm: 0.68 0.55 0.33 0.12 | 0.68 0.28 0.31 0.12
        cgplvm: 0.67 0.84 0.37 0.15 | 0.66 0.84 0.38 0.15
        ap: 0.61 0.49 0.39 0.11 | 0.61 0.49 0.43 0.11
        ward: 0.76 0.78 0.41 0.13 | 0.76 0.78 0.42 0.13
        birch: 0.73 0.85 0.39 0.14 | 0.73 0.80 0.43 0.14
        gmm: 0.88 0.83 0.40 0.15 | 0.88 0.87 0.43 0.15
        mbkm: 0.75 0.87 0.42 0.20 | 0.75 0.88 0.44 0.20
        ms: 0.66 0.79 0.32 0.12 | 0.66 0.81 0.32 0.12
    """),
}
