"""Report sections on segmentation quality and the stacked object features."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from holigrasp.features.colour import PALETTE
from holigrasp.features.stack import read_feature_groups
from holigrasp.io.capture_index import read_capture
from holigrasp.perception.clouds import read_cloud
from holigrasp.report.document import Report
from holigrasp.report.images import crop_painted


def add_segmentation_section(report: Report, quality_path: Path) -> None:
    quality = pd.read_parquet(quality_path)
    ok = quality[quality.status == "ok"]
    report.heading("Segmentation")
    report.text(
        f"{len(ok)} of {len(quality)} captures segmented: support plane by RANSAC, the points above it, the largest "
        "DBSCAN cluster, normals towards the camera. IoU compares the pixels of the object cloud with the "
        "ground-truth mask; the second IoU counts only mask pixels that have a depth measurement, so holes of "
        "glass and metal do not count against the segmentation."
    )
    skipped = quality[quality.status != "ok"]
    if len(skipped):
        report.table(["capture", "reason", "detail"], [[r.capture_id, r.status, r.detail] for r in skipped.itertuples()],
                     caption="Captures skipped by the segmentation, with the reason.")  # fmt: skip
    if ok.iou.notna().any():
        fig, ax = plt.subplots(figsize=(7, 3))
        bins = np.linspace(0, 1, 21)
        ax.hist(ok.iou.dropna(), bins=bins, alpha=0.7, label="IoU with the mask")
        ax.hist(ok.iou_with_depth.dropna(), bins=bins, alpha=0.7, label="IoU with the mask's pixels with depth")
        ax.set_xlabel("IoU")
        ax.set_ylabel("captures")
        ax.legend()
        report.figure(fig, "segmentation_iou", f"Segmentation IoU over {len(ok)} captures "
                      f"(median {ok.iou.median():.2f}; with depth {ok.iou_with_depth.median():.2f}).")  # fmt: skip


def fpfh_sampling(metrics: dict) -> str:
    """How the FPFH balls were sampled (our choice where the thesis names only the ball), from the stage's metrics."""
    edges = ", ".join(f"{g[5:-2]} cm: {1000 * v:g} mm" for g, v in metrics["fpfh_voxel_m"].items())
    return (f"Each FPFH covers the ball of its radius, as the thesis defines it, sampled on a voxel grid of edges {edges} "
            f"(each voxel's point nearest its centroid; the points of a voxel share its descriptor). Our choice: open3d's "
            f"at most 100 nearest neighbours alone lie within about 6 mm on these clouds, which made the 3 and 5 cm "
            f"descriptors the same before 2026-12-24. Honouring the radius moved, on the AVX2 machine's default run: "
            f"RLMCA's held-out-instance affordance F1 0.542 → 0.550 (kNN 0.523 → 0.549, SVM 0.526 → 0.530), the grasp "
            f"tasks' 0.609 → 0.623, Table 0.10's mean overlap 1.17 → 1.35, planned grasps' task precision at 1 "
            f"0.52 → 0.62 and their lift success 0.82 → 0.78, the transfer matrix's lift success 0.90 → 0.84.")  # fmt: skip


def add_features_section(
    report: Report, features_path: Path, words_path: Path, metrics_path: Path, clouds_dir: Path,
    captures_path: Path, n: int, seed: int,
) -> None:  # fmt: skip
    features = pd.read_parquet(features_path)
    groups = read_feature_groups(features_path)
    metrics = json.loads(metrics_path.read_text())
    report.heading("Object features")
    report.text(
        f"{len(features)} captures × {sum(len(c) for c in groups.values())} stacked features (thesis §4.e.1: 234). "
        f"The material classifier (one-against-rest linear SVMs on two Fisher vectors, of dense SIFT and of local colour "
        f"statistics in place of the thesis's pretrained CNN, trained on rendered material patches only) scores "
        f"{metrics['material_patch_accuracy']:.0%} on held-out patches and names the material of most of an object's "
        f"pixels in {metrics['material_capture_accuracy'] or 0:.0%} of the captures (chance: 17%; the grey-SIFT classifier before 2026-12-15: 27% on the default data). "
        f"Codebooks are unsupervised k-means on descriptors of all captures; no affordance label is "
        f"used before the affordance splits. {fpfh_sampling(metrics)}"
    )
    report.table(["group", "columns", "first column", "last column"], [[g, len(c), c[0], c[-1]] for g, c in groups.items()],
                 caption="The groups of the stacked vector (the map is stored in the Parquet metadata).")  # fmt: skip

    words = pd.read_parquet(words_path)
    captures = pd.read_parquet(captures_path).set_index("capture_id", drop=False)
    rng = np.random.default_rng(seed)
    picks = sorted(rng.choice(features.capture_id.to_numpy(), size=min(n, len(features)), replace=False))
    fpfh = [g for g in groups if g.startswith("fpfh")]
    columns = ["colour image", "colour quantisation (Alg. 4)", *[f"FPFH words {g[5:]}" for g in (fpfh[0], fpfh[-1])]]
    fig, axes = plt.subplots(len(picks), len(columns), figsize=(3 * len(columns), 2.6 * len(picks)), squeeze=False)
    palette = np.array(list(PALETTE.values()), dtype=np.uint8)
    cmap = plt.get_cmap("tab20")
    for row_axes, capture_id in zip(axes, picks, strict=True):
        cloud, _ = read_cloud(clouds_dir, capture_id)
        frame = read_capture(captures_path, captures.loc[capture_id])
        w = words[words.capture_id == capture_id].sort_values("point")
        pixels = cloud["pixels"]
        images = [
            crop_painted(frame.rgb.shape[:2], pixels, frame.rgb[pixels[:, 1], pixels[:, 0]]),
            crop_painted(frame.rgb.shape[:2], pixels, palette[w.colour.to_numpy()]),
            *[crop_painted(frame.rgb.shape[:2], pixels, (np.array(cmap(w[g].to_numpy() % 20))[:, :3] * 255).astype(np.uint8))
              for g in (fpfh[0], fpfh[-1])],
        ]  # fmt: skip
        for ax, image, title in zip(row_axes, images, columns, strict=True):
            ax.imshow(image)
            ax.set_title(f"{capture_id}\n{title}" if title == columns[0] else title, fontsize=8)
            ax.axis("off")
    report.figure(fig, "point_words", "Points of sample captures painted by their colour-quantisation colour and by "
                  "their FPFH codeword at the smallest and largest radius (20 colours, cycled over the words).")  # fmt: skip
