"""Task grasping: grasp-feature throughput, a planning query, and eq. 51 in the learned space against a brute-force KDE.

On the default pipeline's outputs (run ``make repro`` first). Throughput: the grasp vectors of the
demonstrations on a few captures, all groups, grasps per second on one core. A query (thesis
fig. 0.33): synthesize M grasps on a held-out capture, describe them (only the groups the task's
L_t weighs), filter by kNN and rank by eq. 51 — the planner of the ``grasp_planning`` stage. The
peer of the ranking step is what §5.g.2 says the transform saves: a Gaussian KDE of the same
synthesized grasps over *all* compatible demonstrations in the full standardised feature space
(Scott bandwidth), against ours over the k nearest in d = 3.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy.special import logsumexp

from holigrasp.features.grasp import grasp_vectors
from holigrasp.features.stack import Cloud, read_feature_groups
from holigrasp.grasping.demos import grasps_of
from holigrasp.grasping.grasps import box_masks
from holigrasp.grasping.planner import Observation, TaskModel, candidates, describe, held_out_models, plan_grasps, rank
from holigrasp.grasping.synthesis import settings_from
from holigrasp.io.capture_index import read_capture
from holigrasp.params import load_params
from holigrasp.perception.clouds import read_cloud

from timing import conditions, interleaved, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"


def _observation(capture_id, captures, objects, groups, words):
    arrays, camera = read_cloud(DATA / "interim" / "clouds", capture_id)
    cloud = Cloud(arrays["points"], arrays["normals"], arrays["pixels"])
    rgb = read_capture(DATA / "raw" / "captures.parquet", captures.loc[capture_id]).rgb
    own = words[words.capture_id == capture_id].sort_values("point")
    word_columns = ["intensity", "colour", *(g for g in groups if g.startswith("fpfh_"))]
    features = {g: objects.loc[capture_id, cols].to_numpy(dtype=float) for g, cols in groups.items()}
    return Observation(cloud, rgb, {c: own[c].to_numpy(dtype=np.int64) for c in word_columns}, features, camera[:3, 3])


def brute_force_log_density(model: TaskModel, vectors: np.ndarray, X_train: np.ndarray) -> np.ndarray:
    """KDE over every compatible demonstration in the full standardised space, Scott bandwidth per column."""
    positive = (X_train[model.train_y == 1] - model.mean) / model.scale
    queries = (vectors - model.mean) / model.scale
    sigma = np.maximum(positive.std(0), 1e-6) * len(positive) ** (-1.0 / (positive.shape[1] + 4))
    diff = (queries[:, None, :] - positive[None]) / sigma
    return logsumexp(-0.5 * (diff**2).sum(2), axis=1) - np.log(len(positive)) - np.log(sigma).sum()


def run() -> dict:
    models_dir = DATA / "models" / "grasping"
    if not models_dir.exists():
        raise SystemExit(f"{models_dir} is missing: run `make repro` before `make bench`")
    params = load_params(ROOT / "params.yaml")
    gp = params.grasp_planning
    boxes = params.features.model_copy(update={"ransac_iterations": params.grasp_features.ransac_iterations,
                                               "ransac_max_points": params.grasp_features.ransac_max_points})  # fmt: skip
    features = pd.read_parquet(DATA / "features" / "grasps.parquet")
    groups = read_feature_groups(DATA / "features" / "grasps.parquet")
    demos = pd.read_parquet(DATA / "raw" / "demos.parquet").set_index("grasp_id")
    models, _, training = held_out_models(features, demos, groups, DATA / "models" / "tasks" / "transforms.npz",
                                          params.tasks, gp.split, gp.tasks)  # fmt: skip
    captures = pd.read_parquet(DATA / "raw" / "captures.parquet").set_index("capture_id", drop=False)
    objects = pd.read_parquet(DATA / "features" / "objects.parquet").set_index("capture_id")
    object_groups = read_feature_groups(DATA / "features" / "objects.parquet")
    words = pd.read_parquet(DATA / "features" / "point_words.parquet")
    planned = pd.read_parquet(DATA / "grasps" / "planned.parquet")
    queries = (planned[(planned.planner == "ours") & (planned["rank"] == 1)][["capture_id", "task"]]
               .drop_duplicates("capture_id").sort_values("capture_id").head(4).itertuples(index=False))  # fmt: skip
    queries = [
        (q.capture_id, q.task, _observation(q.capture_id, captures, objects, object_groups, words)) for q in queries
    ]
    with np.load(DATA / "models" / "features" / "codebooks.npz") as npz:
        hog = npz["hog"]
    synth = settings_from(gp)

    def query_ours():
        for _, task, obs in queries:
            plan_grasps(obs, models[task], boxes, hog, synth, np.random.default_rng(0), gp.reach_margin_m)

    described = []
    for _, task, obs in queries:
        grasps = candidates(obs, synth, gp.reach_margin_m, np.random.default_rng(0))
        masks = list(box_masks(obs.cloud.points, grasps))
        rngs = [np.random.default_rng(g) for g in range(len(grasps))]
        described.append((task, grasps, describe(obs, grasps, masks, groups, set(groups), boxes, hog, rngs)))

    def rank_ours():
        for task, grasps, vectors in described:
            rank(models[task], grasps, vectors)

    def rank_brute():
        for task, _, vectors in described:
            brute_force_log_density(models[task], vectors, training[task])

    demo_rows = demos[demos.capture_id.isin(sorted(set(demos.capture_id))[:6])]
    feature_jobs = []
    for capture_id, frame in demo_rows.groupby("capture_id"):
        obs = _observation(capture_id, captures, objects, object_groups, words)
        grasps = grasps_of(frame)
        feature_jobs.append((obs, grasps, list(box_masks(obs.cloud.points, grasps))))
    n_demo = sum(len(g) for _, g, _ in feature_jobs)

    def features_all():
        for obs, grasps, masks in feature_jobs:
            grasp_vectors(obs.cloud, obs.words, obs.rgb, obs.object_features, grasps, masks, boxes, hog,
                          [np.random.default_rng(0)] * len(grasps))  # fmt: skip

    times = interleaved({"query": query_ours, "rank": rank_ours, "brute": rank_brute, "features": features_all},
                        repeats=15)  # fmt: skip
    n_query = len(queries)
    n_grasps = int(np.mean([len(g) for _, g, _ in described]))
    rows = [
        ["a query, ours: synthesis + features (task's groups) + kNN filter + eq. 51", "ms per query",
         spread(times["query"], 1000 / n_query), ""],
        ["ranking of the described grasps, ours: L_t, kNN, eq. 51 over 3 neighbours in d = 3", "ms per query",
         spread(times["rank"], 1000 / n_query), ""],
        ["ranking, peer: Gaussian KDE over all compatible demonstrations in the full space", "ms per query",
         spread(times["brute"], 1000 / n_query), ratio(times["brute"], times["rank"])],
        ["grasp features, all groups (the grasp_features stage's work)", "grasps per second",
         spread([n_demo / t for t in times["features"]]), ""],
    ]  # fmt: skip
    dims = len([c for cols in groups.values() for c in cols])
    return {
        "title": f"Task grasp planning ({n_query} held-out queries, {n_grasps} synthesized grasps each, D = {dims})",
        "columns": ["what", "unit", "median (min–max) of 15 interleaved runs", "peer / ours, run by run"],
        "rows": rows,
        "notes": f"Target: a query under 500 ms on one core. {conditions()}.",
    }
