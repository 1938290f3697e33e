"""Render throughput at 640×480: our full capture against pybullet's bare TinyRenderer frame.

The peer is what one would write by hand with pybullet: the same scene, one
``getCameraImage(ER_TINY_RENDERER)`` call per frame. Our capture adds the scene build
(procedural meshes, textures), physics settling, segmentation into parts, the sensor model
and the MCAP write; the ratio says what that costs.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
import pybullet as p

from holigrasp.camera import Intrinsics, look_at, opengl_projection_matrix, opengl_view_matrix
from holigrasp.catalogue.catalogue import load_catalogue, sample_instances
from holigrasp.io.mcap_capture import write_capture
from holigrasp.params import load_params
from holigrasp.seeding import rng_for
from holigrasp.sim.capture import simulate_capture
from holigrasp.sim.scene import Light, Scene
from holigrasp.sim.sensor import apply_depth_model

ROOT = Path(__file__).resolve().parents[1]
CATEGORIES = ["mug", "water_bottle", "cereal_box", "hammer", "teapot", "ball", "knife", "frying_pan"]


def run(repeats: int = 3) -> dict:
    params = load_params(ROOT / "params.yaml").render
    catalogue = load_catalogue()
    instances = sample_instances(catalogue, params.seed, CATEGORIES)[: len(CATEGORIES)]
    intr = Intrinsics.tiny_renderer(params.camera.width, params.camera.height, params.camera.focal_px)
    light = Light((0.3, 0.3, 0.9), 0.5, 0.5, 0.2, True)

    # Peer: bare TinyRenderer frames of an already built scene; beside it our render wrapper.
    peer_times, wrapper_times = [], []
    view_matrix = opengl_view_matrix(look_at(np.array([0.5, 0.3, 0.45]), np.array([0.0, 0.0, 0.05])))
    proj_matrix = opengl_projection_matrix(intr, params.camera.near_m, params.camera.far_m)
    for instance in instances:
        with Scene(1.0 / params.physics_rate_hz) as scene:
            scene.add_support((128, 128, 128), "speckle", rng_for(0, "bench"))
            scene.add_object(instance, catalogue.materials, np.array([0.0, 0.0, 0.0, 1.0]), rng_for(0, "bench"))
            pose = look_at(np.array([0.5, 0.3, 0.45]), np.array([0.0, 0.0, 0.05]))
            for _ in range(repeats):
                t0 = time.perf_counter()
                scene.client.getCameraImage(intr.width, intr.height, view_matrix, proj_matrix, renderer=p.ER_TINY_RENDERER,
                                            flags=p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX, shadow=1)  # fmt: skip
                t1 = time.perf_counter()
                scene.render(intr, pose, params.camera.near_m, params.camera.far_m, light)
                peer_times.append(t1 - t0)
                wrapper_times.append(time.perf_counter() - t1)

    # Ours: the whole capture, timed as a unit, plus the sensor model and MCAP write apart.
    ours, sensor_times, write_times = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for instance in instances:
            for view in range(repeats):
                t0 = time.perf_counter()
                capture = simulate_capture(instance, view, catalogue, params)
                t1 = time.perf_counter()
                write_capture(Path(tmp) / "c.mcap", capture.frame, params.depth_encoding)
                t2 = time.perf_counter()
                ours.append(t2 - t0)
                write_times.append(t2 - t1)
                t3 = time.perf_counter()
                apply_depth_model(capture.ideal_depth, np.zeros(capture.ideal_depth.shape), params.sensor, intr.fx,
                                  np.random.default_rng(view))  # fmt: skip
                sensor_times.append(time.perf_counter() - t3)
    peer_fps = 1.0 / float(np.median(peer_times))
    ours_fps = 1.0 / float(np.median(ours))
    return {
        "title": f"Render throughput ({intr.width}x{intr.height}, {len(instances)} objects x {repeats})",
        "columns": ["what", "median time per frame (ms)", "frames per second"],
        "rows": [
            ["pybullet TinyRenderer getCameraImage (peer)", 1000 * float(np.median(peer_times)), peer_fps],
            [
                "holigrasp Scene.render (adds metric depth, part ids)",
                1000 * float(np.median(wrapper_times)),
                1.0 / float(np.median(wrapper_times)),
            ],
            ["holigrasp capture: build + settle + render + sensor + MCAP", 1000 * float(np.median(ours)), ours_fps],
            ["  of which: sensor model", 1000 * float(np.median(sensor_times)), None],
            ["  of which: MCAP write", 1000 * float(np.median(write_times)), None],
        ],
        "notes": f"Ratio holigrasp / peer throughput: {ours_fps / peer_fps:.2f} "
        f"(the rest of a capture is scene construction and {params.settle_steps} physics steps). "
        f"The render stage runs {params.workers} worker processes.",
    }
