"""DVC stage ``summary``: the headline figures of the run in one small metrics file, and the plots' data.

``dvc metrics show data/metrics/summary.json`` prints one row that fits a 100-column terminal
(DVC lays every metric out as a column, so the file holds seven figures, rounded to 3 decimals);
the detailed files beside it hold everything else (per split mode, per task, per dataset).

========  =====================================  =====================================================
key       figure                                 taken from
========  =====================================  =====================================================
f1.rlmca  affordance F1, RLMCA (random splits)   affordances.json ``by_mode.random.rlmca.f1``
f1.knn    affordance F1, k-NN baseline (random)  affordances.json ``by_mode.random.knn.f1``
task_f1   task compatibility F1, RLMCA (random)  tasks.json ``by_mode.random.rlmca.f1``
overlap   Table 0.10 neighbours shared (of 3)    similarity.json ``table_0_10.mean_overlap``
ami       CGPLVM AMI on Iris, labelled 30/70     uci_clustering.json ``labelled_30_70.d2.iris.cgplvm``
grasp     top-ranked grasp suits task and holds  grasp_planning.json ``planners.ours.overall.both_at_1``
transfer  transferred grasp does the task (sim)  transfer.json ``ablations.both.matrix.task_success``
========  =====================================  =====================================================

The plot data (``dvc plots show``; one JSON list of records per plot, declared in dvc.yaml):
per-affordance and per-task mean F1 by method (random splits), UCI k-NN accuracy by method,
clustering AMI by method (labelled 30/70, d = 2), and the segmentation IoU distribution
(captures per 0.05-wide IoU bin).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from _common import StageError, run_stage, write_json
from holigrasp.io.atomic import atomic_path

# key in summary.json (dots nest) -> (metrics file stem, dotted key inside it)
FIGURES = {
    "f1.rlmca": ("affordances", "by_mode.random.rlmca.f1"),
    "f1.knn": ("affordances", "by_mode.random.knn.f1"),
    "task_f1": ("tasks", "by_mode.random.rlmca.f1"),
    "overlap": ("similarity", "table_0_10.mean_overlap"),
    "ami": ("uci_clustering", "labelled_30_70.d2.iris.cgplvm"),
    "grasp": ("grasp_planning", "planners.ours.overall.both_at_1"),
    "transfer": ("transfer", "ablations.both.matrix.task_success"),
}


def lookup(metrics_dir: Path, stem: str, key: str):
    """The value at dotted ``key`` ("" for the whole file) of ``<metrics_dir>/<stem>.json`` (a StageError naming
    what is missing)."""
    path = metrics_dir / f"{stem}.json"
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise StageError(f"{path}: cannot read: {exc}") from exc
    for part in key.split(".") if key else ():
        if not isinstance(value, dict) or part not in value:
            raise StageError(f"{path}: no metric {key!r} (missing {part!r})")
        value = value[part]
    return value


def figure(metrics_dir: Path, stem: str, key: str) -> float:
    """The number at dotted ``key`` of ``<metrics_dir>/<stem>.json``, rounded to 3 decimals."""
    path, value = metrics_dir / f"{stem}.json", lookup(metrics_dir, stem, key)
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        raise StageError(f"{path}: {key} is {value!r}, not a number")
    return round(float(value), 3)


def summarise(metrics_dir: Path) -> dict:
    """summary.json's content: :data:`FIGURES` read from ``metrics_dir``, nested at the dots."""
    out: dict = {}
    for name, (stem, key) in FIGURES.items():
        *groups, leaf = name.split(".")
        node = out
        for group in groups:
            node = node.setdefault(group, {})
        node[leaf] = figure(metrics_dir, stem, key)
    return out


def mean_f1_by_method(results: Path, label: str) -> list[dict]:
    """Per label (affordance / task): the mean F1 over random splits of every method, one record per label."""
    table = pd.read_parquet(results, columns=[label, "mode", "method", "f1"])
    wide = table[table["mode"] == "random"].pivot_table(index=label, columns="method", values="f1", aggfunc="mean")
    return [{label: name, **{m: round(float(v), 4) for m, v in row.items()}} for name, row in wide.iterrows()]


def by_dataset(metrics_dir: Path, stem: str, key: str, value: str | None) -> list[dict]:
    """One record per dataset of ``<stem>.json`` at ``key``: every method's number (``value`` inside it, if given)."""
    node = lookup(metrics_dir, stem, key)
    try:
        return [{"dataset": dataset, **{m: v if value is None else v[value] for m, v in methods.items()}}
                for dataset, methods in node.items()]  # fmt: skip
    except (AttributeError, KeyError, TypeError) as exc:
        raise StageError(f"{metrics_dir / f'{stem}.json'}: {key or 'the file'} is not dataset -> method -> "
                         f"{value or 'number'} ({exc!r})") from exc  # fmt: skip


def iou_histogram(quality: Path, width: float = 0.05) -> list[dict]:
    """Captures per IoU bin of ``width`` (bin given by its lower edge), over the segmented captures."""
    iou = pd.read_parquet(quality, columns=["iou"]).iou.dropna().to_numpy()
    edges = np.linspace(0.0, 1.0, int(round(1.0 / width)) + 1)
    counts, _ = np.histogram(iou, bins=edges)
    return [{"iou": round(float(lo), 3), "captures": int(c)} for lo, c in zip(edges[:-1], counts, strict=True)]


def write_records(path: Path, records: list[dict]) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(records, indent=1, sort_keys=True) + "\n", encoding="utf-8")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    parser.add_argument("--metrics-dir", type=Path, required=True, help="folder of the stages' metrics files")
    parser.add_argument("--summary", type=Path, required=True, help="the headline file written")
    parser.add_argument("--affordance-results", type=Path, required=True, help="the affordances stage's results")
    parser.add_argument("--task-results", type=Path, required=True, help="the tasks stage's results")
    parser.add_argument("--quality", type=Path, required=True, help="the segment stage's per-capture quality")
    parser.add_argument("--plots", type=Path, required=True, help="folder the plots' data is written to")
    args = parser.parse_args()
    headline = summarise(args.metrics_dir)
    args.plots.mkdir(parents=True, exist_ok=True)
    write_records(args.plots / "affordance_f1.json", mean_f1_by_method(args.affordance_results, "affordance"))
    write_records(args.plots / "task_f1.json", mean_f1_by_method(args.task_results, "task"))
    write_records(args.plots / "uci_accuracy.json", by_dataset(args.metrics_dir, "uci_metric", "", "accuracy"))
    write_records(args.plots / "clustering_ami.json",
                  by_dataset(args.metrics_dir, "uci_clustering", "labelled_30_70.d2", None))  # fmt: skip
    write_records(args.plots / "segmentation_iou.json", iou_histogram(args.quality))
    write_json(args.summary, headline)


if __name__ == "__main__":
    run_stage("summary", main)
