"""Where the hand goes for a grasp box, and whether it can get there (the Panda hand of :mod:`holigrasp.sim.gripper`).

*The hand's pose.* A grasp box is the volume between the fingers; the hand is placed with its
frame on the box's axes and its fingertips on the box's far face (``centre + depth/2 · approach``),
so the pads cover the box's whole depth (the pads are 54 mm long, a box at most as deep). The TCP
(the pads' middle) is then ``centre + (depth/2 − 27 mm) · approach``.

*Above the table.* :func:`raised` lifts a box until its lowest corner is a clearance above the
table (z = 0), as the demonstrator and the synthesis place every box.

*Reaching it.* :func:`reachable` checks that the open hand can come in along the approach from
the pregrasp (``pregrasp_m`` back) to the grasp without meeting the table or the object: no
point of the object (the observed cloud for the planner, the true surface for the demonstrator)
inside the volume the palm and the two open fingers sweep — fewer than ``min_hits`` such points
count as noise — and no corner of the swept hand below the table. The region between the fingers
is where the object is meant to be and is not checked. The check is compiled (one pass over the
points per pose, stopping at ``min_hits``): the planner runs it on every round of synthesized grasps.

*The side the camera did not see.* A partial cloud hides the object's back, which the far finger
meets. :func:`completed` adds the cloud mirrored through a vertical plane across the viewing
direction (the symmetry completion of Bohg et al., "Mind the gap", 2011), placed at the back-most
visible points (the 98th percentile along the view): everyday objects are mostly symmetric, and a
plane that far back overestimates rather than misses their depth.
"""

from __future__ import annotations

from dataclasses import replace

import numba
import numpy as np

from holigrasp.grasping.grasps import Grasps
from holigrasp.sim.gripper import FINGER_HALF, MAX_WIDTH_M, PALM_HALF, TCP_Z


def hand_poses(grasps: Grasps) -> np.ndarray:
    """(G, 4, 4) TCP poses of the hand for each grasp (module docstring), support or world frame as the grasps."""
    poses = np.tile(np.eye(4), (len(grasps), 1, 1))
    poses[:, :3, :3] = grasps.rotations()
    poses[:, :3, 3] = grasps.centre + (0.5 * grasps.box[:, 1:2] - FINGER_HALF[2]) * grasps.approach
    return poses


def raised(grasps: Grasps, clearance: float) -> Grasps:
    """The grasps with each box moved up until its lowest corner is ``clearance`` above z = 0."""
    lowest = grasps.corners()[:, :, 2].min(axis=1)
    lift = np.maximum(0.0, clearance - lowest)
    return Grasps(grasps.centre + lift[:, None] * [0.0, 0.0, 1.0], grasps.approach, grasps.closing, grasps.box)


def _swept_boxes(pregrasp_m: float, margin_m: float = 0.0) -> list[tuple[np.ndarray, np.ndarray]]:
    """(low, high) corners in the TCP frame of the palm's and the two open fingers' swept volumes, grown by ``margin_m``."""
    palm_z = (-TCP_Z - pregrasp_m, -TCP_Z + 2 * PALM_HALF[2])
    finger_z = (-FINGER_HALF[2] - pregrasp_m, FINGER_HALF[2])
    inner, outer = 0.5 * MAX_WIDTH_M, 0.5 * MAX_WIDTH_M + 2 * FINGER_HALF[1]
    boxes = [
        (np.array([-PALM_HALF[0], -PALM_HALF[1], palm_z[0]]), np.array([PALM_HALF[0], PALM_HALF[1], palm_z[1]])),
        (np.array([-FINGER_HALF[0], inner, finger_z[0]]), np.array([FINGER_HALF[0], outer, finger_z[1]])),
        (np.array([-FINGER_HALF[0], -outer, finger_z[0]]), np.array([FINGER_HALF[0], -inner, finger_z[1]])),
    ]
    return [(lo - margin_m, hi + margin_m) for lo, hi in boxes]


def reachable(points: np.ndarray, grasps: Grasps, pregrasp_m: float, min_hits: int = 3,
              table_tolerance_m: float = 0.0, margin_m: float = 0.0) -> np.ndarray:  # fmt: skip
    """(G,) whether the open hand reaches each grasp from its pregrasp untouched (module docstring).

    ``margin_m`` grows the swept volumes on every side: a clearance for a cloud that is noisy or
    misses part of the object (the hidden side of a partial view). It holds for everything the
    hand must miss: points within ``margin_m`` inside a finger's inner face count as hits, and the
    grown volume's corners must stay above the table too.
    """
    poses = hand_poses(grasps)
    boxes = _swept_boxes(pregrasp_m, margin_m)
    corners = np.array([[lo[0] if i & 1 else hi[0], lo[1] if i & 2 else hi[1], lo[2] if i & 4 else hi[2]]
                        for lo, hi in boxes for i in range(8)])  # fmt: skip
    world_z = np.einsum("gj,cj->gc", poses[:, 2, :3], corners) + poses[:, 2, 3:4]
    ok = world_z.min(axis=1) >= -table_tolerance_m
    reach = max(float(np.linalg.norm(np.maximum(np.abs(lo), np.abs(hi)))) for lo, hi in boxes)
    candidates = np.nonzero(ok)[0]
    lows, highs = np.array([lo for lo, _ in boxes]), np.array([hi for _, hi in boxes])
    hits = _swept_hits(np.ascontiguousarray(points, dtype=np.float64), np.ascontiguousarray(poses[candidates]),
                       reach, lows, highs, min_hits)  # fmt: skip
    ok[candidates] = hits < min_hits
    return ok


@numba.njit(cache=True, nogil=True)
def _swept_hits(points, poses, reach, lows, highs, enough):  # pragma: no cover - compiled
    """(G,) points inside any of the boxes (``lows``, ``highs`` (B, 3), in the TCP frame of each of
    ``poses`` (G, 4, 4)); points farther than ``reach`` from the TCP are skipped; counting stops at ``enough``."""
    hits = np.zeros(len(poses), dtype=np.int64)
    reach2 = reach * reach
    for g in range(len(poses)):
        count = 0
        for p in range(len(points)):
            dx, dy, dz = points[p, 0] - poses[g, 0, 3], points[p, 1] - poses[g, 1, 3], points[p, 2] - poses[g, 2, 3]
            if dx * dx + dy * dy + dz * dz > reach2:  # the boxes lie within reach of the TCP
                continue
            lx = dx * poses[g, 0, 0] + dy * poses[g, 1, 0] + dz * poses[g, 2, 0]
            ly = dx * poses[g, 0, 1] + dy * poses[g, 1, 1] + dz * poses[g, 2, 1]
            lz = dx * poses[g, 0, 2] + dy * poses[g, 1, 2] + dz * poses[g, 2, 2]
            for b in range(len(lows)):
                if (lows[b, 0] <= lx <= highs[b, 0] and lows[b, 1] <= ly <= highs[b, 1]
                        and lows[b, 2] <= lz <= highs[b, 2]):  # fmt: skip
                    count += 1
            if count >= enough:
                break
        hits[g] = count
    return hits


def reachable_per_box(points: np.ndarray, grasps: Grasps, boxes: np.ndarray, pregrasp_m: float,
                      margin_m: float = 0.0) -> np.ndarray:  # fmt: skip
    """(B, G) :func:`reachable` of every grasp pose with each of the (B, 3) boxes in turn (the prototypes' boxes)."""
    return np.stack([reachable(points, replace(grasps, box=np.tile(box, (len(grasps), 1))), pregrasp_m,
                               margin_m=margin_m) for box in boxes])  # fmt: skip


def completed(points: np.ndarray, camera: np.ndarray, quantile: float = 98.0) -> np.ndarray:
    """The cloud and its mirror image through a vertical plane across the view (module docstring)."""
    view = points.mean(0) - camera
    view[2] = 0.0
    norm = np.linalg.norm(view)
    if norm < 1e-9:  # seen from straight above: the back is the table
        return points
    view /= norm
    depth = points @ view
    back = float(np.percentile(depth, quantile))
    mirrored = points + (2.0 * (back - depth))[:, None] * view
    return np.vstack([points, mirrored])
