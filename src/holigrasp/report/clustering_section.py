"""Report section: CGPLVM and the clustering baselines on UCI data beside thesis Tables 0.7 and 0.8."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from holigrasp.gplvm.protocol import EXPERIMENTS, LATENT, METHODS, THESIS_AMI
from holigrasp.report.document import Report

NAMES = {"gplvm": "GP-LVM", "cgplvm": "CGPLVM", "ap": "AP", "ward": "Ward", "birch": "Birch", "gmm": "GMM",
         "mbkm": "MB K-M", "ms": "MS"}  # fmt: skip
TITLES = {
    "labelled_30_70": "Table 0.7: labelled, 30/70 (parameters by 5-fold cross-validated AMI)",
    "unlabelled_70_30": "Table 0.8: unlabelled, 70/30 (parameters by cross-validated CHI; CGPLVM by AIC, eq. 41)",
}
LATENT_TITLES = {"d2": "latent dimension 2", "d_ge2": "latent dimension ≥ 2 (cross-validated)"}


def ami_table(results: pd.DataFrame, experiment: str, latent: str) -> tuple[list[str], list[list[str]]]:
    """Mean AMI on train + test (and on train alone) per method and dataset, ours | thesis; best of a column bold."""
    part = results[(results.experiment == experiment) & (results.latent == latent)]
    datasets = list(dict.fromkeys(part.dataset))
    means = part.groupby(["dataset", "method"])[["ami", "ami_train"]].mean()
    best = {d: means.loc[d].ami.max() for d in datasets}
    rows = []
    for method in METHODS:
        row = [NAMES[method]]
        for d in datasets:
            ami, train = means.loc[(d, method)]
            cell = f"{ami:.2f} ({train:.2f})"
            row += [f"**{cell}**" if ami == best[d] else cell, f"{THESIS_AMI[experiment][latent][d][method]:.2f}"]
        rows.append(row)
    return ["Method", *[f"{d} {who}" for d in datasets for who in ("ours", "thesis")]], rows


def gap_text(results: pd.DataFrame) -> str:
    """Where CGPLVM (labelled 30/70, d = 2) misses issue 11's targets: the thesis minus 0.02, and above GP-LVM.

    The targets are read off the results; the hypotheses ruled out are those measured in BENCHMARKS.md's
    "The GP-LVM gap" (``benchmarks/bench_gplvm_gap.py``), named here so a reader of the report knows
    where the measurements are.
    """
    part = results[(results.experiment == "labelled_30_70") & (results.latent == "d2")]
    means = part.groupby(["dataset", "method"]).ami.mean()
    by_split = part.pivot_table(index=["dataset", "split"], columns="method", values="ami")
    misses = []
    for dataset in dict.fromkeys(part.dataset):
        ours, plain = means.loc[(dataset, "cgplvm")], means.loc[(dataset, "gplvm")]
        thesis = THESIS_AMI["labelled_30_70"]["d2"][dataset]["cgplvm"]
        if ours < thesis - 0.02:
            misses.append(f"{dataset} {ours:.3f} against the thesis's {thesis:.2f}")
        if ours <= plain:
            difference = (by_split.cgplvm - by_split.gplvm).loc[dataset]
            misses.append(f"{dataset} not above GP-LVM ({ours:.3f} against {plain:.3f}; CGPLVM − GP-LVM split by split "
                          f"{difference.mean():+.3f} ± {difference.std(ddof=0):.3f})")  # fmt: skip
    if not misses:
        return "CGPLVM (labelled 30/70, d = 2) is within 0.02 of the thesis and above GP-LVM on every dataset here."
    return (
        "Where CGPLVM (labelled 30/70, d = 2) misses the thesis minus 0.02 or the plain GP-LVM: "
        + "; ".join(misses)
        + '. Why is measured one hypothesis at a time on the Iris and Wine splits in BENCHMARKS.md ("The GP-LVM gap", '
        "`benchmarks/bench_gplvm_gap.py`). Three changes helped and are used: one inducing point per cluster (no "
        "merging), cross-validated standardisation, and eq. 38's prior on K_MM's correlations (k / s²) instead of "
        "its covariances, with β up to 100 (the covariance prior scales with the data's units, so one β meant "
        "different strengths on raw and standardised data). Ruled out, each by its row there: the strength "
        "β (0.1–100) of the covariance prior, β = 1000 on the correlations, 2–8 inducing points per cluster, single or average linkage, a random start instead of PCA, "
        "1 or 5 restarts, keeping the restart with the lowest AIC (eq. 41, the best clustering prior) instead of the best "
        "objective, latent dimension 3, the latent prior p(X) = N(0, α⁻¹ I) (α = 1, 10), the kernel's start "
        "(σ² from 0.01 s² to s², ℓ from 0.3 to 3), a bias or an ARD linear term added to the RBF kernel (with "
        "one inducing point per cluster the linear term leaves about two clusters on Wine), the isotropic RBF with "
        "one lengthscale (GPy's default), the inducing points started at k-means centres instead of a random "
        "subset, L-BFGS run to 3000 iterations instead of 300 (the same AMI to three digits: the fits had "
        "converged), labelling the test points by their nearest training point instead of through their latent "
        "positions (the training part's clustering limits the AMI, not the projection of new points), and "
        "reading clusters out by k-means or a full-covariance GMM on the latent points instead of through the "
        "inducing points (the GMM gains about 0.03 and is not the thesis's readout)."
    )


def clusters_found(latent: pd.DataFrame) -> str:
    """The latent figure's clusters found against those asked for (the true number of classes), per dataset.

    CGPLVM can return fewer (its ``labels_``, with a warning): an inducing point that is the nearest of none of
    the training points leaves its cluster empty. On the whole of Iris at β = 100 (unstandardised), the
    figure's setting, that is the fit Titsias' bound prefers: lengthscales 5–25 times the latent points'
    extent, so the kernel hardly varies across them and two inducing points on the data (correlation 0.99)
    explain it, the third far off. The fits that keep three clusters put their inducing points along one
    latent dimension (the other switched off) and have the better prior of eq. 38 but the lower objective
    (−150.1 against −77.4; tests/test_gplvm.py). The caption says so, lest the figure be read as the splits'
    clusterings, which the tables score.
    """
    counts = []
    for dataset, frame in latent.groupby("dataset", sort=False):
        points = frame[frame.kind == "point"]
        counts.append((dataset, points.cluster.nunique(), points.label.nunique()))
    text = (
        "Clusters found of those asked for: " + ", ".join(f"{d} {found} of {asked}" for d, found, asked in counts) + "."
    )
    fewer = [d for d, found, asked in counts if found < asked]
    if fewer:
        text += (f" On {' and '.join(fewer)} an inducing point is the nearest of no point, so its cluster is empty"
                 + (": on the whole of Iris Titsias' bound prefers lengthscales several times the latent points' "
                    "extent, under which the kernel hardly varies across them and two inducing points explain the "
                    "data, to the fits that keep three clusters, whose better clustering prior (eq. 38) does not "
                    "make up for it" if "iris" in fewer else "")
                 + ". The tables score the splits' own fits, on 30 % of the data.")  # fmt: skip
    return text


def class_order(labels) -> list[str]:
    """Class names in reading order: whole numbers by value (Vowel's 0, 1, 2, …, 10), then the rest alphabetically."""
    return sorted(set(labels), key=lambda label: (0, int(label), "") if label.isdigit() else (1, 0, label))


def latent_figure(latent: pd.DataFrame) -> plt.Figure:
    """Per dataset: CGPLVM latent points coloured by cluster, marker by true class, inducing points as crosses."""
    datasets = list(dict.fromkeys(latent.dataset))
    columns = min(len(datasets), 2)
    rows = -(-len(datasets) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(5 * columns, 4.4 * rows), squeeze=False)
    markers = "os^vD<>phP*d"
    for ax, dataset in zip(axes.ravel(), datasets, strict=False):
        frame = latent[latent.dataset == dataset]
        points, inducing = frame[frame.kind == "point"], frame[frame.kind == "inducing"]
        colours = ("tab10", 9) if points.cluster.max() < 10 else ("tab20", 19)  # Vowel has 11 clusters
        for i, label in enumerate(class_order(points.label)):
            group = points[points.label == label]
            ax.scatter(group.z1, group.z2, c=group.cluster, cmap=colours[0], vmin=0, vmax=colours[1], s=14,
                       marker=markers[i % len(markers)], label=f"class {label}")  # fmt: skip
        ax.scatter(inducing.z1, inducing.z2, c="black", marker="X", s=90, label="inducing points")
        ax.set_title(f"{dataset}: CGPLVM latent space (colour = cluster)", fontsize=10)
        ax.set_xlabel("latent 1")
        ax.set_ylabel("latent 2")
        legend = ax.legend(fontsize=7, loc="best", ncol=2 if points.label.nunique() > 6 else 1)
        for handle in legend.legend_handles[:-1]:  # class markers: shape only, the colour is the cluster's
            handle.set_color("grey")
    for ax in axes.ravel()[len(datasets) :]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def split_counts(results: pd.DataFrame) -> str:
    """How many random splits each dataset had, in words: one number when they agree, else the exceptions named."""
    counts = results.groupby("dataset", sort=False).split.nunique()
    usual = int(counts.mode().max())
    others = {}
    for dataset, count in counts.items():
        if count != usual:
            others.setdefault(int(count), []).append(dataset)
    text = f"{usual} random stratified splits per dataset and experiment"
    if others:
        text += (
            " ("
            + "; ".join(f"{n} for {' and '.join(names)}" for n, names in others.items())
            + ": dataset_splits in params.yaml)"
        )
    return text


def add_clustering_section(report: Report, results_path: Path, latent_path: Path) -> None:
    results = pd.read_parquet(results_path)
    report.heading("Clustering: CGPLVM on UCI data")
    report.text(
        f"Thesis §3.l: {split_counts(results)}. CGPLVM is a sparse "
        "GP-LVM (Titsias' bound, ARD RBF kernel, MAP over latent points, inducing inputs and hyper-parameters, "
        "L-BFGS from PCA with restarts) with the diagonal inducing-point prior of eq. 38 sharing the kernel's "
        "hyper-parameters, on K_MM's correlations k / s² by default (`uci_clustering.prior` in params.yaml; eq. 38's "
        "covariances scale with the data's units); GP-LVM is the same model with β = 0. Points go to the inducing point they correlate with "
        "most, inducing points are merged agglomeratively down to the true number of clusters, and test points get "
        "latent positions by maximising the trained model's predictive likelihood, each point on its own (a "
        "modified Newton method, so a point's position does not depend on the batch it came in). Baselines are "
        "scikit-learn's with "
        "the Table 0.5 ranges, PPCA (scikit-learn PCA) and optional standardisation, cross-validated for the GP-LVMs too "
        "in the labelled experiment (without labels they always standardise: with the covariance prior the AIC does not compare across data "
        "scales). Cells: mean AMI of training labels "
        "plus predicted test labels (AMI on the training part alone); the thesis's train + test AMI beside it. The AMI "
        "is eq. 61's, normalised by the larger of the two entropies (scikit-learn's default before 0.22), in the "
        "cross-validation as in the cells; scikit-learn's current arithmetic-mean AMI, never below it, is in the "
        "results table as ami_arithmetic. "
        "Olivetti, UMist and Gesture are not available offline and are left out."
    )
    for experiment in EXPERIMENTS:
        for latent in LATENT:
            if not ((results.experiment == experiment) & (results.latent == latent)).any():
                continue
            report.heading(f"{TITLES[experiment]}, {LATENT_TITLES[latent]}", 3)
            report.table(*ami_table(results, experiment, latent), caption="the best mean of each dataset in bold")
    report.text(gap_text(results))
    latent = pd.read_parquet(latent_path)
    report.figure(latent_figure(latent), "cgplvm_latent",
                  "CGPLVM fitted to each whole dataset (standardised or not) with the setting the labelled experiment chose most "
                  "often: latent points coloured by their cluster, marker by true class; black crosses: inducing points. "
                  + clusters_found(latent))  # fmt: skip
