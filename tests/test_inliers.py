"""The compiled RANSAC inlier counts against the same distances written with NumPy, on random hypotheses."""

from __future__ import annotations

import numpy as np

from holigrasp.inliers import cylinder_inliers, plane_inliers, rows, sphere_inliers

RNG = np.random.default_rng(11)
POINTS = RNG.uniform(-0.2, 0.2, size=(4000, 3))
CENTRES = POINTS[RNG.integers(0, 4000, 30)]
UNIT = RNG.normal(size=(30, 3))
UNIT /= np.linalg.norm(UNIT, axis=1, keepdims=True)
RADII = RNG.uniform(0.02, 0.15, 30)
NAN_ROW = np.full(3, np.nan)


def test_plane_counts_equal_numpys():
    offsets = -(UNIT * CENTRES).sum(1)
    expected = (np.abs(POINTS @ UNIT.T + offsets) < 0.01).sum(0)
    np.testing.assert_array_equal(plane_inliers(rows(POINTS), UNIT, offsets, 0.01), expected)


def test_cylinder_counts_equal_numpys():
    rel = POINTS[None] - CENTRES[:, None]
    radial = np.linalg.norm(rel - (rel * UNIT[:, None]).sum(-1, keepdims=True) * UNIT[:, None], axis=-1)
    expected = (np.abs(radial - RADII[:, None]) < 0.005).sum(1)
    np.testing.assert_array_equal(cylinder_inliers(rows(POINTS), CENTRES, UNIT, RADII, 0.005), expected)


def test_sphere_counts_equal_numpys():
    distance = np.linalg.norm(POINTS[None] - CENTRES[:, None], axis=-1)
    expected = (np.abs(distance - RADII[:, None]) < 0.005).sum(1)
    np.testing.assert_array_equal(sphere_inliers(rows(POINTS), CENTRES, RADII, 0.005), expected)


def test_a_hypothesis_with_nan_parameters_has_no_inliers():
    xyz = rows(POINTS)
    assert plane_inliers(xyz, NAN_ROW[None], np.zeros(1), 0.01)[0] == 0
    assert cylinder_inliers(xyz, CENTRES[:1], NAN_ROW[None], RADII[:1], 0.01)[0] == 0
    assert sphere_inliers(xyz, NAN_ROW[None], RADII[:1], 0.01)[0] == 0
