"""The ``uci_clustering`` stage on the tiny profile: metric names, determinism, clean failure."""

from __future__ import annotations

import json

import pandas as pd
import pytest
import yaml

from holigrasp.gplvm.protocol import EXPERIMENTS, LATENT, METHODS

from conftest import TEST_PARAMS, run_stage

pytestmark = pytest.mark.integration


def stage_args(out, params=TEST_PARAMS):
    return ["--params", params, "--results", out / "results.parquet", "--latent", out / "latent.parquet",
            "--metrics", out / "uci_clustering.json", "--no-progress"]  # fmt: skip


@pytest.fixture(scope="module")
def two_splits(tmp_path_factory):
    """The tiny profile with two splits per experiment: the stage runs its jobs in another order than it writes them.
    The two come from ``dataset_splits`` (``splits`` stays 1), so the rows' count checks that it is honoured."""
    raw = yaml.safe_load(TEST_PARAMS.read_text())
    raw["uci_clustering"].update(splits=1, dataset_splits={"iris": 2})
    path = tmp_path_factory.mktemp("params") / "params.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


@pytest.fixture(scope="module")
def staged(tmp_path_factory, two_splits):
    out = tmp_path_factory.mktemp("uci_clustering")
    run_stage("uci_clustering.py", *stage_args(out, two_splits))
    return out


def test_metrics_name_experiment_latent_dataset_method(staged):
    metrics = json.loads((staged / "uci_clustering.json").read_text())
    assert set(metrics) == set(EXPERIMENTS)
    for experiment in EXPERIMENTS:
        assert set(metrics[experiment]) == set(LATENT)
        for latent in LATENT:
            assert set(metrics[experiment][latent]) == {"iris"}
            assert set(metrics[experiment][latent]["iris"]) == set(METHODS)
    results = pd.read_parquet(staged / "results.parquet")
    part = results[(results.experiment == "labelled_30_70") & (results.latent == "d2") & (results.method == "mbkm")]
    assert metrics["labelled_30_70"]["d2"]["iris"]["mbkm"] == pytest.approx(part.ami.mean(), abs=1e-6)
    latent = pd.read_parquet(staged / "latent.parquet")
    assert (latent.kind == "point").sum() == 150 and (latent.kind == "inducing").sum() == 6


def test_rows_come_by_experiment_then_split_though_the_jobs_run_split_by_split(staged):
    results = pd.read_parquet(staged / "results.parquet")
    keys = list(zip(results.experiment.map(EXPERIMENTS.index), results.split, strict=True))
    assert keys == sorted(keys) and len(set(keys)) == 2 * len(EXPERIMENTS)


def test_stage_is_deterministic(staged, two_splits, tmp_path):
    run_stage("uci_clustering.py", *stage_args(tmp_path, two_splits))
    for name in ("uci_clustering.json", "results.parquet", "latent.parquet"):
        assert (tmp_path / name).read_bytes() == (staged / name).read_bytes(), name


def test_invalid_parameter_fails_cleanly_and_keeps_earlier_outputs(staged, tmp_path):
    raw = yaml.safe_load(TEST_PARAMS.read_text())
    raw["uci_clustering"]["ap_damping"] = [0.3]
    bad = tmp_path / "params.yaml"
    bad.write_text(yaml.safe_dump(raw))
    before = (staged / "uci_clustering.json").read_bytes()
    result = run_stage("uci_clustering.py", *stage_args(staged, bad), check=False)
    assert result.returncode == 2 and "uci_clustering.ap_damping.0 = 0.3: must be >= 0.5" in result.stderr
    assert (staged / "uci_clustering.json").read_bytes() == before
