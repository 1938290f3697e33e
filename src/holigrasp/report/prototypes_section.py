"""Report section: prototypical grasps (thesis figs 0.29–0.30), their AMI against local shape, the held-out fits."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from holigrasp.grasping.objects import SHAPE_CLASSES
from holigrasp.report.document import Report

METHOD_TITLES = {"detry": "kPCA + normalized cuts (Detry et al.)", "cgplvm": "CGPLVM"}
MARKERS = dict(zip(SHAPE_CLASSES, ("o", "s", "^", "x", "D"), strict=True))


def latent_figure(latent: pd.DataFrame, prototypes: pd.DataFrame, clusters: int) -> plt.Figure:
    """Per method: the 2-D latent map coloured by cluster (markers: local shape), and each prototype's box cloud."""
    methods = [m for m in METHOD_TITLES if m in set(latent.method)]
    fig = plt.figure(figsize=(6 + 1.6 * clusters, 4.2 * len(methods)))
    grid = fig.add_gridspec(len(methods), 1 + clusters, width_ratios=[4] + [1.4] * clusters)
    for r, method in enumerate(methods):
        frame = latent[(latent.method == method) & (latent.clusters == clusters)]
        ax = fig.add_subplot(grid[r, 0])
        for shape, marker in MARKERS.items():
            part = frame[frame["shape"] == shape]
            ax.scatter(part.z1, part.z2, c=part.cluster, cmap="tab10", vmin=0, vmax=9, marker=marker, s=14,
                       label=shape)  # fmt: skip
        chosen = prototypes[(prototypes.method == method) & (prototypes.clusters == clusters)]
        centres = frame.set_index("grasp_id").loc[chosen.grasp_id]
        ax.scatter(centres.z1, centres.z2, s=160, facecolors="none", edgecolors="black", linewidths=1.5)
        ax.set_title(f"{METHOD_TITLES[method]}, {clusters} clusters", fontsize=10)
        ax.legend(fontsize=7, loc="best")
        for p, row in enumerate(chosen.itertuples()):
            cloud = np.array(row.box_points.tolist(), dtype=float)
            sub = fig.add_subplot(grid[r, 1 + p])
            sub.scatter(cloud[:, 1], cloud[:, 2], s=4, color=plt.get_cmap("tab10")(int(
                frame.set_index("grasp_id").loc[row.grasp_id].cluster)))  # fmt: skip
            sub.set_xlim(-0.045, 0.045)
            sub.set_ylim(0.035, -0.035)
            sub.set_aspect("equal")
            sub.set_xticks([])
            sub.set_yticks([])
            sub.set_title(f"{row.shape}\n{row.width_m * 100:.1f} cm", fontsize=8)
    fig.tight_layout()
    return fig


def add_prototypes_section(report: Report, prototypes_path: Path, latent_path: Path, metrics_path: Path) -> None:
    prototypes = pd.read_parquet(prototypes_path)
    latent = pd.read_parquet(latent_path)
    metrics = json.loads(metrics_path.read_text())
    report.heading("Grasp semantics: prototypical grasps")
    report.text(
        f"{metrics['grasps']} grasps that held in the lift test ({', '.join(f'{v} {k}' for k, v in metrics['sources'].items())}) "
        "on the training objects, each the cloud its box holds in the gripper frame. Eq. 45 (the inner product of "
        "the two clouds' KDEs, σ = 5 mm, normalised to 1 for a cloud with itself), maximised over 8 turns about the "
        "approach and 3 shifts along it (eq. 46), gives the similarity matrix; two routes cluster it: Detry et al.'s "
        "kernel PCA and normalized cuts, and CGPLVM on its 20-dimensional projection (§5.c.3). The thesis judged the "
        "result by eye; here the clusters are scored by the AMI (eq. 61) against the local shape of the grasped part (the "
        "catalogue part's primitive)."
    )
    counts = sorted({int(k) for m in metrics["ami"].values() for k in m})
    report.table(["Method", *[f"AMI, {k} clusters" for k in counts]],
                 [[METHOD_TITLES[m], *[f"{metrics['ami'][m].get(str(k), float('nan')):.2f}" for k in counts]]
                  for m in METHOD_TITLES if m in metrics["ami"]],
                 f"Local shapes of the grasps: {', '.join(f'{k} {v}' for k, v in metrics['shapes'].items())}.")  # fmt: skip
    for k in counts:
        report.figure(latent_figure(latent, prototypes, k), f"prototypes_{k}",
                      f"The 2-D maps of both routes with {k} clusters (colour: cluster; marker: local shape; circles: "
                      "the prototypes), and each prototype's box cloud seen along the fingers' breadth (horizontal: "
                      "closing, vertical: approach, downwards into the object).")  # fmt: skip
    success = metrics["held_out_lift_success"]
    rows = [[name, f"{value:.2f}"] for name, value in sorted(success.items())]
    report.table(["Grasp executed on a held-out object", "lift success"], rows,
                 f"{metrics['held_out_objects']} held-out objects, one capture each: the best-fitting prototype by the "
                 "pose search of eq. 46 over synthesized candidate frames (method_clusters), a random candidate and the "
                 f"antipodal choice; median {metrics['timing']['ms_per_fitted_object']} ms per fitted object and "
                 "method.")  # fmt: skip
