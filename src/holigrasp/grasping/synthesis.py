"""Parallel-gripper grasp synthesis on a partial cloud by plane slicing (thesis §5.g.3).

"We slice the object with a plane constructed by a set of random points sampled from the point
cloud of the object. The approach vector is equal to the normal to the plane and we place it at
the center of the minimum point spread along the plane. We compute the width of the gripper by
taking the minimum point spread of the two orthogonal directions to the plane. We set the height
of the gripper to a random value."

Read as follows (all M grasps at once):

1. a plane through three random cloud points; its unit normal is the approach, signed so the
   hand comes from the camera's side (approach · (camera − point) < 0) — the side the partial
   cloud was seen from — and never from below (approach z ≤ ``max_approach_z``; a plane whose
   normal cannot satisfy both is dropped);
2. the *slice*: the cloud points within ``slice_m`` of the plane; in the plane, the principal
   directions of the slice (its in-plane covariance); the closing direction is the one of
   smaller extent, the height direction the other;
3. the centre: on the plane, the midpoint of the slice's extent along the closing direction and
   its mean along the height direction;
4. the box: width = the slice's extent along the closing direction + 2 ``width_margin_m`` (a
   slice wider than the gripper's opening ``max_width_m`` is dropped), depth and height drawn
   uniformly from ``depth_m`` and ``height_m``;
5. the box is raised until its lowest corner is ``table_clearance_m`` above the table
   (:func:`holigrasp.grasping.feasibility.raised`); a grasp whose box holds fewer than
   ``min_box_points`` points, or that the open hand cannot reach from ``pregrasp_m`` back without
   touching the table or the cloud completed by its mirror image
   (:func:`holigrasp.grasping.feasibility.reachable`, :func:`~holigrasp.grasping.feasibility.completed`),
   is dropped;
   slicing goes on until M grasps are found or ``max_rounds`` × M planes were tried.

Planes, slices and box counts use a seeded subsample of at most ``slice_points`` points (a
slice of a few millimetres of a dense cloud is as well described by a third of its points; a
box's count is scaled back to the whole cloud); the reach check uses the whole cloud.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from holigrasp.grasping.feasibility import completed, raised, reachable
from holigrasp.grasping.grasps import Grasps, box_masks
from holigrasp.schema.grasp_planning import GraspPlanningParams


@dataclass(frozen=True)
class SynthesisSettings:
    """Knobs of :func:`synthesize` (the ``grasp_planning.synthesis`` section of params.yaml; metres)."""

    grasps: int
    slice_m: float
    width_margin_m: float
    max_width_m: float
    depth_m: tuple[float, float]
    height_m: tuple[float, float]
    max_approach_z: float
    min_box_points: int
    max_rounds: int
    slice_points: int
    table_clearance_m: float
    pregrasp_m: float


def settings_from(params: GraspPlanningParams) -> SynthesisSettings:
    """The synthesis settings of the ``grasp_planning`` section (the reach check uses its ``sim.pregrasp_m``)."""
    s = params.synthesis
    return SynthesisSettings(s.grasps, s.slice_m, s.width_margin_m, s.max_width_m, (s.depth_m.low, s.depth_m.high),
                             (s.height_m.low, s.height_m.high), s.max_approach_z, s.min_box_points, s.max_rounds,
                             s.slice_points, s.table_clearance_m, params.sim.pregrasp_m)  # fmt: skip


class SynthesisError(ValueError):
    """The cloud cannot give grasps (too few points, or none of the slices fits the gripper)."""


def _slices(points: np.ndarray, camera: np.ndarray, settings: SynthesisSettings, rng: np.random.Generator,
            count: int) -> Grasps:  # fmt: skip
    n = len(points)
    triples = points[rng.integers(0, n, size=(count, 3))]
    normal = np.cross(triples[:, 1] - triples[:, 0], triples[:, 2] - triples[:, 0])
    length = np.linalg.norm(normal, axis=1)
    ok = length > 1e-9
    normal = normal[ok] / length[ok, None]
    origin = triples[ok, 0]
    towards_camera = ((camera - origin) * normal).sum(1)
    normal *= np.where(towards_camera > 0, -1.0, 1.0)[:, None]  # approach away from the camera
    ok = normal[:, 2] <= settings.max_approach_z
    normal, origin = normal[ok], origin[ok]
    # an orthonormal in-plane basis (e1, e2) per plane
    helper = np.where(np.abs(normal[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(normal, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(normal, e1)

    def project(directions):  # (P, 3) directions -> (P, N) coordinates of every point relative to the origins
        return directions @ points.T - (directions * origin).sum(1, keepdims=True)

    in_slice = np.abs(project(normal)) <= settings.slice_m
    u, v = project(e1), project(e2)
    count_in = in_slice.sum(1)
    keep = count_in >= 3
    weights = in_slice[keep] / count_in[keep, None]
    u, v, e1, e2, normal, origin, in_slice = (
        u[keep],
        v[keep],
        e1[keep],
        e2[keep],
        normal[keep],
        origin[keep],
        in_slice[keep],
    )
    mu, mv = (weights * u).sum(1), (weights * v).sum(1)
    cuu = (weights * (u - mu[:, None]) ** 2).sum(1)
    cvv = (weights * (v - mv[:, None]) ** 2).sum(1)
    cuv = (weights * (u - mu[:, None]) * (v - mv[:, None])).sum(1)
    # the eigenvector of the 2 x 2 covariance with the smaller eigenvalue: the closing direction
    angle = 0.5 * np.arctan2(2 * cuv, cuu - cvv) + 0.5 * np.pi
    cos, sin = np.cos(angle)[:, None], np.sin(angle)[:, None]
    closing = cos * e1 + sin * e2
    across = np.cross(normal, closing)
    along_c = cos * u + sin * v
    along_h = cos * v - sin * u  # the coordinate along normal x closing
    lo = np.where(in_slice, along_c, np.inf).min(1)
    hi = np.where(in_slice, along_c, -np.inf).max(1)
    centre_h = (weights * along_h).sum(1)
    width = hi - lo + 2 * settings.width_margin_m
    fits = width <= settings.max_width_m
    centre = origin + 0.5 * (lo + hi)[:, None] * closing + centre_h[:, None] * across
    m = int(fits.sum())
    depth = rng.uniform(*settings.depth_m, m)
    height = rng.uniform(*settings.height_m, m)
    return Grasps(centre[fits], normal[fits], closing[fits], np.stack([width[fits], depth, height], axis=1))


def synthesize(points: np.ndarray, camera: np.ndarray, settings: SynthesisSettings, rng: np.random.Generator) -> Grasps:
    """M grasps on an (N, 3) cloud seen from ``camera`` (support frame), by plane slicing (module docstring).

    Raises
    ------
    SynthesisError
        If the cloud has fewer than ``min_box_points`` points, or no grasp fits after
        ``max_rounds`` rounds of slicing.
    """
    if len(points) < max(settings.min_box_points, 3):
        raise SynthesisError(f"the cloud has {len(points)} points; synthesis needs at least "
                             f"{max(settings.min_box_points, 3)}")  # fmt: skip
    sample = points if len(points) <= settings.slice_points else points[
        np.sort(rng.choice(len(points), settings.slice_points, replace=False))]  # fmt: skip
    whole = completed(points, camera)  # the reach check also meets the mirrored back of the object
    found: list[Grasps] = []
    total = 0
    for _ in range(settings.max_rounds):
        for start in range(0, settings.grasps, 128):  # planes in chunks: the (planes, N) arrays stay small
            candidates = raised(_slices(sample, camera, settings, rng, min(128, settings.grasps - start)),
                                settings.table_clearance_m)  # fmt: skip
            counts = np.array([m.sum() for m in box_masks(sample, candidates)]) * (len(points) / len(sample))
            candidates = candidates.take(counts >= settings.min_box_points)
            candidates = candidates.take(reachable(whole, candidates, settings.pregrasp_m))
            found.append(candidates)
            total += len(candidates)
        if total >= settings.grasps:
            break
    grasps = Grasps.stack(found)
    if not len(grasps):
        raise SynthesisError(f"none of {settings.max_rounds * settings.grasps} slices of the {len(points)}-point cloud "
                             f"gives a grasp narrower than {settings.max_width_m} m with {settings.min_box_points} "
                             "points in its box")  # fmt: skip
    return grasps.take(np.arange(min(len(grasps), settings.grasps)))
