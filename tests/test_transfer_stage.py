"""The ``transfer`` stage on a rendered scene of three main-axis objects, checked against the table it writes."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
from mcap.reader import make_reader

from holigrasp.perception.clouds import read_cloud

from conftest import SCENE, run_stage, scene_profile, transfer_args

pytestmark = [pytest.mark.integration]


def test_the_table_names_every_cell_and_its_errors_follow_from_the_demonstrations(transferred):
    results = pd.read_parquet(transferred / "results.parquet")
    for column in ("category", "object_id", "task", "kind", "ablation", "relative_position", "held_out", "lifted",
                   "task_done", "error_points"):  # fmt: skip
        assert column in results.columns
    demos = results[results.kind == "demonstrated"]
    assert set(demos.category) == set(SCENE) and set(demos.task) == {"store", "pour", "shake"}
    inferred = results[results.kind == "inferred"]
    assert set(inferred.ablation) == {"both", "task_only", "gripper_only"}
    assert set(inferred.experiment) == {"thesis", "matrix"}
    held = demos.groupby(["category", "task"]).relative_position.mean()  # recomputed from the demonstrations
    for row in inferred.dropna(subset=["relative_position"]).itertuples():
        assert row.error_points == pytest.approx(100 * abs(row.relative_position - held[(row.category, row.task)]))
    assert (inferred.task_done <= inferred.lifted).all()  # done needs held through the motion


def test_relative_positions_are_heights_on_the_standing_cloud(transferred, scene):
    """A standing object's main axis is the vertical: u = (z − z_min) / (z_max − z_min) of the grasp centre."""
    results = pd.read_parquet(transferred / "results.parquet").dropna(subset=["relative_position"])
    for capture_id, rows in results.groupby("capture_id"):
        z = read_cloud(scene / "clouds", capture_id)[0]["points"][:, 2]
        expected = (rows.centre_z - z.min()) / (z.max() - z.min())
        np.testing.assert_allclose(rows.relative_position, expected, atol=1e-9)


def test_the_metrics_aggregate_the_table(transferred):
    results = pd.read_parquet(transferred / "results.parquet")
    metrics = json.loads((transferred / "transfer.json").read_text())
    thesis = results[(results.experiment == "thesis") & (results.ablation == "both")].dropna(subset=["error_points"])
    per_cell = thesis.groupby(["category", "task"]).error_points.mean()
    assert metrics["mae_thesis_cells"] == pytest.approx(per_cell.mean(), abs=1e-3)
    assert len(per_cell) == 4  # salt shaker store / pour, water bottle store / shake
    matrix = results[(results.experiment == "matrix") & (results.ablation == "both")]
    cells = matrix.dropna(subset=["error_points"]).groupby(["category", "task"]).error_points.mean()
    assert metrics["mae_all"] == pytest.approx(cells.mean(), abs=1e-3)
    assert metrics["p90_all"] == pytest.approx(np.percentile(cells, 90), abs=1e-3)
    for ablation, figures in metrics["ablations"].items():
        part = matrix if ablation == "both" else results[(results.experiment == "matrix") &
                                                         (results.ablation == ablation)]  # fmt: skip
        assert figures["matrix"]["task_success"] == pytest.approx(part.task_done.mean(), abs=1e-6)
    kinds = {c: {t: v["kind"] for t, v in tasks.items()} for c, tasks in metrics["thesis_table"].items()}
    assert kinds["cuboid_shaker"] == {"store": "Dem.", "pour": "Dem.", "shake": "Dem."}
    assert kinds["salt_shaker"] == {"store": "Per.", "pour": "Per.", "shake": "Dem."}
    with open(transferred / "frames.mcap", "rb") as stream:
        topics = {c.topic for c in make_reader(stream).get_summary().channels.values()}
    assert "/transfer/cuboid_shaker/pour" in topics and "/transfer/salt_shaker/store" in topics


def test_two_runs_give_identical_tables(transferred, scene, prototyped, tmp_path):
    run_stage("transfer.py", *transfer_args(scene, prototyped, tmp_path))
    first = pd.read_parquet(transferred / "results.parquet").drop(columns="seconds")
    pd.testing.assert_frame_equal(first, pd.read_parquet(tmp_path / "results.parquet").drop(columns="seconds"))
    a, b = (json.loads((d / "transfer.json").read_text()) for d in (transferred, tmp_path))
    assert {k: v for k, v in a.items() if k != "timing"} == {k: v for k, v in b.items() if k != "timing"}


@pytest.mark.parametrize(
    "change, message",
    [
        ({"prototype_clusters": 7}, "no detry prototypes with 7 clusters"),
        ({"thesis_cells": {"potato_box": ["store"], "salt_shaker": ["shake"]}},
         r"no standing segmented capture of the thesis categories \['potato_box'\]"),
        ({"samples": 0}, r"transfer.samples = 0: must be >= 10"),
    ],
)  # fmt: skip
def test_bad_input_names_what_is_wrong_and_writes_nothing(scene, prototyped, tmp_path, change, message):
    params = scene_profile(tmp_path / "params.yaml", **change)
    result = run_stage("transfer.py", *transfer_args(scene, prototyped, tmp_path, params), check=False)
    assert result.returncode != 0
    assert re.search(message, result.stderr), result.stderr
    assert not (tmp_path / "results.parquet").exists() and not (tmp_path / "transfer.json").exists()
