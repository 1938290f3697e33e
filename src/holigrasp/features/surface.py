"""Local surface shape: Fast Point Feature Histograms (Rusu et al. 2009) at several radii.

open3d's ``compute_fpfh_feature`` on the object cloud with its normals, a hybrid
(radius, max_nn) neighbourhood; the 33-bin descriptor of every point is later encoded with a
k-means codebook per radius (bag of words, thesis §4.b).
"""

from __future__ import annotations

import numpy as np
import open3d as o3d


def fpfh(points: np.ndarray, normals: np.ndarray, radius: float, max_nn: int) -> np.ndarray:
    """(N, 33) float32 FPFH descriptors of every point."""
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud.normals = o3d.utility.Vector3dVector(normals)
    feature = o3d.pipelines.registration.compute_fpfh_feature(
        cloud, o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=max_nn)
    )
    return np.asarray(feature.data, dtype=np.float32).T.copy()
