"""HoG blocks over the object's image region, for a bag of words (Dalal & Triggs; thesis §4.b).

``skimage.feature.hog`` (9 orientations, ``cell``-pixel cells, 2×2-cell blocks, L2-Hys
normalisation) on the intensity of the object's bounding box; every block whose centre pixel
belongs to the object contributes its 36-dim descriptor. A bag of words over blocks makes
the feature independent of the object's image size.
"""

from __future__ import annotations

import numpy as np
from skimage.feature import hog

from holigrasp.features.gradients import intensity
from holigrasp.features.image_region import object_region

BLOCK_DIM = 36


def hog_blocks(rgb: np.ndarray, pixels: np.ndarray, cell: int) -> np.ndarray:
    """(B, 36) float32 descriptors of the object's blocks (at least the best-covered one)."""
    region = object_region(pixels, rgb.shape[:2], margin=cell, min_size=2 * cell)
    blocks = hog(intensity(region.crop(rgb)), orientations=9, pixels_per_cell=(cell, cell),
                 cells_per_block=(2, 2), block_norm="L2-Hys", feature_vector=False)  # fmt: skip
    rows, cols = blocks.shape[:2]
    r = np.arange(rows) * cell + cell  # block centre pixels
    c = np.arange(cols) * cell + cell
    on_object = region.mask[np.ix_(np.minimum(r, region.mask.shape[0] - 1), np.minimum(c, region.mask.shape[1] - 1))]
    if not on_object.any():
        coverage = np.array([[region.mask[i * cell : i * cell + 2 * cell, j * cell : j * cell + 2 * cell].sum()
                              for j in range(cols)] for i in range(rows)])  # fmt: skip
        on_object = coverage == coverage.max()
    return blocks[on_object].reshape(-1, BLOCK_DIM).astype(np.float32)
