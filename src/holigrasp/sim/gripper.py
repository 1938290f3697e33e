"""A floating parallel gripper with the Franka Panda hand's geometry, in a pybullet world.

One class serves every stage that executes a grasp (``grasp_planning``, ``prototypes``,
``transfer``), so a lift means the same everywhere. Shapes are boxes with the Panda hand's
outer dimensions (Franka's datasheet; ``pybullet_data/franka_panda``): a palm 63 × 204 × 58 mm,
two fingers 19 × 18 × 54 mm whose flat inner faces are the pads, an opening of 0–80 mm. The hand
frame follows the grasp frame of :mod:`holigrasp.grasping.grasps`: z the approach (palm →
fingertips), y the closing direction (the fingers move along ±y), x = y × z. The *tool centre
point* (TCP) is the middle of the pads, ``TCP_Z`` along z from the palm's back: a grasp's box
centre is where the TCP goes.

The hand is held by a fixed constraint to the world and moved by changing the constraint's
target in small steps (VGN's ``Gripper``); each finger is a prismatic joint under position
control whose force is capped at the grip force, so a closed finger presses with that force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from holigrasp.sim.scene import p

MAX_WIDTH_M = 0.08
PALM_HALF = np.array([0.0316, 0.102, 0.0292])  # half extents along x, y, z; the palm spans z in [0, 0.0584]
FINGER_HALF = np.array([0.0093, 0.009, 0.0268])  # a finger spans z in [0.0584, 0.112]
FINGER_BASE_Z = 2 * PALM_HALF[2]
TCP_Z = FINGER_BASE_Z + FINGER_HALF[2]  # the middle of the pads
FINGERTIP_Z = FINGER_BASE_Z + 2 * FINGER_HALF[2]


@dataclass(frozen=True)
class GripperSettings:
    """Physical knobs (``grasp_planning.sim`` in params.yaml): newtons, kilograms, metres per second."""

    grip_force_n: float  # per finger
    finger_friction: float
    hand_mass_kg: float
    finger_mass_kg: float
    speed_m_s: float
    constraint_force_n: float


def pose_matrix(position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """(4, 4) from a position (3,) and a rotation matrix (3, 3)."""
    out = np.eye(4)
    out[:3, :3], out[:3, 3] = rotation, position
    return out


class ParallelGripper:
    """The hand in ``world`` (a :class:`holigrasp.sim.scene.Scene`): reset, move, grasp, read contacts."""

    def __init__(self, world, settings: GripperSettings, tcp_pose: np.ndarray, width: float = MAX_WIDTH_M) -> None:
        self.world = world
        self.client = world.client
        self.settings = settings
        palm = self.client.createCollisionShape(p.GEOM_BOX, halfExtents=PALM_HALF.tolist(),
                                                collisionFramePosition=[0.0, 0.0, PALM_HALF[2]])  # fmt: skip
        fingers = [
            self.client.createCollisionShape(
                p.GEOM_BOX, halfExtents=FINGER_HALF.tolist(), collisionFramePosition=[0.0, sign * FINGER_HALF[1], 0.0]
            )  # fmt: skip
            for sign in (1.0, -1.0)
        ]
        grey = [0.35, 0.35, 0.38, 1.0]
        palm_visual = self.client.createVisualShape(p.GEOM_BOX, halfExtents=PALM_HALF.tolist(), rgbaColor=grey,
                                                    visualFramePosition=[0.0, 0.0, PALM_HALF[2]])  # fmt: skip
        finger_visuals = [
            self.client.createVisualShape(
                p.GEOM_BOX,
                halfExtents=FINGER_HALF.tolist(),
                rgbaColor=grey,
                visualFramePosition=[0.0, sign * FINGER_HALF[1], 0.0],
            )  # fmt: skip
            for sign in (1.0, -1.0)
        ]
        base = self._base_pose(tcp_pose)
        self.body = self.client.createMultiBody(
            baseMass=settings.hand_mass_kg,
            baseCollisionShapeIndex=palm,
            baseVisualShapeIndex=palm_visual,
            basePosition=base[:3, 3].tolist(),
            baseOrientation=Rotation.from_matrix(base[:3, :3]).as_quat().tolist(),
            linkMasses=[settings.finger_mass_kg] * 2,
            linkCollisionShapeIndices=fingers,
            linkVisualShapeIndices=finger_visuals,
            linkPositions=[[0.0, 0.0, TCP_Z], [0.0, 0.0, TCP_Z]],
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]] * 2,
            linkInertialFramePositions=[[0.0, FINGER_HALF[1], 0.0], [0.0, -FINGER_HALF[1], 0.0]],
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]] * 2,
            linkParentIndices=[0, 0],
            linkJointTypes=[p.JOINT_PRISMATIC] * 2,
            linkJointAxis=[[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]],
        )
        for link in (-1, 0, 1):
            self.client.changeDynamics(self.body, link, lateralFriction=settings.finger_friction,
                                       spinningFriction=0.001, rollingFriction=0.0)  # fmt: skip
        for joint in (0, 1):  # each finger travels 0 to 4 cm
            self.client.changeDynamics(self.body, joint, jointLowerLimit=0.0, jointUpperLimit=0.5 * MAX_WIDTH_M)
        self.constraint = self.client.createConstraint(
            self.body,
            -1,
            -1,
            -1,
            p.JOINT_FIXED,
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            base[:3, 3].tolist(),
            childFrameOrientation=Rotation.from_matrix(base[:3, :3]).as_quat().tolist(),
        )
        self.tcp = tcp_pose.copy()
        self.hold(self.tcp)
        for joint in (0, 1):
            self.client.resetJointState(self.body, joint, 0.5 * width)
        self.set_width(width)

    @staticmethod
    def _base_pose(tcp_pose: np.ndarray) -> np.ndarray:
        """The palm's pose for a TCP pose: TCP_Z back along the approach (the frame's z)."""
        base = tcp_pose.copy()
        base[:3, 3] = tcp_pose[:3, 3] - TCP_Z * tcp_pose[:3, 2]
        return base

    def hold(self, tcp_pose: np.ndarray, quaternion_xyzw: np.ndarray | None = None) -> None:
        """Set the constraint that holds the hand to the palm pose of ``tcp_pose`` (no stepping).

        ``quaternion_xyzw``, optional: ``tcp_pose``'s rotation as scipy's quaternion (the palm's: the two
        differ by a shift), when the caller has it — a motion of many steps converts its rotations once, not
        per step (scipy's conversion took longer than a physics step).
        """
        if quaternion_xyzw is None:
            quaternion_xyzw = Rotation.from_matrix(tcp_pose[:3, :3]).as_quat()
        self.client.changeConstraint(self.constraint, jointChildPivot=self._base_pose(tcp_pose)[:3, 3].tolist(),
                                     jointChildFrameOrientation=quaternion_xyzw.tolist(),
                                     maxForce=self.settings.constraint_force_n)  # fmt: skip

    def set_width(self, width: float, force: float | None = None) -> None:
        """Drive both fingers towards an opening of ``width`` (m), each pressing with at most ``force`` (N)."""
        force = self.settings.grip_force_n if force is None else force
        for joint in (0, 1):
            self.client.setJointMotorControl2(self.body, joint, p.POSITION_CONTROL, targetPosition=0.5 * width,
                                              force=force, maxVelocity=0.1)  # fmt: skip

    @property
    def width(self) -> float:
        """The current opening (m)."""
        return float(sum(self.client.getJointState(self.body, j)[0] for j in (0, 1)))

    def contacts(self, body: int | None = None) -> tuple[bool, bool, bool]:
        """Whether the palm, the first finger and the second finger touch ``body`` (anything if None)."""
        points = (
            self.client.getContactPoints(self.body) if body is None else self.client.getContactPoints(self.body, body)
        )
        links = {c[3] for c in points}
        return -1 in links, 0 in links, 1 in links

    def move_to(self, tcp_pose: np.ndarray, abort_on_contact: bool = False) -> bool:
        """Move the TCP in a straight line (and slerped orientation) to ``tcp_pose``; True if it touched anything.

        Steps of at most 2 mm at ``speed_m_s``; with ``abort_on_contact`` the move stops at the first contact.
        The steps' rotations and quaternions are computed in one call each (scipy gives the same numbers as
        step by step, where it took a sixth of a lift test).
        """
        start, goal = self.tcp.copy(), tcp_pose
        distance = float(np.linalg.norm(goal[:3, 3] - start[:3, 3]))
        angle = float(Rotation.from_matrix(goal[:3, :3] @ start[:3, :3].T).magnitude())
        steps = max(int(np.ceil(max(distance / 0.002, angle / np.radians(1.0)))), 1)
        substeps = max(int(round(max(distance, 0.002 * steps) / steps / self.settings.speed_m_s / self.world.dt)), 1)
        slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([start[:3, :3], goal[:3, :3]])))
        fractions = np.arange(1, steps + 1) / steps
        rotations = slerp(fractions).as_matrix()
        touched = False
        for t, rotation, quaternion in zip(
            fractions, rotations, Rotation.from_matrix(rotations).as_quat(), strict=True
        ):
            self.tcp = pose_matrix(start[:3, 3] + t * (goal[:3, 3] - start[:3, 3]), rotation)
            self.hold(self.tcp, quaternion)
            self.world.settle(substeps)
            if any(self.contacts()):
                touched = True
                if abort_on_contact:
                    return True
        return touched

    def close(self, duration_s: float = 0.5) -> None:
        """Close the fingers (velocity control: once blocked, each presses with the grip force) and let them settle."""
        for joint in (0, 1):
            self.client.setJointMotorControl2(self.body, joint, p.VELOCITY_CONTROL, targetVelocity=-0.1,
                                              force=self.settings.grip_force_n)  # fmt: skip
        self.world.settle(int(round(duration_s / self.world.dt)))
