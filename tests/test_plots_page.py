"""holigrasp.plots_page: a dvc plots page with Vega inlined, in a scratch DVC repository (no CDN needed)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.integration


def test_the_page_carries_vega_itself_and_the_plot(tmp_path):
    env = {**os.environ, "DVC_NO_ANALYTICS": "1"}
    subprocess.run([sys.executable, "-m", "dvc", "init", "--no-scm", "-q"], cwd=tmp_path, check=True, env=env)
    (tmp_path / "f1.json").write_text(json.dumps([{"label": "a", "rlmca": 0.8, "knn": 0.7},
                                                 {"label": "b", "rlmca": 0.6, "knn": 0.65}]))  # fmt: skip
    (tmp_path / "dvc.yaml").write_text(
        "plots:\n  - F1 by method:\n      x: label\n      y:\n        f1.json: [rlmca, knn]\n"
    )
    done = subprocess.run([sys.executable, "-m", "holigrasp.plots_page", "show", "-o", "page"], cwd=tmp_path,
                          env=env, capture_output=True, text=True)  # fmt: skip
    assert done.returncode == 0, done.stderr
    page = (tmp_path / "page" / "index.html").read_text(encoding="utf-8")
    assert "cdn.jsdelivr.net" not in page and "window.vegaEmbed" in page
    assert "F1 by method" in page and '"rlmca": 0.8' in page
