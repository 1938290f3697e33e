"""Task and gripper constraints of the holistic transfer (thesis eq. 52–58) against integrals and hand-worked values."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.spatial.transform import Rotation

from holigrasp.grasping.transfer import (
    TASK_SIGMA,
    MainAxisError,
    SurfaceDensity,
    TaskConstraint,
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
        main_axis(0.05 * sphere, min_ratio=1.2)
    theta, z = rng.uniform(0, 2 * np.pi, 2000), rng.uniform(0, 0.2, 2000)
    bottle = np.stack([0.03 * np.cos(theta), 0.03 * np.sin(theta), z], 1)
    axis, lo, hi = main_axis(bottle, min_ratio=1.2)
    np.testing.assert_allclose(axis, [0, 0, 1], atol=0.02)
    assert relative_position(bottle, np.array([[0.0, 0.0, 0.05]]), 1.2)[0] == pytest.approx(0.25, abs=0.01)
