"""The UCI datasets, the Tables 0.1/0.3/0.4 protocol and the ``uci_metric`` stage on the tiny profile."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from holigrasp.datasets.uci import DATASETS, DatasetError, balance_scale, load
from holigrasp.evaluation.uci_protocol import METHODS, UciSettings, evaluate_methods, pair_scale, projection_dims

from conftest import TEST_PARAMS, run_stage

SETTINGS = UciSettings(k=3, cv_folds=3, c_grid=(1.0,), lam_per_pair_grid=(1.0,), dim_fractions=(0.5, 1.0), mu=0.5,
                       max_iter=100, max_iter_cv=20, tol=1e-5, zero_tol=1e-3)  # fmt: skip


@pytest.mark.unit
def test_balance_scale_is_the_uci_file():
    X, y = balance_scale()
    assert X.shape == (625, 4)
    assert len({tuple(row) for row in X}) == 625
    assert {label: int((y == label).sum()) for label in "LBR"} == {"L": 288, "B": 49, "R": 288}
    # the first lines of balance-scale.data: B,1,1,1,1 / R,1,1,1,2 / ... / L,5,5,5,4 last but one
    assert y[:2].tolist() == ["B", "R"] and X[1].tolist() == [1, 1, 1, 2]
    assert y[-2] == "L" and X[-2].tolist() == [5, 5, 5, 4]


@pytest.mark.unit
def test_vowel_is_the_deterding_training_set():
    X, y = load("vowel")
    assert X.shape == (528, 10)
    assert np.bincount(y).tolist() == [48] * 11
    # first row of Deterding's vowel.data (train, speaker 0, vowel 0)
    np.testing.assert_allclose(X[0], [-3.639, 0.418, -0.670, 1.779, -0.168, 1.627, -0.388, 0.529, -0.874, -0.814])


@pytest.mark.unit
def test_every_dataset_loads_and_unknown_names_are_refused():
    shapes = {name: load(name)[0].shape for name in DATASETS}
    assert shapes == {"iris": (150, 4), "wine": (178, 13), "vowel": (528, 10), "balance": (625, 4)}
    with pytest.raises(DatasetError, match="unknown dataset 'glass'"):
        load("glass")


@pytest.mark.unit
def test_projection_dims_and_pair_scale():
    assert projection_dims(4, (0.25, 0.5, 0.75, 1.0)) == [1, 2, 3, 4]
    assert projection_dims(13, (0.25, 0.5, 0.75, 1.0)) == [4, 7, 10, 13]
    assert projection_dims(10, (0.01, 1.0)) == [1, 10]
    y = np.array([0] * 6 + [1] * 2)  # weights 8/6 and 8/2: sum = 6 * 8/6 + 2 * 8/2 = 16 = N * classes
    assert pair_scale(y, 3) == pytest.approx(3 * sum(len(y) / np.bincount(y)[y]))


@pytest.mark.unit
def test_methods_on_iris_beat_chance_and_report_their_shape():
    X, y = load("iris")
    rng = np.random.default_rng(0)
    order = rng.permutation(len(y))
    train, test = np.sort(order[:105]), np.sort(order[105:])
    rows = {row["method"]: row for row in evaluate_methods(X, y, train, test, SETTINGS, 0)}
    assert list(rows) == list(METHODS)
    assert all(row["accuracy"] > 0.85 for row in rows.values())
    assert rows["lmca_od"]["dimension"] == rows["lmnn"]["dimension"] == 4
    assert rows["lmca"]["dimension"] in (2, 4) and rows["lmca"]["zero_columns"] == 0


@pytest.mark.unit
def test_a_class_too_small_for_k_is_named():
    X, y = load("iris")
    keep = np.r_[0:50, 50:100, 100:104]  # class 2 has 4 members: 2 or 3 in training, k = 3 needs 4
    X, y = X[keep], y[keep]
    train, test = np.r_[0:35, 50:85, 100:103], np.r_[35:50, 85:100, 103:104]
    with pytest.raises(ValueError, match="class 2 has 3 members; k=3"):
        evaluate_methods(X, y, train, test, SETTINGS, 0)


def stage_args(out, params=TEST_PARAMS):
    return ["--params", params, "--results", out / "results.parquet", "--metrics", out / "uci_metric.json",
            "--balancing", out / "uci_balancing.json", "--no-progress"]  # fmt: skip


@pytest.fixture(scope="module")
def stage_output(tmp_path_factory):
    out = tmp_path_factory.mktemp("uci")
    run_stage("uci_metric.py", *stage_args(out))
    return out


@pytest.mark.integration
def test_stage_writes_the_metrics_later_checks_rely_on(stage_output):
    metric = json.loads((stage_output / "uci_metric.json").read_text())
    assert set(metric) == {"iris", "wine"}
    for methods in metric.values():
        assert set(methods) == set(METHODS)
        for figures in methods.values():
            assert set(figures) == {"accuracy", "std", "dimension", "zero_columns", "unconverged", "cv_unconverged",
                                    "cv_fits"}  # fmt: skip
            assert 0.8 < figures["accuracy"] <= 1.0
            assert 0 <= figures["unconverged"] <= 2 and 0 <= figures["cv_unconverged"] <= figures["cv_fits"]
    balancing = json.loads((stage_output / "uci_balancing.json").read_text())
    assert set(balancing["iris"]) == {"balanced", "unbalanced"}
    results = pd.read_parquet(stage_output / "results.parquet")
    assert len(results) == 2 * 2 * (len(METHODS) + 2)  # datasets x splits x (methods + balancing variants)
    tuned = results[results.method.isin(["lmca", "lmca_od", "rlmca"])]
    assert (tuned.cv_fits > 0).all() and (results[results.method == "lmnn"].cv_fits == 0).all()
    # the metrics count what the rows say
    iris = results[(results.dataset == "iris") & (results.method == "rlmca")]
    assert metric["iris"]["rlmca"]["cv_unconverged"] == iris.cv_unconverged.sum()
    assert metric["iris"]["rlmca"]["unconverged"] == (~iris.converged).sum()
    # the metrics are the means of the per-split rows
    part = results[(results.dataset == "wine") & (results.method == "rlmca")]
    assert metric["wine"]["rlmca"]["accuracy"] == pytest.approx(part.accuracy.mean(), abs=1e-6)


@pytest.mark.integration
def test_stage_is_deterministic(stage_output, tmp_path):
    run_stage("uci_metric.py", *stage_args(tmp_path))
    for name in ("uci_metric.json", "uci_balancing.json", "results.parquet"):
        assert (tmp_path / name).read_bytes() == (stage_output / name).read_bytes(), name


@pytest.mark.integration
def test_invalid_parameter_fails_cleanly_and_keeps_earlier_outputs(stage_output, tmp_path):
    raw = yaml.safe_load(TEST_PARAMS.read_text())
    raw["uci"]["dim_fractions"] = [1.5]
    bad = tmp_path / "params.yaml"
    bad.write_text(yaml.safe_dump(raw))
    before = (stage_output / "uci_metric.json").read_bytes()
    result = run_stage("uci_metric.py", *stage_args(stage_output, bad), check=False)
    assert result.returncode == 2
    assert "uci.dim_fractions.0 = 1.5" in result.stderr
    assert (stage_output / "uci_metric.json").read_bytes() == before
