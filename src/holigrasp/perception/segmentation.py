"""Object segmentation of a single-object tabletop RGBD frame (thesis §4.f.1).

"Since each image is devoid of clutter it is simple to segment out the object by simply
removing all point cloud points not above the planar surface." The steps:

1. back-project the depth image to a cloud in the camera optical frame;
2. find the support plane with RANSAC (:func:`ransac_plane`, ours: open3d's ``segment_plane``
   runs its iterations on parallel threads and breaks ties between equally good planes in
   thread order, so the same seed gave slightly different inliers from run to run) and refine
   it by least squares on its inliers; orient its normal towards the camera;
3. keep the points between ``min_height_m`` and ``max_height_m`` above the plane;
4. Euclidean clustering (open3d DBSCAN); the largest cluster is the object;
5. express the object in the *support frame*: z along the plane normal, origin the object
   centroid dropped onto the plane, x the camera's x axis projected onto the plane;
6. estimate normals (open3d, hybrid radius search) oriented towards the camera.

Points stay in the image's row-major pixel order throughout (boolean masks, never
``select_by_index``), so every per-point array lines up with the pixel it came from.
A frame that cannot be segmented raises :class:`SegmentationFailure` with a reason code.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from holigrasp.camera import back_project, transform_points
from holigrasp.inliers import plane_inliers, rows
from holigrasp.io.mcap_capture import RGBDFrame
from holigrasp.schema.segment import SegmentParams

REASONS = ("no_depth", "no_plane", "nothing_above_plane", "too_few_points")


class SegmentationFailure(ValueError):
    """The frame cannot be segmented; ``reason`` is one of :data:`REASONS`."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason


@dataclass(frozen=True)
class SegmentedObject:
    """The object's points in the support frame (z up, table at z = 0).

    points (N, 3) m; colours (N, 3) uint8; normals (N, 3) unit, towards the camera;
    pixels (N, 2) int (u, v); camera_in_support (4, 4) the camera's pose in the support frame
    (maps optical-frame coordinates to support coordinates); plane_inlier_fraction: share of
    valid-depth pixels on the support plane.
    """

    points: np.ndarray
    colours: np.ndarray
    normals: np.ndarray
    pixels: np.ndarray
    camera_in_support: np.ndarray
    plane_inlier_fraction: float


def fit_plane(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares plane ``n·p + d = 0`` through (N, 3) points: unit normal and offset."""
    centre = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - centre, full_matrices=False)
    normal = vt[-1]
    return normal, -float(normal @ centre)


def support_frame(normal: np.ndarray, offset: float, object_points: np.ndarray) -> np.ndarray:
    """(4, 4) camera pose in the support frame of the plane ``normal·p + offset = 0`` (camera frame)."""
    centroid = object_points.mean(axis=0)
    origin = centroid - (normal @ centroid + offset) * normal
    x = np.array([1.0, 0.0, 0.0]) - normal[0] * normal  # camera x projected onto the plane
    if np.linalg.norm(x) < 1e-6:
        x = np.array([0.0, 1.0, 0.0]) - normal[1] * normal
    x /= np.linalg.norm(x)
    y = np.cross(normal, x)
    rot = np.stack([x, y, normal])  # rows: support axes in camera coordinates
    transform = np.eye(4)
    transform[:3, :3] = rot
    transform[:3, 3] = -rot @ origin
    return transform


def ransac_plane(points: np.ndarray, threshold: float, iterations: int, rng: np.random.Generator) -> np.ndarray:
    """(N,) bool inliers of the plane, through 3 random points, with the most points within ``threshold`` metres.

    ``iterations`` planes are drawn from ``rng``; the first plane with the highest count wins, so
    the result depends on the seed alone. Degenerate (collinear) triples are skipped. The counts
    are one compiled pass per plane over the points (:func:`holigrasp.inliers.plane_inliers`): no
    (N, planes) temporaries, which made this the segment stage's cost (2–3 s a frame of 300k points).
    """
    triples = rng.integers(0, len(points), size=(iterations, 3))
    a, b, c = points[triples[:, 0]], points[triples[:, 1]], points[triples[:, 2]]
    normals = np.cross(b - a, c - a)
    lengths = np.linalg.norm(normals, axis=1)
    valid = lengths > 1e-12
    if not valid.any():
        return np.zeros(len(points), dtype=bool)
    normals = normals[valid] / lengths[valid, None]
    offsets = -(normals * a[valid]).sum(1)
    counts = plane_inliers(rows(points), normals, offsets, float(threshold))
    best = int(np.argmax(counts))
    return np.abs(points @ normals[best] + offsets[best]) < threshold


def segment_object(frame: RGBDFrame, params: SegmentParams, seed: int) -> SegmentedObject:
    """Segment the object standing on the support plane of ``frame`` (see module docstring)."""
    points, pixels = back_project(frame.depth, frame.intrinsics)
    if len(points) < params.min_object_points:
        raise SegmentationFailure("no_depth", f"only {len(points)} pixels have depth")
    inliers = ransac_plane(points, params.plane_distance_m, params.plane_iterations, np.random.default_rng(seed))
    inlier_fraction = float(inliers.mean())
    if inlier_fraction < params.min_plane_fraction:
        raise SegmentationFailure(
            "no_plane", f"the best plane holds {inlier_fraction:.1%} of the points (< {params.min_plane_fraction:.0%})"
        )
    normal, offset = fit_plane(points[inliers])
    if offset < 0:  # the camera (origin) must be on the positive side
        normal, offset = -normal, -offset
    height = points @ normal + offset
    above = (height > params.min_height_m) & (height < params.max_height_m)
    if not above.any():
        raise SegmentationFailure(
            "nothing_above_plane", f"no point between {params.min_height_m} and {params.max_height_m} m"
        )
    candidates = np.nonzero(above)[0]
    labels = np.asarray(
        o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points[candidates])).cluster_dbscan(
            eps=params.dbscan_eps_m, min_points=params.dbscan_min_points
        )
    )
    if (labels >= 0).sum() == 0:
        raise SegmentationFailure("too_few_points", f"DBSCAN found no cluster among {len(candidates)} points")
    largest = int(np.argmax(np.bincount(labels[labels >= 0])))
    keep = np.sort(candidates[labels == largest])
    if len(keep) < params.min_object_points:
        raise SegmentationFailure(
            "too_few_points", f"the object cluster has {len(keep)} points (< {params.min_object_points})"
        )

    transform = support_frame(normal, offset, points[keep])
    object_points = transform_points(transform, points[keep])
    camera_position = transform[:3, 3]  # camera origin in the support frame
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(object_points))
    pcd.estimate_normals(
        o3d.geometry.KDTreeSearchParamHybrid(radius=params.normal_radius_m, max_nn=params.normal_max_nn)
    )
    pcd.orient_normals_towards_camera_location(camera_position)
    u, v = pixels[keep, 0], pixels[keep, 1]
    return SegmentedObject(
        points=object_points,
        colours=frame.rgb[v, u],
        normals=np.asarray(pcd.normals),
        pixels=pixels[keep],
        camera_in_support=transform,
        plane_inlier_fraction=float(inlier_fraction),
    )


def mask_iou(pixels: np.ndarray, mask: np.ndarray) -> float:
    """Intersection over union of the pixels (N, 2) of a cloud and a boolean (H, W) mask."""
    cloud = np.zeros(mask.shape, dtype=bool)
    cloud[pixels[:, 1], pixels[:, 0]] = True
    union = (cloud | mask).sum()
    return float((cloud & mask).sum() / union) if union else 0.0
