"""The ``features`` section: the stacked object features and the material classifier."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from holigrasp.schema.base import NonNeg, Section


class MaterialParams(Section):
    """Material classifier: dense SIFT and local colour statistics → PCA → GMM Fisher vectors → one-vs-rest linear
    SVMs (:mod:`holigrasp.features.material`)."""

    patches_per_material: int = Field(ge=4, le=10000)
    patch_px: int = Field(ge=32, le=512)
    sift_step_px: int = Field(ge=2, le=64)
    sift_size_px: float = Field(gt=0.0, le=64.0)
    pca_components: int = Field(ge=2, le=128)
    gmm_components: int = Field(ge=1, le=512)
    sift_weight: float = Field(ge=0.0, le=10.0)
    svm_c: float = Field(gt=0.0)


class FeatureParams(Section):
    """The ``features`` stage: the stacked object features of thesis §4.b / §4.e.1."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    ransac_iterations: int = Field(ge=10, le=100000)
    ransac_distance_m: float = Field(gt=0.0, le=0.1)
    ransac_max_points: int = Field(ge=50)
    histogram_bins: int = Field(ge=2, le=256)
    gradient_sigma_px: float = Field(gt=0.0, le=10.0)
    gradient_max: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=3, max_length=3)
    felzenszwalb_scale: float = Field(gt=0.0)
    felzenszwalb_sigma: NonNeg
    felzenszwalb_min_size: int = Field(ge=1)
    fpfh_radii_m: list[Annotated[float, Field(gt=0.0, le=0.5)]] = Field(min_length=1)
    fpfh_max_nn: int = Field(ge=5, le=10000)
    fpfh_voxel_fraction: float = Field(gt=0.0, le=1.0)
    fpfh_words: int = Field(ge=2, le=1000)
    hog_cell_px: int = Field(ge=4, le=64)
    hog_words: int = Field(ge=2, le=1000)
    codebook_samples: int = Field(ge=100)
    material: MaterialParams
