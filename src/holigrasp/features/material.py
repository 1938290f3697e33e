"""Material scores: one-against-rest linear SVMs over Fisher vectors of dense SIFT (thesis §4.b).

The thesis trains on labelled texture images from the Internet, encodes dense SIFT (VLFeat)
decorrelated by PCA as Fisher vectors (256 Gaussians; signed square root, l2 normalised),
adds a pretrained CNN, and uses the six one-against-rest SVM scores (glass, carton,
porcelain, metal, plastic, wood) as the feature. Here no pretrained network can be loaded,
so the feature is the Fisher-vector part only, and the training images are *rendered
material patches*: fresh instances of catalogue shapes (never the dataset's instances) made
entirely of one material with its procedural texture, a colour from the colours the catalogue
uses for that material (as photographs of wood are mostly brown), random light and a camera
at capture distance, drawn from the features seed, never from the captures. Nothing of the
captures or their labels enters the classifier.

Fisher vector (Perronnin, Sánchez & Mensink 2010) of descriptors x_t, t = 1…T, under a
diagonal GMM (w_k, μ_k, σ_k): with posteriors γ_tk,

    G_μk = 1/(T √w_k)   Σ_t γ_tk (x_t − μ_k) / σ_k
    G_σk = 1/(T √(2w_k)) Σ_t γ_tk [((x_t − μ_k) / σ_k)² − 1]

concatenated (2·K·D values), signed-square-rooted and l2 normalised.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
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
from holigrasp.schema.features import MaterialParams
from holigrasp.seeding import rng_for
from holigrasp.sim.scene import Light, Scene

PATCH_DISTANCE_M = (0.5, 0.8)  # the capture distances of params.yaml render.camera
PATCH_FOCAL_PX = 525.0
PATCH_INDEX_OFFSET = 1000  # patch shapes are instances 1000+ of a category: never a dataset instance


def dense_sift(rgb: np.ndarray, mask: np.ndarray, step: int, size: float) -> np.ndarray:
    """(T, 128) float32 SIFT descriptors on a ``step``-pixel grid inside ``mask``."""
    grey = np.clip(intensity(rgb) * 255.0, 0, 255).astype(np.uint8)
    rows, cols = np.nonzero(mask[::step, ::step])
    keypoints = [cv2.KeyPoint(float(c * step), float(r * step), size) for r, c in zip(rows, cols, strict=True)]
    if not keypoints:
        return np.zeros((0, 128), dtype=np.float32)
    _, descriptors = cv2.SIFT_create().compute(grey, keypoints)
    return np.zeros((0, 128), np.float32) if descriptors is None else descriptors.astype(np.float32)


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
class MaterialClassifier:
    """PCA → GMM Fisher vector → linear SVM scores, in :data:`MATERIALS` order."""

    pca_mean: np.ndarray
    pca_components: np.ndarray
    pca_scale: np.ndarray
    gmm_weights: np.ndarray
    gmm_means: np.ndarray
    gmm_variances: np.ndarray
    svm_coef: np.ndarray  # (6, 2KD), rows in MATERIALS order
    svm_intercept: np.ndarray
    step: int
    size: float

    def encode(self, rgb: np.ndarray, mask: np.ndarray) -> np.ndarray:
        sift = dense_sift(rgb, mask, self.step, self.size)
        reduced = (sift - self.pca_mean) @ self.pca_components.T / self.pca_scale
        return fisher_vector(reduced, self.gmm_weights, self.gmm_means, self.gmm_variances)

    def scores(self, rgb: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """(6,) SVM decision values of the masked image region, in :data:`MATERIALS` order."""
        return self.svm_coef @ self.encode(rgb, mask) + self.svm_intercept

    def save(self, path: Path) -> None:
        arrays = {k: np.asarray(v) for k, v in self.__dict__.items()}
        np.savez(path, **arrays)

    @classmethod
    def load(cls, path: Path) -> MaterialClassifier:
        with np.load(path, allow_pickle=False) as data:
            return cls(**{k: (data[k].item() if data[k].ndim == 0 else data[k]) for k in data.files})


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


def train_material_classifier(
    catalogue: Catalogue, params: MaterialParams, seed: int
) -> tuple[MaterialClassifier, float]:
    """Fit on rendered patches; return the classifier and its accuracy on held-out patches (1 in 4)."""
    patches = [
        (m, render_patch(m, i, catalogue, params, seed)) for m in MATERIALS for i in range(params.patches_per_material)
    ]
    sift = [dense_sift(rgb, mask, params.sift_step_px, params.sift_size_px) for _, (rgb, mask) in patches]
    labels = np.array([MATERIALS.index(m) for m, _ in patches])
    held_out = np.array([i % 4 == 3 for i in range(len(patches))])
    pooled = np.vstack([s for s, h in zip(sift, held_out, strict=True) if not h])
    rng = rng_for(seed, "material-fit")
    sample = pooled[rng.choice(len(pooled), min(len(pooled), 50_000), replace=False)]
    pca = PCA(n_components=params.pca_components, random_state=seed).fit(sample)
    scale = np.sqrt(pca.explained_variance_)
    reduced = pca.transform(sample) / scale
    gmm = GaussianMixture(params.gmm_components, covariance_type="diag", random_state=seed, reg_covar=1e-4).fit(reduced)
    partial = MaterialClassifier(pca.mean_, pca.components_, scale, gmm.weights_, gmm.means_, gmm.covariances_,
                                 np.zeros((len(MATERIALS), 1)), np.zeros(len(MATERIALS)), params.sift_step_px,
                                 params.sift_size_px)  # fmt: skip
    vectors = np.stack([partial.encode(rgb, mask) for _, (rgb, mask) in patches])
    svm = LinearSVC(C=params.svm_c, random_state=seed, max_iter=20_000).fit(vectors[~held_out], labels[~held_out])
    order = [list(svm.classes_).index(i) for i in range(len(MATERIALS))]
    classifier = MaterialClassifier(
        **{**partial.__dict__, "svm_coef": svm.coef_[order], "svm_intercept": svm.intercept_[order]}
    )
    predicted = np.argmax(vectors[held_out] @ classifier.svm_coef.T + classifier.svm_intercept, axis=1)
    return classifier, float((predicted == labels[held_out]).mean())
