"""The ``grasp_planning`` section: synthesis and the pybullet grasp execution."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from holigrasp.schema.base import NonNeg, Range, Section


class SynthesisParams(Section):
    """Plane-slicing grasp synthesis (:mod:`holigrasp.grasping.synthesis`), metres."""

    grasps: int = Field(ge=1, le=100000)
    slice_m: float = Field(gt=0.0)
    width_margin_m: NonNeg
    max_width_m: float = Field(gt=0.0)
    depth_m: Range
    height_m: Range
    max_approach_z: Annotated[float, Field(ge=-1.0, le=1.0)]
    min_box_points: int = Field(ge=1)
    max_rounds: int = Field(ge=1, le=100)
    slice_points: int = Field(ge=10)
    table_clearance_m: NonNeg


class SimParams(Section):
    """Grasp execution in pybullet (:mod:`holigrasp.sim.lift`, :mod:`holigrasp.sim.gripper`): SI units, degrees."""

    rate_hz: int = Field(ge=60, le=10000)
    solver_iterations: int = Field(ge=1, le=10000)
    settle_s: NonNeg
    pregrasp_m: float = Field(gt=0.0)
    lift_m: float = Field(gt=0.0)
    hold_s: NonNeg
    success_rise_m: float = Field(gt=0.0)
    min_width_m: NonNeg
    pour_deg: float
    shake_m: NonNeg
    shake_hz: float = Field(gt=0.0)
    shake_s: NonNeg
    store_tilt_deg: NonNeg
    hold_drift_m: float = Field(gt=0.0)
    object_mass_kg: float = Field(gt=0.0)
    table_friction: NonNeg
    pieces: int = Field(ge=1, le=64)
    grip_force_n: float = Field(gt=0.0)
    finger_friction: NonNeg
    hand_mass_kg: float = Field(gt=0.0)
    finger_mass_kg: float = Field(gt=0.0)
    speed_m_s: float = Field(gt=0.0)
    constraint_force_n: float = Field(gt=0.0)

    @model_validator(mode="after")
    def _rise(self) -> SimParams:
        if self.success_rise_m > self.lift_m:
            raise ValueError(f"success_rise_m ({self.success_rise_m}) cannot exceed lift_m ({self.lift_m})")
        return self


class GraspPlanningParams(Section):
    """The ``grasp_planning`` stage: plan for held-out objects, execute in simulation (thesis §5.g, §5.h.5)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    tasks: list[str] | None  # the tasks planned for; null = all seven
    split: int = Field(ge=0)  # the tasks stage's held-out-instance split whose test objects are planned for
    captures_per_object: int = Field(ge=1, le=100)
    top: int = Field(ge=1, le=50)  # ranked grasps of ours executed per query
    mcap_top: int = Field(ge=1, le=1000)  # ranked grasps per task written to the MCAP beside each capture
    reach_margin_m: float = Field(ge=0.0, le=0.05)  # clearance of the hand's swept volume (holigrasp.grasping.planner)
    synthesis: SynthesisParams
    sim: SimParams
