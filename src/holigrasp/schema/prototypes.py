"""The ``prototypes`` section."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from holigrasp.schema.base import Section


class CgplvmRouteParams(Section):
    """CGPLVM on the projected Gram matrix (thesis §5.c.3)."""

    dims: int = Field(ge=2, le=200)
    inducing_per_cluster: int = Field(ge=1, le=20)
    beta: float = Field(gt=0.0)
    n_restarts: int = Field(ge=1, le=20)
    max_iter: int = Field(ge=1)


class PrototypeParams(Section):
    """The ``prototypes`` stage: prototypical grasps by eq. 45–46 with kPCA + normalized cuts and with CGPLVM (§5.a–5.d)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    test_size: float = Field(gt=0.0, lt=1.0)  # share of objects held out for the generalisation test
    demo_sample: int = Field(ge=0)  # demonstrations lift-tested for the training set
    max_grasps: int = Field(ge=10)
    box_points: int = Field(ge=8)
    sigma_m: float = Field(gt=0.0)
    grid_spacing_m: float = Field(gt=0.0)
    rotations: int = Field(ge=1, le=72)
    translations_m: list[float] = Field(min_length=1)
    power: float = Field(gt=0.0)
    sigma_k: float = Field(gt=0.0)
    clusters: list[Annotated[int, Field(ge=2, le=50)]] = Field(min_length=1)
    kpca_components: int = Field(ge=2, le=100)
    cgplvm: CgplvmRouteParams
    candidates: int = Field(ge=1)  # synthesized poses the prototypes are fitted at on a held-out object

    @model_validator(mode="after")
    def _grid(self) -> PrototypeParams:
        if self.grid_spacing_m > self.sigma_m:
            raise ValueError(f"grid_spacing_m ({self.grid_spacing_m}) must not exceed sigma_m ({self.sigma_m})")
        return self
