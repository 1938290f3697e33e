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
from threadpoolctl import threadpool_limits

from holigrasp.camera import Intrinsics, look_at, opengl_projection_matrix, opengl_view_matrix
from holigrasp.catalogue.catalogue import load_catalogue, sample_instances
from holigrasp.io.mcap_capture import write_capture
from holigrasp.params import load_params
from holigrasp.seeding import rng_for
from holigrasp.sim.capture import simulate_capture
from holigrasp.sim.scene import Light, Scene
from holigrasp.sim.sensor import apply_depth_model

from timing import conditions, pooled, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
CATEGORIES = ["mug", "water_bottle", "cereal_box", "hammer", "teapot", "ball", "knife", "frying_pan"]


def run(repeats: int = 3) -> dict:
    params = load_params(ROOT / "params.yaml").render
    catalogue = load_catalogue()
    instances = sample_instances(catalogue, params.seed, CATEGORIES)[: len(CATEGORIES)]
    intr = Intrinsics.tiny_renderer(params.camera.width, params.camera.height, params.camera.focal_px)
    light = Light((0.3, 0.3, 0.9), 0.5, 0.5, 0.2, True)
    view_matrix = opengl_view_matrix(look_at(np.array([0.5, 0.3, 0.45]), np.array([0.0, 0.0, 0.05])))
    proj_matrix = opengl_projection_matrix(intr, params.camera.near_m, params.camera.far_m)
    pose = look_at(np.array([0.5, 0.3, 0.45]), np.array([0.0, 0.0, 0.05]))

    # Per object a built scene for the peer and our render wrapper; per repeat the three contenders take
    # turns (peer frame, our render of the same scene, our whole capture of the object), after a warm-up.
    times: dict[str, list[float]] = {"peer": [], "render": [], "capture": [], "sensor": [], "mcap": []}
    with tempfile.TemporaryDirectory() as tmp, threadpool_limits(1):
        for instance in instances:
            with Scene(1.0 / params.physics_rate_hz) as scene:
                scene.add_support((128, 128, 128), "speckle", rng_for(0, "bench"))
                scene.add_object(instance, catalogue.materials, np.array([0.0, 0.0, 0.0, 1.0]), rng_for(0, "bench"))

                def peer():
                    flags = p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX
                    scene.client.getCameraImage(intr.width, intr.height, view_matrix, proj_matrix,
                                                renderer=p.ER_TINY_RENDERER, flags=flags, shadow=1)  # fmt: skip

                peer()  # warm-up
                for view in range(repeats):
                    t0 = time.perf_counter()
                    peer()
                    t1 = time.perf_counter()
                    scene.render(intr, pose, params.camera.near_m, params.camera.far_m, light)
                    t2 = time.perf_counter()
                    capture = simulate_capture(instance, view, catalogue, params)
                    write_capture(Path(tmp) / "c.mcap", capture.frame, params.depth_encoding)
                    t3 = time.perf_counter()
                    apply_depth_model(capture.ideal_depth, np.zeros(capture.ideal_depth.shape), params.sensor, intr.fx,
                                      np.random.default_rng(view))  # fmt: skip
                    t4 = time.perf_counter()
                    write_capture(Path(tmp) / "c.mcap", capture.frame, params.depth_encoding)
                    t5 = time.perf_counter()
                    for name, value in (("peer", t1 - t0), ("render", t2 - t1), ("capture", t3 - t2),
                                        ("sensor", t4 - t3), ("mcap", t5 - t4)):  # fmt: skip
                        times[name].append(value)
    times = pooled(times)  # with the earlier rounds' (run.py --rounds)
    fps = {name: 1.0 / float(np.median(v)) for name, v in times.items()}
    return {
        "title": f"Render throughput ({intr.width}x{intr.height}, {len(instances)} objects x {repeats})",
        "columns": [
            "what",
            "time per frame (ms), median (min–max)",
            "frames per second",
            "our time / the peer's, run by run",
        ],
        "rows": [
            ["pybullet TinyRenderer getCameraImage (peer)", spread(times["peer"], 1e3), fps["peer"], None],
            [
                "holigrasp Scene.render (adds metric depth, part ids)",
                spread(times["render"], 1e3),
                fps["render"],
                ratio(times["render"], times["peer"]),
            ],
            [
                "holigrasp capture: build + settle + render + sensor + MCAP",
                spread(times["capture"], 1e3),
                fps["capture"],
                ratio(times["capture"], times["peer"]),
            ],
            ["  of which: sensor model", spread(times["sensor"], 1e3), None, None],
            ["  of which: MCAP write", spread(times["mcap"], 1e3), None, None],
        ],  # fmt: skip
        "notes": f"{len(times['peer'])} runs of each (the rounds of run.py pooled), the contenders in turn per run "
        f"(peer, render, capture) after a warm-up frame per scene; ratios are run by run (our time over the peer's). The capture adds scene "
        f"construction and {params.settle_steps} physics steps. The render stage runs {params.workers} worker "
        f"processes. {conditions()}.",
    }
