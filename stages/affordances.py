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

from _common import StageError, run_stage, write_json
from holigrasp.affordances import AFFORDANCES, column_name
from holigrasp.evaluation.protocol import ProtocolSettings, evaluate_baseline, evaluate_rlmca, splits
from holigrasp.features.stack import read_feature_groups
from holigrasp.io.atomic import atomic_path
from holigrasp.io.schemas import AFFORDANCE_RESULTS as RESULTS
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.params import AffordanceParams, load_params
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)
METHODS = ("knn", "rlmca", "svm")


def settings_of(params: AffordanceParams) -> ProtocolSettings:
    return ProtocolSettings(params.k, params.n_components, tuple(params.c_grid), tuple(params.lam_grid), params.cv_folds,
                            params.max_iter, params.max_iter_cv, params.tol, tuple(params.pca_grid), params.svm_c)  # fmt: skip


def evaluate_split(job) -> tuple[list[dict], np.ndarray]:
    X, y, groups, affordance, mode, index, train, test, params = job
    settings = settings_of(params)
    seed = int(rng_for(params.seed, "affordances", affordance, mode, str(index)).integers(2**31))
    grouped = mode == "instance"
    base = {
        "affordance": affordance,
        "mode": mode,
        "split": index,
        "positives": int(y.sum()),
        "negatives": int(len(y) - y.sum()),
    }
    try:
        rlmca = evaluate_rlmca(X, y, train, test, groups, settings, grouped, seed)
    except ValueError as exc:
        raise StageError(f"affordance {affordance!r}, {mode} split {index}: {exc}") from exc
    components = rlmca.pop("components")
    rows = [{**dict.fromkeys(RESULTS.names), **base, "method": "rlmca", **rlmca}]
    for kind in ("knn", "svm"):
        rows.append({**dict.fromkeys(RESULTS.names), **base, "method": kind,
                     **evaluate_baseline(X, y, train, test, groups, kind, settings, grouped, seed)})  # fmt: skip
    return rows, components


def summary(results: pd.DataFrame) -> dict:
    """Mean F1 and accuracy per method over affordances and splits, per mode; the random mode at the top level."""

    def per_method(frame):
        out = {}
        for method in METHODS:
            part = frame[frame.method == method]
            out[method] = {"f1": round(float(part.f1.mean()), 6), "accuracy": round(float(part.accuracy.mean()), 6)}
        out["rlmca"]["nonzero_share"] = round(float(frame[frame.method == "rlmca"].nonzero_share.mean()), 6)
        return out

    modes = {mode: per_method(frame) for mode, frame in results.groupby("mode", sort=True)}
    top = modes.get("random", next(iter(modes.values())))
    return {
        **top,
        "by_mode": modes,
        "affordances": int(results.affordance.nunique()),
        "splits": int(results.split.nunique()),
    }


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

    params = load_params(args.params).affordances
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
        for mode in params.modes:
            seed = int(rng_for(params.seed, "splits", affordance, mode).integers(2**31))
            try:
                split_list = splits(y, groups, mode, params.splits, params.test_size, seed)
            except ValueError as exc:
                raise StageError(f"affordance {affordance!r}, {mode} splits: {exc}") from exc
            jobs += [(X, y, groups, affordance, mode, i, tr, te, params) for i, (tr, te) in enumerate(split_list)]
    outcomes = parallel_map(evaluate_split, jobs, params.workers, "affordances", not args.no_progress)
    rows = [row for split_rows, _ in outcomes for row in split_rows]
    transforms = {f"{job[3]}/{job[4]}/{job[5]:02d}": comp for job, (_, comp) in zip(jobs, outcomes, strict=True)}
    results = pd.DataFrame(rows)
    with (
        atomic_path(args.results) as results_tmp,
        atomic_path(args.transforms) as npz_tmp,
        atomic_path(args.metrics) as metrics_tmp,
    ):
        write_table(results_tmp, rows, RESULTS, {"feature_columns": columns})
        with open(npz_tmp, "wb") as stream:
            np.savez(stream, columns=np.array(columns), **transforms)
        write_json(metrics_tmp, summary(results))
    log.info("%d affordances x %d modes x %d splits evaluated", len(AFFORDANCES), len(params.modes), params.splits)


if __name__ == "__main__":
    run_stage("affordances", main)
