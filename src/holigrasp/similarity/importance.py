"""Feature importance from learned transforms (thesis §3.e, §4.f.3, figs 0.25–0.27).

The importance of input feature m for one label is the l2 norm of column m of L (standardised
inputs); averaged over the splits and normalised to sum 1 (the thesis's "normalized transform",
‖L‖₁ of the magnitudes). Per feature group, two numbers: its share of the total (the left bars
of figs 0.25–0.27) and the KL divergence of its within-group distribution to a uniform one,
``Σ_m p_m ln(n p_m)`` for the group's n normalised magnitudes p (the right bars: 0 when the
group's weight is spread evenly, up to ln n when it sits on one column).
"""

from __future__ import annotations

import numpy as np


def column_magnitudes(transforms: list[np.ndarray]) -> np.ndarray:
    """(n_splits, D) column l2 norms of each (d, D) transform."""
    if not transforms:
        raise ValueError("no transforms to take magnitudes of")
    dims = {t.shape[1] for t in transforms}
    if len(dims) != 1:
        raise ValueError(f"the transforms have different input dimensions: {sorted(dims)}")
    return np.stack([np.linalg.norm(t, axis=0) for t in transforms])


def mean_importance(magnitudes: np.ndarray) -> np.ndarray:
    """(D,) the mean over splits of (n_splits, D) magnitudes, normalised to sum 1 (all zero stays zero)."""
    mean = magnitudes.mean(0)
    total = mean.sum()
    return mean / total if total > 0 else mean


def kl_to_uniform(weights: np.ndarray) -> float:
    """KL(p ‖ uniform) of non-negative weights normalised to p; 0 for an all-zero group."""
    total = weights.sum()
    if total <= 0:
        return 0.0
    p = weights / total
    nonzero = p > 0
    return float((p[nonzero] * np.log(len(p) * p[nonzero])).sum())


def group_importance(importance: np.ndarray, groups: dict[str, list[int]]) -> list[dict]:
    """Per group (in the given order): its share of the total importance and its within-group KL to uniform.

    ``groups`` maps a group name to the indices of its columns in ``importance``.
    """
    total = importance.sum()
    return [
        {
            "group": name,
            "share": float(importance[idx].sum() / total) if total > 0 else 0.0,
            "kl_uniform": kl_to_uniform(importance[idx]),
            "columns": len(idx),
        }
        for name, idx in groups.items()
    ]
