"""Shape primitives and volume on analytic shapes (worked out in each test)."""

from __future__ import annotations

import numpy as np
import pytest

from holigrasp.features.shape import convex_hull_volume, fit_primitives

pytestmark = pytest.mark.unit
RNG = np.random.default_rng(42)


def visible_cylinder(r=0.04, h=0.15, n=3000):
    """The camera-facing half of a cylinder's side: normals are the radial directions."""
    t = RNG.uniform(-np.pi / 2, np.pi / 2, n)
    z = RNG.uniform(0, h, n)
    return np.stack([r * np.cos(t), r * np.sin(t), z], 1), np.stack([np.cos(t), np.sin(t), 0 * t], 1)


def visible_sphere(r=0.05, n=3000):
    v = RNG.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    v[:, 0] = np.abs(v[:, 0])
    return r * v, v


def visible_box(dims=(0.2, 0.1, 0.3), n_face=1000):
    """Three faces (+x, +y, +z) of a box of side lengths ``dims``."""
    dims = np.array(dims)
    points, normals = [], []
    for axis in range(3):
        p = RNG.uniform(-0.5, 0.5, (n_face, 3)) * dims
        p[:, axis] = dims[axis] / 2
        nrm = np.zeros((n_face, 3))
        nrm[:, axis] = 1.0
        points.append(p)
        normals.append(nrm)
    return np.vstack(points), np.vstack(normals)


def fit(points, normals):
    noisy = points + RNG.normal(0, 0.001, points.shape)  # 1 mm sensor noise
    return fit_primitives(noisy, normals, iterations=300, distance=0.004, max_points=3000, rng=np.random.default_rng(0))


@pytest.mark.parametrize(
    "shape, make", [("cylinder", visible_cylinder), ("sphere", visible_sphere), ("box", visible_box)]
)
def test_each_shape_scores_highest_as_itself(shape, make):
    result = fit(*make())
    assert result.best == shape
    assert result.scores[shape] > 0.8
    assert all(result.scores[shape] > result.scores[other] + 0.2 for other in result.scores if other != shape)


def test_box_dimensions_within_5_percent():
    result = fit(*visible_box((0.2, 0.1, 0.3)))
    np.testing.assert_allclose(result.dimensions, (0.3, 0.2, 0.1), rtol=0.05)
    assert result.elongation == pytest.approx((0.2 / 0.3, 0.1 / 0.3), rel=0.07)


def test_cylinder_and_sphere_dimensions():
    np.testing.assert_allclose(fit(*visible_cylinder(0.04, 0.15)).dimensions, (0.15, 0.08, 0.08), rtol=0.05)
    np.testing.assert_allclose(fit(*visible_sphere(0.05)).dimensions, (0.1, 0.1, 0.1), rtol=0.05)


def test_cylinder_with_a_handle_keeps_the_body_dimensions():
    body, normals = visible_cylinder(0.04, 0.1)
    handle = np.stack([np.full(300, 0.07), RNG.uniform(-0.005, 0.005, 300), RNG.uniform(0.02, 0.08, 300)], 1)
    result = fit(np.vstack([body, handle]), np.vstack([normals, np.tile([1.0, 0, 0], (300, 1))]))
    assert result.best == "cylinder"
    np.testing.assert_allclose(result.dimensions[1:], (0.08, 0.08), rtol=0.05)


def test_convex_hull_volume_of_a_sphere_within_5_percent():
    v = RNG.normal(size=(5000, 3))
    sphere = 0.05 * v / np.linalg.norm(v, axis=1, keepdims=True)
    assert convex_hull_volume(sphere) == pytest.approx(4 / 3 * np.pi * 0.05**3, rel=0.05)


def test_convex_hull_volume_of_degenerate_clouds():
    assert convex_hull_volume(np.zeros((3, 3))) == 0.0
    flat = np.c_[RNG.uniform(size=(100, 2)), np.zeros(100)]
    assert convex_hull_volume(flat) == pytest.approx(0.0, abs=1e-6)  # joggled, not an error
