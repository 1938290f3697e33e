"""Holistic transfer: task constraints on the main axis × gripper constraints of prototypes (thesis §5.j–5.m).

*Task constraint* (§5.k.1). A task's demonstrations are relative grasp positions u_i ∈ [0, 1] on
the main axis of their objects (the first principal axis of the segmented cloud, pointing up;
0 at the cloud's lowest extent, 1 at its highest; on a table, sought among the support normal
and the in-plane principal axes, :func:`main_axis`). The constraint is the mixture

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

import numba
import numpy as np
from scipy.spatial import cKDTree

from holigrasp.grasping.grasps import Grasps
from holigrasp.grasping.objects import principal_axes

TASK_SIGMA = 0.10 / 1.96  # 95 % of a component within ±10 % of the main axis
TRANSFER_TASKS = ("store", "pour", "shake")
SUPPORT_UP = np.array([0.0, 0.0, 1.0])  # the support frame's z: the table's normal
DENSE_KERNELS = 512  # a surface density with at most this many kernels is evaluated without a KD-tree
KERNEL_REACH = 3.0  # f_g leaves out position kernels beyond 3 σ (each below 1.1 % of its peak; 2.9 % of its mass)


class MainAxisError(ValueError):
    """The object has no clear main axis (its first two principal spreads are too alike)."""


def main_axis(points: np.ndarray, min_ratio: float, up: np.ndarray | None = None) -> tuple[np.ndarray, float, float]:
    """(unit axis, lowest and highest projection) of a cloud's main axis: its first principal axis.

    With ``up`` (the support plane's unit normal) the axis is sought among ``up`` and the principal
    axes of the cloud projected onto the plane — the choice for an object on a table. A partial view
    (one side and the top of a standing object) tilts the free principal axis towards the camera by
    up to 30° on the catalogue's shakers and jars, while the object's own axis is vertical or lies
    in the plane. An axis with a clear vertical component points up (:func:`principal_axes`).

    Raises
    ------
    MainAxisError
        If the spread along the main axis is less than ``min_ratio`` times the next largest one
        (a sphere, a cube).
    """
    centred = points - points.mean(0)
    if up is None:
        axes = principal_axes(points)
    else:
        up = np.asarray(up, dtype=float) / np.linalg.norm(up)
        flat = centred - np.outer(centred @ up, up)
        axes = np.vstack([up, principal_axes(flat)[:2]])
    spreads = (centred @ axes.T).std(0)
    order = np.argsort(-spreads, kind="stable")
    if spreads[order[0]] < min_ratio * spreads[order[1]]:
        raise MainAxisError(f"no clear main axis: principal spreads {spreads[order[0]]:.4f} and "
                            f"{spreads[order[1]]:.4f} m (ratio {spreads[order[0]] / spreads[order[1]]:.2f} < {min_ratio})")  # fmt: skip
    axis = axes[order[0]]
    along = points @ axis
    return axis, float(along.min()), float(along.max())


def relative_position(points: np.ndarray, centres: np.ndarray, min_ratio: float,
                      up: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """(G,) position of each centre on the cloud's main axis (:func:`main_axis`): 0 at its lowest extent, 1 at its highest."""
    axis, lo, hi = main_axis(points, min_ratio, up)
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

    def _terms(self, d2: np.ndarray, c: np.ndarray) -> np.ndarray:
        """One kernel's value at squared distance d2 and |normal · normal| c (before the 1/J).

        ½ [vMF(n; m) + vMF(n; −m)] = C(κ) cosh(κ m·n) = C(κ) e^{κc} (1 + e^{−2κc}) / 2, formed from
        logarithms and summed in linear space: a term's logarithm lies between −cutoff²/2 − κ +
        log C(κ) − 1.5 log(2πσ²) and κ + log C(κ) − 1.5 log(2πσ²), well inside float64's range for
        millimetre σ and κ up to a few hundred.
        """
        return np.exp(-1.5 * np.log(2 * np.pi * self.sigma**2) - d2 / (2 * self.sigma**2)
                      + log_vmf_normaliser(self.kappa) + self.kappa * c + np.log1p(np.exp(-2 * self.kappa * c))
                      - np.log(2.0))  # fmt: skip

    def density(self, x: np.ndarray, n: np.ndarray, cutoff: float = 5.0) -> np.ndarray:
        """(K,) q at positions x (K, 3) with unit normals n (K, 3); kernels beyond cutoff · σ_x left out.

        A density of at most :data:`DENSE_KERNELS` kernels (a prototype's box cloud) is evaluated
        against every kernel by a compiled loop (:func:`_dense_density`); a larger one through a KD-tree.
        """
        out = np.zeros(len(x))
        if not len(x):
            return out
        if len(self.points) <= DENSE_KERNELS:
            log_c = -1.5 * np.log(2 * np.pi * self.sigma**2) + log_vmf_normaliser(self.kappa) - np.log(2.0)
            sums = _dense_density(np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(n, dtype=np.float64),
                                  self.points, self.normals, self.sigma, self.kappa, (cutoff * self.sigma) ** 2, log_c)  # fmt: skip
            return sums / len(self.points)
        pairs = cKDTree(x).sparse_distance_matrix(self._tree, cutoff * self.sigma, output_type="ndarray")
        if not len(pairs):
            return out
        k, j, d = pairs["i"], pairs["j"], pairs["v"]
        terms = self._terms(d**2, np.abs((n[k] * self.normals[j]).sum(1)))
        return np.bincount(k, weights=terms, minlength=len(x)) / len(self.points)

    def log_density(self, x: np.ndarray, n: np.ndarray, cutoff: float = 5.0) -> np.ndarray:
        """(K,) log q (−inf where no kernel is within cutoff · σ_x)."""
        with np.errstate(divide="ignore"):
            return np.log(self.density(x, n, cutoff))

    def sample(self, count: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """``count`` draws (x, n) from q: a kernel at random, its Gaussian, one of its two vMFs (Wood's method)."""
        j = rng.integers(0, len(self.points), count)
        x = self.points[j] + rng.normal(0.0, self.sigma, (count, 3))
        mu = self.normals[j] * np.where(rng.random(count) < 0.5, 1.0, -1.0)[:, None]
        return x, sample_vmf(mu, self.kappa, rng)


@numba.njit(cache=True, nogil=True)
def _dense_density(x, n, points, normals, sigma, kappa, limit2, log_c):  # pragma: no cover - compiled
    """Σ_j of :meth:`SurfaceDensity._terms` at each (x_k, n_k), kernels with squared distance above limit2 skipped."""
    out = np.zeros(len(x))
    inv = 0.5 / sigma**2
    for k in range(len(x)):
        total = 0.0
        for j in range(len(points)):
            d2 = 0.0
            for a in range(3):
                diff = x[k, a] - points[j, a]
                d2 += diff * diff
            if d2 > limit2:
                continue
            c = abs(n[k, 0] * normals[j, 0] + n[k, 1] * normals[j, 1] + n[k, 2] * normals[j, 2])
            total += np.exp(log_c - d2 * inv + kappa * c + np.log1p(np.exp(-2.0 * kappa * c)))
        out[k] = total
    return out


def sample_vmf(mu: np.ndarray, kappa: float, rng: np.random.Generator) -> np.ndarray:
    """(K, 3) draws from vMF(·; μ_k, κ) on S² (Wood 1994: w by inversion, then a uniform direction ⊥ μ)."""
    u = rng.random(len(mu))
    w = 1.0 + np.log(u + (1.0 - u) * np.exp(-2.0 * kappa)) / kappa
    v = rng.normal(size=mu.shape)
    v -= (v * mu).sum(1, keepdims=True) * mu
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return w[:, None] * mu + np.sqrt(np.maximum(1.0 - w**2, 0.0))[:, None] * v


def gripper_constraint(prototype: SurfaceDensity, poses: np.ndarray, samples: tuple[np.ndarray, np.ndarray],
                       cutoff: float = KERNEL_REACH, chunk: int = 50_000) -> np.ndarray:  # fmt: skip
    """(P,) eq. 58's Monte-Carlo estimate of f_g at each (4, 4) pose: the mean of v(x⁻¹ w_k) over w_k ~ q.

    Only the samples within ``cutoff`` σ of the prototype's box cloud at a pose can contribute; the
    others are counted as zeros without being evaluated. The poses' samples go through the
    prototype's density together, about ``chunk`` at a time.
    """
    x, n = samples
    out = np.zeros(len(poses))
    if not len(poses):
        return out
    margin = cutoff * prototype.sigma
    half = np.abs(prototype.points).max(0) + margin  # the prototype's box, grown by the kernels' reach
    near = cKDTree(x).query_ball_point(poses[:, :3, 3], float(np.linalg.norm(half)))
    counts = np.array([len(v) for v in near])
    edges, total = [0], 0  # pose ranges holding about ``chunk`` samples each
    for i, count in enumerate(counts):
        if total and total + count > chunk:
            edges.append(i)
            total = 0
        total += count
    edges.append(len(poses))
    for start, stop in zip(edges[:-1], edges[1:], strict=True):
        if counts[start:stop].sum():
            pose = np.repeat(np.arange(start, stop), counts[start:stop])
            index = np.concatenate([np.asarray(v, dtype=np.int64) for v in near[start:stop]])
            rotation = poses[pose, :3, :3]
            local_x = np.einsum("kij,ki->kj", rotation, x[index] - poses[pose, :3, 3])  # Rᵀ (w − t)
            inside = (np.abs(local_x) <= half).all(1)
            local_n = np.einsum("kij,ki->kj", rotation[inside], n[index[inside]])
            values = prototype.density(local_x[inside], local_n, cutoff)
            out += np.bincount(pose[inside], weights=values, minlength=len(poses))
    return out / len(x)


def grasp_frames(grasps: Grasps) -> np.ndarray:
    """(G, 4, 4) the box frames of grasps (the prototype's gripper frame placed there)."""
    frames = np.tile(np.eye(4), (len(grasps), 1, 1))
    frames[:, :3, :3] = grasps.rotations()
    frames[:, :3, 3] = grasps.centre
    return frames


def extent_along(grasps: Grasps, axis: np.ndarray) -> np.ndarray:
    """(G,) m: the extent of each grasp's box along a unit ``axis`` — l_g of eq. 53 on the main axis."""
    sizes = grasps.box[:, [2, 0, 1]]  # along the frame's x (height), y (closing: width), z (approach: depth)
    return (np.abs(np.einsum("gij,i->gj", grasps.rotations(), axis)) * sizes).sum(1)


@dataclass(frozen=True)
class Choice:
    """The maximiser of eq. 56: prototype index, candidate pose index, f_t · f_g there, and how many (pose,
    prototype) pairs had f_g evaluated (the rest were pruned or infeasible)."""

    prototype: int
    candidate: int
    score: float
    evaluated: int


def task_mask(task_values: np.ndarray, prune: float) -> np.ndarray:
    """(C,) the poses §5.k.3 keeps: f_t positive and at least ``prune`` times its largest value."""
    values = np.asarray(task_values, dtype=float)
    return (values > 0) & (values >= prune * values.max()) if len(values) else np.zeros(0, bool)


def gripper_scores(prototypes: list[SurfaceDensity], frames: np.ndarray, samples: tuple[np.ndarray, np.ndarray],
                   evaluate: np.ndarray) -> np.ndarray:  # fmt: skip
    """(P, C) f_g of each prototype at each candidate frame where ``evaluate`` (P, C) is true, 0 elsewhere."""
    out = np.zeros(evaluate.shape)
    for i, prototype in enumerate(prototypes):
        keep = np.flatnonzero(evaluate[i])
        out[i, keep] = gripper_constraint(prototype, frames[keep], samples)
    return out


def best(task_values: np.ndarray, scores: np.ndarray, allowed: np.ndarray) -> Choice:
    """argmax of f_t · f_g over the ``allowed`` (P, C) pairs; ties to the lower prototype, then candidate."""
    product = np.where(allowed, np.asarray(task_values, dtype=float)[None, :] * scores, -np.inf)
    if not allowed.any():
        return Choice(-1, -1, -np.inf, 0)
    flat = int(np.argmax(product))  # row-major: the first maximum is the lowest prototype, then candidate
    i, c = divmod(flat, scores.shape[1])
    return Choice(i, c, float(product[i, c]), int(allowed.sum()))


def choose(task_values: np.ndarray | None, prototypes: list[SurfaceDensity], frames: np.ndarray,
           samples: tuple[np.ndarray, np.ndarray], prune: float, feasible: np.ndarray | None = None) -> Choice:  # fmt: skip
    """argmax over candidate poses and prototypes of f_t · f_g (eq. 56–58), f_g evaluated only where needed.

    ``task_values`` (C,) is f_t at each candidate; poses where it is below ``prune`` times its
    largest value are discarded before f_g is evaluated (:func:`task_mask`, §5.k.3). None: the
    gripper constraint alone (f_t ≡ 1, nothing pruned). ``feasible`` (P, C), optional: the pairs
    the hand can reach with that prototype's box at that frame (default all).
    """
    allowed = np.ones((len(prototypes), len(frames)), bool) if feasible is None else np.asarray(feasible, bool)
    values = np.ones(len(frames)) if task_values is None else np.asarray(task_values, dtype=float)
    if task_values is not None:
        allowed = allowed & task_mask(values, prune)[None, :]
    return best(values, gripper_scores(prototypes, frames, samples, allowed), allowed)
