"""The ``prototypes`` stage on the tiny dataset: prototypes of both routes, AMI, and the held-out fits executed."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from holigrasp.grasping.objects import SHAPE_CLASSES
from holigrasp.sim.lift import REASONS

from conftest import prototypes_args, run_stage

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def test_each_method_and_cluster_count_gives_that_many_prototypes(prototyped):
    table = pd.read_parquet(prototyped / "prototypes.parquet")
    assert set(table.method) == {"detry", "cgplvm"}
    for (_method, k), frame in table.groupby(["method", "clusters"]):
        assert len(frame) <= k and frame.prototype.tolist() == list(range(len(frame)))
        assert all(row.grasp_id in row.members for row in frame.itertuples())
        assert all(len(points) > 0 and len(points[0]) == 3 for points in frame.box_points)
    assert set(table["shape"]) <= set(SHAPE_CLASSES)


def test_metrics_names_later_checks_rely_on(prototyped):
    metrics = json.loads((prototyped / "prototypes.json").read_text())
    for method in ("detry", "cgplvm"):
        assert set(metrics["ami"][method]) == {"2", "3"}
        assert all(-1.0 <= v <= 1.0 for v in metrics["ami"][method].values())
    assert {"random", "antipodal", "detry_2", "cgplvm_3"} <= set(metrics["held_out_lift_success"])
    fitted = pd.read_parquet(prototyped / "fitted.parquet")
    assert set(fitted.outcome) <= set(REASONS) | {"no grasp synthesized"}


def test_two_runs_give_identical_tables(rendered, segmented, demonstrated, grasp_planned, prototyped, tmp_path):
    run_stage("prototypes.py", *prototypes_args(rendered, segmented, demonstrated, grasp_planned, tmp_path))
    for name in ("prototypes.parquet", "latent.parquet", "fitted.parquet"):
        assert (tmp_path / name).read_bytes() == (prototyped / name).read_bytes(), name
