"""Intensity and intensity-gradient histograms over the object's pixels (thesis §4.b).

Intensity is the luma of the colour image in [0, 1] (ITU-R BT.601 weights). The gradient of
order n is the rotation-invariant magnitude of the n-th derivative tensor of the
Gaussian-smoothed intensity, ``g_n = sqrt(sum_k C(n, k) (d^n I / dx^k dy^(n-k))^2)``,
computed with Gaussian derivative filters of scale ``sigma``. Each of the four maps is
histogrammed over the object's pixels into ``bins`` fixed bins (intensity over [0, 1],
gradient n over [0, gradient_max[n-1]], larger values in the last bin), so histograms of
different captures are comparable; the bin of every point is kept for painting (eq. 44).
"""

from __future__ import annotations

from math import comb

import numpy as np
from scipy import ndimage

from holigrasp.features.image_region import normalised_histogram, object_region

NAMES = ("intensity", "gradient1", "gradient2", "gradient3")


def intensity(rgb: np.ndarray) -> np.ndarray:
    """(H, W) float luma in [0, 1] of an (H, W, 3) uint8 image."""
    return (rgb.astype(np.float64) @ np.array([0.299, 0.587, 0.114])) / 255.0


def derivative_magnitude(image: np.ndarray, order: int, sigma: float) -> np.ndarray:
    """Magnitude of the ``order``-th Gaussian derivative tensor of ``image`` (per pixel)."""
    total = np.zeros_like(image)
    for k in range(order + 1):
        d = ndimage.gaussian_filter(image, sigma=sigma, order=(order - k, k), mode="nearest")
        total += comb(order, k) * d**2
    return np.sqrt(total)


def gradient_features(
    rgb: np.ndarray, pixels: np.ndarray, bins: int, sigma: float, gradient_max: list[float]
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Histograms ``{name: (bins,)}`` and the (N, 4) bin of every point, in :data:`NAMES` order."""
    region = object_region(pixels, rgb.shape[:2], margin=int(np.ceil(4 * sigma)) + 2)
    grey = intensity(region.crop(rgb))
    maps = [grey] + [derivative_magnitude(grey, n, sigma) for n in (1, 2, 3)]
    limits = [1.0, *gradient_max]
    point_bins = np.empty((len(pixels), 4), dtype=np.int64)
    histograms = {}
    for k, (name, values, top) in enumerate(zip(NAMES, maps, limits, strict=True)):
        at_points = values[region.v, region.u]
        point_bins[:, k] = np.clip((at_points / top * bins).astype(np.int64), 0, bins - 1)
        histograms[name] = normalised_histogram(point_bins[:, k], bins)
    return histograms, point_bins
