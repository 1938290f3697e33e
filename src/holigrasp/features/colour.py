"""Colour quantisation by Alg. 4 (thesis §4.b) and colour statistics.

The object's image region is segmented into patches of consistent colour (Felzenszwalb &
Huttenlocher, ``skimage.segmentation.felzenszwalb``); every pixel is mapped to the nearest
colour of a fixed 15-colour palette in CIELab; in each patch the most common palette colour
wins and all the patch's object pixels take it ("winner takes all"); the normalised
histogram over the object's pixels is the feature. Statistics over the quantised object:
the histogram's entropy (nats) and the mean and variance of L*, a*, b* of the quantised
colours. Ties in a patch go to the lower palette index.
"""

from __future__ import annotations

import numpy as np
from skimage.color import rgb2lab
from skimage.segmentation import felzenszwalb

from holigrasp.features.image_region import normalised_histogram, object_region

PALETTE: dict[str, tuple[int, int, int]] = {
    "black": (20, 20, 20), "grey": (128, 128, 128), "white": (240, 240, 240), "red": (200, 30, 30),
    "dark_red": (120, 20, 30), "orange": (240, 130, 30), "yellow": (240, 210, 40), "lime": (150, 210, 60),
    "green": (40, 140, 60), "teal": (30, 140, 150), "light_blue": (130, 180, 235), "blue": (30, 60, 180),
    "purple": (120, 50, 150), "pink": (240, 140, 180), "brown": (130, 85, 45),
}  # fmt: skip
PALETTE_LAB = rgb2lab(np.array(list(PALETTE.values()), dtype=float)[None] / 255.0)[0]
STATS = ("entropy", "mean_l", "mean_a", "mean_b", "var_l", "var_a", "var_b")


def nearest_palette(rgb: np.ndarray) -> np.ndarray:
    """Palette index of each pixel of an (..., 3) uint8 array (nearest in CIELab)."""
    lab = rgb2lab(rgb.astype(float) / 255.0)
    d = ((lab[..., None, :] - PALETTE_LAB) ** 2).sum(-1)
    return np.argmin(d, axis=-1)


def quantise_colours(
    rgb: np.ndarray, pixels: np.ndarray, scale: float, sigma: float, min_size: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Alg. 4: palette histogram (15,), colour statistics (7,) and the palette word of each point (N,)."""
    region = object_region(pixels, rgb.shape[:2], margin=2)
    crop = region.crop(rgb)
    patches = felzenszwalb(crop, scale=scale, sigma=sigma, min_size=min_size)
    nearest = nearest_palette(crop)
    patch_ids = patches[region.v, region.u]
    votes = np.zeros((patches.max() + 1, len(PALETTE)), dtype=np.int64)
    np.add.at(votes, (patch_ids, nearest[region.v, region.u]), 1)
    words = np.argmax(votes, axis=1)[patch_ids]
    hist, stats = colour_histogram(words)
    return hist, stats, words


def colour_histogram(words: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Histogram (15,) and statistics (7,) of a point set from its palette words (the object, or a grasp box)."""
    hist = normalised_histogram(words, len(PALETTE))
    nonzero = hist[hist > 0]
    lab = PALETTE_LAB[words] if len(words) else np.zeros((1, 3))
    stats = np.concatenate([[-(nonzero * np.log(nonzero)).sum()], lab.mean(0), lab.var(0)])
    return hist, stats
