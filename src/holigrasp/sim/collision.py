"""Collision geometry for grasping: each part as convex pieces, so a mug's handle does not close up.

Rendering gives an object one collision hull (it only has to rest on the table). A gripper,
though, must fit through a handle's loop or between a hook's arms, so for grasp execution every
part is its own convex hull, and a part that is far from convex — its volume below
``CONVEX_ENOUGH`` of its hull's, as a loop handle, a hook, a hollow cup — is split into
``pieces`` patches by k-means on ``SAMPLES`` points spread evenly over its surface (not on its
vertices: a surface of revolution has vertices only on its profile's rings, and a ring's hull is
flat), each patch's hull one convex piece. Sampling and k-means are deterministic (a fixed seed,
farthest-point initialisation from the first sample, a fixed number of Lloyd iterations), so the
decomposition of an instance is the same in every run, on every machine.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, QhullError, cKDTree

CONVEX_ENOUGH = 0.6
SAMPLES = 3000
LLOYD_ITERATIONS = 25


def _farthest_points(points: np.ndarray, k: int) -> np.ndarray:
    chosen = [0]
    distance = np.linalg.norm(points - points[0], axis=1)
    for _ in range(1, k):
        chosen.append(int(np.argmax(distance)))
        distance = np.minimum(distance, np.linalg.norm(points - points[chosen[-1]], axis=1))
    return points[chosen]


def kmeans_labels(points: np.ndarray, k: int) -> np.ndarray:
    """(N,) cluster of each point: Lloyd's k-means from farthest-point centres (deterministic)."""
    centres = _farthest_points(points, min(k, len(points)))
    labels = np.zeros(len(points), dtype=int)
    for _ in range(LLOYD_ITERATIONS):
        labels = cKDTree(centres).query(points)[1]
        centres = np.stack([points[labels == c].mean(0) if (labels == c).any() else centres[c]
                            for c in range(len(centres))])  # fmt: skip
    return labels


def convex_pieces(mesh: trimesh.Trimesh, pieces: int) -> list[np.ndarray]:
    """Vertex arrays of the convex pieces of one part (its hull if it is convex enough)."""
    hull = mesh.convex_hull
    if hull.volume > 0 and abs(mesh.volume) / hull.volume >= CONVEX_ENOUGH:
        return [hull.vertices]
    points, _ = trimesh.sample.sample_surface(mesh, SAMPLES, seed=0)
    labels = kmeans_labels(points, pieces)
    out = []
    for c in np.unique(labels):
        chunk = points[labels == c]
        if len(chunk) < 4:
            continue
        try:
            out.append(chunk[ConvexHull(chunk).vertices])
        except QhullError:  # a flat chunk: no volume to collide with
            continue
    return out or [hull.vertices]
