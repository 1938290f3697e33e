"""Report section: what grounds each affordance (feature importance, painted parts, the KL map, Table 0.10)."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from holigrasp.perception.clouds import read_cloud
from holigrasp.report.document import Report
from holigrasp.report.images import crop_painted
from holigrasp.similarity.neighbours import MAX_OCCURRENCE
from holigrasp.similarity.painting import red_blue

PER_FIGURE = 6  # affordances per importance / painting figure


def _chunks(items: list[str], size: int) -> list[list[str]]:
    return [items[i : i + size] for i in range(0, len(items), size)]


def importance_figure(importance: pd.DataFrame, labels: list[str]) -> plt.Figure:
    """Per label: bars of each group's share of ‖L‖ (left axis) and its within-group KL to uniform (right axis)."""
    groups = list(dict.fromkeys(importance.group))
    x = np.arange(len(groups))
    fig, axes = plt.subplots(len(labels), 1, figsize=(10, 2.4 * len(labels)), squeeze=False, sharex=True)
    for ax, label in zip(axes[:, 0], labels, strict=True):
        frame = importance[importance.label == label].set_index("group").loc[groups]
        ax.bar(x - 0.2, frame.share, 0.4, color="tab:blue", label="share of the magnitude")
        ax.set_ylabel("share", color="tab:blue")
        twin = ax.twinx()
        twin.bar(x + 0.2, frame.kl_uniform, 0.4, color="tab:orange", label="KL to uniform")
        twin.set_ylabel("KL (nats)", color="tab:orange")
        ax.set_title(label, fontsize=10, loc="left")
    axes[-1, 0].set_xticks(x, groups, rotation=45, ha="right")
    fig.tight_layout()
    return fig


def kl_heatmap(kl: pd.DataFrame, labels: list[str]) -> plt.Figure:
    """KL(row ‖ column) on a log colour scale; the diagonal (0) left blank."""
    matrix = kl.pivot(index="source", columns="target", values="kl").reindex(index=labels, columns=labels)
    fig, ax = plt.subplots(figsize=(9, 8))
    image = ax.imshow(np.log10(matrix.to_numpy(dtype=float)), cmap="viridis")
    ax.set_xticks(range(len(labels)), labels, rotation=90, fontsize=8)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    ax.set_xlabel("q (target)")
    ax.set_ylabel("p (source)")
    fig.colorbar(image, ax=ax, label="log10 KL(p ‖ q)")
    fig.tight_layout()
    return fig


UNSTABLE = 0.5  # a neighbour kept in fewer than half the split bootstraps is marked


def neighbour_table(neighbours: pd.DataFrame, thesis: dict[str, tuple[str, ...]], n: int) -> list[list[str]]:
    """Rows: label, our n nearest (in bold when also in the thesis's row; ``?`` when unstable under the split
    bootstrap, with its stability), the thesis's, overlap."""
    rows = []
    for _, row in neighbours.iterrows():
        ours = [row[f"neighbour_{i}"] for i in range(1, n + 1)]
        kept = [row.get(f"stability_{i}", 1.0) for i in range(1, n + 1)]
        theirs = thesis.get(row.label, ())
        cells = [(f"**{b}**" if b in theirs else b) + (f" ? ({k:.2f})" if k < UNSTABLE else "")
                 for b, k in zip(ours, kept, strict=True)]  # fmt: skip
        rows.append([row.label, *cells, ", ".join(theirs), len(set(ours) & set(theirs))])
    return rows


def variant_rows(metrics: dict) -> list[list[object]]:
    """Per divergence variant: largest k-occurrence, its skewness, thesis overlap, mean stability; default marked."""
    return [[f"**{name}** (default)" if name == metrics["default_variant"] else name, v["max_k_occurrence"],
             v["skewness"], v["mean_overlap"], v["chance_overlap"], v["mean_stability"]]
            for name, v in metrics["variants"].items()]  # fmt: skip


def hub_sentence(neighbours: pd.DataFrame, metrics: dict, n: int) -> str:
    """Which labels appear most often among the neighbours, and where their covariance traces rank."""
    counts = pd.Series(neighbours[[f"neighbour_{i}" for i in range(1, n + 1)]].to_numpy().ravel()).value_counts()
    traces = pd.Series(metrics["covariance_trace"]).rank(ascending=False).astype(int)
    top = [
        f"{name} ({count} rows, spread rank {traces[name]} of {len(traces)})" for name, count in counts.head(3).items()
    ]
    return (
        "KL(p ‖ q) is small when q is broad, so the labels whose magnitude vectors vary most between splits "
        f"(largest covariance trace) are neighbours of many: most frequent here {', '.join(top)}."
    )


def painted_figure(painted: pd.DataFrame, labels: list[str], clouds: Path, captures_path: Path) -> plt.Figure:
    """Rows: labels; columns: each painted capture as the camera saw it, red = important, blue = not."""
    captures = pd.read_parquet(captures_path).set_index("capture_id", drop=False)
    width = max(painted[painted.label.isin(labels)].groupby("label").capture_id.nunique())
    fig, axes = plt.subplots(len(labels), width, figsize=(2.8 * width, 2.6 * len(labels)), squeeze=False)
    for row_axes, label in zip(axes, labels, strict=True):
        frame = painted[painted.label == label]
        ids = list(dict.fromkeys(frame.capture_id))
        for ax, capture_id in zip(row_axes, ids + [None] * (width - len(ids)), strict=True):
            ax.axis("off")
            if capture_id is None:
                continue
            cloud, _ = read_cloud(clouds, capture_id)
            shape = int(captures.at[capture_id, "height"]), int(captures.at[capture_id, "width"])
            scores = frame[frame.capture_id == capture_id].sort_values("point").score.to_numpy()
            ax.imshow(crop_painted(shape, cloud["pixels"], red_blue(scores)))
            ax.set_title(f"{label}\n{capture_id}" if capture_id == ids[0] else capture_id, fontsize=8)
    fig.tight_layout()
    return fig


THESIS_REFERENCES = {  # kind -> (neighbour table, importance figures of the thesis and how many labels they show)
    "affordance": ("0.10", "figs 0.25–0.27 show six affordances"),
    "task": ("0.12", "figs 0.35–0.38 show four tasks"),
}


def add_similarity_section(report: Report, kind: str, directory: Path, metrics_path: Path, thesis: dict,
                           clouds: Path, captures_path: Path) -> None:  # fmt: skip
    """The section for one label kind (``affordance`` or ``task``), from the ``similarity`` stage's outputs."""
    table, figures = THESIS_REFERENCES[kind]
    importance = pd.read_parquet(directory / f"{kind}_importance.parquet")
    kl = pd.read_parquet(directory / f"{kind}_kl.parquet")
    neighbours = pd.read_parquet(directory / f"{kind}_neighbours.parquet")
    painted = pd.read_parquet(directory / f"{kind}_painted.parquet")
    metrics = json.loads(metrics_path.read_text())
    labels = neighbours.label.tolist()
    overlap = metrics["table_" + table.replace(".", "_")]
    n = overlap["neighbours"]
    title = kind.capitalize()
    report.heading(f"What grounds each {kind}")
    report.text(
        f"From the learned L of every random split: the column magnitudes averaged over the splits and normalised "
        f"(thesis §4.f.3). Left bars: each feature group's share of the total magnitude; right bars: the KL divergence "
        f"of the group's normalised magnitudes to a uniform distribution (0 = spread evenly over the group's columns, "
        f"ln n = all on one). Thesis {figures}; here all {len(labels)}."
    )
    for i, chunk in enumerate(_chunks(labels, PER_FIGURE)):
        report.figure(importance_figure(importance, chunk), f"{kind}_importance_{i}",
                      f"Feature-group importance: {', '.join(chunk)}.")  # fmt: skip
    report.heading("Parts that matter (eq. 44)", 3)
    report.text(
        "Points of positive captures, seen from the camera, painted by eq. 44: the importance weights of the "
        "point-based groups (intensity and gradient bins, colour-quantisation colours, FPFH codewords) renormalised "
        "over that subset, each point scored by the weights of its bins and codewords, divided by the object's "
        "maximum; red = most important, blue = least."
    )
    for i, chunk in enumerate(_chunks(labels, PER_FIGURE)):
        report.figure(painted_figure(painted, chunk, clouds, captures_path), f"{kind}_painted_{i}",
                      f"Eq. 44 painting: {', '.join(chunk)}.")  # fmt: skip
    report.heading(f"{title} association: the KL map and Table {table}", 3)
    variants = pd.read_parquet(directory / f"{kind}_neighbour_variants.parquet")
    report.text(
        f"Per {kind}, a Gaussian over its magnitude vectors (one per split), the covariance shrunk "
        f"({metrics['covariance'].replace('_', '-')}, mean shrinkage {metrics['mean_shrinkage']:.2f}: there are far "
        f"fewer splits than features), and the closed-form KL divergence of every ordered pair. The nearest "
        f"neighbours of p are the q with the smallest KL(p ‖ q). Our neighbours that are also in the thesis's row "
        f"are in bold: on average {metrics['variants']['kl']['mean_overlap']:.2f} of {n} per row, against "
        f"{overlap['chance_overlap']:.2f} for {n} {kind}s drawn at random. The objects, labels and sensor differ "
        f"from the thesis's, so agreement is not expected to be close. "
        f"{hub_sentence(variants[variants.variant == 'kl'], metrics, n)}"
    )
    report.figure(kl_heatmap(kl, labels), f"{kind}_kl", f"KL(p ‖ q) between the {kind} magnitude Gaussians.")
    report.table([title, *[f"{i}." for i in range(1, n + 1)], f"thesis Table {table}", "overlap"],
                 neighbour_table(variants[variants.variant == "kl"], thesis, n),
                 "The thesis's definition, KL(p ‖ q) on the raw magnitude vectors.")  # fmt: skip
    qualified = [name for name, v in metrics["variants"].items()
                 if v["max_k_occurrence"] <= MAX_OCCURRENCE and v["mean_overlap"] > v["chance_overlap"]]  # fmt: skip
    report.text(
        f"Hubs and stability (holigrasp.similarity.neighbours): a label's k-occurrence is the number of rows it "
        f"appears in; the split bootstrap ({metrics['bootstrap_resamples']} resamples of the splits) says how often "
        f"each neighbour survives. Divergence variants side by side; the default is, among the variants whose largest "
        f"k-occurrence is at most {MAX_OCCURRENCE} and whose overlap is above chance, the most stable, and if none "
        f"qualifies the one with the smallest largest k-occurrence, the more stable on a tie. Here "
        + (
            f"{len(qualified)} of {len(metrics['variants'])} qualify: {', '.join(qualified)}."
            if qualified
            else "none qualifies."
        )
    )
    report.table(["variant", "largest k-occurrence", "skewness", "thesis overlap", "chance", "mean stability"],
                 variant_rows(metrics), f"{title}s: {len(labels)} rows, {n} neighbours each.")  # fmt: skip
    report.table([title, *[f"{i}." for i in range(1, n + 1)], f"thesis Table {table}", "overlap"],
                 neighbour_table(neighbours, thesis, n),
                 f"The default table ({metrics['default_variant']}); ? marks a neighbour kept in fewer than half of the "
                 "split bootstraps (its stability in parentheses).")  # fmt: skip
