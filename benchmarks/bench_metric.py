"""Metric learning on the default affordance features: one RLMCA fit against LMNN and NCA.

Same data in one run, each fit repeated 10 times (shared among run.py's rounds, a warm-up in each), the
methods taking turns (timing.py): the stacked features of ``data/features/objects.parquet`` (run
``make repro`` first), the Pouring labels, one stratified 70/30 split, standardised; every
method projects to d = 3 and a 3-NN classifier scores the test part. Peers: metric-learn's
LMNN (0.7.0, through :mod:`holigrasp.metric.compat`) and scikit-learn's
NeighborhoodComponentsAnalysis; beside them our LMNN and Diag-LMNN (thesis Alg. 1, the full D × D
metric, which is why they are not in the per-affordance protocol: at these fit times its 1150 fits
would add about 27 min (LMNN) or 11 min (Diag-LMNN) on 2 processes). Then the protocol of one affordance (25 random splits with
5-fold cross-validation over the c × λ grid and the two baselines) is timed, and the whole
per-affordance protocol (23 affordances, both split modes) extrapolated from it.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import pandas as pd
from sklearn.metrics import f1_score
from sklearn.model_selection import train_test_split
from sklearn.neighbors import KNeighborsClassifier, NeighborhoodComponentsAnalysis
from sklearn.preprocessing import StandardScaler

from holigrasp.affordances import AFFORDANCES
from holigrasp.evaluation.protocol import evaluate_baseline, evaluate_rlmca, settings_from, splits
from holigrasp.features.stack import read_feature_groups
from holigrasp.metric import RLMCA
from holigrasp.metric.compat import import_metric_learn
from holigrasp.metric.lmnn import LMNN
from holigrasp.params import load_params

from timing import conditions, interleaved, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
FEATURES = ROOT / "data" / "features" / "objects.parquet"
OBJECTS = ROOT / "data" / "raw" / "objects.parquet"


def run() -> dict:
    if not FEATURES.exists():
        raise SystemExit(f"{FEATURES} is missing: run `make repro` before `make bench`")
    params = load_params(ROOT / "params.yaml").affordances
    features = pd.read_parquet(FEATURES)
    columns = [c for cols in read_feature_groups(FEATURES).values() for c in cols]
    labels = pd.read_parquet(OBJECTS).set_index("object_id")
    X = features[columns].to_numpy()
    groups = features.object_id.to_numpy()
    y = labels.loc[groups, "aff_pouring"].to_numpy().astype(int)
    Xa, Xb, ya, yb = train_test_split(X, y, test_size=0.3, stratify=y, random_state=0)
    scaler = StandardScaler().fit(Xa)
    Xa, Xb = scaler.transform(Xa), scaler.transform(Xb)
    ml = import_metric_learn()
    methods = {
        "RLMCA (holigrasp, c=1, λ=300)": RLMCA(
            n_components=3, k=3, c=1.0, lam=300.0, max_iter=params.max_iter, random_state=0
        ),
        "LMNN (metric-learn 0.7, peer)": ml.LMNN(n_components=3, n_neighbors=3, random_state=0),
        "LMNN (holigrasp Alg. 1, d=D)": LMNN(k=3),
        "Diag-LMNN (holigrasp Alg. 1, d=D)": LMNN(k=3, diagonal=True),
        "NCA (scikit-learn, peer)": NeighborhoodComponentsAnalysis(n_components=3, random_state=0),
    }

    def fit(model):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return model.fit(Xa, ya)

    times = interleaved({name: (lambda m=model: fit(m)) for name, model in methods.items()}, repeats=10)
    ours = times["RLMCA (holigrasp, c=1, λ=300)"]
    rows = []
    for name, model in methods.items():  # each fitted by the runs above; scored on its last fit
        knn = KNeighborsClassifier(3).fit(model.transform(Xa), ya)
        pred = knn.predict(model.transform(Xb))
        rows.append([name, spread(times[name]), ratio(times[name], ours) if times[name] is not ours else "",
                     float(f1_score(yb, pred)), float((pred == yb).mean())])  # fmt: skip

    settings = settings_from(params)
    t0 = time.perf_counter()
    for train, test in splits(y, groups, "random", params.splits, params.test_size, seed=0):
        evaluate_rlmca(X, y, train, test, groups, settings, False, seed=0)
        for kind in ("knn", "svm"):
            evaluate_baseline(X, y, train, test, groups, kind, settings, False, seed=0)
    one = time.perf_counter() - t0
    whole = one * len(AFFORDANCES) * len(params.modes) / params.workers
    rows.append([f"protocol, Pouring: {params.splits} splits x CV grid, 1 process (one run, a workload)",
                 f"{one:.3g}", "", None, None])  # fmt: skip
    return {
        "title": f"Metric learning on the affordance features (N={len(X)}, D={X.shape[1]}, d=3)",
        "columns": [
            "what",
            "seconds, median (min–max) of 10 interleaved fits",
            "time / RLMCA, run by run",
            "test F1",
            "test accuracy",
        ],  # fmt: skip
        "rows": rows,
        "notes": f"Whole per-affordance protocol extrapolated from the Pouring run: {whole / 60:.1f} min for "
        f"{len(AFFORDANCES)} affordances x {len(params.modes)} split modes on {params.workers} processes "
        f"(target: under 10 minutes for the random-split protocol). A ratio whose range holds 1 is a tie. "
        f"{conditions()}.",
    }
