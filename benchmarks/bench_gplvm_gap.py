"""Why the GP-LVM family is below the thesis: one hypothesis at a time on the labelled 30/70 splits (issue 11).

The ``uci_clustering`` stage's own splits (10 stratified 30/70 splits of Iris and Wine, the stage's
seeds), latent dimension 2. Every row fits one fixed setting on each training part (no
cross-validation, so a row differs from the stage's only in what it names) and scores the AMI of
eq. 61 on the training labels plus the predicted test labels, as Table 0.7 does. The first row is
the CGPLVM setting the stage chose most often before these measurements (since then it fits one
inducing point per cluster, cross-validates standardisation and puts eq. 38 on correlations with β
up to 100); each row below changes one
thing: the prior strength β, the inducing points per cluster, the merge linkage, the start (PCA or random), the restarts, the
standardisation, the latent dimension, the latent prior p(X) (eq. 36: none, or N(0, α⁻¹ I)), the kernel's
starting noise and lengthscale, the inducing inputs' start (a random subset or k-means centres), the
L-BFGS cap, eq. 38 on correlations instead of covariances, which restart is kept (the best objective, or the
lowest AIC of eq. 41, which the thesis uses to choose between models), the kernel (the ARD RBF, or with a bias and an ARD linear term added, as
Lawrence's FGPLVM and GPy build theirs, or the isotropic RBF with one lengthscale, GPy's default), and how a model's clusters are read out — through the
inducing points (ours), by k-means or by a full-covariance GMM (the baselines' GMM) on the latent
points (as a GPy user would, and as the thesis's plain GP-LVM column may have been read), or for the
test points by their nearest training point's cluster in data space (no latent positions for them). MB k-means on the same standardised data is the
reference the thesis's numbers agree with. Quality, not speed: one run, the time of each row beside it.
The last three rows are the stage's own CGPLVM (its grid, seeds and fits) read three ways: chosen as the
stage chooses, by cross-validated AMI; by the lowest AIC instead; and each split's best setting by its own
test score, an oracle that says how much of the gap any selection rule could close on this grid.
The fits follow the machine's numerical kernels: run on the AMD AVX2 machine (2026-12-23) the cells of
the rows measured before on the AVX-512 one moved by up to 0.02 (latent prior α = 1: Iris 0.553 → 0.572).
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np
from sklearn.cluster import KMeans, MiniBatchKMeans
from sklearn.mixture import GaussianMixture
from sklearn.model_selection import StratifiedShuffleSplit
from sklearn.preprocessing import StandardScaler

from holigrasp.datasets.uci import load
from holigrasp.evaluation.ami import ami
from holigrasp.gplvm.cgplvm import CGPLVM
from holigrasp.gplvm.protocol import THESIS_AMI, TRAIN_SIZE, ClusteringSettings, SplitFits, grid, select_labelled
from holigrasp.params import load_params
from holigrasp.seeding import rng_for

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENT = "labelled_30_70"
BASE = {"beta": 1.0, "inducing": 2, "linkage": "complete", "init": "pca", "n_restarts": 2, "standardise": True,
        "latent": 2, "readout": "inducing", "latent_precision": 0.0, "init_noise": 0.1, "init_lengthscale": 1.0, "kernel": "rbf",
        "ard": True, "init_inducing": "random", "max_iter": 300, "prior": "covariance", "restart_by": None}  # fmt: skip
# the best fixed setting measured (Iris 0.708): the later rows change one thing from it
BEST = {"inducing": 1, "standardise": False, "prior": "correlation", "beta": 100.0}
VARIANTS = [
    ("CGPLVM as the stage fitted it before (β = 1, 2 inducing points per cluster, standardised)", {}),
    ("plain GP-LVM (β = 0), read out through the inducing points (the stage's GP-LVM)", {"beta": 0.0}),
    ("plain GP-LVM (β = 0), k-means on the latent points", {"beta": 0.0, "readout": "kmeans"}),
    ("CGPLVM, k-means on the latent points", {"readout": "kmeans"}),
    ("plain GP-LVM (β = 0), a full-covariance GMM on the latent points", {"beta": 0.0, "readout": "gmm"}),
    ("1 inducing point per cluster, a full-covariance GMM on the latent points", {"inducing": 1, "readout": "gmm"}),
    (
        "1 inducing point per cluster, a full-covariance GMM on the latent points, not standardised",
        {"inducing": 1, "readout": "gmm", "standardise": False},
    ),
    ("β = 0.1", {"beta": 0.1}),
    ("β = 10", {"beta": 10.0}),
    ("β = 100", {"beta": 100.0}),
    ("1 inducing point per cluster", {"inducing": 1}),
    ("4 inducing points per cluster", {"inducing": 4}),
    ("8 inducing points per cluster", {"inducing": 8}),
    ("single linkage (the thesis's literal merge rule)", {"linkage": "single"}),
    ("average linkage", {"linkage": "average"}),
    ("random start instead of PCA", {"init": "random"}),
    ("1 restart", {"n_restarts": 1}),
    ("5 restarts", {"n_restarts": 5}),
    ("not standardised", {"standardise": False}),
    ("1 inducing point per cluster, not standardised", {"inducing": 1, "standardise": False}),
    (
        "plain GP-LVM, 1 inducing point per cluster, not standardised",
        {"beta": 0.0, "inducing": 1, "standardise": False},
    ),
    ("latent dimension 3", {"latent": 3}),
    ("latent prior p(X) = N(0, I) (α = 1)", {"latent_precision": 1.0}),
    ("latent prior N(0, I), 1 inducing point per cluster", {"latent_precision": 1.0, "inducing": 1}),
    ("latent prior N(0, 0.1 I) (α = 10)", {"latent_precision": 10.0}),
    ("noise starts at σ² = s² (GPy's start on standardised data)", {"init_noise": 1.0}),
    ("noise starts at σ² = s², 1 inducing point per cluster", {"init_noise": 1.0, "inducing": 1}),
    ("noise starts at σ² = 0.01 s²", {"init_noise": 0.01}),
    ("lengthscale starts at ℓ = 0.3", {"init_lengthscale": 0.3}),
    ("lengthscale starts at ℓ = 3", {"init_lengthscale": 3.0}),
    ("kernel RBF + bias", {"kernel": "rbf+bias"}),
    ("kernel RBF + bias, 1 inducing point per cluster", {"kernel": "rbf+bias", "inducing": 1}),
    ("kernel RBF + ARD linear + bias", {"kernel": "rbf+linear+bias"}),
    ("kernel RBF + ARD linear + bias, 1 inducing point per cluster", {"kernel": "rbf+linear+bias", "inducing": 1}),
    ("isotropic RBF (one lengthscale, GPy's RBF default)", {"ard": False}),
    ("isotropic RBF, 1 inducing point per cluster", {"ard": False, "inducing": 1}),
    (
        "isotropic RBF, 1 inducing point per cluster, not standardised",
        {"ard": False, "inducing": 1, "standardise": False},
    ),
    (
        "1 inducing point per cluster, Z started at the k-means centres of the latent start",
        {"inducing": 1, "init_inducing": "kmeans"},
    ),
    (
        "1 inducing point per cluster, not standardised, Z started at k-means centres",
        {"inducing": 1, "standardise": False, "init_inducing": "kmeans"},
    ),
    ("1 inducing point per cluster, L-BFGS up to 3000 iterations (300 before)", {"inducing": 1, "max_iter": 3000}),
    (
        "1 inducing point per cluster, not standardised, L-BFGS up to 3000 iterations",
        {"inducing": 1, "standardise": False, "max_iter": 3000},
    ),
    (
        "plain GP-LVM, 1 inducing point per cluster, not standardised, test points by their nearest training point",
        {"beta": 0.0, "inducing": 1, "standardise": False, "readout": "nearest"},
    ),
    ("1 inducing point per cluster, eq. 38 on correlations (β = 1)", {"inducing": 1, "prior": "correlation"}),
    (
        "1 inducing point per cluster, eq. 38 on correlations, β = 100",
        {"inducing": 1, "prior": "correlation", "beta": 100.0},
    ),
    (
        "1 inducing point per cluster, not standardised, eq. 38 on correlations (β = 1)",
        {"inducing": 1, "standardise": False, "prior": "correlation"},
    ),
    (
        "1 inducing point per cluster, not standardised, eq. 38 on correlations, β = 100",
        {"inducing": 1, "standardise": False, "prior": "correlation", "beta": 100.0},
    ),
    (
        "2 inducing points per cluster, not standardised, eq. 38 on correlations (β = 1)",
        {"inducing": 2, "standardise": False, "prior": "correlation"},
    ),
    ("1 inducing point per cluster, not standardised, eq. 38 on correlations, β = 1000", {**BEST, "beta": 1000.0}),
    (
        "1 inducing point per cluster, not standardised, eq. 38 on correlations, β = 100, latent prior N(0, I)",
        {**BEST, "latent_precision": 1.0},
    ),
    (
        "1 inducing point per cluster, not standardised, eq. 38 on correlations, β = 100, Z started at k-means centres",
        {**BEST, "init_inducing": "kmeans"},
    ),
    (
        "1 inducing point per cluster, not standardised, eq. 38 on correlations, β = 100, the best objective of 5 "
        "independent single-restart fits",
        {**BEST, "n_restarts": 5, "restart_by": "objective"},
    ),
    (
        "the same 5 fits, the one with the lowest AIC (eq. 41: the best clustering prior) kept instead",
        {**BEST, "n_restarts": 5, "restart_by": "aic"},
    ),
]


def score(setting: dict, Y, y, train, test, seed: int) -> tuple[float, int]:
    """(AMI of eq. 61 on train + test, clusters found) of one setting on one split."""
    k = len(np.unique(y))
    scaler = StandardScaler().fit(Y[train]) if setting["standardise"] else None
    Yt, Ys = (Y[train], Y[test]) if scaler is None else (scaler.transform(Y[train]), scaler.transform(Y[test]))
    if setting.get("method") == "mbkm":
        model = MiniBatchKMeans(k, random_state=seed, n_init=3).fit(Yt)
        labels, predicted = model.labels_, model.predict(Ys)
    else:
        options = dict(n_components=setting["latent"], n_inducing=setting["inducing"] * k, beta=setting["beta"],
                       latent_precision=setting["latent_precision"], linkage=setting["linkage"], init=setting["init"],
                       init_noise=setting["init_noise"], init_lengthscale=setting["init_lengthscale"],
                       kernel=setting["kernel"], ard=setting["ard"], init_inducing=setting["init_inducing"],
                       max_iter=setting["max_iter"], prior=setting["prior"])  # fmt: skip
        if setting["restart_by"] is None:
            model = CGPLVM(k, n_restarts=setting["n_restarts"], random_state=seed, **options).fit(Yt)
        else:  # independent single-restart fits, the same for either rule, kept by the rule
            fits = [CGPLVM(k, n_restarts=1, random_state=np.random.RandomState([seed, r]), **options).fit(Yt)
                    for r in range(setting["n_restarts"])]  # fmt: skip
            rule = {"objective": lambda m: -m.objective_, "aic": lambda m: m.aic()}[setting["restart_by"]]
            model = min(fits, key=rule)
        if setting["readout"] in ("kmeans", "gmm"):
            readout = (KMeans(k, n_init=10, random_state=seed) if setting["readout"] == "kmeans"
                       else GaussianMixture(k, covariance_type="full", random_state=seed, reg_covar=1e-5))  # fmt: skip
            labels = readout.fit_predict(model.latent_)
            predicted = readout.predict(model.transform(Ys))
        elif setting["readout"] == "nearest":
            labels = model.labels_
            predicted = labels[((Ys[:, None, :] - Yt[None, :, :]) ** 2).sum(2).argmin(1)]
        else:
            labels, predicted = model.labels_, model.predict(Ys)
    return ami(np.r_[y[train], y[test]], np.r_[labels, predicted]), len(np.unique(labels))


def selections(params, Y, y, pairs, dataset: str) -> dict[str, list[tuple[float, int]]]:
    """(AMI on train + test, clusters found) per split of the stage's CGPLVM (d = 2) chosen from its own grid by
    each rule: the stage's cross-validated AMI, the lowest AIC (eq. 41) of the fit on the training part, and
    the best setting by the split's own train + test AMI (an oracle, the most any rule can reach on this grid).
    The stage's seeds and fits (:class:`holigrasp.gplvm.protocol.SplitFits`), so the first rule is its figure."""
    settings = ClusteringSettings.of(params)
    k, out = len(np.unique(y)), {"cv": [], "aic": [], "oracle": []}
    for i, (train, test) in enumerate(pairs):
        seed = int(rng_for(params.seed, "uci-clustering", dataset, EXPERIMENT, str(i)).integers(2**31))
        fits = SplitFits(k, settings, seed)
        candidates = grid("cgplvm", "d2", k, Y.shape[1], settings, EXPERIMENT)
        chosen = select_labelled("cgplvm", candidates, fits, Y[train], y[train])
        scored = []
        for setting in candidates:
            model, labels = fits.fit("cgplvm", setting, Y[train], "train")
            predicted = fits.predict("cgplvm", setting, "train", Y[test], "test")
            outcome = (ami(np.r_[y[train], y[test]], np.r_[labels, predicted]), len(np.unique(labels)))
            scored.append((setting == chosen, model.aic(), outcome))
        out["cv"].append(next(o for is_chosen, _, o in scored if is_chosen))
        out["aic"].append(min(scored, key=lambda t: t[1])[2])
        out["oracle"].append(max((o for _, _, o in scored), key=lambda o: o[0]))
    return out


SELECTIONS = {
    "cv": "the stage's CGPLVM: its grid (β 1, 10, 100 × standardised or not; eq. 38 on correlations, 1 inducing "
          "point per cluster) chosen by 5-fold cross-validated AMI, the stage's seeds",
    "aic": "the same grid chosen by the lowest AIC (eq. 41) on the training part instead",
    "oracle": "the same grid, each split's best setting by its own train + test AMI (an oracle: the ceiling of any "
              "selection rule on this grid)",
}  # fmt: skip


def run() -> dict:
    params = load_params(ROOT / "params.yaml").uci_clustering
    data = {}
    for dataset in ("iris", "wine"):
        Y, y = load(dataset)
        seed = int(rng_for(params.seed, "uci-clustering-splits", dataset, EXPERIMENT).integers(2**31))
        sss = StratifiedShuffleSplit(params.splits_of(dataset), train_size=TRAIN_SIZE[EXPERIMENT], random_state=seed)
        data[dataset] = (Y, y, [(np.sort(a), np.sort(b)) for a, b in sss.split(Y, y)])
    rows = []
    variants = [*VARIANTS, ("MB k-means on the standardised data (reference)", {"method": "mbkm"}),
                ("MB k-means, not standardised (reference)", {"method": "mbkm", "standardise": False})]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, change in variants:
            setting, cells, started = {**BASE, **change}, [], time.perf_counter()
            for dataset, (Y, y, pairs) in data.items():
                outcomes = [score(setting, Y, y, a, b, int(rng_for(params.seed, "gap", dataset, str(i)).integers(2**31)))
                            for i, (a, b) in enumerate(pairs)]  # fmt: skip
                values = np.array([v for v, _ in outcomes])
                cells += [f"{values.mean():.3f} ± {values.std():.3f}", float(np.mean([c for _, c in outcomes]))]
            rows.append([name, *cells, f"{time.perf_counter() - started:.0f}"])
        started = time.perf_counter()
        chosen = {dataset: selections(params, Y, y, pairs, dataset) for dataset, (Y, y, pairs) in data.items()}
        for rule, name in SELECTIONS.items():
            cells = []
            for dataset in data:
                values = np.array([v for v, _ in chosen[dataset][rule]])
                cells += [
                    f"{values.mean():.3f} ± {values.std():.3f}",
                    float(np.mean([c for _, c in chosen[dataset][rule]])),
                ]
            rows.append([name, *cells, f"{time.perf_counter() - started:.0f}" if rule == "cv" else ""])
    thesis = THESIS_AMI[EXPERIMENT]["d2"]
    return {
        "title": "The GP-LVM gap, one hypothesis at a time (labelled 30/70, latent dimension 2)",
        "columns": [
            "setting (one change from the first row)",
            "Iris AMI (eq. 61), mean ± std of 10 splits",
            "Iris clusters found",
            "Wine AMI",
            "Wine clusters found",
            "s",
        ],  # fmt: skip
        "rows": rows,
        "notes": (
            f"Thesis Table 0.7 (d = 2): CGPLVM {thesis['iris']['cgplvm']:.2f} Iris / "
            f"{thesis['wine']['cgplvm']:.2f} Wine, GP-LVM {thesis['iris']['gplvm']:.2f} / "
            f"{thesis['wine']['gplvm']:.2f}, MB k-means {thesis['iris']['mbkm']:.2f} / "
            f"{thesis['wine']['mbkm']:.2f}. 3 clusters asked for on both."
        ),
    }
