"""The 23 affordances of thesis Table 0.9 and the thesis dataset's label counts.

``THESIS_COUNTS`` holds the (positives, negatives) printed beside each affordance in
Table 0.9 (265–266 RGBD captures); the report compares the simulated dataset's shares with them.
"""

from __future__ import annotations

AFFORDANCES: tuple[str, ...] = (
    "Containing", "Cutting", "Drinking", "Eating From", "Hammering", "Handle Grasp", "Hanging",
    "Lifting Top", "Loop Grasp", "Opening", "Playing", "Pounding", "Pouring", "Putting",
    "Rolling", "Scraping", "Shaking", "Spraying", "Squeezing", "Squeezing Out", "Stacking",
    "Stirring", "Tool",
)  # fmt: skip

THESIS_COUNTS: dict[str, tuple[int, int]] = {
    "Containing": (124, 142), "Cutting": (11, 255), "Drinking": (36, 230),
    "Eating From": (25, 241), "Hammering": (21, 245), "Handle Grasp": (56, 210),
    "Hanging": (45, 221), "Lifting Top": (79, 187), "Loop Grasp": (31, 235),
    "Opening": (118, 148), "Playing": (16, 250), "Pounding": (86, 180), "Pouring": (162, 104),
    "Putting": (56, 210), "Rolling": (105, 161), "Scraping": (41, 225), "Shaking": (127, 139),
    "Spraying": (9, 257), "Squeezing": (89, 177), "Squeezing Out": (14, 252),
    "Stacking": (38, 228), "Stirring": (39, 227), "Tool": (53, 213),
}  # fmt: skip


def column_name(affordance: str) -> str:
    """Parquet column of an affordance label: ``"Handle Grasp"`` → ``"aff_handle_grasp"``."""
    return "aff_" + affordance.lower().replace(" ", "_")
