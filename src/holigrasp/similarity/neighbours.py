"""Neighbour tables that say something: divergence variants, hubness and split-bootstrap stability.

The thesis's table (Table 0.10 / 0.12) lists, per label p, the labels q with the smallest
KL(p ‖ q) between the Gaussians over their column-magnitude vectors (one vector per split).
KL(p ‖ q) is small whenever q is broad, so labels whose vectors vary most between splits become
*hubs*, near to everything. Measured here:

* hubness — the k-occurrence N_k(q) of every label (in how many rows it is among the k nearest)
  and the skewness of N_k over labels (Radovanović et al. 2010), and the largest N_k;
* stability — the splits resampled with replacement (a bootstrap over the 25), the Gaussians
  refitted and the table recomputed; a neighbour's stability is the share of resamples in
  which it stays among its row's k nearest;
* the overlap with the thesis's table (as before).

Variants of the divergence, all on the same Gaussians' ingredients:

``kl``                 the thesis: KL(p ‖ q) on the raw magnitude vectors;
``kl_normalised``      each split's vector divided by its sum first (λ, cross-validated per split,
                       scales the magnitudes tenfold from split to split), then KL(p ‖ q);
``symmetric``          on normalised vectors, ½ [KL(p ‖ q) + KL(q ‖ p)] (Jeffreys);
``pooled``             on normalised vectors, KL with both covariances replaced by the covariance
                       pooled over all labels: ½ (μ_p − μ_q)ᵀ Σ⁻¹ (μ_p − μ_q), so no label's own
                       split-to-split spread can make it near to everything;
``symmetric_mp``,      those two rescaled by mutual proximity (Schnitzer et al. 2012), the standard
``pooled_mp``          hub reduction: MP(a, b) = 1 − P(d(a, ·) > d(a, b)) · P(d(b, ·) > d(b, a)), the
                       probabilities empirical over each label's row, so b is near a only if each
                       is among the other's nearer labels;
``symmetric_mpg``,     the same with the Gaussian form of mutual proximity (Schnitzer et al.'s
``pooled_mpg``         MP-Gauss): each row's divergences to the other labels modelled as a normal
                       distribution, P(d(a, ·) > x) its survival function. It keeps how much
                       nearer a neighbour is, where the empirical form keeps only the rank (and ties).

The default is chosen by a rule written before looking at which variant wins: among the
variants whose largest k-occurrence is at most :data:`MAX_OCCURRENCE` and whose overlap with
the thesis is above chance, the one with the highest mean stability; if none qualifies, the one
with the smallest largest k-occurrence (the more stable on a tie). Mutual-proximity values tie
often (they are products of empirical shares); ties go to the earlier variant of :data:`VARIANTS`.
The two MP-Gauss variants were added after the first measurement, in which no variant met the
k-occurrence bound (``pooled_mp`` came closest, 9 of 23); the rule itself was not changed.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.special import ndtr
from scipy.stats import skew

from holigrasp.similarity.gaussian import Gaussian, fit_gaussian, nearest_neighbours

VARIANTS = ("kl", "kl_normalised", "symmetric", "pooled", "symmetric_mp", "pooled_mp", "symmetric_mpg", "pooled_mpg")
MAX_OCCURRENCE = 8  # a label among the k nearest of at most this many rows (issue target for 23 labels)


def normalised(samples: np.ndarray) -> np.ndarray:
    """(n, D) magnitude vectors, each divided by its sum (a zero vector stays zero)."""
    total = samples.sum(axis=1, keepdims=True)
    return samples / np.where(total > 0, total, 1.0)


def all_divergences(samples: dict[str, np.ndarray], covariance: str) -> dict[str, dict[tuple[str, str], float]]:
    """Every variant's divergence of every ordered pair, from the labels' (splits, D) magnitude vectors.

    The Gaussians are fitted once on the raw and once on the normalised vectors; the variants share them.
    """
    raw = {a: _ridged(fit_gaussian(s, covariance)) for a, s in samples.items()}
    data = {a: normalised(s) for a, s in samples.items()}
    scaled = {a: _ridged(fit_gaussian(s, covariance)) for a, s in data.items()}
    pooled = _ridged(fit_gaussian(np.vstack([s - s.mean(0) for s in data.values()]), covariance)).covariance
    out = {"kl": all_pairs_kl(raw), "kl_normalised": all_pairs_kl(scaled),
           "pooled": all_pairs_kl({a: Gaussian(g.mean, pooled, g.shrinkage) for a, g in scaled.items()})}  # fmt: skip
    out["symmetric"] = {(a, b): 0.5 * (v + out["kl_normalised"][(b, a)]) for (a, b), v in out["kl_normalised"].items()}
    for base in ("symmetric", "pooled"):
        out[f"{base}_mp"] = mutual_proximity(out[base])
        out[f"{base}_mpg"] = mutual_proximity(out[base], gaussian=True)
    return {v: out[v] for v in VARIANTS}


def divergences(samples: dict[str, np.ndarray], variant: str, covariance: str) -> dict[tuple[str, str], float]:
    """One variant's divergence of every ordered pair (:func:`all_divergences`)."""
    if variant not in VARIANTS:
        raise ValueError(f"divergence variant {variant!r} is not one of {', '.join(VARIANTS)}")
    return all_divergences(samples, covariance)[variant]


RIDGE = 1e-6  # of the mean variance, added to every covariance


def _ridged(g: Gaussian) -> Gaussian:
    """``g`` with RIDGE × its mean variance added on the diagonal: a bootstrap resample repeats splits, and
    Ledoit–Wolf can then shrink by zero and leave a singular covariance (the divergences move by ~1e-6)."""
    dim = len(g.mean)
    ridge = RIDGE * max(float(np.trace(g.covariance)) / dim, np.finfo(float).tiny)
    return Gaussian(g.mean, g.covariance + ridge * np.eye(dim), g.shrinkage)


def mutual_proximity(divergence: dict[tuple[str, str], float], gaussian: bool = False) -> dict[tuple[str, str], float]:
    """MP(a, b) = 1 − P(d(a, ·) > d(a, b)) · P(d(b, ·) > d(b, a)), each row's distribution over the other labels
    empirical, or (``gaussian``) the normal with the row's mean and standard deviation (MP-Gauss)."""
    rows: dict[str, list[float]] = {}
    for (a, _), value in divergence.items():
        rows.setdefault(a, []).append(value)
    row = {a: np.array(v) for a, v in rows.items()}
    pairs = list(divergence)
    if not pairs:
        return {}
    ab = np.array([divergence[p] for p in pairs])
    ba = np.array([divergence[(b, a)] for a, b in pairs])
    if gaussian:  # the normal's survival function, scipy.stats.norm.sf's arithmetic on whole arrays
        moments = {a: (float(v.mean()), max(float(v.std()), np.finfo(float).tiny)) for a, v in row.items()}
        loc_a, scale_a = np.array([moments[a] for a, _ in pairs]).T
        loc_b, scale_b = np.array([moments[b] for _, b in pairs]).T
        share = ndtr(-((ab - loc_a) / scale_a)) * ndtr(-((ba - loc_b) / scale_b))
    else:
        share = np.array(
            [(row[a] > x).mean() * (row[b] > y).mean() for (a, b), x, y in zip(pairs, ab, ba, strict=True)]
        )
    return {p: float(1.0 - v) for p, v in zip(pairs, share, strict=True)}


def all_pairs_kl(gaussians: dict[str, Gaussian]) -> dict[tuple[str, str], float]:
    """KL(p ‖ q) of every ordered pair, each covariance factorised once (the closed form of
    :func:`holigrasp.similarity.gaussian.gaussian_kl`: tr(Σ_q⁻¹ Σ_p) as the sum of an elementwise product)."""
    names = list(gaussians)
    dim = len(gaussians[names[0]].mean)
    inverse, logdet = {}, {}
    for a in names:
        factor = cho_factor(gaussians[a].covariance, lower=True)
        inverse[a] = cho_solve(factor, np.eye(dim))
        logdet[a] = 2.0 * float(np.log(np.diag(factor[0])).sum())
    means = np.stack([gaussians[a].mean for a in names])
    # tr(Σ_b⁻¹ Σ_a) for every pair at once: the covariances and inverses are symmetric
    trace = np.stack([gaussians[a].covariance.ravel() for a in names]) @ np.stack([inverse[b].ravel() for b in names]).T
    out = {}
    for j, b in enumerate(names):
        diff = means[j] - means  # row i: μ_b − μ_a of a = names[i]
        mahalanobis = ((diff @ inverse[b]) * diff).sum(1)
        for i, a in enumerate(names):
            if a != b:
                out[(a, b)] = 0.5 * (float(trace[i, j]) + float(mahalanobis[i]) - dim + logdet[b] - logdet[a])
    return {(a, b): out[(a, b)] for a in names for b in names if a != b}


def hubness(neighbours: dict[str, list[tuple[str, float]]]) -> dict:
    """k-occurrence of every label, its largest value and its skewness over labels."""
    counts = dict.fromkeys(neighbours, 0)
    for row in neighbours.values():
        for other, _ in row:
            counts[other] += 1
    values = np.array(list(counts.values()), dtype=float)
    return {"k_occurrence": counts, "max_k_occurrence": int(values.max()),
            "skewness": round(float(skew(values)), 4) if values.std() > 0 else 0.0}  # fmt: skip


def stability(samples: dict[str, np.ndarray], covariance: str, references: dict[str, dict[str, list]],
              resamples: int, rng: np.random.Generator) -> dict[str, dict[str, list[float]]]:  # fmt: skip
    """Per variant and label, the share of split bootstraps in which each of its ``references`` neighbours stays
    among its k nearest.

    One resample draws the split indices with replacement once for all labels and variants (a
    label's vectors of one split are resampled together with the others'; a draw of a single
    split repeated is drawn again), refits and recomputes every variant's table.
    """
    k = len(next(iter(next(iter(references.values())).values())))
    splits = min(len(s) for s in samples.values())
    kept = {v: {a: np.zeros(k) for a in table} for v, table in references.items()}
    for _ in range(resamples):
        pick = rng.integers(0, splits, splits)
        while len(np.unique(pick)) < min(2, splits):  # one split repeated has no spread to fit a Gaussian to
            pick = rng.integers(0, splits, splits)
        resampled = all_divergences({a: s[pick] for a, s in samples.items()}, covariance)
        for variant, reference in references.items():
            table = nearest_neighbours(resampled[variant], k)
            for a, row in reference.items():
                now = {b for b, _ in table[a]}
                kept[variant][a] += [b in now for b, _ in row]
    return {v: {a: (c / resamples).round(4).tolist() for a, c in rows.items()} for v, rows in kept.items()}


def choose_default(summaries: dict[str, dict]) -> str:
    """The default variant by the rule of the module docstring (``summaries``: variant → its figures)."""
    ok = [v for v, s in summaries.items()
          if s["max_k_occurrence"] <= MAX_OCCURRENCE and s["mean_overlap"] > s["chance_overlap"]]  # fmt: skip
    if ok:
        return max(ok, key=lambda v: (summaries[v]["mean_stability"], -VARIANTS.index(v)))
    return min(summaries, key=lambda v: (summaries[v]["max_k_occurrence"], -summaries[v]["mean_stability"],
                                          VARIANTS.index(v)))  # fmt: skip
