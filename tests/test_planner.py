"""Grasp synthesis on analytic shapes, eq. 51 against scikit-learn's KernelDensity, and the planner's errors."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.neighbors import KernelDensity, NearestNeighbors

from holigrasp.features.stack import Cloud
from holigrasp.grasping.feasibility import hand_poses, raised, reachable
from holigrasp.grasping.grasps import Grasps
from holigrasp.grasping.planner import Observation, PlanningError, TaskModel, candidates, plan_grasps, rank
from holigrasp.grasping.synthesis import SynthesisError, SynthesisSettings, synthesize

pytestmark = pytest.mark.unit
SETTINGS = SynthesisSettings(grasps=300, slice_m=0.003, width_margin_m=0.005, max_width_m=0.08, depth_m=(0.03, 0.05),
                             height_m=(0.015, 0.035), max_approach_z=0.3, min_box_points=20, max_rounds=4,
                             slice_points=1500, table_clearance_m=0.003, pregrasp_m=0.1)  # fmt: skip
CAMERA = np.array([0.6, 0.0, 0.4])


def cylinder(radius=0.03, height=0.12, n=8000, seed=0):
    rng = np.random.default_rng(seed)
    theta, z = rng.uniform(0, 2 * np.pi, n), rng.uniform(0, height, n)
    points = np.stack([radius * np.cos(theta), radius * np.sin(theta), z], axis=1)
    normals = np.stack([np.cos(theta), np.sin(theta), np.zeros(n)], axis=1)
    return points, normals


def test_slices_of_a_cylinder_give_its_diameter():
    """Every plane through a (full) cylinder's surface cuts it in a section whose smaller spread is the diameter."""
    points, _ = cylinder()
    grasps = synthesize(points, CAMERA, SETTINGS, np.random.default_rng(1))
    assert len(grasps) >= 100  # of 300: the mirrored back (for the reach check) rules some out
    width = grasps.box[:, 0] - 2 * SETTINGS.width_margin_m
    assert np.median(width) == pytest.approx(0.06, rel=0.08)  # chords near the rim make a few narrower
    assert (grasps.approach[:, 2] <= SETTINGS.max_approach_z + 1e-9).all()
    np.testing.assert_allclose((grasps.approach * grasps.closing).sum(1), 0.0, atol=1e-9)
    assert (grasps.corners()[:, :, 2].min(1) >= SETTINGS.table_clearance_m - 1e-9).all()
    assert reachable(points, grasps, SETTINGS.pregrasp_m).all()


def test_synthesis_is_reproducible_and_refuses_a_tiny_cloud():
    points, _ = cylinder()
    a = synthesize(points, CAMERA, SETTINGS, np.random.default_rng(3))
    b = synthesize(points, CAMERA, SETTINGS, np.random.default_rng(3))
    np.testing.assert_array_equal(a.centre, b.centre)
    with pytest.raises(SynthesisError, match="the cloud has 12 points; synthesis needs at least 20"):
        synthesize(points[:12], CAMERA, SETTINGS, np.random.default_rng(0))
    wide = SynthesisSettings(**{**SETTINGS.__dict__, "max_width_m": 0.02})
    with pytest.raises(SynthesisError, match="narrower than 0.02 m"):
        synthesize(points, CAMERA, wide, np.random.default_rng(0))


def test_the_hand_sits_on_the_box_and_stays_clear_of_the_table():
    """A top grasp: the fingertips on the box's bottom face; raised boxes keep their lowest corner 3 mm up."""
    grasp = Grasps(np.array([[0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, -1.0]]), np.array([[0.0, 1.0, 0.0]]),
                   np.array([[0.05, 0.04, 0.02]]))  # fmt: skip
    up = raised(grasp, 0.003)
    assert up.corners()[0, :, 2].min() == pytest.approx(0.003)
    tcp = hand_poses(up)[0]
    np.testing.assert_allclose(tcp[:3, 3] + 0.0268 * tcp[:3, 2], [0.0, 0.0, 0.003], atol=1e-9)  # the fingertips


def toy_model(seed=0, n=120, d=3, k=3):
    """A model whose 'compatible' demonstrations form a cluster around +1 in the projected space."""
    rng = np.random.default_rng(seed)
    y = (rng.random(n) < 0.5).astype(int)
    X = rng.normal(size=(n, 5)) + y[:, None] * 1.0
    components = rng.normal(size=(d, 5))
    return TaskModel.from_training("PickUp", {"g": [f"c{i}" for i in range(5)]}, X, y, components, k), X, y


def test_eq_51_equals_kernel_density_on_the_same_neighbours():
    """With the space scaled by the bandwidth, eq. 51 is sklearn's Gaussian KDE of bandwidth 1 on the k nearest."""
    model, _, _ = toy_model()
    positive = model.train_z[model.train_y == 1]
    queries = np.random.default_rng(9).normal(size=(25, 3))
    ours = model.log_density(queries)
    index = NearestNeighbors(n_neighbors=model.k).fit(positive).kneighbors(queries, return_distance=False)
    for i, (q, rows) in enumerate(zip(queries, index, strict=True)):
        kde = KernelDensity(kernel="gaussian", bandwidth=1.0).fit(positive[rows] / model.bandwidth)
        # the density of z is the density of z / sigma divided by prod(sigma)
        expected = kde.score_samples((q / model.bandwidth)[None])[0] - np.log(model.bandwidth).sum()
        assert ours[i] == pytest.approx(expected, abs=1e-10)


def test_scott_bandwidth_and_the_knn_verdict():
    model, _, _ = toy_model()
    positive = model.train_z[model.train_y == 1]
    np.testing.assert_allclose(model.bandwidth, positive.std(0) * len(positive) ** (-1 / 7))
    verdict = model.compatible(model.train_z)
    assert (verdict == model.train_y.astype(bool)).mean() > 0.7


def test_a_model_without_enough_compatible_demonstrations_is_refused():
    rng = np.random.default_rng(0)
    with pytest.raises(PlanningError, match="task Tool: 2 compatible demonstrations, eq. 51 needs k = 3"):
        TaskModel.from_training("Tool", {"g": ["a", "b"]}, rng.normal(size=(10, 2)), np.r_[1, 1, [0] * 8],
                                np.eye(2), 3)  # fmt: skip


def test_planning_on_a_cloud_too_small_names_the_task(tmp_path):
    model, _, _ = toy_model()
    points, normals = cylinder(n=10)
    observation = Observation(Cloud(points, normals, np.zeros((10, 2), dtype=int)), np.zeros((4, 4, 3), np.uint8),
                              {}, {}, CAMERA)  # fmt: skip
    with pytest.raises(PlanningError, match="task PickUp: the cloud has 10 points"):
        plan_grasps(observation, model, None, np.zeros((2, 36)), SETTINGS, np.random.default_rng(0))
    path = tmp_path / "model.npz"
    with open(path, "wb") as stream:
        model.save(stream)
    again = TaskModel.load(path)
    np.testing.assert_array_equal(again.train_z, model.train_z)
    assert again.groups == model.groups and again.k == model.k


def test_candidates_keep_the_clearance_of_the_margin():
    """With a margin every kept grasp passes the grown reach check, and the margin only ever removes grasps."""
    points, normals = cylinder()
    observation = Observation(Cloud(points, normals, np.zeros((len(points), 2), dtype=int)),
                              np.zeros((4, 4, 3), np.uint8), {}, {}, CAMERA)  # fmt: skip
    plain = candidates(observation, SETTINGS, 0.0, np.random.default_rng(4))
    clear = candidates(observation, SETTINGS, 0.005, np.random.default_rng(4))
    np.testing.assert_array_equal(plain.centre, synthesize(points, CAMERA, SETTINGS, np.random.default_rng(4)).centre)
    assert 0 < len(clear) < len(plain)
    assert np.isin(clear.centre[:, 0], plain.centre[:, 0]).all()
    whole = np.vstack([points, points])  # the cylinder is whole: mirroring adds nothing the margin could meet
    assert reachable(whole, clear, SETTINGS.pregrasp_m, margin_m=0.005).all()


def test_a_filter_that_keeps_nothing_falls_back_to_the_whole_ranking():
    """Queries far from every compatible demonstration: the plan ranks all grasps by eq. 51 and says so."""
    model, _, _ = toy_model()
    grasps = Grasps(np.zeros((4, 3)), np.tile([0.0, 0.0, -1.0], (4, 1)), np.tile([0.0, 1.0, 0.0], (4, 1)),
                    np.tile([0.05, 0.04, 0.02], (4, 1)))  # fmt: skip
    negatives = model.train_z[model.train_y == 0]
    far = negatives[~model.compatible(negatives)][:4]  # on incompatible demonstrations the kNN calls incompatible
    assert len(far) == 4
    vectors = far @ np.linalg.pinv(model.components).T * model.scale + model.mean  # project back: z = far
    np.testing.assert_allclose(model.project(vectors), far, atol=1e-9)
    plan = rank(model, grasps, vectors)
    assert not plan.compatible.any() and plan.fallback
    np.testing.assert_array_equal(plan.order, plan.unfiltered)
    assert sorted(plan.by_odds) == [0, 1, 2, 3]


def test_the_compiled_reach_check_counts_the_swept_points_as_numpy_does():
    """Against the swept volumes' point count written out with NumPy around a cylinder (lifted 1 m: no table)."""
    from holigrasp.grasping.feasibility import _swept_boxes

    points, _ = cylinder(n=4000, seed=5)
    rng = np.random.default_rng(6)
    approach = rng.normal(size=(200, 3))
    approach[:, 2] = -np.abs(approach[:, 2])
    approach /= np.linalg.norm(approach, axis=1, keepdims=True)
    closing = np.cross(approach, rng.normal(size=(200, 3)))
    closing /= np.linalg.norm(closing, axis=1, keepdims=True)
    grasps = Grasps(rng.uniform([-0.05, -0.05, 0.02], [0.05, 0.05, 0.12], (200, 3)), approach, closing,
                    np.tile([0.07, 0.04, 0.02], (200, 1)))  # fmt: skip
    for margin in (0.0, 0.005):
        poses, boxes = hand_poses(grasps), _swept_boxes(0.1, margin)
        local = np.einsum("nj,gjk->gnk", points, poses[:, :3, :3]) - np.einsum("gj,gjk->gk", poses[:, :3, 3],
                                                                                 poses[:, :3, :3])[:, None]  # fmt: skip
        hits = sum(((local >= lo) & (local <= hi)).all(-1).sum(1) for lo, hi in boxes)
        lifted = Grasps(grasps.centre + [0.0, 0.0, 1.0], grasps.approach, grasps.closing, grasps.box)
        got = reachable(points + [0.0, 0.0, 1.0], lifted, 0.1, margin_m=margin)
        np.testing.assert_array_equal(got, hits < 3)
        assert 0 < got.sum() < len(got)
