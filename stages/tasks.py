"""DVC stage ``tasks``: RLMCA per task on the grasp features against kNN, linear SVM and random (thesis §5.h.2, Table 0.11).

Per task a binary problem over the demonstrated grasps labelled for it, evaluated by the
protocol the affordances use (:mod:`holigrasp.evaluation.protocol`): splits at random over
grasps (the thesis), holding out object instances, and holding out object categories. Writes
the per-split scores, every split's learned L (for the ``task_similarity`` stage) and headline
metrics.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from _common import StageError, run_stage, stage_params, write_json
from _protocol import run_protocol
from holigrasp.evaluation.protocol import settings_from, split_jobs, summary
from holigrasp.features.stack import read_feature_groups
from holigrasp.grasping.tasks import TASKS, task_problem
from holigrasp.io.atomic import atomic_path
from holigrasp.io.schemas import TASK_RESULTS
from holigrasp.io.tables import write_table
from holigrasp.schema.protocol import TaskParams

log = logging.getLogger(__name__)
METHODS = ("rlmca", "knn", "svm", "random")


def per_task(results: pd.DataFrame) -> dict:
    """Task → mode → method → mean F1 and accuracy over the splits."""
    means = results.groupby(["task", "mode", "method"])[["f1", "accuracy"]].mean().round(6)
    out: dict = {}
    for (task, mode, method), row in means.iterrows():
        out.setdefault(task, {}).setdefault(mode, {})[method] = {"f1": row.f1, "accuracy": row.accuracy}
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"), help="parameters file (section tasks)")
    parser.add_argument("--features", type=Path, required=True, help="data/features/grasps.parquet")
    parser.add_argument("--demos", type=Path, required=True, help="data/raw/demos.parquet (task labels)")
    parser.add_argument("--results", type=Path, required=True, help="output: per-split scores (Parquet)")
    parser.add_argument("--transforms", type=Path, required=True, help="output: learned L of every split (NPZ)")
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    params = stage_params(args.params, tasks=TaskParams).tasks
    features = pd.read_parquet(args.features)
    columns = [c for cols in read_feature_groups(args.features).values() for c in cols]
    demos = pd.read_parquet(args.demos).set_index("grasp_id")
    missing = sorted(set(demos.index) - set(features.grasp_id))
    if missing:
        raise StageError(f"{args.features}: no features for grasps {missing[:5]} of {args.demos}")
    jobs = []
    for task in TASKS:
        X, y, objects, categories, labelled = task_problem(features, demos, task, columns)
        if not labelled.any():
            raise StageError(f"{args.demos}: no grasp is labelled for task {task}")
        groups = {"random": objects, "instance": objects, "category": categories}
        try:
            jobs += split_jobs("tasks", task, X, y, {m: groups[m] for m in params.modes}, params.splits_by_mode(),
                               params.test_size, params.seed, settings_from(params), METHODS,
                               target_groups=objects)  # fmt: skip
        except ValueError as exc:
            raise StageError(f"task {task!r} splits: {exc}") from exc
    rows, transforms = run_protocol(jobs, params.workers, "task", not args.no_progress)
    results = pd.DataFrame(rows)
    with (
        atomic_path(args.results) as results_tmp,
        atomic_path(args.transforms) as npz_tmp,
        atomic_path(args.metrics) as metrics_tmp,
    ):
        write_table(results_tmp, rows, TASK_RESULTS, {"feature_columns": columns})
        with open(npz_tmp, "wb") as stream:
            np.savez(stream, columns=np.array(columns), **transforms)
        write_json(metrics_tmp, {**summary(results, METHODS, "task"), "per_task": per_task(results)})
    log.info("%d tasks x splits %s evaluated", len(TASKS), params.splits_by_mode())


if __name__ == "__main__":
    run_stage("tasks", main)
