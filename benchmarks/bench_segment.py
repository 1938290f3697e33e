"""Support-plane RANSAC of the segment stage against open3d's ``segment_plane`` on the same frames.

Four default-resolution captures (640 × 480, every valid pixel back-projected, about 250k
points) are rendered as the ``render`` stage does. Ours is
:func:`holigrasp.perception.segmentation.ransac_plane` (planes from the seeded generator, inliers
counted by the compiled :func:`holigrasp.inliers.plane_inliers`, one thread); the peer is open3d's
``PointCloud.segment_plane`` with the same distance and number of iterations, the call an Open3D
user makes. Open3D runs its iterations on its own threads and breaks ties in thread order, so the
same seed can give different inliers (why the stage has its own, see the segmentation module);
a ratio below 1 means open3d is the faster. The last row is the whole
:func:`~holigrasp.perception.segmentation.segment_object` per frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import open3d as o3d

from holigrasp.camera import back_project
from holigrasp.catalogue.catalogue import load_catalogue, sample_instances
from holigrasp.params import load_params
from holigrasp.perception.segmentation import ransac_plane, segment_object
from holigrasp.sim.capture import simulate_capture

from timing import conditions, interleaved, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
CATEGORIES = ["mug", "cereal_box", "hammer", "teapot"]


def run() -> dict:
    params = load_params(ROOT / "params.yaml")
    seg = params.segment
    catalogue = load_catalogue()
    frames = [simulate_capture(instance, 0, catalogue, params.render).frame
              for instance in sample_instances(catalogue, params.render.seed, CATEGORIES)[: len(CATEGORIES)]]  # fmt: skip
    clouds = [back_project(frame.depth, frame.intrinsics)[0] for frame in frames]
    pcds = [o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points)) for points in clouds]
    agreement = []
    for points, pcd in zip(clouds, pcds, strict=True):
        ours = ransac_plane(points, seg.plane_distance_m, seg.plane_iterations, np.random.default_rng(seg.seed))
        _, peer = pcd.segment_plane(seg.plane_distance_m, 3, seg.plane_iterations)
        agreement.append(abs(int(ours.sum()) - len(peer)) / len(peer))

    def ours():
        for points in clouds:
            ransac_plane(points, seg.plane_distance_m, seg.plane_iterations, np.random.default_rng(seg.seed))

    def peer():
        for pcd in pcds:
            pcd.segment_plane(seg.plane_distance_m, 3, seg.plane_iterations)

    def whole():
        for frame in frames:
            segment_object(frame, seg, seg.seed)

    times = interleaved({"ours": ours, "peer": peer, "whole": whole}, repeats=15)
    per_frame = 1000 / len(frames)
    points = int(np.mean([len(c) for c in clouds]))
    title = f"Support-plane RANSAC ({len(frames)} frames of about {points:,} points, {seg.plane_iterations} planes)"
    agree = f"Inlier counts of ours and open3d's differ by at most {100 * max(agreement):.2f} % on these frames."
    rows = [
        ["ransac_plane, ours (compiled counts, seeded)", "ms per frame", spread(times["ours"], per_frame), ""],
        ["open3d segment_plane (peer, its own threads)", "ms per frame", spread(times["peer"], per_frame),
         ratio(times["peer"], times["ours"])],
        ["segment_object, the whole segmentation", "ms per frame", spread(times["whole"], per_frame), ""],
    ]  # fmt: skip
    return {
        "title": title,
        "columns": ["what", "unit", "median (min–max) of 15 interleaved runs", "peer / ours, run by run"],
        "rows": rows,
        "notes": f"{agree} {conditions()}.",
    }
