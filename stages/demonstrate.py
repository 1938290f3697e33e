"""DVC stage ``demonstrate``: task grasps on the segmented captures, labelled for every task (thesis §5.h.1).

With ``demonstrate.source: sim`` the simulated demonstrator (:mod:`holigrasp.grasping.demonstrator`)
places grasps on every segmented simulated capture and labels them by the task rules
(:mod:`holigrasp.grasping.rules`); with ``source: file`` recorded grasps are read from
``demonstrate.file`` and validated row by row. ``counts: thesis`` keeps, per task, only as many
positives and negatives as thesis Table 0.11 had (the small-data regime).
"""

from __future__ import annotations

import argparse
import logging
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.grasping.demonstrator import demonstrate
from holigrasp.grasping.demos import (
    DEMOS,
    TASK_COLUMNS,
    DemoInputError,
    grasps_of,
    pose_columns,
    read_recorded,
    validate_recorded,
)
from holigrasp.grasping.grasps import box_masks
from holigrasp.grasping.objects import observe
from holigrasp.grasping.synthesis import SynthesisSettings, settings_from
from holigrasp.grasping.tasks import TASKS, THESIS_COUNTS, task_column
from holigrasp.io.atomic import atomic_path
from holigrasp.io.capture_index import read_capture
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.perception.clouds import read_cloud
from holigrasp.schema.demonstrate import DemonstrateParams
from holigrasp.schema.grasp_planning import GraspPlanningParams
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)


def demonstrate_capture(job: tuple[dict, dict, str, str, DemonstrateParams]) -> list[dict]:
    """The simulated demonstrator's rows for one capture."""
    capture, object_row, captures_path, clouds_dir, params, synthesis = job
    cloud, camera_in_support = read_cloud(Path(clouds_dir), capture["capture_id"])
    frame = read_capture(captures_path, capture)
    rng = rng_for(params.seed, "demonstrate", capture["capture_id"])
    obj = observe(capture, object_row, cloud, camera_in_support, frame.part_ids, params.surface_samples, rng)
    grasps, intents, labels, flipped = demonstrate(obj, params, synthesis, rng)
    columns = pose_columns(grasps)
    counts = [int(m.sum()) for m in box_masks(obj.points, grasps)]
    rows = []
    for g, intent in enumerate(intents):
        rows.append({
            "grasp_id": f"{capture['capture_id']}_g{g:02d}", "capture_id": capture["capture_id"],
            "object_id": capture["object_id"], "category": capture["category"], "source": "sim", "intent": intent,
            **{c: float(v[g]) for c, v in columns.items()}, "box_points": counts[g],
            **{task_column(t): bool(labels[t][g]) for t in TASKS},
            "flipped": ",".join(t for t in TASKS if flipped[t][g]),
        })  # fmt: skip
    return rows


def simulated(captures: pd.DataFrame, objects: pd.DataFrame, args, params: DemonstrateParams,
              synthesis: SynthesisSettings) -> list[dict]:  # fmt: skip
    not_sim = captures[captures.source != "sim"].capture_id.tolist()
    if not_sim:
        raise StageError(f"captures {not_sim[:3]} are recordings: the simulated demonstrator needs simulated captures "
                         "(set demonstrate.source: file to read recorded grasps)")  # fmt: skip
    jobs = [(row, objects.loc[row["object_id"]].to_dict(), str(args.captures), str(args.clouds), params, synthesis)
            for row in captures.to_dict("records")]  # fmt: skip
    per_capture = parallel_map(demonstrate_capture, jobs, params.workers, "demonstrations", not args.no_progress)
    return [row for rows in per_capture for row in rows]


def recorded(captures: pd.DataFrame, args, params: DemonstrateParams) -> tuple[list[dict], list[tuple[int, str]]]:
    path = Path(params.file)
    try:
        frame = read_recorded(path)
    except DemoInputError as exc:
        raise StageError(str(exc)) from exc
    wanted = set(frame.capture_id) & set(captures.capture_id)
    clouds = {cid: read_cloud(args.clouds, cid)[0]["points"] for cid in sorted(wanted)}
    good, problems = validate_recorded(frame, clouds)
    if problems and params.strict:
        listed = "; ".join(f"row {r}: {why}" for r, why in problems[:5])
        more = f" (and {len(problems) - 5} more)" if len(problems) > 5 else ""
        raise StageError(f"{path}: {len(problems)} invalid row(s): {listed}{more} "
                         "(demonstrate.strict: false skips them and records why)")  # fmt: skip
    if good.empty:
        raise StageError(f"{path}: no usable demonstration")
    info = captures.set_index("capture_id")
    rows = []
    for index, row in good.iterrows():
        grasp = grasps_of(good.loc[[index]])
        inside = int(next(box_masks(clouds[row.capture_id], grasp)).sum())
        grasp_id = (
            str(row["grasp_id"]) if "grasp_id" in good.columns and pd.notna(row["grasp_id"]) else f"row{index:05d}"
        )
        rows.append({
            "grasp_id": grasp_id, "capture_id": row.capture_id, "object_id": info.loc[row.capture_id, "object_id"],
            "category": info.loc[row.capture_id, "category"], "source": "file",
            "intent": str(row["intent"]) if "intent" in good.columns and pd.notna(row["intent"]) else "",
            **{c: float(row[c]) for c in pose_columns(grasp)}, "box_points": inside,
            **{c: (None if pd.isna(row[c]) else bool(row[c])) for c in TASK_COLUMNS}, "flipped": "",
        })  # fmt: skip
    duplicated = pd.Series([r["grasp_id"] for r in rows]).duplicated()
    if duplicated.any():
        raise StageError(f"{path}: duplicate grasp_id {rows[int(np.argmax(duplicated))]['grasp_id']!r}")
    return rows, problems


def thesis_counts(rows: list[dict], seed: int) -> dict:
    """Per task keep (seeded) the thesis's numbers of positives and negatives; the other labels become null."""
    kept = {}
    for task in TASKS:
        column = task_column(task)
        want = dict(zip((True, False), THESIS_COUNTS[task], strict=True))
        rng = rng_for(seed, "thesis_counts", task)
        keep = set()
        for value, count in want.items():
            pool = [i for i, r in enumerate(rows) if r[column] is value]
            keep |= set(rng.choice(pool, size=min(count, len(pool)), replace=False).tolist())
        for i, row in enumerate(rows):
            if i not in keep:
                row[column] = None
        kept[task] = {"wanted": list(THESIS_COUNTS[task]), "positives": sum(rows[i][column] is True for i in keep),
                      "negatives": sum(rows[i][column] is False for i in keep)}  # fmt: skip
    return kept


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--params", type=Path, default=Path("params.yaml"), help="parameters file (section demonstrate)"
    )
    parser.add_argument("--captures", type=Path, required=True, help="data/raw/captures.parquet")
    parser.add_argument("--objects", type=Path, required=True, help="data/raw/objects.parquet (parts, shapes)")
    parser.add_argument("--clouds", type=Path, required=True, help="data/interim/clouds")
    parser.add_argument("--quality", type=Path, required=True, help="data/interim/segment_quality.parquet")
    parser.add_argument("--demos", type=Path, required=True, help="output: data/raw/demos.parquet")
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    all_params = stage_params(args.params, demonstrate=DemonstrateParams, grasp_planning=GraspPlanningParams)
    params = all_params.demonstrate
    ok = set(pd.read_parquet(args.quality).query("status == 'ok'").capture_id)
    captures = pd.read_parquet(args.captures)
    captures = captures[captures.capture_id.isin(ok)]
    if captures.empty:
        raise StageError(f"{args.quality}: no segmented capture to demonstrate on")
    objects = pd.read_parquet(args.objects).set_index("object_id", drop=False)
    problems: list[tuple[int, str]] = []
    if params.source == "sim":
        rows = simulated(captures, objects, args, params, settings_from(all_params.grasp_planning))
    else:
        rows, problems = recorded(captures, args, params)
    if not rows:
        raise StageError("the demonstrator placed no grasp")
    kept = thesis_counts(rows, params.seed) if params.counts == "thesis" else None

    frame = pd.DataFrame(rows)
    per_task = {}
    for task in TASKS:
        labelled = frame[task_column(task)].dropna().astype(bool)
        per_task[task] = {"positives": int(labelled.sum()), "negatives": int((~labelled).sum())}
    metrics = {
        "source": params.source, "counts": params.counts, "grasps": len(rows), "captures": int(frame.capture_id.nunique()),
        "objects": int(frame.object_id.nunique()), "per_task": per_task,
        "per_intent": dict(sorted(Counter(frame.intent).items())),
        "labels_flipped": int(frame.flipped.str.len().gt(0).sum()),
        "median_box_points": float(frame.box_points.median()),
        "rejected_rows": len(problems), "rejected_reasons": dict(Counter(why.split(" ")[0] for _, why in problems)),
        "rejected_first": [{"row": r, "reason": why} for r, why in problems[:20]],
    }  # fmt: skip
    if kept is not None:
        metrics["thesis_counts"] = kept
    with atomic_path(args.demos) as demos_tmp:
        write_table(demos_tmp, rows, DEMOS, {"tasks": list(TASKS), "frame": "support frame of each capture's cloud, m"})
        write_json(args.metrics, metrics)
    log.info("%d grasps on %d captures; positives %s", len(rows), metrics["captures"],
             {t: v["positives"] for t, v in per_task.items()})  # fmt: skip


if __name__ == "__main__":
    run_stage("demonstrate", main)
