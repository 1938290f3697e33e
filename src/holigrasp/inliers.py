"""Compiled RANSAC inlier counts: how many points lie within a distance of each hypothesis (plane, cylinder, sphere).

RANSAC scores every hypothesis by its inliers; written with NumPy that is an (H, N) array of
distances per primitive, which for the segment stage's 500 planes over a 300k-point frame, or the
grasp features' three primitives on each of 500 grasp boxes a query, costs more than everything
else. These loops form each distance on the fly and keep only the count: one pass, no temporaries.
A hypothesis with non-finite parameters counts 0 (its distances are NaN). Points come as (3, N)
rows x, y, z; the distances are those of :mod:`holigrasp.features.shape` and
:func:`holigrasp.perception.segmentation.ransac_plane`, summed in a fixed order, so the counts are
deterministic and equal NumPy's except for a point within rounding of the threshold.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def plane_inliers(xyz: np.ndarray, normals: np.ndarray, offsets: np.ndarray, distance: float) -> np.ndarray:
    """(H,) points with |n_h · p + d_h| < ``distance``; ``normals`` (H, 3) unit, ``offsets`` (H,)."""
    x, y, z = xyz[0], xyz[1], xyz[2]
    counts = np.zeros(len(offsets), dtype=np.int64)
    for h in range(len(offsets)):
        a, b, c, d = normals[h, 0], normals[h, 1], normals[h, 2], offsets[h]
        count = 0
        for i in range(x.shape[0]):
            if abs(x[i] * a + y[i] * b + z[i] * c + d) < distance:
                count += 1
        counts[h] = count
    return counts


@numba.njit(cache=True, nogil=True)
def cylinder_inliers(xyz: np.ndarray, centres: np.ndarray, axes: np.ndarray, radii: np.ndarray,
                     distance: float) -> np.ndarray:  # fmt: skip
    """(H,) points whose distance to the axis line (``centres`` (H, 3), unit ``axes`` (H, 3)) is within
    ``distance`` of ``radii`` (H,)."""
    x, y, z = xyz[0], xyz[1], xyz[2]
    counts = np.zeros(len(radii), dtype=np.int64)
    for h in range(len(radii)):
        cx, cy, cz = centres[h, 0], centres[h, 1], centres[h, 2]
        ax, ay, az = axes[h, 0], axes[h, 1], axes[h, 2]
        r = radii[h]
        count = 0
        for i in range(x.shape[0]):
            px, py, pz = x[i] - cx, y[i] - cy, z[i] - cz
            t = px * ax + py * ay + pz * az
            qx, qy, qz = px - t * ax, py - t * ay, pz - t * az
            if abs(math.sqrt(qx * qx + qy * qy + qz * qz) - r) < distance:
                count += 1
        counts[h] = count
    return counts


@numba.njit(cache=True, nogil=True)
def sphere_inliers(xyz: np.ndarray, centres: np.ndarray, radii: np.ndarray, distance: float) -> np.ndarray:
    """(H,) points whose distance to ``centres`` (H, 3) is within ``distance`` of ``radii`` (H,)."""
    x, y, z = xyz[0], xyz[1], xyz[2]
    counts = np.zeros(len(radii), dtype=np.int64)
    for h in range(len(radii)):
        cx, cy, cz, r = centres[h, 0], centres[h, 1], centres[h, 2], radii[h]
        count = 0
        for i in range(x.shape[0]):
            px, py, pz = x[i] - cx, y[i] - cy, z[i] - cz
            if abs(math.sqrt(px * px + py * py + pz * pz) - r) < distance:
                count += 1
        counts[h] = count
    return counts


def rows(points: np.ndarray) -> np.ndarray:
    """(3, N) float64 contiguous x, y, z rows of (N, 3) points, the kernels' layout."""
    return np.ascontiguousarray(np.asarray(points, dtype=np.float64).T)
