"""The ``render`` section: the simulated RGBD captures, or the recordings ingested instead."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from holigrasp.schema.base import NonNeg, Prob, Range, Section


class CameraParams(Section):
    """Pinhole camera registered to depth, Kinect v1-like by default (fx = fy = 525 px at 640×480)."""

    width: int = Field(ge=16, le=4096)
    height: int = Field(ge=16, le=4096)
    focal_px: float = Field(gt=0.0)
    near_m: float = Field(gt=0.0)
    far_m: float = Field(gt=0.0)
    distance_m: Range
    elevation_deg: Range
    target_jitter_m: NonNeg

    @model_validator(mode="after")
    def _clip(self) -> CameraParams:
        if self.near_m >= self.far_m:
            raise ValueError(f"near_m ({self.near_m}) must be below far_m ({self.far_m})")
        if self.distance_m.low <= self.near_m or self.distance_m.high >= self.far_m:
            raise ValueError("distance_m must lie strictly between near_m and far_m")
        if not (0.0 < self.elevation_deg.low and self.elevation_deg.high < 90.0):
            raise ValueError("elevation_deg must lie strictly between 0 and 90")
        return self


class LightingParams(Section):
    """TinyRenderer light, sampled per capture."""

    elevation_deg: Range
    ambient: Range
    diffuse: Range
    specular: Range
    shadow_probability: Prob


class MaterialDropout(Section):
    """Probability that a pixel of each material returns no depth (structured light fails)."""

    glass: Prob
    carton: Prob
    porcelain: Prob
    metal: Prob
    plastic: Prob
    wood: Prob


class SensorParams(Section):
    """Kinect-like depth and colour noise (see :mod:`holigrasp.sim.sensor`)."""

    enabled: bool
    axial_noise_a: NonNeg  # sigma_z = a + b (z - z0)^2, metres
    axial_noise_b: NonNeg
    axial_noise_z0: NonNeg
    baseline_m: float = Field(gt=0.0)
    disparity_step_px: NonNeg  # 0 disables quantisation
    min_range_m: NonNeg
    max_range_m: float = Field(gt=0.0)
    material_dropout: MaterialDropout
    dropout_blob_px: NonNeg
    edge_threshold_m: float = Field(gt=0.0)
    edge_dropout: Prob
    flying_pixel: Prob
    rgb_noise_sigma: NonNeg


class McapSourceParams(Section):
    """Recordings made elsewhere: where they are and which topics hold what.

    ``preset`` names a camera driver's topics (:data:`holigrasp.io.ingest.PRESETS`); a topic set
    here (not null) overrides the preset's for every recording whose label names no preset of its own.
    """

    directory: str
    labels: str  # YAML: recording name -> catalogue category (and optional object id, driver preset)
    preset: Literal["generic", "realsense", "azure_kinect", "orbbec"] = "generic"
    color_topic: str | None = None
    depth_topic: str | None = None
    camera_info_topic: str | None = None
    mask_topic: str = ""  # "" when the recordings carry no ground-truth mask
    pose_topic: str = ""  # geometry_msgs/PoseStamped of the camera in the support frame, or ""
    max_sync_ns: int = Field(ge=0)
    frame_stride: int = Field(ge=1)


class RenderParams(Section):
    """The ``render`` stage: simulated captures (``source: sim``) or ingest (``source: mcap``)."""

    seed: int = Field(ge=0)
    source: Literal["sim", "mcap"]
    workers: int = Field(ge=1, le=64)
    categories: list[str] | None
    instance_scale: float = Field(gt=0.0, le=10.0)
    views_per_instance: int = Field(ge=1, le=100)
    depth_encoding: Literal["16UC1", "32FC1"]
    physics_rate_hz: int = Field(ge=10, le=10000)
    settle_steps: int = Field(ge=0, le=10000)
    camera: CameraParams
    lighting: LightingParams
    sensor: SensorParams
    mcap: McapSourceParams
