"""What a retraining run publishes: the headline metrics as a table, and a markdown summary.

The headline is the dozen figures a reader follows from run to run (F1 per method and split
mode, Table 0.10's overlap, CGPLVM's AMI, grasp and transfer success); a figure whose metrics file
does not exist yet (a partial pipeline) is left out. The summary holds the metric changes since
the last recorded run (``dvc metrics diff``), what the intake took and rejected, which stages ran,
the KL neighbour tables (affordances, tasks) and where the report is.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

# (what, metrics file under data/metrics, key path in it)
HEADLINE: list[tuple[str, str, tuple[str, ...]]] = [
    ("segmentation IoU with the ground-truth mask, mean", "segment.json", ("iou", "mean")),
    *[(f"affordance F1, {method}, {mode} splits", "affordances.json", ("by_mode", mode, method, "f1"))
      for mode in ("random", "instance") for method in ("rlmca", "knn", "svm")],
    *[(f"task F1, {method}, {mode} splits", "tasks.json", ("by_mode", mode, method, "f1"))
      for mode in ("random", "category") for method in ("rlmca", "knn")],
    ("Table 0.10 overlap (of 3 per row)", "similarity.json", ("table_0_10", "mean_overlap")),
    ("CGPLVM AMI, Iris, labelled 30/70, d = 2", "uci_clustering.json", ("labelled_30_70", "d2", "iris", "cgplvm")),
    ("grasp planning: task-correct and held at rank 1", "grasp_planning.json",
     ("planners", "ours", "overall", "both_at_1")),
    ("prototypes AMI, Detry, 5 clusters", "prototypes.json", ("ami", "detry", "5")),
    ("transfer MAE, thesis cells (points)", "transfer.json", ("mae_thesis_cells",)),
    ("transfer task success, both constraints", "transfer.json", ("ablations", "both", "matrix", "task_success")),
]  # fmt: skip


def _lookup(data: object, path: tuple[str, ...]) -> object:
    for key in path:
        if not isinstance(data, dict) or key not in data:
            return None
        data = data[key]
    return data


def headline(metrics_dir: Path) -> list[dict]:
    """``[{metric, value, file}]`` for every headline figure present in ``metrics_dir``."""
    loaded: dict[str, dict] = {}
    rows = []
    for what, name, path in HEADLINE:
        if name not in loaded:
            file = metrics_dir / name
            loaded[name] = json.loads(file.read_text(encoding="utf-8")) if file.is_file() else {}
        value = _lookup(loaded[name], path)
        if isinstance(value, int | float):
            rows.append({"metric": what, "value": round(float(value), 4), "file": f"data/metrics/{name}"})
    return rows


def neighbour_table(path: Path) -> str:
    """A KL neighbour Parquet (``data/similarity/*_neighbours.parquet``) as a markdown table; '' if absent."""
    if not path.is_file():
        return ""
    frame = pd.read_parquet(path)
    return markdown_table(list(frame.columns), frame.to_numpy().tolist())


CHANGE_COLUMNS = ["file", "metric", "before", "now", "change"]


def markdown_table(columns: list[str], rows: list[list[object]]) -> str:
    """A markdown table; None cells empty, floats to 4 significant figures."""

    def cell(value: object) -> str:
        return "" if value is None else f"{value:.4g}" if isinstance(value, float) else str(value)

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    return "\n".join(lines + ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows])


def summary_markdown(root: Path, changes: dict, intake: dict, ran: list[str], skipped: list[str]) -> str:
    """The run's markdown summary (module docstring); ``changes`` as :func:`~holigrasp.retraining.dvc_runs.write_changes` gives."""
    parts = ["# holigrasp retraining", ""]
    if changes["since"] is None:
        parts += ["## Metrics", "", "First recorded run: nothing to compare with yet.", ""]
    else:
        table = markdown_table(CHANGE_COLUMNS, changes["rows"]) if changes["rows"] else "No metric changed."
        parts += [f"## Metrics changed since {changes['since']} ({changes['since_finished']})", "", table, ""]
    parts += ["## Intake", "", f"Taken into data/external: {', '.join(intake['accepted']) or 'nothing'}."]
    for name, reason in intake["quarantined"].items():
        parts.append(f"- quarantined `{name}`: {reason}")
    if intake["waiting"]:
        parts.append(f"Left for a later run (being written, or waiting for a label): {', '.join(intake['waiting'])}.")
    parts += [f"- note: {note}" for note in intake.get("notes", [])]
    parts += [
        "",
        "## Stages",
        "",
        f"Ran: {', '.join(ran) or 'none'}. Unchanged, skipped: {', '.join(skipped) or 'none'}.",
        "",
    ]
    for title, name in (("Affordances (Table 0.10)", "affordance"), ("Tasks (Table 0.12)", "task")):
        table = neighbour_table(root / "data" / "similarity" / f"{name}_neighbours.parquet")
        if table:
            parts += [f"## KL neighbours: {title}", "", table, ""]
    report = root / "reports" / "index.html"
    parts += ["## Report", "", f"`{report}`" + ("" if report.is_file() else " (not built in this run)"), ""]
    return "\n".join(parts)
