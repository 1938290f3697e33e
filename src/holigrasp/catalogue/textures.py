"""Procedural surface textures, one family per material (and for support surfaces).

Each function maps a base colour and a generator to a (size, size, 3) uint8 image. The
families give the material classifier of the features stage something real to learn
(wood grain, printed carton, brushed metal, glossy glaze, speckled plastic, tinted glass).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import ndimage

Colour = tuple[int, int, int]


def _smooth_noise(size: int, sigma: float, rng: np.random.Generator) -> np.ndarray:
    field = ndimage.gaussian_filter(rng.standard_normal((size, size)), sigma=sigma, mode="wrap")
    return field / max(float(field.std()), 1e-12)


def _shade(colour: Colour, factor: np.ndarray) -> np.ndarray:
    return np.clip(np.asarray(colour, float)[None, None, :] * factor[..., None], 0, 255)


def grain(colour: Colour, rng: np.random.Generator, size: int) -> np.ndarray:
    """Wood: wavy annual rings along v, with fine fibre noise."""
    u = np.tile(np.linspace(0, 1, size), (size, 1))
    warp = 0.04 * _smooth_noise(size, size / 8, rng)
    rings = np.sin(2 * np.pi * int(rng.integers(6, 13)) * (u + warp))  # whole periods: tileable
    fibres = 0.05 * _smooth_noise(size, 0.7, rng)
    return _shade(colour, 0.85 + 0.12 * rings + fibres)


def print_(colour: Colour, rng: np.random.Generator, size: int) -> np.ndarray:
    """Carton: printed label bands and blocks in contrasting colours over fibre noise."""
    img = _shade(colour, 1.0 + 0.04 * _smooth_noise(size, 1.0, rng))
    for _ in range(int(rng.integers(2, 5))):
        accent = rng.integers(0, 256, 3)
        r0, r1 = np.sort(rng.integers(0, size, 2))
        c0, c1 = np.sort(rng.integers(0, size, 2))
        if rng.random() < 0.5:
            c0, c1 = 0, size
        img[r0 : r1 + 2, c0 : c1 + 2] = accent
    return img


def brushed(colour: Colour, rng: np.random.Generator, size: int) -> np.ndarray:
    """Metal: anisotropic streaks along u and a broad sheen gradient."""
    streaks = ndimage.gaussian_filter1d(rng.standard_normal((size, size)), sigma=size / 6, axis=1, mode="wrap")
    streaks /= max(float(streaks.std()), 1e-12)
    sheen = np.linspace(-1, 1, size)[None, :] ** 2
    return _shade(colour, 1.0 + 0.07 * streaks - 0.12 * sheen)


def glaze(colour: Colour, rng: np.random.Generator, size: int) -> np.ndarray:
    """Porcelain: smooth glaze, very fine noise, sometimes a painted rim band."""
    img = _shade(colour, 1.0 + 0.015 * _smooth_noise(size, 2.0, rng))
    if rng.random() < 0.5:
        band = rng.integers(0, 256, 3)
        r0 = int(rng.integers(size // 8, size // 3))
        img[size - r0 : size - r0 + max(2, size // 32)] = band
    return img


def speckle(colour: Colour, rng: np.random.Generator, size: int) -> np.ndarray:
    """Plastic (and laminate): uniform colour with faint speckles."""
    dots = (rng.random((size, size)) < 0.02) * rng.uniform(-0.15, 0.15)
    return _shade(colour, 1.0 + 0.03 * _smooth_noise(size, 1.5, rng) + dots)


def glass(colour: Colour, rng: np.random.Generator, size: int) -> np.ndarray:
    """Glass: pale tint with soft highlights and refraction-like low-frequency variation."""
    return _shade(colour, 0.95 + 0.08 * _smooth_noise(size, size / 10, rng))


def checker(colour: Colour, rng: np.random.Generator, size: int) -> np.ndarray:
    """Checked table cloth: the base colour and white in 8 × 8 squares."""
    cells = (np.add.outer(np.arange(size) * 8 // size, np.arange(size) * 8 // size) % 2).astype(float)
    img = _shade(colour, np.ones((size, size)))
    img[cells == 1] = (235, 235, 235)
    return img


TEXTURES: dict[str, Callable[[Colour, np.random.Generator, int], np.ndarray]] = {
    "grain": grain,
    "print": print_,
    "brushed": brushed,
    "glaze": glaze,
    "speckle": speckle,
    "glass": glass,
    "checker": checker,
}


def make_texture(family: str, colour: Colour, rng: np.random.Generator, size: int = 128) -> np.ndarray:
    """(size, size, 3) uint8 texture of ``family`` around ``colour``."""
    if family not in TEXTURES:
        raise KeyError(f"unknown texture family {family!r}; known: {sorted(TEXTURES)}")
    return np.rint(TEXTURES[family](colour, rng, size)).astype(np.uint8)
