"""The wired DVC pipeline end to end on the tiny profile, in a scratch copy of the project."""

from __future__ import annotations

import csv
import hashlib
import io
import shutil

import pytest

from conftest import copy_of_project
from conftest import dvc_command as dvc

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def test_dvc_repro_runs_the_wired_stages_and_then_is_up_to_date(dvc_project, tmp_path):
    """render → segment → features through DVC on the tiny profile.

    The tiny data (4 captures) is too small for the affordances stage, which needs k + 1
    positives and negatives of every affordance in each training part; that stage and the
    report are tested on their own (test_affordance_stage.py, test_report_stage.py).
    """
    work = copy_of_project(dvc_project, tmp_path / "project")
    assert len(list((work / "data" / "raw" / "captures").glob("*.mcap"))) == 4
    assert (work / "data" / "features" / "objects.parquet").is_file()
    metrics = dvc(work, "metrics", "show")
    assert "render.json" in metrics and "segment.json" in metrics and "features.json" in metrics
    again = dvc(work, "repro", "features")
    assert again.count("didn't change") == 3


def test_dvc_push_then_pull_restores_every_output_without_running_a_stage(dvc_project, tmp_path):
    """A local directory remote: push the tiny pipeline's outputs, delete them and the cache, pull them back."""
    work = copy_of_project(dvc_project, tmp_path / "project")
    dvc(work, "remote", "add", "-d", "shared", str(tmp_path / "remote"))
    dvc(work, "push", "render", "segment", "features")
    outputs = [work / "data" / p for p in ("raw", "interim", "features", "models")]

    def digest() -> dict[str, str]:
        return {str(p.relative_to(work)): hashlib.sha256(p.read_bytes()).hexdigest()
                for folder in outputs for p in sorted(folder.rglob("*")) if p.is_file() and p.name != ".gitignore"}  # fmt: skip

    before = digest()
    assert len(before) > 10
    shutil.rmtree(work / ".dvc" / "cache")
    for folder in outputs:
        for p in folder.iterdir():
            if p.name != ".gitignore" and "metrics" not in p.name:
                shutil.rmtree(p) if p.is_dir() else p.unlink()
    pulled = dvc(work, "pull", "render", "segment", "features")
    assert "Running stage" not in pulled
    assert digest() == before
    assert "up to date" in dvc(work, "status", "render", "segment", "features")


def test_exp_run_reruns_only_what_the_parameter_touches_and_comments_elsewhere_rerun_nothing(dvc_project, tmp_path):
    """``dvc exp run -S segment.<param>`` reruns segment, not render; an edit to a module only the
    report imports, or to another stage's schema, leaves render and segment up to date."""
    work = copy_of_project(dvc_project, tmp_path / "project")
    ran = dvc(work, "exp", "run", "-S", "segment.dbscan_min_points=12", "segment")
    assert "Stage 'render' didn't change" in ran and "Running stage 'segment'" in ran
    shown = list(csv.DictReader(io.StringIO(dvc(work, "exp", "show", "--csv"))))
    assert sorted(row["segment.dbscan_min_points"] for row in shown if row["Experiment"]) == ["12"]
    for module in ("src/holigrasp/report/document.py", "src/holigrasp/schema/transfer.py"):
        path = work / module
        path.write_text(path.read_text(encoding="utf-8") + "# a comment\n", encoding="utf-8")
    assert "up to date" in dvc(work, "status", "render", "segment")
