"""A simulated demonstrator: task grasps placed the way a person would (thesis §5.h.1, fig. 0.34).

In the thesis a person placed grasps on each object in front of the robot and annotated every
grasp with the tasks it suits. Here, per segmented capture, the demonstrator places
``grasps_per_task`` grasps for every task the object offers, with a person's imprecision, and
annotates ``proposed_per_capture`` grasps the robot proposes (drawn from the planner's own
synthesis, :mod:`holigrasp.grasping.synthesis`, so the demonstrations also cover the kind of grasp
the planner will have to judge); the rules of :mod:`holigrasp.grasping.rules` then label every
grasp for *every* task, and a small share of labels is flipped (annotation slips). Negatives are
therefore real grasps placed for other tasks, or on the wrong part, or proposed by the robot.

How a grasp is placed for each task (the *intent*; the label comes from the rules) is
:data:`PLACEMENTS`, which the report prints as a table beside the rules.

Every placement then: the box depth and height are drawn from ``depth_m`` and ``height_m``;
the opening spans the true surface between the finger planes plus ``width_margin_m`` each
side, and a placement wider than ``max_width_m`` (the gripper's opening) is given up; the
box is raised so it stays ``table_clearance_m`` above the table; the hand comes from the
camera's side and never from below (approach z ≤ ``max_approach_z``); finally the centre is
jittered by ``position_noise_m`` and the approach by ``approach_noise_deg``. A placement whose
box holds fewer than ``rules.min_box_points`` observed points is given up too, and so is one the
robot's hand could not reach from ``pregrasp_m`` back without touching the table or the object
(the demonstrator knows the gripper, as §5.h.5 says a demonstrator should); each grasp has
``attempts`` tries.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np
from scipy.spatial import cKDTree

from holigrasp.grasping.feasibility import raised, reachable
from holigrasp.grasping.grasps import Grasps, box_masks, orthonormal_closing
from holigrasp.grasping.objects import ObservedObject, principal_axes, relative_positions
from holigrasp.grasping.rules import AFFORDANCE_OF, compatibility
from holigrasp.grasping.synthesis import SynthesisError, SynthesisSettings, synthesize
from holigrasp.grasping.tasks import TASKS
from holigrasp.schema.demonstrate import DemonstrateParams

PROPOSED_INTENT = "proposed"
PLACEMENTS: dict[str, str] = {
    "HandleGrasp": "on a visible point of the handle away from where it joins the rest (the farther half), centred "
    "on the handle's local cross-section, at right angles to its local axis from the side that puts the least of the "
    "rest in the hand, closing across the handle",
    "Tool": "as HandleGrasp, on a point in the far part of the handle (≥ 0.6 of its length from the head)",
    "LiftTop": "on the removable top (lid, cap, spray head), from the object's top (within 25° of its up axis), the "
    "fingertips reaching the top's lower edge, closing in a random direction",
    "Squeeze": "around the body at 0.3–0.7 of its main axis, from the side of that axis, the opening set to enclose "
    "the body",
    "HandOver": "at an end of the object (0.04–0.18 of its main axis from one end), from the side of the axis",
    "Pouring": "a handle grasp (35 % of the time, on objects with a handle), otherwise around the body at 0.15–0.55 "
    "of the object's height, from the side",
    "PickUp": "at the centre of mass; from above for flat objects (< 4 cm tall), from the side of the main axis "
    "otherwise",
    PROPOSED_INTENT: "proposed by the robot's plane-slicing synthesis (the planner's own), annotated as it is",
}


def applicable_tasks(obj: ObservedObject, min_points: int) -> list[str]:
    """The tasks the demonstrator places grasps for on ``obj`` (in :data:`TASKS` order)."""
    affords = {task: AFFORDANCE_OF[task] in obj.affordances for task in AFFORDANCE_OF}
    has = {role: obj.has(role, min_points) for role in ("handle", "top", "body")}
    offered = {
        "HandleGrasp": has["handle"],
        "Tool": affords["Tool"] and has["handle"],
        "LiftTop": affords["LiftTop"] and has["top"],
        "Squeeze": affords["Squeeze"] and has["body"],
        "HandOver": True,
        "Pouring": affords["Pouring"] and (has["body"] or has["handle"]),
        "PickUp": True,
    }
    return [task for task in TASKS if offered[task]]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _across(axis: np.ndarray, obj: ObservedObject, centre: np.ndarray, params: DemonstrateParams,
            rng: np.random.Generator) -> list[np.ndarray]:  # fmt: skip
    """Approaches at right angles to ``axis`` from the camera's side and not from below, in random order."""
    axis = _unit(axis)
    e1 = _unit(np.cross(axis, [0.0, 0.0, 1.0]) if abs(axis[2]) < 0.95 else np.cross(axis, [1.0, 0.0, 0.0]))
    e2 = np.cross(axis, e1)
    to_camera = obj.camera - centre
    out = []
    for theta in rng.permutation(np.linspace(0.0, 2 * np.pi, 36, endpoint=False)):
        a = np.cos(theta) * e1 + np.sin(theta) * e2
        if a[2] <= params.max_approach_z and a @ to_camera <= 0.0:
            out.append(a)
    return out


def _tilted(direction: np.ndarray, max_deg: float, rng: np.random.Generator) -> np.ndarray:
    """``direction`` turned by an angle uniform in [0, max_deg] about a random perpendicular axis."""
    direction = _unit(direction)
    perp = orthonormal_closing(direction[None], rng.normal(size=(1, 3)))[0]
    angle = np.radians(rng.uniform(0.0, max_deg))
    return np.cos(angle) * direction + np.sin(angle) * perp


def _cross_section(samples: np.ndarray, axis: np.ndarray, position: float, radius: float = 0.01) -> np.ndarray:
    """The centroid of the surface samples within ``radius`` of the plane at ``position`` (m) along ``axis``."""
    along = samples @ axis
    near = np.abs(along - position) <= radius
    return samples[near].mean(0) if near.any() else samples.mean(0)


def _at_relative(samples: np.ndarray, axis: np.ndarray, relative: float) -> np.ndarray:
    """The cross-section centroid at ``relative`` (0–1) of the samples' extent along ``axis``."""
    along = samples @ axis
    return _cross_section(samples, axis, along.min() + relative * np.ptp(along))


def _box(obj: ObservedObject, centre: np.ndarray, approach: np.ndarray, closing: np.ndarray, depth: float,
         height: float, params: DemonstrateParams, tips_at: float | None = None) -> Grasps | None:  # fmt: skip
    """The intended box before a person's imprecision: opening from the true surface, above the table.

    ``tips_at`` moves the box along the approach so the fingertips end at that coordinate
    (``point · approach``): a lid is held without the body below it. None if nothing lies
    between the finger planes or the opening would exceed ``max_width_m``.
    """
    approach = _unit(approach)
    if tips_at is not None:
        centre = centre + (tips_at - centre @ approach - 0.5 * depth) * approach
    closing = orthonormal_closing(approach[None], closing[None])[0]
    probe = Grasps(centre[None], approach[None], closing[None], np.array([[1.0, depth, height]]))
    local = probe.local(obj.surface)[0]
    between = (np.abs(local[:, 0]) <= height / 2) & (np.abs(local[:, 2]) <= depth / 2)
    if not between.any():
        return None
    lo, hi = local[between, 1].min(), local[between, 1].max()
    width = hi - lo + 2 * params.width_margin_m
    if width > params.max_width_m:
        return None
    centre = centre + 0.5 * (lo + hi) * closing
    grasp = Grasps(centre[None], approach[None], closing[None], np.array([[width, depth, height]]))
    return raised(grasp, params.table_clearance_m)


def _perturbed(
    obj: ObservedObject, grasp: Grasps, params: DemonstrateParams, rng: np.random.Generator
) -> Grasps | None:
    """``grasp`` with the centre and approach jittered; None if its box then holds too few observed points,
    or the gripper could not reach it (:func:`holigrasp.grasping.feasibility.reachable`, on the true surface)."""
    centre = grasp.centre[0] + rng.normal(0.0, params.position_noise_m, 3)
    approach = _tilted(grasp.approach[0], params.approach_noise_deg * abs(rng.normal()), rng)
    closing = orthonormal_closing(approach[None], grasp.closing)[0]
    out = raised(Grasps(centre[None], approach[None], closing[None], grasp.box), params.table_clearance_m)
    if next(box_masks(obj.points, out)).sum() < params.rules.min_box_points:
        return None
    return out if reachable(obj.surface, out, params.pregrasp_m)[0] else None


def _size(params: DemonstrateParams, rng: np.random.Generator) -> tuple[float, float]:
    return rng.uniform(params.depth_m.low, params.depth_m.high), rng.uniform(params.height_m.low, params.height_m.high)


def place(obj: ObservedObject, centre: np.ndarray, approach: np.ndarray, closing: np.ndarray,
          params: DemonstrateParams, rng: np.random.Generator, tips_at: float | None = None) -> Grasps | None:  # fmt: skip
    """One grasp at ``centre`` (module docstring: box size, opening, clearance, noise); None if it cannot be."""
    box = _box(obj, centre, approach, closing, *_size(params, rng), params, tips_at)
    return None if box is None else _perturbed(obj, box, params, rng)


def _handle_grasp(obj, params, rng, far: float | None = None):
    handle_points = obj.points[obj.point_roles == "handle"]
    samples = obj.surface[obj.surface_roles == "handle"]
    others = obj.surface[obj.surface_roles != "handle"]
    if far is not None:
        head = obj.surface[obj.surface_roles == "head"]
        axis = principal_axes(samples)[:1]
        if len(head) and (head.mean(0) - samples.mean(0)) @ axis[0] > 0:
            axis = -axis
        handle_points = handle_points[relative_positions(samples, axis, handle_points)[:, 0] >= far]
    if not len(handle_points) or len(samples) < 3:
        return None
    if len(others):  # a person holds the handle away from where it joins the rest
        clearance = cKDTree(others).query(handle_points)[0]
        handle_points = handle_points[clearance >= np.median(clearance)]
    p = handle_points[rng.integers(len(handle_points))]
    near = samples[np.linalg.norm(samples - p, axis=1) <= 0.02]
    local_axis = principal_axes(near)[0] if len(near) >= 5 else principal_axes(samples)[0]
    centre = near.mean(0) if len(near) else p
    depth, height = _size(params, rng)
    best, best_share = None, -1.0
    for approach in _across(local_axis, obj, centre, params, rng)[:8]:  # and with as little else in the hand
        box = _box(obj, centre, approach, np.cross(local_axis, approach), depth, height, params)
        if box is not None:
            held = obj.surface_roles[next(box_masks(obj.surface, box))]
            share = float((held == "handle").mean()) if len(held) else 0.0
            if share > best_share:
                best, best_share = box, share
    return None if best is None else _perturbed(obj, best, params, rng)


def _lift_top(obj, params, rng):
    samples = obj.surface[obj.surface_roles == "top"]
    if not len(samples):
        return None
    approach = _tilted(-obj.up, 25.0, rng)
    if approach[2] > params.max_approach_z:
        return None
    return place(
        obj, samples.mean(0), approach, rng.normal(size=3), params, rng, tips_at=float((samples @ approach).max())
    )


def around(obj: ObservedObject, samples: np.ndarray, axis: np.ndarray, relative: float, params: DemonstrateParams,
           rng: np.random.Generator) -> Grasps | None:  # fmt: skip
    """A grasp around ``axis`` at ``relative`` (0–1) of the ``samples``' extent along it, from the side, or None.

    Centred on the cross-section, unless the section is deeper along the approach than twice the
    box's depth (a wide box seen edge-on): then, as a person would, at its near edge, the fingertips
    one box depth past the near face.
    """
    centre = _at_relative(samples, axis, relative)
    approaches = _across(axis, obj, centre, params, rng)
    if not approaches:
        return None
    approach = approaches[0]
    depth, height = _size(params, rng)
    section = samples[np.abs((samples - centre) @ _unit(axis)) <= 0.01] @ approach
    tips_at = float(section.min()) + depth if len(section) and np.ptp(section) > 2 * depth else None
    box = _box(obj, centre, approach, np.cross(axis, approach), depth, height, params, tips_at)
    return None if box is None else _perturbed(obj, box, params, rng)


def _squeeze(obj, params, rng):
    body = obj.surface[obj.surface_roles == "body"]
    return None if len(body) < 3 else around(obj, body, principal_axes(body)[0], rng.uniform(0.3, 0.7), params, rng)


def _hand_over(obj, params, rng):
    relative = rng.uniform(0.04, 0.18)
    relative = relative if rng.random() < 0.5 else 1.0 - relative
    return around(obj, obj.surface, principal_axes(obj.surface)[0], relative, params, rng)


def _pouring(obj, params, rng):
    if obj.has("handle", params.rules.min_box_points) and rng.random() < 0.35:
        return _handle_grasp(obj, params, rng)
    body = obj.surface[obj.surface_roles == "body"]
    if len(body) < 3:
        return None
    return around(obj, body, obj.up, rng.uniform(0.15, 0.55), params, rng)


def _pick_up(obj, params, rng):
    if np.ptp(obj.surface[:, 2]) < 0.04:
        return place(obj, obj.com, _tilted([0.0, 0.0, -1.0], 10.0, rng), rng.normal(size=3), params, rng)
    axis = principal_axes(obj.surface)[0]
    approaches = _across(axis, obj, obj.com, params, rng)
    return place(obj, obj.com, approaches[0], np.cross(axis, approaches[0]), params, rng) if approaches else None


PROPOSERS: dict[str, Callable] = {
    "HandleGrasp": _handle_grasp,
    "Tool": lambda obj, params, rng: _handle_grasp(obj, params, rng, far=0.6),
    "LiftTop": _lift_top,
    "Squeeze": _squeeze,
    "HandOver": _hand_over,
    "Pouring": _pouring,
    "PickUp": _pick_up,
}


def demonstrate(obj: ObservedObject, params: DemonstrateParams, synthesis: SynthesisSettings, rng: np.random.Generator):
    """Place, label and perturb the labels of one capture's grasps.

    ``synthesis`` is the planner's synthesis, which proposes the robot's grasps.

    Returns
    -------
    grasps : Grasps
    intents : list of str, the task each grasp was placed for, or ``proposed``
    labels : {task: (G,) bool} the labels after annotation slips
    flipped : {task: (G,) bool} which labels the slips flipped
    """
    wanted = [t for t in applicable_tasks(obj, params.rules.min_box_points) for _ in range(params.grasps_per_task)]
    placed, intents = [], []
    for intent in wanted:
        for _ in range(params.attempts):
            grasp = PROPOSERS[intent](obj, params, rng)
            if grasp is not None:
                placed.append(grasp)
                intents.append(intent)
                break
    if params.proposed_per_capture:
        pool_size = 4 * params.proposed_per_capture
        try:
            pool = synthesize(obj.points, obj.camera, replace(synthesis, grasps=pool_size), rng)
        except SynthesisError:
            pool = Grasps.stack([])
        picks = np.sort(rng.choice(len(pool), size=min(params.proposed_per_capture, len(pool)), replace=False))
        placed.append(pool.take(picks))
        intents += [PROPOSED_INTENT] * len(picks)
    grasps = Grasps.stack(placed)
    truth = compatibility(obj, grasps, params.rules) if len(grasps) else {t: np.zeros(0, bool) for t in TASKS}
    flipped = {t: rng.random(len(grasps)) < params.mislabel_rate for t in TASKS}
    labels = {t: truth[t] ^ flipped[t] for t in TASKS}
    return grasps, intents, labels, flipped
