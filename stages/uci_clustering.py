"""DVC stage ``uci_clustering``: CGPLVM against GP-LVM and scikit-learn clustering (thesis §3.l, Tables 0.7–0.8).

For every dataset, experiment (labelled 30/70, unlabelled 70/30) and split: each method's
setting is chosen (cross-validated AMI, or without labels CHI / AIC, also cross-validated),
refitted and scored by the AMI of train + predicted test labels (:mod:`holigrasp.gplvm.protocol`). Writes the per-split
rows (Parquet), the means as DVC metrics (``uci_clustering.json``: experiment → latent setting →
dataset → method → mean AMI) and, for the report's latent-space plots, one CGPLVM fitted to each
whole dataset (standardised or not, as chosen) with the setting the labelled experiment chose most often.
"""

from __future__ import annotations

import argparse
import json
import logging
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.model_selection import StratifiedShuffleSplit

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.datasets.uci import DatasetError, load
from holigrasp.gplvm.protocol import (
    EXPERIMENTS,
    LATENT,
    LATENT_POINTS,
    METHODS,
    RESULTS,
    TRAIN_SIZE,
    ClusteringSettings,
    build,
    evaluate_split,
)
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.schema.uci_clustering import ClusteringParams
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)


def evaluate_job(job) -> list[dict]:
    dataset, experiment, index, Y, y, train, test, params = job
    seed = int(rng_for(params.seed, "uci-clustering", dataset, experiment, str(index)).integers(2**31))
    rows = evaluate_split(experiment, Y, y, train, test, ClusteringSettings.of(params), seed)
    return [{"experiment": experiment, "dataset": dataset, "split": index, **row} for row in rows]


def summary(results: pd.DataFrame) -> dict:
    """experiment → latent → dataset → method → mean AMI (train + test) over splits."""
    means = results.groupby(["experiment", "latent", "dataset", "method"]).ami.mean()
    out: dict = {}
    for (experiment, latent, dataset, method), value in means.items():
        out.setdefault(experiment, {}).setdefault(latent, {}).setdefault(dataset, {})[method] = round(float(value), 6)
    return out


def latent_rows(dataset: str, Y: np.ndarray, y: np.ndarray, setting: dict, params: ClusteringParams) -> list[dict]:
    """Latent points (with cluster and true label) and inducing points of a CGPLVM on the whole dataset."""
    k = len(np.unique(y))
    seed = int(rng_for(params.seed, "uci-clustering-latent", dataset).integers(2**31))
    model = build("cgplvm", {**setting, "latent": 2}, k, ClusteringSettings.of(params), seed).fit(Y)[-1]
    rows = [{"dataset": dataset, "kind": "point", "index": i, "z1": float(a), "z2": float(b), "cluster": int(c),
             "label": str(t)} for i, ((a, b), c, t) in enumerate(zip(model.latent_, model.labels_, y, strict=True))]  # fmt: skip
    rows += [{"dataset": dataset, "kind": "inducing", "index": i, "z1": float(a), "z2": float(b), "cluster": int(c),
              "label": None} for i, ((a, b), c) in enumerate(zip(model.inducing_, model.inducing_clusters_, strict=True))]  # fmt: skip
    return rows


def clustering_jobs(params: ClusteringParams) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], list[tuple]]:
    """(dataset → (Y, y), the jobs): one per dataset, experiment and split, in that order (the rows' order)."""
    data, jobs = {}, []
    for dataset in params.datasets:
        data[dataset] = Y, y = load(dataset)
        for experiment in EXPERIMENTS:
            seed = int(rng_for(params.seed, "uci-clustering-splits", dataset, experiment).integers(2**31))
            sss = StratifiedShuffleSplit(params.splits_of(dataset), train_size=TRAIN_SIZE[experiment],
                                         random_state=seed)  # fmt: skip
            jobs += [(dataset, experiment, i, Y, y, np.sort(a), np.sort(b), params)
                     for i, (a, b) in enumerate(sss.split(Y, y))]  # fmt: skip
    return data, jobs


def run_order(jobs: list[tuple]) -> list[int]:
    """The order the jobs run in: larger datasets first (a short job ends the run), each dataset's experiments
    split by split in turn, taken one job per worker at a time."""
    return sorted(range(len(jobs)), key=lambda i: (-jobs[i][3].size, jobs[i][2], EXPERIMENTS.index(jobs[i][1])))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--params", type=Path, default=Path("params.yaml"), help="parameters file (section uci_clustering)"
    )
    parser.add_argument("--results", type=Path, required=True, help="output: per-split rows (Parquet)")
    parser.add_argument("--latent", type=Path, required=True, help="output: latent and inducing points (Parquet)")
    parser.add_argument("--metrics", type=Path, required=True, help="output: uci_clustering.json")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    params = stage_params(args.params, uci_clustering=ClusteringParams).uci_clustering
    try:
        data, jobs = clustering_jobs(params)
    except DatasetError as exc:
        raise StageError(str(exc)) from exc
    order = run_order(jobs)
    try:
        done = parallel_map(evaluate_job, [jobs[i] for i in order], params.workers, "uci clustering",
                            not args.no_progress, chunksize=1)  # fmt: skip
    except ValueError as exc:
        raise StageError(f"uci clustering: {exc}") from exc
    outcomes = [outcome for _, outcome in sorted(zip(order, done, strict=True), key=lambda pair: pair[0])]
    rows = [row for job_rows in outcomes for row in job_rows]
    results = pd.DataFrame(rows)
    latent = []
    for dataset, (Y, y) in data.items():
        chosen = results[(results.dataset == dataset) & (results.experiment == "labelled_30_70")
                         & (results.latent == "d2") & (results.method == "cgplvm")].setting  # fmt: skip
        setting = json.loads(Counter(chosen).most_common(1)[0][0])
        latent += latent_rows(dataset, Y, y, setting, params)
    write_table(args.results, rows, RESULTS, {"methods": list(METHODS), "latent": list(LATENT)})
    write_table(args.latent, latent, LATENT_POINTS, {"datasets": list(params.datasets)})
    write_json(args.metrics, summary(results))
    log.info("%d experiments evaluated on %s", len(EXPERIMENTS),
             ", ".join(f"{d} ({params.splits_of(d)} splits)" for d in params.datasets))  # fmt: skip


if __name__ == "__main__":
    run_stage("uci_clustering", main)
