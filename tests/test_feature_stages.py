"""The ``segment`` and ``features`` stage commands on the tiny profile."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow.dataset as ds
import pytest
import yaml

from holigrasp.features.material import MaterialClassifier
from holigrasp.features.stack import Cloud, read_feature_groups, stack_features
from holigrasp.io.capture_index import read_capture
from holigrasp.io.tables import read_metadata
from holigrasp.params import load_params
from holigrasp.perception.clouds import read_cloud
from holigrasp.seeding import rng_for
from test_render_stage import digest_tree

from conftest import TEST_PARAMS, features_args, run_stage, segment_args

pytestmark = pytest.mark.integration


def profile(tmp_path, section, **changes):
    raw = yaml.safe_load(TEST_PARAMS.read_text())
    raw[section].update(changes)
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def test_segment_outputs(rendered, segmented):
    quality = pd.read_parquet(segmented / "segment_quality.parquet")
    captures = pd.read_parquet(rendered / "captures.parquet")
    assert list(quality.capture_id) == list(captures.capture_id)
    assert (quality.status == "ok").all() and quality.iou_with_depth.median() > 0.9
    assert (quality.iou_with_depth > 0.3).all()  # a knife blade (2 mm) lies below min_height_m: handle only
    clouds = ds.dataset(segmented / "clouds", partitioning="hive").to_table().to_pandas()
    assert set(clouds.capture_id) == set(captures.capture_id)
    assert clouds.groupby("capture_id").size().to_dict() == quality.set_index("capture_id").points.to_dict()
    assert (clouds.z > 0).all()  # above the support plane
    metrics = json.loads((segmented / "segment.json").read_text())
    assert metrics["segmented"] == 4 and set(metrics["skipped"]) == {
        "no_depth",
        "no_plane",
        "nothing_above_plane",
        "too_few_points",
    }


def test_unsegmentable_captures_are_skipped_or_fail_in_strict_mode(rendered, segmented, tmp_path):
    points = pd.read_parquet(segmented / "segment_quality.parquet").points
    threshold = int(np.median(points)) + 1  # half of the captures fall below it
    lenient = tmp_path / "lenient"
    run_stage("segment.py", *segment_args(profile(tmp_path, "segment", min_object_points=threshold), rendered, lenient))
    quality = pd.read_parquet(lenient / "segment_quality.parquet")
    skipped = quality[quality.status != "ok"]
    assert len(skipped) == (points < threshold).sum() and set(skipped.status) == {"too_few_points"}
    assert json.loads((lenient / "segment.json").read_text())["skipped"]["too_few_points"] == len(skipped)

    before = digest_tree(lenient)
    strict = profile(tmp_path, "segment", min_object_points=threshold, strict=True)
    result = run_stage("segment.py", *segment_args(strict, rendered, lenient), check=False)
    assert result.returncode == 2 and "segment.strict is true" in result.stderr
    assert skipped.capture_id.iloc[0] in result.stderr
    assert digest_tree(lenient) == before


def test_features_table(featurised, segmented):
    features = pd.read_parquet(featurised / "objects.parquet")
    meta = read_metadata(featurised / "objects.parquet")
    groups = read_feature_groups(featurised / "objects.parquet")
    columns = [c for cols in groups.values() for c in cols]
    assert list(groups)[:3] == ["volume", "shape", "dimensions"]
    assert list(features.columns[3:]) == columns and meta["dimension"] == len(columns)
    values = features[columns].to_numpy()
    assert np.isfinite(values).all()
    for group in ("colour", "intensity", "gradient1", "fpfh_1cm", "hog"):
        np.testing.assert_allclose(features[groups[group]].sum(axis=1), 1.0)  # normalised histograms
    words = pd.read_parquet(featurised / "point_words.parquet")
    quality = pd.read_parquet(segmented / "segment_quality.parquet").set_index("capture_id")
    assert words.groupby("capture_id").size().to_dict() == quality.points.to_dict()
    params = load_params(TEST_PARAMS).features
    assert words.fpfh_1cm.max() < params.fpfh_words and words.colour.max() < 15
    assert words.gradient3.max() < params.histogram_bins
    with np.load(featurised / "models" / "codebooks.npz", allow_pickle=False) as books:
        assert books["fpfh_3cm"].shape == (params.fpfh_words, 33) and books["hog"].shape == (params.hog_words, 36)


def test_the_reused_fpfh_descriptors_give_the_words_of_a_fresh_computation(rendered, segmented, featurised):
    """The stage words its first pass's FPFH descriptors; computing them again gives the same row."""
    params = load_params(TEST_PARAMS).features
    capture_id = pd.read_parquet(featurised / "objects.parquet").capture_id.iloc[0]
    row = pd.read_parquet(rendered / "captures.parquet").set_index("capture_id", drop=False).loc[capture_id]
    arrays, _ = read_cloud(segmented / "clouds", capture_id)
    cloud = Cloud(arrays["points"], arrays["normals"], arrays["pixels"])
    with np.load(featurised / "models" / "codebooks.npz", allow_pickle=False) as books:
        codebooks = {name: books[name] for name in books.files}
    material = MaterialClassifier.load(featurised / "models" / "material.npz")
    groups, words = stack_features(cloud, read_capture(rendered / "captures.parquet", row).rgb, params, codebooks,
                                   material, rng_for(params.seed, "features", capture_id))  # fmt: skip
    stage = pd.read_parquet(featurised / "objects.parquet").set_index("capture_id").loc[capture_id]
    np.testing.assert_array_equal(np.concatenate(list(groups.values())), stage.iloc[2:].to_numpy(dtype=float))
    own = pd.read_parquet(featurised / "point_words.parquet").query("capture_id == @capture_id").sort_values("point")
    for name in ("fpfh_1cm", "fpfh_3cm", "fpfh_5cm"):
        np.testing.assert_array_equal(own[name].to_numpy(), words[name])


def test_segmentation_is_deterministic_whatever_the_workers(rendered, segmented, tmp_path):
    again = tmp_path / "again"
    run_stage("segment.py", *segment_args(profile(tmp_path, "segment", workers=2), rendered, again))
    assert digest_tree(again) == digest_tree(segmented)


def test_features_are_deterministic(rendered, segmented, featurised, tmp_path):
    again = tmp_path / "again"
    run_stage("features.py", *features_args(TEST_PARAMS, rendered, segmented, again))
    assert digest_tree(again) == digest_tree(featurised)


def test_a_capture_does_not_depend_on_the_others_except_through_codebooks(rendered, segmented, featurised, tmp_path):
    quality = pd.read_parquet(segmented / "segment_quality.parquet")
    subset = tmp_path / "interim"
    subset.mkdir()
    (subset / "clouds").symlink_to(segmented / "clouds")
    keep = quality.capture_id.iloc[:2].tolist()
    quality.assign(status=np.where(quality.capture_id.isin(keep), "ok", "too_few_points")).to_parquet(
        subset / "segment_quality.parquet"
    )
    out = tmp_path / "out"
    run_stage("features.py", *features_args(TEST_PARAMS, rendered, subset, out))
    groups = read_feature_groups(featurised / "objects.parquet")
    own = [c for g, cols in groups.items() if not g.startswith(("fpfh", "hog")) for c in cols]
    full = pd.read_parquet(featurised / "objects.parquet").set_index("capture_id").loc[keep, own]
    part = pd.read_parquet(out / "objects.parquet").set_index("capture_id").loc[keep, own]
    pd.testing.assert_frame_equal(full, part)


def test_no_segmented_capture_is_a_clear_error(rendered, segmented, tmp_path):
    interim = tmp_path / "interim"
    interim.mkdir()
    (interim / "clouds").symlink_to(segmented / "clouds")
    pd.read_parquet(segmented / "segment_quality.parquet").assign(status="no_plane").to_parquet(
        interim / "segment_quality.parquet"
    )
    result = run_stage("features.py", *features_args(TEST_PARAMS, rendered, interim, tmp_path / "out"), check=False)
    assert result.returncode == 2 and "no segmented capture" in result.stderr
    assert not (tmp_path / "out" / "objects.parquet").exists()
