"""Eq. 45–46 against a Monte-Carlo integral and a direct sum, their invariances, and the two clustering routes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from sklearn.metrics import adjusted_mutual_info_score

from holigrasp.grasping.prototypes import (
    CgplvmSettings,
    DensityGrid,
    cgplvm_route,
    detry_route,
    dissimilarity_kernel,
    kde_inner_product,
    nearest_to_centres,
    pose_set,
    similarity,
    similarity_matrix,
)

pytestmark = pytest.mark.unit
SIGMA = 0.005
GRID = DensityGrid(half_extent=(0.03, 0.05, 0.035), spacing=0.004, sigma=SIGMA)


def box_faces(rng, size=(0.03, 0.05, 0.04), n=120):
    """Points on two opposite faces of a box (what a parallel gripper's box holds of a block)."""
    half = np.array(size) / 2
    p = rng.uniform(-1, 1, (n, 3)) * half
    p[:, 1] = np.where(rng.random(n) < 0.5, -half[1], half[1])
    return p + rng.normal(0, 0.001, p.shape)


def cylinder_side(rng, radius=0.02, height=0.04, n=120):
    """Points on a cylinder whose axis is the gripper's x (across the fingers)."""
    theta = rng.uniform(0, 2 * np.pi, n)
    return np.stack([rng.uniform(-height / 2, height / 2, n), radius * np.cos(theta), radius * np.sin(theta)], 1)


def test_the_closed_form_is_the_integral_of_the_product_of_the_two_densities():
    """E_{x ~ φ_P}[φ_Q(x)] = ∫ φ_P φ_Q, estimated by drawing from the mixture φ_P."""
    rng = np.random.default_rng(0)
    P, Q = box_faces(rng, n=60), box_faces(rng, n=50) + [0.003, 0.002, 0.0]
    draws = P[rng.integers(0, len(P), 400_000)] + rng.normal(0, SIGMA, (400_000, 3))
    diff = draws[:, None, :] - Q[None]
    phi_q = np.exp(-(diff**2).sum(2) / (2 * SIGMA**2)).mean(1) / (2 * np.pi * SIGMA**2) ** 1.5
    assert kde_inner_product(P, Q, SIGMA) == pytest.approx(phi_q.mean(), rel=0.01)


def test_the_cut_off_leaves_out_nothing_that_matters():
    rng = np.random.default_rng(1)
    P, Q = box_faces(rng), cylinder_side(rng)
    d2 = ((P[:, None] - Q[None]) ** 2).sum(2)
    direct = np.exp(-d2 / (4 * SIGMA**2)).sum() / (len(P) * len(Q) * (4 * np.pi * SIGMA**2) ** 1.5)
    assert kde_inner_product(P, Q, SIGMA) == pytest.approx(direct, rel=1e-6)  # each dropped term < exp(-18)


def test_similarity_is_one_with_itself_and_unchanged_by_a_shared_rigid_motion():
    rng = np.random.default_rng(2)
    P, Q = box_faces(rng), cylinder_side(rng)
    assert similarity(P, P, SIGMA) == pytest.approx(1.0)
    motion = Rotation.from_rotvec([0.3, -1.1, 0.7]).as_matrix()
    shift = np.array([0.2, -0.1, 0.05])
    assert similarity(P @ motion.T + shift, Q @ motion.T + shift, SIGMA) == pytest.approx(similarity(P, Q, SIGMA))
    assert 0.0 < similarity(P, Q, SIGMA) < similarity(P, box_faces(rng), SIGMA) < 1.0


def test_the_grid_evaluation_matches_the_closed_form_and_eq_46_takes_the_best_pose():
    rng = np.random.default_rng(3)
    clouds = [box_faces(rng), cylinder_side(rng), box_faces(rng, size=(0.03, 0.04, 0.04))]
    S = similarity_matrix(clouds, GRID, [(np.eye(3), np.zeros(3))])
    for i in range(3):
        for j in range(3):
            assert S[i, j] == pytest.approx(similarity(clouds[i], clouds[j], SIGMA), abs=0.02)
    turned = clouds[0] @ Rotation.from_rotvec([0, 0, np.pi / 2]).as_matrix().T  # the block turned 90° about z
    plain = similarity_matrix([clouds[0], turned], GRID, [(np.eye(3), np.zeros(3))])[0, 1]
    searched = similarity_matrix([clouds[0], turned], GRID, pose_set(4, [0.0]))[0, 1]
    assert plain < 0.6 and searched > 0.95


@pytest.mark.slow
def test_both_routes_separate_blocks_from_cylinders():
    rng = np.random.default_rng(4)
    clouds = [box_faces(rng, size=(0.03, rng.uniform(0.04, 0.06), 0.04)) for _ in range(20)]
    clouds += [cylinder_side(rng, radius=rng.uniform(0.015, 0.025)) for _ in range(20)]
    truth = np.repeat([0, 1], 20)
    K = dissimilarity_kernel(similarity_matrix(clouds, GRID, pose_set(4, [-0.005, 0.0, 0.005])), 2.0, 0.1)
    labels, _, prototypes = detry_route(K, 2, 10, seed=0)
    assert adjusted_mutual_info_score(truth, labels) > 0.9 and sorted(truth[prototypes]) == [0, 1]
    labels, _, prototypes = cgplvm_route(K, 2, CgplvmSettings(dims=10, inducing_per_cluster=3, beta=1.0,
                                                             n_restarts=1, max_iter=200), seed=0)  # fmt: skip
    assert adjusted_mutual_info_score(truth, labels) > 0.9 and sorted(truth[prototypes]) == [0, 1]


def test_a_member_equally_far_from_its_centre_as_another_loses_to_the_earlier_whatever_the_last_bits():
    """A two-member cluster's mean is equidistant from both: 1e-15 of noise either way must not change the pick."""
    labels = np.array([0, 1, 1, 0, 0])
    far = np.array([[0.0, 0.0], [0.3, 0.5], [0.9, 0.1], [5.0, 5.0], [4.0, 4.0]])
    for nudge in (-1e-15, 0.0, 1e-15):
        points = far.copy()
        points[1, 0] += nudge
        picks = nearest_to_centres(points, labels)
        assert picks.tolist() == [4, 1]  # cluster 0: [4, 4] is nearest its mean [3, 3]; cluster 1: a tie, the earlier
    assert nearest_to_centres(far, labels, centres=np.array([[0.0, 0.0], [0.9, 0.12]])).tolist() == [0, 2]
