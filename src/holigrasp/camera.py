"""Camera models: intrinsics, look-at poses, depth-buffer linearisation and back-projection.

Frames
------
* world / support frame: z up, the support plane is z = 0.
* camera optical frame (ROS REP 103 ``*_optical_frame``): x right, y down, z forward.

Pixel convention
----------------
pybullet's TinyRenderer samples pixel (u, v) at continuous image coordinates (u + 0.5, v + 1.0):
half a row off the textbook (u + 0.5, v + 0.5). With the principal point set to
``cx = W/2 - 0.5`` and ``cy = H/2 - 1.0`` the textbook formula ``x = (u - cx) z / fx`` is
exact, the support plane back-projects to z = 0 (checked in ``tests/test_camera.py``), and the
CameraInfo we store describes the images correctly for any ROS tool.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels for a ``width`` × ``height`` image."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def tiny_renderer(cls, width: int, height: int, focal_px: float) -> Intrinsics:
        """Intrinsics matching what pybullet's TinyRenderer draws (see module docstring)."""
        return cls(width, height, focal_px, focal_px, width / 2.0 - 0.5, height / 2.0 - 1.0)

    @property
    def K(self) -> np.ndarray:
        """(3, 3) camera matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def vertical_fov_deg(self) -> float:
        return float(np.degrees(2.0 * np.arctan(self.height / (2.0 * self.fy))))


def look_at(eye: np.ndarray, target: np.ndarray, up: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> np.ndarray:
    """(4, 4) pose of the camera optical frame in the world (camera → world).

    The optical z axis points from ``eye`` to ``target``; y points down in the image.
    """
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("camera looks along the up vector; choose another viewpoint")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, y, z, eye
    return pose


def spherical_eye(target: np.ndarray, distance: float, elevation_deg: float, azimuth_deg: float) -> np.ndarray:
    """Camera position at ``distance`` from ``target``, elevation above the support plane."""
    el, az = np.radians(elevation_deg), np.radians(azimuth_deg)
    offset = distance * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    return np.asarray(target, float) + offset


def opengl_view_matrix(pose: np.ndarray) -> list[float]:
    """pybullet's column-major view matrix (world → OpenGL camera: x right, y up, -z forward)."""
    flip = np.diag([1.0, -1.0, -1.0, 1.0])  # optical frame -> OpenGL camera frame
    view = flip @ np.linalg.inv(pose)
    return view.T.ravel().tolist()


def opengl_projection_matrix(intr: Intrinsics, near: float, far: float) -> list[float]:
    """pybullet's column-major projection matrix for a square-pixel, centred pinhole."""
    aspect = intr.width / intr.height
    f = 1.0 / np.tan(np.radians(intr.vertical_fov_deg) / 2.0)
    proj = np.array(
        [
            [f / aspect, 0.0, 0.0, 0.0],
            [0.0, f, 0.0, 0.0],
            [0.0, 0.0, (far + near) / (near - far), 2.0 * far * near / (near - far)],
            [0.0, 0.0, -1.0, 0.0],
        ]
    )
    return proj.T.ravel().tolist()


def linearise_depth(buffer: np.ndarray, near: float, far: float) -> np.ndarray:
    """OpenGL depth buffer in [0, 1] → (H, W) float32 metric depth along the optical axis, metres."""
    buffer = np.asarray(buffer, dtype=np.float64)
    return (far * near / (far - (far - near) * buffer)).astype(np.float32)


def back_project(depth: np.ndarray, intr: Intrinsics, mask: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Depth image → points in the camera optical frame.

    Parameters
    ----------
    depth : (H, W) float array, metres; 0 or non-finite = no measurement.
    mask : (H, W) bool array, optional; only these pixels.

    Returns
    -------
    points : (N, 3) float64, metres, optical frame.
    pixels : (N, 2) int64, (u, v) of each point, row-major order.
    """
    valid = np.isfinite(depth) & (depth > 0)
    if mask is not None:
        valid &= mask
    v, u = np.nonzero(valid)
    z = depth[v, u].astype(np.float64)
    x = (u - intr.cx) * z / intr.fx
    y = (v - intr.cy) * z / intr.fy
    return np.stack([x, y, z], axis=1), np.stack([u, v], axis=1).astype(np.int64)


def transform_points(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a (4, 4) rigid transform to (N, 3) points."""
    return points @ pose[:3, :3].T + pose[:3, 3]
