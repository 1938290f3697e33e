"""Camera geometry: poses, the TinyRenderer pixel convention, and metric back-projection."""

from __future__ import annotations

import numpy as np
import pytest

from holigrasp.camera import Intrinsics, back_project, look_at, spherical_eye, transform_points
from holigrasp.catalogue.catalogue import Instance, PartSpec
from holigrasp.sim.scene import Light, Scene

LIGHT = Light(direction=(0.3, 0.2, 1.0), ambient=0.5, diffuse=0.5, specular=0.1, shadow=False)
TEXTURES = {"plastic": "speckle", "wood": "grain"}


def cylinder_instance(radius: float, height: float) -> Instance:
    """An open cup with vertical walls: a cylinder of known radius (template ``vessel``)."""
    shape = {"radius_bottom": radius, "radius_top": radius, "height": height, "wall": 0.004}
    return Instance("test_cylinder_00", "test_cylinder", 0, "vessel", shape,
                    (PartSpec(1, "body", "plastic", (200, 60, 60)),), frozenset(), {"upright": 1.0})  # fmt: skip


def render_ideal(instance: Instance, intr: Intrinsics, eye, target):
    with Scene(1 / 240) as scene:
        scene.add_support((128, 128, 128), "speckle", np.random.default_rng(0))
        scene.add_object(instance, TEXTURES, np.array([0.0, 0.0, 0.0, 1.0]), np.random.default_rng(1))
        scene.settle(120)
        pose = look_at(np.asarray(eye), np.asarray(target))
        return scene.render(intr, pose, 0.1, 6.0, LIGHT), pose


@pytest.mark.unit
def test_look_at_is_a_right_handed_optical_frame():
    pose = look_at(np.array([1.0, 0.5, 0.8]), np.array([0.0, 0.0, 0.1]))
    rot = pose[:3, :3]
    np.testing.assert_allclose(rot.T @ rot, np.eye(3), atol=1e-12)
    assert np.linalg.det(rot) == pytest.approx(1.0)
    towards = np.array([0.0, 0.0, 0.1]) - pose[:3, 3]
    np.testing.assert_allclose(rot[:, 2], towards / np.linalg.norm(towards))
    assert rot[2, 1] < 0  # image y (down) points down in the world


@pytest.mark.unit
def test_spherical_eye_distance_and_elevation():
    eye = spherical_eye(np.zeros(3), 0.7, 30.0, 45.0)
    assert np.linalg.norm(eye) == pytest.approx(0.7)
    assert np.degrees(np.arcsin(eye[2] / 0.7)) == pytest.approx(30.0)


@pytest.mark.integration
def test_support_plane_back_projects_to_z_zero():
    """The TinyRenderer pixel convention (v + 1.0) is in the intrinsics: the table is flat at z = 0."""
    intr = Intrinsics.tiny_renderer(320, 240, 262.5)
    frame, pose = render_ideal(cylinder_instance(0.04, 0.1), intr, [0.5, 0.2, 0.45], [0.0, 0.0, 0.05])
    table = (frame.part_ids == 0) & (frame.depth < 3.0)
    points, _ = back_project(frame.depth, intr, table)
    z = transform_points(pose, points)[:, 2]
    assert np.abs(z).max() < 2e-4
    # the textbook centre (v + 0.5) would tilt the plane by several tenths of a millimetre
    shifted = Intrinsics(intr.width, intr.height, intr.fx, intr.fy, intr.cx, intr.cy - 0.5)
    z_shifted = transform_points(pose, back_project(frame.depth, shifted, table)[0])[:, 2]
    assert np.abs(z_shifted).max() > 5 * np.abs(z).max()


def fit_circle(xy: np.ndarray) -> tuple[np.ndarray, float]:
    """Algebraic (Kasa) least-squares circle fit: centre (2,) and radius."""
    A = np.column_stack([2 * xy, np.ones(len(xy))])
    b = (xy**2).sum(axis=1)
    (cx, cy, c), *_ = np.linalg.lstsq(A, b, rcond=None)
    return np.array([cx, cy]), float(np.sqrt(c + cx**2 + cy**2))


@pytest.mark.integration
@pytest.mark.parametrize("radius", [0.03, 0.05])
def test_cylinder_radius_recovered_within_3mm(radius):
    intr = Intrinsics.tiny_renderer(640, 480, 525.0)
    height = 0.12
    frame, pose = render_ideal(cylinder_instance(radius, height), intr, [0.55, 0.1, 0.35], [0.0, 0.0, 0.06])
    points, _ = back_project(frame.depth, intr, frame.part_ids == 1)
    world = transform_points(pose, points)
    side = world[(world[:, 2] > 0.2 * height) & (world[:, 2] < 0.8 * height)]
    assert len(side) > 500
    _, fitted = fit_circle(side[:, :2])
    assert abs(fitted - radius) < 0.003
    assert world[:, 2].max() == pytest.approx(height, abs=0.003)  # the rim height too
