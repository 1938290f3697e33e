"""The Prefect ``retrain`` flow on the tiny profile, against a temporary Prefect server (Prefect's test harness).

A scratch Git + DVC copy of the project runs render → segment → features once; then a flow run
takes a good recording, quarantines a truncated one, reruns only the stage whose dependency
changed (render: ``data/external`` grew; its outputs are unchanged, so segment and features are
skipped), publishes its artifacts and records the run as a DVC experiment. A second flow run,
after an invalid ``segment`` parameter, fails naming the stage, never runs ``features`` and leaves
every earlier artifact as it was.
"""

from __future__ import annotations

import hashlib
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from holigrasp.retraining.dvc_runs import dvc

from conftest import ROOT, copy_of_project
from recordings import recording

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def git(cwd: Path, *args: str) -> str:
    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, check=True).stdout


def digest(folder: Path) -> dict[str, str]:
    """File → SHA-256 of every file under ``folder`` (what "intact" means)."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}  # fmt: skip


@pytest.fixture(scope="module")
def project(dvc_project, tmp_path_factory) -> Path:
    """A copy of the session's Git + DVC project with its dvc.yaml cut to render → segment → features, committed."""
    work = copy_of_project(dvc_project, tmp_path_factory.mktemp("retrain") / "project")
    pipeline = yaml.safe_load((ROOT / "dvc.yaml").read_text())  # the tiny data feeds these three stages only
    pipeline["stages"] = {name: pipeline["stages"][name] for name in ("render", "segment", "features")}
    (work / "dvc.yaml").write_text(yaml.safe_dump(pipeline, sort_keys=False))
    (work / ".gitignore").write_text("/data/inbox\n/data/quarantine\n/data/retrain\n")
    git(work, "add", "-A")
    git(work, "commit", "-qm", "tiny pipeline")
    assert "up to date" in dvc(work, "status").stdout
    return work


@pytest.fixture(scope="module")
def prefect_server():
    from prefect.testing.utilities import prefect_test_harness

    with prefect_test_harness(server_startup_timeout=120):
        yield


def artifacts_of(flow_run_id) -> dict[str, object]:
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import ArtifactFilter, ArtifactFilterFlowRunId

    with get_client(sync_client=True) as client:
        found = client.read_artifacts(
            artifact_filter=ArtifactFilter(flow_run_id=ArtifactFilterFlowRunId(any_=[flow_run_id]))
        )
    return {a.key: a for a in found}


def test_retrain_takes_new_data_reruns_what_changed_publishes_and_records(project, prefect_server):
    sys.path.insert(0, str(ROOT))
    from pipelines.retrain import retrain

    inbox = project / "data" / "inbox"
    inbox.mkdir(parents=True)
    recording(inbox / "lab_mug.mcap")
    recording(inbox / "lab_broken.mcap", truncate=True)
    (inbox / "labels.yaml").write_text(yaml.safe_dump({"lab_mug.mcap": {"category": "mug"},
                                                      "lab_broken.mcap": {"category": "mug"}}))  # fmt: skip
    before = digest(project / "data" / "interim")
    state = retrain(root=str(project), return_state=True)
    assert state.is_completed(), state.message
    result = state.result()
    assert result["intake"]["accepted"] == ["lab_mug.mcap"]
    assert "truncated or corrupt" in result["intake"]["quarantined"]["lab_broken.mcap"]
    assert (project / "data/quarantine/lab_broken.mcap.reason.txt").is_file()
    assert (project / "data/external/recordings/lab_mug.mcap").is_file()
    assert {r["stage"]: r["ran"] for r in result["stages"]} == {"render": True, "segment": False, "features": False}
    assert digest(project / "data" / "interim") == before

    artifacts = artifacts_of(state.state_details.flow_run_id)
    assert set(artifacts) == {"retrain-summary", "retrain-headline"}
    summary = artifacts["retrain-summary"].data
    assert "First recorded run" in summary and "lab_mug.mcap" in summary and "lab_broken.mcap" in summary
    assert "Ran: render." in summary and "render.source is 'sim'" in summary
    headline = artifacts["retrain-headline"].data
    assert "segmentation IoU" in headline

    name = result["record"]["experiment"]
    assert name.startswith("retrain-")
    assert name in git(project, "for-each-ref", "refs/exps")
    history = yaml.safe_load((project / "data/retrain/history.json").read_text())
    assert [h["experiment"] for h in history] == [name] and history[0]["ran"] == ["render"]


def test_retrain_with_a_failing_stage_fails_names_it_and_keeps_earlier_artifacts(project, prefect_server):
    sys.path.insert(0, str(ROOT))
    from pipelines.retrain import retrain

    params = yaml.safe_load((project / "params.yaml").read_text())
    params["segment"]["seed"] = -1
    (project / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    before = {part: digest(project / "data" / part) for part in ("raw", "interim", "features", "metrics")}
    lock = (project / "dvc.lock").read_text()
    state = retrain(root=str(project), return_state=True)
    assert state.is_failed()
    message = str(state.result(raise_on_failure=False))
    assert "stage 'segment' failed" in message and "segment.seed" in message and "not run: features" in message
    assert {part: digest(project / "data" / part) for part in before} == before
    assert (project / "dvc.lock").read_text() == lock
    assert len(yaml.safe_load((project / "data/retrain/history.json").read_text())) == 1  # not recorded
