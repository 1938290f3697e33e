"""Task-agnostic grasp scores the planner is compared with.

* ``antipodal``: what a stability-only planner would pick from the same synthesized grasps — the
  mean over the box's points of |n · closing|, the alignment of the surface normals with the
  closing axis (1 when the fingers would press on faces square to them, 0 when they would slide
  along them), as the antipodal heuristics of GPD-style planners score a parallel grasp from a
  cloud with normals. A box with no points scores 0.
* ``random``: one synthesized grasp drawn uniformly (seeded).
"""

from __future__ import annotations

import numpy as np

from holigrasp.grasping.grasps import Grasps


def antipodal_scores(normals: np.ndarray, grasps: Grasps, masks: list[np.ndarray]) -> np.ndarray:
    """(M,) mean |n · closing| over each box's points (module docstring)."""
    return np.array(
        [float(np.abs(normals[m] @ c).mean()) if m.any() else 0.0 for m, c in zip(masks, grasps.closing, strict=True)]
    )
