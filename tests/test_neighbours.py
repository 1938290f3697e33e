"""Neighbour-table quality: hubness, mutual proximity, the fast all-pairs KL, stability and the default rule."""

from __future__ import annotations

import math
import statistics

import numpy as np
import pytest
from scipy.stats import skew

from holigrasp.similarity.gaussian import fit_gaussian, gaussian_kl, nearest_neighbours
from holigrasp.similarity.neighbours import (
    all_pairs_kl,
    choose_default,
    divergences,
    hubness,
    mutual_proximity,
    normalised,
    stability,
)

pytestmark = pytest.mark.unit


def labelled_samples(seed: int = 0, splits: int = 12, dim: int = 6) -> dict[str, np.ndarray]:
    """Four labels in two well-separated pairs (a, b) and (c, d): magnitude-like positive vectors."""
    rng = np.random.default_rng(seed)
    centres = {"a": [5, 5, 1, 1, 1, 1], "b": [5, 4.5, 1, 1, 1, 1], "c": [1, 1, 1, 1, 5, 5], "d": [1, 1, 1, 1, 4.5, 5]}
    return {k: np.abs(np.array(c[:dim], float) + 0.1 * rng.standard_normal((splits, dim))) for k, c in centres.items()}


def test_hubness_counts_rows_and_takes_the_skewness():
    table = {"a": [("h", 0.1)], "b": [("h", 0.2)], "c": [("h", 0.1)], "h": [("a", 0.3)]}
    h = hubness(table)
    assert h["k_occurrence"] == {"a": 1, "b": 0, "c": 0, "h": 3} and h["max_k_occurrence"] == 3
    assert h["skewness"] == pytest.approx(skew([1, 0, 0, 3]), abs=1e-4)


def test_mutual_proximity_by_hand():
    d = {("a", "b"): 1.0, ("a", "c"): 2.0, ("b", "a"): 3.0, ("b", "c"): 1.0, ("c", "a"): 1.0, ("c", "b"): 2.0}
    mp = mutual_proximity(d)
    # P(d(a,.) > 1) = 1/2, P(d(b,.) > 3) = 0 -> 1 - 0; P(d(b,.) > 1) = 1/2, P(d(c,.) > 2) = 0 -> 1
    assert mp[("a", "b")] == 1.0 and mp[("b", "c")] == 1.0
    # P(d(c,.) > 1) = 1/2, P(d(a,.) > 2) = 0 -> 1; a-c: P(d(a,.) > 2) = 0 -> 1
    assert mp[("c", "a")] == 1.0 and mp[("a", "c")] == 1.0
    assert mp[("c", "b")] == pytest.approx(1 - 0.0 * 0.5)


def test_gaussian_mutual_proximity_against_the_normal_survival_by_hand():
    """MP-Gauss: 1 − SF_a(d(a, b)) · SF_b(d(b, a)), SF the normal survival with each row's mean and sd."""
    names = "abcd"
    values = iter([1.0, 2.0, 6.0, 3.0, 1.0, 2.0, 1.0, 1.5, 4.0, 2.0, 5.0, 0.5])
    d = {(a, b): next(values) for a in names for b in names if a != b}
    row = {a: [d[(a, b)] for b in names if b != a] for a in names}

    def survival(a, x):
        mean, sd = statistics.fmean(row[a]), statistics.pstdev(row[a])
        return 0.5 * math.erfc((x - mean) / (sd * math.sqrt(2)))

    assert mutual_proximity({}) == mutual_proximity({}, gaussian=True) == {}  # fewer than two labels
    mp = mutual_proximity(d, gaussian=True)
    for (a, b), value in d.items():
        assert mp[(a, b)] == pytest.approx(1.0 - survival(a, value) * survival(b, d[(b, a)]), rel=1e-12)
    empirical = mutual_proximity(d)
    tied = [(a, b) for (a, b) in d if empirical[(a, b)] == 1.0]
    unordered = {frozenset(p) for p in tied}  # MP is symmetric
    assert len(unordered) > 1 and len({round(mp[tuple(p)], 12) for p in unordered}) == len(unordered)  # not tied


def test_all_pairs_kl_is_the_closed_form_pair_by_pair():
    gaussians = {k: fit_gaussian(v) for k, v in labelled_samples().items()}
    fast = all_pairs_kl(gaussians)
    for (a, b), value in fast.items():
        assert value == pytest.approx(gaussian_kl(gaussians[a], gaussians[b]), rel=1e-9)


def test_pooled_variant_is_half_the_squared_mahalanobis_distance_of_the_means():
    samples = labelled_samples()
    pooled = divergences(samples, "pooled", "ledoit_wolf")
    data = {k: normalised(v) for k, v in samples.items()}
    cov = fit_gaussian(np.vstack([v - v.mean(0) for v in data.values()])).covariance
    diff = data["a"].mean(0) - data["c"].mean(0)
    assert pooled[("a", "c")] == pytest.approx(0.5 * diff @ np.linalg.solve(cov, diff), rel=1e-5)  # the 1e-6 ridge
    assert pooled[("a", "c")] == pytest.approx(pooled[("c", "a")], rel=1e-12)
    symmetric = divergences(samples, "symmetric", "ledoit_wolf")
    assert symmetric[("a", "b")] == pytest.approx(symmetric[("b", "a")], rel=1e-12)
    with pytest.raises(ValueError, match="not one of"):
        divergences(samples, "jensen", "ledoit_wolf")


def test_a_clear_structure_is_stable_and_a_random_one_is_not():
    samples = labelled_samples()
    table = nearest_neighbours(divergences(samples, "symmetric", "ledoit_wolf"), 1)
    assert {a: b for a, ((b, _),) in table.items()} == {"a": "b", "b": "a", "c": "d", "d": "c"}
    kept = stability(samples, "ledoit_wolf", {"symmetric": table}, 10, np.random.default_rng(1))["symmetric"]
    assert all(v == [1.0] for v in kept.values())
    rng = np.random.default_rng(2)
    noise = {k: np.abs(1 + 0.3 * rng.standard_normal((12, 6))) for k in "abcdefgh"}
    noisy = nearest_neighbours(divergences(noise, "symmetric", "ledoit_wolf"), 1)
    unstable = stability(noise, "ledoit_wolf", {"symmetric": noisy}, 10, np.random.default_rng(3))["symmetric"]
    assert np.mean([v[0] for v in unstable.values()]) < 0.8


def test_the_default_rule():
    base = {"chance_overlap": 0.4, "mean_overlap": 0.8}
    summaries = {"kl": {**base, "max_k_occurrence": 20, "mean_stability": 0.95},
                 "symmetric": {**base, "max_k_occurrence": 7, "mean_stability": 0.7},
                 "pooled": {**base, "max_k_occurrence": 8, "mean_stability": 0.8}}  # fmt: skip
    assert choose_default(summaries) == "pooled"  # both within 8 hubs: the more stable
    summaries["pooled"]["mean_overlap"] = 0.3  # below chance: out
    assert choose_default(summaries) == "symmetric"
    for s in summaries.values():
        s["max_k_occurrence"] = 12
    assert choose_default(summaries) == "kl"  # none qualifies: fewest hubs, then the most stable
