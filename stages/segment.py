"""DVC stage ``segment``: every capture's object cloud in the support frame, and a quality table.

Writes ``clouds/capture_id=<id>/points.parquet`` per capture (one partitioned dataset), the
quality table (points kept, IoU of the cloud's pixels with the ground-truth mask, status) and
a metrics JSON. A capture that cannot be segmented is recorded with its reason and skipped;
with ``segment.strict: true`` it fails the stage instead.
"""

from __future__ import annotations

import argparse
import logging
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.io.atomic import atomic_directory, atomic_path
from holigrasp.io.capture_index import read_capture
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.perception.clouds import write_cloud
from holigrasp.perception.segmentation import REASONS, SegmentationFailure, mask_iou, segment_object
from holigrasp.schema.segment import SegmentParams
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)

QUALITY = pa.schema(
    [
        ("capture_id", pa.string()),
        ("status", pa.string()),  # "ok" or a reason of holigrasp.perception.segmentation.REASONS
        ("detail", pa.string()),
        ("points", pa.int64()),
        ("iou", pa.float64()),  # cloud pixels vs ground-truth mask (null without a mask)
        ("iou_with_depth", pa.float64()),  # vs the mask pixels that have a depth measurement
        ("plane_inlier_fraction", pa.float64()),
    ]
)


def segment_one(job: tuple[dict, str, SegmentParams, str]) -> dict:
    row, captures_path, params, clouds_dir = job
    frame = read_capture(captures_path, row)
    seed = int(rng_for(params.seed, "segment", row["capture_id"]).integers(2**31))
    quality = dict.fromkeys(QUALITY.names)
    quality.update(capture_id=row["capture_id"], detail="", points=0)
    try:
        obj = segment_object(frame, params, seed)
    except SegmentationFailure as failure:
        return {**quality, "status": failure.reason, "detail": str(failure)}
    write_cloud(Path(clouds_dir), row["capture_id"], obj)
    quality.update(status="ok", points=len(obj.points), plane_inlier_fraction=obj.plane_inlier_fraction)
    if frame.mask is not None:
        quality.update(
            iou=mask_iou(obj.pixels, frame.mask), iou_with_depth=mask_iou(obj.pixels, frame.mask & (frame.depth > 0))
        )
    return quality


def summary(quality: list[dict]) -> dict:
    ok = [q for q in quality if q["status"] == "ok"]
    ious = np.array([q["iou"] for q in ok if q["iou"] is not None])
    iou_depth = np.array([q["iou_with_depth"] for q in ok if q["iou_with_depth"] is not None])
    skipped = Counter(q["status"] for q in quality if q["status"] != "ok")

    def stats(values):
        if not len(values):
            return None
        return {k: round(float(f(values)), 6) for k, f in (("mean", np.mean), ("median", np.median), ("min", np.min))}

    return {
        "captures": len(quality),
        "segmented": len(ok),
        "skipped": {reason: skipped.get(reason, 0) for reason in REASONS},
        "iou": stats(ious),
        "iou_with_depth": stats(iou_depth),
        "mean_points": round(float(np.mean([q["points"] for q in ok])), 3) if ok else 0,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"), help="parameters file (section segment)")
    parser.add_argument("--captures", type=Path, required=True, help="data/raw/captures.parquet")
    parser.add_argument("--clouds", type=Path, required=True, help="output: directory of per-capture clouds")
    parser.add_argument("--quality", type=Path, required=True, help="output: segmentation quality table")
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    params = stage_params(args.params, segment=SegmentParams).segment
    rows = pd.read_parquet(args.captures).to_dict("records")
    with (
        atomic_directory(args.clouds) as clouds_tmp,
        atomic_path(args.quality) as quality_tmp,
        atomic_path(args.metrics) as metrics_tmp,
    ):
        jobs = [(row, str(args.captures), params, str(clouds_tmp)) for row in rows]
        quality = parallel_map(segment_one, jobs, params.workers, "segment", not args.no_progress)
        failed = [q for q in quality if q["status"] != "ok"]
        if failed and params.strict:
            raise StageError(f"{len(failed)} captures could not be segmented (segment.strict is true): "
                             + "; ".join(f"{q['capture_id']}: {q['detail']}" for q in failed[:5]))  # fmt: skip
        if len(failed) == len(quality):
            raise StageError(
                "no capture could be segmented: " + "; ".join(f"{q['capture_id']}: {q['detail']}" for q in failed[:5])
            )
        write_table(quality_tmp, quality, QUALITY)
        write_json(metrics_tmp, summary(quality))
    log.info("%d of %d captures segmented", len(quality) - len(failed), len(quality))


if __name__ == "__main__":
    run_stage("segment", main)
