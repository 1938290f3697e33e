"""The ``report`` stage on the tiny pipeline outputs: every figure it links exists."""

from __future__ import annotations

import re

import numpy as np
import pytest

from holigrasp.affordances import AFFORDANCES
from holigrasp.io.schemas import AFFORDANCE_RESULTS as RESULTS
from holigrasp.io.tables import write_table

from conftest import TEST_PARAMS, run_stage

pytestmark = pytest.mark.integration


def affordance_results(path):
    """A results table of the ``affordances`` stage's schema with made-up scores."""
    rng = np.random.default_rng(0)
    rows = [{**dict.fromkeys(RESULTS.names), "affordance": a, "mode": mode, "split": 0, "method": m,
             "f1": float(rng.uniform()), "accuracy": float(rng.uniform()), "positives": 10, "negatives": 20,
             "nonzero_share": 0.3 if m == "rlmca" else None}
            for a in AFFORDANCES for mode in ("random", "instance") for m in ("knn", "rlmca", "svm")]  # fmt: skip
    write_table(path, rows, RESULTS)
    return path


def test_report_links_every_figure(rendered, segmented, featurised, tmp_path):
    reports = tmp_path / "reports"
    results = affordance_results(tmp_path / "results.parquet")
    run_stage(
        "report.py", "--params", TEST_PARAMS, "--objects", rendered / "objects.parquet",
        "--captures", rendered / "captures.parquet", "--quality", segmented / "segment_quality.parquet",
        "--clouds", segmented / "clouds", "--features", featurised / "objects.parquet",
        "--point-words", featurised / "point_words.parquet", "--features-metrics", featurised / "features.json",
        "--affordance-results", results, "--html", reports / "index.html", "--markdown", reports / "report.md", "--figures", reports / "figures",
    )  # fmt: skip
    html = (reports / "index.html").read_text()
    sources = re.findall(r"<img src='([^']+)'", html)
    expected = {"contact_sheet", "affordance_counts", "segmentation_iou", "point_words"}
    assert expected <= {s.removeprefix("figures/").removesuffix(".png") for s in sources}
    assert all((reports / s).is_file() for s in sources)
    markdown = (reports / "report.md").read_text()
    assert all(f"| {a} |" in markdown for a in AFFORDANCES)
    assert "| fpfh_3cm |" in markdown and "## Segmentation" in markdown
    assert "### Table 0.9, random 70/30 splits" in markdown and "### Table 0.9, 70/30 splits holding out" in markdown
    assert "| Containing (10,20) |" in markdown and "**" in markdown and "<b>" in html


def test_report_refuses_figures_away_from_the_html(rendered, tmp_path):
    result = run_stage(
        "report.py", "--objects", "x", "--captures", "x", "--quality", "x", "--clouds", "x", "--features", "x",
        "--point-words", "x", "--features-metrics", "x", "--affordance-results", "x", "--html", tmp_path / "a" / "index.html",
        "--markdown", tmp_path / "a" / "report.md", "--figures", tmp_path / "b" / "figures", check=False,
    )  # fmt: skip
    assert result.returncode == 2 and "--figures must be a directory beside --html" in result.stderr
