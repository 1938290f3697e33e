"""Our compiled Affinity Propagation against scikit-learn's AffinityPropagation on the same input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sklearn.cluster import AffinityPropagation
from sklearn.datasets import load_iris, load_wine, make_blobs
from sklearn.preprocessing import StandardScaler

from holigrasp.evaluation.affinity_propagation import CompiledAffinityPropagation
from holigrasp.gplvm.protocol import _clusterer


def datasets():
    blobs, _ = make_blobs(240, n_features=4, centers=5, random_state=1)
    return {
        "iris": StandardScaler().fit_transform(load_iris().data),
        "wine_raw": load_wine().data,  # unscaled: similarities over five orders of magnitude
        "blobs": blobs,
        "noise": np.random.default_rng(0).normal(size=(300, 10)),
    }


def fitted_both(X, **params):
    """(scikit-learn's model, its warnings, ours, its warnings) fitted on ``X`` with ``params``."""
    out = []
    for model in (AffinityPropagation(**params), CompiledAffinityPropagation(**params)):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            model.fit(X)
        out += [model, [(w.category, str(w.message)) for w in caught]]
    return out


def assert_same(theirs, ours):
    np.testing.assert_array_equal(ours.labels_, theirs.labels_)
    np.testing.assert_array_equal(ours.cluster_centers_indices_, theirs.cluster_centers_indices_)
    np.testing.assert_array_equal(ours.cluster_centers_, theirs.cluster_centers_)
    np.testing.assert_array_equal(ours.affinity_matrix_, theirs.affinity_matrix_)  # preference and perturbation
    assert ours.n_iter_ == theirs.n_iter_


@pytest.mark.parametrize("name", ["iris", "wine_raw", "blobs", "noise"])
@pytest.mark.parametrize("damping", [0.5, 0.75, 0.97])
@pytest.mark.parametrize("max_iter", [400, 25])  # converged, and stopped while the exemplars still change
@pytest.mark.filterwarnings("ignore:This model does not have any cluster centers")
def test_equal_to_scikit_learn(name, damping, max_iter):
    X = datasets()[name]
    theirs, their_warnings, ours, our_warnings = fitted_both(X, damping=damping, max_iter=max_iter, random_state=3)
    assert_same(theirs, ours)
    assert our_warnings == their_warnings
    Y = X + np.random.default_rng(1).normal(0, 0.3 * X.std(), X.shape)  # prediction: the nearest exemplar
    np.testing.assert_array_equal(ours.predict(Y), theirs.predict(Y))


def test_the_random_state_only_perturbs_ties_as_scikit_learn_does():
    X = np.repeat(datasets()["blobs"][:40], 2, axis=0)  # every point twice: ties everywhere
    for seed in (0, 1, 2):
        theirs, _, ours, _ = fitted_both(X, damping=0.9, random_state=seed)
        assert_same(theirs, ours)


def test_unconverged_without_exemplars_warns_and_labels_minus_one():
    X = datasets()["noise"]
    theirs, their_warnings, ours, our_warnings = fitted_both(X, damping=0.97, max_iter=2, random_state=0)
    assert_same(theirs, ours)
    assert (ours.labels_ == -1).all() and our_warnings == their_warnings
    assert "did not converge" in our_warnings[0][1]


@pytest.mark.parametrize("X", [np.ones((6, 3)), np.ones((1, 3))], ids=["equal points", "one point"])
def test_degenerate_input_as_scikit_learn(X):
    theirs, their_warnings, ours, our_warnings = fitted_both(X, damping=0.5, random_state=0)
    np.testing.assert_array_equal(ours.labels_, theirs.labels_)
    np.testing.assert_array_equal(ours.cluster_centers_indices_, theirs.cluster_centers_indices_)
    assert our_warnings == their_warnings


def test_precomputed_affinity_is_refused():
    with pytest.raises(ValueError, match="affinity='euclidean' only, not 'precomputed'"):
        CompiledAffinityPropagation(affinity="precomputed").fit(np.eye(3))


@pytest.mark.parametrize("params", [{"damping": 1.0}, {"damping": 0.2}, {"max_iter": 0}, {"convergence_iter": 0}])
def test_invalid_parameters_are_refused_as_scikit_learn_refuses_them(params):
    X = datasets()["iris"]
    with pytest.raises(ValueError) as theirs:
        AffinityPropagation(**params).fit(X)
    with pytest.raises(ValueError) as ours:
        CompiledAffinityPropagation(**params).fit(X)
    assert str(ours.value) == str(theirs.value).replace("AffinityPropagation", "CompiledAffinityPropagation")


def test_the_protocol_uses_it():
    model = _clusterer("ap", {"damping": 0.75}, 3, 0)
    assert isinstance(model, CompiledAffinityPropagation) and model.max_iter == 400 and model.damping == 0.75


@pytest.mark.parametrize("convergence_iter", [1, 2, 3, 5])
@pytest.mark.parametrize("damping", [0.5, 0.6])
def test_stops_at_the_iteration_scikit_learn_stops(convergence_iter, damping):
    """Tight, far-apart clusters settle within a few iterations, where an off-by-one in the stopping rule shows."""
    for X in (np.array([[0.0], [0.1], [10.0], [10.1]]), make_blobs(30, centers=3, cluster_std=0.01, random_state=0)[0]):
        theirs, _, ours, _ = fitted_both(X, damping=damping, convergence_iter=convergence_iter, random_state=0)
        assert_same(theirs, ours)
