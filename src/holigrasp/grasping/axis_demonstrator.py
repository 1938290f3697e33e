"""The simulated demonstrator for the main-axis tasks store, pour and shake (thesis §5.l, Table 0.44).

In the thesis a person teleoperated the gripper to "an optimal grasping position" for each task on
objects standing on the table, and the relative grasp position on the object's main axis (0 at
its bottom, 1 at its top) was recorded. The simulated person chooses that position by a rule per
task and shape family that depends on the object's height H (m, along its up axis), as a person's
choice does — not one constant per task (:data:`AXIS_RULES`, printed in the report):

=======  ================  ===========================================  ===========================
task     family            relative position u                          why
=======  ================  ===========================================  ===========================
store    any               0.17 + 0.010 m / H                           low, a constant finger
                                                                        clearance above the table
pour     box (cuboids)     0.58 + 1.22 H / m                            high on tall boxes: the
                                                                        wrist stays above the spout
pour     cylinder          0.66 − 0.12 (H − 0.09 m) / m                 above the middle, lower on
                                                                        tall bottles (their weight)
shake    any               0.46 − 0.05 (H − 0.10 m) / m                 near the middle
=======  ================  ===========================================  ===========================

clipped to [0.1, 0.9], then a person's scatter N(0, ``position_noise``) added. The constants are
fitted to all twelve values of the thesis's Table 0.44 (the demonstrated ones and the held-out
ones in parentheses) at the catalogue's heights of its four objects, so the simulated person
grasps where the thesis's did; on the other catalogue objects the same rules extrapolate.

The family is the local shape of the object's body (:func:`holigrasp.grasping.objects.shape_class`):
``box`` for cuboids, ``cylinder`` for bottles and vessels. The grasp is then placed around the
cloud's main axis at u, from the side, with the box, opening, noise and reach check of the
``demonstrate`` stage's demonstrator (:func:`holigrasp.grasping.demonstrator.around`), and the
recorded value is the relative position of the placed grasp's centre — what the robot measures.
"""

from __future__ import annotations

import numpy as np

from holigrasp.grasping.demonstrator import around
from holigrasp.grasping.grasps import Grasps
from holigrasp.grasping.objects import ObservedObject, shape_class
from holigrasp.grasping.transfer import SUPPORT_UP, main_axis
from holigrasp.schema.demonstrate import DemonstrateParams

AXIS_RULES: dict[tuple[str, str], str] = {
    ("store", "any"): "0.17 + 0.010 m / H (low: a constant finger clearance above the table)",
    ("pour", "box"): "0.58 + 1.22 H / m (high on tall boxes: the wrist stays above the spout)",
    ("pour", "cylinder"): "0.66 - 0.12 (H - 0.09 m) / m (above the middle, lower on tall bottles)",
    ("shake", "any"): "0.46 - 0.05 (H - 0.10 m) / m (near the middle)",
}
LIMITS = (0.1, 0.9)


def family(obj: ObservedObject) -> str:
    """``box`` or ``cylinder``: the local shape of the object's body."""
    return "box" if shape_class("body", obj.template) == "box" else "cylinder"


def intended_position(task: str, shape_family: str, height_m: float) -> float:
    """The rule's relative position u (module table) before a person's scatter, clipped to [0.1, 0.9]."""
    if task == "store":
        u = 0.17 + 0.010 / height_m
    elif task == "pour":
        u = 0.58 + 1.22 * height_m if shape_family == "box" else 0.66 - 0.12 * (height_m - 0.09)
    elif task == "shake":
        u = 0.46 - 0.05 * (height_m - 0.10)
    else:
        raise ValueError(f"task {task!r} is not one of store, pour, shake")
    return float(np.clip(u, *LIMITS))


def demonstrate_on_axis(obj: ObservedObject, task: str, params: DemonstrateParams, position_noise: float,
                        min_ratio: float, rng: np.random.Generator) -> tuple[Grasps, float] | None:  # fmt: skip
    """A person's grasp for ``task`` and its measured relative position on the cloud's main axis; None if given up.

    ``params`` are the demonstrator's (box, opening, noise, reach check; the stage passes a
    teleoperator's smaller noise). Where the hand cannot be placed at the wanted position (too
    low for the palm above the table, too wide for the opening), the person tries the nearest
    positions instead, ±0.02, ±0.04, … of the axis, one try each of ``params.attempts``. The
    main axis is sought with the support plane's normal (the cloud's z) as :func:`main_axis` says.

    Raises :class:`holigrasp.grasping.transfer.MainAxisError` if the cloud has no clear main axis.
    """
    axis, lo, hi = main_axis(obj.points, min_ratio, SUPPORT_UP)
    wanted = float(np.clip(intended_position(task, family(obj), obj.height) + rng.normal(0.0, position_noise),
                           *LIMITS))  # fmt: skip
    along = obj.surface @ axis
    for attempt in range(params.attempts):
        shift = 0.02 * ((attempt + 1) // 2) * (1 if attempt % 2 else -1)  # 0, +0.02, -0.02, +0.04, ...
        target = float(np.clip(wanted + shift, *LIMITS))
        on_surface = (lo + target * (hi - lo) - along.min()) / np.ptp(along)
        grasp = around(obj, obj.surface, axis, float(np.clip(on_surface, 0.0, 1.0)), params, rng)
        if grasp is not None:
            return grasp, float((grasp.centre[0] @ axis - lo) / (hi - lo))
    return None
