"""The clustering protocol of thesis §3.l: grids, the Ward and Mean Shift wrappers, one split end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sklearn.metrics import adjusted_mutual_info_score, calinski_harabasz_score

from holigrasp.datasets.uci import load
from holigrasp.gplvm.protocol import (
    LATENT,
    METHODS,
    THESIS_AMI,
    ClusteringSettings,
    NearestCentroidWard,
    QuantileMeanShift,
    SplitFits,
    build,
    chi,
    evaluate_split,
    grid,
)

pytestmark = pytest.mark.unit
TINY = ClusteringSettings(cv_folds=2, standardise_grid=(True,), pca_grid=(0, 2), latent_grid=(2,),
                          inducing_per_cluster=(2,), beta_grid=(1.0,), prior="covariance", ap_damping=(0.9,), birch_threshold=(0.5,),
                          meanshift_quantile=(0.2,), n_restarts=1, max_iter=60,
                          unlabelled_cv_folds=2)  # fmt: skip


def test_grids_follow_the_latent_setting():
    full = ClusteringSettings(5, (False, True), (0, 2, 5, 10, 20), (2, 3), (2, 4), (1.0, 10.0), "covariance", (0.5, 0.97),
                              (0.1, 5.0), (0.05, 0.5), 2, 100, 5)  # fmt: skip
    assert {s["pca"] for s in grid("gmm", "d2", 3, 13, full)} == {2}
    assert {s["pca"] for s in grid("gmm", "d_ge2", 3, 13, full)} == {0, 2, 5, 10}  # below D only; 0 = no PCA
    assert len(grid("ap", "d2", 3, 4, full)) == 2 * 2  # standardise x damping
    assert {(s["latent"], s["inducing"], s["beta"]) for s in grid("cgplvm", "d2", 3, 4, full)} == {
        (2, 6, 1.0), (2, 6, 10.0), (2, 12, 1.0), (2, 12, 10.0)}  # fmt: skip
    # preprocessing is chosen for the GP-LVMs with labels only; without, they standardise (the AIC is scale-bound)
    assert {s["standardise"] for s in grid("cgplvm", "d2", 3, 4, full)} == {False, True}
    assert {s["standardise"] for s in grid("cgplvm", "d2", 3, 4, full, "unlabelled_70_30")} == {True}
    assert len(grid("gplvm", "d2", 3, 4, full, "unlabelled_70_30")) == 2  # inducing 2 or 4 per cluster
    assert {s["beta"] for s in grid("gplvm", "d_ge2", 3, 4, full)} == {0.0}
    assert {s["latent"] for s in grid("cgplvm", "d_ge2", 3, 2, full)} == {2}  # q never exceeds D


@pytest.mark.parametrize("prior", ["covariance", "correlation"])
def test_the_gplvm_pipelines_take_the_settings_prior_and_scaling(prior):
    settings = ClusteringSettings(**{**TINY.__dict__, "prior": prior})
    setting = {"latent": 2, "inducing": 3, "beta": 10.0, "standardise": True}
    pipeline = build("cgplvm", setting, 3, settings, seed=0)
    assert pipeline[-1].prior == prior and pipeline[-1].beta == 10.0 and pipeline[-1].n_inducing == 3
    assert [name for name, _ in pipeline.steps] == ["scale", "model"]
    assert [name for name, _ in build("gplvm", {**setting, "standardise": False}, 3, settings, 0).steps] == ["model"]


@pytest.mark.parametrize("method", METHODS)
def test_shared_preprocessing_labels_as_a_pipeline_per_setting(method):
    """Every setting of a method fitted through one split's shared preprocessing (and its shared transforms of
    the rows it predicts) labels the training and held-out rows as that setting's own scikit-learn Pipeline does,
    bit for bit: PPCA's fit_transform and transform differ in the last bits, and each is used where Pipeline uses it."""
    Y, y = load("wine")
    rng = np.random.default_rng(3)
    order = rng.permutation(len(Y))
    train, held_out = Y[order[:90]], Y[order[90:]]
    settings = ClusteringSettings(**{**TINY.__dict__, "standardise_grid": (False, True), "pca_grid": (0, 2, 5)})
    fits = SplitFits(3, settings, seed=5)
    for setting in grid(method, "d_ge2", 3, Y.shape[1], settings):
        _, labels = fits.fit(method, setting, train, "train")
        predicted = fits.predict(method, setting, "train", held_out, "held-out")
        pipeline = build(method, setting, 3, settings, seed=5).fit(train)
        theirs = pipeline[-1].labels_ if hasattr(pipeline[-1], "labels_") else pipeline.predict(train)
        np.testing.assert_array_equal(labels, theirs, err_msg=json.dumps(setting))
        np.testing.assert_array_equal(predicted, pipeline.predict(held_out), err_msg=json.dumps(setting))


def test_ward_predicts_the_nearest_centroid():
    rng = np.random.default_rng(0)
    X = np.r_[rng.normal(0, 0.1, (20, 2)), rng.normal(5, 0.1, (20, 2))]
    model = NearestCentroidWard(2).fit(X)
    assert adjusted_mutual_info_score(np.repeat([0, 1], 20), model.labels_) == 1.0
    np.testing.assert_array_equal(model.predict(X), model.labels_)
    centroid = model.centroids_[model.labels_[0]]
    assert model.predict(centroid[None] + 0.01)[0] == model.labels_[0]


def test_mean_shift_bandwidth_follows_the_quantile():
    rng = np.random.default_rng(1)
    X = np.r_[rng.normal(0, 0.2, (30, 2)), rng.normal(4, 0.2, (30, 2))]
    counts = [len(np.unique(QuantileMeanShift(q).fit(X).labels_)) for q in (0.2, 0.4, 0.95)]
    assert counts[0] >= counts[1] == 2 and counts[2] == 1  # a bandwidth spanning both blobs merges them


@pytest.mark.parametrize("seed", range(6))
def test_chi_equals_scikit_learn_bit_for_bit(seed):
    """Random partitions (integer and string labels, unused label values, one-point clusters) of random and
    of standardised UCI data."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(int(rng.integers(5, 120)), int(rng.integers(1, 14)))) * 10 ** rng.uniform(-3, 3)
    if seed % 2:
        X = (X - X.mean(0)) / X.std(0)
    for n_labels in (2, 3, 7):
        labels = rng.choice([0, 4, 9, 11, 20, 31, 57][:n_labels], len(X))
        labels[0] = 99  # a cluster of one point
        for given in (labels, labels.astype(str)):
            if 1 < len(np.unique(given)) < len(X):
                assert chi(X, given) == calinski_harabasz_score(X, given)
    Y, y = load("wine")
    assert chi(Y, y) == calinski_harabasz_score(Y, y)


def test_chi_refuses_degenerate_partitions():
    X = np.random.default_rng(2).normal(size=(10, 2))
    assert chi(X, np.zeros(10, int)) == -np.inf
    assert chi(X, np.arange(10)) == -np.inf
    assert chi(X, np.repeat([0, 1], 5)) > 0


@pytest.mark.parametrize("experiment", ["labelled_30_70", "unlabelled_70_30"])
def test_one_split_of_iris(experiment):
    Y, y = load("iris")
    rng = np.random.default_rng(3)
    order = rng.permutation(len(y))
    cut = 45 if experiment == "labelled_30_70" else 105
    train, test = np.sort(order[:cut]), np.sort(order[cut:])
    rows = evaluate_split(experiment, Y, y, train, test, TINY, 0)
    assert [(r["latent"], r["method"]) for r in rows] == [(lat, m) for lat in LATENT for m in METHODS]
    by_method = {r["method"]: r for r in rows if r["latent"] == "d2"}
    assert by_method["mbkm"]["ami"] > 0.5 and by_method["gmm"]["ami"] > 0.5
    assert all(-1.0 <= r["ami"] <= 1.0 and -1.0 <= r["ami_train"] <= 1.0 for r in rows)
    assert json.loads(by_method["cgplvm"]["setting"]) == {"beta": 1.0, "inducing": 6, "latent": 2, "standardise": True}


def test_thesis_tables_have_every_cell():
    for experiment, table in THESIS_AMI.items():
        for latent in LATENT:
            assert set(table[latent]) == {"iris", "wine", "vowel", "balance"}
            assert all(set(row) == set(METHODS) for row in table[latent].values()), experiment


def test_labelled_selection_picks_the_best_cross_validated_setting_of_a_real_grid():
    """Birch over two thresholds x PCA (none, 2): the chosen setting is the argmax of the mean fold AMI (eq. 61)
    recomputed here with scikit-learn's own pipeline; the scores clear a floor on Iris."""
    from sklearn.cluster import Birch
    from sklearn.decomposition import PCA
    from sklearn.model_selection import StratifiedKFold
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    settings = ClusteringSettings(cv_folds=3, standardise_grid=(True,), pca_grid=(0, 2), latent_grid=(2,),
                                  inducing_per_cluster=(2,), beta_grid=(1.0, 10.0), prior="covariance",
                                  ap_damping=(0.9,),
                                  birch_threshold=(0.1, 1.5), meanshift_quantile=(0.2,), n_restarts=1, max_iter=60,
                                  unlabelled_cv_folds=2)  # fmt: skip
    Y, y = load("iris")
    order = np.random.default_rng(4).permutation(len(y))
    train, test = np.sort(order[:60]), np.sort(order[60:])
    rows = {(r["latent"], r["method"]): r for r in evaluate_split("labelled_30_70", Y, y, train, test, settings, 0)}
    candidates = grid("birch", "d_ge2", 3, 4, settings)
    assert len(candidates) == 4
    Yt, yt = Y[train], y[train]
    folds = list(StratifiedKFold(3, shuffle=True, random_state=0).split(Yt, yt))
    means = []
    for s in candidates:
        scores = []
        for a, b in folds:
            steps = [StandardScaler()] + ([PCA(s["pca"], random_state=0)] if s["pca"] else [])
            model = make_pipeline(*steps, Birch(threshold=s["threshold"], n_clusters=3)).fit(Yt[a])
            guess = np.r_[model[-1].labels_, model.predict(Yt[b])]
            scores.append(adjusted_mutual_info_score(np.r_[yt[a], yt[b]], guess, average_method="max"))
        means.append(np.mean(scores))
    assert len(set(np.round(means, 9))) > 1  # the grid's settings really differ on this split
    assert json.loads(rows[("d_ge2", "birch")]["setting"]) == candidates[int(np.argmax(means))]
    for method in ("birch", "gmm", "mbkm", "cgplvm"):
        assert rows[("d2", method)]["ami"] > 0.5, method
    assert json.loads(rows[("d2", "cgplvm")]["setting"])["beta"] in (1.0, 10.0)


def test_unlabelled_selection_picks_the_best_mean_chi_over_the_folds():
    """Birch over two thresholds x PCA (none, 2) without labels: the chosen setting is the argmax of the mean CHI of
    (fold-training labels + predicted held-out labels) on the standardised training part over unstratified folds,
    recomputed here with scikit-learn's own pipeline and score (§3.l: five-fold cross-validation in both
    experiments)."""
    from sklearn.cluster import Birch
    from sklearn.decomposition import PCA
    from sklearn.metrics import calinski_harabasz_score
    from sklearn.model_selection import KFold
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    settings = ClusteringSettings(cv_folds=3, standardise_grid=(True,), pca_grid=(0, 2), latent_grid=(2,),
                                  inducing_per_cluster=(1,), beta_grid=(1.0,), prior="covariance", ap_damping=(0.9,),
                                  birch_threshold=(0.1, 1.5), meanshift_quantile=(0.2,), n_restarts=1, max_iter=40,
                                  unlabelled_cv_folds=3)  # fmt: skip
    Y, y = load("iris")
    order = np.random.default_rng(10).permutation(len(y))  # one fit on the whole part would choose otherwise here
    train, test = np.sort(order[:105]), np.sort(order[105:])
    rows = {(r["latent"], r["method"]): r for r in evaluate_split("unlabelled_70_30", Y, y, train, test, settings, 0)}
    candidates = grid("birch", "d_ge2", 3, 4, settings, "unlabelled_70_30")
    Yt = Y[train]
    standardised = StandardScaler().fit_transform(Yt)
    means = []
    for s in candidates:
        scores = []
        for a, b in KFold(3, shuffle=True, random_state=0).split(Yt):
            steps = [StandardScaler()] + ([PCA(s["pca"], random_state=0)] if s["pca"] else [])
            model = make_pipeline(*steps, Birch(threshold=s["threshold"], n_clusters=3)).fit(Yt[a])
            guess = np.r_[model[-1].labels_, model.predict(Yt[b])]
            scores.append(calinski_harabasz_score(standardised[np.r_[a, b]], guess))
        means.append(np.mean(scores))
    assert len(set(np.round(means, 6))) > 1  # the grid's settings really differ on this split
    assert json.loads(rows[("d_ge2", "birch")]["setting"]) == candidates[int(np.argmax(means))]
    assert rows[("d2", "birch")]["ami"] > 0.5
