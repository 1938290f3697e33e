"""Task and gripper constraints of the holistic transfer (thesis eq. 52–58) against integrals and hand-worked values."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.spatial.transform import Rotation

from holigrasp.grasping.axis_demonstrator import intended_position
from holigrasp.grasping.grasps import Grasps
from holigrasp.grasping.transfer import (
    TASK_SIGMA,
    MainAxisError,
    SurfaceDensity,
    TaskConstraint,
    choose,
    extent_along,
    grasp_frames,
    gripper_constraint,
    log_vmf_normaliser,
    main_axis,
    relative_position,
    sample_vmf,
)

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("kappa", [1.0, 10.0, 200.0])
def test_the_vmf_normaliser_makes_the_density_integrate_to_one_on_the_sphere(kappa):
    """∫_{S²} C(κ) exp(κ μ·n) dn = 2π C(κ) ∫_0^π exp(κ cos θ) sin θ dθ."""
    c = np.exp(log_vmf_normaliser(kappa))
    integral, _ = quad(lambda t: 2 * np.pi * c * np.exp(kappa * np.cos(t)) * np.sin(t), 0.0, np.pi, points=[0.05])
    assert integral == pytest.approx(1.0, rel=1e-6)


def test_vmf_samples_concentrate_as_kappa_says():
    """E[μ·n] = coth κ − 1/κ for the S² von Mises–Fisher distribution."""
    rng = np.random.default_rng(0)
    mu = np.tile([0.0, 0.6, 0.8], (200_000, 1))
    for kappa in (2.0, 20.0):
        n = sample_vmf(mu, kappa, rng)
        np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
        assert (n @ mu[0]).mean() == pytest.approx(1 / np.tanh(kappa) - 1 / kappa, abs=3e-3)


def test_the_surface_density_integrates_to_one_over_space_and_sphere():
    """Importance sampling: x from a broad Gaussian around the cloud, n uniform on S²."""
    rng = np.random.default_rng(1)
    points = rng.uniform(-0.02, 0.02, (40, 3))
    normals = rng.normal(size=(40, 3))
    q = SurfaceDensity(points, normals / np.linalg.norm(normals, axis=1, keepdims=True), sigma=0.01, kappa=5.0)
    count, spread = 400_000, 0.03
    x = rng.normal(0.0, spread, (count, 3))
    n = rng.normal(size=(count, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    proposal = np.exp(-0.5 * (x**2).sum(1) / spread**2) / (2 * np.pi * spread**2) ** 1.5 / (4 * np.pi)
    estimate = float(np.mean(np.exp(q.log_density(x, n)) / proposal))
    assert estimate == pytest.approx(1.0, rel=0.03)


def test_the_cross_correlation_peaks_at_the_true_pose():
    """The "object" is the prototype's own cloud moved by a known rigid motion."""
    rng = np.random.default_rng(2)
    theta = rng.uniform(0, np.pi, 300)  # half a cylinder: no rotational symmetry to make the peak ambiguous
    points = np.stack([rng.uniform(-0.015, 0.015, 300), 0.02 * np.cos(theta), 0.02 * np.sin(theta)], 1)
    normals = np.stack([np.zeros(300), np.cos(theta), np.sin(theta)], 1)
    prototype = SurfaceDensity(points, normals, sigma=0.004, kappa=10.0)
    truth = np.eye(4)
    truth[:3, :3] = Rotation.from_rotvec([0.4, -0.2, 1.0]).as_matrix()
    truth[:3, 3] = [0.3, -0.1, 0.05]
    moved = SurfaceDensity(points @ truth[:3, :3].T + truth[:3, 3], normals @ truth[:3, :3].T, 0.004, 10.0)
    samples = moved.sample(4000, rng)
    poses = []
    for angle in (0.0, 0.3, -0.3):
        for shift in (0.0, 0.01, -0.01):
            delta = np.eye(4)
            delta[:3, :3] = Rotation.from_rotvec([angle, 0.0, 0.0]).as_matrix()  # about the cylinder's own axis (x)
            delta[:3, 3] = [0.0, shift, 0.0]
            poses.append(truth @ delta)
    scores = gripper_constraint(prototype, np.array(poses), samples)
    assert int(np.argmax(scores)) == 0 and scores[0] > 1.05 * np.sort(scores)[-2]


def test_the_task_constraint_matches_eq_52_and_53_by_hand():
    """Demonstrations at 20 % and 80 % of main axes 20 cm and 10 cm long, grasps covering 2 cm of each."""
    f = TaskConstraint.from_demonstrations([0.2, 0.8], [0.2, 0.1], [0.02, 0.02])
    np.testing.assert_allclose(f.weights, [2 / 3, 1 / 3])  # π ∝ l / l_g = 10, 5
    assert TASK_SIGMA == pytest.approx(0.0510204, rel=1e-5)  # 95 % within ±0.1: 0.1 / 1.96
    gauss = lambda d: np.exp(-0.5 * (d / TASK_SIGMA) ** 2) / (TASK_SIGMA * np.sqrt(2 * np.pi))  # noqa: E731
    assert f(0.2) == pytest.approx(2 / 3 * gauss(0.0) + 1 / 3 * gauss(0.6))
    assert f(0.5) == pytest.approx(2 / 3 * gauss(0.3) + 1 / 3 * gauss(0.3))
    assert f.mode() == pytest.approx(0.2, abs=1e-3)
    total, _ = quad(f, -1.0, 2.0, points=[0.2, 0.8])
    assert total == pytest.approx(1.0, rel=1e-6)


def test_a_sphere_has_no_main_axis_and_a_bottle_has_one():
    rng = np.random.default_rng(3)
    sphere = rng.normal(size=(2000, 3))
    sphere /= np.linalg.norm(sphere, axis=1, keepdims=True)
    with pytest.raises(MainAxisError, match="no clear main axis"):
        main_axis(0.05 * sphere, min_ratio=1.1)
    theta, z = rng.uniform(0, 2 * np.pi, 2000), rng.uniform(0, 0.2, 2000)
    bottle = np.stack([0.03 * np.cos(theta), 0.03 * np.sin(theta), z], 1)
    axis, lo, hi = main_axis(bottle, min_ratio=1.2)
    np.testing.assert_allclose(axis, [0, 0, 1], atol=0.02)
    assert relative_position(bottle, np.array([[0.0, 0.0, 0.05]]), 1.2)[0] == pytest.approx(0.25, abs=0.01)


def test_a_boxs_extent_along_the_axis_is_the_side_lying_along_it():
    """Box (width 5, depth 3, height 2 cm): a side grasp has its height along the vertical, a top grasp its depth."""
    side = Grasps(np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]),
                  np.array([[0.05, 0.03, 0.02]]))  # fmt: skip
    top = Grasps(np.zeros((1, 3)), np.array([[0.0, 0.0, -1.0]]), np.array([[1.0, 0.0, 0.0]]),
                 np.array([[0.05, 0.03, 0.02]]))  # fmt: skip
    up = np.array([0.0, 0.0, 1.0])
    assert extent_along(side, up)[0] == pytest.approx(0.02)
    assert extent_along(top, up)[0] == pytest.approx(0.03)
    tilted = np.array([0.0, np.sin(0.3), np.cos(0.3)])  # the side grasp's height and width both project
    assert extent_along(side, tilted)[0] == pytest.approx(0.02 * np.cos(0.3) + 0.05 * np.sin(0.3))


def ring_prototype(radius: float, rng: np.random.Generator, count: int = 200) -> SurfaceDensity:
    """A half ring of the given radius about the frame's x axis, normals pointing out (a cylinder's side)."""
    theta = rng.uniform(0, np.pi, count)
    points = np.stack([rng.uniform(-0.01, 0.01, count), radius * np.cos(theta), radius * np.sin(theta)], 1)
    return SurfaceDensity(points, np.stack([np.zeros(count), np.cos(theta), np.sin(theta)], 1), 0.003, 10.0)


def test_choose_finds_the_prototype_and_pose_that_fit_and_pruning_only_skips_work():
    """The object is the 2 cm prototype's cloud at candidate 3's frame; a 4 cm prototype fits it worse."""
    rng = np.random.default_rng(4)
    prototypes = [ring_prototype(0.04, rng), ring_prototype(0.02, rng)]
    centres = np.stack([np.linspace(-0.2, 0.2, 8), np.zeros(8), np.zeros(8)], 1)
    candidates = Grasps(centres, np.tile([0.0, 0.0, 1.0], (8, 1)), np.tile([0.0, 1.0, 0.0], (8, 1)),
                        np.tile([0.05, 0.03, 0.02], (8, 1)))  # fmt: skip
    frames = grasp_frames(candidates)
    p = prototypes[1]
    obj = SurfaceDensity(p.points @ frames[3, :3, :3].T + frames[3, :3, 3], p.normals @ frames[3, :3, :3].T, 0.003,
                         10.0)  # fmt: skip
    samples = obj.sample(3000, rng)
    anywhere = choose(None, prototypes, frames, samples, prune=1e-3)
    assert (anywhere.prototype, anywhere.candidate, anywhere.evaluated) == (1, 3, 16)
    task = TaskConstraint(np.array([0.45]), np.array([1.0]))  # candidate positions 0, 1/7, ..., 1: peak near 3
    values = task(np.linspace(0.0, 1.0, 8))
    pruned = choose(values, prototypes, frames, samples, prune=0.05)
    assert (pruned.prototype, pruned.candidate) == (1, 3)
    assert pruned.evaluated == 2 * int((values >= 0.05 * values.max()).sum()) < 16
    full = choose(values, prototypes, frames, samples, prune=0.0)
    assert (full.prototype, full.candidate, full.score) == (pruned.prototype, pruned.candidate, pruned.score)


def test_the_persons_rule_reproduces_table_0_44_at_the_catalogue_heights():
    """All twelve values of the thesis's table (held-out ones in parentheses included), within 6 points."""
    heights = {"potato": ("box", 0.163), "salt cuboid": ("box", 0.089), "salt cylinder": ("cylinder", 0.093),
               "cleaning": ("cylinder", 0.276)}  # fmt: skip
    thesis = {"potato": (0.21, 0.80, 0.51), "salt cuboid": (0.28, 0.69, 0.45), "salt cylinder": (0.29, 0.66, 0.46),
              "cleaning": (0.20, 0.64, 0.44)}  # fmt: skip
    for name, (family, height) in heights.items():
        for task, value in zip(("store", "pour", "shake"), thesis[name], strict=True):
            assert intended_position(task, family, height) == pytest.approx(value, abs=0.06), (name, task)
    with pytest.raises(ValueError, match="not one of store, pour, shake"):
        intended_position("stir", "box", 0.1)
