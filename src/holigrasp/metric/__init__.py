"""Metric learning: LMCA / RLMCA and LMNN / Diag-LMNN (scikit-learn API)."""

from holigrasp.metric.lmnn import LMNN
from holigrasp.metric.rlmca import RLMCA, rlmca_knn

__all__ = ["LMNN", "RLMCA", "rlmca_knn"]
