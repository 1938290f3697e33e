"""The world a grasp is executed in: a table, the object as convex pieces, fixed-step physics.

It is a :class:`holigrasp.sim.scene.Scene` (the same client, time step and deterministic
stepping as the captures) with grasping's additions: an untextured table, a solver with more
iterations, and the object rebuilt from its catalogue meshes as one rigid body of convex pieces
(:mod:`holigrasp.sim.collision`) at the pose the simulator left it in for the capture.

Every grasp test builds a fresh world, and a capture's object is executed dozens of times (each
planned grasp, each demonstration, each task), so what pybullet loads for an object — the convex
decomposition, the hulls' and the parts' OBJ text, the centre of mass — is computed once per
process and per mesh content (:func:`rigid_model`): on the demonstrations' lift tests it was a
third of a test's time. pybullet reads the same bytes either way, so the tests' outcomes do not change.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from holigrasp.sim.collision import convex_pieces
from holigrasp.sim.scene import SUPPORT_HALF_EXTENT_M, Scene, collision_hull, p

MODELS_KEPT = 256  # objects whose RigidModel a process keeps (the catalogue has 66)
_models: dict[tuple[str, int], RigidModel] = {}


@dataclass(frozen=True)
class RigidModel:
    """What pybullet loads for an object: OBJ text of each convex piece (collision) and of each part (visual),
    and the collision hull's centre of mass (object frame, metres)."""

    pieces: tuple[str, ...]
    parts: tuple[str, ...]
    centre_of_mass: tuple[float, ...]


def _content_key(meshes: list[trimesh.Trimesh]) -> str:
    """A digest of the meshes' vertices and faces, in order: equal meshes, equal keys."""
    digest = hashlib.blake2b(digest_size=16)
    for mesh in meshes:
        for array in (np.ascontiguousarray(mesh.vertices, dtype=np.float64), np.ascontiguousarray(mesh.faces)):
            digest.update(str(array.shape).encode())
            digest.update(array.tobytes())
    return digest.hexdigest()


def rigid_model(meshes: list[trimesh.Trimesh], pieces: int) -> RigidModel:
    """The :class:`RigidModel` of part meshes split into at most ``pieces`` convex pieces each.

    Memoised on the meshes' content and ``pieces`` (the last :data:`MODELS_KEPT` objects of this process).
    """
    key = (_content_key(meshes), pieces)
    if key not in _models:
        hulls = [
            trimesh.Trimesh(vertices=piece).convex_hull for mesh in meshes for piece in convex_pieces(mesh, pieces)
        ]
        if len(_models) >= MODELS_KEPT:
            _models.pop(next(iter(_models)))  # the oldest
        _models[key] = RigidModel(tuple(hull.export(file_type="obj") for hull in hulls),
                                  tuple(mesh.export(file_type="obj") for mesh in meshes),
                                  tuple(float(v) for v in collision_hull(meshes).center_mass))  # fmt: skip
    return _models[key]


class GraspWorld(Scene):
    """A headless world for executing grasps; use as a context manager."""

    def __init__(self, time_step: float, solver_iterations: int) -> None:
        super().__init__(time_step)
        self.dt = time_step
        self.client.setPhysicsEngineParameter(numSolverIterations=solver_iterations)

    def add_table(self, friction: float) -> int:
        """A static, untextured table top whose upper face is the plane z = 0."""
        h = SUPPORT_HALF_EXTENT_M
        shape = self.client.createCollisionShape(
            p.GEOM_BOX, halfExtents=[h, h, 0.01], collisionFramePosition=[0, 0, -0.01]
        )
        visual = self.client.createVisualShape(p.GEOM_BOX, halfExtents=[h, h, 0.01], visualFramePosition=[0, 0, -0.01],
                                               rgbaColor=[0.75, 0.65, 0.5, 1.0])  # fmt: skip
        body = self.client.createMultiBody(0.0, shape, visual)
        self.client.changeDynamics(body, -1, lateralFriction=friction)
        self.table_id = body
        return body

    def _obj(self, text: str, name: str) -> str:
        path = Path(self._textures.name) / f"{name}.obj"  # the scene's scratch directory
        path.write_text(text, encoding="utf-8")
        return str(path)

    def add_rigid_object(self, meshes: list[trimesh.Trimesh], position: np.ndarray, orientation: np.ndarray,
                         mass: float, pieces: int, colour: tuple[int, int, int] = (200, 200, 200)) -> int:  # fmt: skip
        """The object as one rigid body of convex pieces, drawn with its part meshes in one ``colour``.

        ``position`` and ``orientation`` (xyzw) are its base's inertial frame, as
        :meth:`Scene.object_pose` reports it; the centre of mass is the collision hull's, as in
        :meth:`Scene.add_object`, and so are the frictions. ``pieces``: see
        :func:`holigrasp.sim.collision.convex_pieces`.
        """
        model = rigid_model(meshes, pieces)
        files = [self._obj(text, f"piece{i}") for i, text in enumerate(model.pieces)]
        collision = self.client.createCollisionShapeArray(shapeTypes=[p.GEOM_MESH] * len(files), fileNames=files)
        parts = [self._obj(text, f"part{i}") for i, text in enumerate(model.parts)]
        visual = self.client.createVisualShapeArray(shapeTypes=[p.GEOM_MESH] * len(parts), fileNames=parts,
                                                    meshScales=[[1.0, 1.0, 1.0]] * len(parts))  # fmt: skip
        body = self.client.createMultiBody(baseMass=mass, baseCollisionShapeIndex=collision,
                                           baseVisualShapeIndex=visual,
                                           baseInertialFramePosition=list(model.centre_of_mass))  # fmt: skip
        self.client.changeVisualShape(body, -1, rgbaColor=[c / 255 for c in colour] + [1.0])
        self.client.resetBasePositionAndOrientation(
            body, np.asarray(position).tolist(), np.asarray(orientation).tolist()
        )
        self.client.changeDynamics(body, -1, lateralFriction=0.8, rollingFriction=0.003, spinningFriction=0.003)
        self.object_id = body
        return body
