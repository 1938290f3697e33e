"""Images of segmented objects as the camera saw them."""

from __future__ import annotations

import numpy as np


def crop_painted(shape: tuple[int, int], pixels: np.ndarray, colours: np.ndarray, background: int = 230) -> np.ndarray:
    """An (H, W) image of ``background`` with each (u, v) pixel of ``pixels`` painted its colour, cropped to the object.

    ``pixels`` is (P, 2) integer (u, v), ``colours`` (P, 3) uint8; the crop keeps a 4-pixel margin.
    """
    image = np.full((*shape, 3), background, dtype=np.uint8)
    image[pixels[:, 1], pixels[:, 0]] = colours
    v, u = pixels[:, 1], pixels[:, 0]
    return image[max(v.min() - 4, 0) : v.max() + 5, max(u.min() - 4, 0) : u.max() + 5]
