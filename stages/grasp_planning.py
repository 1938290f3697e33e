"""DVC stage ``grasp_planning``: plan task grasps for held-out objects and execute them in pybullet (thesis §5.g, §5.h.5).

Per task, the model of the ``tasks`` stage's held-out-instance split ``grasp_planning.split``
(its L_t, the standardisation and projections of its training part) plans for the objects of
that split's test part that afford the task (have a compatible demonstration by the rules, not
counting the annotation slips): on
``captures_per_object`` views of each, M grasps are synthesized (kept where the hand clears the cloud
by ``reach_margin_m``), described, filtered by kNN and ranked by eq. 51 (:mod:`holigrasp.grasping.planner`;
where the filter keeps none, every grasp is ranked and the query counts as a fallback); the top ``top`` are executed in the lift
test (with the pour motion for Pouring), and the task rules (:mod:`holigrasp.grasping.rules`)
say whether each suits the task. Baselines on the same synthesized grasps: a random one, the
best by an antipodal score, eq. 51 without the kNN filter; and ``ours_odds``, the filtered grasps
ranked by the log odds of compatibility instead of eq. 51 (:meth:`TaskModel.log_odds`). The ranked grasps also go out as MCAP
beside each capture (a ``geometry_msgs/msg/PoseArray`` per task and the cloud as
``sensor_msgs/msg/PointCloud2``).
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
from scipy.spatial.transform import Rotation

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.features.stack import Cloud, read_feature_groups
from holigrasp.grasping.baselines import antipodal_scores
from holigrasp.grasping.demos import grasps_of
from holigrasp.grasping.execution import CapturedObject, camera_view, lift_settings
from holigrasp.grasping.feasibility import hand_poses
from holigrasp.grasping.grasps import box_masks
from holigrasp.grasping.objects import observe
from holigrasp.grasping.planner import Observation, PlanningError, candidates, describe, held_out_models, rank
from holigrasp.grasping.rules import compatibility
from holigrasp.grasping.synthesis import SynthesisError, settings_from
from holigrasp.grasping.tasks import TASKS, task_column
from holigrasp.io.atomic import atomic_directory, atomic_path
from holigrasp.io.capture_index import read_capture
from holigrasp.io.mcap_capture import write_messages
from holigrasp.io.ros2 import image_message, point_cloud_message, pose_array_message
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.perception.clouds import read_cloud
from holigrasp.schema.demonstrate import DemonstrateParams
from holigrasp.schema.features import FeatureParams
from holigrasp.schema.grasp_features import GraspFeatureParams
from holigrasp.schema.grasp_planning import GraspPlanningParams
from holigrasp.schema.protocol import TaskParams
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)
PLANNERS = ("ours", "ours_odds", "random", "antipodal", "no_filter")
TEST_OF = {"Pouring": "pour"}  # every other task: the plain lift
PLANNED = pa.schema(
    [("capture_id", pa.string()), ("object_id", pa.string()), ("category", pa.string()), ("task", pa.string()),
     ("planner", pa.string()), ("rank", pa.int32()), ("grasp", pa.int32()),
     *[(f"{v}_{k}", pa.float64()) for v in ("centre", "approach", "closing") for k in "xyz"],
     ("width_m", pa.float64()), ("depth_m", pa.float64()), ("height_m", pa.float64()), ("score", pa.float64()),
     ("compatible", pa.bool_()), ("lifted", pa.bool_()), ("outcome", pa.string()), ("rise_m", pa.float64()),
     ("task_correct", pa.bool_()), ("fallback", pa.bool_())]
)  # fmt: skip


@dataclass(frozen=True)
class PlanningParams:
    """The sections a planning job reads, and the feature params with the grasp boxes' RANSAC settings."""

    grasp_planning: GraspPlanningParams
    demonstrate: DemonstrateParams
    features_for_boxes: FeatureParams


def plan_capture(job) -> tuple[list[dict], list, list[float], list[int]]:
    """Every planner's choices for every task on one capture, executed; the MCAP messages; the query times (s,
    one per task: the shared synthesis and features divided among the tasks, plus the task's ranking); the
    number of synthesized grasps."""
    capture, object_row, tasks, models, words, object_features, paths, params, hog_codebook = job
    gp, capture_id = params.grasp_planning, capture["capture_id"]
    arrays, camera_in_support = read_cloud(Path(paths["clouds"]), capture_id)
    cloud = Cloud(arrays["points"], arrays["normals"], arrays["pixels"])
    frame = read_capture(paths["captures"], capture)
    observation = Observation(cloud, frame.rgb, words, object_features, camera_in_support[:3, 3])
    base = {"capture_id": capture_id, "object_id": capture["object_id"], "category": capture["category"]}
    rng = rng_for(gp.seed, "grasp_planning", capture_id)
    started = time.perf_counter()
    try:
        grasps = candidates(observation, settings_from(params.grasp_planning), gp.reach_margin_m, rng)
    except SynthesisError as exc:
        log.warning("capture %s: %s", capture_id, exc)
        return [{**dict.fromkeys(PLANNED.names), **base, "task": t, "planner": p, "rank": 1, "grasp": -1,
                 "lifted": False, "outcome": "no grasp synthesized", "task_correct": False, "fallback": False}
                for t in tasks for p in PLANNERS], [], [], [0]  # fmt: skip
    masks = list(box_masks(cloud.points, grasps))
    needed = set().union(*(models[t].needed_groups() for t in tasks))
    rngs = [rng_for(gp.seed, "grasp_planning", capture_id, str(g)) for g in range(len(grasps))]
    groups = models[tasks[0]].groups
    vectors = describe(observation, grasps, masks, groups, needed, params.features_for_boxes, hog_codebook, rngs)
    shared = time.perf_counter() - started
    plans, per_task_time = {}, []
    for task in tasks:
        started = time.perf_counter()
        plans[task] = rank(models[task], grasps, vectors)
        per_task_time.append(shared / len(tasks) + time.perf_counter() - started)
    obj = observe(capture, object_row, arrays, camera_in_support, frame.part_ids, params.demonstrate.surface_samples,
                  rng_for(gp.seed, "grasp_planning", capture_id, "surface"))  # fmt: skip
    correct = compatibility(obj, grasps, params.demonstrate.rules)
    antipodal = antipodal_scores(cloud.normals, grasps, masks)
    captured = CapturedObject.of(capture, object_row, camera_in_support)
    settings = lift_settings(gp.sim)
    outcomes: dict[tuple[int, str], object] = {}
    rows = []
    for task in tasks:
        plan = plans[task]
        choices = {
            "ours": plan.order[: gp.top].tolist(),
            "ours_odds": plan.by_odds[:1].tolist(),
            "random": [int(rng.integers(len(grasps)))],
            "antipodal": [int(np.lexsort((np.arange(len(grasps)), -antipodal))[0])],
            "no_filter": plan.unfiltered[:1].tolist(),
        }
        test = TEST_OF.get(task, "lift")
        for planner, picks in choices.items():
            for rank_, g in enumerate(picks, start=1):
                if (g, test) not in outcomes:
                    outcomes[(g, test)] = captured.execute(grasps, g, settings, test)
                outcome = outcomes[(g, test)]
                score = {"antipodal": float(antipodal[g]), "ours_odds": float(plan.log_odds[g])}.get(
                    planner, float(plan.log_density[g])
                )
                rows.append({**base, "task": task, "planner": planner, "rank": rank_, "grasp": g,
                             **{f"{v}_{k}": float(getattr(grasps, v)[g, i]) for v in ("centre", "approach", "closing")
                                for i, k in enumerate("xyz")},
                             "width_m": float(grasps.box[g, 0]), "depth_m": float(grasps.box[g, 1]),
                             "height_m": float(grasps.box[g, 2]), "score": score, "compatible": bool(plan.compatible[g]),
                             "lifted": outcome.success, "outcome": outcome.reason, "rise_m": outcome.rise_m,
                             "task_correct": bool(correct[task][g]),
                             "fallback": plan.fallback and planner in ("ours", "ours_odds")})  # fmt: skip
    messages = mcap_messages(capture, arrays, plans, gp.mcap_top)
    return rows, messages, per_task_time, [len(grasps)]


def mcap_messages(capture: dict, arrays: dict, plans: dict, top: int) -> list:
    """The cloud and, per task, the hand poses of its top ranked grasps, in the support frame."""
    stamp = int(capture["stamp_ns"])
    out = [("/object/points", "sensor_msgs/msg/PointCloud2",
            point_cloud_message(arrays["points"], arrays["colours"], stamp, "support"))]  # fmt: skip
    for task, plan in plans.items():
        chosen = plan.order[:top]
        poses = hand_poses(plan.grasps.take(chosen)) if len(chosen) else np.zeros((0, 4, 4))
        quats = Rotation.from_matrix(poses[:, :3, :3]).as_quat() if len(chosen) else np.zeros((0, 4))
        out.append((f"/grasps/{task_column(task).removeprefix('task_')}", "geometry_msgs/msg/PoseArray",
                    pose_array_message(poses[:, :3, 3], quats, stamp, "support")))  # fmt: skip
    return out


def lift_frames(rows: pd.DataFrame, jobs: list, args, params: PlanningParams) -> list:
    """Images of the first held and the first failed top-1 grasp of ours, re-run and rendered from the capture's camera."""
    first = rows[(rows.planner == "ours") & (rows["rank"] == 1) & (rows.grasp >= 0)].sort_values(["capture_id", "task"])
    by_capture = {job[0]["capture_id"]: job for job in jobs}
    out = []
    for topic, pick in (("/lift/held", first[first.lifted]), ("/lift/failed", first[~first.lifted])):
        if pick.empty:
            continue
        row = pick.iloc[0]
        capture, object_row = by_capture[row.capture_id][:2]
        _, camera_in_support = read_cloud(Path(args.clouds), row.capture_id)
        grasp = grasps_of(pick.iloc[[0]])
        frames, snapshot = camera_view(capture)
        CapturedObject.of(capture, object_row, camera_in_support).execute(
            grasp, 0, lift_settings(params.grasp_planning.sim), TEST_OF.get(row.task, "lift"), snapshot
        )
        label = f"{row.capture_id} {row.task}: {row.outcome}"
        out.append((topic, "sensor_msgs/msg/Image", image_message(frames[0], "rgb8", 0, label)))
    return out


def summary(rows: pd.DataFrame, top: int) -> dict:
    """Per planner, overall and per task: precision@1, lift@1, both@1 (and @top for ours); query counts."""

    def figures(frame: pd.DataFrame) -> dict:
        first = frame[frame["rank"] == 1]
        out = {"queries": int(len(first)), "task_precision_at_1": round(float(first.task_correct.mean()), 6),
               "lift_success_at_1": round(float(first.lifted.mean()), 6),
               "both_at_1": round(float((first.task_correct & first.lifted).mean()), 6),
               "fallbacks": int(first.fallback.sum())}  # fmt: skip
        if frame["rank"].max() > 1:
            out[f"task_precision_at_{top}"] = round(float(frame.task_correct.mean()), 6)
            out[f"lift_success_at_{top}"] = round(float(frame.lifted.mean()), 6)
            out[f"both_at_{top}"] = round(float((frame.task_correct & frame.lifted).mean()), 6)
        return out

    out = {}
    for planner, frame in rows.groupby("planner", sort=False):
        out[planner] = {"overall": figures(frame), "per_task": {t: figures(f) for t, f in frame.groupby("task")},
                        "outcomes": frame[frame["rank"] == 1].outcome.value_counts().to_dict()}  # fmt: skip
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"),
                        help="parameters file (sections grasp_planning; tasks, features, grasp_features and "
                             "demonstrate for the models, features and rules it reuses)")  # fmt: skip
    parser.add_argument("--captures", type=Path, required=True, help="data/raw/captures.parquet")
    parser.add_argument("--objects", type=Path, required=True, help="data/raw/objects.parquet")
    parser.add_argument("--clouds", type=Path, required=True, help="data/interim/clouds")
    parser.add_argument("--object-features", type=Path, required=True, help="data/features/objects.parquet")
    parser.add_argument("--point-words", type=Path, required=True, help="data/features/point_words.parquet")
    parser.add_argument("--codebooks", type=Path, required=True, help="data/models/features/codebooks.npz")
    parser.add_argument("--grasp-features", type=Path, required=True, help="data/features/grasps.parquet")
    parser.add_argument("--demos", type=Path, required=True, help="data/raw/demos.parquet")
    parser.add_argument("--transforms", type=Path, required=True, help="data/models/tasks/transforms.npz")
    parser.add_argument("--planned", type=Path, required=True, help="output: data/grasps/planned.parquet")
    parser.add_argument("--mcap-dir", type=Path, required=True, help="output: ranked grasps per capture (MCAP)")
    parser.add_argument("--models", type=Path, required=True, help="output: the task models used (NPZ per task)")
    parser.add_argument("--lift-frames", type=Path, required=True,
                        help="output: MCAP with a rendered frame of a held and of a failed top-1 grasp")  # fmt: skip
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    params = stage_params(
        args.params,
        grasp_planning=GraspPlanningParams,
        demonstrate=DemonstrateParams,
        features=FeatureParams,
        grasp_features=GraspFeatureParams,
        tasks=TaskParams,
    )
    gp = params.grasp_planning
    boxes = params.grasp_features
    params_for_jobs = PlanningParams(params.grasp_planning, params.demonstrate, params.features.model_copy(
        update={"ransac_iterations": boxes.ransac_iterations, "ransac_max_points": boxes.ransac_max_points}))  # fmt: skip
    features = pd.read_parquet(args.grasp_features)
    groups = read_feature_groups(args.grasp_features)
    demos = pd.read_parquet(args.demos).set_index("grasp_id")
    try:
        models, held_out, _ = held_out_models(features, demos, groups, args.transforms, params.tasks, gp.split,
                                              gp.tasks)  # fmt: skip
    except PlanningError as exc:
        raise StageError(str(exc)) from exc

    captures = pd.read_parquet(args.captures)
    objects = pd.read_parquet(args.objects).set_index("object_id", drop=False)
    object_features = pd.read_parquet(args.object_features).set_index("capture_id")
    object_groups = read_feature_groups(args.object_features)
    segmented = captures[captures.capture_id.isin(object_features.index)].sort_values("capture_id")
    views = {oid: frame.capture_id.tolist()[: gp.captures_per_object] for oid, frame in segmented.groupby("object_id")}
    queries: dict[str, list[str]] = {}
    for task, held in held_out.items():
        for object_id in held:
            for capture_id in views.get(object_id, []):
                queries.setdefault(capture_id, []).append(task)
    if not queries:
        raise StageError("no held-out object affords any task: nothing to plan for")
    with np.load(args.codebooks, allow_pickle=False) as npz:
        hog_codebook = npz["hog"]
    word_columns = ["intensity", "colour", *(g for g in object_groups if g.startswith("fpfh_"))]
    point_words = pd.read_parquet(args.point_words, columns=["capture_id", "point", *word_columns])
    point_words = point_words[point_words.capture_id.isin(queries)]
    words_of = {cid: f.sort_values("point") for cid, f in point_words.groupby("capture_id")}
    by_id = segmented.set_index("capture_id", drop=False)
    paths = {"clouds": str(args.clouds), "captures": str(args.captures)}
    jobs = []
    for capture_id in sorted(queries):
        capture = by_id.loc[capture_id].to_dict()
        tasks = [t for t in TASKS if t in queries[capture_id]]
        words = {c: words_of[capture_id][c].to_numpy(dtype=np.int64) for c in word_columns}
        feats = {
            g: object_features.loc[capture_id, cols].to_numpy(dtype=np.float64) for g, cols in object_groups.items()
        }
        jobs.append((capture, objects.loc[capture["object_id"]].to_dict(), tasks, {t: models[t] for t in tasks}, words,
                     feats, paths, params_for_jobs, hog_codebook))  # fmt: skip
    results = parallel_map(plan_capture, jobs, gp.workers, "grasp planning", not args.no_progress)

    rows = [row for capture_rows, *_ in results for row in capture_rows]
    times = [t for _, _, per_task, _ in results for t in per_task]
    frame = pd.DataFrame(rows)
    metrics = {
        "planners": summary(frame, gp.top),
        "captures": len(jobs), "objects": int(frame.object_id.nunique()), "queries": int(len(times)),
        "reach_margin_m": gp.reach_margin_m,
        "held_out_objects": {t: len(h) for t, h in held_out.items()},
        "synthesized_per_capture": float(np.mean([n for *_, counts in results for n in counts] or [0])),
        "timing": {"ms_per_query_median": round(1000 * float(np.median(times)), 1) if times else None,
                   "note": "wall-clock, the only figure here that differs between runs"},
    }  # fmt: skip
    with atomic_directory(args.mcap_dir) as mcap_tmp, atomic_directory(args.models) as models_tmp:
        for job, (_, messages, _, _) in zip(jobs, results, strict=True):
            if messages:
                write_messages(mcap_tmp / f"{job[0]['capture_id']}.mcap", messages, int(job[0]["stamp_ns"]))
        for task, model in models.items():
            with open(models_tmp / f"{task}.npz", "wb") as stream:
                model.save(stream)
        write_messages(args.lift_frames, lift_frames(frame, jobs, args, params_for_jobs), 0)
        with atomic_path(args.planned) as planned_tmp:
            write_table(planned_tmp, rows, PLANNED, {"frame": "support frame of each capture's cloud, m",
                                                     "planners": list(PLANNERS), "split": gp.split})  # fmt: skip
            write_json(args.metrics, metrics)
    ours = metrics["planners"]["ours"]["overall"]
    log.info("%d queries on %d captures: ours both@1 %.2f (task %.2f, lift %.2f)", len(times), len(jobs),
             ours["both_at_1"], ours["task_precision_at_1"], ours["lift_success_at_1"])  # fmt: skip


if __name__ == "__main__":
    run_stage("grasp_planning", main)
