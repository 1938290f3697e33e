"""LMNN on the UCI datasets: ours (thesis Alg. 1) against metric-learn's, and the Table 0.3/0.4 checks.

Same data in one run: Iris, Wine, Vowel and Balance, 5 random stratified 70/30 splits each,
standardised on the training part; both LMNNs learn the full metric with k = 3 and a 3-NN
classifier scores the test part. Time is the total fit time over the splits. Below the table,
Tables 0.3 and 0.4 as the ``uci_metric`` stage measured them (``data/uci/results.parquet``,
written by ``make repro``) beside the thesis.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.model_selection import StratifiedShuffleSplit
from sklearn.neighbors import KNeighborsClassifier
from sklearn.preprocessing import StandardScaler

from holigrasp.datasets.uci import DATASETS, load
from holigrasp.metric.compat import import_metric_learn
from holigrasp.metric.lmnn import LMNN
from holigrasp.report.uci_section import accuracy_table, dimension_table

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "data" / "uci" / "results.parquet"
SPLITS = 5


def _markdown(columns, rows) -> str:
    lines = ["| " + " | ".join(columns) + " |", "|" + "|".join("---" for _ in columns) + "|"]
    return "\n".join(lines + ["| " + " | ".join(map(str, row)) + " |" for row in rows])


def run() -> dict:
    ml = import_metric_learn()
    rows = []
    for name in DATASETS:
        X, y = load(name)
        seconds, accuracy = {"ours": 0.0, "peer": 0.0}, {"ours": [], "peer": []}
        for train, test in StratifiedShuffleSplit(SPLITS, test_size=0.3, random_state=0).split(X, y):
            scaler = StandardScaler().fit(X[train])
            Xa, Xb = scaler.transform(X[train]), scaler.transform(X[test])
            for who, model in (("ours", LMNN(k=3)), ("peer", ml.LMNN(n_neighbors=3, random_state=0))):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    t0 = time.perf_counter()
                    model.fit(Xa, y[train])
                    seconds[who] += time.perf_counter() - t0
                knn = KNeighborsClassifier(3).fit(model.transform(Xa), y[train])
                accuracy[who].append(knn.score(model.transform(Xb), y[test]))
        rows.append([f"{name} {X.shape}", seconds["ours"], seconds["peer"], seconds["peer"] / seconds["ours"],
                     100 * float(np.mean(accuracy["ours"])), 100 * float(np.mean(accuracy["peer"]))])  # fmt: skip
    if RESULTS.exists():
        results = pd.read_parquet(RESULTS)
        notes = (
            "The `uci_metric` stage (`dvc repro uci_metric`), "
            f"{results.split.nunique()} splits per dataset, accuracy (%) ± std, ours and thesis Table 0.3:\n\n"
            + _markdown(*accuracy_table(results))
            + "\n\nProjection dimension / zero columns, ours and thesis Table 0.4:\n\n"
            + _markdown(*dimension_table(results))
        )
    else:
        notes = f"{RESULTS} is missing: run `make repro` for the Table 0.3/0.4 comparison."
    return {
        "title": "LMNN on UCI data: holigrasp against metric-learn",
        "columns": [
            "dataset",
            "ours (s)",
            "metric-learn (s)",
            "metric-learn / ours",
            "ours acc. %",
            "metric-learn acc. %",
        ],
        "rows": rows,
        "notes": notes,
    }
