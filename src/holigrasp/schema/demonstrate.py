"""The ``demonstrate`` section: the simulated demonstrator and its task rules."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from holigrasp.schema.base import NonNeg, Prob, Range, Section


class TaskRuleParams(Section):
    """Thresholds of the task rules (:mod:`holigrasp.grasping.rules`): shares of the box's points, positions 0-1."""

    min_box_points: int = Field(ge=1)
    part_share: Prob  # handle / top grasps: this share of the box on that part
    body_share: Prob  # body grasps (Squeeze, Pouring)
    enclosure: Prob  # Squeeze: share of the body between the finger planes inside the opening
    squeeze_middle: list[Prob] = Field(min_length=2, max_length=2)  # Squeeze: range on the body's main axis
    tool_far: Prob  # Tool: position on the handle from the head's end
    handover_free: Prob  # HandOver: share of the object's points left outside the box
    handover_end: Annotated[float, Field(ge=0.0, le=0.5)]  # HandOver: within this of either end of the main axis
    pour_top_cos: Annotated[float, Field(ge=-1.0, le=1.0)]  # Pouring: approach at most this towards the object's top
    pour_clear: Prob  # Pouring: the top share of the object's height the box must leave clear
    pickup_arm_m: float = Field(gt=0.0)  # PickUp: horizontal lever of the centre of mass about the closing axis
    pickup_top_share: Prob  # PickUp, HandOver: at most this share of the box on a removable top

    @model_validator(mode="after")
    def _middle(self) -> TaskRuleParams:
        if self.squeeze_middle[0] >= self.squeeze_middle[1]:
            raise ValueError(f"squeeze_middle {self.squeeze_middle} must be an increasing pair")
        return self


class DemonstrateParams(Section):
    """The ``demonstrate`` stage: simulated task grasps (:mod:`holigrasp.grasping.demonstrator`) or a file of them."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    source: Literal["sim", "file"]
    file: str  # source: file -- Parquet or CSV of demonstrated grasps (data/external/README.md)
    strict: bool  # source: file -- true: an invalid row fails the stage; false: it is skipped with its reason
    counts: Literal["full", "thesis"]  # thesis: per task, the (positives, negatives) of thesis Table 0.11
    grasps_per_task: int = Field(ge=1, le=50)
    proposed_per_capture: int = Field(ge=0, le=50)  # robot-proposed (synthesized) grasps annotated per capture
    attempts: int = Field(ge=1, le=1000)
    surface_samples: int = Field(ge=100)
    depth_m: Range
    height_m: Range
    width_margin_m: NonNeg
    max_width_m: float = Field(gt=0.0)
    table_clearance_m: NonNeg
    pregrasp_m: float = Field(gt=0.0)  # placements the gripper cannot reach from this far back are given up
    max_approach_z: Annotated[float, Field(ge=-1.0, le=1.0)]
    position_noise_m: NonNeg
    approach_noise_deg: NonNeg
    mislabel_rate: Prob
    rules: TaskRuleParams
