"""Lens distortion of a ROS ``CameraInfo`` and undistortion of registered RGBD images.

``plumb_bob`` (D = k1, k2, p1, p2, k3) and ``rational_polynomial`` (D = k1, k2, p1, p2, k3, k4, k5,
k6) are the Brown–Conrady model OpenCV and ROS's ``image_proc`` use: a point (x, y) of the ideal
pinhole image plane (normalised, z = 1) is seen at

    r² = x² + y²,  s = (1 + k1 r² + k2 r⁴ + k3 r⁶) / (1 + k4 r² + k5 r⁴ + k6 r⁶)
    x_d = x s + 2 p1 x y + p2 (r² + 2 x²),  y_d = y s + p1 (r² + 2 y²) + 2 p2 x y

and the pixel is (fx x_d + cx, fy y_d + cy). The formula goes from ideal to distorted, so the
undistorted image is a plain lookup: each output pixel's ideal ray is distorted and the recorded
image sampled there (bilinear for colour, nearest for depth, masks and part ids, whose values must
not be blended across an edge). The output keeps the same camera matrix K. Other models
(``equidistant`` fisheye) with non-zero coefficients are refused: the caller names the file.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from holigrasp.camera import Intrinsics

BROWN_CONRADY = ("plumb_bob", "rational_polynomial")


@dataclass(frozen=True)
class Distortion:
    """A ``CameraInfo``'s ``distortion_model`` and ``d`` as recorded."""

    model: str
    coefficients: tuple[float, ...]

    @property
    def is_identity(self) -> bool:
        """No distortion: every coefficient zero (or none given), whatever the model's name."""
        return not any(self.coefficients)

    @property
    def supported(self) -> bool:
        """Removable here: none, or Brown–Conrady with at most the eight coefficients the formula has."""
        return self.is_identity or (self.model in BROWN_CONRADY and not any(self.coefficients[8:]))


def distort_normalised(x: np.ndarray, y: np.ndarray, distortion: Distortion) -> tuple[np.ndarray, np.ndarray]:
    """Ideal normalised image coordinates → distorted ones (the Brown–Conrady formula above)."""
    d = np.zeros(8)
    d[: min(len(distortion.coefficients), 8)] = distortion.coefficients[:8]
    k1, k2, p1, p2, k3, k4, k5, k6 = d
    r2 = x * x + y * y
    radial = (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)))
    xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
    yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return xd, yd


def source_pixels(intrinsics: Intrinsics, distortion: Distortion) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) float pixel coordinates (u, v) in the recorded image that each undistorted pixel shows."""
    v, u = np.mgrid[0 : intrinsics.height, 0 : intrinsics.width].astype(float)
    x = (u - intrinsics.cx) / intrinsics.fx
    y = (v - intrinsics.cy) / intrinsics.fy
    xd, yd = distort_normalised(x, y, distortion)
    return intrinsics.fx * xd + intrinsics.cx, intrinsics.fy * yd + intrinsics.cy


def remap(image: np.ndarray, u: np.ndarray, v: np.ndarray, nearest: bool) -> np.ndarray:
    """``image`` sampled at pixel coordinates (u, v); outside the image (and for no-data depth) gives 0.

    ``nearest`` takes the closest pixel (depth, masks, ids); otherwise bilinear interpolation of the
    four neighbours (the outer half pixel clamped to the edge), rounded back to the image's integer type.
    """
    height, width = image.shape[:2]
    if nearest:
        ui, vi = np.rint(u).astype(int), np.rint(v).astype(int)
        inside = (ui >= 0) & (ui < width) & (vi >= 0) & (vi < height)
        out = np.zeros_like(image)
        out[inside] = image[vi[inside], ui[inside]]
        return out
    inside = (u >= -0.5) & (u <= width - 0.5) & (v >= -0.5) & (v <= height - 0.5)  # within the outer pixels
    u, v = np.clip(u, 0, width - 1), np.clip(v, 0, height - 1)
    u0c, v0c = np.minimum(np.floor(u).astype(int), width - 2), np.minimum(np.floor(v).astype(int), height - 2)
    a, b = (u - u0c)[..., None], (v - v0c)[..., None]
    pixels = image.astype(float).reshape(height, width, -1)
    top = pixels[v0c, u0c] * (1 - a) + pixels[v0c, u0c + 1] * a
    bottom = pixels[v0c + 1, u0c] * (1 - a) + pixels[v0c + 1, u0c + 1] * a
    value = np.where(inside[..., None], top * (1 - b) + bottom * b, 0.0).reshape(image.shape)
    if np.issubdtype(image.dtype, np.integer):
        value = np.clip(np.rint(value), np.iinfo(image.dtype).min, np.iinfo(image.dtype).max)
    return value.astype(image.dtype)
