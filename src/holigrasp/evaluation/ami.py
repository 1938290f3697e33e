"""The adjusted mutual information of thesis eq. 61 (appendix 7.a), the score of every clustering comparison.

    AMI(U, V) = (I(U, V) − E{I(U, V)}) / (max{H(U), H(V)} − E{I(U, V)})

normalised by the larger of the two entropies, which is scikit-learn's
``adjusted_mutual_info_score(..., average_method="max")`` (its default before version 0.22, when the
thesis's experiments ran). Scikit-learn's current default, the arithmetic mean of the entropies, is
never below it; the clustering results keep that one beside it (``ami_arithmetic``).

Both are scikit-learn's arithmetic operation for operation (its expected MI is its own compiled
function), so they equal its scores bit for bit (tests/test_ami.py), but without its input validation:
0.26 ms against scikit-learn's 2.0 on the 158 labels of a CGPLVM fit to 30 % of Vowel (BENCHMARKS.md,
"Protocol building blocks"), where ``uci_clustering`` scores about 600 labellings per split.
"""

from __future__ import annotations

from math import log

import numpy as np
from sklearn.metrics.cluster._expected_mutual_info_fast import expected_mutual_information

_EPS = np.finfo(np.float64).eps


def ami(truth, labels) -> float:
    """Eq. 61 between two labellings of the same points (1 for equal partitions, about 0 for chance)."""
    return _adjusted_mutual_information(truth, labels, max)


def ami_arithmetic(truth, labels) -> float:
    """Scikit-learn's default AMI (normalised by the mean of the entropies), for comparison with other work."""
    return _adjusted_mutual_information(truth, labels, lambda u, v: float(np.mean([u, v])))


def _adjusted_mutual_information(truth, labels, average) -> float:
    """(I − E{I}) / (average(H(U), H(V)) − E{I}), each term as scikit-learn computes it (module docstring)."""
    truth, labels = np.asarray(truth), np.asarray(labels)
    if truth.ndim != 1 or labels.ndim != 1 or len(truth) != len(labels):
        raise ValueError(f"AMI compares two 1-D labellings of the same points; got shapes {truth.shape} and "
                         f"{labels.shape}")  # fmt: skip
    classes, truth_index = np.unique(truth, return_inverse=True)
    clusters, label_index = np.unique(labels, return_inverse=True)
    if len(classes) == len(clusters) <= 1:
        return 1.0
    if len(classes) == 1 or len(clusters) == 1:
        return 0.0
    cells = truth_index * len(clusters) + label_index
    contingency = np.bincount(cells, minlength=len(classes) * len(clusters)).reshape(len(classes), len(clusters))
    emi = expected_mutual_information(contingency, len(truth))
    denominator = average(_entropy(truth_index), _entropy(label_index)) - emi
    numerator = _mutual_information(contingency) - emi
    denominator = min(denominator, -_EPS) if denominator < 0 else max(denominator, _EPS)
    numerator = min(numerator, -_EPS) if numerator < 0 else max(numerator, _EPS)
    return float(numerator / denominator)


def _mutual_information(contingency: np.ndarray) -> float:
    """I(U, V) in nats from the (classes × clusters) contingency table (scikit-learn's ``mutual_info_score``)."""
    rows, columns = np.nonzero(contingency)
    counts = contingency[rows, columns]
    total = contingency.sum()
    pi, pj = contingency.sum(axis=1), contingency.sum(axis=0)
    share = counts / total
    log_outer = -np.log(pi.take(rows) * pj.take(columns)) + log(pi.sum()) + log(pj.sum())
    terms = share * (np.log(counts) - log(total)) + share * log_outer
    terms = np.where(np.abs(terms) < _EPS, 0.0, terms)
    return float(np.clip(terms.sum(), 0.0, None))


def _entropy(index: np.ndarray) -> float:
    """H in nats of a labelling given as indices 0 … K − 1 into its sorted labels (scikit-learn's ``_entropy``)."""
    pi = np.bincount(index).astype(np.float64)
    if pi.size == 1:
        return 0.0
    pi_sum = np.sum(pi)
    return float(-np.sum((pi / pi_sum) * (np.log(pi) - log(pi_sum))))
