"""Grasp semantics: prototypical grasps from the shapes their boxes hold (thesis §5.a–5.d, Detry et al.).

A grasp is the point cloud its box holds, in the gripper frame (x = closing × approach, y =
closing, z = approach, origin the box centre), with its gripper configuration. Two clouds P and Q
are compared through their kernel density estimates φ(x) = 1/|P| Σ_p N(x; p, σ² I):

    s*(P, Q) = ⟨φ_P, φ_Q⟩ = ∫ φ_P(x) φ_Q(x) dx                                     (eq. 45)
             = 1/(|P| |Q|) Σ_p Σ_q N(p; q, 2σ² I)                 (closed form: Gaussians convolve)
             = 1/(|P| |Q|) Σ_p Σ_q (4πσ²)^(−3/2) exp(−‖p − q‖² / 4σ²),

and normalised, s(P, Q) = s*(P, Q) / √(s*(P, P) s*(Q, Q)), so a cloud's similarity with itself is 1
(the normalised inner product of two densities, ≤ 1 by Cauchy–Schwarz). :func:`kde_inner_product`
computes the closed form with a KD-tree, keeping only point pairs closer than ``cutoff`` · √2 σ (the
terms left out are below exp(−cutoff²/2)). For the N × N × l comparisons of a whole grasp set the
integral is evaluated on a grid instead (:class:`DensityGrid`): each φ is evaluated exactly at the
nodes of a regular grid of spacing h ≤ σ (separably, one matrix product per cloud), and
⟨φ_P, φ_Q⟩ ≈ h³ Σ_g φ_P(g) φ_Q(g), so the whole similarity matrix is a few matrix products
(tested against the closed form).

Eq. 46 compares over l poses: the dissimilarity is

    d(P, Q) = (1 − max_i s(T_i P, Q))^p,                                              (eq. 46)

the T_i rotations about the approach axis and translations along it. Two routes cluster the grasps:

* **Detry et al.**: K = exp(−d / σ_K), kernel PCA of K, normalized cuts on the graph over the kPCA
  embedding (spectral clustering of a precomputed RBF affinity of embedding distances); the
  prototype of a cluster is its member nearest the cluster mean in the embedding.
* **CGPLVM** (§5.c.3): the Gram matrix K projected to 20 dimensions by its eigendecomposition
  (K = V Λ Vᵀ, Y = V √Λ, the SVD route of the thesis's footnote), then
  :class:`holigrasp.gplvm.CGPLVM` with a 2-dimensional latent space and 3 or 5 clusters; the
  prototype is the member nearest each cluster's centre in the latent space.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation
from sklearn.cluster import SpectralClustering
from sklearn.decomposition import KernelPCA

from holigrasp.gplvm.cgplvm import CGPLVM
from holigrasp.grasping.grasps import Grasps, box_masks


def box_cloud(points: np.ndarray, normals: np.ndarray, grasps: Grasps, index: int, mask: np.ndarray,
              max_points: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The points and normals of grasp ``index``'s box (``mask``) in its gripper frame, at most ``max_points`` (seeded)."""
    rotation = grasps.rotations()[index]
    local, local_normals = (points[mask] - grasps.centre[index]) @ rotation, normals[mask] @ rotation
    if len(local) > max_points:
        keep = np.sort(rng.choice(len(local), max_points, replace=False))
        local, local_normals = local[keep], local_normals[keep]
    return local, local_normals


def kde_inner_product(P: np.ndarray, Q: np.ndarray, sigma: float, cutoff: float = 6.0) -> float:
    """⟨φ_P, φ_Q⟩ of eq. 45 by its closed form (module docstring), pairs beyond cutoff · √2 σ left out."""
    width = np.sqrt(2.0) * sigma
    pairs = cKDTree(P).sparse_distance_matrix(cKDTree(Q), cutoff * width, output_type="ndarray")
    total = float(np.exp(-(pairs["v"] ** 2) / (2 * width**2)).sum()) if len(pairs) else 0.0
    return total / (len(P) * len(Q) * (2 * np.pi * width**2) ** 1.5)


def similarity(P: np.ndarray, Q: np.ndarray, sigma: float) -> float:
    """s(P, Q): eq. 45 normalised so that s(P, P) = 1."""
    return kde_inner_product(P, Q, sigma) / np.sqrt(kde_inner_product(P, P, sigma) * kde_inner_product(Q, Q, sigma))


def pose_set(rotations: int, translations_m: list[float]) -> list[tuple[np.ndarray, np.ndarray]]:
    """The T_i of eq. 46: ``rotations`` equal turns about the approach (z) times shifts along it."""
    out = []
    for k in range(rotations):
        rot = Rotation.from_rotvec([0.0, 0.0, 2 * np.pi * k / rotations]).as_matrix()
        for t in translations_m:
            out.append((rot, np.array([0.0, 0.0, t])))
    return out


@dataclass(frozen=True)
class DensityGrid:
    """A regular grid over the gripper frame on which KDEs are evaluated (module docstring).

    half_extent (3,) m: the grid covers ±half_extent; spacing m; sigma m: the KDE's kernel width.
    """

    half_extent: tuple[float, float, float]
    spacing: float
    sigma: float

    def axes(self) -> list[np.ndarray]:
        return [np.arange(-h, h + 1e-12, self.spacing) for h in self.half_extent]

    def evaluate(self, cloud: np.ndarray) -> np.ndarray:
        """(V,) float32: φ of ``cloud`` at every grid node (exact, separable in x, y, z)."""
        gx, gy, gz = (np.exp(-((a[None, :] - cloud[:, i : i + 1]) ** 2) / (2 * self.sigma**2))
                      for i, a in enumerate(self.axes()))  # fmt: skip
        norm = len(cloud) * (2 * np.pi * self.sigma**2) ** 1.5
        yz = (gy[:, :, None] * gz[:, None, :]).reshape(len(cloud), -1)
        return ((gx.T @ yz).ravel() / norm).astype(np.float32)


def similarity_matrix(clouds: list[np.ndarray], grid: DensityGrid, poses: list[tuple[np.ndarray, np.ndarray]],
                      chunk: int = 256) -> np.ndarray:  # fmt: skip
    """(N, N) max over ``poses`` of s(T_i P, Q) for every pair (eq. 45–46, on ``grid``), symmetrised."""
    base = np.stack([grid.evaluate(c) for c in clouds])  # (N, V)
    norms = np.sqrt(np.maximum((base.astype(np.float64) ** 2).sum(1), 1e-300))
    best = np.full((len(clouds), len(clouds)), -np.inf)
    for rotation, shift in poses:
        for start in range(0, len(clouds), chunk):
            moved = np.stack([grid.evaluate(c @ rotation.T + shift) for c in clouds[start : start + chunk]])
            block = (moved.astype(np.float64) @ base.T.astype(np.float64)) / norms[start : start + chunk, None] / norms
            best[start : start + chunk] = np.maximum(best[start : start + chunk], block)
    best = np.clip(0.5 * (best + best.T), 0.0, 1.0)
    np.fill_diagonal(best, 1.0)
    return best


def dissimilarity_kernel(similarities: np.ndarray, power: float, sigma_k: float) -> np.ndarray:
    """K = exp(−d / σ_K) with d = (1 − s)^p (eq. 46 and Detry's RBF)."""
    return np.exp(-((1.0 - similarities) ** power) / sigma_k)


def nearest_to_centres(points: np.ndarray, labels: np.ndarray, centres: np.ndarray | None = None,
                       rtol: float = 1e-9) -> np.ndarray:  # fmt: skip
    """Per cluster (in label order), the index of the member nearest its centre (default: the members' mean).

    Members within ``rtol`` × (the cluster's largest distance) of the nearest are tied, and the earliest wins: the
    mean of a two-member cluster is equally far from both, and which one rounding puts nearer follows the last bits
    of the embedding, which differed by 1e-15 between two runs of the prototypes stage in a parallel test run (one
    ran one BLAS thread, after a Dask LocalCluster had left OPENBLAS_NUM_THREADS=1 in its test worker's environment,
    since fixed in :mod:`holigrasp.parallel`) — a bare argmin picked one member in one run and the other in the next.
    """
    out = []
    for c in np.unique(labels):
        members = np.flatnonzero(labels == c)
        centre = points[members].mean(0) if centres is None else centres[c]
        distance = np.linalg.norm(points[members] - centre, axis=1)
        tied = distance <= distance.min() + rtol * distance.max()
        out.append(int(members[np.flatnonzero(tied)[0]]))
    return np.array(out, dtype=int)


def detry_route(
    K: np.ndarray, n_clusters: int, components: int, seed: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Kernel PCA of K, normalized cuts on the embedding's RBF graph: (labels, embedding (N, c), prototypes)."""
    embedding = KernelPCA(n_components=min(components, len(K) - 1), kernel="precomputed",
                          random_state=seed).fit_transform(K)  # fmt: skip
    dist2 = ((embedding[:, None, :] - embedding[None, :, :]) ** 2).sum(2)
    scale = np.median(dist2[dist2 > 0]) if (dist2 > 0).any() else 1.0
    affinity = np.exp(-dist2 / scale)
    labels = SpectralClustering(n_clusters=n_clusters, affinity="precomputed", assign_labels="discretize",
                                random_state=seed).fit_predict(affinity)  # fmt: skip
    return labels, embedding, nearest_to_centres(embedding, labels)


def gram_projection(K: np.ndarray, dims: int) -> np.ndarray:
    """(N, dims): the Gram matrix's leading eigenvectors scaled by √eigenvalue (the thesis's SVD route)."""
    values, vectors = np.linalg.eigh(0.5 * (K + K.T))
    order = np.argsort(values)[::-1][:dims]
    return vectors[:, order] * np.sqrt(np.maximum(values[order], 0.0))


@dataclass(frozen=True)
class CgplvmSettings:
    """The CGPLVM route's knobs (``prototypes.cgplvm`` in params.yaml)."""

    dims: int
    inducing_per_cluster: int
    beta: float
    n_restarts: int
    max_iter: int


def cgplvm_route(K: np.ndarray, n_clusters: int, settings: CgplvmSettings, seed: int):
    """The Gram matrix projected by :func:`gram_projection`, then CGPLVM (2-D latent): (labels, latent, prototypes).

    The projection is scaled to unit overall variance (the GP-LVM's kernel starts at ℓ = 1).
    """
    Y = gram_projection(K, settings.dims)
    Y = (Y - Y.mean(0)) / max(float(Y.std()), 1e-12)
    model = CGPLVM(n_clusters, n_components=2, n_inducing=settings.inducing_per_cluster * n_clusters,
                   beta=settings.beta, n_restarts=settings.n_restarts, max_iter=settings.max_iter,
                   random_state=seed).fit(Y)  # fmt: skip
    centres = np.stack([model.inducing_[model.inducing_clusters_ == c].mean(0)
                        for c in range(int(model.inducing_clusters_.max()) + 1)])  # fmt: skip
    return model.labels_, model.latent_, nearest_to_centres(model.latent_, model.labels_, centres)


def fit_to_object(prototypes: list[np.ndarray], boxes: np.ndarray, points: np.ndarray, normals: np.ndarray,
                  candidates: Grasps,
                  grid: DensityGrid, poses: list[tuple[np.ndarray, np.ndarray]], max_points: int,
                  rng: np.random.Generator) -> tuple[int, int, float]:  # fmt: skip
    """The best (prototype, candidate, similarity) of fitting each prototype at each candidate pose of an object.

    A prototype (its box cloud, gripper frame; its box ``boxes[i]``) placed at a candidate's frame
    holds the object's points in that box; eq. 46 compares the two clouds over ``poses`` (the
    prototype moved, which by the set's symmetry equals moving the candidate).
    """
    best = (-1, -1, -np.inf)
    for i, (cloud, box) in enumerate(zip(prototypes, boxes, strict=True)):
        placed = Grasps(candidates.centre, candidates.approach, candidates.closing, np.tile(box, (len(candidates), 1)))
        moved = np.stack([grid.evaluate(cloud @ rotation.T + shift) for rotation, shift in poses]).astype(np.float64)
        moved /= np.linalg.norm(moved, axis=1, keepdims=True)
        for c, mask in enumerate(box_masks(points, placed)):
            if mask.sum() < 3:
                continue
            held = grid.evaluate(box_cloud(points, normals, placed, c, mask, max_points, rng)[0]).astype(np.float64)
            score = float((moved @ held).max() / max(np.linalg.norm(held), 1e-300))
            if score > best[2]:
                best = (i, c, score)
    return best
