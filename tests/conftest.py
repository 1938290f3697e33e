"""Shared fixtures: the tiny parameter profile, the catalogue and a rendered tiny dataset."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from holigrasp.catalogue.catalogue import DEFAULT_CATALOGUE, load_catalogue
from holigrasp.params import load_params

ROOT = Path(__file__).resolve().parents[1]
# Prefect (pipelines/): a private home for its settings and database, no analytics
os.environ.setdefault("PREFECT_HOME", tempfile.mkdtemp(prefix="holigrasp-prefect-"))
os.environ["PREFECT_SERVER_ANALYTICS_ENABLED"] = "false"
TEST_PARAMS = ROOT / "params.test.yaml"


@pytest.fixture(scope="session")
def params():
    return load_params(TEST_PARAMS)


@pytest.fixture(scope="session")
def catalogue():
    return load_catalogue(DEFAULT_CATALOGUE)


def run_stage(script: str, *args: str | Path, check: bool = True) -> subprocess.CompletedProcess:
    """Run ``stages/<script>`` as DVC would, from the repository root."""
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    cmd = [sys.executable, str(ROOT / "stages" / script), *map(str, args)]
    result = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env)
    if check and result.returncode != 0:
        raise AssertionError(f"{script} failed ({result.returncode}):\n{result.stderr}")
    return result


def scratch_project(work: Path) -> Path:
    """A copy of the project's pipeline (dvc.yaml, stages, src, data/external) in ``work``, on the tiny params."""
    work.mkdir()
    for name in ("dvc.yaml", "stages", "src", "data/external"):
        source = ROOT / name
        (work / name).parent.mkdir(parents=True, exist_ok=True)
        if source.is_dir():
            shutil.copytree(source, work / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        else:
            shutil.copy(source, work / name)
    shutil.copy(TEST_PARAMS, work / "params.yaml")
    return work


def render_args(params_path: Path, out: Path) -> list[str | Path]:
    return [
        "--params", params_path, "--catalogue", DEFAULT_CATALOGUE,
        "--objects", out / "objects.parquet", "--captures", out / "captures.parquet",
        "--mcap-dir", out / "captures", "--metrics", out / "render.json", "--no-progress",
    ]  # fmt: skip


@pytest.fixture(scope="session")
def rendered(tmp_path_factory) -> Path:
    """The tiny simulated dataset, rendered once by the ``render`` stage command."""
    out = tmp_path_factory.mktemp("raw")
    run_stage("render.py", *render_args(TEST_PARAMS, out))
    return out


def segment_args(params_path: Path, raw: Path, out: Path) -> list[str | Path]:
    return [
        "--params", params_path, "--captures", raw / "captures.parquet", "--clouds", out / "clouds",
        "--quality", out / "segment_quality.parquet", "--metrics", out / "segment.json", "--no-progress",
    ]  # fmt: skip


def features_args(params_path: Path, raw: Path, interim: Path, out: Path) -> list[str | Path]:
    return [
        "--params", params_path, "--catalogue", DEFAULT_CATALOGUE, "--objects", raw / "objects.parquet",
        "--captures", raw / "captures.parquet", "--clouds", interim / "clouds",
        "--quality", interim / "segment_quality.parquet", "--features", out / "objects.parquet",
        "--point-words", out / "point_words.parquet", "--models", out / "models", "--metrics", out / "features.json",
        "--no-progress",
    ]  # fmt: skip


@pytest.fixture(scope="session")
def segmented(rendered, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("interim")
    run_stage("segment.py", *segment_args(TEST_PARAMS, rendered, out))
    return out


@pytest.fixture(scope="session")
def featurised(rendered, segmented, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("features")
    run_stage("features.py", *features_args(TEST_PARAMS, rendered, segmented, out))
    return out


def demonstrate_args(params_path: Path, raw: Path, interim: Path, out: Path) -> list[str | Path]:
    return [
        "--params", params_path, "--captures", raw / "captures.parquet", "--objects", raw / "objects.parquet",
        "--clouds", interim / "clouds", "--quality", interim / "segment_quality.parquet",
        "--demos", out / "demos.parquet", "--metrics", out / "demonstrate.json", "--no-progress",
    ]  # fmt: skip


@pytest.fixture(scope="session")
def demonstrated(rendered, segmented, tmp_path_factory) -> Path:
    """The simulated demonstrations on the tiny dataset (``demonstrate`` stage)."""
    out = tmp_path_factory.mktemp("demos")
    run_stage("demonstrate.py", *demonstrate_args(TEST_PARAMS, rendered, segmented, out))
    return out


def grasp_features_args(params_path: Path, raw: Path, interim: Path, features: Path, demos: Path,
                        out: Path) -> list[str | Path]:  # fmt: skip
    return [
        "--params", params_path, "--demos", demos / "demos.parquet", "--captures", raw / "captures.parquet",
        "--clouds", interim / "clouds", "--object-features", features / "objects.parquet",
        "--point-words", features / "point_words.parquet", "--codebooks", features / "models" / "codebooks.npz",
        "--features", out / "grasps.parquet", "--metrics", out / "grasp_features.json", "--no-progress",
    ]  # fmt: skip


@pytest.fixture(scope="session")
def grasp_featurised(rendered, segmented, featurised, demonstrated, tmp_path_factory) -> Path:
    """The grasp features of the tiny demonstrations (``grasp_features`` stage)."""
    out = tmp_path_factory.mktemp("grasp_features")
    run_stage(
        "grasp_features.py", *grasp_features_args(TEST_PARAMS, rendered, segmented, featurised, demonstrated, out)
    )
    return out


def planning_args(params_path: Path, raw: Path, interim: Path, features: Path, demos: Path, grasp_features: Path,
                  transforms: Path, out: Path) -> list[str | Path]:  # fmt: skip
    return [
        "--params", params_path, "--captures", raw / "captures.parquet", "--objects", raw / "objects.parquet",
        "--clouds", interim / "clouds", "--object-features", features / "objects.parquet",
        "--point-words", features / "point_words.parquet", "--codebooks", features / "models" / "codebooks.npz",
        "--grasp-features", grasp_features / "grasps.parquet", "--demos", demos / "demos.parquet",
        "--transforms", transforms, "--planned", out / "planned.parquet", "--mcap-dir", out / "planned",
        "--models", out / "models", "--lift-frames", out / "lift_frames.mcap", "--metrics", out / "grasp_planning.json",
        "--no-progress",
    ]  # fmt: skip


def random_task_transforms(grasp_features: Path, path: Path, drop: str | None = None) -> Path:
    """A random L per task and held-out-instance split of the tiny profile, keyed as the tasks stage keys them."""
    from holigrasp.features.stack import read_feature_groups
    from holigrasp.grasping.tasks import TASKS

    columns = [c for cols in read_feature_groups(grasp_features / "grasps.parquet").values() for c in cols]
    rng = np.random.default_rng(0)
    arrays = {f"{t}/instance/{s:02d}": rng.normal(size=(3, len(columns))) for t in TASKS for s in range(2)}
    arrays.pop(drop, None)
    np.savez(path, columns=np.array(columns), **arrays)
    return path


@pytest.fixture(scope="session")
def grasp_planned(rendered, segmented, featurised, demonstrated, grasp_featurised, tmp_path_factory) -> Path:
    """The ``grasp_planning`` stage on the tiny dataset with random task transforms."""
    out = tmp_path_factory.mktemp("planning")
    transforms = random_task_transforms(grasp_featurised, out / "transforms.npz")
    run_stage("grasp_planning.py", *planning_args(TEST_PARAMS, rendered, segmented, featurised, demonstrated,
                                                  grasp_featurised, transforms, out))  # fmt: skip
    return out


@pytest.fixture(scope="session")
def prototyped(rendered, segmented, demonstrated, grasp_planned, tmp_path_factory) -> Path:
    """The ``prototypes`` stage on the tiny dataset."""
    out = tmp_path_factory.mktemp("prototypes")
    run_stage("prototypes.py", *prototypes_args(rendered, segmented, demonstrated, grasp_planned, out))
    return out


def prototypes_args(rendered: Path, segmented: Path, demonstrated: Path, planned: Path, out: Path) -> list[str | Path]:
    return [
        "--params", TEST_PARAMS, "--captures", rendered / "captures.parquet", "--objects", rendered / "objects.parquet",
        "--clouds", segmented / "clouds", "--demos", demonstrated / "demos.parquet",
        "--planned", planned / "planned.parquet", "--prototypes", out / "prototypes.parquet",
        "--latent", out / "latent.parquet", "--fitted", out / "fitted.parquet", "--metrics", out / "prototypes.json",
        "--no-progress",
    ]  # fmt: skip


SCENE = ["salt_shaker", "cuboid_shaker", "water_bottle"]  # the transfer scene: params.test.yaml's thesis_cells


def scene_profile(path, **transfer_changes):
    """The tiny profile rendering the scene (seed 13 stands every object up in its first view)."""
    raw = yaml.safe_load(TEST_PARAMS.read_text())
    raw["render"].update(categories=SCENE, views_per_instance=2, seed=13)
    raw["transfer"].update(transfer_changes)
    path.write_text(yaml.safe_dump(raw))
    return path


@pytest.fixture(scope="session")
def scene(tmp_path_factory):
    """Three main-axis objects standing on the table, rendered and segmented."""
    out = tmp_path_factory.mktemp("transfer_scene")
    params = scene_profile(out / "params.yaml")
    run_stage("render.py", *render_args(params, out))
    run_stage("segment.py", *segment_args(params, out, out))
    return out


def transfer_args(scene, prototypes, out, params=None):
    return ["--params", params or scene / "params.yaml", "--captures", scene / "captures.parquet",
            "--objects", scene / "objects.parquet", "--clouds", scene / "clouds",
            "--prototypes", prototypes / "prototypes.parquet", "--results", out / "results.parquet",
            "--frames", out / "frames.mcap", "--metrics", out / "transfer.json", "--no-progress"]  # fmt: skip


@pytest.fixture(scope="session")
def transferred(scene, prototyped, tmp_path_factory):
    """The ``transfer`` stage on the scene with the tiny profile's prototypes."""
    out = tmp_path_factory.mktemp("transferred")
    run_stage("transfer.py", *transfer_args(scene, prototyped, out))
    return out
