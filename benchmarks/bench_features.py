"""Feature throughput on default-resolution captures, and where the time goes.

Captures of eight categories are rendered and segmented with the default parameters, then
every feature family is timed on each. The peer is open3d's bare ``compute_fpfh_feature`` at the
three radii on the whole cloud, the one step a user of Open3D would run anyway; the ratio says
what the other families cost on top of it. Our FPFH (the ball sampled on a voxel grid, so that
the radius is honoured) is timed beside it.
"""

from __future__ import annotations

import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import open3d as o3d
from threadpoolctl import threadpool_limits

from holigrasp.catalogue.catalogue import load_catalogue, sample_instances
from holigrasp.features.codebook import assign_words, fit_codebook
from holigrasp.features.colour import quantise_colours
from holigrasp.features.gradients import gradient_features
from holigrasp.features.hog import hog_blocks
from holigrasp.features.image_region import object_region
from holigrasp.features.material import train_material_classifier
from holigrasp.features.shape import convex_hull_volume, fit_primitives
from holigrasp.features.stack import Cloud, codebook_descriptors, fpfh_group, stack_features
from holigrasp.features.surface import fpfh
from holigrasp.params import load_params
from holigrasp.perception.segmentation import segment_object
from holigrasp.sim.capture import simulate_capture

from timing import conditions, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
CATEGORIES = ["mug", "water_bottle", "cereal_box", "hammer", "teapot", "ball", "spray_bottle", "frying_pan"]


def bare_fpfh(points: np.ndarray, normals: np.ndarray, radius: float, max_nn: int) -> np.ndarray:
    """The peer: open3d's FPFH of the whole cloud over its hybrid (radius, max_nn) neighbourhood."""
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    cloud.normals = o3d.utility.Vector3dVector(normals)
    param = o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=max_nn)
    return np.asarray(o3d.pipelines.registration.compute_fpfh_feature(cloud, param).data).T


def run(repeats: int = 3) -> dict:
    params = load_params(ROOT / "params.yaml")
    fp = params.features
    catalogue = load_catalogue()
    scenes = []
    for instance in sample_instances(catalogue, params.render.seed, CATEGORIES)[: len(CATEGORIES)]:
        capture = simulate_capture(instance, 0, catalogue, params.render)
        obj = segment_object(capture.frame, params.segment, seed=0)
        scenes.append((Cloud(obj.points, obj.normals, obj.pixels), capture.frame.rgb))
    material, _ = train_material_classifier(
        catalogue, fp.material.model_copy(update={"patches_per_material": 8}), fp.seed
    )
    pooled = defaultdict(list)
    for cloud, rgb in scenes:
        for name, d in codebook_descriptors(cloud, rgb, fp).items():
            pooled[name].append(d[:: max(1, len(d) // 500)])
    codebooks = {
        n: fit_codebook(np.vstack(d), fp.hog_words if n == "hog" else fp.fpfh_words, fp.seed) for n, d in pooled.items()
    }

    # Every step on every capture, the captures in turn, ``repeats`` rounds after a warm-up round: the
    # whole vector and its peer alternate capture by capture, so their ratio is taken pair by pair.
    times = defaultdict(list)

    def timed(name, fn, *args):
        t0 = time.perf_counter()
        out = fn(*args)
        times[name].append(time.perf_counter() - t0)
        return out

    with threadpool_limits(1):
        for round_ in range(repeats + 1):
            if round_ == 1:
                times.clear()  # the first round warmed up the compiled kernels and caches
            for cloud, rgb in scenes:
                rng = np.random.default_rng(0)
                timed("whole stacked vector", stack_features, cloud, rgb, fp, codebooks, material, rng)
                ours = peer = 0.0
                for r in fp.fpfh_radii_m:
                    d = timed("FPFH, one radius", fpfh, cloud.points, cloud.normals, r, fp.fpfh_max_nn,
                              fp.fpfh_voxel_fraction)  # fmt: skip
                    ours += times["FPFH, one radius"][-1]
                    timed("FPFH, one radius", bare_fpfh, cloud.points, cloud.normals, r, fp.fpfh_max_nn)
                    peer += times["FPFH, one radius"][-1]
                    timed("FPFH word assignment", assign_words, d, codebooks[fpfh_group(r)])
                times["FPFH, voxelised ball (ours)"].append(ours)
                times["FPFH, open3d (peer)"].append(peer)
                timed("convex hull volume", convex_hull_volume, cloud.points)
                timed("RANSAC primitives", fit_primitives, cloud.points, cloud.normals, fp.ransac_iterations,
                      fp.ransac_distance_m, fp.ransac_max_points, rng)  # fmt: skip
                timed("intensity + gradient histograms", gradient_features, rgb, cloud.pixels, fp.histogram_bins,
                      fp.gradient_sigma_px, fp.gradient_max)  # fmt: skip
                timed("colour quantisation (Alg. 4)", quantise_colours, rgb, cloud.pixels, fp.felzenszwalb_scale,
                      fp.felzenszwalb_sigma, fp.felzenszwalb_min_size)  # fmt: skip
                region = object_region(cloud.pixels, rgb.shape[:2], margin=int(fp.material.sift_size_px))
                timed(
                    "material: dense SIFT and colour statistics + Fisher vectors + SVM",
                    material.scores,
                    region.crop(rgb),
                    region.mask,
                )
                timed("HoG blocks", hog_blocks, rgb, cloud.pixels, fp.hog_cell_px)
    order = ["whole stacked vector", "FPFH, voxelised ball (ours)", "FPFH, open3d (peer)"]
    per_capture = {name: np.asarray(times[name]) for name in order + [n for n in times if n not in order]}
    del per_capture["FPFH, one radius"]
    words = per_capture["FPFH word assignment"]  # one entry per radius: summed per capture
    per_capture["FPFH word assignment"] = words.reshape(-1, len(fp.fpfh_radii_m)).sum(1)
    whole = float(np.median(per_capture["whole stacked vector"]))
    points = int(np.mean([len(c.points) for c, _ in scenes]))
    rows = [
        [name, spread(t, 1e3), 100 * float(np.median(t)) / whole if name != "whole stacked vector" else 100.0]
        for name, t in per_capture.items()
    ]
    return {
        "title": f"Feature throughput ({len(scenes)} captures at 640x480, {points} points on average)",
        "columns": ["step", "time per capture (ms), median (min–max)", "share of the whole (%, medians)"],
        "rows": rows,
        "notes": f"{repeats} rounds over the {len(scenes)} captures after a warm-up round. Whole stacked vector: "
        f"{1 / whole:.2f} captures per second per core. Ratio of the whole to the peer (open3d FPFH at "
        f"{len(fp.fpfh_radii_m)} radii on the whole cloud, at most {fp.fpfh_max_nn} neighbours), capture by capture: "
        f"{ratio(per_capture['whole stacked vector'], per_capture['FPFH, open3d (peer)'])}; of our FPFH (the ball "
        f"sampled at {fp.fpfh_voxel_fraction:g} of the radius, holigrasp.features.surface) to that peer: "
        f"{ratio(per_capture['FPFH, voxelised ball (ours)'], per_capture['FPFH, open3d (peer)'])}. The features stage runs "
        f"{fp.workers} worker processes, plus the one-off fits of the codebooks and the material classifier. "
        f"{conditions()}.",
    }
