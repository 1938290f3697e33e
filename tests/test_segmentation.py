"""Segmentation: support plane, object cluster, support frame, normals, and each failure reason."""

from __future__ import annotations

import numpy as np
import pytest

from holigrasp.camera import Intrinsics, look_at
from holigrasp.io.mcap_capture import RGBDFrame
from holigrasp.perception.segmentation import SegmentationFailure, mask_iou, ransac_plane, segment_object
from test_camera import cylinder_instance, render_ideal

from conftest import TEST_PARAMS

pytestmark = pytest.mark.unit
INTR = Intrinsics.tiny_renderer(160, 120, 131.25)


def params(**changes):
    from holigrasp.params import load_params

    return load_params(TEST_PARAMS).segment.model_copy(update=changes)


def plane_depth(intr: Intrinsics, pose: np.ndarray) -> np.ndarray:
    """Depth (along the optical axis) of the plane z = 0 seen from ``pose``; 0 where a ray misses it."""
    u, v = np.meshgrid(np.arange(intr.width), np.arange(intr.height))
    rays = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones(u.shape)], -1)
    world = rays @ pose[:3, :3].T
    t = -pose[2, 3] / world[..., 2]
    return np.where(world[..., 2] < 0, t, 0.0).astype(np.float32)


def frame_from_depth(depth: np.ndarray) -> RGBDFrame:
    rgb = np.full((*depth.shape, 3), 128, dtype=np.uint8)
    return RGBDFrame(rgb, depth, INTR, 0)


POSE = look_at(np.array([0.6, 0.0, 0.5]), np.array([0.0, 0.0, 0.0]))


@pytest.mark.integration
def test_rendered_cylinder_is_segmented_in_the_support_frame():
    intr = Intrinsics.tiny_renderer(320, 240, 262.5)
    frame, pose = render_ideal(cylinder_instance(0.04, 0.1), intr, [0.5, 0.2, 0.45], [0.0, 0.0, 0.05])
    rgbd = RGBDFrame(frame.rgb, frame.depth, intr, 0, pose, frame.part_ids > 0, frame.part_ids)
    obj = segment_object(rgbd, params(), seed=1)
    assert mask_iou(obj.pixels, rgbd.mask) > 0.9
    assert obj.points[:, 2].min() > 0.0 and obj.points[:, 2].max() == pytest.approx(0.1, abs=0.004)
    # the support frame is the world frame up to a rotation about z and a shift in x, y
    world_from_support = pose @ np.linalg.inv(obj.camera_in_support)
    np.testing.assert_allclose(world_from_support[:3, 2], [0.0, 0.0, 1.0], atol=2e-3)
    assert world_from_support[2, 3] == pytest.approx(0.0, abs=5e-4)
    camera = obj.camera_in_support[:3, 3]
    assert ((obj.normals * (camera - obj.points)).sum(1) > 0).all()  # normals face the camera
    np.testing.assert_allclose(np.linalg.norm(obj.normals, axis=1), 1.0, atol=1e-6)
    order = obj.pixels[:, 1] * intr.width + obj.pixels[:, 0]
    assert (np.diff(order) > 0).all()  # row-major pixel order is kept
    np.testing.assert_array_equal(obj.colours, frame.rgb[obj.pixels[:, 1], obj.pixels[:, 0]])


def test_support_plane_height_is_zero():
    depth = plane_depth(INTR, POSE)
    box = np.zeros(depth.shape, bool)
    box[50:70, 70:90] = True
    depth_obj = depth.copy()
    depth_obj[box] *= 0.9  # a patch standing in front of the plane
    obj = segment_object(frame_from_depth(depth_obj), params(min_object_points=20), seed=0)
    assert mask_iou(obj.pixels, box) > 0.9


@pytest.mark.parametrize(
    "make, reason",
    [
        (lambda: np.zeros((120, 160), np.float32), "no_depth"),
        (lambda: np.random.default_rng(0).uniform(0.5, 2.0, (120, 160)).astype(np.float32), "no_plane"),
        (lambda: plane_depth(INTR, POSE), "nothing_above_plane"),
    ],
)
def test_failure_reasons(make, reason):
    with pytest.raises(SegmentationFailure) as info:
        segment_object(frame_from_depth(make()), params(), seed=0)
    assert info.value.reason == reason


def test_too_few_points():
    depth = plane_depth(INTR, POSE)
    depth[60:63, 80:83] *= 0.9  # a 9-pixel speck
    with pytest.raises(SegmentationFailure) as info:
        segment_object(frame_from_depth(depth), params(dbscan_min_points=3), seed=0)
    assert info.value.reason == "too_few_points"


def test_mask_iou():
    mask = np.zeros((10, 10), bool)
    mask[:, :5] = True
    pixels = np.array([(u, v) for v in range(10) for u in range(3, 8)])
    assert mask_iou(pixels, mask) == pytest.approx(20 / 80)


def test_ransac_plane_finds_an_analytic_plane_reproducibly():
    """A tilted plane z = 0.1 x + 0.8 with 3 mm noise under a blob of clutter; open3d as the peer."""
    import open3d as o3d

    rng = np.random.default_rng(4)
    xy = rng.uniform(-0.5, 0.5, size=(8000, 2))
    plane = np.c_[xy, 0.1 * xy[:, 0] + 0.8 + rng.normal(0, 0.003, 8000)]
    clutter = rng.normal([0.0, 0.0, 0.65], 0.05, size=(2000, 3))
    points = np.r_[plane, clutter]
    inliers = ransac_plane(points, 0.006, 300, np.random.default_rng(7))
    assert inliers[:8000].mean() > 0.9 and inliers[8000:].mean() < 0.05
    np.testing.assert_array_equal(inliers, ransac_plane(points, 0.006, 300, np.random.default_rng(7)))
    o3d.utility.random.seed(7)
    _, peer = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points)).segment_plane(0.006, 3, 300)
    assert abs(int(inliers.sum()) - len(peer)) < 0.02 * len(peer)
