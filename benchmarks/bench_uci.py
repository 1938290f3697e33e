"""LMNN on the UCI datasets: ours (thesis Alg. 1) against metric-learn's, and the Table 0.3/0.4 checks.

Same data in one run: Iris, Wine, Vowel and Balance, and Breast Cancer (which the project never
tuned on), 5 random stratified 70/30 splits each,
standardised on the training part; both LMNNs learn the full metric with k = 3 and a 3-NN
classifier scores the test part. Time is one fit, the two LMNNs taking turns on the same split
(timing.py: a warm-up fit per round of run.py, 15 timed fits each in all, the splits in turn across the rounds,
the ratio run by run; a timed unit of all five splits took minutes, and its three pairs in a round were too few
to repeat). Below the table,
Tables 0.3 and 0.4 as the ``uci_metric`` stage measured them (``data/uci/results.parquet``,
written by ``make repro``) beside the thesis.
"""

from __future__ import annotations

import warnings
from itertools import product
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.datasets import load_breast_cancer
from sklearn.model_selection import StratifiedShuffleSplit
from sklearn.neighbors import KNeighborsClassifier
from sklearn.preprocessing import StandardScaler

from holigrasp.datasets.uci import DATASETS, load
from holigrasp.metric.compat import import_metric_learn
from holigrasp.metric.lmnn import LMNN
from holigrasp.report.uci_section import accuracy_table, dimension_table

from timing import conditions, interleaved, per_round, ratio, round_index, spread

ROOT = Path(__file__).resolve().parents[1]
REPEATS = 15  # timed fits of each contender in all, shared among run.py's rounds (the splits in turn)
RESULTS = ROOT / "data" / "uci" / "results.parquet"
SPLITS = 5


def _markdown(columns, rows) -> str:
    lines = ["| " + " | ".join(columns) + " |", "|" + "|".join("---" for _ in columns) + "|"]
    return "\n".join(lines + ["| " + " | ".join(map(str, row)) + " |" for row in rows])


# Beyond the thesis's four (never tuned on): scikit-learn's shipped copy of UCI Breast Cancer Wisconsin.
EXTRA = {"breast_cancer": lambda: load_breast_cancer(return_X_y=True)}


def _dataset_row(name: str, ml) -> list:
    """Both LMNNs on one dataset's splits: fit time (the two taking turns) and 3-NN test accuracy."""
    X, y = EXTRA[name]() if name in EXTRA else load(name)
    parts = []
    for train, test in StratifiedShuffleSplit(SPLITS, test_size=0.3, random_state=0).split(X, y):
        scaler = StandardScaler().fit(X[train])
        parts.append((scaler.transform(X[train]), scaler.transform(X[test]), y[train], y[test]))
    makers = {"ours": lambda: LMNN(k=3), "peer": lambda: ml.LMNN(n_neighbors=3, random_state=0)}
    fitted: dict[str, list] = {who: [None] * SPLITS for who in makers}
    # Each round goes on where the one before stopped (its warm-up fit and its share of the timed ones), so the
    # rounds time every split alike.
    calls = dict.fromkeys(makers, round_index() * (1 + per_round(REPEATS)))

    def fit(who: str, split: int) -> None:
        Xa, _, ya, _ = parts[split]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fitted[who][split] = makers[who]().fit(Xa, ya)

    def fit_next(who: str) -> None:  # the timed unit: one contender's fit on the next split, the two in step
        fit(who, calls[who] % SPLITS)
        calls[who] += 1

    # One call per timing (min_seconds=0), so that the i-th timings of the two are on the same split.
    times = interleaved({who: (lambda w=who: fit_next(w)) for who in makers}, repeats=REPEATS, min_seconds=0.0)
    # The splits this round did not reach, fitted untimed, for the accuracies.
    for who, split in product(makers, range(SPLITS)):
        if fitted[who][split] is None:
            fit(who, split)
    accuracy = {who: [KNeighborsClassifier(3).fit(m.transform(Xa), ya).score(m.transform(Xb), yb)
                      for m, (Xa, Xb, ya, yb) in zip(fitted[who], parts, strict=True)] for who in makers}  # fmt: skip
    return [f"{name} {X.shape}", spread(times["ours"]), spread(times["peer"]), ratio(times["peer"], times["ours"]),
            100 * float(np.mean(accuracy["ours"])), 100 * float(np.mean(accuracy["peer"]))]  # fmt: skip


def run() -> dict:
    ml = import_metric_learn()
    rows = [_dataset_row(name, ml) for name in (*DATASETS, *EXTRA)]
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
    notes = (
        f"Both fitted in turn, a warm-up fit per round, {REPEATS} timed fits each in all, the splits in turn (A ratio whose range holds 1 is a tie). {conditions()}.\n\n"
        + notes
    )
    return {
        "title": "LMNN on UCI data: holigrasp against metric-learn",
        "columns": [
            "dataset",
            f"ours (s per fit), median (min–max) of {REPEATS}",
            f"metric-learn (s per fit), median (min–max) of {REPEATS}",
            "metric-learn / ours, run by run",
            "ours acc. %",
            "metric-learn acc. %",
        ],
        "rows": rows,
        "notes": notes,
    }
