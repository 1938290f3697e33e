"""The ``transfer`` section."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from holigrasp.schema.base import Section


class TransferParams(Section):
    """The ``transfer`` stage: task constraints on the main axis x gripper prototypes (thesis §5.j-5.m, Table 0.44)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    thesis_cells: dict[str, list[Literal["store", "pour", "shake"]]] = Field(min_length=1)  # category -> Dem. tasks
    templates: list[str] = Field(min_length=1)  # catalogue templates whose upright objects have a main axis
    min_axis_ratio: float = Field(ge=1.0)  # first principal spread at least this times the second
    upright_deg: float = Field(gt=0.0, le=90.0)  # main axis within this of vertical
    captures_per_category: int = Field(ge=1, le=20)
    position_noise: float = Field(ge=0.0, le=0.5)  # the person's scatter in relative position
    teleop_position_noise_m: float = Field(ge=0.0, le=0.05)  # teleoperated placement: centre jitter per axis
    teleop_approach_noise_deg: float = Field(ge=0.0, le=45.0)  # ... and approach jitter
    prototype_method: Literal["detry", "cgplvm"]
    prototype_clusters: int = Field(ge=2, le=50)
    sigma_m: float = Field(gt=0.0)  # surface densities: position kernel width
    kappa: float = Field(gt=0.0)  # ... and the vMF concentration on the normal
    samples: int = Field(ge=10)  # M of eq. 58
    candidates: int = Field(ge=1)  # synthesized poses
    reach_margin_m: float = Field(ge=0.0, le=0.05)  # clearance of the hand's swept volume in the reach check
    prune: float = Field(ge=0.0, lt=1.0)  # f_t below this share of its largest value: pose discarded
    image_width: int = Field(ge=64, le=1280)  # fig. 0.45's renders
