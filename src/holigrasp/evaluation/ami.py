"""The adjusted mutual information of thesis eq. 61 (appendix 7.a), the score of every clustering comparison.

    AMI(U, V) = (I(U, V) − E{I(U, V)}) / (max{H(U), H(V)} − E{I(U, V)})

normalised by the larger of the two entropies, which is scikit-learn's
``adjusted_mutual_info_score(..., average_method="max")`` (its default before version 0.22, when the
thesis's experiments ran). Scikit-learn's current default, the arithmetic mean of the entropies, is
never below it; the clustering results keep that one beside it (``ami_arithmetic``).
"""

from __future__ import annotations

from sklearn.metrics import adjusted_mutual_info_score


def ami(truth, labels) -> float:
    """Eq. 61 between two labellings of the same points (1 for equal partitions, about 0 for chance)."""
    return float(adjusted_mutual_info_score(truth, labels, average_method="max"))


def ami_arithmetic(truth, labels) -> float:
    """Scikit-learn's default AMI (normalised by the mean of the entropies), for comparison with other work."""
    return float(adjusted_mutual_info_score(truth, labels, average_method="arithmetic"))
