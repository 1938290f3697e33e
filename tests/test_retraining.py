"""The retraining flow's library: intake into data/external or quarantine, stage order, messages, headline."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import networkx as nx
import pandas as pd
import pytest
import yaml

from holigrasp.grasping.demos import POSE_COLUMNS, TASK_COLUMNS
from holigrasp.retraining.dvc_runs import _stage_message, dvc_ran, experiment_name, needs_dvc, stage_graph, stage_order
from holigrasp.retraining.inbox import IntakeSettings, intake
from holigrasp.retraining.publish import headline, neighbour_table

from conftest import ROOT, TEST_PARAMS
from recordings import recording

pytestmark = pytest.mark.unit


@pytest.fixture()
def project(tmp_path) -> tuple[Path, IntakeSettings]:
    """A project folder with the tiny params, an empty inbox and a captures table of two ids."""
    (tmp_path / "params.yaml").write_text(TEST_PARAMS.read_text(encoding="utf-8"), encoding="utf-8")
    settings = IntakeSettings.load(tmp_path / "params.yaml")
    (tmp_path / settings.retrain.inbox).mkdir(parents=True)
    (tmp_path / "data" / "raw").mkdir(parents=True, exist_ok=True)
    pd.DataFrame({"capture_id": ["mug_000_v00", "mug_000_v01"]}).to_parquet(tmp_path / "data/raw/captures.parquet")
    return tmp_path, settings


def demonstrations(path: Path, capture: str) -> Path:
    row = dict.fromkeys(POSE_COLUMNS, 0.0) | {"approach_z": -1.0, "closing_x": 1.0, "width_m": 0.05,
                                               "depth_m": 0.02, "height_m": 0.02, "centre_z": 0.05}  # fmt: skip
    pd.DataFrame([{"capture_id": capture, **row, **dict.fromkeys(TASK_COLUMNS, True)}]).to_parquet(path)
    return path


def test_intake_takes_a_good_recording_and_quarantines_a_truncated_one(project, catalogue):
    root, settings = project
    inbox = root / settings.retrain.inbox
    recording(inbox / "kitchen_mug.mcap")
    recording(inbox / "broken.mcap", truncate=True)
    recording(inbox / "nameless.mcap")
    (inbox / "labels.yaml").write_text(yaml.safe_dump({"kitchen_mug.mcap": {"category": "mug"},
                                                      "broken.mcap": {"category": "mug"},
                                                      "still_copying.mcap": {"category": "bowl"}}))  # fmt: skip
    recording(inbox / "still_copying.mcap.part")
    report = intake(root, settings, catalogue)
    assert report.accepted == ["kitchen_mug.mcap"]
    assert set(report.quarantined) == {"broken.mcap"}
    assert "truncated or corrupt" in report.quarantined["broken.mcap"]
    assert str(inbox / "broken.mcap") in report.quarantined["broken.mcap"]  # named where the user put it
    assert sorted(report.waiting) == ["nameless.mcap (no entry in labels.yaml yet)", "still_copying.mcap.part"]
    assert report.notes and "render.source is 'sim'" in report.notes[0]
    taken = root / settings.mcap.directory / "kitchen_mug.mcap"
    assert taken.is_file() and not (inbox / "kitchen_mug.mcap").exists()
    assert yaml.safe_load((root / settings.mcap.labels).read_text()) == {
        "kitchen_mug.mcap": {"category": "mug", "object_id": "kitchen_mug"}
    }
    jail = root / settings.retrain.quarantine
    assert "truncated or corrupt" in (jail / "broken.mcap.reason.txt").read_text()
    assert (jail / "broken.mcap").is_file()
    assert sorted(p.name for p in inbox.iterdir() if p.is_file()) == ["labels.yaml", "nameless.mcap",
                                                                      "still_copying.mcap.part"]  # fmt: skip
    assert yaml.safe_load((inbox / "labels.yaml").read_text()) == {
        "still_copying.mcap": {"category": "bowl", "object_id": "still_copying"}
    }
    assert not list((root / settings.mcap.directory).glob(".*"))  # no temporary left behind
    (inbox / "still_copying.mcap.part").rename(inbox / "still_copying.mcap")  # the copy completes
    assert intake(root, settings, catalogue).accepted == ["still_copying.mcap"]
    assert not (inbox / "labels.yaml").exists()


def test_intake_leaves_files_being_written(project, catalogue):
    root, settings = project
    settings = IntakeSettings(settings.retrain.model_copy(update={"settle_s": 60.0}), settings.mcap, settings.demo_file)
    inbox = root / settings.retrain.inbox
    recording(inbox / "fresh.mcap")
    recording(inbox / "copying.mcap.part")
    old = recording(inbox / "old.mcap")
    os.utime(old, (time.time() - 120, time.time() - 120))
    report = intake(root, settings, catalogue)
    assert sorted(report.waiting) == ["copying.mcap.part", "fresh.mcap", "old.mcap (no entry in labels.yaml yet)"]
    assert (inbox / "fresh.mcap").is_file() and (inbox / "copying.mcap.part").is_file()


def test_intake_appends_demonstrations_and_rejects_unknown_captures(project, catalogue):
    root, settings = project
    inbox = root / settings.retrain.inbox
    demonstrations(inbox / "session1.parquet", "mug_000_v00")
    demonstrations(inbox / "session2.parquet", "no_such_capture")
    pd.DataFrame({"capture_id": ["mug_000_v01"]}).to_csv(inbox / "partial.csv", index=False)
    report = intake(root, settings, catalogue)
    assert report.accepted == ["session1.parquet"]
    assert "no_such_capture" in report.quarantined["session2.parquet"]
    assert "missing column" in report.quarantined["partial.csv"]
    taken = pd.read_parquet(root / settings.demo_file)
    assert taken.grasp_id.tolist() == ["session1_row00000"] and taken.capture_id.tolist() == ["mug_000_v00"]
    demonstrations(inbox / "session1.parquet", "mug_000_v01")  # same ids again
    again = intake(root, settings, catalogue)
    assert "already in" in again.quarantined["session1.parquet"]
    assert len(pd.read_parquet(root / settings.demo_file)) == 1


def test_stage_order_follows_dvc_dag():
    graph = stage_graph(ROOT)
    order = stage_order(graph)
    assert set(order) == set(yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"])
    for upstream, downstream in graph.edges:
        assert order.index(upstream) < order.index(downstream)
    assert stage_order(graph, ["features"]) == ["render", "segment", "features"]
    assert nx.ancestors(graph, "transfer") >= {"prototypes", "grasp_planning", "tasks", "render"}
    with pytest.raises(ValueError, match="unknown stage"):
        stage_order(graph, ["no_such_stage"])
    assert needs_dvc("segment", graph, {"segment"}, set()) and not needs_dvc("segment", graph, {"features"}, set())
    assert needs_dvc("tasks", graph, set(), {"render"}) and not needs_dvc("render", graph, set(), {"segment"})


def test_stage_message_prefers_the_stage_own_error():
    output = ("Running stage 'segment':\n> python stages/segment.py\nsegment: error: params.yaml: segment.seed = -1: "
              "must be >= 0\nERROR: failed to reproduce 'segment': exited with 2\n")  # fmt: skip
    assert _stage_message("segment", output) == "segment: error: params.yaml: segment.seed = -1: must be >= 0"
    assert _stage_message("render", "noise\nERROR: boom\n") == "ERROR: boom"
    assert experiment_name("gentle-otter 12/3") == "retrain-gentle-otter-12-3"
    assert not dvc_ran("render", "Stage 'render' didn't change, skipping\n")
    assert dvc_ran("render", "Stage 'render' is cached - skipping run, checking out outputs\n")
    assert dvc_ran("render", "Running stage 'render':\n> python stages/render.py\n")


def test_headline_reads_what_exists(tmp_path):
    (tmp_path / "affordances.json").write_text(json.dumps({"by_mode": {"random": {"rlmca": {"f1": 0.8123456}}}}))
    rows = headline(tmp_path)
    assert rows == [{"metric": "affordance F1, rlmca, random splits", "value": 0.8123,
                     "file": "data/metrics/affordances.json"}]  # fmt: skip
    pd.DataFrame({"label": ["Cutting"], "first": ["Hammering"]}).to_parquet(tmp_path / "n.parquet")
    assert neighbour_table(tmp_path / "n.parquet").splitlines() == ["| label | first |", "|---|---|",
                                                                    "| Cutting | Hammering |"]  # fmt: skip
    assert neighbour_table(tmp_path / "absent.parquet") == ""
