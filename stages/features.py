"""DVC stage ``features``: the stacked object features of every segmented capture (thesis §4.e.1).

Fits, with the stage's seed, the material classifier (on rendered material patches, apart
from the captures) and one k-means codebook per bag of words (FPFH per radius, HoG) on
descriptors pooled from all captures; no affordance label is used by either, so none can
leak into later train/test splits. Then computes every capture's stacked vector and the
per-point words; the first pass's FPFH descriptors (float32, about 2 MB a capture) are kept
for the second rather than computed twice. Each FPFH covers the ball of its radius, sampled on a
voxel grid (holigrasp.features.surface); the metrics record the voxel edges.
"""

from __future__ import annotations

import argparse
import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.catalogue.catalogue import MATERIALS, load_catalogue
from holigrasp.features.codebook import fit_codebook
from holigrasp.features.material import MaterialClassifier, train_material_classifier
from holigrasp.features.stack import (
    Cloud,
    codebook_descriptors,
    feature_groups,
    fpfh_group,
    point_word_groups,
    stack_features,
)
from holigrasp.io.atomic import atomic_path
from holigrasp.io.capture_index import read_capture
from holigrasp.io.tables import write_table
from holigrasp.parallel import parallel_map
from holigrasp.perception.clouds import read_cloud
from holigrasp.schema.features import FeatureParams
from holigrasp.seeding import rng_for

log = logging.getLogger(__name__)


def _load(row: dict, captures_path: str, clouds_dir: str):
    arrays, _ = read_cloud(Path(clouds_dir), row["capture_id"])
    frame = read_capture(captures_path, row)
    return Cloud(arrays["points"], arrays["normals"], arrays["pixels"]), frame


def sample_descriptors(job: tuple[dict, str, str, FeatureParams, int]) -> tuple[dict, dict]:
    """A seeded subsample of one capture's codebook descriptors (``per_capture`` rows per group), and
    all its FPFH descriptors (the second pass words them instead of computing them again)."""
    row, captures_path, clouds_dir, params, per_capture = job
    cloud, frame = _load(row, captures_path, clouds_dir)
    sample, fpfh = {}, {}
    for name, descriptors in codebook_descriptors(cloud, frame.rgb, params).items():
        rng = rng_for(params.seed, "codebook", row["capture_id"], name)
        take = rng.choice(len(descriptors), min(per_capture, len(descriptors)), replace=False)
        sample[name] = descriptors[np.sort(take)]
        if name != "hog":
            fpfh[name] = descriptors
    return sample, fpfh


def describe(job: tuple[dict, str, str, FeatureParams, dict, MaterialClassifier, dict, dict]) -> dict:
    """One capture's stacked groups, point words, and the material of most of its pixels (if known)."""
    row, captures_path, clouds_dir, params, codebooks, material, part_materials, fpfh = job
    cloud, frame = _load(row, captures_path, clouds_dir)
    groups, words = stack_features(
        cloud, frame.rgb, params, codebooks, material, rng_for(params.seed, "features", row["capture_id"]), fpfh
    )
    dominant = None
    if frame.part_ids is not None and part_materials:
        ids = frame.part_ids[cloud.pixels[:, 1], cloud.pixels[:, 0]]
        counts = {}
        for part_id, mat in part_materials.items():
            counts[mat] = counts.get(mat, 0) + int((ids == part_id).sum())
        dominant = max(sorted(counts), key=counts.get)
    return {"capture_id": row["capture_id"], "groups": groups, "words": words, "dominant_material": dominant}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"), help="parameters file (section features)")
    parser.add_argument("--catalogue", type=Path, required=True, help="object catalogue (colours, textures)")
    parser.add_argument("--objects", type=Path, required=True, help="data/raw/objects.parquet")
    parser.add_argument("--captures", type=Path, required=True, help="data/raw/captures.parquet")
    parser.add_argument("--clouds", type=Path, required=True, help="data/interim/clouds")
    parser.add_argument("--quality", type=Path, required=True, help="segmentation quality table")
    parser.add_argument("--features", type=Path, required=True, help="output: data/features/objects.parquet")
    parser.add_argument("--point-words", type=Path, required=True, help="output: data/features/point_words.parquet")
    parser.add_argument("--models", type=Path, required=True, help="output: directory for codebooks.npz, material.npz")
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()

    params = stage_params(args.params, features=FeatureParams).features
    catalogue = load_catalogue(args.catalogue)
    captures = pd.read_parquet(args.captures)
    ok = set(pd.read_parquet(args.quality).query("status == 'ok'").capture_id)
    rows = [r for r in captures.to_dict("records") if r["capture_id"] in ok]
    if not rows:
        raise StageError(f"{args.quality}: no segmented capture to describe")
    objects = pd.read_parquet(args.objects).set_index("object_id")
    groups = feature_groups(params)
    word_groups = point_word_groups(params)

    progress = not args.no_progress
    material, patch_accuracy = train_material_classifier(catalogue, params.material, params.seed, params.workers,
                                                         progress)  # fmt: skip
    log.info("material classifier: %.1f%% on held-out rendered patches", 100 * patch_accuracy)

    per_capture = math.ceil(params.codebook_samples / len(rows))
    jobs = [(r, str(args.captures), str(args.clouds), params, per_capture) for r in rows]
    samples, fpfh = zip(*parallel_map(sample_descriptors, jobs, params.workers, "codebook samples", progress),
                        strict=True)  # fmt: skip
    codebooks = {}
    for name in samples[0]:
        pooled = np.vstack([s[name] for s in samples])
        try:
            codebooks[name] = fit_codebook(
                pooled, params.hog_words if name == "hog" else params.fpfh_words, params.seed
            )
        except ValueError as exc:
            raise StageError(f"codebook {name}: {exc}") from exc
    part_materials = {oid: {p["part_id"]: p["material"] for p in parts} for oid, parts in objects.parts.items()}
    jobs = [
        (r, str(args.captures), str(args.clouds), params, codebooks, material, part_materials[r["object_id"]], f)
        for r, f in zip(rows, fpfh, strict=True)
    ]
    described = parallel_map(describe, jobs, params.workers, "features", progress)

    columns = [c for cols in groups.values() for c in cols]
    table: dict[str, list] = {"capture_id": [], "object_id": [], "category": [], **{c: [] for c in columns}}
    words: dict[str, list] = {"capture_id": [], "point": [], **{g: [] for g in word_groups}}
    for row, result in zip(rows, described, strict=True):
        vector = np.concatenate([result["groups"][g] for g in groups])
        if not np.isfinite(vector).all():
            bad = [c for c, v in zip(columns, vector, strict=True) if not np.isfinite(v)]
            raise StageError(f"capture {row['capture_id']}: non-finite features {bad[:10]}")
        table["capture_id"].append(row["capture_id"])
        table["object_id"].append(row["object_id"])
        table["category"].append(row["category"])
        for c, v in zip(columns, vector, strict=True):
            table[c].append(float(v))
        n = len(result["words"][word_groups[0]])
        words["capture_id"].extend([row["capture_id"]] * n)
        words["point"].extend(range(n))
        for g in word_groups:
            words[g].extend(result["words"][g].tolist())

    feature_schema = pa.schema(
        [(k, pa.string()) for k in ("capture_id", "object_id", "category")] + [(c, pa.float64()) for c in columns]
    )
    word_schema = pa.schema(
        [("capture_id", pa.string()), ("point", pa.int32())] + [(g, pa.int16()) for g in word_groups]
    )
    known = [r for r in described if r["dominant_material"] is not None]
    material_hits = [MATERIALS[int(np.argmax(r["groups"]["material"]))] == r["dominant_material"] for r in known]
    args.models.mkdir(parents=True, exist_ok=True)
    with (
        atomic_path(args.features) as features_tmp,
        atomic_path(args.point_words) as words_tmp,
        atomic_path(args.models / "codebooks.npz") as codebooks_tmp,
        atomic_path(args.models / "material.npz") as material_tmp,
        atomic_path(args.metrics) as metrics_tmp,
    ):
        write_table(features_tmp, table, feature_schema, {
            "groups": [[g, c] for g, c in groups.items()], "dimension": len(columns),
            "leakage": "codebooks: unsupervised k-means on descriptors of all captures; material classifier: rendered "
                       "patches only. No affordance label is used before the affordance splits.",
        })  # fmt: skip
        write_table(words_tmp, words, word_schema, {
            "point_groups": word_groups,
            "meaning": "the bin or codeword of each point; it indexes the columns of the same group in objects.parquet",
        })  # fmt: skip
        with open(codebooks_tmp, "wb") as stream:
            np.savez(stream, **codebooks)
        with open(material_tmp, "wb") as stream:
            material.save(stream)
        write_json(metrics_tmp, {
            "captures": len(rows), "dimension": len(columns),
            "group_sizes": {g: len(c) for g, c in groups.items()},
            "non_finite": 0,
            "fpfh_voxel_m": {fpfh_group(r): round(r * params.fpfh_voxel_fraction, 6) for r in params.fpfh_radii_m},
            "material_patch_accuracy": round(patch_accuracy, 6),
            "material_capture_accuracy": round(float(np.mean(material_hits)), 6) if material_hits else None,
        })  # fmt: skip
    log.info("%d captures x %d features -> %s", len(rows), len(columns), args.features)


if __name__ == "__main__":
    run_stage("features", main)
