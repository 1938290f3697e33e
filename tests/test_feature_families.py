"""Feature families against independent computations on images and descriptors built for the test."""

from __future__ import annotations

import numpy as np
import open3d as o3d
import pytest
from scipy.special import logsumexp

from holigrasp.features.codebook import assign_words, fit_codebook
from holigrasp.features.colour import PALETTE, quantise_colours
from holigrasp.features.gradients import derivative_magnitude, gradient_features
from holigrasp.features.material import fisher_vector, grid_keypoints, local_colour_statistics
from holigrasp.features.stack import feature_groups, point_word_groups
from holigrasp.features.surface import fpfh, voxel_representatives
from holigrasp.params import load_params

from conftest import ROOT

pytestmark = pytest.mark.unit


def all_pixels(h, w):
    v, u = np.mgrid[0:h, 0:w]
    return np.stack([u.ravel(), v.ravel()], 1)


def test_gradient_magnitudes_of_polynomials():
    """I = a x has |∇I| = a and no higher derivatives; I = b x² has second derivative 2b."""
    x = np.tile(np.arange(64, dtype=float), (64, 1))
    ramp = 0.01 * x
    inner = (slice(16, 48), slice(16, 48))
    assert derivative_magnitude(ramp, 1, 1.0)[inner] == pytest.approx(0.01, rel=1e-3)  # truncated Gaussian kernels
    assert np.abs(derivative_magnitude(ramp, 2, 1.0)[inner]).max() < 1e-4  # sampled kernels: ~0.5% of |∇I|
    parabola = 1e-3 * (x - 32) ** 2
    assert derivative_magnitude(parabola, 2, 1.0)[inner] == pytest.approx(2e-3, rel=0.015)
    assert np.abs(derivative_magnitude(parabola, 3, 1.0)[inner]).max() < 1e-4  # < 5% of the 2nd derivative


def test_gradient_histograms_bin_every_point():
    rgb = np.zeros((40, 40, 3), np.uint8)
    rgb[:, 20:] = 255  # a vertical step edge
    pixels = all_pixels(40, 40)
    hists, bins = gradient_features(rgb, pixels, 11, 1.0, [0.25, 0.12, 0.08])
    assert bins.shape == (1600, 4)
    assert hists["intensity"][0] == pytest.approx(0.5) and hists["intensity"][10] == pytest.approx(0.5)
    for name, h in hists.items():
        assert h.sum() == pytest.approx(1.0), name
    assert hists["gradient1"][0] > 0.8  # flat away from the edge
    assert hists["gradient1"][10] > 0  # and saturated on it


def test_colour_quantisation_winner_takes_all():
    """Two uniform halves, red and blue, with sparse off-colour speckles: the speckles lose the vote."""
    rgb = np.zeros((40, 40, 3), np.uint8)
    rgb[:, :20] = PALETTE["red"]
    rgb[:, 20:] = PALETTE["blue"]
    rgb[5:40:9, 5:40:9] = PALETTE["yellow"]
    hist, stats, words = quantise_colours(rgb, all_pixels(40, 40), scale=200.0, sigma=0.0, min_size=50)
    names = list(PALETTE)
    assert hist[names.index("red")] == pytest.approx(0.5) and hist[names.index("blue")] == pytest.approx(0.5)
    assert stats[0] == pytest.approx(np.log(2))  # entropy of a 50/50 histogram
    assert set(words) == {names.index("red"), names.index("blue")}


def fisher_vector_loop(x, w, mu, var):
    """The Fisher vector written out term by term (Perronnin et al. 2010, eq. 16-17)."""
    t, (k, d) = len(x), mu.shape
    log_p = np.array(
        [
            [np.log(w[j]) - 0.5 * np.sum(np.log(2 * np.pi * var[j]) + (xi - mu[j]) ** 2 / var[j]) for j in range(k)]
            for xi in x
        ]
    )
    gamma = np.exp(log_p - logsumexp(log_p, axis=1, keepdims=True))
    g_mu = np.zeros((k, d))
    g_sig = np.zeros((k, d))
    for i in range(t):
        for j in range(k):
            z = (x[i] - mu[j]) / np.sqrt(var[j])
            g_mu[j] += gamma[i, j] * z
            g_sig[j] += gamma[i, j] * (z**2 - 1)
    g_mu /= t * np.sqrt(w)[:, None]
    g_sig /= t * np.sqrt(2 * w)[:, None]
    fv = np.concatenate([g_mu.ravel(), g_sig.ravel()])
    fv = np.sign(fv) * np.sqrt(np.abs(fv))
    return fv / np.linalg.norm(fv)


def test_fisher_vector_matches_the_written_out_formula():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(30, 4))
    w = np.array([0.2, 0.5, 0.3])
    mu = rng.normal(size=(3, 4))
    var = rng.uniform(0.5, 2.0, (3, 4))
    fv = fisher_vector(x, w, mu, var)
    np.testing.assert_allclose(fv, fisher_vector_loop(x, w, mu, var), atol=1e-12)
    assert np.linalg.norm(fv) == pytest.approx(1.0)
    assert not fisher_vector(np.zeros((0, 4)), w, mu, var).any()


def test_local_colour_statistics_match_each_cell_sliced_out_of_the_edge_padded_image():
    rng = np.random.default_rng(3)
    rgb = rng.integers(0, 256, (23, 31, 3)).astype(np.uint8)
    mask = rng.random((23, 31)) < 0.6
    step, size = 3, 12.0
    side = 3
    padded = np.pad(rgb / 255.0, ((2 * side, 2 * side), (2 * side, 2 * side), (0, 0)), mode="edge")
    rows, cols = grid_keypoints(mask, step)
    expected = []
    for r, c in zip(rows, cols, strict=True):
        cells = []
        for a in range(4):
            for b in range(4):  # rows r - 2s + a s ... r - s + a s - 1 of the image, shifted by the padding 2s
                block = padded[r + a * side : r + (a + 1) * side, c + b * side : c + (b + 1) * side].reshape(-1, 3)
                cells.append(np.concatenate([block.mean(0), block.std(0)]))
        expected.append(np.concatenate(cells))
    got = local_colour_statistics(rgb, mask, step, size)
    assert got.shape == (mask[::step, ::step].sum(), 96)
    np.testing.assert_allclose(got, np.array(expected), atol=1e-6)


def test_local_colour_statistics_of_one_colour_are_that_colour_without_spread():
    rgb = np.zeros((40, 40, 3), np.uint8)
    rgb[:] = (200, 100, 50)
    stats = local_colour_statistics(rgb, np.ones((40, 40), bool), 6, 12.0).reshape(-1, 16, 6)
    np.testing.assert_allclose(stats[..., :3], np.broadcast_to([200 / 255, 100 / 255, 50 / 255], stats[..., :3].shape),
                               atol=1e-6)  # fmt: skip
    np.testing.assert_allclose(stats[..., 3:], 0.0, atol=1e-3)  # float32 of sqrt(E[x^2] - E[x]^2) at rounding
    assert local_colour_statistics(rgb, np.zeros((40, 40), bool), 6, 12.0).shape == (0, 96)


def test_codebook_recovers_separated_clusters():
    rng = np.random.default_rng(1)
    centres = np.array([[0.0, 0.0], [5.0, 5.0], [-5.0, 5.0]])
    data = np.vstack([c + rng.normal(0, 0.1, (100, 2)) for c in centres])
    book = fit_codebook(data, 3, seed=0)
    matched = np.array([np.min(np.linalg.norm(book - c, axis=1)) for c in centres])
    assert matched.max() < 0.05
    words = assign_words(data, book)
    assert len(set(words[:100])) == 1 and len(set(words)) == 3
    with pytest.raises(ValueError, match="needs at least 3 descriptors"):
        fit_codebook(data[:2], 3, seed=0)


def test_default_stacked_vector_has_234_columns():
    params = load_params(ROOT / "params.yaml").features
    groups = feature_groups(params)
    assert sum(len(c) for c in groups.values()) == 234
    assert set(point_word_groups(params)) <= set(groups)
    assert [g for g in groups if g.startswith("fpfh")] == ["fpfh_1cm", "fpfh_3cm", "fpfh_5cm"]


def corner_cloud(spacing: float = 0.001) -> tuple[np.ndarray, np.ndarray]:
    """A 12 × 12 cm floor (z = 0, normal +z) meeting a 6 cm wall at x = 0.2 m (normal −x), points ``spacing`` apart."""
    g = np.arange(0.0, 0.12, spacing)
    x, y = np.meshgrid(0.08 + g, 0.04 + g, indexing="ij")
    floor = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    y, z = np.meshgrid(0.04 + g, spacing + np.arange(0.0, 0.06, spacing), indexing="ij")
    wall = np.stack([np.full(y.size, 0.2), y.ravel(), z.ravel()], 1)
    normals = np.vstack([np.tile([0.0, 0.0, 1.0], (len(floor), 1)), np.tile([-1.0, 0.0, 0.0], (len(wall), 1))])
    return np.vstack([floor, wall]), normals


def test_fpfh_sees_as_far_as_its_radius():
    """On a plane every pair has α = φ = θ = 0, so FPFH's three 11-bin blocks each hold one bin (5, 16, 27).
    A floor point 3 cm from a wall is flat at 1 cm (the FPFH reaches 2r through its neighbours) and
    sees the wall at 3 and 5 cm, more at 5. The dense cloud's 100 nearest points lie within 6 mm,
    so the bare open3d call with max_nn = 100 read it as flat at every radius."""
    points, normals = corner_cloud()
    i = int(np.argmin(((points - [0.17, 0.10, 0.0]) ** 2).sum(1)))
    flat = np.zeros(33, dtype=bool)
    flat[[5, 16, 27]] = True
    off_plane = {r: float(fpfh(points, normals, r, 100, 0.25)[i, ~flat].sum()) for r in (0.01, 0.03, 0.05)}
    assert off_plane[0.01] == 0.0
    assert 0.0 < off_plane[0.03] < off_plane[0.05]
    far = int(np.argmin(((points - [0.09, 0.10, 0.0]) ** 2).sum(1)))  # 11 cm from the wall
    assert fpfh(points, normals, 0.05, 100, 0.25)[far, ~flat].sum() == 0.0


def test_voxel_representatives_against_a_loop_over_points():
    rng = np.random.default_rng(3)
    points = rng.uniform(0.0, 0.05, (400, 3))
    voxel = 0.01
    cells = [tuple(c) for c in np.floor((points - points.min(0)) / voxel).astype(int)]
    members = {}
    for i, c in enumerate(cells):
        members.setdefault(c, []).append(i)
    order = sorted(members)  # the grid index in C order is the cells' lexicographic order
    expected = []
    for c in order:
        idx = members[c]
        centroid = points[idx].mean(0)
        expected.append(idx[int(np.argmin([((points[i] - centroid) ** 2).sum() for i in idx]))])
    representatives, voxel_of_point = voxel_representatives(points, voxel)
    assert representatives.tolist() == expected
    assert voxel_of_point.tolist() == [order.index(c) for c in cells]


def test_fpfh_with_one_point_per_voxel_is_open3d_on_the_whole_cloud():
    """A voxel far below the points' spacing keeps every point: the result is open3d's own FPFH."""
    rng = np.random.default_rng(4)
    normals = rng.normal(size=(2000, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    points = 0.05 * normals
    assert len(voxel_representatives(points, 1e-6)[0]) == len(points)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud.normals = o3d.utility.Vector3dVector(normals)
    param = o3d.geometry.KDTreeSearchParamHybrid(radius=0.01, max_nn=100)
    peer = np.asarray(o3d.pipelines.registration.compute_fpfh_feature(cloud, param).data).T
    np.testing.assert_allclose(fpfh(points, normals, 0.01, 100, 1e-4), peer, rtol=1e-5, atol=1e-4)


def test_fpfh_of_no_points_is_empty():
    assert fpfh(np.empty((0, 3)), np.empty((0, 3)), 0.01, 100, 0.25).shape == (0, 33)
