"""Global shape features (thesis §4.b): volume, shape primitives, dimensions, elongation.

* Volume: the convex hull of the partial cloud (``scipy.spatial.ConvexHull`` with joggle,
  which always returns a volume; open3d's hull is not always watertight).
* Shape primitive: RANSAC (Alg. 2) fits of a cylinder, a sphere and a box; each primitive's
  *similarity score* is the share of points within ``distance`` of its surface. Cylinder and
  sphere hypotheses come from two points with their normals (the axis is ``n1 × n2``; the
  centre the closest point of the two normal lines). The box follows Alg. 3: a first plane by
  RANSAC, a second one constrained orthogonal to it on the remaining points, the third normal
  ``n3 = n1 × n2``; its extents are the 1st–99th percentile ranges of the cloud along the
  three normals.
* Dimensions: the side lengths of the best-scoring primitive (robust to handles), sorted
  largest first; elongation: the two minor/major ratios.

Hypotheses are scored by the compiled inlier counts of :mod:`holigrasp.inliers` on a seeded
subsample of the cloud.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from holigrasp.inliers import cylinder_inliers, plane_inliers, rows, sphere_inliers

PRIMITIVES = ("cylinder", "sphere", "box")
MIN_RADIUS_M, MAX_RADIUS_M = 0.003, 0.5


@dataclass(frozen=True)
class PrimitiveFit:
    """Scores of the three primitives (share of inliers) and the dimensions of the best one (m)."""

    scores: dict[str, float]
    best: str
    dimensions: tuple[float, float, float]  # sorted, largest first

    @property
    def elongation(self) -> tuple[float, float]:
        d1, d2, d3 = self.dimensions
        return (d2 / d1, d3 / d1) if d1 > 0 else (0.0, 0.0)


def convex_hull_volume(points: np.ndarray) -> float:
    """Volume (m³) of the convex hull of (N, 3) points; 0 for fewer than 4 points."""
    if len(points) < 4:
        return 0.0
    try:
        return float(ConvexHull(points, qhull_options="QJ").volume)
    except QhullError:
        return 0.0


def _closest_points(p1: np.ndarray, d1: np.ndarray, p2: np.ndarray, d2: np.ndarray) -> np.ndarray:
    """Midpoints of the closest points of line pairs p1 + t d1 and p2 + s d2, (H, 3)."""
    w = p1 - p2
    a, b, c = (d1 * d1).sum(1), (d1 * d2).sum(1), (d2 * d2).sum(1)
    d, e = (d1 * w).sum(1), (d2 * w).sum(1)
    denom = np.where(np.abs(a * c - b * b) < 1e-12, np.nan, a * c - b * b)
    t = (b * e - c * d) / denom
    s = (a * e - b * d) / denom
    return 0.5 * ((p1 + t[:, None] * d1) + (p2 + s[:, None] * d2))


def _pairs(n: int, count: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    i = rng.integers(0, n, count)
    j = (i + rng.integers(1, n, count)) % n  # never the same point twice
    return i, j


def _best(inlier_counts: np.ndarray) -> int:
    return int(np.nanargmax(np.where(np.isfinite(inlier_counts), inlier_counts, -1)))


def fit_cylinder(points, normals, iterations, distance, rng):
    """Best cylinder: (inlier share, centre, unit axis, radius)."""
    i, j = _pairs(len(points), iterations, rng)
    axis = np.cross(normals[i], normals[j])
    norm = np.linalg.norm(axis, axis=1)
    axis = axis / np.where(norm > 1e-3, norm, np.nan)[:, None]
    centre = _closest_points(points[i], normals[i], points[j], normals[j])

    def radial(p, c, a):
        rel = p - c
        return np.linalg.norm(rel - (rel * a).sum(-1, keepdims=True) * a, axis=-1)

    radius = 0.5 * (radial(points[i], centre, axis) + radial(points[j], centre, axis))
    valid = np.isfinite(radius) & (radius > MIN_RADIUS_M) & (radius < MAX_RADIUS_M)
    counts = np.where(valid, cylinder_inliers(rows(points), centre, axis, radius, distance), np.nan)
    k = _best(counts)
    return (float(counts[k]) / len(points) if valid[k] else 0.0), centre[k], axis[k], float(radius[k])


def fit_sphere(points, normals, iterations, distance, rng):
    """Best sphere: (inlier share, centre, radius)."""
    i, j = _pairs(len(points), iterations, rng)
    centre = _closest_points(points[i], normals[i], points[j], normals[j])
    radius = 0.5 * (np.linalg.norm(points[i] - centre, axis=1) + np.linalg.norm(points[j] - centre, axis=1))
    valid = np.isfinite(radius) & (radius > MIN_RADIUS_M) & (radius < MAX_RADIUS_M)
    counts = np.where(valid, sphere_inliers(rows(points), centre, radius, distance), np.nan)
    k = _best(counts)
    return (float(counts[k]) / len(points) if valid[k] else 0.0), centre[k], float(radius[k])


def fit_box(points, iterations, distance, rng, min_share: float = 0.05):
    """Alg. 3: (inlier share, rotation rows n1, n2, n3, centre, extents); share 0 if a face is not found."""
    n = len(points)
    # plane 1: three-point hypotheses
    idx = np.stack([rng.integers(0, n, iterations) for _ in range(3)], 1)
    tri = points[idx]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(normal, axis=1)
    normal = normal / np.where(norm > 1e-9, norm, np.nan)[:, None]
    offset = -(normal * tri[:, 0]).sum(1)
    xyz = rows(points)
    counts = plane_inliers(xyz, normal, offset, distance).astype(float)
    counts[~np.isfinite(norm) | (norm <= 1e-9)] = -1
    k = int(np.argmax(counts))
    n1 = normal[k]
    on_first = np.abs(points @ n1 + offset[k]) < distance
    rest = points[~on_first]
    if on_first.mean() < min_share or len(rest) < 3:
        return 0.0, None, None, None
    # plane 2: orthogonal to n1, two-point hypotheses on the remaining points
    i, j = _pairs(len(rest), iterations, rng)
    n2 = np.cross(n1, rest[j] - rest[i])
    norm = np.linalg.norm(n2, axis=1)
    n2 = n2 / np.where(norm > 1e-9, norm, np.nan)[:, None]
    off2 = -(n2 * rest[i]).sum(1)
    counts = plane_inliers(rows(rest), n2, off2, distance)
    k = int(np.argmax(counts))
    if counts[k] < min_share * n:
        return 0.0, None, None, None
    rot = np.stack([n1, n2[k], np.cross(n1, n2[k])])
    coords = points @ rot.T
    lo, hi = np.percentile(coords, 1, axis=0), np.percentile(coords, 99, axis=0)
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    q = np.abs(coords - centre) - half
    signed = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)
    return float((np.abs(signed) < distance).mean()), rot, centre, 2 * half


def fit_primitives(
    points: np.ndarray, normals: np.ndarray, iterations: int, distance: float, max_points: int, rng: np.random.Generator
) -> PrimitiveFit:
    """RANSAC scores of cylinder, sphere and box and the dimensions of the best (see module)."""
    if len(points) > max_points:
        keep = np.sort(rng.choice(len(points), max_points, replace=False))
        points, normals = points[keep], normals[keep]
    cyl_score, c_centre, c_axis, c_radius = fit_cylinder(points, normals, iterations, distance, rng)
    sph_score, _, s_radius = fit_sphere(points, normals, iterations, distance, rng)
    box_score, rot, _, extents = fit_box(points, iterations, distance, rng)
    scores = {"cylinder": cyl_score, "sphere": sph_score, "box": box_score}
    best = max(PRIMITIVES, key=lambda name: (scores[name], -PRIMITIVES.index(name)))
    if best == "cylinder" and cyl_score > 0:
        rel = points - c_centre
        near = np.abs(np.linalg.norm(rel - np.outer(rel @ c_axis, c_axis), axis=1) - c_radius) < distance
        along = rel[near] @ c_axis
        dims = (float(np.ptp(np.percentile(along, [1, 99]))), 2 * c_radius, 2 * c_radius)
    elif best == "sphere" and sph_score > 0:
        dims = (2 * s_radius,) * 3
    elif best == "box" and box_score > 0:
        dims = tuple(float(v) for v in extents)
    else:  # no primitive found: principal extents
        centred = points - points.mean(0)
        _, _, vt = np.linalg.svd(centred, full_matrices=False)
        dims = tuple(float(np.ptp(centred @ axis)) for axis in vt)
    return PrimitiveFit(scores, best, tuple(sorted(dims, reverse=True)))
