"""The simulated demonstrator on rendered catalogue objects, checked against the objects' own geometry.

Every check here looks past the rules module: at the rendered part-id image, the catalogue's
meshes in their object frame, and the box computed afresh by a convex-hull test.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from scipy.spatial import Delaunay, cKDTree

from holigrasp.camera import transform_points
from holigrasp.catalogue.shapes import build_parts
from holigrasp.grasping.demonstrator import applicable_tasks, demonstrate
from holigrasp.grasping.objects import object_pose_in_support, observe
from holigrasp.grasping.synthesis import settings_from
from holigrasp.io.capture_index import read_capture
from holigrasp.perception.clouds import read_cloud
from holigrasp.seeding import rng_for

pytestmark = [pytest.mark.integration]


@pytest.fixture(scope="module")
def scenes(rendered, segmented):
    """Per tiny-profile category: (capture row, object row, cloud arrays, camera pose, part-id image)."""
    captures = pd.read_parquet(rendered / "captures.parquet")
    objects = pd.read_parquet(rendered / "objects.parquet").set_index("object_id", drop=False)
    ok = set(pd.read_parquet(segmented / "segment_quality.parquet").query("status == 'ok'").capture_id)
    out = {}
    for row in captures.to_dict("records"):
        if row["capture_id"] in ok:
            cloud, camera = read_cloud(segmented / "clouds", row["capture_id"])
            frame = read_capture(rendered / "captures.parquet", row)
            out[row["category"]] = (row, objects.loc[row["object_id"]].to_dict(), cloud, camera, frame.part_ids)
    return out


def observed(scenes, category, params, seed=0):
    row, obj_row, cloud, camera, part_ids = scenes[category]
    return observe(row, obj_row, cloud, camera, part_ids, params.demonstrate.surface_samples,
                   np.random.default_rng(seed))  # fmt: skip


def in_box(points, grasps, g):
    """Points inside grasp g's box by a convex-hull test on its corners (independent of box_masks)."""
    return Delaunay(grasps.corners()[g]).find_simplex(points) >= 0


@pytest.mark.parametrize("category", ["mug", "knife", "water_bottle", "ball"])
def test_the_posed_meshes_lie_on_the_segmented_cloud(scenes, params, category):
    """The simulator's pose (inertial frame → object frame → support frame) puts the true surface on the cloud."""
    obj = observed(scenes, category, params)
    distance, _ = cKDTree(obj.surface).query(obj.points)
    assert np.median(distance) < 0.004  # Kinect-like noise at 0.5-0.8 m is a few millimetres
    assert obj.up @ [0.0, 0.0, 1.0] > 0.99 or abs(obj.up[2]) < 0.1  # upright or on its side


def test_handle_grasps_on_a_mug_hold_the_handle(scenes, params):
    """Boxes placed for HandleGrasp contain the handle's ground-truth part id in the rendered image."""
    obj = observed(scenes, "mug", params)
    row, obj_row, cloud, _, part_ids = scenes["mug"]
    handle_id = next(p["part_id"] for p in obj_row["parts"] if p["name"] == "handle")
    ids = part_ids[cloud["pixels"][:, 1], cloud["pixels"][:, 0]]
    grasps, intents, labels, flipped = demonstrate(
        obj, params.demonstrate, settings_from(params.grasp_planning), rng_for(1, "test", "mug")
    )
    handle = [g for g, intent in enumerate(intents) if intent == "HandleGrasp"]
    assert handle, "no handle grasp was placed on the mug"
    for g in handle:
        held = ids[in_box(cloud["points"], grasps, g)]
        assert (held == handle_id).mean() >= 0.5
    truth = labels["HandleGrasp"] ^ flipped["HandleGrasp"]
    assert truth[handle].mean() >= 0.5  # most handle placements pass the rule despite the person's jitter


def test_hand_over_grasps_leave_the_configured_share_free(scenes, params):
    rules = params.demonstrate.rules
    for category in ("mug", "water_bottle", "knife"):
        obj = observed(scenes, category, params)
        grasps, _, labels, flipped = demonstrate(
            obj, params.demonstrate, settings_from(params.grasp_planning), rng_for(2, "test", category)
        )
        truth = labels["HandOver"] ^ flipped["HandOver"]
        for g in np.nonzero(truth)[0]:
            assert 1.0 - in_box(obj.points, grasps, g).mean() >= rules.handover_free


def test_tool_grasps_sit_in_the_far_half_of_the_knife_handle(scenes, params):
    """In the catalogue's frame the knife handle runs along +x away from the blade: Tool grasps are beyond its middle."""
    obj = observed(scenes, "knife", params)
    row, obj_row, cloud, camera, _ = scenes["knife"]
    meshes = build_parts(obj_row["template"], json.loads(obj_row["shape_json"]))
    pose = object_pose_in_support(row, camera, list(meshes.values()))
    handle = meshes["handle"].bounds
    middle = 0.5 * (handle[0, 0] + handle[1, 0])
    grasps, intents, labels, flipped = demonstrate(
        obj, params.demonstrate, settings_from(params.grasp_planning), rng_for(3, "test", "knife")
    )
    tool = np.nonzero(labels["Tool"] ^ flipped["Tool"])[0]
    assert len(tool)
    centres = transform_points(np.linalg.inv(pose), grasps.centre[tool])
    assert (centres[:, 0] > middle).all()


def test_tasks_offered_follow_the_catalogue(scenes, params):
    min_points = params.demonstrate.rules.min_box_points
    assert "Tool" in applicable_tasks(observed(scenes, "knife", params), min_points)
    ball = applicable_tasks(observed(scenes, "ball", params), min_points)
    assert "HandleGrasp" not in ball and "Tool" not in ball and "Squeeze" in ball
    obj = observed(scenes, "ball", params)
    _, _, labels, flipped = demonstrate(
        obj, params.demonstrate, settings_from(params.grasp_planning), rng_for(4, "test", "ball")
    )
    assert not (labels["HandleGrasp"] ^ flipped["HandleGrasp"]).any()  # a ball has no handle


def test_the_demonstrator_is_deterministic_given_its_generator(scenes, params):
    obj = observed(scenes, "water_bottle", params)
    first = demonstrate(obj, params.demonstrate, settings_from(params.grasp_planning), rng_for(5, "test"))
    second = demonstrate(obj, params.demonstrate, settings_from(params.grasp_planning), rng_for(5, "test"))
    np.testing.assert_array_equal(first[0].centre, second[0].centre)
    assert first[1] == second[1]
    assert all((first[2][t] == second[2][t]).all() for t in first[2])
