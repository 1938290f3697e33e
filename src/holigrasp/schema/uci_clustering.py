"""The ``uci_clustering`` section."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from holigrasp.schema.base import Section


class ClusteringParams(Section):
    """The ``uci_clustering`` stage: CGPLVM against GP-LVM and scikit-learn clustering (thesis §3.l, Tables 0.7-0.8)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    datasets: list[Literal["iris", "wine", "vowel", "balance"]] = Field(min_length=1)
    splits: int = Field(ge=1, le=1000)
    cv_folds: int = Field(ge=2, le=20)
    unlabelled_cv_folds: int = Field(ge=1, le=20)
    standardise_grid: list[bool] = Field(min_length=1)
    pca_grid: list[Annotated[int, Field(ge=0, le=20)]] = Field(min_length=1)
    latent_grid: list[Annotated[int, Field(ge=2, le=20)]] = Field(min_length=1)
    inducing_per_cluster: list[Annotated[int, Field(ge=1, le=20)]] = Field(min_length=1)
    beta_grid: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=1)
    ap_damping: list[Annotated[float, Field(ge=0.5, lt=1.0)]] = Field(min_length=1)
    birch_threshold: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=1)
    meanshift_quantile: list[Annotated[float, Field(gt=0.0, le=1.0)]] = Field(min_length=1)
    n_restarts: int = Field(ge=1, le=50)
    max_iter: int = Field(ge=1)
