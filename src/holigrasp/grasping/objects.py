"""An observed object with its ground truth: what the demonstrator and the task judge see.

For a simulated capture the robot's view (the segmented cloud in the support frame) comes
with what a person knows about the object: which part every point lies on (the ground-truth
part-id image), the object's true surface (the catalogue meshes, posed as the simulator left
them) and its centre of mass. Part *roles* turn the catalogue's part names into what a task
cares about:

========  =====================================================================
role      parts
========  =====================================================================
handle    ``handle`` (mugs, pans, pots, pitchers, buckets, utensils, tools)
top       a removable top: ``lid``, ``cap``, and the ``head`` of a bottle (spray heads)
head      the working end of a utensil or tool: ``head``, ``blade``, ``shaft``, ``bristles``
spout     ``spout``
body      everything else (the part that holds the content or is the object)
========  =====================================================================

The object's *up* axis is its frame's z axis (the catalogue builds every object standing in
its canonical pose); lying on its side, up is horizontal. Heights along it run from 0 at the
object's base to 1 at its top, where a vessel's opening is.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from holigrasp.affordances import AFFORDANCES, column_name
from holigrasp.camera import transform_points
from holigrasp.catalogue.shapes import build_parts
from holigrasp.sim.scene import collision_hull, object_origin

ROLES = ("body", "handle", "top", "head", "spout")
TOOL_TEMPLATES = ("utensil", "tool")


def part_role(name: str, template: str) -> str:
    """The role (module table) of a part called ``name`` on an object of ``template``."""
    if name == "handle":
        return "handle"
    if name in ("lid", "cap") or (name == "head" and template == "bottle"):
        return "top"
    if name in ("head", "blade", "shaft", "bristles") and template in TOOL_TEMPLATES:
        return "head"
    if name == "spout":
        return "spout"
    return "body"


SHAPE_CLASSES = ("cylinder", "box", "sphere", "thin", "flat")
_SHAPE_OF = {  # (template, part) -> the local shape a gripper meets there; the template's default below
    ("vessel", "handle"): "thin", ("vessel", "spout"): "thin", ("vessel", "lid"): "cylinder",
    ("bottle", "head"): "box", ("cuboid", "cap"): "cylinder", ("tube", "cap"): "cylinder",
    ("utensil", "handle"): "thin", ("utensil", "blade"): "flat", ("utensil", "head"): "flat",
    ("tool", "handle"): "thin", ("tool", "shaft"): "thin", ("tool", "head"): "box", ("tool", "bristles"): "box",
    ("toy", "wheels"): "cylinder", ("toy", "body"): "box", ("toy", "cabin"): "box",
}  # fmt: skip
_TEMPLATE_SHAPE = {"vessel": "cylinder", "bottle": "cylinder", "cuboid": "box", "tube": "cylinder", "utensil": "flat",
                   "tool": "box", "ball": "sphere", "toy": "sphere", "hook": "thin"}  # fmt: skip


def shape_class(name: str, template: str) -> str:
    """The primitive a part is locally (:data:`SHAPE_CLASSES`): what a gripper closing on it meets."""
    return _SHAPE_OF.get((template, name), _TEMPLATE_SHAPE.get(template, "box"))


def pose_matrix(position: np.ndarray, quaternion_xyzw: np.ndarray) -> np.ndarray:
    """(4, 4) rigid transform from a position and an xyzw quaternion."""
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_quat(quaternion_xyzw).as_matrix()
    pose[:3, 3] = position
    return pose


def principal_axes(points: np.ndarray) -> np.ndarray:
    """(3, 3) rows: the principal axes of (N, 3) points, largest variance first, with canonical signs.

    An axis with a clear vertical component (|z| > 0.5) points up; any other axis points
    towards the longer tail of the points (positive third moment), so the same object seen
    again gets the same axes.
    """
    centred = points - points.mean(0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    axes = vt.copy()
    for k, axis in enumerate(axes):
        if abs(axis[2]) > 0.5:
            sign = np.sign(axis[2])
        else:
            skew = float(((centred @ axis) ** 3).sum())
            sign = 1.0 if skew >= 0 else -1.0
        axes[k] = sign * axis
    return axes


def relative_positions(points: np.ndarray, axes: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """(Q, 3) position of each query on each axis relative to the points' extent: 0 = min end, 1 = max end."""
    proj = points @ axes.T
    lo, hi = proj.min(0), proj.max(0)
    return (queries @ axes.T - lo) / np.where(hi - lo > 1e-9, hi - lo, 1.0)


@dataclass(frozen=True)
class ObservedObject:
    """One capture of one object: the cloud (support frame) and the object's ground truth.

    points, normals (N, 3); pixels (N, 2); point_roles (N,) role of each point ('' = not on the
    object: a flying pixel on the table); surface (M, 3) samples of the true surface and
    surface_roles (M,); up (3,) and base (3,) the object frame's z axis and origin; height the
    object's extent along up (m); com (3,) the centre of mass; camera (3,) the camera position.
    """

    capture_id: str
    object_id: str
    category: str
    template: str
    affordances: frozenset[str]
    points: np.ndarray
    normals: np.ndarray
    pixels: np.ndarray
    point_roles: np.ndarray
    surface: np.ndarray
    surface_roles: np.ndarray
    up: np.ndarray
    base: np.ndarray
    height: float
    com: np.ndarray
    camera: np.ndarray

    def has(self, role: str, min_points: int) -> bool:
        """Whether at least ``min_points`` observed points lie on parts of ``role``."""
        return int((self.point_roles == role).sum()) >= min_points

    def heights(self, points: np.ndarray) -> np.ndarray:
        """Relative height of (N, 3) points along the object's up axis (0 = base, 1 = top)."""
        return (points - self.base) @ self.up / self.height

    def surface_axes(self, role: str | None = None) -> np.ndarray:
        """Principal axes (rows) of the true surface, or of the parts of one role."""
        samples = self.surface if role is None else self.surface[self.surface_roles == role]
        return principal_axes(samples)


def object_pose_in_support(capture: dict, camera_in_support: np.ndarray, meshes: list[trimesh.Trimesh]) -> np.ndarray:
    """(4, 4) object frame → support frame, from the simulator's poses in ``captures.parquet``.

    The world and the segmented support frame differ by the plane estimate (a rotation about z
    and a shift): ``support ← camera ← world ← object``.
    """
    camera_world = pose_matrix(
        np.array([capture[f"camera_{k}"] for k in "xyz"]), np.array([capture[f"camera_q{k}"] for k in "xyzw"])
    )
    object_world = object_origin(
        meshes, np.array([capture[f"object_{k}"] for k in "xyz"]), np.array([capture[f"object_q{k}"] for k in "xyzw"])
    )
    return camera_in_support @ np.linalg.inv(camera_world) @ object_world


def observe(
    capture: dict,
    object_row: dict,
    cloud: dict[str, np.ndarray],
    camera_in_support: np.ndarray,
    part_ids: np.ndarray,
    samples: int,
    rng: np.random.Generator,
) -> ObservedObject:
    """The :class:`ObservedObject` of one simulated capture.

    Parameters
    ----------
    capture, object_row : rows of ``captures.parquet`` and ``objects.parquet``.
    cloud : the segmented cloud's arrays (``points``, ``normals``, ``pixels``), support frame.
    camera_in_support : (4, 4) the camera pose in the support frame (the cloud's metadata).
    part_ids : (H, W) the capture's ground-truth part-id image (0 = not the object).
    samples : points sampled on the true surface, by area (``rng``).

    Raises
    ------
    ValueError
        If the capture has no object pose (a recording, not a simulated capture).
    """
    if capture.get("object_qw") is None or not np.isfinite(capture["object_qw"]):
        raise ValueError(f"capture {capture['capture_id']}: no object pose; the demonstrator needs a simulated capture")
    template = object_row["template"]
    meshes = build_parts(template, json.loads(object_row["shape_json"]))
    names = {p["part_id"]: p["name"] for p in object_row["parts"]}
    pose = object_pose_in_support(capture, camera_in_support, list(meshes.values()))
    roles_by_id = {pid: part_role(name, template) for pid, name in names.items()}
    ids = part_ids[cloud["pixels"][:, 1], cloud["pixels"][:, 0]]
    point_roles = np.array([roles_by_id.get(int(i), "") for i in ids], dtype=object)
    areas = np.array([m.area for m in meshes.values()])
    counts = np.maximum(np.round(samples * areas / areas.sum()).astype(int), 1)
    surface, surface_roles = [], []
    for (name, mesh), count in zip(meshes.items(), counts, strict=True):
        pts, _ = trimesh.sample.sample_surface(mesh, int(count), seed=rng)
        surface.append(transform_points(pose, pts))
        surface_roles += [part_role(name, template)] * int(count)
    vertices = np.vstack([m.vertices for m in meshes.values()])
    affordances = frozenset(a for a in AFFORDANCES if bool(object_row[column_name(a)]))
    return ObservedObject(
        capture_id=capture["capture_id"],
        object_id=object_row["object_id"],
        category=object_row["category"],
        template=template,
        affordances=affordances,
        points=cloud["points"],
        normals=cloud["normals"],
        pixels=cloud["pixels"],
        point_roles=point_roles,
        surface=np.vstack(surface),
        surface_roles=np.array(surface_roles, dtype=object),
        up=pose[:3, 2].copy(),
        base=pose[:3, 3].copy(),
        height=float(vertices[:, 2].max() - vertices[:, 2].min()),
        com=transform_points(pose, collision_hull(list(meshes.values())).center_mass[None])[0],
        camera=camera_in_support[:3, 3].copy(),
    )
