"""benchmarks/compare_runs.py and run.py's repeatability section, on two made-up BENCHMARKS.md texts."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from compare_runs import AGREEMENT, agreement, ratios, with_agreement  # noqa: E402

pytestmark = pytest.mark.unit


def benchmarks(svm: str, knn: str, other: str = "2 (1.9–2.1)") -> str:
    return f"""# Benchmarks

## Protocol building blocks

The building blocks.

| ours | ms | peer / ours, run by run | same answer |
|---|---|---|---|
| linear SVM | 119 (112–157) | {svm} | objective 45.5 |
| linear SVM | 119 (112–157) | 3 (2–4) tie-free | dual |
| kNN vote | 0.8 (0.8–0.9) | {knn} | 80 of 80 |

Notes.

## Another benchmark

Another.

| what | time / peer, run by run |
|---|---|
| thing | {other} |
"""


def test_ratios_are_read_from_run_by_run_columns_only_and_repeated_labels_numbered():
    found = ratios(benchmarks("34.8 (23.3–37.2)", "5.06 (4.99–5.32) tie"))
    section = "Protocol building blocks"
    assert found == {
        (section, "linear SVM", "peer / ours, run by run"): (34.8, 23.3, 37.2),
        (section, "linear SVM #2", "peer / ours, run by run"): (3.0, 2.0, 4.0),
        (section, "kNN vote", "peer / ours, run by run"): (5.06, 4.99, 5.32),
        ("Another benchmark", "thing", "time / peer, run by run"): (2.0, 1.9, 2.1),
    }  # the "ms" column's ranges are times, not ratios


def test_two_runs_agree_only_when_each_median_lies_in_the_other_range():
    old = ratios(benchmarks("34.8 (23.3–37.2)", "5.06 (4.99–5.32)"))
    # the SVM's new median 30 is inside the old range and 34.8 inside the new one; the kNN's 5.4 is outside
    new = ratios(benchmarks("30 (25–36)", "5.4 (5.3–5.5)"))
    verdict = {key[1]: ok for key, _, _, ok in agreement(old, new)}
    assert verdict == {"linear SVM": True, "linear SVM #2": True, "kNN vote": False, "thing": True}
    # one way is not enough: 5.2 lies in the old range, but the old 5.06 is outside the new 5.1–5.3
    one_way = ratios(benchmarks("34.8 (23.3–37.2)", "5.2 (5.1–5.3)"))
    assert {key[1]: ok for key, _, _, ok in agreement(old, one_way)}["kNN vote"] is False


def test_the_repeatability_section_compares_only_the_benchmarks_run_again_and_replaces_its_old_self():
    previous = benchmarks("34.8 (23.3–37.2)", "5.06 (4.99–5.32)", other="2 (1.9–2.1)")
    text = benchmarks("30 (25–36)", "5.4 (5.3–5.5)", other="9 (8–10)")
    once = with_agreement(text, previous, rerun=["The building blocks."])
    assert f"## {AGREEMENT}" in once and "2 of 3 ratios agree." in once  # "Another benchmark" was not rerun
    # 34.8 → 30, 3 → 3, 5.06 → 5.4
    assert "2 of 3 ratios agree. The medians moved by 14 % at most, and by 6.7 % or less for half of them." in once
    assert (
        "| Protocol building blocks | kNN vote | peer / ours, run by run | 5.06 (4.99–5.32) | 5.4 (5.3–5.5) |" in once
    )
    twice = with_agreement(once, once, rerun=["The building blocks."])
    assert twice.count(f"## {AGREEMENT}") == 1 and "3 of 3 ratios agree. The medians moved by 0 % at most" in twice
    assert with_agreement(text, None, rerun=["The building blocks."]) == text


def test_a_rerun_without_ratios_keeps_the_last_repeatability_section():
    previous = benchmarks("34.8 (23.3–37.2)", "5.06 (4.99–5.32)")
    compared = with_agreement(benchmarks("30 (25–36)", "5.4 (5.3–5.5)"), previous, rerun=["The building blocks."])
    quality = compared.replace(
        "## Another benchmark",
        "## Quality\n\nA table of quality figures.\n\n"
        "| what | AMI |\n|---|---|\n| CGPLVM | 0.66 |\n\n## Another benchmark",
    )
    assert with_agreement(quality, compared, rerun=["A table of quality figures."]) == quality
    assert "2 of 3 ratios agree." in quality
