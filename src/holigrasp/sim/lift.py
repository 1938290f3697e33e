"""Executing a grasp: the lift test as VGN runs it, and the task motions after it.

A test (:data:`TESTS`, chosen by name) on one object in a fresh :class:`GraspWorld`:

1. the object is rebuilt at its captured pose and settles for ``settle_s``;
2. the hand opens fully at the *pregrasp*, ``pregrasp_m`` back along the approach from the grasp;
   touching anything there: ``collided at the pregrasp``;
3. it moves along the approach to the grasp pose; touching anything on the way: ``collided on
   approach``;
4. the fingers close with the grip force; an opening below ``min_width_m``: ``no contact``;
5. the hand lifts ``lift_m`` straight up and holds for ``hold_s``; success needs the object to have
   risen at least ``success_rise_m`` with both fingers touching it, else ``slipped``;
6. a task motion must end with the object still held — both fingers on it, and moved less than
   ``hold_drift_m`` in the hand — else ``dropped in motion``: ``pour`` turns ``pour_deg`` about the
   closing axis and holds ``hold_s``; ``shake`` moves ±``shake_m`` up and down at ``shake_hz`` for
   ``shake_s``. ``store`` lowers the object back onto the table, lets go and backs off; it must then
   stand within ``store_tilt_deg`` of upright, else ``not stored upright``.

A non-finite or flung-away object (more than 1 m from where it started) at any point gives
``unstable simulation``. Every outcome has its reason; only ``held`` is a success.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from holigrasp.sim.grasp_world import GraspWorld
from holigrasp.sim.gripper import MAX_WIDTH_M, GripperSettings, ParallelGripper

REASONS = ("held", "collided at the pregrasp", "collided on approach", "no contact", "slipped", "dropped in motion",
           "not stored upright", "unstable simulation")  # fmt: skip


@dataclass(frozen=True)
class LiftSettings:
    """The test's knobs (``grasp_planning.sim`` in params.yaml): metres, seconds, degrees, kilograms."""

    rate_hz: int
    solver_iterations: int
    settle_s: float
    pregrasp_m: float
    lift_m: float
    hold_s: float
    success_rise_m: float
    min_width_m: float
    pour_deg: float
    shake_m: float
    shake_hz: float
    shake_s: float
    store_tilt_deg: float
    hold_drift_m: float
    object_mass_kg: float
    table_friction: float
    pieces: int
    gripper: GripperSettings


@dataclass(frozen=True)
class Outcome:
    """What happened: ``success`` is ``reason == "held"``; rise (m) of the object; the final opening (m)."""

    reason: str
    rise_m: float
    width_m: float

    @property
    def success(self) -> bool:
        return self.reason == "held"


def grasp_pose(centre: np.ndarray, approach: np.ndarray, closing: np.ndarray) -> np.ndarray:
    """(4, 4) TCP pose of a grasp: x = closing × approach, y = closing, z = approach."""
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = np.cross(closing, approach), closing, approach, centre
    return pose


def _object_in_hand(world: GraspWorld, gripper: ParallelGripper, body: int) -> np.ndarray:
    """(4, 4) the object's pose in the TCP frame."""
    position, orientation = world.client.getBasePositionAndOrientation(body)
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = Rotation.from_quat(orientation).as_matrix(), position
    return np.linalg.inv(gripper.tcp) @ pose


def _still_held(world: GraspWorld, gripper: ParallelGripper, body: int, before: np.ndarray,
                settings: LiftSettings) -> bool:  # fmt: skip
    """Both fingers touch the object and it has moved less than ``hold_drift_m`` in the hand."""
    _, first, second = gripper.contacts(body)
    drift = float(np.linalg.norm(_object_in_hand(world, gripper, body)[:3, 3] - before[:3, 3]))
    return first and second and drift < settings.hold_drift_m


def _pour(world, gripper, body, settings) -> bool:
    """Turn ``pour_deg`` about the closing axis, hold ``hold_s``: the object must stay in the hand."""
    before = _object_in_hand(world, gripper, body)
    turned = gripper.tcp.copy()
    turned[:3, :3] = (
        Rotation.from_rotvec(np.radians(settings.pour_deg) * gripper.tcp[:3, 1]).as_matrix() @ turned[:3, :3]
    )
    gripper.move_to(turned)
    world.settle(int(round(settings.hold_s / world.dt)))
    return _still_held(world, gripper, body, before, settings)


def _shake(world, gripper, body, settings) -> bool:
    """Move ±``shake_m`` up and down at ``shake_hz`` for ``shake_s``: the object must stay in the hand."""
    before = _object_in_hand(world, gripper, body)
    centre = gripper.tcp.copy()
    orientation = Rotation.from_matrix(centre[:3, :3]).as_quat()  # the hand only translates
    steps = max(int(round(settings.shake_s / world.dt)), 1)
    for k in range(1, steps + 1):
        pose = centre.copy()
        pose[2, 3] += settings.shake_m * np.sin(2 * np.pi * settings.shake_hz * k * world.dt)
        gripper.tcp = pose
        gripper.hold(pose, orientation)
        world.settle(1)
    return _still_held(world, gripper, body, before, settings)


def _store(world, gripper, body, settings) -> bool:
    """Lower the object back to the table, let go, back off: it must stand upright (within ``store_tilt_deg``)."""
    down = gripper.tcp.copy()
    down[2, 3] -= settings.lift_m - 0.005
    gripper.move_to(down)
    gripper.set_width(MAX_WIDTH_M)
    world.settle(int(round(0.5 / world.dt)))
    away = gripper.tcp.copy()
    away[:3, 3] -= settings.pregrasp_m * gripper.tcp[:3, 2]
    gripper.move_to(away)
    world.settle(int(round(settings.hold_s / world.dt)))
    up = Rotation.from_quat(world.client.getBasePositionAndOrientation(body)[1]).as_matrix()[:, 2]
    return float(np.degrees(np.arccos(np.clip(up[2], -1.0, 1.0)))) <= settings.store_tilt_deg


MOTIONS: dict[str, Callable | None] = {"lift": None, "pour": _pour, "shake": _shake, "store": _store}
TESTS = tuple(MOTIONS)


def execute(meshes: list[trimesh.Trimesh], object_position: np.ndarray, object_orientation: np.ndarray,
            pose: np.ndarray, settings: LiftSettings, test: str = "lift",
            snapshot: Callable[[GraspWorld], None] | None = None) -> Outcome:  # fmt: skip
    """Run test ``test`` (:data:`TESTS`) of the grasp whose TCP pose (world frame) is ``pose`` (module docstring).

    ``snapshot``, if given, is called with the world as the test ends, whatever its outcome (to render it).
    """
    if test not in MOTIONS:
        raise ValueError(f"grasp test {test!r} is not one of {', '.join(TESTS)}")
    with GraspWorld(1.0 / settings.rate_hz, settings.solver_iterations) as world:
        world.add_table(settings.table_friction)
        body = world.add_rigid_object(meshes, object_position, object_orientation, settings.object_mass_kg,
                                      settings.pieces)  # fmt: skip
        world.settle(int(round(settings.settle_s / world.dt)))
        start = np.array(world.client.getBasePositionAndOrientation(body)[0])

        def flung() -> bool:
            here = np.array(world.client.getBasePositionAndOrientation(body)[0])
            return not np.isfinite(here).all() or np.linalg.norm(here - start) > 1.0

        def outcome(reason: str) -> Outcome:
            here = np.array(world.client.getBasePositionAndOrientation(body)[0])
            if snapshot is not None:
                snapshot(world)
            return Outcome("unstable simulation" if flung() else reason, float(here[2] - start[2]), gripper.width)

        target = pose
        pregrasp = target.copy()
        pregrasp[:3, 3] -= settings.pregrasp_m * target[:3, 2]
        gripper = ParallelGripper(world, settings.gripper, pregrasp, MAX_WIDTH_M)
        world.settle(2)
        if any(gripper.contacts()):
            return outcome("collided at the pregrasp")
        if gripper.move_to(target, abort_on_contact=True):
            return outcome("collided on approach")
        gripper.close()
        if gripper.width < settings.min_width_m:
            return outcome("no contact")
        lifted = gripper.tcp.copy()
        lifted[2, 3] += settings.lift_m
        gripper.move_to(lifted)
        world.settle(int(round(settings.hold_s / world.dt)))
        _, first, second = gripper.contacts(body)
        rise = world.client.getBasePositionAndOrientation(body)[0][2] - start[2]
        if flung():
            return outcome("unstable simulation")
        if rise < settings.success_rise_m or not (first and second):
            return outcome("slipped")
        motion = MOTIONS[test]
        if motion is not None and not motion(world, gripper, body, settings):
            return outcome("not stored upright" if test == "store" else "dropped in motion")
        return outcome("held")
