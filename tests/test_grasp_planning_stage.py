"""The ``grasp_planning`` stage on the tiny dataset, with transforms of the tasks stage's layout made up here."""

from __future__ import annotations

import json

import pandas as pd
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from holigrasp.sim.lift import REASONS

from conftest import TEST_PARAMS, planning_args, random_task_transforms, run_stage

pytestmark = [pytest.mark.integration, pytest.mark.slow]


@pytest.fixture(scope="module")
def planned(grasp_planned, rendered, segmented, featurised, demonstrated, grasp_featurised, tmp_path_factory):
    """The stage run twice: the session's run and one more here."""
    root = tmp_path_factory.mktemp("planning_again")
    run_stage("grasp_planning.py", *planning_args(TEST_PARAMS, rendered, segmented, featurised, demonstrated,
                                                  grasp_featurised, grasp_planned / "transforms.npz", root))  # fmt: skip
    return {"first": grasp_planned, "second": root}


def test_every_planner_answers_every_query_with_an_executed_outcome(planned):
    rows = pd.read_parquet(planned["first"] / "planned.parquet")
    assert set(rows.planner) == {"ours", "ours_odds", "random", "antipodal", "no_filter"}
    assert set(rows.task) <= {"PickUp", "HandOver"}
    assert set(rows.outcome) <= set(REASONS) | {"no grasp synthesized"}
    ours = rows[rows.planner == "ours"]
    assert ours["rank"].max() <= 2 and (rows[rows.planner != "ours"]["rank"] == 1).all()
    assert (rows.lifted == (rows.outcome == "held")).all()
    metrics = json.loads((planned["first"] / "grasp_planning.json").read_text())
    for planner in ("ours", "ours_odds", "random", "antipodal", "no_filter"):
        overall = metrics["planners"][planner]["overall"]
        assert {"task_precision_at_1", "lift_success_at_1", "both_at_1"} <= set(overall)
        assert overall["both_at_1"] <= min(overall["task_precision_at_1"], overall["lift_success_at_1"])
    assert metrics["timing"]["ms_per_query_median"] > 0


def test_two_runs_give_identical_outputs(planned):
    first, second = planned["first"], planned["second"]
    assert (first / "planned.parquet").read_bytes() == (second / "planned.parquet").read_bytes()
    assert (first / "lift_frames.mcap").read_bytes() == (second / "lift_frames.mcap").read_bytes()
    for path in (first / "planned").glob("*.mcap"):
        assert path.read_bytes() == (second / "planned" / path.name).read_bytes()
    a, b = (json.loads((d / "grasp_planning.json").read_text()) for d in (first, second))
    a.pop("timing"), b.pop("timing")  # wall-clock, documented as the one changing figure
    assert a == b


def test_the_ranked_grasps_open_as_ros2_messages(planned):
    rows = pd.read_parquet(planned["first"] / "planned.parquet")
    path = next((planned["first"] / "planned").glob("*.mcap"))
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        messages = {channel.topic: msg for _, channel, _, msg in reader.iter_decoded_messages()}
    assert "/object/points" in messages and messages["/object/points"].width > 0
    grasp_topics = [t for t in messages if t.startswith("/grasps/")]
    assert grasp_topics and all(t.removeprefix("/grasps/") in ("pick_up", "hand_over") for t in grasp_topics)
    capture = path.stem
    assert capture in set(rows.capture_id)


def test_a_task_without_a_model_is_a_clear_error(rendered, segmented, featurised, demonstrated, grasp_featurised,
                                                 tmp_path):  # fmt: skip
    npz = random_task_transforms(grasp_featurised, tmp_path / "transforms.npz", drop="PickUp/instance/00")
    result = run_stage("grasp_planning.py", *planning_args(TEST_PARAMS, rendered, segmented, featurised, demonstrated,
                                                           grasp_featurised, npz, tmp_path), check=False)  # fmt: skip
    assert result.returncode == 2 and "no transform PickUp/instance/00" in result.stderr
    assert not (tmp_path / "planned.parquet").exists()
