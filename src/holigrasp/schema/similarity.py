"""The ``similarity`` section."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from holigrasp.schema.base import Section


class SimilarityParams(Section):
    """The ``similarity`` stage: feature importance, the KL map of affordances, painted parts (thesis §4.f.3–4.f.5)."""

    mode: Literal["random", "instance"]
    covariance: Literal["ledoit_wolf", "oas"]
    neighbours: int = Field(ge=1, le=10)
    painted_per_affordance: int = Field(ge=1, le=10)
    seed: int = Field(ge=0)
