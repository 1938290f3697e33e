"""The ``similarity`` stage on synthetic transforms whose weight sits on known feature groups."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest

from holigrasp.affordances import AFFORDANCES, column_name
from holigrasp.io.tables import write_table
from holigrasp.similarity.neighbours import VARIANTS

from conftest import TEST_PARAMS, run_stage

pytestmark = pytest.mark.integration
GROUPS = [["shape", ["shape_a", "shape_b"]], ["colour", [f"colour_{i}" for i in range(3)]],
          ["fpfh_1cm", [f"fpfh_1cm_{i:02d}" for i in range(4)]]]  # fmt: skip
COLUMNS = [c for _, cols in GROUPS for c in cols]
# the first 12 affordances weigh FPFH words 0-1, the others the shape columns
FOCUS = {a: ([5, 6] if i < 12 else [0, 1]) for i, a in enumerate(AFFORDANCES)}
OBJECTS = [f"obj_{i}" for i in range(4)]


def inputs(root, splits=6, seed=0):
    rng = np.random.default_rng(seed)
    transforms = {}
    for affordance, focus in FOCUS.items():
        for split in range(splits):
            L = rng.normal(0, 0.05, size=(3, len(COLUMNS)))
            L[:, focus] += rng.normal(1.0, 0.1, size=(3, len(focus)))
            transforms[f"{affordance}/random/{split:02d}"] = L
    np.savez(root / "transforms.npz", columns=np.array(COLUMNS), **transforms)
    captures = [f"{o}_v0" for o in OBJECTS]
    rows = {"capture_id": captures, "object_id": OBJECTS, "category": ["thing"] * 4,
            **{c: rng.normal(size=4).tolist() for c in COLUMNS}}  # fmt: skip
    schema = pa.schema([(k, pa.string()) for k in ("capture_id", "object_id", "category")] +
                       [(c, pa.float64()) for c in COLUMNS])  # fmt: skip
    write_table(root / "features.parquet", rows, schema, {"groups": GROUPS, "dimension": len(COLUMNS)})
    labels = {"object_id": OBJECTS, **{column_name(a): [True, True, True, False] for a in AFFORDANCES}}
    pd.DataFrame(labels).to_parquet(root / "objects.parquet")
    # every object: 50 points, the first 20 (its "handle") with FPFH words 0-1, the rest 2-3
    words = []
    for capture in captures:
        fpfh = np.r_[rng.integers(0, 2, 20), rng.integers(2, 4, 30)]
        words.append(pd.DataFrame({"capture_id": capture, "point": np.arange(50, dtype=np.int32),
                                   "colour": rng.integers(0, 3, 50).astype(np.int16), "fpfh_1cm": fpfh.astype(np.int16)}))  # fmt: skip
    pd.concat(words).to_parquet(root / "point_words.parquet")


def args(root, out, params=TEST_PARAMS):
    return ["--params", params, "--transforms", root / "transforms.npz", "--features", root / "features.parquet",
            "--labels", root / "objects.parquet", "--point-words", root / "point_words.parquet",
            "--kl", out / "affordance_kl.parquet", "--neighbours", out / "affordance_neighbours.parquet",
            "--variants", out / "affordance_neighbour_variants.parquet", "--importance", out / "affordance_importance.parquet", "--weights", out / "affordance_weights.parquet",
            "--painted", out / "affordance_painted.parquet", "--metrics", out / "similarity.json"]  # fmt: skip


@pytest.fixture(scope="module")
def staged(tmp_path_factory):
    root = tmp_path_factory.mktemp("similarity_in")
    out = tmp_path_factory.mktemp("similarity_out")
    inputs(root)
    run_stage("similarity.py", *args(root, out))
    return root, out


def test_labels_grounded_in_the_same_group_are_neighbours(staged):
    _, out = staged
    kl = pd.read_parquet(out / "affordance_kl.parquet")
    assert len(kl) == len(AFFORDANCES) * (len(AFFORDANCES) - 1) and (kl.kl > 0).all()
    neighbours = pd.read_parquet(out / "affordance_neighbours.parquet").set_index("label")
    assert list(neighbours.columns) == ["neighbour_1", "kl_1", "neighbour_2", "kl_2", "neighbour_3", "kl_3",
                                        "stability_1", "stability_2", "stability_3"]  # fmt: skip
    variants = pd.read_parquet(out / "affordance_neighbour_variants.parquet")
    assert sorted(variants.variant.unique()) == sorted(VARIANTS) and len(variants) == len(VARIANTS) * len(AFFORDANCES)
    metrics = json.loads((out / "similarity.json").read_text())
    default = variants[variants.variant == metrics["default_variant"]].drop(columns="variant").set_index("label")
    pd.testing.assert_frame_equal(default, neighbours)
    assert set(metrics["variants"]) == set(VARIANTS) and 0 <= metrics["mean_stability"] <= 1
    for affordance, focus in FOCUS.items():
        for i in (1, 2, 3):
            assert FOCUS[neighbours.loc[affordance, f"neighbour_{i}"]] == focus
        assert (
            neighbours.loc[affordance, "kl_1"]
            <= neighbours.loc[affordance, "kl_2"]
            <= neighbours.loc[affordance, "kl_3"]
        )
    assert metrics["table_0_10"]["chance_overlap"] == pytest.approx(9 / 22, abs=1e-4)


def test_importance_shares_follow_the_focus(staged):
    _, out = staged
    importance = pd.read_parquet(out / "affordance_importance.parquet")
    first = importance[importance.label == AFFORDANCES[0]].set_index("group")
    last = importance[importance.label == AFFORDANCES[-1]].set_index("group")
    assert first.share.idxmax() == "fpfh_1cm" and last.share.idxmax() == "shape"
    assert importance.groupby("label").share.sum().round(9).eq(1.0).all()
    assert first.loc["fpfh_1cm", "kl_uniform"] > 0.3  # weight on 2 of 4 columns: KL near ln 2
    weights = pd.read_parquet(out / "affordance_weights.parquet")
    assert weights.groupby("label").weight.sum().round(9).eq(1.0).all()


def test_painting_marks_the_points_with_the_informative_words(staged):
    root, out = staged
    painted = pd.read_parquet(out / "affordance_painted.parquet")
    words = pd.read_parquet(root / "point_words.parquet")
    frame = painted[painted.label == AFFORDANCES[0]].merge(words, on=["capture_id", "point"])
    assert frame.capture_id.nunique() == 3 and set(frame.capture_id) <= {f"{o}_v0" for o in OBJECTS[:3]}
    handle = frame.fpfh_1cm < 2
    assert frame[handle].score.min() > frame[~handle].score.max()
    assert frame.groupby("capture_id").score.max().eq(1.0).all()


def test_missing_mode_fails_cleanly_and_keeps_earlier_outputs(staged, tmp_path):
    root, out = staged
    bad = tmp_path / "params.yaml"
    bad.write_text(TEST_PARAMS.read_text().replace("  mode: random ", "  mode: instance "))
    before = (out / "affordance_kl.parquet").read_bytes()
    result = run_stage("similarity.py", *args(root, out, bad), check=False)
    assert result.returncode == 2 and "no transforms of split mode 'instance'" in result.stderr
    assert (out / "affordance_kl.parquet").read_bytes() == before


def test_transforms_of_other_features_are_refused(staged, tmp_path):
    root, _ = staged
    np.savez(tmp_path / "transforms.npz", columns=np.array(COLUMNS[::-1]), **{"Tool/random/00": np.ones((3, 9))})
    for name in ("features.parquet", "objects.parquet", "point_words.parquet"):
        (tmp_path / name).write_bytes((root / name).read_bytes())
    result = run_stage("similarity.py", *args(tmp_path, tmp_path), check=False)
    assert result.returncode == 2 and "feature columns are not those of" in result.stderr
