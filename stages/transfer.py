"""DVC stage ``transfer``: task constraints on the main axis × gripper prototypes, executed in simulation (§5.j–5.m).

The last stage of the grasping chain. On standing captures of every main-axis category of the
catalogue (templates ``transfer.templates``, no handle or spout; the cloud's main axis clear and
within ``upright_deg`` of vertical) the simulated person of :mod:`holigrasp.grasping.axis_demonstrator`
demonstrates store, pour and shake; each demonstration is executed. Then:

* the thesis experiment (Table 0.44): on fig. 0.43's objects, only the ``thesis_cells`` are
  demonstrated; each other cell is inferred from the demonstrations of its task on the other
  objects and compared with its own, held-out, demonstrations;
* the full matrix: every (category, task) cell is left out in turn and inferred from the
  demonstrations of its task on every other category.

An inference builds f_t (eq. 52–53) from the demonstrations, synthesizes candidate grasp frames
on the capture's cloud, and maximises f_t · f_g over frames and the ``prototypes`` stage's
prototypes (eq. 56–58, f_g by Monte Carlo, poses pruned where f_t is near zero;
:func:`holigrasp.grasping.transfer.choose`). Two ablations run beside it on the same candidates:
*task only* (the candidate at the most likely main-axis position, its own synthesized box) and
*gripper only* (the best prototype fit anywhere). Every chosen grasp is executed in pybullet with
the task's motion (pour: 100° about the closing axis; shake: ±3 cm at 3 Hz; store: set down
upright and let go; :mod:`holigrasp.sim.lift`).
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
from scipy.spatial.transform import Rotation

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.grasping.axis_demonstrator import demonstrate_on_axis
from holigrasp.grasping.demos import pose_columns
from holigrasp.grasping.execution import CapturedObject, camera_view, lift_settings
from holigrasp.grasping.feasibility import completed, reachable_per_box
from holigrasp.grasping.grasps import Grasps
from holigrasp.grasping.objects import observe
from holigrasp.grasping.synthesis import SynthesisError, settings_from, synthesize
from holigrasp.grasping.transfer import (
    SUPPORT_UP,
    TRANSFER_TASKS,
    MainAxisError,
    SurfaceDensity,
    TaskConstraint,
    best,
    choose,
    extent_along,
    grasp_frames,
    gripper_scores,
    main_axis,
    task_mask,
)
from holigrasp.io.capture_index import read_capture
from holigrasp.io.mcap_capture import write_messages
from holigrasp.io.ros2 import image_message
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.perception.clouds import cloud_path, read_cloud
from holigrasp.schema.demonstrate import DemonstrateParams
from holigrasp.schema.grasp_planning import GraspPlanningParams
from holigrasp.schema.transfer import TransferParams
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)
ABLATIONS = ("both", "task_only", "gripper_only")
OFF_AXIS_PARTS = ("handle", "spout")  # objects with these (mugs, pitchers, teapots) have no single main axis
BEFORE_MOTION = ("collided at the pregrasp", "collided on approach", "no contact", "slipped", "unstable simulation",
                 "no grasp synthesized", "no feasible prototype fit", "not demonstrated")  # fmt: skip
RESULTS = pa.schema(
    [("experiment", pa.string()), ("category", pa.string()), ("object_id", pa.string()), ("capture_id", pa.string()),
     ("task", pa.string()), ("kind", pa.string()), ("ablation", pa.string()), ("relative_position", pa.float64()),
     ("held_out", pa.float64()), ("error_points", pa.float64()), ("axis_length_m", pa.float64()),
     ("extent_m", pa.float64()), ("prototype", pa.int32()), ("score", pa.float64()), ("evaluated", pa.int32()),
     ("seconds", pa.float64()), ("lifted", pa.bool_()), ("task_done", pa.bool_()), ("outcome", pa.string()),
     *[(c, pa.float64()) for c in pose_columns(Grasps.stack([]))]]
)  # fmt: skip


def upright(capture: dict, max_deg: float) -> bool:
    """Whether the captured object's up axis lies within ``max_deg`` of the world's vertical."""
    up = Rotation.from_quat([capture[f"object_q{k}"] for k in "xyzw"]).apply([0.0, 0.0, 1.0])
    return bool(np.degrees(np.arccos(np.clip(up[2], -1.0, 1.0))) <= max_deg)


def standing_captures(captures: pd.DataFrame, objects: pd.DataFrame, clouds: Path, params) -> dict[str, list[dict]]:
    """Category → its first ``captures_per_category`` standing, segmented captures (by capture id).

    Categories of ``transfer.templates`` whose objects have no handle or spout (:data:`OFF_AXIS_PARTS`).
    """
    tp = params.transfer
    side_parts = {oid for oid, parts in objects.parts.items() if {p["name"] for p in parts} & set(OFF_AXIS_PARTS)}
    table = captures.merge(objects[["object_id", "template"]].reset_index(drop=True), on="object_id")
    table = table[table.template.isin(tp.templates) & (table.source == "sim") & ~table.object_id.isin(side_parts)]
    table = table.sort_values("capture_id")
    out: dict[str, list[dict]] = {}
    for row in table.to_dict("records"):
        chosen = out.setdefault(row["category"], [])
        if len(chosen) < tp.captures_per_category and upright(row, tp.upright_deg) and \
                cloud_path(clouds, row["capture_id"]).exists():  # fmt: skip
            chosen.append(row)
    missing = sorted(set(tp.thesis_cells) - {c for c, rows in out.items() if rows})
    if missing:
        raise StageError(f"no standing segmented capture of the thesis categories {missing} (transfer.thesis_cells)")
    return {c: rows for c, rows in sorted(out.items()) if rows}


def outcome_fields(outcome) -> dict:
    return {"lifted": outcome.reason not in BEFORE_MOTION, "task_done": outcome.success, "outcome": outcome.reason}


def demonstrate_capture(job) -> tuple[list[dict], dict, list]:
    """Phase 1 on one capture: the person's grasp for each task, measured and executed; (rows, skip, images)."""
    capture, object_row, captures_path, clouds, params, image_tasks = job
    tp = params.transfer
    dp = params.demonstrate.model_copy(update={"position_noise_m": tp.teleop_position_noise_m,
                                               "approach_noise_deg": tp.teleop_approach_noise_deg})  # fmt: skip
    arrays, camera_in_support = read_cloud(Path(clouds), capture["capture_id"])
    rng = rng_for(tp.seed, "transfer", "demonstrate", capture["capture_id"])
    base = {"category": capture["category"], "object_id": capture["object_id"], "capture_id": capture["capture_id"]}
    try:
        axis, lo, hi = main_axis(arrays["points"], tp.min_axis_ratio, SUPPORT_UP)
    except MainAxisError as exc:
        return [], {capture["capture_id"]: str(exc)}, []
    tilt = float(np.degrees(np.arccos(np.clip(axis[2], -1.0, 1.0))))
    if tilt > tp.upright_deg:
        return [], {capture["capture_id"]: f"main axis {tilt:.0f} deg from vertical"}, []
    frame = read_capture(captures_path, capture)
    obj = observe(capture, object_row, arrays, camera_in_support, frame.part_ids, dp.surface_samples, rng)
    captured = CapturedObject.of(capture, object_row, camera_in_support)
    sim = lift_settings(params.grasp_planning.sim)
    rows, images = [], []
    for task in TRANSFER_TASKS:
        placed = demonstrate_on_axis(obj, task, dp, tp.position_noise, tp.min_axis_ratio, rng)
        row = {**base, "experiment": "demonstration", "task": task, "kind": "demonstrated", "ablation": None,
               "axis_length_m": hi - lo}  # fmt: skip
        if placed is None:
            rows.append({**row, "outcome": "not demonstrated", "lifted": False, "task_done": False})
            continue
        grasp, position = placed
        frames, snapshot = camera_view(capture, tp.image_width) if task in image_tasks else ([], None)
        outcome = captured.execute(grasp, 0, sim, task, snapshot)
        rows.append({**row, "relative_position": position, "extent_m": float(extent_along(grasp, axis)[0]),
                     **{c: float(v[0]) for c, v in pose_columns(grasp).items()}, **outcome_fields(outcome)})  # fmt: skip
        images += [(task, "demonstrated", outcome.reason, f) for f in frames]
    return rows, {}, images


def constraint_of(demos: pd.DataFrame) -> TaskConstraint:
    """f_t (eq. 52–53) from demonstration rows: positions, main-axis lengths, grasp extents along the axis."""
    return TaskConstraint.from_demonstrations(demos.relative_position, demos.axis_length_m, demos.extent_m)


def infer_capture(job) -> tuple[list[dict], list]:
    """Phase 2 on one capture: every requested (experiment, task) inferred by the three planners and executed."""
    capture, object_row, clouds, params, prototypes, constraints, image_keys = job
    tp, gp = params.transfer, params.grasp_planning
    arrays, camera_in_support = read_cloud(Path(clouds), capture["capture_id"])
    rng = rng_for(tp.seed, "transfer", "infer", capture["capture_id"])
    base = {"category": capture["category"], "object_id": capture["object_id"], "capture_id": capture["capture_id"],
            "kind": "inferred"}  # fmt: skip
    axis, lo, hi = main_axis(arrays["points"], tp.min_axis_ratio, SUPPORT_UP)
    try:
        candidates = synthesize(arrays["points"], camera_in_support[:3, 3],
                                replace(settings_from(gp), grasps=tp.candidates), rng)  # fmt: skip
    except SynthesisError:
        return [{**base, "experiment": e, "task": t, "ablation": a, "outcome": "no grasp synthesized", "lifted": False,
                 "task_done": False} for (e, t) in constraints for a in ABLATIONS], []  # fmt: skip
    positions = (candidates.centre @ axis - lo) / (hi - lo)
    samples = SurfaceDensity(arrays["points"], arrays["normals"], tp.sigma_m, tp.kappa).sample(tp.samples, rng)
    densities = [SurfaceDensity(p, n, tp.sigma_m, tp.kappa) for p, n, _ in prototypes]
    frames = grasp_frames(candidates)
    whole = completed(arrays["points"], camera_in_support[:3, 3])
    feasible = reachable_per_box(whole, candidates, np.array([box for _, _, box in prototypes]), gp.sim.pregrasp_m,
                                 tp.reach_margin_m)  # fmt: skip
    started = time.perf_counter()
    scores = gripper_scores(densities, frames, samples, feasible)  # f_g of every feasible pair, once for all tasks
    all_poses_s = time.perf_counter() - started
    anywhere = best(np.ones(len(candidates)), scores, feasible)
    captured = CapturedObject.of(capture, object_row, camera_in_support)
    sim = lift_settings(gp.sim)
    executed: dict = {}  # (candidate, prototype, task) -> outcome: one grasp, one execution

    def run(candidate: int, prototype: int, task: str, snapshot=None):
        grasp = candidates.take([candidate])
        if prototype >= 0:
            grasp = replace(grasp, box=prototypes[prototype][2][None])
        key = (candidate, prototype, task)
        if key not in executed or snapshot is not None:
            executed[key] = (grasp, captured.execute(grasp, 0, sim, task, snapshot))
        return executed[key]

    rows, images = [], []
    for number, ((experiment, task), constraint) in enumerate(constraints.items()):
        values = constraint(positions)
        # the pruned maximisation of eq. 56 from the f_g already at hand: the same choice as
        # choose(values, ..., prune, feasible), which evaluates f_g only on the kept poses and
        # is timed once per capture (the time per inferred grasp)
        both = best(values, scores, feasible & task_mask(values, tp.prune)[None, :])
        if number == 0:
            started = time.perf_counter()
            choose(values, densities, frames, samples, tp.prune, feasible)
            pruned_s = time.perf_counter() - started
        picks = {"both": both, "task_only": None, "gripper_only": anywhere}
        for ablation, choice in picks.items():
            candidate = int(np.argmax(values)) if choice is None else choice.candidate
            prototype = -1 if choice is None else choice.prototype
            if candidate < 0:
                rows.append({**base, "experiment": experiment, "task": task, "ablation": ablation,
                             "outcome": "no feasible prototype fit", "lifted": False, "task_done": False})  # fmt: skip
                continue
            want_image = (experiment, task) in image_keys and ablation == "both"
            frames_out, snapshot = camera_view(capture, tp.image_width) if want_image else ([], None)
            grasp, outcome = run(candidate, prototype, task, snapshot)
            rows.append({**base, "experiment": experiment, "task": task, "ablation": ablation,
                         "relative_position": float(positions[candidate]), "axis_length_m": hi - lo,
                         "extent_m": float(extent_along(grasp, axis)[0]), "prototype": prototype,
                         "score": None if choice is None else choice.score,
                         "evaluated": None if choice is None else choice.evaluated,
                         "seconds": {"gripper_only": all_poses_s, "both": pruned_s if number == 0 else None}.get(ablation),
                         **{c: float(v[0]) for c, v in pose_columns(grasp).items()}, **outcome_fields(outcome)})  # fmt: skip
            images += [(task, "inferred", outcome.reason, f) for f in frames_out]
    return rows, images


def held_out_values(demos: pd.DataFrame) -> pd.Series:
    """(category, task) → the mean demonstrated relative position of the cell."""
    done = demos.dropna(subset=["relative_position"])
    return done.groupby(["category", "task"]).relative_position.mean()


def cell_errors(rows: pd.DataFrame) -> pd.DataFrame:
    """Per (experiment, ablation, category, task): mean absolute error over the cell's captures, in points."""
    scored = rows.dropna(subset=["error_points"])
    return scored.groupby(["experiment", "ablation", "category", "task"]).error_points.mean().reset_index()


def rates(frame: pd.DataFrame) -> dict:
    return {"executions": int(len(frame)), "lift_success": round(float(frame.lifted.mean()), 6) if len(frame) else None,
            "task_success": round(float(frame.task_done.mean()), 6) if len(frame) else None}  # fmt: skip


def summary(results: pd.DataFrame, held: pd.Series, params, categories: list[str], skipped: dict) -> dict:
    """The metrics: Table 0.44, the MAEs, and per ablation lift and task success."""
    tp = params.transfer
    inferred = results[results.kind == "inferred"]
    errors = cell_errors(inferred)

    def mae(experiment: str, ablation: str) -> float | None:
        part = errors[(errors.experiment == experiment) & (errors.ablation == ablation)].error_points
        return round(float(part.mean()), 3) if len(part) else None

    def p90(experiment: str, ablation: str) -> float | None:
        part = errors[(errors.experiment == experiment) & (errors.ablation == ablation)].error_points
        return round(float(np.percentile(part, 90)), 3) if len(part) else None

    table: dict = {}
    both = inferred[(inferred.experiment == "thesis") & (inferred.ablation == "both")]
    for category, tasks in tp.thesis_cells.items():
        for task in TRANSFER_TASKS:
            value_held = held.get((category, task))
            if task in tasks:
                entry = {"kind": "Dem.", "value": value_held}
            else:
                cell = both[(both.category == category) & (both.task == task)].relative_position.dropna()
                entry = {"kind": "Per.", "value": float(cell.mean()) if len(cell) else None, "held_out": value_held}
            table.setdefault(category, {})[task] = {k: (round(float(v), 4) if isinstance(v, float) else v)
                                                    for k, v in entry.items()}  # fmt: skip
    ablations = {}
    for ablation in ABLATIONS:
        part = inferred[inferred.ablation == ablation]
        ablations[ablation] = {
            "matrix": rates(part[part.experiment == "matrix"]), "thesis": rates(part[part.experiment == "thesis"]),
            "mae_thesis_cells": mae("thesis", ablation), "mae_all": mae("matrix", ablation),
            "p90_all": p90("matrix", ablation),
        }  # fmt: skip
    demos = results[results.kind == "demonstrated"]
    timed = inferred[(inferred.ablation == "both") & inferred.seconds.notna()]
    unpruned = inferred[(inferred.ablation == "gripper_only") & inferred.seconds.notna()]
    kept = inferred[inferred.ablation == "both"].evaluated.sum()
    feasible = inferred[inferred.ablation == "gripper_only"].evaluated.sum()
    return {
        "mae_thesis_cells": mae("thesis", "both"), "mae_all": mae("matrix", "both"), "p90_all": p90("matrix", "both"),
        "thesis_mae_points": 12.2, "ablations": ablations, "thesis_table": table,
        "demonstrations": rates(demos[demos.outcome != "not demonstrated"]),
        "not_demonstrated": int((demos.outcome == "not demonstrated").sum()),
        "categories": categories, "cells": int(len(errors[(errors.experiment == "matrix") & (errors.ablation == "both")])),
        "skipped_captures": skipped,
        "outcomes": {a: inferred[inferred.ablation == a].outcome.value_counts().to_dict() for a in ABLATIONS},
        "pruning_keeps": round(float(kept / feasible), 4) if feasible else None,  # of the feasible (pose, prototype) pairs
        "settings": {k: getattr(params.transfer, k) for k in ("candidates", "samples", "prune", "reach_margin_m",
                                                               "sigma_m", "kappa")},
        "timing": {"ms_per_inferred_grasp": round(1000 * float(timed.seconds.median()), 1) if len(timed) else None,
                   "ms_without_pruning": round(1000 * float(unpruned.seconds.median()), 1) if len(unpruned) else None,
                   "note": "wall-clock, the only figures here that differ between runs"},
    }  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"),
                        help="parameters file (section transfer; demonstrate for the person, grasp_planning for "
                             "synthesis and the simulator)")  # fmt: skip
    parser.add_argument("--captures", type=Path, required=True, help="data/raw/captures.parquet")
    parser.add_argument("--objects", type=Path, required=True, help="data/raw/objects.parquet")
    parser.add_argument("--clouds", type=Path, required=True, help="data/interim/clouds")
    parser.add_argument("--prototypes", type=Path, required=True, help="data/prototypes/prototypes.parquet")
    parser.add_argument("--results", type=Path, required=True, help="output: data/transfer/results.parquet")
    parser.add_argument("--frames", type=Path, required=True, help="output: fig. 0.45's renders (MCAP)")
    parser.add_argument("--metrics", type=Path, required=True, help="output: data/metrics/transfer.json")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    params = stage_params(
        args.params, transfer=TransferParams, grasp_planning=GraspPlanningParams, demonstrate=DemonstrateParams
    )
    tp = params.transfer
    captures = pd.read_parquet(args.captures)
    objects = pd.read_parquet(args.objects).set_index("object_id", drop=False)
    table = pd.read_parquet(args.prototypes)
    chosen = table[(table.method == tp.prototype_method) & (table.clusters == tp.prototype_clusters)]
    if chosen.empty:
        raise StageError(f"{args.prototypes}: no {tp.prototype_method} prototypes with {tp.prototype_clusters} "
                         f"clusters (the prototypes stage's clusters are {sorted(set(table.clusters))})")  # fmt: skip
    prototypes = [(np.array(r.box_points.tolist(), dtype=float), np.array(r.box_normals.tolist(), dtype=float),
                   np.array([r.width_m, r.depth_m, r.height_m])) for r in chosen.sort_values("prototype").itertuples()]  # fmt: skip
    by_category = standing_captures(captures, objects, args.clouds, params)
    first = {rows[0]["capture_id"] for c, rows in by_category.items() if c in tp.thesis_cells}
    jobs = [(row, objects.loc[row["object_id"]].to_dict(), str(args.captures), str(args.clouds), params,
             tp.thesis_cells[c] if row["capture_id"] in first else [])
            for c, rows in by_category.items() for row in rows]  # fmt: skip
    phase1 = parallel_map(demonstrate_capture, jobs, tp.workers, "transfer demonstrations", not args.no_progress)
    demo_rows = [r for rows, _, _ in phase1 for r in rows]
    skipped = {k: v for _, skip, _ in phase1 for k, v in skip.items()}
    images = {(job[0]["category"], task): (kind, reason, image) for job, (_, _, imgs) in zip(jobs, phase1, strict=True)
              for task, kind, reason, image in imgs}  # fmt: skip
    demos = pd.DataFrame(demo_rows).dropna(subset=["relative_position"]) if demo_rows else pd.DataFrame()
    if demos.empty:
        raise StageError(f"no demonstration could be placed on the standing captures of {sorted(by_category)}")
    held = held_out_values(demos)
    categories = sorted(demos.category.unique())
    requests: dict[str, dict] = {}  # capture id -> {(experiment, task): f_t}
    image_keys: dict[str, set] = {}
    for category in categories:
        for task in TRANSFER_TASKS:
            others = demos[(demos.task == task) & (demos.category != category)]
            sources = {"matrix": others}
            if category in tp.thesis_cells and task not in tp.thesis_cells[category]:
                shown = [c for c, tasks in tp.thesis_cells.items() if task in tasks]  # the task's "Dem." cells
                sources["thesis"] = others[others.category.isin(shown)]
            for experiment, source in sources.items():
                if source.empty or (category, task) not in held:
                    continue
                for row in by_category[category]:
                    if row["capture_id"] in set(demos.capture_id):
                        requests.setdefault(row["capture_id"], {})[(experiment, task)] = constraint_of(source)
            if "thesis" in sources:
                image_keys.setdefault(by_category[category][0]["capture_id"], set()).add(("thesis", task))
    rows_by_id = {row["capture_id"]: row for rows in by_category.values() for row in rows}
    jobs2 = [(rows_by_id[cid], objects.loc[rows_by_id[cid]["object_id"]].to_dict(), str(args.clouds), params,
              prototypes, constraints, image_keys.get(cid, set())) for cid, constraints in sorted(requests.items())]  # fmt: skip
    phase2 = parallel_map(infer_capture, jobs2, tp.workers, "transfer inferences", not args.no_progress)
    inferred = [r for rows, _ in phase2 for r in rows]
    for job, (_, imgs) in zip(jobs2, phase2, strict=True):
        for task, kind, reason, image in imgs:
            images[(job[0]["category"], task)] = (kind, reason, image)
    rows = []
    for row in demo_rows + inferred:
        value = held.get((row["category"], row["task"]))
        error = (100.0 * abs(row["relative_position"] - value) if row["kind"] == "inferred" and value is not None
                 and row.get("relative_position") is not None else None)  # fmt: skip
        rows.append({**row, "held_out": None if value is None else float(value), "error_points": error})
    order = {"demonstration": 0, "thesis": 1, "matrix": 2}
    rows.sort(key=lambda r: (order[r["experiment"]], r["category"], r["task"], r["capture_id"], r["ablation"] or ""))
    results = pd.DataFrame(rows)
    metrics = summary(results, held, params, categories, skipped)
    messages = [(f"/transfer/{category}/{task}", "sensor_msgs/msg/Image",
                 image_message(image, "rgb8", 0, f"{kind}: {reason}"))
                for (category, task), (kind, reason, image) in sorted(images.items())]  # fmt: skip
    write_table(args.results, rows, RESULTS,
                {"relative_position": "0 = the cloud's lowest extent along its main axis, 1 = its highest",
                 "error_points": "|inferred - held-out mean demonstration| x 100"})  # fmt: skip
    write_messages(args.frames, messages, 0)
    write_json(args.metrics, metrics)
    log.info("transfer: MAE %s points on the thesis cells (thesis 12.2), %s over %d cells; task success %s",
             metrics["mae_thesis_cells"], metrics["mae_all"], metrics["cells"],
             {a: v["matrix"]["task_success"] for a, v in metrics["ablations"].items()})  # fmt: skip


if __name__ == "__main__":
    run_stage("transfer", main)
