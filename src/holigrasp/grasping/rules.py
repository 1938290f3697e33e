"""Which task a grasp serves: the ground-truth rules of the simulated demonstrator (thesis §5.h.1).

The thesis's human annotated every demonstrated grasp as compatible or not with each of seven
tasks. Here the rules below play that part. They look at what a person would: which parts the
grasp box holds (the capture's points inside the box and their ground-truth part roles, see
:mod:`holigrasp.grasping.objects`), where on the object it sits, from where the hand comes and
how the object would hang from it. The demonstrator labels its grasps with them, and the
planner's grasps are checked against the same rules (``grasp_planning``), so the learned
transforms must recover exactly this from the features. Thresholds are ``demonstrate.rules``
in ``params.yaml``:

===========  ===========================================================================
task         a grasp is compatible when
===========  ===========================================================================
HandleGrasp  the object has a handle and at least ``part_share`` of the box's points are on it
Tool         the object affords Tool and the grasp is a handle grasp in the half of the handle
             far from the tool's head (relative position from the head ≥ ``tool_far``)
LiftTop      the object affords Lifting Top and ≥ ``part_share`` of the box's points are on its
             removable top (lid, cap, spray head)
Squeeze      the object affords Squeezing, ≥ ``body_share`` of the box is body, the fingers
             enclose the body (≥ ``enclosure`` of the body points between the fingers' planes
             lie inside the opening) and the grasp sits in the body's middle
             (``squeeze_middle`` of its main axis)
HandOver     the box holds at most ``1 − handover_free`` of the object's points, lies at an end
             of the object (main-axis position ≤ ``handover_end`` or ≥ 1 − ``handover_end``) and
             not mostly on a removable top
Pouring      the object affords Pouring and the grasp is a handle grasp, or a body grasp
             (≥ ``body_share`` body) from the side (approach at most ``pour_top_cos`` towards
             the object's top) whose box stays below the top ``pour_clear`` of the object's height,
             off the spout
PickUp       gravity has a short lever about the closing axis (the centre of mass within
             ``pickup_arm_m`` of it, horizontally) and the box is not mostly on a removable top
===========  ===========================================================================

Every rule also needs at least ``min_box_points`` observed points in the box.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from holigrasp.grasping.grasps import Grasps, box_masks
from holigrasp.grasping.objects import ObservedObject, relative_positions
from holigrasp.grasping.tasks import TASKS
from holigrasp.schema.demonstrate import TaskRuleParams

AFFORDANCE_OF = {"Tool": "Tool", "LiftTop": "Lifting Top", "Squeeze": "Squeezing", "Pouring": "Pouring"}


def rule_sentences(rules: TaskRuleParams) -> dict[str, str]:
    """The module table with this run's thresholds filled in, one sentence per task (for the report)."""
    return {
        "HandleGrasp": f"the object has a handle and ≥ {rules.part_share:.0%} of the box's points are on it",
        "Tool": f"the object affords Tool and the grasp is a handle grasp in the half of the handle far from the "
        f"head (relative position from the head ≥ {rules.tool_far:.2f})",
        "LiftTop": f"the object affords Lifting Top and ≥ {rules.part_share:.0%} of the box's points are on its "
        "removable top (lid, cap, spray head)",
        "Squeeze": f"the object affords Squeezing, ≥ {rules.body_share:.0%} of the box is body, the fingers enclose "
        f"the body (≥ {rules.enclosure:.0%} of the body points between the finger planes inside the opening) and "
        f"the grasp sits at {rules.squeeze_middle[0]:.2f}–{rules.squeeze_middle[1]:.2f} of the body's main axis",
        "HandOver": f"the box holds at most {1 - rules.handover_free:.0%} of the object's points, at an end of the "
        f"object (main-axis position ≤ {rules.handover_end:.2f} or ≥ {1 - rules.handover_end:.2f}), not mostly on "
        "a removable top",
        "Pouring": f"the object affords Pouring and the grasp is a handle grasp, or a side grasp (approach at most "
        f"{rules.pour_top_cos:.2f} towards the top) with ≥ {rules.body_share:.0%} body whose box stays below the top "
        f"{rules.pour_clear:.0%} of the object, off the spout",
        "PickUp": f"the centre of mass lies within {100 * rules.pickup_arm_m:.1f} cm (horizontally) of the closing "
        f"axis and < {rules.pickup_top_share:.0%} of the box is on a removable top",
    }


@dataclass(frozen=True)
class GraspMeasures:
    """Per grasp (G,): what the rules look at.

    points: observed points in the box; share: role → share of them on that role; free: share
    of all the object's points outside the box; enclosure: share of the body points between the
    finger planes that lie inside the opening; main_axis: the centre's position on the object's
    main axis (0–1); body_axis: on the body's main axis; handle_far: on the handle, 0 at the
    head's end, 1 at the far end (NaN without handle and head); top_height: the highest box
    point's relative height (0 = base, 1 = top; NaN if empty); top_cos: −approach · up (1 = from
    the object's top); arm: horizontal distance (m) of the centre of mass from the closing axis.
    """

    points: np.ndarray
    share: dict[str, np.ndarray]
    free: np.ndarray
    enclosure: np.ndarray
    main_axis: np.ndarray
    body_axis: np.ndarray
    handle_far: np.ndarray
    top_height: np.ndarray
    top_cos: np.ndarray
    arm: np.ndarray


def _handle_far(obj: ObservedObject, centres: np.ndarray) -> np.ndarray:
    """Relative position of each centre along the handle: 0 at the end nearest the head, 1 at the far end."""
    handle = obj.surface[obj.surface_roles == "handle"]
    head = obj.surface[obj.surface_roles == "head"]
    if len(handle) < 3 or len(head) == 0:
        return np.full(len(centres), np.nan)
    axis = obj.surface_axes("handle")[:1]
    if (head.mean(0) - handle.mean(0)) @ axis[0] > 0:  # make 0 the head's end
        axis = -axis
    return relative_positions(handle, axis, centres)[:, 0]


def measure(obj: ObservedObject, grasps: Grasps) -> GraspMeasures:
    """The :class:`GraspMeasures` of every grasp on ``obj``."""
    n = len(grasps)
    counts = np.zeros(n)
    share = {role: np.zeros(n) for role in ("body", "handle", "top", "head", "spout")}
    enclosure = np.zeros(n)
    top_height = np.full(n, np.nan)
    body = obj.point_roles == "body"
    half = 0.5 * grasps.box[:, [2, 0, 1]]  # along x, y, z
    for g, inside in enumerate(box_masks(obj.points, grasps)):
        counts[g] = inside.sum()
        if counts[g]:
            roles = obj.point_roles[inside]
            for role in share:
                share[role][g] = float((roles == role).mean())
            top_height[g] = float(obj.heights(obj.points[inside]).max())
        local = grasps.take(slice(g, g + 1)).local(obj.points[body])[0]
        between = (np.abs(local[:, 0]) <= half[g, 0]) & (np.abs(local[:, 2]) <= half[g, 2])
        enclosure[g] = float((np.abs(local[between, 1]) <= half[g, 1]).mean()) if between.any() else 0.0
    rel = grasps.centre - obj.com
    arm_vec = np.cross(rel, np.array([0.0, 0.0, 1.0]))
    body_samples = obj.surface[obj.surface_roles == "body"]
    body_axis = (
        relative_positions(body_samples, obj.surface_axes("body")[:1], grasps.centre)[:, 0]
        if len(body_samples) >= 3
        else np.full(n, np.nan)
    )
    return GraspMeasures(
        points=counts,
        share=share,
        free=1.0 - counts / max(len(obj.points), 1),
        enclosure=enclosure,
        main_axis=relative_positions(obj.surface, obj.surface_axes()[:1], grasps.centre)[:, 0],
        body_axis=body_axis,
        handle_far=_handle_far(obj, grasps.centre),
        top_height=top_height,
        top_cos=-(grasps.approach @ obj.up),
        arm=np.abs((arm_vec * grasps.closing).sum(1)),
    )


def compatibility(obj: ObservedObject, grasps: Grasps, rules: TaskRuleParams) -> dict[str, np.ndarray]:
    """Task → (G,) bool: whether each grasp is compatible with the task (module table)."""
    m = measure(obj, grasps)
    enough = m.points >= rules.min_box_points
    affords = {task: AFFORDANCE_OF[task] in obj.affordances for task in AFFORDANCE_OF}
    handle = enough & (m.share["handle"] >= rules.part_share) & obj.has("handle", 1)
    not_on_top = m.share["top"] < rules.pickup_top_share
    body = m.share["body"] >= rules.body_share
    lo, hi = rules.squeeze_middle
    with np.errstate(invalid="ignore"):
        out = {
            "HandleGrasp": handle,
            "Tool": handle & affords["Tool"] & (m.handle_far >= rules.tool_far),
            "LiftTop": enough & affords["LiftTop"] & (m.share["top"] >= rules.part_share),
            "Squeeze": enough & affords["Squeeze"] & body & (m.enclosure >= rules.enclosure)
            & (m.body_axis >= lo) & (m.body_axis <= hi),
            "HandOver": enough & (m.free >= rules.handover_free) & not_on_top
            & ((m.main_axis <= rules.handover_end) | (m.main_axis >= 1.0 - rules.handover_end)),
            "Pouring": affords["Pouring"] & (handle | (enough & body & (m.top_cos <= rules.pour_top_cos)
                                                      & (m.top_height <= 1.0 - rules.pour_clear)
                                                      & (m.share["spout"] < 0.1))),
            "PickUp": enough & not_on_top & (m.arm <= rules.pickup_arm_m),
        }  # fmt: skip
    return {task: np.asarray(out[task], dtype=bool) for task in TASKS}
