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


# Thesis Table 0.9: F1 (accuracy %) of kNN, RLMCA and linear SVM, and RLMCA's share of non-zero columns.
THESIS_TABLE_0_9: dict[str, dict[str, tuple[float, float]]] = {
    "Containing": {"knn": (0.87, 87.6), "rlmca": (0.91, 91.9), "svm": (0.92, 93.0)},
    "Cutting": {"knn": (0.36, 95.2), "rlmca": (0.43, 95.7), "svm": (0.22, 94.9)},
    "Drinking": {"knn": (0.64, 90.4), "rlmca": (0.79, 94.1), "svm": (0.71, 91.6)},
    "Eating From": {"knn": (0.67, 94.0), "rlmca": (0.6, 93.2), "svm": (0.59, 92.5)},
    "Hammering": {"knn": (0.32, 92.3), "rlmca": (0.48, 93.0), "svm": (0.31, 92.9)},
    "Handle Grasp": {"knn": (0.77, 91.4), "rlmca": (0.85, 94.0), "svm": (0.83, 92.8)},
    "Hanging": {"knn": (0.37, 79.8), "rlmca": (0.49, 82.1), "svm": (0.07, 81.6)},
    "Lifting Top": {"knn": (0.63, 77.3), "rlmca": (0.63, 79.0), "svm": (0.69, 80.0)},
    "Loop Grasp": {"knn": (0.38, 87.0), "rlmca": (0.45, 86.6), "svm": (0.0, 87.6)},
    "Opening": {"knn": (0.86, 87.1), "rlmca": (0.89, 90.0), "svm": (0.89, 90.4)},
    "Playing": {"knn": (0.51, 96.0), "rlmca": (0.64, 96.4), "svm": (0.62, 96.2)},
    "Pounding": {"knn": (0.68, 78.1), "rlmca": (0.78, 85.8), "svm": (0.75, 82.4)},
    "Pouring": {"knn": (0.88, 84.4), "rlmca": (0.9, 87.9), "svm": (0.9, 87.6)},
    "Putting": {"knn": (0.73, 88.8), "rlmca": (0.83, 92.6), "svm": (0.79, 90.2)},
    "Rolling": {"knn": (0.79, 83.2), "rlmca": (0.78, 83.1), "svm": (0.78, 82.6)},
    "Scraping": {"knn": (0.77, 93.4), "rlmca": (0.78, 93.6), "svm": (0.79, 93.4)},
    "Shaking": {"knn": (0.86, 86.4), "rlmca": (0.9, 90.8), "svm": (0.91, 91.5)},
    "Spraying": {"knn": (0.07, 96.3), "rlmca": (0.33, 96.4), "svm": (0.05, 96.2)},
    "Squeezing": {"knn": (0.6, 73.0), "rlmca": (0.68, 78.5), "svm": (0.66, 76.4)},
    "Squeezing Out": {"knn": (0.37, 95.8), "rlmca": (0.45, 95.5), "svm": (0.46, 95.8)},
    "Stacking": {"knn": (0.78, 94.6), "rlmca": (0.81, 95.2), "svm": (0.72, 93.0)},
    "Stirring": {"knn": (0.7, 92.5), "rlmca": (0.86, 96.0), "svm": (0.8, 94.1)},
    "Tool": {"knn": (0.84, 94.1), "rlmca": (0.91, 96.5), "svm": (0.89, 95.7)},
}  # fmt: skip
THESIS_NONZERO_SHARE = 0.37  # Table 0.9, "Total" row


def column_name(affordance: str) -> str:
    """Parquet column of an affordance label: ``"Handle Grasp"`` → ``"aff_handle_grasp"``."""
    return "aff_" + affordance.lower().replace(" ", "_")


# Thesis Table 0.10: the three nearest affordances of each by the KL divergence of their magnitude Gaussians
# (the thesis's "Handle Grasping", "Loop Grasping" are our "Handle Grasp", "Loop Grasp").
THESIS_TABLE_0_10: dict[str, tuple[str, str, str]] = {
    "Containing": ("Shaking", "Opening", "Squeezing"), "Cutting": ("Tool", "Hammering", "Stirring"),
    "Drinking": ("Putting", "Loop Grasp", "Tool"), "Eating From": ("Putting", "Loop Grasp", "Drinking"),
    "Hammering": ("Tool", "Stirring", "Scraping"), "Handle Grasp": ("Tool", "Scraping", "Stirring"),
    "Hanging": ("Loop Grasp", "Drinking", "Spraying"), "Lifting Top": ("Opening", "Squeezing", "Containing"),
    "Loop Grasp": ("Hanging", "Drinking", "Rolling"), "Opening": ("Containing", "Shaking", "Lifting Top"),
    "Playing": ("Pounding", "Shaking", "Spraying"), "Pounding": ("Rolling", "Squeezing", "Drinking"),
    "Pouring": ("Shaking", "Containing", "Opening"), "Putting": ("Drinking", "Loop Grasp", "Hanging"),
    "Rolling": ("Pounding", "Lifting Top", "Squeezing"), "Scraping": ("Tool", "Stirring", "Handle Grasp"),
    "Shaking": ("Containing", "Opening", "Squeezing"), "Spraying": ("Hanging", "Squeezing Out", "Squeezing"),
    "Squeezing": ("Containing", "Shaking", "Lifting Top"), "Squeezing Out": ("Spraying", "Squeezing", "Lifting Top"),
    "Stacking": ("Lifting Top", "Squeezing", "Putting"), "Stirring": ("Scraping", "Tool", "Hammering"),
    "Tool": ("Handle Grasp", "Scraping", "Stirring"),
}  # fmt: skip
