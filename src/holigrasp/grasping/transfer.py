"""Holistic transfer: task constraints on the main axis × gripper constraints of prototypes (thesis §5.j–5.m).

*Task constraint* (§5.k.1). A task's demonstrations are relative grasp positions u_i ∈ [0, 1] on
the main axis of their objects (the first principal axis of the segmented cloud, pointing up;
0 at the cloud's lowest extent, 1 at its highest). The constraint is the mixture

    f_t(u) = Σ_i π_i N(u; u_i, σ²),                                                 (eq. 52)

σ such that 95 % of a component's mass lies within ±10 %: σ = 0.10 / 1.96; and

    π_i ∝ l_i / l_g,i                                                                (eq. 53)

with l_i the length of the i-th object's main axis and l_g,i the length of it the grasp covers (the
box's extent along the axis): "when the object is taller than the palm of the gripper it will be a
more precise data point". The π_i are normalised to sum to one.

*Gripper constraint* (§5.k.2). Surface densities over R³ × S² (Detry et al.): for points x_j with
normals n_j, ``q(x, n) = 1/J Σ_j N(x; x_j, σ_x² I) · ½ [vMF(n; n_j, κ) + vMF(n; −n_j, κ)]`` — an
isotropic Gaussian on position and two antipodal von Mises–Fisher kernels on the normal (a
cloud's normals are only known up to sign), vMF(n; μ, κ) = κ / (4π sinh κ) · exp(κ μ·n). For a
prototype (its box cloud in the gripper frame, density v) at pose x on an object (density q),

    f_g(x | i, O) = ∫ v(x⁻¹ w) q(w) dw,                                        (eq. 54–55)

the SE(3) cross-correlation of the two densities at x.

*Both* (§5.k.3): argmax over poses and prototypes of f_t(x) · f_g(x | i, O) (eq. 56–57), the
integral by Monte Carlo with M samples w_k ~ q (eq. 58). Poses are the frames of grasps
synthesized on the object's cloud; f_t depends only on where a pose's box centre falls on the
main axis, so a pose where f_t is below ``prune`` × its largest value is discarded before f_g is
evaluated — the pruning §5.k.3 credits with reducing the computational load.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from holigrasp.grasping.grasps import Grasps
from holigrasp.grasping.objects import principal_axes

TASK_SIGMA = 0.10 / 1.96  # 95 % of a component within ±10 % of the main axis
TRANSFER_TASKS = ("store", "pour", "shake")


class MainAxisError(ValueError):
    """The object has no clear main axis (its first two principal spreads are too alike)."""


def main_axis(points: np.ndarray, min_ratio: float) -> tuple[np.ndarray, float, float]:
    """(unit axis pointing up, lowest and highest projection) of a cloud's main axis.

    Raises
    ------
    MainAxisError
        If the first principal spread is less than ``min_ratio`` times the second (a sphere, a cube).
    """
    centred = points - points.mean(0)
    spreads = np.linalg.svd(centred, compute_uv=False) / np.sqrt(len(points))
    if spreads[0] < min_ratio * spreads[1]:
        raise MainAxisError(f"no clear main axis: principal spreads {spreads[0]:.4f} and {spreads[1]:.4f} m "
                            f"(ratio {spreads[0] / spreads[1]:.2f} < {min_ratio})")  # fmt: skip
    axis = principal_axes(points)[0]
    if axis[2] < 0:
        axis = -axis
    along = points @ axis
    return axis, float(along.min()), float(along.max())


def relative_position(points: np.ndarray, centres: np.ndarray, min_ratio: float) -> np.ndarray:
    """(G,) position of each centre on the cloud's main axis: 0 at its lowest extent, 1 at its highest."""
    axis, lo, hi = main_axis(points, min_ratio)
    return (centres @ axis - lo) / (hi - lo)


@dataclass(frozen=True)
class TaskConstraint:
    """f_t of eq. 52–53: component means (relative positions) and normalised weights."""

    means: np.ndarray
    weights: np.ndarray
    sigma: float = TASK_SIGMA

    @classmethod
    def from_demonstrations(cls, positions, axis_lengths, grasp_extents) -> TaskConstraint:
        """Components at the demonstrated positions, π_i ∝ l_i / l_g,i (eq. 53)."""
        positions, lengths, extents = (np.asarray(v, dtype=float) for v in (positions, axis_lengths, grasp_extents))
        if not len(positions):
            raise ValueError("a task constraint needs at least one demonstration")
        raw = lengths / np.maximum(extents, 1e-9)
        return cls(positions, raw / raw.sum())

    def __call__(self, u: np.ndarray) -> np.ndarray:
        """f_t at relative positions ``u``."""
        u = np.asarray(u, dtype=float)
        z = (u[..., None] - self.means) / self.sigma
        return (self.weights * np.exp(-0.5 * z**2)).sum(-1) / (self.sigma * np.sqrt(2 * np.pi))

    def mode(self, resolution: int = 1001) -> float:
        """The most likely relative position (on a grid over [0, 1])."""
        grid = np.linspace(0.0, 1.0, resolution)
        return float(grid[np.argmax(self(grid))])


def log_vmf_normaliser(kappa: float) -> float:
    """log of the S² von Mises–Fisher normaliser κ / (4π sinh κ), stable for large κ."""
    return float(np.log(kappa) - np.log(2 * np.pi) - kappa - np.log1p(-np.exp(-2 * kappa)))


@dataclass(frozen=True)
class SurfaceDensity:
    """q(x, n) over R³ × S² (module docstring): points and unit normals (J, 3), σ_x (m), κ."""

    points: np.ndarray
    normals: np.ndarray
    sigma: float
    kappa: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "_tree", cKDTree(self.points))

    def log_density(self, x: np.ndarray, n: np.ndarray, cutoff: float = 5.0) -> np.ndarray:
        """(K,) log q at positions x (K, 3) with normals n (K, 3); kernels beyond cutoff · σ_x left out."""
        out = np.full(len(x), -np.inf)
        if not len(x):
            return out
        pairs = cKDTree(x).sparse_distance_matrix(self._tree, cutoff * self.sigma, output_type="ndarray")
        if not len(pairs):
            return out
        k, j, d = pairs["i"], pairs["j"], pairs["v"]
        c = np.abs((n[k] * self.normals[j]).sum(1))
        # ½ [vMF(n; m) + vMF(n; −m)] = C(κ) cosh(κ m·n); in logs: log C + κ|c| + log((1 + e^{−2κ|c|}) / 2)
        terms = (-1.5 * np.log(2 * np.pi * self.sigma**2) - d**2 / (2 * self.sigma**2) + log_vmf_normaliser(self.kappa)
                 + self.kappa * c + np.log1p(np.exp(-2 * self.kappa * c)) - np.log(2.0))  # fmt: skip
        top = np.full(len(x), -np.inf)
        np.maximum.at(top, k, terms)
        total = np.zeros(len(x))
        np.add.at(total, k, np.exp(terms - top[k]))
        hit = total > 0
        out[hit] = top[hit] + np.log(total[hit]) - np.log(len(self.points))
        return out

    def sample(self, count: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """``count`` draws (x, n) from q: a kernel at random, its Gaussian, one of its two vMFs (Wood's method)."""
        j = rng.integers(0, len(self.points), count)
        x = self.points[j] + rng.normal(0.0, self.sigma, (count, 3))
        mu = self.normals[j] * np.where(rng.random(count) < 0.5, 1.0, -1.0)[:, None]
        return x, sample_vmf(mu, self.kappa, rng)


def sample_vmf(mu: np.ndarray, kappa: float, rng: np.random.Generator) -> np.ndarray:
    """(K, 3) draws from vMF(·; μ_k, κ) on S² (Wood 1994: w by inversion, then a uniform direction ⊥ μ)."""
    u = rng.random(len(mu))
    w = 1.0 + np.log(u + (1.0 - u) * np.exp(-2.0 * kappa)) / kappa
    v = rng.normal(size=mu.shape)
    v -= (v * mu).sum(1, keepdims=True) * mu
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return w[:, None] * mu + np.sqrt(np.maximum(1.0 - w**2, 0.0))[:, None] * v


def gripper_constraint(
    prototype: SurfaceDensity, poses: np.ndarray, samples: tuple[np.ndarray, np.ndarray]
) -> np.ndarray:
    """(P,) eq. 58's Monte-Carlo estimate of f_g at each (4, 4) pose: the mean of v(x⁻¹ w_k) over w_k ~ q.

    Only the samples within reach of the prototype's kernels at a pose can contribute; the others
    are counted as zeros without being evaluated.
    """
    x, n = samples
    reach = float(np.linalg.norm(prototype.points, axis=1).max()) + 5.0 * prototype.sigma
    tree = cKDTree(x)
    out = np.zeros(len(poses))
    for i, pose in enumerate(poses):
        near = np.asarray(tree.query_ball_point(pose[:3, 3], reach), dtype=np.int64)
        if not len(near):
            continue
        rotation, shift = pose[:3, :3], pose[:3, 3]
        values = np.exp(prototype.log_density((x[near] - shift) @ rotation, n[near] @ rotation))
        out[i] = float(values.sum()) / len(x)
    return out


def grasp_frames(grasps: Grasps) -> np.ndarray:
    """(G, 4, 4) the box frames of grasps (the prototype's gripper frame placed there)."""
    frames = np.tile(np.eye(4), (len(grasps), 1, 1))
    frames[:, :3, :3] = grasps.rotations()
    frames[:, :3, 3] = grasps.centre
    return frames
