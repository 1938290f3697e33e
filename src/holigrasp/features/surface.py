"""Local surface shape: Fast Point Feature Histograms (Rusu et al. 2009) at several radii.

The thesis (§4.b) computes each FPFH over "the points contained in a ball of radius r around
the point", at r = 1, 3 and 5 cm, and finds the 5 cm one the most telling for rolling because
it "describes curvature over longer distances". open3d's ``compute_fpfh_feature`` takes a
hybrid neighbourhood: at most ``max_nn`` nearest points within r. On a dense cloud (the
simulated sensor's is about 1.6 mm apart) the 100 nearest points all lie within about 6 mm,
so a bare call gives the same ball at every radius: the 3 and 5 cm descriptors of a cup came
out identical to the last bit.

So the radius is honoured by sampling the ball, as open3d's and PCL's registration pipelines
do: the FPFH at radius r is computed on the cloud voxelised at edge ``voxel_fraction × r``
(each occupied voxel represented by its member point nearest the voxel's centroid, so the
normal is a measured one, never an average), where the ball of radius r holds about sixty
representatives (the default 0.25; ``max_nn`` then binds for under 5 % of them). Every point
takes the descriptor of its voxel's representative: the points of one voxel (an edge of a
quarter of the radius) share their FPFH. The cost falls with the radius instead of staying
that of ``max_nn`` neighbours per point: about a quarter of the bare calls' on the default run.
"""

from __future__ import annotations

import numpy as np
import open3d as o3d

FPFH_BINS = 33


def voxel_representatives(points: np.ndarray, voxel: float) -> tuple[np.ndarray, np.ndarray]:
    """Each occupied voxel's representative point and every point's voxel.

    Voxels are cubes of edge ``voxel`` (m) on a grid anchored at the cloud's minimum corner,
    numbered in the order of their (x, y, z) grid index. A voxel's representative is its member
    nearest the members' centroid (ties: the lower index).

    Returns
    -------
    representatives : (M,) int, index into ``points`` of voxel j's representative.
    voxel_of_point : (N,) int, each point's voxel j.
    """
    cells = np.floor((points - points.min(axis=0)) / voxel).astype(np.int64)
    keys = np.ravel_multi_index(cells.T, cells.max(axis=0) + 1)
    _, voxel_of_point, counts = np.unique(keys, return_inverse=True, return_counts=True)
    centroids = (
        np.stack([np.bincount(voxel_of_point, weights=points[:, k], minlength=len(counts)) for k in range(3)], axis=1)
        / counts[:, None]
    )
    distance = ((points - centroids[voxel_of_point]) ** 2).sum(axis=1)
    order = np.lexsort((distance, voxel_of_point))
    first = np.ones(len(order), dtype=bool)
    first[1:] = voxel_of_point[order[1:]] != voxel_of_point[order[:-1]]
    return order[first], voxel_of_point


def fpfh(points: np.ndarray, normals: np.ndarray, radius: float, max_nn: int, voxel_fraction: float) -> np.ndarray:
    """(N, 33) float32 FPFH of every point over the ball of ``radius`` m, sampled at ``voxel_fraction × radius``.

    ``points`` and ``normals`` are (N, 3); see the module docstring for the sampling.
    """
    if len(points) == 0:
        return np.empty((0, FPFH_BINS), dtype=np.float32)
    representatives, voxel_of_point = voxel_representatives(points, voxel_fraction * radius)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points[representatives]))
    cloud.normals = o3d.utility.Vector3dVector(normals[representatives])
    feature = o3d.pipelines.registration.compute_fpfh_feature(
        cloud, o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=max_nn)
    )
    return np.asarray(feature.data, dtype=np.float32).T[voxel_of_point]
