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
