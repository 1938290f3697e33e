"""Executing grasps planned on a capture: from the cloud's support frame to the simulator's world.

A grasp is planned in the support frame of the capture's segmented cloud; the object lies in the
simulator's world at the pose recorded in ``captures.parquet``. The two frames are tied by the
camera: ``world ← camera ← support`` (the camera's pose in the world, recorded; in the support
frame, the cloud's metadata).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np

from holigrasp.camera import Intrinsics
from holigrasp.catalogue.shapes import build_parts
from holigrasp.grasping.feasibility import hand_poses
from holigrasp.grasping.grasps import Grasps
from holigrasp.grasping.objects import pose_matrix
from holigrasp.schema.grasp_planning import SimParams
from holigrasp.sim.gripper import GripperSettings
from holigrasp.sim.lift import LiftSettings, Outcome, execute
from holigrasp.sim.scene import Light


def lift_settings(params: SimParams) -> LiftSettings:
    """The simulator's settings from the ``sim`` section of params.yaml."""
    gripper = GripperSettings(**{f.name: getattr(params, f.name) for f in fields(GripperSettings)})
    own = {f.name: getattr(params, f.name) for f in fields(LiftSettings) if f.name != "gripper"}
    return LiftSettings(**own, gripper=gripper)


def support_to_world(capture: dict, camera_in_support: np.ndarray) -> np.ndarray:
    """(4, 4) transform from the capture's support frame to the simulator's world frame."""
    camera_world = pose_matrix(
        np.array([capture[f"camera_{k}"] for k in "xyz"]), np.array([capture[f"camera_q{k}"] for k in "xyzw"])
    )
    return camera_world @ np.linalg.inv(camera_in_support)


@lru_cache(maxsize=128)
def part_meshes(template: str, shape_json: str) -> tuple:
    """The catalogue object's part meshes (object frame, metres), built once per process: the demonstrations'
    lift tests rebuild a capture's object for each of its grasps, and building a mug took 50 ms. Not to be
    modified (the tuple's meshes are shared)."""
    return tuple(build_parts(template, json.loads(shape_json)).values())


@dataclass(frozen=True)
class CapturedObject:
    """What the simulator needs to rebuild a capture's object: its part meshes and its recorded pose."""

    meshes: list
    position: np.ndarray
    orientation: np.ndarray
    world_from_support: np.ndarray

    @classmethod
    def of(cls, capture: dict, object_row: dict, camera_in_support: np.ndarray) -> CapturedObject:
        meshes = list(part_meshes(object_row["template"], object_row["shape_json"]))
        return cls(meshes, np.array([capture[f"object_{k}"] for k in "xyz"]),
                   np.array([capture[f"object_q{k}"] for k in "xyzw"]),
                   support_to_world(capture, camera_in_support))  # fmt: skip

    def execute(self, grasps: Grasps, index: int, settings: LiftSettings, test: str, snapshot=None) -> Outcome:
        """Run test ``test`` of grasp ``index`` (support frame) with the hand placed on its box (:func:`hand_poses`)."""
        pose = self.world_from_support @ hand_poses(grasps.take([index]))[0]
        return execute(self.meshes, self.position, self.orientation, pose, settings, test, snapshot)


def camera_view(capture: dict, width: int = 320) -> tuple[list[np.ndarray], object]:
    """A snapshot callback rendering the world from the capture's camera (at ``width`` pixels) and the list it fills."""
    scale = width / capture["width"]
    intr = Intrinsics(width, int(round(capture["height"] * scale)), capture["fx"] * scale, capture["fy"] * scale,
                      (capture["cx"] + 0.5) * scale - 0.5, (capture["cy"] + 1.0) * scale - 1.0)  # fmt: skip
    camera_world = pose_matrix(
        np.array([capture[f"camera_{k}"] for k in "xyz"]), np.array([capture[f"camera_q{k}"] for k in "xyzw"])
    )
    frames: list[np.ndarray] = []
    light = Light(direction=(0.3, 0.2, 0.93), ambient=0.5, diffuse=0.6, specular=0.1, shadow=False)

    def snapshot(world) -> None:
        frames.append(world.render(intr, camera_world, 0.1, 6.0, light).rgb)

    return frames, snapshot
