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
    """Wood: dark, slightly wavy grain lines along v over lighter wood, with fibre noise."""
    u = np.tile(np.linspace(0, 1, size, endpoint=False), (size, 1))
    warp = 0.03 * _smooth_noise(size, size / 8, rng)
    lines = np.sin(2 * np.pi * int(rng.integers(10, 18)) * (u + warp))  # whole periods: tileable
    fibres = 0.06 * _smooth_noise(size, 0.7, rng)
    return _shade(colour, 0.9 + 0.22 * np.sign(lines) * np.abs(lines) ** 3 + fibres)


def print_(colour: Colour, rng: np.random.Generator, size: int) -> np.ndarray:
    """Carton: a printed label: contrasting blocks, and lines of dark "text" dashes."""
    img = _shade(colour, 1.0 + 0.04 * _smooth_noise(size, 1.0, rng))
    for _ in range(int(rng.integers(2, 4))):
        accent = rng.integers(0, 256, 3)
        r0 = int(rng.integers(0, size - size // 6))
        img[r0 : r0 + int(rng.integers(size // 16, size // 6))] = accent
    ink = np.array([25, 25, 30]) if np.mean(colour) > 110 else np.array([235, 235, 235])
    for row in range(int(rng.integers(2, 8)), size - 4, int(rng.integers(7, 11))):
        dashes = rng.random(size // 3 + 1) < 0.7
        cols = np.repeat(dashes, 3)[:size] & (np.arange(size) % 3 != 2)
        img[row : row + 2, cols] = ink
    return img


def brushed(colour: Colour, rng: np.random.Generator, size: int) -> np.ndarray:
    """Metal: fine streaks along u and broad reflection bands of the surroundings."""
    streaks = ndimage.gaussian_filter1d(rng.standard_normal((size, size)), sigma=size / 6, axis=1, mode="wrap")
    streaks /= max(float(streaks.std()), 1e-12)
    v = np.linspace(0, 1, size, endpoint=False)[:, None]
    bands = np.sin(2 * np.pi * (int(rng.integers(2, 5)) * v + rng.uniform()))
    return _shade(colour, 0.95 + 0.1 * streaks + 0.3 * np.sign(bands) * np.abs(bands) ** 0.5)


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
    """Glass: pale tint with bright vertical reflection streaks and soft refraction-like variation."""
    u = np.linspace(0, 1, size, endpoint=False)[None, :]
    streaks = np.exp(-(((u - rng.uniform(0.1, 0.4)) / 0.03) ** 2)) + 0.7 * np.exp(
        -(((u - rng.uniform(0.55, 0.9)) / 0.05) ** 2)
    )
    return _shade(colour, 0.85 + 0.08 * _smooth_noise(size, size / 10, rng) + 0.35 * streaks)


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
