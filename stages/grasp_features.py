"""DVC stage ``grasp_features``: the §5.g.1 feature vector of every demonstrated grasp.

Global object features from ``objects.parquet``, the same families over the points in the grasp
box ("O-" groups, :func:`holigrasp.features.stack.point_set_groups`) and the grasp measures of
§4.b.1 (:mod:`holigrasp.features.grasp`). Point words (intensity bins, colour words, FPFH
codewords) come from ``point_words.parquet``, the HoG codebook from the ``features`` stage.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.features.grasp import grasp_feature_groups, grasp_vectors
from holigrasp.features.stack import Cloud, read_feature_groups
from holigrasp.grasping.demos import grasps_of
from holigrasp.grasping.grasps import box_masks
from holigrasp.io.capture_index import read_capture
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.perception.clouds import read_cloud
from holigrasp.schema.features import FeatureParams
from holigrasp.schema.grasp_features import GraspFeatureParams
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)


def describe_capture(job) -> list[np.ndarray]:
    """The grasp vectors (in ``groups`` order) of one capture's demonstrations."""
    capture, demos, words, object_features, paths, params, hog_codebook, groups, seed = job
    arrays, _ = read_cloud(Path(paths["clouds"]), capture["capture_id"])
    cloud = Cloud(arrays["points"], arrays["normals"], arrays["pixels"])
    if len(words["intensity"]) != len(cloud.points):
        raise StageError(f"capture {capture['capture_id']}: {len(words['intensity'])} point words for "
                         f"{len(cloud.points)} cloud points; point_words.parquet is from another segmentation")  # fmt: skip
    rgb = read_capture(paths["captures"], capture).rgb
    grasps = grasps_of(demos)
    masks = list(box_masks(cloud.points, grasps))
    empty = [gid for gid, m in zip(demos.grasp_id, masks, strict=True) if not m.any()]
    if empty:
        raise StageError(f"grasp {empty[0]}: no point of capture {capture['capture_id']} inside its box")
    rngs = [rng_for(seed, "grasp_features", gid) for gid in demos.grasp_id]
    vectors = grasp_vectors(cloud, words, rgb, object_features, grasps, masks, params, hog_codebook, rngs)
    return [np.concatenate([v[g] for g in groups]) for v in vectors]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"),
                        help="parameters file (sections features and grasp_features)")  # fmt: skip
    parser.add_argument("--demos", type=Path, required=True, help="data/raw/demos.parquet")
    parser.add_argument("--captures", type=Path, required=True, help="data/raw/captures.parquet")
    parser.add_argument("--clouds", type=Path, required=True, help="data/interim/clouds")
    parser.add_argument("--object-features", type=Path, required=True, help="data/features/objects.parquet")
    parser.add_argument("--point-words", type=Path, required=True, help="data/features/point_words.parquet")
    parser.add_argument("--codebooks", type=Path, required=True, help="data/models/features/codebooks.npz")
    parser.add_argument("--features", type=Path, required=True, help="output: data/features/grasps.parquet")
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    all_params = stage_params(args.params, features=FeatureParams, grasp_features=GraspFeatureParams)
    own = all_params.grasp_features
    params = all_params.features.model_copy(
        update={"ransac_iterations": own.ransac_iterations, "ransac_max_points": own.ransac_max_points}
    )
    demos = pd.read_parquet(args.demos)
    if demos.empty:
        raise StageError(f"{args.demos}: no demonstrated grasp")
    object_groups = read_feature_groups(args.object_features)
    objects = pd.read_parquet(args.object_features).set_index("capture_id")
    missing = sorted(set(demos.capture_id) - set(objects.index))
    if missing:
        raise StageError(f"{args.demos}: grasps on captures without object features: {missing[:5]}")
    groups = grasp_feature_groups(object_groups, params)
    with np.load(args.codebooks, allow_pickle=False) as npz:
        hog_codebook = npz["hog"]
    captures = pd.read_parquet(args.captures).set_index("capture_id", drop=False)
    word_columns = ["intensity", "colour", *(g for g in object_groups if g.startswith("fpfh_"))]
    point_words = pd.read_parquet(args.point_words, columns=["capture_id", "point", *word_columns])
    words_of = {cid: frame.sort_values("point") for cid, frame in point_words.groupby("capture_id", sort=False)}
    paths = {"clouds": str(args.clouds), "captures": str(args.captures)}
    jobs = []
    for capture_id, frame in demos.groupby("capture_id", sort=True):
        if capture_id not in words_of:
            raise StageError(f"{args.point_words}: no point words for capture {capture_id}")
        words = {c: words_of[capture_id][c].to_numpy(dtype=np.int64) for c in word_columns}
        object_features = {
            g: objects.loc[capture_id, cols].to_numpy(dtype=np.float64) for g, cols in object_groups.items()
        }
        jobs.append((captures.loc[capture_id].to_dict(), frame, words, object_features, paths, params, hog_codebook,
                     list(groups), own.seed))  # fmt: skip
    vectors = parallel_map(describe_capture, jobs, own.workers, "grasp features", not args.no_progress)

    columns = [c for cols in groups.values() for c in cols]
    ordered = pd.concat([job[1] for job in jobs])
    matrix = np.vstack([v for per_capture in vectors for v in per_capture])
    if not np.isfinite(matrix).all():
        row, col = np.argwhere(~np.isfinite(matrix))[0]
        raise StageError(f"grasp {ordered.grasp_id.iloc[row]}: non-finite feature {columns[col]}")
    table = {k: ordered[k].tolist() for k in ("grasp_id", "capture_id", "object_id", "category")}
    table.update({c: matrix[:, i] for i, c in enumerate(columns)})
    schema = pa.schema([(k, pa.string()) for k in ("grasp_id", "capture_id", "object_id", "category")]
                       + [(c, pa.float64()) for c in columns])  # fmt: skip
    write_table(args.features, table, schema, {
        "groups": [[g, c] for g, c in groups.items()], "dimension": len(columns),
        "parts": {"global": "from objects.parquet", "o_": "the same families over the grasp box's points",
                  "measures": "grasp measures of thesis 4.b.1"},
    })  # fmt: skip
    write_json(args.metrics, {"grasps": len(ordered), "dimension": len(columns),
                              "group_sizes": {g: len(c) for g, c in groups.items()}})  # fmt: skip
    log.info("%d grasps x %d features -> %s", len(ordered), len(columns), args.features)


if __name__ == "__main__":
    run_stage("grasp_features", main)
