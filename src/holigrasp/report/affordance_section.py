"""Report section: per-affordance detection, a Table 0.9-style table per split mode."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from holigrasp.affordances import AFFORDANCES, THESIS_NONZERO_SHARE, THESIS_TABLE_0_9
from holigrasp.evaluation.protocol import paired_margin
from holigrasp.report.document import Report

METHODS = ("knn", "rlmca", "svm")
BASELINE_NAMES = {"knn": "kNN", "svm": "SVM"}
MODE_TITLES = {
    "random": "random 70/30 splits over captures (the thesis protocol)",
    "instance": "70/30 splits holding out whole object instances",
}


def _cell(f1: float, accuracy: float, best: bool) -> str:
    text = f"{f1:.2f} ({100 * accuracy:.1f})"
    return f"**{text}**" if best else text


def affordance_table(results: pd.DataFrame) -> list[list[str]]:
    """Rows: affordance (pos, neg), kNN, RLMCA, % non-zero columns, SVM, thesis RLMCA; the best F1 in bold."""
    means = results.groupby(["affordance", "method"])[["f1", "accuracy", "nonzero_share"]].mean()
    counts = results.groupby("affordance")[["positives", "negatives"]].first()
    rows = []
    for affordance in [a for a in AFFORDANCES if a in counts.index]:
        scores = {m: means.loc[(affordance, m)] for m in METHODS}
        best = max(s.f1 for s in scores.values())
        pos, neg = counts.loc[affordance]
        thesis_f1, thesis_acc = THESIS_TABLE_0_9[affordance]["rlmca"]
        rows.append([f"{affordance} ({pos},{neg})", _cell(scores["knn"].f1, scores["knn"].accuracy, scores["knn"].f1 == best),
                     _cell(scores["rlmca"].f1, scores["rlmca"].accuracy, scores["rlmca"].f1 == best),
                     f"{100 * scores['rlmca'].nonzero_share:.0f}%",
                     _cell(scores["svm"].f1, scores["svm"].accuracy, scores["svm"].f1 == best),
                     f"{thesis_f1:.2f} ({thesis_acc:.1f})"])  # fmt: skip
    total = results.groupby("method")[["f1", "accuracy", "nonzero_share"]].mean()
    best = total.f1.max()
    thesis_total = pd.DataFrame(THESIS_TABLE_0_9).T["rlmca"].apply(pd.Series).mean()
    rows.append(["Total", *[_cell(total.loc[m].f1, total.loc[m].accuracy, total.loc[m].f1 == best) for m in ("knn", "rlmca")],
                 f"{100 * total.loc['rlmca'].nonzero_share:.0f}%", _cell(total.loc["svm"].f1, total.loc["svm"].accuracy,
                 total.loc["svm"].f1 == best), f"{thesis_total[0]:.2f} ({thesis_total[1]:.1f})"])  # fmt: skip
    return rows


def convergence_sentence(results: pd.DataFrame) -> str:
    """How many RLMCA fits of the protocol stopped at their iteration cap, from the result rows."""
    rlmca = results[results.method == "rlmca"]
    final = int((rlmca.converged == False).sum())  # noqa: E712  (the column is nullable: None for the baselines)
    return (f"Convergence: {final} of {len(rlmca)} final RLMCA fits stopped at their iteration cap before the "
            f"tolerance, and {int(rlmca.cv_unconverged.sum())} of {int(rlmca.cv_fits.sum())} cross-validation fits "
            "at theirs (a cheaper, capped fit, as the thesis's hinge approximation).")  # fmt: skip


def choice_sentence(results: pd.DataFrame, section: str) -> str:
    """How often RLMCA's cross-validation chose each value of c and of λ per weighted target pair over the splits
    (the grids are ``{section}.c_grid`` and ``{section}.lam_per_pair_grid`` in params.yaml; a value never chosen
    does not appear)."""
    rlmca = results[results.method == "rlmca"]
    parts = []
    for column, name in (("c", "c"), ("lam_per_pair", "λ per weighted target pair")):
        shares = rlmca[column].value_counts(normalize=True).sort_index()
        parts.append(f"{name} " + ", ".join(f"{value:g} in {share:.0%}" for value, share in shares.items()))
    return (f"RLMCA's cross-validated choices over its {len(rlmca)} final fits (grids `{section}.c_grid` and "
            f"`{section}.lam_per_pair_grid` in params.yaml): " + "; ".join(parts) + ".")  # fmt: skip


def margin_sentence(results: pd.DataFrame, label_column: str) -> str:
    """RLMCA against each baseline split by split (:func:`holigrasp.evaluation.protocol.paired_margin`); within two
    standard errors of zero is called a tie."""
    parts = []
    for baseline in [m for m in ("knn", "svm") if m in set(results.method)]:
        mean, se = paired_margin(results, label_column, baseline)
        verdict = "a tie" if not abs(mean) > 2 * se else ("RLMCA ahead" if mean > 0 else "RLMCA behind")
        parts.append(f"RLMCA − {BASELINE_NAMES[baseline]} {mean:+.3f} ± {se:.3f} ({verdict})")
    return (
        f"F1 difference split by split (mean over the {label_column}s of a split, then mean ± standard error over "
        f"{results.split.nunique()} splits; within two standard errors a tie): " + ", ".join(parts) + "."
    )


def add_affordance_section(report: Report, results_path: Path) -> None:
    results = pd.read_parquet(results_path)
    report.heading("Affordance detection")
    report.text(
        "Per affordance, a binary problem: RLMCA (d = 3, k = 3, c and λ cross-validated, λ given per weighted target "
        "pair so that a fold's fit and the final fit weigh it alike; every fold fit starts from its own random L and "
        "the best-scoring fold's transform starts the final fit, §3.d.1) with a kNN classifier on top, against kNN "
        "and a linear SVM "
        f"with a cross-validated PCA dimension (0–20). Cells: mean F1 (accuracy %) over {results.split.nunique()} "
        "splits; the best F1 of a row in bold; % = RLMCA's mean share of non-zero columns of L "
        f"(thesis: {THESIS_NONZERO_SHARE:.0%}). The last column is RLMCA's row of thesis Table 0.9 (real Kinect data, "
        "265 captures), for orientation only: the objects, labels and sensor differ. "
        + convergence_sentence(results)
        + " "
        + choice_sentence(results, "affordances")
        + " The thesis names no grid for λ; how this one was chosen, one setting at a time on held-out instances, is "
        'README\'s "The λ grid, measured".'
    )
    for mode, frame in results.groupby("mode", sort=False):
        report.heading(f"Table 0.9, {MODE_TITLES.get(mode, mode)}", 3)
        report.table(
            ["Affordance (pos,neg)", "kNN", "RLMCA", "% non-zero", "SVM", "thesis RLMCA"],
            affordance_table(frame),
            margin_sentence(frame, "affordance"),
        )
