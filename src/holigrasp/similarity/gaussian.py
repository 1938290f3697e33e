"""Gaussians over column-magnitude vectors and the KL divergence between them (thesis §4.e.3, §4.f.5).

Each label (affordance, later task) has one learned L per split; its column magnitudes are
treated as samples of a multivariate Gaussian. With 25 samples in ~234 dimensions the sample
covariance is singular (rank ≤ 24, and RLMCA zeroes whole columns), so the covariance is
shrunk: Ledoit–Wolf (default) or OAS, both towards a scaled identity, which keeps every
covariance positive definite and the KL divergence finite. The thesis does not say how it
regularised the covariance; this is our choice.

The divergence is the closed form for two Gaussians,

    KL(p₀ ‖ p₁) = ½ [ tr(Σ₁⁻¹ Σ₀) + (μ₁ − μ₀)ᵀ Σ₁⁻¹ (μ₁ − μ₀) − D + ln det Σ₁ − ln det Σ₀ ],

computed through Cholesky factors (no explicit inverse, log-determinants from the diagonals).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import cho_factor, cho_solve, solve_triangular
from sklearn.covariance import OAS, LedoitWolf

SHRINKAGE = {"ledoit_wolf": LedoitWolf, "oas": OAS}


@dataclass(frozen=True)
class Gaussian:
    """Mean (D,), covariance (D, D) and the shrinkage intensity used to estimate it."""

    mean: np.ndarray
    covariance: np.ndarray
    shrinkage: float


def fit_gaussian(samples: np.ndarray, covariance: str = "ledoit_wolf") -> Gaussian:
    """Gaussian of (n, D) samples with a shrunk covariance; ValueError for fewer than 2 samples."""
    samples = np.asarray(samples, dtype=float)
    if samples.ndim != 2 or len(samples) < 2:
        raise ValueError(f"a Gaussian needs at least 2 samples of a vector; got an array of shape {samples.shape}")
    if not np.isfinite(samples).all():
        raise ValueError("the samples contain NaN or infinite values")
    if covariance not in SHRINKAGE:
        raise ValueError(f"covariance {covariance!r} is not one of {', '.join(SHRINKAGE)}")
    model = SHRINKAGE[covariance](assume_centered=False, store_precision=False).fit(samples)  # no pseudo-inverse
    return Gaussian(samples.mean(0), model.covariance_, float(model.shrinkage_))


def gaussian_kl(p: Gaussian, q: Gaussian) -> float:
    """KL(p ‖ q) in nats (closed form, module docstring)."""
    dim = len(p.mean)
    chol_q = cho_factor(q.covariance, lower=True)
    chol_p = np.linalg.cholesky(p.covariance)
    trace = float(np.trace(cho_solve(chol_q, p.covariance)))
    diff = q.mean - p.mean
    mahalanobis = float(diff @ cho_solve(chol_q, diff))
    logdet_q = 2.0 * float(np.log(np.diag(chol_q[0])).sum())
    logdet_p = 2.0 * float(np.log(np.diag(chol_p)).sum())
    return 0.5 * (trace + mahalanobis - dim + logdet_q - logdet_p)


def monte_carlo_kl(p: Gaussian, q: Gaussian, n: int, seed: int) -> float:
    """KL(p ‖ q) estimated as the mean of log p(x) − log q(x) over n draws from p (for tests)."""
    rng = np.random.default_rng(seed)
    x = rng.multivariate_normal(p.mean, p.covariance, size=n, method="cholesky")
    return float(np.mean(_log_density(x, p) - _log_density(x, q)))


def _log_density(x: np.ndarray, g: Gaussian) -> np.ndarray:
    chol = np.linalg.cholesky(g.covariance)
    z = solve_triangular(chol, (x - g.mean).T, lower=True)
    return -0.5 * (z**2).sum(0) - np.log(np.diag(chol)).sum() - 0.5 * len(g.mean) * np.log(2 * np.pi)


def kl_matrix(gaussians: dict[str, Gaussian]) -> dict[tuple[str, str], float]:
    """KL(p_a ‖ p_b) for every ordered pair of distinct names."""
    return {(a, b): gaussian_kl(gaussians[a], gaussians[b]) for a in gaussians for b in gaussians if a != b}


def nearest_neighbours(divergence: dict[tuple[str, str], float], n: int) -> dict[str, list[tuple[str, float]]]:
    """For each name a, the n names b with the smallest KL(p_a ‖ p_b), closest first (ties by name)."""
    names = sorted({a for a, _ in divergence})
    if n > len(names) - 1:
        raise ValueError(f"{n} neighbours asked for, but only {len(names) - 1} other labels exist")
    return {
        a: sorted(((b, divergence[(a, b)]) for b in names if b != a), key=lambda item: (item[1], item[0]))[:n]
        for a in names
    }
