"""The world a grasp is executed in: a table, the object as convex pieces, fixed-step physics.

It is a :class:`holigrasp.sim.scene.Scene` (the same client, time step and deterministic
stepping as the captures) with grasping's additions: an untextured table, a solver with more
iterations, and the object rebuilt from its catalogue meshes as one rigid body of convex pieces
(:mod:`holigrasp.sim.collision`) at the pose the simulator left it in for the capture.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from holigrasp.sim.collision import convex_pieces
from holigrasp.sim.scene import SUPPORT_HALF_EXTENT_M, Scene, collision_hull, p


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

    def _obj(self, mesh: trimesh.Trimesh, name: str) -> str:
        path = Path(self._textures.name) / f"{name}.obj"  # the scene's scratch directory
        mesh.export(path)
        return str(path)

    def add_rigid_object(self, meshes: list[trimesh.Trimesh], position: np.ndarray, orientation: np.ndarray,
                         mass: float, pieces: int, colour: tuple[int, int, int] = (200, 200, 200)) -> int:  # fmt: skip
        """The object as one rigid body of convex pieces, drawn with its part meshes in one ``colour``.

        ``position`` and ``orientation`` (xyzw) are its base's inertial frame, as
        :meth:`Scene.object_pose` reports it; the centre of mass is the collision hull's, as in
        :meth:`Scene.add_object`, and so are the frictions.
        """
        pieces_of = [piece for mesh in meshes for piece in convex_pieces(mesh, pieces)]
        files = [
            self._obj(trimesh.Trimesh(vertices=piece).convex_hull, f"piece{i}") for i, piece in enumerate(pieces_of)
        ]
        collision = self.client.createCollisionShapeArray(shapeTypes=[p.GEOM_MESH] * len(files), fileNames=files)
        parts = [self._obj(mesh, f"part{i}") for i, mesh in enumerate(meshes)]
        visual = self.client.createVisualShapeArray(shapeTypes=[p.GEOM_MESH] * len(parts), fileNames=parts,
                                                    meshScales=[[1.0, 1.0, 1.0]] * len(parts))  # fmt: skip
        body = self.client.createMultiBody(baseMass=mass, baseCollisionShapeIndex=collision,
                                           baseVisualShapeIndex=visual,
                                           baseInertialFramePosition=collision_hull(meshes).center_mass.tolist())  # fmt: skip
        self.client.changeVisualShape(body, -1, rgbaColor=[c / 255 for c in colour] + [1.0])
        self.client.resetBasePositionAndOrientation(
            body, np.asarray(position).tolist(), np.asarray(orientation).tolist()
        )
        self.client.changeDynamics(body, -1, lateralFriction=0.8, rollingFriction=0.003, spinningFriction=0.003)
        self.object_id = body
        return body
