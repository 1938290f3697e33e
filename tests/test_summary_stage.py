"""The ``summary`` stage: the headline file DVC prints in 100 columns, and the plots' data, from hand-made metrics."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import run_stage

DVC = Path(sys.executable).parent / "dvc"


@pytest.fixture
def inputs(tmp_path) -> dict[str, Path]:
    """Metrics files with known numbers at the summary's keys, and small result tables."""
    metrics = tmp_path / "metrics"
    metrics.mkdir()
    f1 = {"by_mode": {"random": {"rlmca": {"f1": 0.8216}, "knn": {"f1": 0.7598}}}}
    files = {
        "affordances": f1,
        "tasks": {"by_mode": {"random": {"rlmca": {"f1": 0.72349}}}},
        "similarity": {"table_0_10": {"mean_overlap": 1.0}},
        "uci_metric": {"iris": {"rlmca": {"accuracy": 0.91}, "lmca": {"accuracy": 0.92}}},
        "uci_clustering": {"labelled_30_70": {"d2": {"iris": {"cgplvm": 0.66884, "mbkm": 0.75}}}},
        "grasp_planning": {"planners": {"ours": {"overall": {"both_at_1": 0.345588}}}},
        "transfer": {"ablations": {"both": {"matrix": {"task_success": 0.797872}}}},
    }
    for stem, content in files.items():
        (metrics / f"{stem}.json").write_text(json.dumps(content))
    rng = np.random.default_rng(0)
    rows = [
        {"affordance": a, "mode": m, "method": k, "f1": float(rng.uniform())}
        for a in ("Cutting", "Pouring")
        for m in ("random", "instance")
        for k in ("rlmca", "knn")
        for _ in range(3)
    ]
    pd.DataFrame(rows).to_parquet(tmp_path / "affordances.parquet")
    pd.DataFrame(rows).rename(columns={"affordance": "task"}).to_parquet(tmp_path / "tasks.parquet")
    pd.DataFrame({"iou": [0.01, 0.52, 0.97, 0.99, 1.0, None]}).to_parquet(tmp_path / "quality.parquet")
    return {"metrics": metrics, "root": tmp_path}


def summary_args(inputs) -> list:
    root = inputs["root"]
    return ["--metrics-dir", inputs["metrics"], "--summary", root / "out" / "summary.json",
            "--affordance-results", root / "affordances.parquet", "--task-results", root / "tasks.parquet",
            "--quality", root / "quality.parquet", "--plots", root / "out" / "plots"]  # fmt: skip


def test_headline_figures_and_plot_data(inputs):
    run_stage("summary.py", *summary_args(inputs))
    out = inputs["root"] / "out"
    assert json.loads((out / "summary.json").read_text()) == {
        "f1": {"rlmca": 0.822, "knn": 0.76}, "task_f1": 0.723, "overlap": 1.0, "ami": 0.669, "grasp": 0.346,
        "transfer": 0.798}  # fmt: skip
    table = pd.read_parquet(inputs["root"] / "affordances.parquet")
    expected = table[table["mode"] == "random"].groupby(["affordance", "method"]).f1.mean()
    records = json.loads((out / "plots" / "affordance_f1.json").read_text())
    assert {(r["affordance"], m): r[m] for r in records for m in ("rlmca", "knn")} == pytest.approx(
        {k: round(v, 4) for k, v in expected.items()})  # fmt: skip
    histogram = json.loads((out / "plots" / "segmentation_iou.json").read_text())
    assert len(histogram) == 20 and sum(h["captures"] for h in histogram) == 5  # the NaN (unsegmented) left out
    assert histogram[-1] == {"iou": 0.95, "captures": 3}  # 1.0 falls in the last, closed bin
    assert json.loads((out / "plots" / "uci_accuracy.json").read_text()) == [
        {"dataset": "iris", "rlmca": 0.91, "lmca": 0.92}]  # fmt: skip


def test_dvc_metrics_show_fits_in_100_columns(inputs, tmp_path):
    """The real ``dvc metrics show`` on the file the stage wrote, in a scratch repository."""
    repo = tmp_path / "repo"
    (repo / "data" / "metrics").mkdir(parents=True)
    run_stage("summary.py", *summary_args(inputs)[:2], "--summary", repo / "data/metrics/summary.json",
              *summary_args(inputs)[4:])  # fmt: skip
    (repo / "dvc.yaml").write_text("metrics:\n  - data/metrics/summary.json\n")
    env = {**os.environ, "DVC_NO_ANALYTICS": "1"}
    subprocess.run(["git", "init", "-q"], cwd=repo, check=True)
    subprocess.run([DVC, "init", "-q"], cwd=repo, check=True, env=env)
    shown = subprocess.run([DVC, "metrics", "show", "data/metrics/summary.json"], cwd=repo, check=True, env=env,
                           capture_output=True, text=True).stdout  # fmt: skip
    lines = shown.splitlines()
    assert "transfer" in lines[0] and "0.798" in lines[1]
    assert max(map(len, lines)) <= 100, shown


def test_a_missing_metric_is_named_and_the_old_summary_kept(inputs):
    run_stage("summary.py", *summary_args(inputs))
    summary = inputs["root"] / "out" / "summary.json"
    before = summary.read_bytes()
    (inputs["metrics"] / "transfer.json").write_text(json.dumps({"ablations": {}}))
    result = run_stage("summary.py", *summary_args(inputs), check=False)
    assert result.returncode == 2
    assert "transfer.json: no metric 'ablations.both.matrix.task_success' (missing 'both')" in result.stderr
    assert summary.read_bytes() == before
