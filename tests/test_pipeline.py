"""The wired DVC pipeline end to end on the tiny profile, in a scratch copy of the project."""

from __future__ import annotations

import csv
import hashlib
import io
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import scratch_project

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def dvc(cwd: Path, *args: str) -> str:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "DVC_NO_ANALYTICS": "1"}  # fmt: skip
    result = subprocess.run([sys.executable, "-m", "dvc", *args], cwd=cwd, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def test_dvc_repro_runs_the_wired_stages_and_then_is_up_to_date(tmp_path):
    """render → segment → features through DVC on the tiny profile.

    The tiny data (4 captures) is too small for the affordances stage, which needs k + 1
    positives and negatives of every affordance in each training part; that stage and the
    report are tested on their own (test_affordance_stage.py, test_report_stage.py).
    """
    work = tmp_path / "project"
    scratch_project(work)
    dvc(work, "init", "--no-scm", "-q")
    dvc(work, "repro", "features")
    assert len(list((work / "data" / "raw" / "captures").glob("*.mcap"))) == 4
    assert (work / "data" / "features" / "objects.parquet").is_file()
    metrics = dvc(work, "metrics", "show")
    assert "render.json" in metrics and "segment.json" in metrics and "features.json" in metrics
    again = dvc(work, "repro", "features")
    assert again.count("didn't change") == 3


def test_dvc_push_then_pull_restores_every_output_without_running_a_stage(tmp_path):
    """A local directory remote: push the tiny pipeline's outputs, delete them and the cache, pull them back."""
    work = tmp_path / "project"
    scratch_project(work)
    dvc(work, "init", "--no-scm", "-q")
    dvc(work, "repro", "features")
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


def test_exp_run_reruns_only_what_the_parameter_touches_and_comments_elsewhere_rerun_nothing(tmp_path):
    """``dvc exp run -S segment.<param>`` reruns segment, not render; an edit to a module only the
    report imports, or to another stage's schema, leaves render and segment up to date."""
    work = tmp_path / "project"
    scratch_project(work)
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run([*git, "init", "-q"], cwd=work, check=True)
    dvc(work, "init", "-q")
    dvc(work, "repro", "segment")
    subprocess.run([*git, "add", "-A"], cwd=work, check=True)
    subprocess.run([*git, "commit", "-q", "-m", "tiny run"], cwd=work, check=True)
    ran = dvc(work, "exp", "run", "-S", "segment.dbscan_min_points=12", "segment")
    assert "Stage 'render' didn't change" in ran and "Running stage 'segment'" in ran
    shown = list(csv.DictReader(io.StringIO(dvc(work, "exp", "show", "--csv"))))
    assert sorted(row["segment.dbscan_min_points"] for row in shown if row["Experiment"]) == ["12"]
    for module in ("src/holigrasp/report/document.py", "src/holigrasp/schema/transfer.py"):
        path = work / module
        path.write_text(path.read_text(encoding="utf-8") + "# a comment\n", encoding="utf-8")
    assert "up to date" in dvc(work, "status", "render", "segment")
