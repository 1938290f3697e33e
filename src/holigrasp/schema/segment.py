"""The ``segment`` section: support plane, object cluster, normals."""

from __future__ import annotations

from pydantic import Field, model_validator

from holigrasp.schema.base import NonNeg, Prob, Section


class SegmentParams(Section):
    """The ``segment`` stage: support plane, object cluster, normals (:mod:`holigrasp.perception`)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    strict: bool  # true: a capture that cannot be segmented fails the stage
    plane_distance_m: float = Field(gt=0.0, le=0.1)
    plane_iterations: int = Field(ge=10, le=100000)
    min_plane_fraction: Prob
    min_height_m: NonNeg
    max_height_m: float = Field(gt=0.0)
    dbscan_eps_m: float = Field(gt=0.0, le=0.5)
    dbscan_min_points: int = Field(ge=1)
    min_object_points: int = Field(ge=10)
    normal_radius_m: float = Field(gt=0.0, le=0.2)
    normal_max_nn: int = Field(ge=3, le=1000)

    @model_validator(mode="after")
    def _heights(self) -> SegmentParams:
        if self.min_height_m >= self.max_height_m:
            raise ValueError(f"min_height_m ({self.min_height_m}) must be below max_height_m ({self.max_height_m})")
        return self
