"""The ``grasp_features`` section."""

from __future__ import annotations

from pydantic import Field

from holigrasp.schema.base import Section


class GraspFeatureParams(Section):
    """The ``grasp_features`` stage: the §5.g.1 grasp vector (families from ``features``, RANSAC cheaper on a box)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    ransac_iterations: int = Field(ge=10, le=100000)  # per primitive, on the box's points
    ransac_max_points: int = Field(ge=50)  # the box's points are subsampled (seeded) to this many
