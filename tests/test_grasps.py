"""Grasp boxes against independent geometry: a convex-hull membership test and hand-worked corners."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Delaunay

from holigrasp.grasping.grasps import Grasps, box_masks, invalid_frames, orthonormal_closing

pytestmark = pytest.mark.unit


def random_grasps(rng, n):
    approach = rng.normal(size=(n, 3))
    approach /= np.linalg.norm(approach, axis=1, keepdims=True)
    closing = orthonormal_closing(approach, rng.normal(size=(n, 3)))
    return Grasps(rng.uniform(-0.05, 0.05, (n, 3)), approach, closing, rng.uniform(0.01, 0.08, (n, 3)))


@pytest.mark.parametrize("seed", range(5))
def test_box_masks_agree_with_the_hull_of_the_corners(seed):
    rng = np.random.default_rng(seed)
    grasps = random_grasps(rng, 6 if seed % 2 else 40)  # the direct test and the KD-tree path
    points = rng.uniform(-0.1, 0.1, (4000, 3))
    for mask, corners in zip(box_masks(points, grasps, chunk=4), grasps.corners(), strict=True):
        inside = Delaunay(corners).find_simplex(points) >= 0
        assert (mask == inside).mean() > 0.999  # only points on the faces may differ by rounding


def test_corners_and_palm_of_a_hand_worked_grasp():
    """Approach −z (from above), closing along y: the box is width × height along y × x, depth along z."""
    grasp = Grasps(np.array([[0.0, 0.0, 0.1]]), np.array([[0.0, 0.0, -1.0]]), np.array([[0.0, 1.0, 0.0]]),
                   np.array([[0.06, 0.04, 0.02]]))  # fmt: skip
    corners = grasp.corners()[0]
    np.testing.assert_allclose(corners.min(0), [-0.01, -0.03, 0.08])
    np.testing.assert_allclose(corners.max(0), [0.01, 0.03, 0.12])
    np.testing.assert_allclose(grasp.palm()[0], [0.0, 0.0, 0.12])  # the palm is above, the fingertips below
    rotation = grasp.rotations()[0]
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)


def test_invalid_frames_name_each_bad_row():
    approach = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 2.0], [1.0, 0.0, 0.0]])
    closing = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    problems = invalid_frames(approach, closing)
    assert [row for row, _ in problems] == [1, 2]
    assert "approach vector has norm 2" in problems[0][1] and "not orthogonal" in problems[1][1]


def test_orthonormal_closing_is_unit_orthogonal_and_handles_parallel_preferences():
    approach = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    closing = orthonormal_closing(approach, np.array([[0.3, 1.0, 5.0], [2.0, 0.0, 0.0]]))  # the second is parallel
    np.testing.assert_allclose(np.linalg.norm(closing, axis=1), 1.0)
    np.testing.assert_allclose((closing * approach).sum(1), 0.0, atol=1e-12)
    np.testing.assert_allclose(closing[0], np.array([0.3, 1.0, 0.0]) / np.hypot(0.3, 1.0))
