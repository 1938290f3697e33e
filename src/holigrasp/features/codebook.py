"""k-means codebooks for bags of words, stored as NPZ (no pickles).

A codebook is fitted on descriptors pooled from all captures (no labels are involved, so no
affordance label of any test split can leak into it); encoding a capture assigns each of its
descriptors to the nearest centre and count-normalises the word histogram.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree
from sklearn.cluster import KMeans


def fit_codebook(descriptors: np.ndarray, words: int, seed: int) -> np.ndarray:
    """(words, D) float32 k-means centres (k-means++, 4 seeded restarts)."""
    if len(descriptors) < words:
        raise ValueError(f"a codebook of {words} words needs at least {words} descriptors, got {len(descriptors)}")
    km = KMeans(n_clusters=words, n_init=4, random_state=seed).fit(descriptors.astype(np.float64))
    centres = km.cluster_centers_
    order = np.lexsort(centres.T[::-1])  # canonical word order, independent of k-means' labelling
    return centres[order].astype(np.float32)


def assign_words(descriptors: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """(N,) index of the nearest centre of every descriptor."""
    if len(descriptors) == 0:
        return np.zeros(0, dtype=np.int64)
    return cKDTree(centres.astype(np.float64)).query(descriptors.astype(np.float64))[1].astype(np.int64)
