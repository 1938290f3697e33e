"""The wired DVC pipeline end to end on the tiny profile, in a scratch copy of the project."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, TEST_PARAMS

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def dvc(cwd: Path, *args: str) -> str:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "DVC_NO_ANALYTICS": "1"}  # fmt: skip
    result = subprocess.run([sys.executable, "-m", "dvc", *args], cwd=cwd, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def test_dvc_repro_builds_the_report_and_then_is_up_to_date(tmp_path):
    work = tmp_path / "project"
    work.mkdir()
    for name in ("dvc.yaml", "stages", "src", "data/external"):
        source = ROOT / name
        (work / name).parent.mkdir(parents=True, exist_ok=True)
        if source.is_dir():
            shutil.copytree(source, work / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        else:
            shutil.copy(source, work / name)
    shutil.copy(TEST_PARAMS, work / "params.yaml")
    dvc(work, "init", "--no-scm", "-q")
    dvc(work, "repro")
    assert (work / "reports" / "index.html").is_file()
    assert len(list((work / "data" / "raw" / "captures").glob("*.mcap"))) == 4
    assert "render.json" in dvc(work, "metrics", "show")
    assert "didn't change" in dvc(work, "repro") or "up to date" in dvc(work, "status")
