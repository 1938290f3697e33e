"""Eq. 61's AMI against the formula evaluated directly from the entropies and scikit-learn's expected MI."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.metrics import adjusted_mutual_info_score, mutual_info_score
from sklearn.metrics.cluster import contingency_matrix
from sklearn.metrics.cluster._expected_mutual_info_fast import expected_mutual_information

from holigrasp.evaluation.ami import ami, ami_arithmetic

pytestmark = pytest.mark.unit


def entropy(labels) -> float:
    p = np.bincount(np.unique(labels, return_inverse=True)[1]) / len(labels)
    return float(-(p * np.log(p)).sum())


@pytest.mark.parametrize("seed", range(4))
def test_eq_61_is_normalised_by_the_larger_entropy(seed):
    rng = np.random.default_rng(seed)
    truth = rng.integers(0, 3, 80)
    labels = np.where(rng.random(80) < 0.6, truth, rng.integers(0, 5, 80))  # 5 clusters: the entropies differ
    mi, emi = mutual_info_score(truth, labels), expected_mutual_information(contingency_matrix(truth, labels), 80)
    expected = (mi - emi) / (max(entropy(truth), entropy(labels)) - emi)
    assert ami(truth, labels) == pytest.approx(expected, rel=1e-10)
    assert ami_arithmetic(truth, labels) == pytest.approx(adjusted_mutual_info_score(truth, labels), rel=1e-12)
    assert ami(truth, labels) < ami_arithmetic(truth, labels)  # the larger entropy, the smaller score


def test_equal_partitions_score_one_under_any_naming():
    truth = np.repeat([0, 1, 2], 10)
    assert ami(truth, (truth + 1) % 3) == pytest.approx(1.0)


def labellings():
    """Pairs of labellings of the kinds the protocols score: integers with gaps, strings, one cluster, singletons."""
    rng = np.random.default_rng(11)
    for n, k, m in ((30, 3, 3), (150, 3, 5), (297, 11, 11), (990, 11, 7), (60, 2, 40)):
        truth = rng.integers(0, k, n) * 7 - 3
        labels = np.where(rng.random(n) < 0.5, truth, rng.integers(0, m, n))
        yield truth, labels
        yield truth.astype(str), labels
    yield np.arange(20), np.arange(20)[::-1]
    yield np.arange(20), np.zeros(20, int)
    yield np.zeros(20, int), np.zeros(20, int)
    yield np.zeros(0, int), np.zeros(0, int)
    yield np.array([0, 0, 1, 1]), np.array([5, 5, 5, 6])


@pytest.mark.parametrize("case", range(15))
def test_both_scores_equal_scikit_learns_bit_for_bit(case):
    truth, labels = list(labellings())[case]
    assert ami(truth, labels) == adjusted_mutual_info_score(truth, labels, average_method="max")
    assert ami_arithmetic(truth, labels) == adjusted_mutual_info_score(truth, labels)


@pytest.mark.parametrize("shapes", [((5,), (6,)), ((4, 2), (4, 2))])
def test_labellings_of_different_points_are_refused(shapes):
    with pytest.raises(ValueError, match="1-D labellings of the same points"):
        ami(np.zeros(shapes[0]), np.zeros(shapes[1]))
