"""Report section on the raw dataset: catalogue, label counts against Table 0.9, contact sheet,
and the depth actually measured per material (the sensor model seen through its output)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from holigrasp.affordances import AFFORDANCES, THESIS_COUNTS, column_name
from holigrasp.io.capture_index import read_capture
from holigrasp.report.document import Report


def affordance_counts(objects: pd.DataFrame, captures: pd.DataFrame) -> pd.DataFrame:
    """Positives and negatives per affordance over captures, ours beside thesis Table 0.9."""
    labelled = captures[["object_id"]].merge(objects, on="object_id", how="left")
    n = len(labelled)
    rows = []
    for aff in AFFORDANCES:
        pos = int(labelled[column_name(aff)].sum())
        t_pos, t_neg = THESIS_COUNTS[aff]
        rows.append({"affordance": aff, "positives": pos, "negatives": n - pos, "share": pos / n if n else 0.0,
                     "thesis_positives": t_pos, "thesis_negatives": t_neg, "thesis_share": t_pos / (t_pos + t_neg)})  # fmt: skip
    return pd.DataFrame(rows)


def depth_by_material(captures_path: Path, objects: pd.DataFrame, captures: pd.DataFrame) -> pd.DataFrame:
    """Share of object pixels with a depth measurement, per part material, over all captures."""
    materials = {o.object_id: {p["part_id"]: p["material"] for p in o.parts} for o in objects.itertuples()}
    total, measured = Counter(), Counter()
    for row in captures.itertuples(index=False):
        if not row.part_ids_topic:
            continue
        frame = read_capture(captures_path, row._asdict())
        for part_id, material in materials[row.object_id].items():
            pixels = frame.part_ids == part_id
            total[material] += int(pixels.sum())
            measured[material] += int((frame.depth[pixels] > 0).sum())
    return pd.DataFrame(
        [{"material": m, "pixels": total[m], "with_depth": measured[m] / total[m]} for m in sorted(total) if total[m]]
    )


def contact_sheet(captures_path: Path, captures: pd.DataFrame, n: int, seed: int) -> plt.Figure:
    """RGB and depth side by side for ``n`` captures drawn with ``seed`` (missing depth black)."""
    rng = np.random.default_rng(seed)
    picks = np.sort(rng.choice(len(captures), size=min(n, len(captures)), replace=False))
    cols = 2
    rows = int(np.ceil(len(picks) / cols))
    fig, axes = plt.subplots(rows, 2 * cols, figsize=(4 * 2 * cols, 3.1 * rows), squeeze=False)
    cmap = plt.get_cmap("turbo").copy()
    cmap.set_bad("black")
    for ax in axes.ravel():
        ax.axis("off")
    for k, i in enumerate(picks):
        row = captures.iloc[int(i)]
        frame = read_capture(captures_path, row)
        r, c = divmod(k, cols)
        axes[r, 2 * c].imshow(frame.rgb)
        axes[r, 2 * c].set_title(row.capture_id, fontsize=9)
        depth = np.where(frame.depth > 0, frame.depth, np.nan)
        im = axes[r, 2 * c + 1].imshow(depth, cmap=cmap, vmin=0.3, vmax=1.5)
        axes[r, 2 * c + 1].set_title("depth (m)", fontsize=9)
    fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.6, label="depth (m); black = no measurement")
    return fig


def add_dataset_section(report: Report, objects_path: Path, captures_path: Path, n_sheet: int, seed: int) -> None:
    """Append the raw-dataset section to ``report``."""
    objects = pd.read_parquet(objects_path)
    captures = pd.read_parquet(captures_path)
    report.heading("Dataset")
    sources = ", ".join(f"{k}: {v}" for k, v in captures.source.value_counts().sort_index().items())
    report.text(
        f"{len(captures)} captures of {len(objects)} object instances in {objects.category.nunique()} categories "
        f"(sources {sources}). The thesis dataset had 265 RGBD captures of everyday objects on flat surfaces "
        "under varying light (§4.f.1). Simulated captures are rendered by pybullet's TinyRenderer and passed through "
        "a Kinect v1-like sensor model: axial noise a + b (z - z0)^2, disparity quantisation, material-dependent "
        "holes (glass, metal), dropout and flying pixels at depth edges, and colour noise."
    )
    if captures.pose_kind.notna().any():
        poses = ", ".join(f"{k} {v}" for k, v in captures.pose_kind.value_counts().sort_index().items())
        surfaces = ", ".join(f"{k} {v}" for k, v in captures.surface.value_counts().sort_index().items())
        report.text(f"Rest poses: {poses}. Support surfaces: {surfaces}.")

    counts = affordance_counts(objects, captures)
    corr = float(np.corrcoef(counts.share, counts.thesis_share)[0, 1])
    report.heading("Affordance labels", 3)
    report.table(
        ["Affordance", "positives (negatives)", "share", "thesis Table 0.9", "thesis share"],
        [
            [
                r.affordance,
                f"{r.positives} ({r.negatives})",
                r.share,
                f"{r.thesis_positives} ({r.thesis_negatives})",
                r.thesis_share,
            ]
            for r in counts.itertuples()
        ],  # fmt: skip
        caption=f"Positives per affordance over captures. Correlation of the shares with the thesis: {corr:.2f}.",
    )
    fig, ax = plt.subplots(figsize=(10, 3.6))
    x = np.arange(len(counts))
    ax.bar(x - 0.2, counts.share, 0.4, label="this dataset")
    ax.bar(x + 0.2, counts.thesis_share, 0.4, label="thesis Table 0.9")
    ax.set_xticks(x, counts.affordance, rotation=60, ha="right")
    ax.set_ylabel("share of positive captures")
    ax.legend()
    report.figure(fig, "affordance_counts", "Share of captures that afford each action: ours and the thesis dataset.")

    report.heading("Captures", 3)
    report.figure(
        contact_sheet(captures_path, captures, n_sheet, seed),
        "contact_sheet",
        "Contact sheet: colour and measured depth of a random sample of captures.",
    )
    by_material = depth_by_material(captures_path, objects, captures)
    if len(by_material):
        report.table(
            ["material", "object pixels", "share with depth"],
            [[r.material, r.pixels, r.with_depth] for r in by_material.itertuples()],
            caption="Depth returned on object pixels per material: glass and metal leave holes, as on a Kinect.",
        )

    report.heading("Catalogue", 3)
    per_cat = captures.groupby("category").size()
    rows = []
    for category, group in objects.groupby("category", sort=True):
        mats = sorted({p["material"] for parts in group.parts for p in parts})
        affs = [a for a in AFFORDANCES if group[column_name(a)].any()]
        rows.append([category, group.template.iloc[0] or "-", len(group), int(per_cat.get(category, 0)),
                     ", ".join(mats) or "-", ", ".join(affs)])  # fmt: skip
    report.table(["category", "template", "instances", "captures", "materials", "affordances"], rows)
