"""The image region an object's points cover: a crop with a margin and the object mask in it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Region:
    """Crop ``rows × cols`` of an image and the object mask and point pixels inside it."""

    rows: slice
    cols: slice
    mask: np.ndarray  # (h, w) bool, the object's pixels in the crop
    u: np.ndarray  # (N,) point columns in the crop
    v: np.ndarray  # (N,) point rows in the crop

    def crop(self, image: np.ndarray) -> np.ndarray:
        return image[self.rows, self.cols]


def object_region(pixels: np.ndarray, shape: tuple[int, int], margin: int, min_size: int = 0) -> Region:
    """The bounding box of ``pixels`` (N, 2) (u, v) grown by ``margin`` and to at least ``min_size``."""
    height, width = shape
    lo = pixels.min(axis=0) - margin
    hi = pixels.max(axis=0) + margin + 1
    grow = np.maximum(min_size - (hi - lo), 0)
    lo, hi = lo - grow // 2 - grow % 2, hi + grow // 2
    u0, v0 = max(int(lo[0]), 0), max(int(lo[1]), 0)
    u1, v1 = min(int(hi[0]), width), min(int(hi[1]), height)
    mask = np.zeros((v1 - v0, u1 - u0), dtype=bool)
    u, v = pixels[:, 0] - u0, pixels[:, 1] - v0
    mask[v, u] = True
    return Region(slice(v0, v1), slice(u0, u1), mask, u, v)


def normalised_histogram(values: np.ndarray, bins: int) -> np.ndarray:
    """Count-normalised histogram of integer ``values`` in ``0 … bins-1`` (zeros if empty)."""
    counts = np.bincount(values, minlength=bins).astype(float)
    total = counts.sum()
    return counts / total if total else counts
