"""Material scores: one-against-rest linear SVMs over Fisher vectors of local descriptors (thesis §4.b).

The thesis trains on labelled texture images from the Internet, encodes dense SIFT (VLFeat)
decorrelated by PCA as Fisher vectors (256 Gaussians; signed square root, l2 normalised),
adds a pretrained CNN, and uses the six one-against-rest SVM scores (glass, carton,
porcelain, metal, plastic, wood) as the feature. Here no pretrained network can be loaded,
and the training images are *rendered material patches*: fresh instances of catalogue shapes
(never the dataset's instances) made entirely of one material with its procedural texture, a
colour from the colours the catalogue uses for that material (as photographs of wood are mostly
brown), random light and a camera at capture distance, drawn from the features seed, never from
the captures. Nothing of the captures or their labels enters the classifier.

In place of the CNN, a second Fisher vector encodes *local colour statistics* on the same grid
(LCS: the mean and standard deviation of R, G and B in each of the 4 × 4 cells of the SIFT
window, 96 values), the descriptor Perronnin, Sánchez & Mensink (2010) pair with SIFT; the
two Fisher vectors are concatenated, SIFT's scaled by ``sift_weight`` (late fusion by a weighted
sum of the two linear kernels). Measured on 2026-12-15 with the default parameters otherwise
(the captures only report; the held-out patches choose):

=====================================  ===========================  ====================
classifier                             held-out patches             dominant material of
                                                                    the 264 captures
=====================================  ===========================  ====================
grey SIFT alone, 40 patches/material   45 %                         27 %
SIFT weight 0 / 0.25 / 0.5 / 1, 40     75 / 73 / 77 / 68 %          62 / 62 / 61 / 56 %
the same, 70 patches per material      81.0 / 81.0 / 81.9 / 81.9 %  61 / 62 / 64 / 58 %
=====================================  ===========================  ====================

0.5 wins on the patches at 40 and shares the best at 70 (the tie goes to the larger colour share).
Keeping only the windows wholly inside the (hole-filled) object mask did not help (60–63 %).

Fisher vector (Perronnin, Sánchez & Mensink 2010) of descriptors x_t, t = 1…T, under a
diagonal GMM (w_k, μ_k, σ_k): with posteriors γ_tk,

    G_μk = 1/(T √w_k)   Σ_t γ_tk (x_t − μ_k) / σ_k
    G_σk = 1/(T √(2w_k)) Σ_t γ_tk [((x_t − μ_k) / σ_k)² − 1]

concatenated (2·K·D values), signed-square-rooted and l2 normalised.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from pathlib import Path

import cv2
import numpy as np
from scipy.special import logsumexp
from sklearn.decomposition import PCA
from sklearn.mixture import GaussianMixture
from sklearn.svm import LinearSVC

from holigrasp.camera import Intrinsics, look_at, spherical_eye
from holigrasp.catalogue.catalogue import MATERIALS, Catalogue, PartSpec, sample_instance
from holigrasp.features.gradients import intensity
from holigrasp.parallel import parallel_map
from holigrasp.schema.features import MaterialParams
from holigrasp.seeding import rng_for
from holigrasp.sim.scene import Light, Scene

PATCH_DISTANCE_M = (0.5, 0.8)  # the capture distances of params.yaml render.camera
PATCH_FOCAL_PX = 525.0
PATCH_INDEX_OFFSET = 1000  # patch shapes are instances 1000+ of a category: never a dataset instance


def grid_keypoints(mask: np.ndarray, step: int) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) pixel coordinates of the ``step``-pixel grid points inside ``mask`` (H, W)."""
    rows, cols = np.nonzero(mask[::step, ::step])
    return rows * step, cols * step


def dense_sift(rgb: np.ndarray, mask: np.ndarray, step: int, size: float) -> np.ndarray:
    """(T, 128) float32 SIFT descriptors of the grey image at the :func:`grid_keypoints` inside ``mask``."""
    grey = np.clip(intensity(rgb) * 255.0, 0, 255).astype(np.uint8)
    keypoints = [cv2.KeyPoint(float(c), float(r), size) for r, c in zip(*grid_keypoints(mask, step), strict=True)]
    if not keypoints:
        return np.zeros((0, 128), dtype=np.float32)
    _, descriptors = cv2.SIFT_create().compute(grey, keypoints)
    return np.zeros((0, 128), np.float32) if descriptors is None else descriptors.astype(np.float32)


def local_colour_statistics(rgb: np.ndarray, mask: np.ndarray, step: int, size: float) -> np.ndarray:
    """(T, 96) float32 LCS descriptors (Perronnin et al. 2010) at the :func:`grid_keypoints` inside ``mask``.

    Around a keypoint (r, c) the window of 4 × 4 cells of side s = round(size / 4) pixels spans rows
    r − 2s … r + 2s − 1 (and columns alike), the image edge-replicated beyond its border; per cell, in
    row-major order, the mean of R, G and B (0…1), then their standard deviations (population): cell-major,
    6 values a cell. Sums come from a summed-area table, so a descriptor costs the same at any size.
    """
    rows, cols = grid_keypoints(mask, step)
    side = max(1, int(round(size / 4)))
    pad = 2 * side
    image = np.pad(rgb.astype(np.float64) / 255.0, ((pad, pad), (pad, pad), (0, 0)), mode="edge")
    table = np.zeros((image.shape[0] + 1, image.shape[1] + 1, 6))
    table[1:, 1:] = np.concatenate([image, image**2], axis=2).cumsum(0).cumsum(1)
    offsets = side * np.arange(4) - 2 * side + pad  # top-left corner of each cell row (column) in the padded image
    r0 = (rows[:, None] + offsets)[:, :, None]  # (T, 4, 1)
    c0 = (cols[:, None] + offsets)[:, None, :]  # (T, 1, 4)
    sums = (table[r0 + side, c0 + side] - table[r0, c0 + side] - table[r0 + side, c0] + table[r0, c0]) / side**2
    mean, square = sums[..., :3], sums[..., 3:]
    std = np.sqrt(np.maximum(square - mean**2, 0.0))
    return np.concatenate([mean, std], axis=-1).reshape(len(rows), 96).astype(np.float32)


def fisher_vector(x: np.ndarray, weights: np.ndarray, means: np.ndarray, variances: np.ndarray) -> np.ndarray:
    """Improved Fisher vector (2·K·D,) of descriptors (T, D) under a diagonal GMM; zeros if T = 0."""
    k, d = means.shape
    if len(x) == 0:
        return np.zeros(2 * k * d)
    sigma = np.sqrt(variances)
    z = (x[:, None, :] - means[None]) / sigma[None]  # (T, K, D)
    log_p = np.log(weights) - 0.5 * (np.log(2 * np.pi * variances).sum(1) + (z**2).sum(2))
    gamma = np.exp(log_p - logsumexp(log_p, axis=1, keepdims=True))
    t = len(x)
    g_mu = np.einsum("tk,tkd->kd", gamma, z) / (t * np.sqrt(weights))[:, None]
    g_sigma = np.einsum("tk,tkd->kd", gamma, z**2 - 1) / (t * np.sqrt(2 * weights))[:, None]
    fv = np.concatenate([g_mu.ravel(), g_sigma.ravel()])
    fv = np.sign(fv) * np.sqrt(np.abs(fv))
    norm = np.linalg.norm(fv)
    return fv / norm if norm > 0 else fv


@dataclass(frozen=True)
class FisherEncoder:
    """One local descriptor's encoding: whitened PCA, then the Fisher vector under a diagonal GMM."""

    pca_mean: np.ndarray
    pca_components: np.ndarray
    pca_scale: np.ndarray
    gmm_weights: np.ndarray
    gmm_means: np.ndarray
    gmm_variances: np.ndarray

    def encode(self, descriptors: np.ndarray) -> np.ndarray:
        """(2·K·P,) Fisher vector of (T, D) descriptors (zeros if T = 0)."""
        reduced = (descriptors - self.pca_mean) @ self.pca_components.T / self.pca_scale
        return fisher_vector(reduced, self.gmm_weights, self.gmm_means, self.gmm_variances)

    @classmethod
    def fit(cls, descriptors: list[np.ndarray], n_pca: int, n_gmm: int, seed: int, name: str) -> FisherEncoder:
        """PCA (at most ``n_pca`` components) and GMM on at most 50,000 descriptors pooled from the images."""
        pooled = np.vstack(descriptors)
        rng = rng_for(seed, "material-fit", name)
        sample = pooled[rng.choice(len(pooled), min(len(pooled), 50_000), replace=False)]
        pca = PCA(n_components=min(n_pca, sample.shape[1]), random_state=seed).fit(sample)
        scale = np.sqrt(pca.explained_variance_)
        gmm = GaussianMixture(n_gmm, covariance_type="diag", random_state=seed, reg_covar=1e-4)
        gmm.fit(pca.transform(sample) / scale)
        return cls(pca.mean_, pca.components_, scale, gmm.weights_, gmm.means_, gmm.covariances_)


ENCODERS = ("sift", "colour")  # the two Fisher vectors, in the order they are concatenated


@dataclass(frozen=True)
class MaterialClassifier:
    """Dense SIFT and LCS → one Fisher vector each → linear SVM scores, in :data:`MATERIALS` order."""

    sift: FisherEncoder
    colour: FisherEncoder
    sift_weight: float
    svm_coef: np.ndarray  # (6, dimension of encode), rows in MATERIALS order
    svm_intercept: np.ndarray
    step: int
    size: float

    def encode(self, rgb: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """The two Fisher vectors of the masked image region, SIFT's scaled by ``sift_weight``."""
        return np.concatenate([
            self.sift_weight * self.sift.encode(dense_sift(rgb, mask, self.step, self.size)),
            self.colour.encode(local_colour_statistics(rgb, mask, self.step, self.size)),
        ])  # fmt: skip

    def scores(self, rgb: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """(6,) SVM decision values of the masked image region, in :data:`MATERIALS` order."""
        return self.svm_coef @ self.encode(rgb, mask) + self.svm_intercept

    def save(self, path) -> None:
        """NPZ of every array; an encoder's fields are prefixed with its name (``sift_pca_mean``, …)."""
        arrays = {f"{name}_{k}": v for name in ENCODERS for k, v in getattr(self, name).__dict__.items()}
        arrays.update({k: np.asarray(v) for k, v in self.__dict__.items() if k not in ENCODERS})
        np.savez(path, **arrays)

    @classmethod
    def load(cls, path: Path) -> MaterialClassifier:
        with np.load(path, allow_pickle=False) as data:
            values = {k: (data[k].item() if data[k].ndim == 0 else data[k]) for k in data.files}
        parts = [f.name for f in fields(FisherEncoder)]
        encoders = {name: FisherEncoder(**{p: values.pop(f"{name}_{p}") for p in parts}) for name in ENCODERS}
        return cls(**encoders, **values)


def material_palette(catalogue: Catalogue, material: str) -> list[str]:
    """The colours the catalogue gives parts of ``material`` (what such objects look like)."""
    names = set()
    for category in catalogue.categories.values():
        for part in category.parts.values():
            materials = [part.material] if isinstance(part.material, str) else part.material
            if material in materials and part.palette:
                names.update(part.palette)
    return sorted(names) or sorted(catalogue.colours)


def render_patch(material: str, index: int, catalogue: Catalogue, params: MaterialParams, seed: int):
    """One training patch: (rgb (P, P, 3), mask (P, P)) of an object made entirely of ``material``.

    The shape is a fresh instance of a random catalogue category (index 1000 + ``index``,
    with the features seed, so never one of the dataset's instances), every part of it
    given ``material`` and a colour of that material's palette.
    """
    rng = rng_for(seed, "material-patch", material, str(index))
    palette = material_palette(catalogue, material)
    category = sorted(catalogue.categories)[int(rng.integers(len(catalogue.categories)))]
    shape_source = sample_instance(catalogue, category, PATCH_INDEX_OFFSET + index, seed)
    parts = tuple(
        PartSpec(p.part_id, p.name, material, catalogue.colours[palette[int(rng.integers(len(palette)))]])
        for p in shape_source.parts
    )
    instance = replace(shape_source, parts=parts)
    size = params.patch_px
    intr = Intrinsics.tiny_renderer(size, size, PATCH_FOCAL_PX)
    yaw = rng.uniform(0, 2 * np.pi)
    with Scene(1 / 240) as scene:
        scene.add_support((128, 128, 128), "speckle", rng)
        scene.add_object(instance, catalogue.materials, np.array([0, 0, np.sin(yaw / 2), np.cos(yaw / 2)]), rng)
        lo, hi = scene.object_bounds()
        eye = spherical_eye((lo + hi) / 2, rng.uniform(*PATCH_DISTANCE_M), rng.uniform(25, 60), rng.uniform(0, 360))
        el, az = np.radians(rng.uniform(30, 80)), rng.uniform(0, 2 * np.pi)
        light = Light((np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)),
                      rng.uniform(0.35, 0.6), rng.uniform(0.4, 0.7), rng.uniform(0.05, 0.4), bool(rng.random() < 0.5))  # fmt: skip
        frame = scene.render(intr, look_at(eye, (lo + hi) / 2), 0.1, 6.0, light)
    return frame.rgb, frame.part_ids > 0


def _render_patch_job(job: tuple[str, int, Catalogue, MaterialParams, int]) -> tuple[np.ndarray, np.ndarray]:
    return render_patch(*job)


def train_material_classifier(
    catalogue: Catalogue, params: MaterialParams, seed: int, workers: int = 1, progress: bool = False
) -> tuple[MaterialClassifier, float]:
    """Fit on rendered patches; return the classifier and its accuracy on held-out patches (1 in 4).

    The encoders and the SVMs see only the other three quarters of the patches. The patches are
    rendered in ``workers`` processes; each depends only on (material, index, seed), so the result does not.
    """
    names = [(m, i) for m in MATERIALS for i in range(params.patches_per_material)]
    rendered = parallel_map(_render_patch_job, [(m, i, catalogue, params, seed) for m, i in names], workers,
                            "material patches", progress)  # fmt: skip
    patches = [(m, patch) for (m, _), patch in zip(names, rendered, strict=True)]
    step, size = params.sift_step_px, params.sift_size_px
    labels = np.array([MATERIALS.index(m) for m, _ in patches])
    held_out = np.arange(len(patches)) % 4 == 3
    encoders = {}
    for name, describe in (("sift", dense_sift), ("colour", local_colour_statistics)):
        descriptors = [describe(rgb, mask, step, size) for _, (rgb, mask) in patches]
        encoders[name] = FisherEncoder.fit([d for d, h in zip(descriptors, held_out, strict=True) if not h],
                                           params.pca_components, params.gmm_components, seed, name)  # fmt: skip
    dimension = sum(2 * e.gmm_means.size for e in encoders.values())
    partial = MaterialClassifier(**encoders, sift_weight=params.sift_weight,
                                 svm_coef=np.zeros((len(MATERIALS), dimension)), svm_intercept=np.zeros(len(MATERIALS)),
                                 step=step, size=size)  # fmt: skip
    vectors = np.stack([partial.encode(rgb, mask) for _, (rgb, mask) in patches])
    svm = LinearSVC(C=params.svm_c, random_state=seed, max_iter=20_000).fit(vectors[~held_out], labels[~held_out])
    order = [list(svm.classes_).index(i) for i in range(len(MATERIALS))]
    classifier = replace(partial, svm_coef=svm.coef_[order], svm_intercept=svm.intercept_[order])
    predicted = np.argmax(vectors[held_out] @ classifier.svm_coef.T + classifier.svm_intercept, axis=1)
    return classifier, float((predicted == labels[held_out]).mean())
