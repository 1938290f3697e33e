"""The ``affordances`` stage on a synthetic features table whose labels depend on known columns."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest

from holigrasp.affordances import AFFORDANCES, column_name
from holigrasp.io.tables import write_table

from conftest import TEST_PARAMS, run_stage

pytestmark = pytest.mark.integration
GROUPS = [
    ["shape", ["shape_a", "shape_b"]],
    ["colour", ["colour_a", "colour_b", "colour_c"]],
    ["noise", [f"noise_{i}" for i in range(5)]],
]


def synthetic_tables(root, objects=24, views=3, seed=0, drop_label_of=None):
    """Objects whose every affordance is a threshold on one shape or colour column (alternating)."""
    rng = np.random.default_rng(seed)
    columns = [c for _, cols in GROUPS for c in cols]
    centres = rng.normal(size=(objects, len(columns)))
    ids = [f"obj_{i:02d}" for i in range(objects)]
    labels = {"object_id": ids, "category": ["thing"] * objects}
    for a, name in enumerate(AFFORDANCES):
        driver = centres[:, a % 5]
        labels[column_name(name)] = (driver > np.median(driver)).tolist()
    feature_rows = {"capture_id": [], "object_id": [], "category": [], **{c: [] for c in columns}}
    for i, oid in enumerate(ids):
        for v in range(views):
            feature_rows["capture_id"].append(f"{oid}_v{v}")
            feature_rows["object_id"].append(oid)
            feature_rows["category"].append("thing")
            for j, c in enumerate(columns):
                feature_rows[c].append(float(centres[i, j] + rng.normal(0, 0.05)))
    schema = pa.schema(
        [(k, pa.string()) for k in ("capture_id", "object_id", "category")] + [(c, pa.float64()) for c in columns]
    )
    write_table(root / "features.parquet", feature_rows, schema, {"groups": GROUPS, "dimension": len(columns)})
    frame = pd.DataFrame(labels)
    if drop_label_of:
        frame = frame[frame.object_id != drop_label_of]
    frame.to_parquet(root / "objects.parquet")
    return columns


def args(root, out):
    return ["--params", TEST_PARAMS, "--features", root / "features.parquet", "--objects", root / "objects.parquet",
            "--results", out / "results.parquet", "--transforms", out / "transforms.npz",
            "--metrics", out / "affordances.json", "--no-progress"]  # fmt: skip


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    root = tmp_path_factory.mktemp("synthetic")
    columns = synthetic_tables(root)
    run_stage("affordances.py", *args(root, root / "out"))
    return root / "out", columns


def test_results_cover_every_affordance_mode_split_and_method(evaluated):
    out, _ = evaluated
    results = pd.read_parquet(out / "results.parquet")
    assert len(results) == len(AFFORDANCES) * 2 * 2 * 3
    assert set(results.method) == {"knn", "rlmca", "svm"} and set(results["mode"]) == {"random", "instance"}
    rlmca = results[results.method == "rlmca"]
    assert rlmca.f1.mean() > 0.8  # each labelling is a threshold on one column
    assert rlmca.nonzero_share.between(0, 1).all() and rlmca.lam_per_pair.notna().all()


def test_metrics_names_later_checks_rely_on(evaluated):
    out, _ = evaluated
    metrics = json.loads((out / "affordances.json").read_text())
    for method in ("knn", "rlmca", "svm"):
        assert 0 <= metrics[method]["f1"] <= 1 and 0 <= metrics[method]["accuracy"] <= 1
    assert 0 < metrics["rlmca"]["nonzero_share"] <= 1
    assert set(metrics["by_mode"]) == {"random", "instance"}
    results = pd.read_parquet(out / "results.parquet")
    for mode, part in results[results.method == "rlmca"].groupby("mode"):  # convergence counted, not silenced
        counted = metrics["by_mode"][mode]["rlmca"]
        assert counted["cv_fits"] == part.cv_fits.sum() > 0 and counted["unconverged_cv"] == part.cv_unconverged.sum()
        assert counted["unconverged_final"] == (part.converged == False).sum()  # noqa: E712  (a nullable column)
    for mode, part in results.groupby("mode"):  # RLMCA − kNN: per split the mean over affordances, then over splits
        f1 = {(r.affordance, r.split, r.method): r.f1 for r in part.itertuples()}
        per_split = [np.mean([f1[a, s, "rlmca"] - f1[a, s, "knn"] for a, s_, m in f1 if s_ == s and m == "rlmca"])
                     for s in sorted(part.split.unique())]  # fmt: skip
        margin = metrics["by_mode"][mode]["rlmca"]["minus_knn"]
        assert margin["f1"] == pytest.approx(np.mean(per_split), abs=1e-6)
        assert margin["se"] == pytest.approx(np.std(per_split, ddof=1) / np.sqrt(len(per_split)), abs=1e-6)


def test_every_split_keeps_its_transform(evaluated):
    out, columns = evaluated
    with np.load(out / "transforms.npz", allow_pickle=False) as npz:
        assert npz["columns"].tolist() == columns
        L = npz["Containing/random/00"]
        assert L.shape == (3, len(columns))
        assert len([k for k in npz.files if k != "columns"]) == len(AFFORDANCES) * 2 * 2
        # Containing is a threshold on shape_a: the learned L weighs that column most
        assert np.linalg.norm(L, axis=0).argmax() == columns.index("shape_a")


def test_missing_labels_are_a_clear_error(tmp_path):
    synthetic_tables(tmp_path, drop_label_of="obj_03")
    result = run_stage("affordances.py", *args(tmp_path, tmp_path / "out"), check=False)
    assert result.returncode == 2 and "no labels for objects ['obj_03']" in result.stderr
    assert not (tmp_path / "out").exists()


def test_too_few_positives_names_the_affordance(tmp_path):
    synthetic_tables(tmp_path, objects=8, views=1)  # 4 positives: a 70 % training part has fewer than k + 1
    result = run_stage("affordances.py", *args(tmp_path, tmp_path / "out"), check=False)
    assert result.returncode == 2 and "affordance 'Containing'" in result.stderr and "needs at least 4" in result.stderr
