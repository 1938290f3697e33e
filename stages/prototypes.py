"""DVC stage ``prototypes``: prototypical grasps by eq. 45–46 with kPCA + normalized cuts (Detry et al.) and with CGPLVM.

Grasps that held in the lift test — the planner's (``grasp_planning``) and a sample of the
demonstrations, lift-tested here — on the training objects are described by the clouds their
boxes hold, in the gripper frame; their similarity matrix (eq. 45 over the l poses of eq. 46)
is clustered by both routes for each cluster count (:mod:`holigrasp.grasping.prototypes`).
Each clustering is scored against the local shape of the grasped part (the catalogue part's
primitive, :func:`holigrasp.grasping.objects.shape_class`) by the AMI of eq. 61. Then every method's prototypes
are fitted to the held-out objects by the pose search of eq. 46 over synthesized candidate
frames, and the best-fitting prototype's grasp is executed, beside a random candidate and the
antipodal choice of the ``grasp_planning`` stage's baselines.
"""

from __future__ import annotations

import argparse
import logging
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.evaluation.ami import ami
from holigrasp.grasping.baselines import antipodal_scores
from holigrasp.grasping.demos import BOX, grasps_of
from holigrasp.grasping.execution import CapturedObject, lift_settings
from holigrasp.grasping.grasps import Grasps, box_masks
from holigrasp.grasping.objects import shape_class
from holigrasp.grasping.prototypes import (
    CgplvmSettings,
    DensityGrid,
    box_cloud,
    cgplvm_route,
    detry_route,
    dissimilarity_kernel,
    fit_to_object,
    pose_set,
    similarity_matrix,
)
from holigrasp.grasping.synthesis import SynthesisError, settings_from, synthesize
from holigrasp.io.capture_index import read_capture
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.perception.clouds import read_cloud
from holigrasp.schema.grasp_planning import GraspPlanningParams
from holigrasp.schema.prototypes import PrototypeParams
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)
METHODS = ("detry", "cgplvm")
POSE = [f"{v}_{k}" for v in ("centre", "approach", "closing") for k in "xyz"]
PROTOTYPES = pa.schema(
    [("method", pa.string()), ("clusters", pa.int32()), ("prototype", pa.int32()), ("grasp_id", pa.string()),
     ("members", pa.list_(pa.string())), ("width_m", pa.float64()), ("depth_m", pa.float64()),
     ("height_m", pa.float64()), ("shape", pa.string()),
     ("box_points", pa.list_(pa.list_(pa.float32(), 3))), ("box_normals", pa.list_(pa.list_(pa.float32(), 3)))]
)  # fmt: skip
LATENT = pa.schema(
    [("method", pa.string()), ("clusters", pa.int32()), ("grasp_id", pa.string()), ("z1", pa.float64()),
     ("z2", pa.float64()), ("cluster", pa.int32()), ("shape", pa.string())]
)  # fmt: skip
FITTED = pa.schema(
    [("capture_id", pa.string()), ("object_id", pa.string()), ("planner", pa.string()), ("clusters", pa.int32()),
     ("prototype", pa.int32()), ("similarity", pa.float64()), ("lifted", pa.bool_()), ("outcome", pa.string())]
)  # fmt: skip


def lift_demo(job) -> str:
    """The lift test of one demonstrated grasp on its capture: its outcome's reason."""
    row, capture, object_row, clouds, sim = job
    _, camera_in_support = read_cloud(Path(clouds), capture["capture_id"])
    return CapturedObject.of(capture, object_row, camera_in_support).execute(grasps_of(row), 0, sim, "lift").reason


def described(pool: pd.DataFrame, captures: pd.DataFrame, objects: pd.DataFrame, args, max_points: int,
              seed: int) -> tuple[list[np.ndarray], list[np.ndarray], list[str]]:  # fmt: skip
    """Per grasp (pool order): its box cloud and normals in the gripper frame, and the shape class of the part
    most of it is on."""
    clouds: list = [None] * len(pool)
    normals: list = [None] * len(pool)
    shapes: list = [None] * len(pool)
    for capture_id, frame in pool.groupby("capture_id", sort=True):
        arrays, _ = read_cloud(args.clouds, capture_id)
        capture = captures.loc[capture_id]
        ids = read_capture(args.captures, capture).part_ids[arrays["pixels"][:, 1], arrays["pixels"][:, 0]]
        obj = objects.loc[capture.object_id]
        names = {p["part_id"]: p["name"] for p in obj.parts}
        grasps = grasps_of(frame)
        for g, (position, mask) in enumerate(zip(frame.index, box_masks(arrays["points"], grasps), strict=True)):
            rng = rng_for(seed, "box", pool.grasp_id[position])
            clouds[position], normals[position] = box_cloud(arrays["points"], arrays["normals"], grasps, g, mask,
                                                            max_points, rng)  # fmt: skip
            held = ids[mask][ids[mask] > 0]
            part = int(np.bincount(held).argmax()) if len(held) else 0
            shapes[position] = shape_class(names.get(part, ""), obj.template)
    return clouds, normals, shapes


def held_grasps(args, params, captures, objects, held_out: set[str]) -> pd.DataFrame:
    """The training objects' grasps that held: the planner's, and a lift-tested sample of the demonstrations."""
    pp = params.prototypes
    planned = pd.read_parquet(args.planned)
    planned = planned[planned.lifted & (planned.grasp >= 0)].drop_duplicates(["capture_id", "grasp"])
    planned = planned.assign(grasp_id=planned.capture_id + "_p" + planned.grasp.astype(str).str.zfill(3),
                             source="planned")  # fmt: skip
    demos = pd.read_parquet(args.demos)
    demos = demos[~demos.object_id.isin(held_out)]
    rng = rng_for(pp.seed, "prototypes", "demos")
    sample = demos.iloc[np.sort(rng.choice(len(demos), min(pp.demo_sample, len(demos)), replace=False))]
    sim = lift_settings(params.grasp_planning.sim)
    jobs = [(sample.iloc[[i]], captures.loc[row.capture_id].to_dict(), objects.loc[row.object_id].to_dict(),
             str(args.clouds), sim) for i, row in enumerate(sample.itertuples())]  # fmt: skip
    reasons = parallel_map(lift_demo, jobs, pp.workers, "demo lift tests", not args.no_progress)
    held_demos = sample[np.array(reasons) == "held"].assign(source="demonstrated")
    columns = ["grasp_id", "capture_id", "object_id", "source", *POSE, *BOX]
    pool = pd.concat([held_demos[columns], planned[~planned.object_id.isin(held_out)][columns]], ignore_index=True)
    pool = pool.sort_values("grasp_id").reset_index(drop=True)
    if len(pool) > pp.max_grasps:
        keep = rng_for(pp.seed, "prototypes", "pool").choice(len(pool), pp.max_grasps, replace=False)
        pool = pool.iloc[np.sort(keep)].reset_index(drop=True)
    log.info("%d of %d sampled demonstrations held; %d grasps clustered", len(held_demos), len(sample), len(pool))
    return pool, {r: int(n) for r, n in pd.Series(reasons).value_counts().items()}


def fit_held_out(job) -> list[dict]:
    """Every method's prototypes fitted to one held-out capture and executed, with the two baselines."""
    capture, object_row, prototype_sets, clouds_dir, params, grid, poses = job
    pp, gp = params.prototypes, params.grasp_planning
    arrays, camera_in_support = read_cloud(Path(clouds_dir), capture["capture_id"])
    rng = rng_for(pp.seed, "prototypes", "fit", capture["capture_id"])
    synthesis = settings_from(gp)
    base = {"capture_id": capture["capture_id"], "object_id": capture["object_id"]}
    try:
        candidates = synthesize(arrays["points"], camera_in_support[:3, 3], replace(synthesis, grasps=pp.candidates),
                                rng)  # fmt: skip
    except SynthesisError:
        return [{**base, "planner": p, "clusters": k, "prototype": -1, "similarity": None, "lifted": False,
                 "outcome": "no grasp synthesized", "seconds": 0.0} for p, k in [*prototype_sets, ("random", 0),
                                                                                 ("antipodal", 0)]]  # fmt: skip
    captured = CapturedObject.of(capture, object_row, camera_in_support)
    sim = lift_settings(gp.sim)
    rows = []
    for (method, k), (clouds, boxes) in prototype_sets.items():
        started = time.perf_counter()
        best, c, score = fit_to_object(clouds, boxes, arrays["points"], arrays["normals"], candidates, grid, poses,
                                       pp.box_points, rng)  # fmt: skip
        seconds = time.perf_counter() - started
        grasp = Grasps(candidates.centre[[c]], candidates.approach[[c]], candidates.closing[[c]], boxes[[best]])
        outcome = captured.execute(grasp, 0, sim, "lift")
        rows.append({**base, "planner": method, "clusters": k, "prototype": best, "similarity": score,
                     "lifted": outcome.success, "outcome": outcome.reason, "seconds": seconds})  # fmt: skip
    masks = list(box_masks(arrays["points"], candidates))
    picks = {"random": int(rng.integers(len(candidates))),
             "antipodal": int(np.lexsort((np.arange(len(candidates)), -antipodal_scores(arrays["normals"], candidates,
                                                                                         masks)))[0])}  # fmt: skip
    for planner, index in picks.items():
        outcome = captured.execute(candidates, index, sim, "lift")
        rows.append({**base, "planner": planner, "clusters": 0, "prototype": -1, "similarity": None,
                     "lifted": outcome.success, "outcome": outcome.reason, "seconds": 0.0})  # fmt: skip
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"),
                        help="parameters file (section prototypes; grasp_planning for synthesis and the lift test)")  # fmt: skip
    parser.add_argument("--captures", type=Path, required=True, help="data/raw/captures.parquet")
    parser.add_argument("--objects", type=Path, required=True, help="data/raw/objects.parquet")
    parser.add_argument("--clouds", type=Path, required=True, help="data/interim/clouds")
    parser.add_argument("--demos", type=Path, required=True, help="data/raw/demos.parquet")
    parser.add_argument("--planned", type=Path, required=True, help="data/grasps/planned.parquet")
    parser.add_argument("--prototypes", type=Path, required=True, help="output: data/prototypes/prototypes.parquet")
    parser.add_argument("--latent", type=Path, required=True, help="output: 2-D latent points of every clustering")
    parser.add_argument("--fitted", type=Path, required=True, help="output: the held-out fits and their lift tests")
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    params = stage_params(args.params, prototypes=PrototypeParams, grasp_planning=GraspPlanningParams)
    pp = params.prototypes
    captures = pd.read_parquet(args.captures).set_index("capture_id", drop=False)
    objects = pd.read_parquet(args.objects).set_index("object_id", drop=False)
    demo_objects = sorted(pd.read_parquet(args.demos, columns=["object_id"]).object_id.unique())
    rng = rng_for(pp.seed, "prototypes", "held_out")
    n_test = max(1, int(round(pp.test_size * len(demo_objects))))
    held_out = set(rng.choice(demo_objects, n_test, replace=False).tolist())
    pool, demo_outcomes = held_grasps(args, params, captures, objects, held_out)
    if len(pool) < max(pp.clusters) + 1:
        raise StageError(f"only {len(pool)} held grasps to cluster into {max(pp.clusters)} prototypes")
    clouds, normals, shapes = described(pool, captures, objects, args, pp.box_points, pp.seed)
    half = (0.5 * pool.height_m.max() + 2 * pp.sigma_m, 0.5 * pool.width_m.max() + 2 * pp.sigma_m,
            0.5 * pool.depth_m.max() + max(abs(t) for t in pp.translations_m) + 2 * pp.sigma_m)  # fmt: skip
    grid = DensityGrid(tuple(float(h) for h in half), pp.grid_spacing_m, pp.sigma_m)
    poses = pose_set(pp.rotations, pp.translations_m)
    started = time.perf_counter()
    S = similarity_matrix(clouds, grid, poses)
    similarity_seconds = time.perf_counter() - started
    K = dissimilarity_kernel(S, pp.power, pp.sigma_k)
    truth = np.array(shapes)
    cgplvm = CgplvmSettings(pp.cgplvm.dims, pp.cgplvm.inducing_per_cluster, pp.cgplvm.beta, pp.cgplvm.n_restarts,
                            pp.cgplvm.max_iter)  # fmt: skip
    prototype_rows, latent_rows, sets, amis = [], [], {}, {}
    for k in pp.clusters:
        for method in METHODS:
            seed = int(rng_for(pp.seed, "prototypes", method, str(k)).integers(2**31))
            if method == "detry":
                labels, space, chosen = detry_route(K, k, pp.kpca_components, seed)
            else:
                labels, space, chosen = cgplvm_route(K, k, cgplvm, seed)
            amis.setdefault(method, {})[str(k)] = round(ami(truth, labels), 6)
            boxes = pool[list(BOX)].to_numpy()[chosen]
            sets[(method, k)] = ([clouds[i] for i in chosen], boxes)
            for p, i in enumerate(chosen):
                members = pool.grasp_id[labels == labels[i]].tolist()
                prototype_rows.append({"method": method, "clusters": k, "prototype": p, "grasp_id": pool.grasp_id[i],
                                       "members": members, "width_m": float(boxes[p, 0]), "depth_m": float(boxes[p, 1]),
                                       "height_m": float(boxes[p, 2]), "shape": shapes[i],
                                       "box_points": clouds[i].astype(np.float32).tolist(),
                                       "box_normals": normals[i].astype(np.float32).tolist()})  # fmt: skip
            latent_rows += [{"method": method, "clusters": k, "grasp_id": g, "z1": float(z[0]), "z2": float(z[1]),
                             "cluster": int(c), "shape": s}
                            for g, z, c, s in zip(pool.grasp_id, space, labels, shapes, strict=True)]  # fmt: skip
    segmented = captures[captures.object_id.isin(held_out)].sort_index().drop_duplicates("object_id")
    jobs = [(row, objects.loc[row["object_id"]].to_dict(), sets, str(args.clouds), params, grid, poses)
            for row in segmented.to_dict("records") if (args.clouds / f"capture_id={row['capture_id']}").exists()]  # fmt: skip
    fitted = [r for rows in parallel_map(fit_held_out, jobs, pp.workers, "prototype fits", not args.no_progress)
              for r in rows]  # fmt: skip
    frame = pd.DataFrame(fitted)
    success = {f"{p}" if not k else f"{p}_{k}": round(float(f.lifted.mean()), 6)
               for (p, k), f in frame.groupby(["planner", "clusters"])}  # fmt: skip
    metrics = {
        "grasps": len(pool), "sources": pool.source.value_counts().to_dict(), "demo_lift_outcomes": demo_outcomes,
        "shapes": pd.Series(shapes).value_counts().to_dict(), "ami": amis, "held_out_objects": len(jobs),
        "held_out_lift_success": success,
        "timing": {"similarity_matrix_s": round(similarity_seconds, 1),
                   "ms_per_fitted_object": round(1000 * float(frame[frame.prototype >= 0].seconds.median()), 1)
                   if (frame.prototype >= 0).any() else None,
                   "note": "wall-clock, the only figures here that differ between runs"},
    }  # fmt: skip
    write_table(args.prototypes, prototype_rows, PROTOTYPES, {"frame": "gripper: x = closing x approach, y = closing, "
                                                                       "z = approach, origin the box centre; m"})  # fmt: skip
    write_table(args.latent, latent_rows, LATENT, {"detry": "first two kernel-PCA components", "cgplvm": "latent"})
    write_table(args.fitted, fitted, FITTED)
    write_json(args.metrics, metrics)
    log.info("%d grasps; AMI (eq. 61) %s; held-out lift success %s", len(pool), amis, success)


if __name__ == "__main__":
    run_stage("prototypes", main)
