"""DVC stage ``uci_metric``: LMCA, LMCA-OD, RLMCA, LMNN and Diag-LMNN on UCI data (thesis Tables 0.1, 0.3, 0.4).

For every dataset and random stratified 70/30 split: the five methods with a k-NN classifier
(accuracy, projection dimension, zero columns of L), and balanced against unbalanced LMCA with
one randomly drawn class against the rest (F1 of that class, accuracy). Writes the per-split
rows (Parquet) and the means as DVC metrics: ``uci_metric.json`` (per dataset and method: mean
accuracy, its std over splits, mean projection dimension, mean zero columns) and
``uci_balancing.json`` (per dataset: balanced and unbalanced mean F1 and accuracy).
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.model_selection import StratifiedShuffleSplit

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.datasets.uci import DatasetError, load
from holigrasp.evaluation.uci_protocol import BALANCING, METHODS, UciSettings, evaluate_balancing, evaluate_methods
from holigrasp.io.schemas import UCI_RESULTS
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.schema.uci_metric import UciParams
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)


def settings_of(params: UciParams) -> UciSettings:
    return UciSettings(params.k, params.cv_folds, tuple(params.c_grid), tuple(params.lam_per_pair_grid),
                       tuple(params.dim_fractions), params.mu, params.max_iter, params.max_iter_cv, params.tol,
                       params.zero_tol)  # fmt: skip


def evaluate_split(job) -> list[dict]:
    """Both checks on one (dataset, split)."""
    dataset, X, y, index, train, test, params = job
    rng = rng_for(params.seed, "uci", dataset, str(index))
    seed = int(rng.integers(2**31))
    kept = np.unique(y)[rng.integers(len(np.unique(y)))]
    settings = settings_of(params)
    base = {**dict.fromkeys(UCI_RESULTS.names), "dataset": dataset, "split": index}
    rows = [{**base, "check": "methods", **row} for row in evaluate_methods(X, y, train, test, settings, seed)]
    for row in evaluate_balancing(X, y, train, test, kept, settings, seed):
        rows.append({**base, "check": "balancing", "method": row.pop("balancing"), "kept_class": str(kept), **row})
    return rows


def summary(results: pd.DataFrame) -> tuple[dict, dict]:
    """(uci_metric, uci_balancing) metrics: means over splits per dataset and method."""
    methods = results[results.check == "methods"]
    metric = {
        dataset: {
            method: {
                "accuracy": round(float(part.accuracy.mean()), 6),
                "std": round(float(part.accuracy.std(ddof=0)), 6),
                "dimension": round(float(part.dimension.mean()), 4),
                "zero_columns": round(float(part.zero_columns.mean()), 4),
                "unconverged": int((~part.converged.astype(bool)).sum()),  # final fits, of one per split
                "cv_unconverged": int(part.cv_unconverged.sum()),  # of cv_fits, stopped at max_iter_cv
                "cv_fits": int(part.cv_fits.sum()),
            }
            for method in METHODS
            for part in [frame[frame.method == method]]
        }
        for dataset, frame in methods.groupby("dataset", sort=False)
    }
    balancing = results[results.check == "balancing"]
    balance = {
        dataset: {
            variant: {
                "f1": round(float(part.f1.mean()), 6),
                "accuracy": round(float(part.accuracy.mean()), 6),
                "unconverged": int((~part.converged.astype(bool)).sum()),
            }
            for variant in BALANCING
            for part in [frame[frame.method == variant]]
        }
        for dataset, frame in balancing.groupby("dataset", sort=False)
    }
    return metric, balance


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"), help="parameters file (section uci)")
    parser.add_argument("--results", type=Path, required=True, help="output: per-split rows (Parquet)")
    parser.add_argument("--metrics", type=Path, required=True, help="output: uci_metric.json")
    parser.add_argument("--balancing", type=Path, required=True, help="output: uci_balancing.json")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    params = stage_params(args.params, uci=UciParams).uci
    jobs = []
    for dataset in params.datasets:
        try:
            X, y = load(dataset)
        except DatasetError as exc:
            raise StageError(str(exc)) from exc
        seed = int(rng_for(params.seed, "uci-splits", dataset).integers(2**31))
        sss = StratifiedShuffleSplit(n_splits=params.splits, test_size=params.test_size, random_state=seed)
        jobs += [(dataset, X, y, i, np.sort(a), np.sort(b), params) for i, (a, b) in enumerate(sss.split(X, y))]
    try:
        outcomes = parallel_map(evaluate_split, jobs, params.workers, "uci", not args.no_progress)
    except ValueError as exc:
        raise StageError(f"uci: {exc}") from exc
    rows = [row for split_rows in outcomes for row in split_rows]
    metric, balance = summary(pd.DataFrame(rows))
    write_table(args.results, rows, UCI_RESULTS, {"datasets": list(params.datasets)})
    write_json(args.metrics, metric)
    write_json(args.balancing, balance)
    log.info("%d datasets x %d splits evaluated", len(params.datasets), params.splits)


if __name__ == "__main__":
    run_stage("uci_metric", main)
