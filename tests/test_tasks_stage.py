"""The ``tasks`` stage on synthetic grasp features whose task labels are thresholds on known columns."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest

from holigrasp.grasping.demos import DEMOS, POSE_COLUMNS
from holigrasp.grasping.tasks import TASKS, task_column
from holigrasp.io.tables import write_table

from conftest import TEST_PARAMS, run_stage

pytestmark = pytest.mark.integration
GROUPS = [["o_shape", ["o_shape_a", "o_shape_b"]], ["axis_position", ["axis_position_1", "axis_position_2"]],
          ["noise", [f"noise_{i}" for i in range(6)]]]  # fmt: skip
COLUMNS = [c for _, cols in GROUPS for c in cols]
DRIVER = {task: i % 4 for i, task in enumerate(TASKS)}  # the column each task's label thresholds


def synthetic(root, categories=8, objects_per_category=3, grasps=6, seed=0, unlabel=None):
    """Grasps on objects in categories; task t is positive where column DRIVER[t] of the grasp exceeds 0."""
    rng = np.random.default_rng(seed)
    rows, feats = [], {"grasp_id": [], "capture_id": [], "object_id": [], "category": [], **{c: [] for c in COLUMNS}}
    for c in range(categories):
        for o in range(objects_per_category):
            oid, cid = f"cat{c}_{o:02d}", f"cat{c}_{o:02d}_v00"
            for g in range(grasps):
                x = rng.normal(size=len(COLUMNS))
                gid = f"{cid}_g{g:02d}"
                rows.append({**dict.fromkeys(DEMOS.names), "grasp_id": gid, "capture_id": cid, "object_id": oid,
                             "category": f"cat{c}", "source": "file", "intent": "", "flipped": "",
                             **dict.fromkeys(POSE_COLUMNS, 0.0), "box_points": 50,
                             **{task_column(t): bool(x[DRIVER[t]] > 0) for t in TASKS}})  # fmt: skip
                for key, value in (("grasp_id", gid), ("capture_id", cid), ("object_id", oid), ("category", f"cat{c}")):
                    feats[key].append(value)
                for column, value in zip(COLUMNS, x, strict=True):
                    feats[column].append(float(value))
    if unlabel is not None:
        for row in rows:
            row[task_column(unlabel)] = None
    write_table(root / "demos.parquet", rows, DEMOS)
    schema = pa.schema([(k, pa.string()) for k in ("grasp_id", "capture_id", "object_id", "category")]
                       + [(c, pa.float64()) for c in COLUMNS])  # fmt: skip
    write_table(root / "grasps.parquet", feats, schema, {"groups": GROUPS})


def args(root, out):
    return ["--params", TEST_PARAMS, "--features", root / "grasps.parquet", "--demos", root / "demos.parquet",
            "--results", out / "results.parquet", "--transforms", out / "transforms.npz",
            "--metrics", out / "tasks.json", "--no-progress"]  # fmt: skip


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    root = tmp_path_factory.mktemp("tasks")
    synthetic(root)
    run_stage("tasks.py", *args(root, root / "out"))
    return root / "out"


def test_every_task_mode_split_and_method_is_scored(evaluated):
    results = pd.read_parquet(evaluated / "results.parquet")
    assert set(results.method) == {"knn", "rlmca", "svm", "random"}
    assert set(results["mode"]) == {"random", "instance", "category"}
    assert len(results) == len(TASKS) * 3 * 2 * 4
    rlmca, chance = results[results.method == "rlmca"], results[results.method == "random"]
    assert rlmca.f1.mean() > 0.8 > 0.6 > chance.f1.mean()  # a threshold on one column; random says yes half the time


def test_metrics_names_later_checks_rely_on(evaluated):
    metrics = json.loads((evaluated / "tasks.json").read_text())
    for mode in ("random", "instance", "category"):
        for method in ("knn", "rlmca", "svm", "random"):
            assert 0 <= metrics["by_mode"][mode][method]["f1"] <= 1
            assert 0 <= metrics["by_mode"][mode][method]["accuracy"] <= 1
        assert 0 < metrics["by_mode"][mode]["rlmca"]["nonzero_share"] <= 1
    assert metrics["tasks"] == len(TASKS) and set(metrics["per_task"]) == set(TASKS)


def test_each_task_weighs_its_driving_column(evaluated):
    with np.load(evaluated / "transforms.npz", allow_pickle=False) as npz:
        assert npz["columns"].tolist() == COLUMNS
        for task in TASKS:
            L = npz[f"{task}/random/00"]
            assert np.linalg.norm(L, axis=0).argmax() == DRIVER[task]


def test_a_task_nobody_labelled_is_a_clear_error(tmp_path):
    synthetic(tmp_path, unlabel="Tool")
    result = run_stage("tasks.py", *args(tmp_path, tmp_path / "out"), check=False)
    assert result.returncode == 2 and "no grasp is labelled for task Tool" in result.stderr
    assert not (tmp_path / "out").exists()
