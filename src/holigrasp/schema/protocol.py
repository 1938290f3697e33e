"""The ``affordances`` and ``tasks`` sections: the evaluation protocol of thesis §4.f.2 / §5.h.2."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from holigrasp.schema.base import Section


class ProtocolParams(Section):
    """The evaluation protocol of thesis §4.f.2 / §5.h.2 (:mod:`holigrasp.evaluation.protocol`)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    modes: list[Literal["random", "instance", "category"]] = Field(min_length=1)
    splits: int = Field(ge=1, le=1000)
    held_out_splits: int | None = Field(default=None, ge=1, le=1000)  # instance / category modes; None: splits
    test_size: float = Field(gt=0.0, lt=1.0)
    cv_folds: int = Field(ge=2, le=20)
    k: int = Field(ge=1, le=50)
    n_components: int = Field(ge=1)
    c_grid: list[Annotated[float, Field(ge=0.0)]] = Field(min_length=1)
    lam_per_pair_grid: list[Annotated[float, Field(ge=0.0)]] = Field(min_length=1)  # λ / (k Σ_i w_i)
    max_iter: int = Field(ge=1)
    max_iter_cv: int = Field(ge=1)
    tol: float = Field(gt=0.0)
    pca_grid: list[Annotated[int, Field(ge=0, le=20)]] = Field(min_length=1)
    svm_c: float = Field(gt=0.0)

    def splits_by_mode(self, modes=None) -> dict[str, int]:
        """Mode (default: ``modes``) → splits: ``splits`` at random, ``held_out_splits`` (default ``splits``) otherwise."""
        held_out = self.splits if self.held_out_splits is None else self.held_out_splits
        return {mode: self.splits if mode == "random" else held_out for mode in (modes or self.modes)}


class AffordanceParams(ProtocolParams):
    """The ``affordances`` stage: RLMCA per affordance against kNN and linear SVM (thesis §4.f.2)."""

    modes: list[Literal["random", "instance"]] = Field(min_length=1)


class TaskParams(ProtocolParams):
    """The ``tasks`` stage: RLMCA per task on the grasp features against kNN, linear SVM and random (§5.h.2)."""
