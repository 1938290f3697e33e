"""Painting feature importance back onto the points of an object (thesis §4.f.4, eq. 44).

Only point-based feature groups give a point a bin or codeword (``point_words``: intensity,
gradients, colour, FPFH). Their importance weights are taken from the full vector, renormalised
to sum 1 over that subset, and every point j gets

    c_j = Σ_f w_f[ f(p_j) ]                                                          (eq. 44)

where ``f(p_j)`` is the point's word in group f. Scores are divided by their maximum over the
object's points, so 1 is the most important point; :func:`red_blue` maps 0 → blue, 1 → red.
"""

from __future__ import annotations

import numpy as np


def point_weights(importance: np.ndarray, point_groups: dict[str, list[int]]) -> dict[str, np.ndarray]:
    """Per point-based group, its columns' weights, renormalised to sum 1 over all the point groups."""
    subset = {g: importance[idx] for g, idx in point_groups.items()}
    total = sum(float(w.sum()) for w in subset.values())
    return {g: (w / total if total > 0 else w) for g, w in subset.items()}


def point_scores(words: dict[str, np.ndarray], weights: dict[str, np.ndarray]) -> np.ndarray:
    """(P,) eq. 44 scores divided by their maximum, for (P,) word indices per group.

    A word of -1 (no word: e.g. a point without a valid normal) contributes nothing.
    """
    missing = sorted(set(weights) - set(words))
    if missing:
        raise ValueError(f"point words are missing for the groups {missing}")
    n = {len(w) for w in words.values()}
    if len(n) != 1:
        raise ValueError(f"the groups give words for different numbers of points: {sorted(n)}")
    scores = np.zeros(n.pop())
    for group, w in weights.items():
        idx = np.asarray(words[group], dtype=np.int64)
        if (idx >= len(w)).any():
            raise ValueError(f"group {group!r} has a word {int(idx.max())} beyond its {len(w)} columns")
        valid = idx >= 0
        scores[valid] += w[idx[valid]]
    top = scores.max() if len(scores) else 0.0
    return scores / top if top > 0 else scores


def red_blue(scores: np.ndarray) -> np.ndarray:
    """(P, 3) uint8 colours: a linear gradient from blue (0) to red (1)."""
    s = np.clip(np.asarray(scores, dtype=float), 0.0, 1.0)[:, None]
    red, blue = np.array([220.0, 30.0, 30.0]), np.array([30.0, 60.0, 220.0])
    return np.round(blue + s * (red - blue)).astype(np.uint8)
