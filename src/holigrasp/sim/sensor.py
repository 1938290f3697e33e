"""A Kinect v1-like depth-sensor model applied to ideal rendered depth and colour.

The thesis data came from a Kinect: structured light that returns no depth on glass and
metal, noise that grows with distance, and holes and "flying pixels" at object edges. The
model reproduces these effects, each with a parameter in ``params.yaml`` (``render.sensor``):

1. Range: depth outside ``[min_range_m, max_range_m]`` is missing (0).
2. Depth edges (a jump above ``edge_threshold_m`` to a 4-neighbour, on the ideal depth): a
   share ``edge_dropout`` of edge pixels is missing; a share ``flying_pixel`` of the rest takes
   a value drawn uniformly between the nearest and farthest depth of its 3×3 neighbourhood.
3. Axial noise: ``z += N(0, sigma(z)^2)`` with ``sigma(z) = a + b (z - z0)^2`` metres
   (Nguyen, Izadi & Lovell 2012 fit ``a = 0.0012, b = 0.0019, z0 = 0.4`` for Kinect v1).
4. Material dropout: a pixel of material m is missing with probability ``p_m``; holes are
   spatially correlated (white noise blurred by a Gaussian of ``dropout_blob_px``, normalised
   to unit variance and passed through the normal CDF, so the expected hole share is exactly
   ``p_m``).
5. Quantisation in disparity: ``d = f b / z`` is rounded to ``disparity_step_px``, so the
   depth step grows as ``z^2 step / (f b)`` (≈ 2.9 mm at 1 m for f = 525, b = 0.075, 1/8 px).

Colour gets zero-mean Gaussian noise of ``rgb_noise_sigma`` 8-bit levels.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage, special

from holigrasp.schema.render import SensorParams


def axial_sigma(z: np.ndarray, params: SensorParams) -> np.ndarray:
    """Standard deviation (metres) of the axial depth noise at depth ``z`` metres."""
    return params.axial_noise_a + params.axial_noise_b * (z - params.axial_noise_z0) ** 2


def quantise_depth(z: np.ndarray, focal_px: float, baseline_m: float, step_px: float) -> np.ndarray:
    """Round depth to the nearest representable disparity ``f b / z`` (multiples of ``step_px``)."""
    if step_px <= 0:
        return z
    out = np.zeros_like(z)
    valid = z > 0
    fb = focal_px * baseline_m
    disparity = np.round(fb / z[valid] / step_px) * step_px
    out[valid] = np.where(disparity > 0, fb / np.maximum(disparity, step_px), 0.0)
    return out


def depth_edges(depth: np.ndarray, threshold: float) -> np.ndarray:
    """(H, W) bool: pixels whose depth differs from a 4-neighbour by more than ``threshold``."""
    jump = np.zeros(depth.shape, dtype=bool)
    dv = np.abs(np.diff(depth, axis=0)) > threshold
    du = np.abs(np.diff(depth, axis=1)) > threshold
    jump[:-1] |= dv
    jump[1:] |= dv
    jump[:, :-1] |= du
    jump[:, 1:] |= du
    return jump


def correlated_uniform(shape: tuple[int, int], blob_px: float, rng: np.random.Generator) -> np.ndarray:
    """A spatially correlated field with uniform marginals on (0, 1)."""
    field = rng.standard_normal(shape)
    if blob_px > 0:
        field = ndimage.gaussian_filter(field, sigma=blob_px, mode="reflect")
        field /= max(float(field.std()), 1e-12)
    return special.ndtr(field)


def apply_depth_model(
    depth: np.ndarray,
    dropout_probability: np.ndarray,
    params: SensorParams,
    focal_px: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Turn ideal depth into Kinect-like measured depth.

    Parameters
    ----------
    depth : (H, W) float32, ideal depth along the optical axis, metres.
    dropout_probability : (H, W) float, per-pixel material dropout probability p_m.
    params : the ``render.sensor`` section.
    focal_px : focal length in pixels (for the disparity quantisation).
    rng : generator for this capture.

    Returns
    -------
    (H, W) float32 depth in metres, 0 where the sensor returns nothing.
    """
    ideal = depth.astype(np.float64)
    z = ideal.copy()
    valid = (ideal >= params.min_range_m) & (ideal <= params.max_range_m)

    edges = depth_edges(ideal, params.edge_threshold_m) & valid
    u_edge = rng.random(ideal.shape)
    edge_drop = edges & (u_edge < params.edge_dropout)
    flying = edges & ~edge_drop & (u_edge < params.edge_dropout + (1 - params.edge_dropout) * params.flying_pixel)
    if flying.any():
        lo = ndimage.minimum_filter(ideal, size=3)
        hi = ndimage.maximum_filter(ideal, size=3)
        t = rng.random(int(flying.sum()))
        z[flying] = lo[flying] + t * (hi[flying] - lo[flying])

    z = z + rng.standard_normal(z.shape) * axial_sigma(z, params)

    holes = correlated_uniform(ideal.shape, params.dropout_blob_px, rng) < dropout_probability
    in_range = (z >= params.min_range_m) & (z <= params.max_range_m)  # flying pixels may leave it
    keep = valid & in_range & ~edge_drop & ~holes
    z = quantise_depth(np.where(keep, z, 0.0), focal_px, params.baseline_m, params.disparity_step_px)
    return z.astype(np.float32)


def apply_colour_noise(rgb: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """(H, W, 3) uint8 colour with additive Gaussian noise of ``sigma`` levels, clipped."""
    if sigma <= 0:
        return rgb.copy()
    noisy = rgb.astype(np.float64) + rng.standard_normal(rgb.shape) * sigma
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
