"""The ``uci_clustering`` section."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from holigrasp.schema.base import Section

Dataset = Literal["iris", "wine", "vowel", "balance"]


class ClusteringParams(Section):
    """The ``uci_clustering`` stage: CGPLVM against GP-LVM and scikit-learn clustering (thesis §3.l, Tables 0.7-0.8)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    datasets: list[Dataset] = Field(min_length=1)
    splits: int = Field(ge=1, le=1000)
    dataset_splits: dict[Dataset, Annotated[int, Field(ge=1, le=1000)]]  # datasets with another number of splits
    cv_folds: int = Field(ge=2, le=20)
    unlabelled_cv_folds: int = Field(ge=1, le=20)
    standardise_grid: list[bool] = Field(min_length=1)
    pca_grid: list[Annotated[int, Field(ge=0, le=20)]] = Field(min_length=1)
    latent_grid: list[Annotated[int, Field(ge=2, le=20)]] = Field(min_length=1)
    inducing_per_cluster: list[Annotated[int, Field(ge=1, le=20)]] = Field(min_length=1)
    beta_grid: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=1)
    prior: Literal["covariance", "correlation"]  # what eq. 38 sums over K_MM's off-diagonal (CGPLVM's ``prior``)
    ap_damping: list[Annotated[float, Field(ge=0.5, lt=1.0)]] = Field(min_length=1)
    birch_threshold: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=1)
    meanshift_quantile: list[Annotated[float, Field(gt=0.0, le=1.0)]] = Field(min_length=1)
    n_restarts: int = Field(ge=1, le=50)
    max_iter: int = Field(ge=1)

    @model_validator(mode="after")
    def _split_counts_name_datasets_in_use(self) -> ClusteringParams:
        unused = sorted(set(self.dataset_splits) - set(self.datasets))
        if unused:
            raise ValueError(f"dataset_splits names {', '.join(unused)}, which datasets does not list")
        return self

    def splits_of(self, dataset: str) -> int:
        """The number of random splits of ``dataset`` (per experiment): ``dataset_splits`` where it names it."""
        return self.dataset_splits.get(dataset, self.splits)
