"""Metric learning: LMCA / RLMCA (scikit-learn API)."""

from holigrasp.metric.rlmca import RLMCA, rlmca_knn

__all__ = ["RLMCA", "rlmca_knn"]
