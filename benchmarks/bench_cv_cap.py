"""Does the cross-validation's iteration cap change what RLMCA's protocol chooses? (capped against converged CV)

The affordance and task protocols fit every cross-validation model with at most ``max_iter_cv``
proximal-gradient iterations (40 and 20 in params.yaml; the thesis's cheaper hinge approximation
of §3.d.1 plays that part there) and only the final fit runs to ``max_iter``. Here the same
splits are evaluated twice by :func:`holigrasp.evaluation.protocol.evaluate_rlmca`, once as
params.yaml says and once with ``max_iter_cv = max_iter`` (the CV fits run to the tolerance):
the share of splits where the chosen (c, λ) agree, the test F1 of both, and how many CV fits hit
the cap. Affordances: ``SPLITS_PER_AFFORDANCE`` (4) random splits of every affordance; tasks: one random
split of every task (a converged task CV costs about 5× the capped one). Quality, not speed.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from holigrasp.affordances import AFFORDANCES, column_name
from holigrasp.evaluation.protocol import evaluate_rlmca, settings_from, splits
from holigrasp.features.stack import read_feature_groups
from holigrasp.grasping.tasks import TASKS, task_problem
from holigrasp.params import load_params
from holigrasp.seeding import rng_for

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
SPLITS_PER_AFFORDANCE = 4


def problems(params):
    """(kind, label, X, y, groups, splits, settings, target_groups) of the labels the comparison runs on."""
    features = pd.read_parquet(DATA / "features" / "objects.parquet")
    columns = [c for cols in read_feature_groups(DATA / "features" / "objects.parquet").values() for c in cols]
    objects = pd.read_parquet(DATA / "raw" / "objects.parquet").set_index("object_id")
    X, groups = features[columns].to_numpy(), features.object_id.to_numpy()
    a = params.affordances
    for label in AFFORDANCES:
        y = objects.loc[groups, column_name(label)].to_numpy().astype(int)
        seed = int(rng_for(a.seed, "splits", label, "random").integers(2**31))
        yield ("affordance", label, X, y, groups, splits(y, groups, "random", SPLITS_PER_AFFORDANCE, a.test_size, seed),
               settings_from(a), None)  # fmt: skip
    grasps = pd.read_parquet(DATA / "features" / "grasps.parquet")
    columns = [c for cols in read_feature_groups(DATA / "features" / "grasps.parquet").values() for c in cols]
    demos = pd.read_parquet(DATA / "raw" / "demos.parquet").set_index("grasp_id")
    t = params.tasks
    for label in TASKS:
        X, y, owners, _, _ = task_problem(grasps, demos, label, columns)
        seed = int(rng_for(t.seed, "splits", label, "random").integers(2**31))
        yield "task", label, X, y, owners, splits(y, owners, "random", 1, t.test_size, seed), settings_from(t), owners


def run() -> dict:
    for path in ("features/objects.parquet", "features/grasps.parquet", "raw/demos.parquet"):
        if not (DATA / path).exists():
            raise SystemExit(f"{DATA / path} is missing: run `make repro` before `make bench`")
    params = load_params(ROOT / "params.yaml")
    records = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for kind, label, X, y, groups, pairs, settings, targets in problems(params):
            converged = dataclasses.replace(settings, max_iter_cv=settings.max_iter)
            for index, (train, test) in enumerate(pairs):
                out = {}
                for name, s in (("capped", settings), ("converged", converged)):
                    out[name] = evaluate_rlmca(X, y, train, test, groups, s, False, 1000 + index, targets)
                records.append({"kind": kind, "label": label, "cap": settings.max_iter_cv,
                                "same": (out["capped"]["c"], out["capped"]["lam_per_pair"])
                                == (out["converged"]["c"], out["converged"]["lam_per_pair"]),
                                **{f"{k}_{n}": out[n][k] for n in out
                                   for k in ("f1", "nonzero_share", "cv_unconverged", "cv_fits")}})  # fmt: skip
    frame = pd.DataFrame(records)
    rows = []
    for kind, part in frame.groupby("kind", sort=False):
        rows.append([f"{kind}s: {part.label.nunique()} labels, {len(part)} splits", int(part.cap.iloc[0]),
                     f"{part.same.mean():.0%}", float(part.f1_capped.mean()), float(part.f1_converged.mean()),
                     float(np.abs(part.f1_capped - part.f1_converged).mean()),
                     f"{part.cv_unconverged_capped.sum()} / {part.cv_fits_capped.sum()}",
                     f"{part.cv_unconverged_converged.sum()} / {part.cv_fits_converged.sum()}"])  # fmt: skip
    return {
        "title": "The cross-validation iteration cap against converged cross-validation fits",
        "columns": [
            "labels and splits",
            "max_iter_cv",
            "same (c, λ) chosen",
            "test F1, capped CV",
            "test F1, converged CV",
            "mean |ΔF1| per split",
            "CV fits at the cap (capped)",
            "CV fits at the cap (converged, max_iter)",
        ],  # fmt: skip
        "rows": rows,
        "notes": "Same splits, seeds and final-fit cap (max_iter) in both columns; only max_iter_cv differs.",
    }
