"""Report section: the demonstrations (rules, counts, boxes drawn on captures) and Table 0.11."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from holigrasp.camera import transform_points
from holigrasp.grasping.demonstrator import PLACEMENTS
from holigrasp.grasping.demos import grasps_of
from holigrasp.grasping.rules import rule_sentences
from holigrasp.grasping.tasks import (
    TASKS,
    THESIS_COUNTS,
    THESIS_NONZERO,
    THESIS_NONZERO_SHARE_TASKS,
    THESIS_TABLE_0_11,
    THESIS_TOTAL_0_11,
    task_column,
)
from holigrasp.io.capture_index import read_capture
from holigrasp.perception.clouds import read_cloud
from holigrasp.report.affordance_section import choice_sentence, convergence_sentence, margin_sentence
from holigrasp.report.document import Report
from holigrasp.schema.demonstrate import TaskRuleParams

METHODS = ("knn", "rlmca", "svm", "random")
MODE_TITLES = {
    "random": "random 70/30 splits over grasps (the thesis protocol)",
    "instance": "70/30 splits holding out whole object instances",
    "category": "70/30 splits holding out whole object categories",
}
INTENT_COLOURS = {"HandleGrasp": "tab:red", "Tool": "tab:purple", "LiftTop": "tab:orange", "Squeeze": "tab:green",
                  "HandOver": "tab:blue", "Pouring": "tab:cyan", "PickUp": "gold", "proposed": "white"}  # fmt: skip
SHOWCASE = ("mug", "teapot", "pot", "hammer", "knife", "water_bottle", "spray_bottle", "milk_carton", "frying_pan")
EDGES = [(i, j) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1]  # box corners one sign apart


def project(points: np.ndarray, camera_in_support: np.ndarray, capture: pd.Series) -> np.ndarray:
    """(N, 2) pixel coordinates (u, v) of support-frame points seen by the capture's camera."""
    optical = transform_points(np.linalg.inv(camera_in_support), points)
    return np.stack([capture.fx * optical[:, 0] / optical[:, 2] + capture.cx,
                     capture.fy * optical[:, 1] / optical[:, 2] + capture.cy], axis=1)  # fmt: skip


def demonstrations_figure(demos: pd.DataFrame, captures_path: Path, clouds: Path) -> plt.Figure | None:
    """Captures of showcase categories with every demonstrated grasp box drawn in its intent's colour."""
    captures = pd.read_parquet(captures_path).set_index("capture_id", drop=False)
    picks = [demos[demos.category == c].capture_id.min() for c in SHOWCASE if (demos.category == c).any()][:6]
    if not picks:
        return None
    cols = 3
    rows = int(np.ceil(len(picks) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, capture_id in zip(axes.ravel(), picks, strict=False):
        capture = captures.loc[capture_id]
        rgb = read_capture(captures_path, capture).rgb
        cloud, camera = read_cloud(clouds, capture_id)
        rows_of = demos[demos.capture_id == capture_id]
        corners = grasps_of(rows_of).corners()
        pixels = cloud["pixels"]
        lo, hi = pixels.min(0) - 40, pixels.max(0) + 40
        ax.imshow(rgb)
        for intent, box in zip(rows_of.intent, corners, strict=True):
            uv = project(box, camera, capture)
            for i, j in EDGES:
                ax.plot(uv[[i, j], 0], uv[[i, j], 1], color=INTENT_COLOURS.get(intent, "black"), lw=1.4)
        ax.set_xlim(max(lo[0], 0), min(hi[0], rgb.shape[1]))
        ax.set_ylim(min(hi[1], rgb.shape[0]), max(lo[1], 0))
        ax.set_title(f"{capture_id}: {len(rows_of)} grasps", fontsize=9)
    handles = [plt.Line2D([], [], color=c, lw=2, label=name) for name, c in INTENT_COLOURS.items()]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, facecolor="0.8")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    return fig


def _cell(f1: float, accuracy: float, best: bool) -> str:
    text = f"{f1:.2f} ({100 * accuracy:.1f})"
    return f"**{text}**" if best else text


def task_table(results: pd.DataFrame) -> list[list[str]]:
    """Table 0.11: per task (pos, neg) kNN, RLMCA, % non-zero, SVM, random; the thesis's RLMCA; best F1 in bold."""
    means = results.groupby(["task", "method"])[["f1", "accuracy", "nonzero_share"]].mean()
    counts = results.groupby("task")[["positives", "negatives"]].first()
    rows = []
    for task in [t for t in TASKS if t in counts.index]:
        scores = {m: means.loc[(task, m)] for m in METHODS}
        best = max(s.f1 for s in scores.values())
        pos, neg = counts.loc[task]
        thesis_f1, thesis_acc = THESIS_TABLE_0_11[task]["rlmca"]
        rows.append([f"{task} ({pos},{neg})",
                     *[_cell(scores[m].f1, scores[m].accuracy, scores[m].f1 == best) for m in ("knn", "rlmca")],
                     f"{100 * scores['rlmca'].nonzero_share:.0f}%",
                     *[_cell(scores[m].f1, scores[m].accuracy, scores[m].f1 == best) for m in ("svm", "random")],
                     f"{thesis_f1:.2f} ({thesis_acc:.1f}), {100 * THESIS_NONZERO[task]:.0f}%"])  # fmt: skip
    total = results.groupby("method")[["f1", "accuracy", "nonzero_share"]].mean()
    best = total.f1.max()
    thesis_f1, thesis_acc = THESIS_TOTAL_0_11["rlmca"]
    rows.append(["Total", *[_cell(total.loc[m].f1, total.loc[m].accuracy, total.loc[m].f1 == best) for m in ("knn", "rlmca")],
                 f"{100 * total.loc['rlmca'].nonzero_share:.0f}%",
                 *[_cell(total.loc[m].f1, total.loc[m].accuracy, total.loc[m].f1 == best) for m in ("svm", "random")],
                 f"{thesis_f1:.2f} ({thesis_acc:.1f}), {100 * THESIS_NONZERO_SHARE_TASKS:.0f}%"])  # fmt: skip
    return rows


def add_demonstrations_section(report: Report, demos_path: Path, metrics_path: Path, rules: TaskRuleParams,
                               captures_path: Path, clouds: Path) -> None:  # fmt: skip
    demos = pd.read_parquet(demos_path)
    metrics = json.loads(metrics_path.read_text())
    report.heading("Demonstrated task grasps")
    report.text(
        "The thesis's human demonstrator placed grasps on each object and marked every grasp compatible or not with "
        "seven tasks (§5.h.1). A simulated demonstrator stands in: on every segmented capture it places grasps for "
        "the tasks the object offers, with a person's jitter, and annotates a few the robot's synthesis proposes; "
        "the rules below — which "
        "look at the ground-truth parts the box holds, where on the object it sits, from where the hand comes and "
        "how the object would hang from it — label every grasp for every task; a few labels are then flipped "
        f"(annotation slips: {metrics['labels_flipped']} of {metrics['grasps']} grasps have one). This table is "
        "exactly what the per-task transforms must recover from the features."
    )
    sentences = rule_sentences(rules)
    report.table(["Task", "how a grasp is placed for it", "a grasp is compatible when"],
                 [[t, PLACEMENTS[t], sentences[t]] for t in TASKS] + [["proposed", PLACEMENTS["proposed"], "—"]])  # fmt: skip
    rows = []
    for task in TASKS:
        ours = metrics["per_task"][task]
        placed = metrics["per_intent"].get(task, 0)
        held = demos[demos.intent == task][task_column(task)].astype(bool).mean() if placed else float("nan")
        rows.append([task, placed, f"{held:.0%}", ours["positives"], ours["negatives"], *THESIS_COUNTS[task]])
    report.table(["Task", "placed for it", "of those compatible", "positives", "negatives", "thesis positives",
                  "thesis negatives"], rows,
                 f"{metrics['grasps']} grasps on {metrics['captures']} captures of {metrics['objects']} objects "
                 f"({metrics['per_intent'].get('proposed', 0)} proposed by the robot); every grasp is labelled for every task. The "
                 "thesis's counts (Table 0.11) beside ours: `demonstrate.counts: thesis` reproduces them.")  # fmt: skip
    fig = demonstrations_figure(demos, captures_path, clouds)
    if fig is not None:
        report.figure(fig, "demonstrations", "Demonstrated grasp boxes drawn on captures, coloured by the task each "
                      "was placed for (white: proposed by the robot); the box is the volume between the fingers.")  # fmt: skip


def add_tasks_section(report: Report, results_path: Path) -> None:
    results = pd.read_parquet(results_path)
    report.heading("Task-specific grasp classification (Table 0.11)")
    report.text(
        "Per task a binary problem over the demonstrated grasps, by the protocol of the affordances: standardised "
        "features (the grasp vector of §5.g.1, with two grasp measures of ours beside those of §4.b.1: the offset of "
        "the grasp from the object's middle on each principal axis, and gravity's lever about the closing axis — "
        "see holigrasp.features.grasp), RLMCA (d = 3, k = 3, c and λ per weighted target pair cross-validated over "
        "5 folds, each fold fit from its own random start, the best fold's transform starting the final fit, target "
        "neighbours taken from other objects) with kNN on top, "
        "against kNN and a linear SVM with a cross-validated PCA dimension and a classifier that answers at random. "
        f"Cells: mean F1 (accuracy %) over {results.split.nunique()} splits; the best F1 of a row in bold; % = "
        "RLMCA's share of non-zero columns. The last column is RLMCA's row of thesis Table 0.11 (a human's "
        "demonstrations on a Kinect, 119 grasps at most per task), for orientation only. "
        + convergence_sentence(results)
        + " "
        + choice_sentence(results, "tasks")
    )
    for mode, frame in results.groupby("mode", sort=False):
        report.heading(f"Table 0.11, {MODE_TITLES.get(mode, mode)}", 3)
        report.table(["Task (pos,neg)", "kNN", "RLMCA", "% non-zero", "SVM", "random", "thesis RLMCA"],
                     task_table(frame), margin_sentence(frame, "task"))  # fmt: skip
