"""DVC stage ``affordances``: RLMCA per affordance against kNN and linear SVM (thesis §4.f.2, Table 0.9).

For every affordance, split mode (random captures, or held-out object instances) and split:
cross-validated RLMCA (d = 3, k = 3) with kNN on top, and the kNN and linear-SVM baselines
with a cross-validated PCA dimension. Writes the per-split scores (Parquet), every split's
learned L (NPZ, for the similarity stage) and headline metrics (JSON).
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from _common import StageError, run_stage, stage_params, write_json
from _protocol import run_protocol
from holigrasp.affordances import AFFORDANCES, column_name
from holigrasp.evaluation.protocol import settings_from, split_jobs, summary
from holigrasp.features.stack import read_feature_groups
from holigrasp.io.atomic import atomic_path
from holigrasp.io.schemas import AFFORDANCE_RESULTS as RESULTS
from holigrasp.io.tables import write_table
from holigrasp.schema.protocol import AffordanceParams

log = logging.getLogger(__name__)
METHODS = ("rlmca", "knn", "svm")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--params", type=Path, default=Path("params.yaml"), help="parameters file (section affordances)"
    )
    parser.add_argument("--features", type=Path, required=True, help="data/features/objects.parquet")
    parser.add_argument("--objects", type=Path, required=True, help="data/raw/objects.parquet (affordance labels)")
    parser.add_argument("--results", type=Path, required=True, help="output: per-split scores (Parquet)")
    parser.add_argument("--transforms", type=Path, required=True, help="output: learned L of every split (NPZ)")
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    params = stage_params(args.params, affordances=AffordanceParams).affordances
    features = pd.read_parquet(args.features)
    columns = [c for cols in read_feature_groups(args.features).values() for c in cols]
    labels = pd.read_parquet(args.objects).set_index("object_id")
    missing = sorted(set(features.object_id) - set(labels.index))
    if missing:
        raise StageError(f"{args.objects}: no labels for objects {missing[:5]}")
    X = features[columns].to_numpy(dtype=np.float64)
    groups = features.object_id.to_numpy()
    jobs = []
    for affordance in AFFORDANCES:
        y = labels.loc[groups, column_name(affordance)].to_numpy().astype(int)
        try:
            jobs += split_jobs("affordances", affordance, X, y, dict.fromkeys(params.modes, groups), params.splits_by_mode(),
                               params.test_size, params.seed, settings_from(params), METHODS)  # fmt: skip
        except ValueError as exc:
            raise StageError(f"affordance {affordance!r} splits: {exc}") from exc
    rows, transforms = run_protocol(jobs, params.workers, "affordance", not args.no_progress)
    results = pd.DataFrame(rows)
    with (
        atomic_path(args.results) as results_tmp,
        atomic_path(args.transforms) as npz_tmp,
        atomic_path(args.metrics) as metrics_tmp,
    ):
        write_table(results_tmp, rows, RESULTS, {"feature_columns": columns})
        with open(npz_tmp, "wb") as stream:
            np.savez(stream, columns=np.array(columns), **transforms)
        write_json(metrics_tmp, summary(results, METHODS, "affordance"))
    log.info("%d affordances x splits %s evaluated", len(AFFORDANCES), params.splits_by_mode())


if __name__ == "__main__":
    run_stage("affordances", main)
