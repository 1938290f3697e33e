"""The grasp measures of thesis §4.b.1 on analytic shapes whose answers are worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from holigrasp.features.grasp import ANGLE_BINS, ObjectFrame, grasp_measures
from holigrasp.features.shape import convex_hull_volume
from holigrasp.features.stack import Cloud
from holigrasp.grasping.grasps import Grasps, box_masks

pytestmark = pytest.mark.unit
SIZE = np.array([0.06, 0.04, 0.10])  # cuboid sides along x, y, z (m)


def cuboid_surface(size=SIZE, density=4e6, seed=0):
    """Points on the six faces of a cuboid centred at (0, 0, size_z / 2), uniform per area, outward normals."""
    rng = np.random.default_rng(seed)
    points, normals = [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            per_face = int(density * np.prod(np.delete(size, axis)))
            p = rng.uniform(-0.5, 0.5, (per_face, 3)) * size
            p[:, axis] = sign * size[axis] / 2
            n = np.zeros((per_face, 3))
            n[:, axis] = sign
            points.append(p)
            normals.append(n)
    points = np.vstack(points) + [0.0, 0.0, size[2] / 2]
    return Cloud(points, np.vstack(normals), np.zeros((len(points), 2), dtype=np.int64))


def grasp(centre, approach, closing, box):
    return Grasps(np.array([centre], float), np.array([approach], float), np.array([closing], float),
                  np.array([box], float))  # fmt: skip


def measures_of(cloud, g):
    inside = next(box_masks(cloud.points, g))
    return grasp_measures(cloud, inside, g, ObjectFrame.of(cloud.points, convex_hull_volume(cloud.points))), inside


def test_a_centred_side_grasp_on_a_cuboid_grasps_the_slab_it_encloses():
    """From +x, closing along y over the whole depth, 3 cm tall: it holds a 6 × 4 × 3 cm slab, 30 % of the cuboid."""
    cloud = cuboid_surface()
    g = grasp([0.0, 0.0, 0.05], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.06, 0.08, 0.03])
    m, _ = measures_of(cloud, g)
    slab = SIZE[0] * SIZE[1] * 0.03
    assert m["grasped_volume"][0] == pytest.approx(slab, rel=0.05)
    assert m["grasped_volume"][1] == pytest.approx(0.3, rel=0.05)
    assert m["free_volume"][0] == pytest.approx(0.7, rel=0.03)
    np.testing.assert_allclose(m["axis_position"], 0.5, atol=0.02)  # the centre of the cuboid on every axis
    assert m["angle_with_up"][0] == pytest.approx(90.0)


def test_a_top_grasp_on_a_flat_face_peaks_in_the_first_angle_bin():
    """From above onto the top face: the palm normal (+z) is parallel to the face normals, angle 0°.

    The 1 cm deep box also reaches 5 mm down the ±y faces (90°): 12 cm² of top face against 3 cm² of sides.
    """
    cloud = cuboid_surface()
    g = grasp([0.0, 0.0, 0.10], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [0.05, 0.01, 0.03])
    m, inside = measures_of(cloud, g)
    assert inside.sum() > 100
    histogram = m["surface_angle"]
    assert len(histogram) == ANGLE_BINS and histogram.sum() == pytest.approx(1.0)
    assert histogram.argmax() == 0 and histogram[0] == pytest.approx(0.8, abs=0.02)
    assert histogram[ANGLE_BINS // 2] == pytest.approx(0.2, abs=0.02)
    assert m["angle_with_up"][0] == pytest.approx(0.0)
    assert m["axis_position"][0] == pytest.approx(1.0, abs=0.02)  # the main axis (z, pointing up): the top end


def test_a_side_grasp_sees_the_side_faces_at_right_angles_too():
    """From +x with 8 cm depth the box holds the +x face (0°), the ±y faces (90°) and the −x face (180°)."""
    cloud = cuboid_surface()
    g = grasp([0.0, 0.0, 0.05], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.06, 0.08, 0.03])
    histogram = measures_of(cloud, g)[0]["surface_angle"]
    assert set(np.nonzero(histogram)[0]) == {0, ANGLE_BINS // 2, ANGLE_BINS - 1}
    # the faces' areas inside the box: +x and −x 4 × 3 cm each, ±y 6 × 3 cm each
    np.testing.assert_allclose(histogram[[0, ANGLE_BINS // 2, ANGLE_BINS - 1]], [0.2, 0.6, 0.2], atol=0.02)


def test_axis_offset_and_centroid_arm_on_a_cuboid():
    """A side grasp 2 cm right of the centre, 4 cm up: offsets from the middle and gravity's lever worked out by hand.

    The cuboid's axes are z (10 cm, up), x (6 cm), y (4 cm). The centre (0.02, 0, 0.09) sits 0.8 of the way up
    (offset |2·0.9 − 1| = 0.8), at x 0.02 of 0.06 from the middle (offset 2·0.02/0.06 = 2/3) and in the middle of y.
    Closing along y, gravity turns the object about y with the lever along x: 2 cm; over the largest side 0.02/0.10.
    """
    cloud = cuboid_surface()
    g = grasp([0.02, 0.0, 0.09], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.06, 0.04, 0.02])
    m, _ = measures_of(cloud, g)
    np.testing.assert_allclose(m["axis_offset"], [0.8, 2 / 3, 0.0], atol=0.02)
    np.testing.assert_allclose(m["centroid_arm"], [0.02, 0.2], atol=2e-3)
    turned = grasp([0.02, 0.0, 0.09], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.06, 0.04, 0.02])  # closing vertical
    assert measures_of(cloud, turned)[0]["centroid_arm"][0] == pytest.approx(0.0, abs=1e-12)
