"""Simulated captures: sample a scene for (instance, view), render it, apply the sensor model.

Everything random about capture ``view`` of an instance — rest pose, yaw, support surface,
camera distance / elevation / azimuth, look-at jitter, light, sensor noise — comes from
``rng_for(seed, "render", object_id, view)``, so a capture does not depend on which other
captures are rendered in the run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from holigrasp.camera import Intrinsics, look_at, spherical_eye
from holigrasp.catalogue.catalogue import Catalogue, Instance
from holigrasp.io.mcap_capture import RGBDFrame
from holigrasp.schema.render import RenderParams
from holigrasp.seeding import rng_for
from holigrasp.sim.scene import Light, Scene
from holigrasp.sim.sensor import apply_colour_noise, apply_depth_model


@dataclass(frozen=True)
class ViewSpec:
    """The sampled, non-pixel description of one capture (a row of ``captures.parquet``)."""

    capture_id: str
    object_id: str
    view: int
    pose_kind: str
    yaw_deg: float
    surface: str
    camera_distance_m: float
    camera_elevation_deg: float
    camera_azimuth_deg: float
    light_elevation_deg: float
    light_azimuth_deg: float
    light_ambient: float
    light_diffuse: float
    light_specular: float
    light_shadow: bool


def _uniform(rng: np.random.Generator, r) -> float:
    return float(rng.uniform(r.low, r.high))


def sample_view(instance: Instance, view: int, catalogue: Catalogue, params: RenderParams) -> ViewSpec:
    """Sample the scene of capture ``view`` of ``instance``."""
    rng = rng_for(params.seed, "render", instance.object_id, str(view), "scene")
    kinds = sorted(instance.poses)
    weights = np.array([instance.poses[k] for k in kinds], dtype=float)
    pose_kind = kinds[int(rng.choice(len(kinds), p=weights / weights.sum()))]
    surfaces = list(catalogue.surfaces)
    lighting = params.lighting
    return ViewSpec(
        capture_id=f"{instance.object_id}_v{view:02d}",
        object_id=instance.object_id,
        view=view,
        pose_kind=pose_kind,
        yaw_deg=float(rng.uniform(0.0, 360.0)),
        surface=surfaces[int(rng.integers(len(surfaces)))],
        camera_distance_m=_uniform(rng, params.camera.distance_m),
        camera_elevation_deg=_uniform(rng, params.camera.elevation_deg),
        camera_azimuth_deg=float(rng.uniform(0.0, 360.0)),
        light_elevation_deg=_uniform(rng, lighting.elevation_deg),
        light_azimuth_deg=float(rng.uniform(0.0, 360.0)),
        light_ambient=_uniform(rng, lighting.ambient),
        light_diffuse=_uniform(rng, lighting.diffuse),
        light_specular=_uniform(rng, lighting.specular),
        light_shadow=bool(rng.random() < lighting.shadow_probability),
    )


def initial_orientation(pose_kind: str, yaw_deg: float) -> np.ndarray:
    """xyzw quaternion: yaw about world z after (for ``side``) tipping 90° about x."""
    tip = Rotation.from_euler("x", 90.0 if pose_kind == "side" else 0.0, degrees=True)
    return (Rotation.from_euler("z", yaw_deg, degrees=True) * tip).as_quat()


@dataclass(frozen=True)
class SimulatedCapture:
    """A rendered capture: its description, the measured frame, the ideal depth and object pose."""

    spec: ViewSpec
    frame: RGBDFrame
    ideal_depth: np.ndarray
    object_position: np.ndarray
    object_orientation: np.ndarray

    def scene_columns(self) -> dict:
        """The scene description and the settled object pose, as ``captures.parquet`` columns."""
        return {
            **asdict(self.spec),
            **{f"object_{k}": float(v) for k, v in zip(("x", "y", "z"), self.object_position, strict=True)},
            **{f"object_q{k}": float(v) for k, v in zip("xyzw", self.object_orientation, strict=True)},
        }


def simulate_capture(instance: Instance, view: int, catalogue: Catalogue, params: RenderParams) -> SimulatedCapture:
    """Build the scene, drop and settle the object, render, and apply the sensor model."""
    spec = sample_view(instance, view, catalogue, params)
    rng_tex = rng_for(params.seed, "render", instance.object_id, str(view), "textures")
    rng_noise = rng_for(params.seed, "render", instance.object_id, str(view), "sensor")
    cam = params.camera
    intr = Intrinsics.tiny_renderer(cam.width, cam.height, cam.focal_px)
    with Scene(1.0 / params.physics_rate_hz) as scene:
        surface = catalogue.surfaces[spec.surface]
        scene.add_support(catalogue.colours[surface.colour], surface.texture, rng_tex)
        scene.add_object(instance, catalogue.materials, initial_orientation(spec.pose_kind, spec.yaw_deg), rng_tex)
        scene.settle(params.settle_steps)
        position, orientation = scene.object_pose()
        lo, hi = scene.object_bounds()
        jitter = rng_for(params.seed, "render", instance.object_id, str(view), "target").uniform(-1, 1, 3)
        target = (lo + hi) / 2 + cam.target_jitter_m * jitter * np.array([1.0, 1.0, 0.5])
        # Move back far enough that the object's bounding sphere fits in the vertical field of view.
        radius = 0.5 * float(np.linalg.norm(hi - lo))
        fits = radius / np.sin(0.42 * np.radians(intr.vertical_fov_deg))
        distance = max(spec.camera_distance_m, fits)
        spec = ViewSpec(**{**asdict(spec), "camera_distance_m": round(distance, 6)})
        eye = spherical_eye(target, distance, spec.camera_elevation_deg, spec.camera_azimuth_deg)
        pose = look_at(eye, target)
        el, az = np.radians(spec.light_elevation_deg), np.radians(spec.light_azimuth_deg)
        light = Light(
            direction=(float(np.cos(el) * np.cos(az)), float(np.cos(el) * np.sin(az)), float(np.sin(el))),
            ambient=spec.light_ambient,
            diffuse=spec.light_diffuse,
            specular=spec.light_specular,
            shadow=spec.light_shadow,
        )
        ideal = scene.render(intr, pose, cam.near_m, cam.far_m, light)
    stamp_ns = params.settle_steps * 1_000_000_000 // params.physics_rate_hz  # simulation time
    if params.sensor.enabled:
        p_drop = np.zeros(len(instance.parts) + 1)
        for part in instance.parts:
            p_drop[part.part_id] = getattr(params.sensor.material_dropout, part.material)
        depth = apply_depth_model(ideal.depth, p_drop[ideal.part_ids], params.sensor, intr.fx, rng_noise)
        rgb = apply_colour_noise(ideal.rgb, params.sensor.rgb_noise_sigma, rng_noise)
    else:
        depth, rgb = ideal.depth.copy(), ideal.rgb
    frame = RGBDFrame(rgb, depth, intr, stamp_ns, pose, ideal.part_ids > 0, ideal.part_ids)
    return SimulatedCapture(spec, frame, ideal.depth, position, orientation)
