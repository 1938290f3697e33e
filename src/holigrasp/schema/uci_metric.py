"""The ``uci`` section: the metric-learning checks on UCI data."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from holigrasp.schema.base import Section


class UciParams(Section):
    """The ``uci_metric`` stage: the metric-learning checks on UCI data (thesis Tables 0.1, 0.3, 0.4)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    datasets: list[Literal["iris", "wine", "vowel", "balance"]] = Field(min_length=1)
    splits: int = Field(ge=1, le=1000)
    test_size: float = Field(gt=0.0, lt=1.0)
    cv_folds: int = Field(ge=2, le=20)
    k: int = Field(ge=1, le=50)
    c_grid: list[Annotated[float, Field(ge=0.0)]] = Field(min_length=1)
    dim_fractions: list[Annotated[float, Field(gt=0.0, le=1.0)]] = Field(min_length=1)
    lam_per_pair_grid: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=1)
    mu: float = Field(gt=0.0, lt=1.0)
    max_iter: int = Field(ge=1)
    max_iter_cv: int = Field(ge=1)
    tol: float = Field(gt=0.0)
    zero_tol: float = Field(gt=0.0, lt=1.0)
