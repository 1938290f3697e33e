"""The grasping tasks of thesis §5.h and the thesis's figures for them (Tables 0.11 and 0.12).

``TASKS`` are the seven tasks the thesis's demonstrator annotated every grasp with (§5.h.1:
"handle, hand over, pouring, lift top, pick up, squeeze, tool"). A grasp's compatibility with
task ``t`` is the boolean column :func:`task_column` (``task_handle_grasp`` …) of
``data/raw/demos.parquet``.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd

TASKS: tuple[str, ...] = ("HandleGrasp", "HandOver", "LiftTop", "PickUp", "Pouring", "Squeeze", "Tool")


def task_column(task: str) -> str:
    """Column of a task label: ``"HandleGrasp"`` → ``"task_handle_grasp"``."""
    return "task_" + re.sub(r"(?<!^)(?=[A-Z])", "_", task).lower()


# Table 0.11: (positives, negatives) beside each task, and F1 (accuracy %) of kNN, RLMCA, linear SVM and random.
THESIS_COUNTS: dict[str, tuple[int, int]] = {
    "HandleGrasp": (20, 25), "HandOver": (94, 25), "LiftTop": (20, 14), "PickUp": (82, 34),
    "Pouring": (35, 34), "Squeeze": (9, 16), "Tool": (13, 16),
}  # fmt: skip
THESIS_TABLE_0_11: dict[str, dict[str, tuple[float, float]]] = {
    "HandleGrasp": {"knn": (0.52, 58.3), "rlmca": (0.64, 70.9), "svm": (0.6, 66.9), "random": (0.45, 48.6)},
    "HandOver": {"knn": (0.84, 73.1), "rlmca": (0.84, 73.7), "svm": (0.87, 77.2), "random": (0.63, 51.6)},
    "LiftTop": {"knn": (0.61, 58.8), "rlmca": (0.63, 61.6), "svm": (0.59, 64.0), "random": (0.53, 50.8)},
    "PickUp": {"knn": (0.82, 72.3), "rlmca": (0.8, 71.3), "svm": (0.79, 70.4), "random": (0.59, 49.5)},
    "Pouring": {"knn": (0.59, 58.5), "rlmca": (0.69, 67.4), "svm": (0.64, 63.2), "random": (0.48, 49.3)},
    "Squeeze": {"knn": (0.31, 54.9), "rlmca": (0.39, 58.3), "svm": (0.39, 58.9), "random": (0.36, 46.9)},
    "Tool": {"knn": (0.31, 40.4), "rlmca": (0.41, 50.7), "svm": (0.39, 48.0), "random": (0.42, 48.4)},
}  # fmt: skip
THESIS_NONZERO: dict[str, float] = {
    "HandleGrasp": 0.10, "HandOver": 0.31, "LiftTop": 0.07, "PickUp": 0.28, "Pouring": 0.25, "Squeeze": 0.23,
    "Tool": 0.12,
}  # fmt: skip
THESIS_TOTAL_0_11: dict[str, tuple[float, float]] = {
    "knn": (0.57, 59.5),
    "rlmca": (0.63, 64.8),
    "svm": (0.61, 64.08),
    "random": (0.49, 49.3),
}
THESIS_NONZERO_SHARE_TASKS = 0.19  # Table 0.11, "Total": RLMCA keeps 19 % of the 384 columns

# Table 0.12: the three nearest tasks of each by the KL divergence of their magnitude Gaussians.
THESIS_TABLE_0_12: dict[str, tuple[str, str, str]] = {
    "HandOver": ("Squeeze", "Pouring", "HandleGrasp"), "HandleGrasp": ("Pouring", "LiftTop", "Squeeze"),
    "LiftTop": ("Squeeze", "Tool", "HandleGrasp"), "PickUp": ("Tool", "Squeeze", "LiftTop"),
    "Pouring": ("HandleGrasp", "Squeeze", "LiftTop"), "Squeeze": ("HandOver", "HandleGrasp", "PickUp"),
    "Tool": ("Squeeze", "HandleGrasp", "HandOver"),
}  # fmt: skip


def task_problem(features: pd.DataFrame, demos: pd.DataFrame, task: str, columns: list[str]):
    """One task's binary problem over the grasps labelled for it, as the ``tasks`` stage poses it.

    ``features`` are the rows of ``grasps.parquet``, ``demos`` those of ``demos.parquet`` indexed by
    ``grasp_id``. Returns (X (n, D), y (n,) 0/1, object ids (n,), categories (n,), labelled (N,) mask
    over ``features``), in the row order of ``features``; the ``grasp_planning`` stage rebuilds
    the stage's splits from exactly this.
    """
    labels = demos.loc[features.grasp_id, task_column(task)]
    labelled = labels.notna().to_numpy()
    X = features.loc[labelled, columns].to_numpy(dtype=np.float64)
    y = labels[labelled].astype(bool).to_numpy().astype(int)
    return X, y, features.object_id.to_numpy()[labelled], features.category.to_numpy()[labelled], labelled


def true_labels(demos: pd.DataFrame, task: str) -> np.ndarray:
    """(N,) a task's labels with the annotation slips undone (the ``flipped`` column of ``demos.parquet``)."""
    flipped = demos["flipped"].fillna("").str.split(",").apply(lambda tasks: task in tasks).to_numpy()
    return demos[task_column(task)].fillna(False).astype(bool).to_numpy() ^ flipped
