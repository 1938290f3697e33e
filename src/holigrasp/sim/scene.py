"""One pybullet scene per capture: a support surface, one object dropped on it, one camera.

Each scene owns its own ``BulletClient`` in ``p.DIRECT`` mode (no implicit global client, no
GPU), a fixed time step and ``deterministicOverlappingPairs=1``, so the same inputs settle to
the same pose bit for bit. Rendering uses ``ER_TINY_RENDERER`` explicitly.

The object is a multibody: part 1 is the base (its collision shape is the convex hull of the
whole object, so it rests physically), every other part a link on a fixed joint with a
visual shape only. pybullet's segmentation mask then tells each pixel's part.
"""

from __future__ import annotations

import ctypes
import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image
from scipy.spatial.transform import Rotation

from holigrasp.camera import Intrinsics, linearise_depth, opengl_projection_matrix, opengl_view_matrix
from holigrasp.catalogue.catalogue import Instance
from holigrasp.catalogue.textures import make_texture

_LIBC = ctypes.CDLL(None)


@contextmanager
def _quiet_c_output() -> Iterator[None]:
    """Silence what pybullet's C code prints (its build time on stderr, 'argv[0]=' on stdout)."""
    sys.stdout.flush()
    sys.stderr.flush()
    _LIBC.fflush(None)
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    try:
        yield
    finally:
        _LIBC.fflush(None)  # C stdio buffers what it printed; drop it while the fds are /dev/null
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with _quiet_c_output():
    import pybullet as p
    from pybullet_utils.bullet_client import BulletClient


SUPPORT_HALF_EXTENT_M = 0.9  # a 1.8 m square table top
SUPPORT_TILE_M = 0.3  # one texture tile covers 0.3 m x 0.3 m
SPECULAR = {"glass": 0.9, "metal": 0.8, "porcelain": 0.6, "plastic": 0.3, "carton": 0.05, "wood": 0.1}


@dataclass(frozen=True)
class Light:
    """TinyRenderer light: direction towards the light (world), coefficients, shadows."""

    direction: tuple[float, float, float]
    ambient: float
    diffuse: float
    specular: float
    shadow: bool


@dataclass(frozen=True)
class Frame:
    """One ideal rendered frame.

    rgb : (H, W, 3) uint8; depth : (H, W) float32 metres along the optical axis;
    part_ids : (H, W) uint8, 0 = support / background, k = part k of the object.
    """

    rgb: np.ndarray
    depth: np.ndarray
    part_ids: np.ndarray


def principal_axis_uv(mesh: trimesh.Trimesh) -> np.ndarray:
    """(V, 2) texture coordinates: v along the part's longest extent, u the angle around it."""
    extents = mesh.bounds[1] - mesh.bounds[0]
    axis = int(np.argmax(extents))
    others = [i for i in range(3) if i != axis]
    centred = mesh.vertices - mesh.bounds.mean(axis=0)
    u = (np.arctan2(centred[:, others[1]], centred[:, others[0]]) / (2 * np.pi)) + 0.5
    v = (mesh.vertices[:, axis] - mesh.bounds[0, axis]) / max(extents[axis], 1e-9)
    return np.stack([u, v], axis=1)


def collision_hull(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """The object's collision shape: the convex hull of all its parts (object frame, metres).

    Its centre of mass is the base's inertial frame, so pybullet's base position is that point,
    not the object-frame origin (:func:`object_origin`).
    """
    return trimesh.Trimesh(vertices=np.vstack([m.vertices for m in meshes])).convex_hull


def object_origin(meshes: list[trimesh.Trimesh], position: np.ndarray, orientation: np.ndarray) -> np.ndarray:
    """(4, 4) pose of the object frame in the world from pybullet's base pose (inertial frame, xyzw)."""
    rot = Rotation.from_quat(orientation).as_matrix()
    pose = np.eye(4)
    pose[:3, :3] = rot
    pose[:3, 3] = np.asarray(position, float) - rot @ collision_hull(meshes).center_mass
    return pose


class Scene:
    """A headless pybullet world for one capture; use as a context manager."""

    def __init__(self, time_step: float) -> None:
        with _quiet_c_output():
            self.client = BulletClient(connection_mode=p.DIRECT)
        self.client.setPhysicsEngineParameter(fixedTimeStep=time_step, deterministicOverlappingPairs=1)
        self.client.setGravity(0.0, 0.0, -9.81)
        self._textures = tempfile.TemporaryDirectory(prefix="holigrasp-tex-")
        self._n_textures = 0
        self.object_id: int | None = None

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.client.disconnect()
        self._textures.cleanup()

    def _texture(self, image: np.ndarray) -> int:
        path = Path(self._textures.name) / f"t{self._n_textures}.png"
        self._n_textures += 1
        # PNG is lossless at any level: uncompressed, pybullet reads the same pixels, and a material
        # training patch renders in 59 ms instead of 87 (its two textures were a third of the time)
        Image.fromarray(image).save(path, compress_level=0)
        return self.client.loadTexture(str(path))

    def _visual(self, mesh: trimesh.Trimesh) -> int:
        return self.client.createVisualShape(
            p.GEOM_MESH,
            vertices=mesh.vertices.tolist(),
            indices=mesh.faces.ravel().tolist(),
            normals=mesh.vertex_normals.tolist(),
            uvs=principal_axis_uv(mesh).tolist(),
        )

    def add_support(self, colour: tuple[int, int, int], texture: str, rng: np.random.Generator) -> int:
        """A static table top whose upper face is the plane z = 0, textured in repeating tiles."""
        h = SUPPORT_HALF_EXTENT_M
        col = self.client.createCollisionShape(
            p.GEOM_BOX, halfExtents=[h, h, 0.01], collisionFramePosition=[0, 0, -0.01]
        )
        repeats = 2 * h / SUPPORT_TILE_M
        vis = self.client.createVisualShape(
            p.GEOM_MESH,
            vertices=[[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]],
            indices=[0, 1, 2, 0, 2, 3],
            uvs=[[0.0, 0.0], [repeats, 0.0], [repeats, repeats], [0.0, repeats]],
            normals=[[0.0, 0.0, 1.0]] * 4,
        )
        body = self.client.createMultiBody(0.0, col, vis)
        tex = self._texture(make_texture(texture, colour, rng, size=256))
        self.client.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1], specularColor=[0.1] * 3)
        self.client.changeDynamics(body, -1, lateralFriction=0.9, rollingFriction=0.003, spinningFriction=0.003)
        return body

    def add_object(
        self,
        instance: Instance,
        textures: dict[str, str],
        orientation: np.ndarray,
        rng: np.random.Generator,
    ) -> int:
        """Drop ``instance`` with ``orientation`` (xyzw quaternion) just above the support.

        ``textures`` maps material → texture family. Returns the body id.
        """
        meshes = list(instance.meshes().values())
        rot = np.array(self.client.getMatrixFromQuaternion(orientation.tolist())).reshape(3, 3)
        all_vertices = np.vstack([m.vertices for m in meshes])
        hull = collision_hull(meshes)
        lowest = float((all_vertices @ rot.T)[:, 2].min())
        visuals = [self._visual(m) for m in meshes]
        collision = self.client.createCollisionShape(p.GEOM_MESH, vertices=hull.vertices.tolist())
        n_links = len(meshes) - 1
        body = self.client.createMultiBody(
            baseMass=0.2,
            baseCollisionShapeIndex=collision,
            baseVisualShapeIndex=visuals[0],
            basePosition=[0.0, 0.0, 0.002 - lowest],
            baseOrientation=orientation.tolist(),
            baseInertialFramePosition=hull.center_mass.tolist(),
            linkMasses=[1e-3] * n_links,
            linkCollisionShapeIndices=[-1] * n_links,
            linkVisualShapeIndices=visuals[1:],
            linkPositions=[[0.0, 0.0, 0.0]] * n_links,
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]] * n_links,
            linkInertialFramePositions=[[0.0, 0.0, 0.0]] * n_links,
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]] * n_links,
            linkParentIndices=[0] * n_links,
            linkJointTypes=[p.JOINT_FIXED] * n_links,
            linkJointAxis=[[0.0, 0.0, 1.0]] * n_links,
        )
        for link, part in zip(range(-1, n_links), instance.parts, strict=True):
            tex = self._texture(make_texture(textures[part.material], part.colour, rng))
            spec = SPECULAR[part.material]
            self.client.changeVisualShape(
                body, link, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1], specularColor=[spec] * 3
            )
        self.client.changeDynamics(body, -1, lateralFriction=0.8, rollingFriction=0.003, spinningFriction=0.003)
        self.object_id = body
        return body

    def settle(self, steps: int) -> None:
        """Advance the fixed-step simulation ``steps`` times."""
        for _ in range(steps):
            self.client.stepSimulation()

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and xyzw orientation (4,) of the base's inertial frame (see :func:`object_origin`)."""
        pos, orn = self.client.getBasePositionAndOrientation(self.object_id)
        return np.array(pos), np.array(orn)

    def object_bounds(self) -> np.ndarray:
        """(2, 3) world axis-aligned bounds of the object over all its parts."""
        boxes = [
            self.client.getAABB(self.object_id, link) for link in range(-1, self.client.getNumJoints(self.object_id))
        ]
        return np.array([np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)])

    def render(self, intr: Intrinsics, pose: np.ndarray, near: float, far: float, light: Light) -> Frame:
        """Render colour, metric depth and part ids from the optical-frame ``pose`` (camera → world)."""
        _, _, rgba, buffer, seg = self.client.getCameraImage(
            intr.width,
            intr.height,
            viewMatrix=opengl_view_matrix(pose),
            projectionMatrix=opengl_projection_matrix(intr, near, far),
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX,
            lightDirection=list(light.direction),
            lightColor=[1.0, 1.0, 1.0],
            lightDistance=3.0,
            shadow=int(light.shadow),
            lightAmbientCoeff=light.ambient,
            lightDiffuseCoeff=light.diffuse,
            lightSpecularCoeff=light.specular,
        )
        shape = (intr.height, intr.width)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(*shape, 4)[..., :3].copy()
        depth = linearise_depth(np.asarray(buffer, dtype=np.float64).reshape(shape), near, far)
        seg = np.asarray(seg, dtype=np.int64).reshape(shape)
        body = np.where(seg >= 0, seg & ((1 << 24) - 1), -1)
        link = np.where(seg >= 0, seg >> 24, 0)  # link index + 1; the base (part 1) is 0
        part_ids = np.where(body == self.object_id, link + 1, 0).astype(np.uint8)
        return Frame(rgb=rgb, depth=depth, part_ids=part_ids)
