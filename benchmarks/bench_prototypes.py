"""Grasp similarity (eq. 45–46): the whole similarity matrix on a grid against a direct all-pairs evaluation.

Synthetic box clouds stand in for the ``prototypes`` stage's (no pipeline outputs needed): 500
clouds of ``prototypes.box_points`` points each, half sampled on box faces and half on cylinder
walls of random sizes within the gripper's 8 cm, in the gripper frame, with the stage's σ, grid
spacing and l = rotations × translations poses. Ours is :func:`similarity_matrix` (each KDE
evaluated once per pose on the grid, then matrix products). The peer is eq. 45's closed form
evaluated directly: for every pair of clouds and every pose, the sum over all |P| · |Q| point pairs
of a Gaussian of width √2 σ (normalised by the self-similarities), the way one would write eq. 46
without the grid. The peer is timed on a seeded sample of (pair, pose) evaluations and scaled to
the N (N − 1) / 2 · l the matrix needs; the agreement of the two on the sampled pairs is in the notes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from holigrasp.grasping.prototypes import DensityGrid, pose_set, similarity_matrix
from holigrasp.params import load_params

from timing import conditions, interleaved, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
N_CLOUDS = 500
SAMPLED = 200  # (pair, pose) evaluations the peer is timed on


def synthetic_clouds(n: int, points: int, rng: np.random.Generator) -> list[np.ndarray]:
    """``n`` (points, 3) clouds in the gripper frame: boxes' faces and cylinders' walls, sizes up to 8 cm."""
    clouds = []
    for i in range(n):
        size = rng.uniform([0.01, 0.01, 0.01], [0.04, 0.04, 0.03])  # half extents (m)
        if i % 2 == 0:
            uv = rng.uniform(-1, 1, (points, 3))
            axis = rng.integers(0, 3, points)
            uv[np.arange(points), axis] = np.sign(uv[np.arange(points), axis])
            clouds.append(uv * size)
        else:
            angle = rng.uniform(0, 2 * np.pi, points)
            clouds.append(np.column_stack([size[0] * np.cos(angle), size[0] * np.sin(angle),
                                           rng.uniform(-size[2], size[2], points)]))  # fmt: skip
    return clouds


def direct_similarity(P: np.ndarray, Q: np.ndarray, sigma: float) -> float:
    """s(P, Q) of eq. 45 summed over every point pair (the closed form without a cut-off), normalised."""

    def inner(A, B):
        d2 = ((A[:, None, :] - B[None, :, :]) ** 2).sum(-1)
        return np.exp(-d2 / (4 * sigma**2)).sum()

    return inner(P, Q) / np.sqrt(inner(P, P) * inner(Q, Q))


def run() -> dict:
    pp = load_params(ROOT / "params.yaml").prototypes
    rng = np.random.default_rng(0)
    clouds = synthetic_clouds(N_CLOUDS, pp.box_points, rng)
    poses = pose_set(pp.rotations, pp.translations_m)
    reach = max(abs(t) for t in pp.translations_m)
    grid = DensityGrid((0.04 + 2 * pp.sigma_m, 0.04 + 2 * pp.sigma_m, 0.04 + reach + 2 * pp.sigma_m),
                       pp.grid_spacing_m, pp.sigma_m)  # fmt: skip
    pairs = rng.integers(0, N_CLOUDS, (SAMPLED, 2))
    pose_of = rng.integers(0, len(poses), SAMPLED)

    def sampled_direct():
        out = np.empty(SAMPLED)
        for k, ((i, j), p) in enumerate(zip(pairs, pose_of, strict=True)):
            rotation, shift = poses[p]
            out[k] = direct_similarity(clouds[i] @ rotation.T + shift, clouds[j], pp.sigma_m)
        return out

    matrix = {}
    times = interleaved({"grid": lambda: matrix.setdefault("S", similarity_matrix(clouds, grid, poses)),
                         "direct": sampled_direct}, repeats=10)  # fmt: skip
    evaluations = N_CLOUDS * (N_CLOUDS - 1) / 2 * len(poses)
    direct_full = [t * evaluations / SAMPLED for t in times["direct"]]
    # agreement: the grid's symmetrised best over poses against the direct one, on sampled distinct pairs
    check = [(i, j) for i, j in rng.integers(0, N_CLOUDS, (24, 2)) if i != j][:20]

    def direct_best(i, j):
        return max(direct_similarity(clouds[i] @ r.T + s, clouds[j], pp.sigma_m) for r, s in poses)

    direct = [0.5 * (direct_best(i, j) + direct_best(j, i)) for i, j in check]
    grid_best = [matrix["S"][i, j] for i, j in check]
    gap = np.max(np.abs(np.array(direct) - np.array(grid_best)))
    rows = [
        [f"similarity matrix on the grid (ours, h = {pp.grid_spacing_m * 1000:g} mm)", "s",
         spread(times["grid"]), ""],
        ["direct all-pairs closed form (peer, scaled from the sampled evaluations)", "s",
         spread(direct_full), ratio(direct_full, times["grid"])],
        ["direct all-pairs closed form, per (pair, pose)", "ms", spread(times["direct"], 1000 / SAMPLED), ""],
    ]  # fmt: skip
    return {
        "title": f"Grasp similarity matrix, eq. 45–46 ({N_CLOUDS} box clouds of {pp.box_points} points, "
                 f"l = {len(poses)} poses, σ = {pp.sigma_m * 1000:g} mm)",
        "columns": ["what", "unit", "median (min–max) of 10 interleaved runs", "peer / ours, run by run"],
        "rows": rows,
        "notes": (f"Issue target: the whole matrix under 120 s on 2 cores. The peer covers "
                  f"{evaluations:.3g} (pair, pose) evaluations by scaling its {SAMPLED} timed ones. Largest "
                  f"difference between the grid's and the direct best-over-poses similarity on 20 sampled pairs: "
                  f"{gap:.2g}. {conditions()}."),
    }  # fmt: skip
