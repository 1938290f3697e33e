"""Gaussian KL, feature importance and eq. 44 painting against analytic and Monte Carlo answers."""

from __future__ import annotations

import numpy as np
import pytest

from holigrasp.similarity.gaussian import (
    Gaussian,
    fit_gaussian,
    gaussian_kl,
    kl_matrix,
    monte_carlo_kl,
    nearest_neighbours,
)
from holigrasp.similarity.importance import column_magnitudes, group_importance, kl_to_uniform, mean_importance
from holigrasp.similarity.painting import point_scores, point_weights, red_blue

pytestmark = pytest.mark.unit


def random_gaussian(rng, dim):
    B = rng.normal(size=(dim, dim))
    return Gaussian(rng.normal(size=dim), B @ B.T / dim + 0.5 * np.eye(dim), 0.0)


@pytest.mark.parametrize("seed", range(3))
def test_closed_form_kl_matches_monte_carlo(seed):
    rng = np.random.default_rng(seed)
    p, q = random_gaussian(rng, 4), random_gaussian(rng, 4)
    exact = gaussian_kl(p, q)
    estimate = monte_carlo_kl(p, q, 400_000, seed)
    assert exact > 0
    assert estimate == pytest.approx(exact, rel=0.02, abs=0.01)


def test_kl_of_univariate_gaussians_is_the_textbook_formula():
    p = Gaussian(np.array([1.0]), np.array([[4.0]]), 0.0)
    q = Gaussian(np.array([-0.5]), np.array([[0.25]]), 0.0)
    s0, s1, m0, m1 = 2.0, 0.5, 1.0, -0.5
    assert gaussian_kl(p, q) == pytest.approx(np.log(s1 / s0) + (s0**2 + (m0 - m1) ** 2) / (2 * s1**2) - 0.5)


def test_kl_is_zero_for_identical_and_asymmetric_otherwise():
    rng = np.random.default_rng(5)
    p, q = random_gaussian(rng, 6), random_gaussian(rng, 6)
    assert gaussian_kl(p, p) == pytest.approx(0.0, abs=1e-10)
    assert abs(gaussian_kl(p, q) - gaussian_kl(q, p)) > 1e-3


def test_shrunk_covariance_is_positive_definite_with_fewer_samples_than_dimensions():
    rng = np.random.default_rng(0)
    samples = np.abs(rng.normal(size=(25, 234)))
    samples[:, :100] = 0.0  # columns RLMCA zeroed in every split
    for method in ("ledoit_wolf", "oas"):
        g = fit_gaussian(samples, method)
        assert np.linalg.eigvalsh(g.covariance).min() > 0
        assert 0 < g.shrinkage <= 1
        assert np.isfinite(gaussian_kl(g, fit_gaussian(samples[::-1] + 0.1, method)))


def test_fit_gaussian_names_bad_input():
    with pytest.raises(ValueError, match="at least 2 samples"):
        fit_gaussian(np.ones((1, 3)))
    with pytest.raises(ValueError, match="NaN"):
        fit_gaussian(np.array([[np.nan, 1.0], [0.0, 1.0]]))
    with pytest.raises(ValueError, match="covariance 'sample'"):
        fit_gaussian(np.ones((3, 2)), "sample")


def test_labels_grounded_in_the_same_group_are_nearest_neighbours():
    """a and b put their weight on group 0, c on group 1: a and b are each other's nearest."""
    rng = np.random.default_rng(1)
    dim = 12

    def samples(focus):
        base = np.full(dim, 0.05)
        base[focus] = 1.0
        return np.abs(base + rng.normal(0, 0.05, size=(25, dim)))

    gaussians = {name: fit_gaussian(samples(focus)) for name, focus in
                 (("a", slice(0, 4)), ("b", slice(0, 4)), ("c", slice(6, 10)))}  # fmt: skip
    neighbours = nearest_neighbours(kl_matrix(gaussians), 1)
    assert neighbours["a"][0][0] == "b" and neighbours["b"][0][0] == "a"
    with pytest.raises(ValueError, match="3 neighbours asked for, but only 2"):
        nearest_neighbours(kl_matrix(gaussians), 3)


def test_importance_and_group_shares():
    L1 = np.array([[3.0, 0.0, 0.0, 4.0], [0.0, 0.0, 0.0, 0.0]])  # column norms 3, 0, 0, 4
    L2 = np.array([[1.0, 0.0, 0.0, 0.0]])  # different d, same D
    magnitudes = column_magnitudes([L1, L2])
    np.testing.assert_allclose(magnitudes, [[3, 0, 0, 4], [1, 0, 0, 0]])
    importance = mean_importance(magnitudes)
    np.testing.assert_allclose(importance, [2 / 4, 0, 0, 2 / 4])
    rows = group_importance(importance, {"left": [0, 1], "right": [2, 3]})
    assert [r["share"] for r in rows] == [0.5, 0.5]
    assert rows[0]["kl_uniform"] == pytest.approx(np.log(2))  # all of the group on one of two columns
    assert kl_to_uniform(np.array([1.0, 1.0, 1.0])) == pytest.approx(0.0)
    assert kl_to_uniform(np.zeros(3)) == 0.0
    with pytest.raises(ValueError, match="different input dimensions"):
        column_magnitudes([L1, np.ones((1, 3))])


def test_painting_puts_the_highest_scores_on_the_part_with_the_informative_words():
    """A synthetic object: the handle's points carry FPFH words 0-1, the body's 2-3; only words 0-1 matter."""
    rng = np.random.default_rng(2)
    handle = np.arange(200) < 40
    words = {
        "fpfh": np.where(handle, rng.integers(0, 2, 200), rng.integers(2, 4, 200)),
        "colour": rng.integers(0, 3, 200),  # the same colours everywhere
    }
    importance = np.array([0.4, 0.3, 0.01, 0.02, 0.1, 0.1, 0.07, 0.5])  # fpfh 0-3, colour 0-2, a global feature
    weights = point_weights(importance, {"fpfh": [0, 1, 2, 3], "colour": [4, 5, 6]})
    assert sum(w.sum() for w in weights.values()) == pytest.approx(1.0)  # the global feature is left out
    scores = point_scores(words, weights)
    assert scores.max() == pytest.approx(1.0)
    assert scores[handle].min() > scores[~handle].max()
    colours = red_blue(scores)
    assert (
        colours[handle, 0].mean() > colours[handle, 2].mean()
        and colours[~handle, 2].mean() > colours[~handle, 0].mean()
    )


def test_point_scores_name_bad_words():
    with pytest.raises(ValueError, match="missing for the groups \\['fpfh'\\]"):
        point_scores({"colour": np.zeros(3, int)}, {"fpfh": np.ones(2)})
    with pytest.raises(ValueError, match="word 5 beyond its 2 columns"):
        point_scores({"fpfh": np.array([0, 5])}, {"fpfh": np.ones(2)})
