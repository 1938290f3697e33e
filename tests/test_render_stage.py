"""The ``render`` and ``report`` stage commands on the tiny profile."""

from __future__ import annotations

import hashlib
import json
import re

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from holigrasp.affordances import AFFORDANCES, column_name
from holigrasp.io.capture_index import read_capture
from holigrasp.io.tables import read_metadata

from conftest import TEST_PARAMS, render_args, run_stage
from recordings import synthetic_frame, write_recording

pytestmark = pytest.mark.integration


def digest_tree(root) -> dict[str, str]:
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def profile(tmp_path, name="params.yaml", **render_changes):
    raw = yaml.safe_load(TEST_PARAMS.read_text())
    for key, value in render_changes.items():
        target = raw["render"]
        *parents, leaf = key.split("__")
        for parent in parents:
            target = target[parent]
        target[leaf] = value
    path = tmp_path / name
    path.write_text(yaml.safe_dump(raw))
    return path


def test_outputs_and_schema(rendered):
    captures = pq.read_table(rendered / "captures.parquet").to_pandas()
    objects = pq.read_table(rendered / "objects.parquet").to_pandas()
    assert len(captures) == 4 and set(captures.category) == {"mug", "water_bottle", "knife", "ball"}
    assert (captures.source == "sim").all() and captures.capture_id.is_unique
    assert {column_name(a) for a in AFFORDANCES} <= set(objects.columns)
    assert objects.set_index("object_id").loc["knife_00", "aff_cutting"]
    assert read_metadata(rendered / "objects.parquet")["affordance_columns"]["aff_handle_grasp"] == "Handle Grasp"
    for row in captures.itertuples():
        frame = read_capture(rendered / "captures.parquet", row._asdict())
        assert frame.rgb.shape == (row.height, row.width, 3)
        assert frame.mask.sum() == row.mask_pixels > 0
        assert set(np.unique(frame.part_ids)) <= set(
            range(len(objects.set_index("object_id").loc[row.object_id, "parts"]) + 1)
        )
    metrics = yaml.safe_load((rendered / "render.json").read_text())
    assert metrics["captures"] == 4 and metrics["positives"]["Cutting"] == 1


def test_two_runs_are_byte_identical_whatever_the_workers(rendered, tmp_path):
    again = tmp_path / "again"
    run_stage("render.py", *render_args(profile(tmp_path, workers=2), again))
    assert digest_tree(again) == digest_tree(rendered)


def test_a_capture_does_not_depend_on_the_others(rendered, tmp_path):
    alone = tmp_path / "alone"
    run_stage("render.py", *render_args(profile(tmp_path, categories=["knife"]), alone))
    [name] = [p.name for p in (alone / "captures").iterdir()]
    assert (alone / "captures" / name).read_bytes() == (rendered / "captures" / name).read_bytes()


def make_recordings(tmp_path, corrupt: bool = False):
    rec = tmp_path / "recordings"
    rec.mkdir()
    rgb, depth, intr = synthetic_frame(seed=1)
    write_recording(rec / "kitchen_mug.mcap", [(0, rgb, depth), (33_000_000, rgb, depth)], intr,
                    color_encoding="bgr8", depth_encoding="32FC1")  # fmt: skip
    write_recording(rec / "table_knife.mcap", [(5, rgb, depth)], intr)
    if corrupt:
        data = (rec / "table_knife.mcap").read_bytes()
        (rec / "table_knife.mcap").write_bytes(data[: len(data) - 200])
    labels = tmp_path / "labels.yaml"
    labels.write_text("kitchen_mug.mcap: {category: mug, object_id: blue_mug}\ntable_knife.mcap: {category: knife}\n")
    return (
        profile(tmp_path, "ingest.yaml", source="mcap", mcap__directory=str(rec), mcap__labels=str(labels)),
        rgb,
        depth,
    )


def test_ingest_produces_the_same_capture_index(tmp_path, rendered):
    params, rgb, depth = make_recordings(tmp_path)
    out = tmp_path / "out"
    run_stage("render.py", *render_args(params, out))
    captures = pq.read_table(out / "captures.parquet")
    assert captures.schema == pq.read_table(rendered / "captures.parquet").schema
    table = captures.to_pandas()
    assert list(table.capture_id) == ["kitchen_mug_f0000", "kitchen_mug_f0001", "table_knife_f0000"]
    assert (table.source == "mcap").all() and list(table.recording.unique()) == ["kitchen_mug.mcap", "table_knife.mcap"]
    objects = pq.read_table(out / "objects.parquet").to_pandas().set_index("object_id")
    assert objects.loc["blue_mug", "aff_handle_grasp"] and objects.loc["table_knife", "aff_cutting"]
    frame = read_capture(out / "captures.parquet", table.iloc[0])
    assert frame.mask is None and frame.camera_pose is None
    np.testing.assert_array_equal(frame.rgb, rgb)
    np.testing.assert_allclose(frame.depth, depth, atol=5e-4)  # stored as 16UC1 millimetres
    ingest = json.loads((out / "render.json").read_text())["ingest"]
    assert ingest["frames"] == {"kitchen_mug.mcap": 2, "table_knife.mcap": 1} and ingest["unmatched_labels"] == []


@pytest.mark.parametrize(
    "break_it, expected",
    [
        (lambda tmp: make_recordings(tmp, corrupt=True)[0], r"table_knife\.mcap.*truncated or corrupt"),
        (lambda tmp: profile(tmp, views_per_instance=0), r"render\.views_per_instance = 0: must be >= 1"),
        (lambda tmp: profile(tmp, categories=["unicorn"]), r"unknown categories \['unicorn'\]"),
    ],
)
def test_bad_input_fails_clearly_and_keeps_earlier_outputs(rendered, tmp_path, break_it, expected):
    out = tmp_path / "out"
    run_stage("render.py", *render_args(TEST_PARAMS, out))
    before = digest_tree(out)
    result = run_stage("render.py", *render_args(break_it(tmp_path), out), check=False)
    assert result.returncode == 2
    assert re.search(expected, result.stderr), result.stderr
    assert "Traceback" not in result.stderr
    assert digest_tree(out) == before
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary leftovers
