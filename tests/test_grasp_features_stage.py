"""The ``grasp_features`` stage on the tiny demonstrations, and the O- families against the object's own features."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from holigrasp.features.grasp import LOCAL_PREFIX, grasp_feature_groups, grasp_vectors
from holigrasp.features.stack import Cloud, point_set_group_names, read_feature_groups
from holigrasp.grasping.grasps import Grasps, box_masks
from holigrasp.io.capture_index import read_capture
from holigrasp.perception.clouds import read_cloud
from holigrasp.seeding import rng_for

from conftest import TEST_PARAMS, grasp_features_args, run_stage

pytestmark = pytest.mark.integration


def test_one_row_per_grasp_with_the_documented_groups(grasp_featurised, demonstrated, featurised):
    table = pd.read_parquet(grasp_featurised / "grasps.parquet")
    demos = pd.read_parquet(demonstrated / "demos.parquet")
    assert sorted(table.grasp_id) == sorted(demos.grasp_id)
    groups = read_feature_groups(grasp_featurised / "grasps.parquet")
    object_groups = read_feature_groups(featurised / "objects.parquet")
    assert list(groups) == list(grasp_feature_groups(object_groups, _params()))
    assert {"o_volume", "o_fpfh_3cm", "o_hog", "surface_angle", "angle_with_up"} <= set(groups)
    columns = [c for cols in groups.values() for c in cols]
    assert np.isfinite(table[columns].to_numpy()).all()
    # the global part is the capture's object vector
    objects = pd.read_parquet(featurised / "objects.parquet").set_index("capture_id")
    for group in ("volume", "material", "hog"):
        np.testing.assert_array_equal(
            table[groups[group]].to_numpy(), objects.loc[table.capture_id, groups[group]].to_numpy()
        )
    histogram = table[groups["surface_angle"]].to_numpy()
    np.testing.assert_allclose(histogram.sum(1), 1.0)
    assert json.loads((grasp_featurised / "grasp_features.json").read_text())["dimension"] == len(columns)


def _params():
    from holigrasp.params import load_params

    return load_params(TEST_PARAMS).features


def test_a_box_around_the_whole_object_gives_the_objects_features(rendered, segmented, featurised):
    """One code path: the O- families of a box holding every point equal the object's own groups."""
    params = _params()
    objects = pd.read_parquet(featurised / "objects.parquet").set_index("capture_id")
    object_groups = read_feature_groups(featurised / "objects.parquet")
    words = pd.read_parquet(featurised / "point_words.parquet")
    captures = pd.read_parquet(rendered / "captures.parquet").set_index("capture_id", drop=False)
    with np.load(featurised / "models" / "codebooks.npz") as npz:
        hog_codebook = npz["hog"]
    for capture_id in objects.index:
        arrays, _ = read_cloud(segmented / "clouds", capture_id)
        cloud = Cloud(arrays["points"], arrays["normals"], arrays["pixels"])
        own = words[words.capture_id == capture_id].sort_values("point")
        point_words = {c: own[c].to_numpy(dtype=np.int64) for c in ("intensity", "colour", "fpfh_1cm", "fpfh_3cm",
                                                                      "fpfh_5cm")}  # fmt: skip
        centre = cloud.points.mean(0)
        whole = Grasps(
            centre[None], np.array([[0.0, 0.0, -1.0]]), np.array([[0.0, 1.0, 0.0]]), np.array([[2.0, 2.0, 2.0]])
        )
        masks = list(box_masks(cloud.points, whole))
        assert masks[0].all()
        object_features = {
            g: objects.loc[capture_id, cols].to_numpy(dtype=np.float64) for g, cols in object_groups.items()
        }
        rgb = read_capture(rendered / "captures.parquet", captures.loc[capture_id]).rgb
        rng = rng_for(params.seed, "features", capture_id)  # the generator the features stage used for this capture
        vector = grasp_vectors(cloud, point_words, rgb, object_features, whole, masks, params, hog_codebook, [rng])[0]
        for group in point_set_group_names(params):
            np.testing.assert_array_equal(vector[LOCAL_PREFIX + group], object_features[group], err_msg=group)
        assert vector["grasped_volume"][1] == pytest.approx(1.0) and vector["free_volume"][0] == pytest.approx(0.0)


def test_grasps_on_unknown_captures_are_refused(rendered, segmented, featurised, demonstrated, tmp_path):
    demos = pd.read_parquet(demonstrated / "demos.parquet")
    demos.loc[0, "capture_id"] = "nowhere_v00"
    (tmp_path / "in").mkdir()
    demos.to_parquet(tmp_path / "in" / "demos.parquet")
    result = run_stage("grasp_features.py", *grasp_features_args(TEST_PARAMS, rendered, segmented, featurised,
                                                                 tmp_path / "in", tmp_path), check=False)  # fmt: skip
    assert result.returncode == 2 and "grasps on captures without object features: ['nowhere_v00']" in result.stderr
    assert not (tmp_path / "grasps.parquet").exists()


def test_a_new_cloud_is_observed_as_the_features_stage_describes_it(rendered, segmented, featurised):
    """The planner's entry point for a cloud the pipeline never saw reproduces the stage's object row and words."""
    from holigrasp.grasping.planner import observe_cloud

    params = _params()
    objects = pd.read_parquet(featurised / "objects.parquet").set_index("capture_id")
    groups = read_feature_groups(featurised / "objects.parquet")
    words = pd.read_parquet(featurised / "point_words.parquet")
    captures = pd.read_parquet(rendered / "captures.parquet").set_index("capture_id", drop=False)
    capture_id = objects.index[0]
    arrays, camera = read_cloud(segmented / "clouds", capture_id)
    cloud = Cloud(arrays["points"], arrays["normals"], arrays["pixels"])
    rgb = read_capture(rendered / "captures.parquet", captures.loc[capture_id]).rgb
    seen = observe_cloud(
        cloud, rgb, camera[:3, 3], params, featurised / "models", rng_for(params.seed, "features", capture_id)
    )
    for group, cols in groups.items():
        np.testing.assert_allclose(seen.object_features[group], objects.loc[capture_id, cols].to_numpy(dtype=float),
                                   rtol=1e-12, err_msg=group)  # fmt: skip
    own = words[words.capture_id == capture_id].sort_values("point")
    np.testing.assert_array_equal(seen.words["fpfh_3cm"], own.fpfh_3cm.to_numpy())
