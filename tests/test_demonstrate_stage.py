"""The ``demonstrate`` stage: simulated demonstrations on the tiny dataset, and recorded files row by row."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from holigrasp.grasping.demos import POSE_COLUMNS, TASK_COLUMNS
from holigrasp.grasping.tasks import TASKS, task_column

from conftest import TEST_PARAMS, demonstrate_args, run_stage

pytestmark = pytest.mark.integration


args = demonstrate_args


def test_every_grasp_has_a_pose_a_box_and_a_label_for_every_task(demonstrated):
    demos = pd.read_parquet(demonstrated / "demos.parquet")
    assert len(demos) >= 10 and demos.grasp_id.is_unique
    approach = demos[["approach_x", "approach_y", "approach_z"]].to_numpy()
    closing = demos[["closing_x", "closing_y", "closing_z"]].to_numpy()
    np.testing.assert_allclose(np.linalg.norm(approach, axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose((approach * closing).sum(1), 0.0, atol=1e-9)
    assert (demos[["width_m", "depth_m", "height_m"]] > 0).all().all() and (demos.box_points > 0).all()
    assert demos[TASK_COLUMNS].notna().all().all()
    metrics = json.loads((demonstrated / "demonstrate.json").read_text())
    assert metrics["grasps"] == len(demos) and set(metrics["per_task"]) == set(TASKS)
    assert sum(metrics["per_intent"].values()) == len(demos)


def test_two_runs_give_identical_files(demonstrated, rendered, segmented, tmp_path):
    run_stage("demonstrate.py", *args(TEST_PARAMS, rendered, segmented, tmp_path))
    assert (tmp_path / "demos.parquet").read_bytes() == (demonstrated / "demos.parquet").read_bytes()


def recorded_params(tmp_path, file, strict):
    text = TEST_PARAMS.read_text()
    text = text.replace(
        "  source: sim               # sim = the simulated demonstrator", "  source: file              # sim"
    )
    text = text.replace("  file: data/external/demos.parquet", f"  file: {file}")
    text = text.replace("  strict: true ", f"  strict: {'true' if strict else 'false'} ")
    path = tmp_path / "params.yaml"
    path.write_text(text)
    return path


def recorded_file(demonstrated, tmp_path, corrupt: dict | None = None, drop: str | None = None):
    """A CSV of the simulated grasps as a lab would record them; ``corrupt`` row -> (column, value)."""
    demos = pd.read_parquet(demonstrated / "demos.parquet")
    frame = demos[["grasp_id", "capture_id", *POSE_COLUMNS, *TASK_COLUMNS]].copy()
    for row, (column, value) in (corrupt or {}).items():
        frame[column] = frame[column].astype(object)
        frame.loc[row, column] = value
    if drop:
        frame = frame.drop(columns=drop)
    path = tmp_path / "recorded.csv"
    frame.to_csv(path, index=False)
    return path


def test_a_recorded_file_enters_through_the_same_stage(demonstrated, rendered, segmented, tmp_path):
    path = recorded_file(demonstrated, tmp_path)
    run_stage("demonstrate.py", *args(recorded_params(tmp_path, path, True), rendered, segmented, tmp_path))
    ours = pd.read_parquet(tmp_path / "demos.parquet")
    sim = pd.read_parquet(demonstrated / "demos.parquet")
    assert ours.grasp_id.tolist() == sim.grasp_id.tolist() and (ours.source == "file").all()
    assert (ours.box_points.to_numpy() == sim.box_points.to_numpy()).all()
    for column in TASK_COLUMNS:
        assert (ours[column] == sim[column]).all()


@pytest.mark.parametrize(
    "corrupt, message",
    [
        ({0: ("capture_id", "nowhere_v00")}, "row 0: unknown or unsegmented capture 'nowhere_v00'"),
        ({1: ("approach_x", 3.0)}, "row 1: approach vector has norm"),
        ({2: ("centre_z", 5.0)}, "row 2: no point of capture"),
        ({3: (task_column("Tool"), "maybe")}, "row 3: task_tool: 'maybe' is not true/false/1/0/empty"),
    ],
)
def test_invalid_rows_stop_a_strict_run_and_name_the_row(demonstrated, rendered, segmented, tmp_path, corrupt, message):
    path = recorded_file(demonstrated, tmp_path, corrupt)
    out = tmp_path / "out"
    out.mkdir()
    (out / "demos.parquet").write_bytes(b"earlier")
    result = run_stage("demonstrate.py", *args(recorded_params(tmp_path, path, True), rendered, segmented, out),
                       check=False)  # fmt: skip
    assert result.returncode == 2 and message in result.stderr, result.stderr
    assert (out / "demos.parquet").read_bytes() == b"earlier"  # the earlier artifact is intact


def test_a_lenient_run_skips_invalid_rows_and_records_why(demonstrated, rendered, segmented, tmp_path):
    path = recorded_file(demonstrated, tmp_path, {0: ("capture_id", "nowhere_v00"), 1: ("approach_x", 3.0)})
    run_stage("demonstrate.py", *args(recorded_params(tmp_path, path, False), rendered, segmented, tmp_path))
    demos = pd.read_parquet(tmp_path / "demos.parquet")
    metrics = json.loads((tmp_path / "demonstrate.json").read_text())
    total = len(pd.read_parquet(demonstrated / "demos.parquet"))
    assert len(demos) == total - 2 and metrics["rejected_rows"] == 2
    assert [r["row"] for r in metrics["rejected_first"]] == [0, 1]


def test_a_missing_task_column_names_it(demonstrated, rendered, segmented, tmp_path):
    path = recorded_file(demonstrated, tmp_path, drop=task_column("Squeeze"))
    result = run_stage("demonstrate.py", *args(recorded_params(tmp_path, path, True), rendered, segmented, tmp_path),
                       check=False)  # fmt: skip
    assert result.returncode == 2 and "missing column(s) task_squeeze" in result.stderr


def test_the_thesis_counts_keep_at_most_table_0_11_per_task(demonstrated, rendered, segmented, tmp_path):
    from holigrasp.grasping.tasks import THESIS_COUNTS

    params = tmp_path / "params.yaml"
    params.write_text(TEST_PARAMS.read_text().replace("  counts: full ", "  counts: thesis "))
    run_stage("demonstrate.py", *args(params, rendered, segmented, tmp_path))
    demos = pd.read_parquet(tmp_path / "demos.parquet")
    full = pd.read_parquet(demonstrated / "demos.parquet")
    assert demos.grasp_id.tolist() == full.grasp_id.tolist()  # the same grasps, fewer labels
    for task, (positives, negatives) in THESIS_COUNTS.items():
        labels = demos[task_column(task)].dropna().astype(bool)
        available = full[task_column(task)].astype(bool)
        assert labels.sum() == min(positives, available.sum()) and (~labels).sum() == min(negatives, (~available).sum())
        kept = demos[task_column(task)].notna()
        assert (demos.loc[kept, task_column(task)] == full.loc[kept, task_column(task)]).all()
