"""Our all-seeds-at-once mean shift against scikit-learn's MeanShift on the same input, and its fallback."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.cluster import MeanShift, estimate_bandwidth
from sklearn.datasets import load_digits, load_iris, load_wine, make_blobs
from sklearn.preprocessing import StandardScaler

from holigrasp.evaluation.mean_shift import STOP, climb, mean_shift
from holigrasp.gplvm.protocol import QuantileMeanShift


def datasets():
    blobs, _ = make_blobs(200, n_features=3, centers=4, cluster_std=[0.5, 1.0, 1.5, 0.8], random_state=0)
    return {
        "iris": StandardScaler().fit_transform(load_iris().data),
        "wine": StandardScaler().fit_transform(load_wine().data),
        "wine_raw": load_wine().data[:60],
        "blobs": blobs,
    }


@pytest.mark.parametrize("name", ["iris", "wine", "wine_raw", "blobs"])
@pytest.mark.parametrize("quantile", [0.05, 0.2, 0.5])
def test_centres_and_labels_equal_scikit_learn(name, quantile):
    X = datasets()[name]
    bandwidth = float(estimate_bandwidth(X, quantile=quantile))
    theirs = MeanShift(bandwidth=bandwidth, bin_seeding=True, cluster_all=True).fit(X)
    centres, labels = mean_shift(X, bandwidth)
    np.testing.assert_allclose(centres, theirs.cluster_centers_, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(labels, theirs.labels_)
    Y = X + np.random.default_rng(0).normal(0, 0.3, X.shape)  # prediction: nearest centre
    model = QuantileMeanShift(quantile).fit(X)
    np.testing.assert_array_equal(model.predict(Y), theirs.predict(Y))


def test_without_bin_seeding_every_point_climbs():
    X = datasets()["blobs"]
    bandwidth = float(estimate_bandwidth(X, quantile=0.2))
    theirs = MeanShift(bandwidth=bandwidth, bin_seeding=False).fit(X)
    centres, labels = mean_shift(X, bandwidth, bin_seeding=False)
    np.testing.assert_allclose(centres, theirs.cluster_centers_, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(labels, theirs.labels_)


def test_sixty_four_dimensions_fall_back_to_point_seeds_where_scikit_learn_raises():
    """The 8 x 8 digits: bins of the bandwidth's size lie far from every point (issue 11)."""
    X = load_digits().data[:100]
    bandwidth = float(estimate_bandwidth(X, quantile=0.2))
    with pytest.raises(ValueError, match="No point was within bandwidth"):
        MeanShift(bandwidth=bandwidth, bin_seeding=True).fit(X)
    centres, labels = mean_shift(X, bandwidth)
    theirs = MeanShift(bandwidth=bandwidth, bin_seeding=False).fit(X)  # the seeds it falls back to
    np.testing.assert_allclose(centres, theirs.cluster_centers_, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(labels, theirs.labels_)


def numpy_climb(X, seeds, bandwidth, max_iter):
    """The climb seed by seed in NumPy: ``np.mean`` of the rows within reach, ``np.linalg.norm`` of the step."""
    means, counts = np.array(seeds, dtype=np.float64), np.zeros(len(seeds), dtype=np.int64)
    for seed in range(len(means)):
        for _ in range(max_iter + 1):
            members = X[((means[seed] - X) ** 2).sum(1) <= bandwidth**2]
            counts[seed] = len(members)
            if not len(members):
                break
            old, means[seed] = means[seed].copy(), np.mean(members, axis=0)
            if np.linalg.norm(means[seed] - old) <= STOP * bandwidth:
                break
    return means, counts


@pytest.mark.parametrize("name", ["iris", "wine", "wine_raw", "blobs"])
@pytest.mark.parametrize("max_iter", [3, 300])
def test_climb_equals_numpy_seed_by_seed_bit_for_bit(name, max_iter):
    """Every point a seed, at three bandwidths: the same means and counts to the last bit (two or more columns)."""
    X = datasets()[name]
    for quantile in (0.05, 0.2, 0.5):
        bandwidth = float(estimate_bandwidth(X, quantile=quantile))
        means, counts = climb(X, X, bandwidth, max_iter)
        theirs, their_counts = numpy_climb(X, X, bandwidth, max_iter)
        np.testing.assert_array_equal(means, theirs)
        np.testing.assert_array_equal(counts, their_counts)


@pytest.mark.parametrize(("X", "bandwidth", "match"), [
    (np.zeros((0, 3)), 1.0, "non-empty"), (np.zeros(5), 1.0, "non-empty"), (np.zeros((5, 2)), 0.0, "positive"),
])  # fmt: skip
def test_bad_input_is_named(X, bandwidth, match):
    with pytest.raises(ValueError, match=match):
        mean_shift(X, bandwidth)
