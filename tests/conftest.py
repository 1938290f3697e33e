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
from filelock import FileLock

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


def shared_output(tmp_path_factory, name: str, build) -> Path:
    """``name``'s folder, filled by ``build(folder)`` once for all pytest-xdist workers of this run.

    Each xdist worker is a session of its own, so a session fixture is built once per worker: the tiny chain of
    stages (about 90 s on one core) once on each core. The first worker to ask builds it under a file lock in the
    run's shared temporary root (xdist's documented pattern); the others wait for it and read it, as the fixtures'
    users do, without writing. A failed build leaves no marker, so the next worker to ask builds again.
    """
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent
    out, built = root / f"shared-{name}", root / f"shared-{name}.built"
    with FileLock(root / f"shared-{name}.lock"):
        if not built.exists():
            shutil.rmtree(out, ignore_errors=True)
            out.mkdir()
            build(out)
            built.touch()
    return out


def dvc_command(cwd: Path, *args: str) -> str:
    """``dvc <args>`` in ``cwd`` with this interpreter's DVC; its stdout, or an AssertionError with its output."""
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
           "DVC_NO_ANALYTICS": "1"}  # fmt: skip
    result = subprocess.run([sys.executable, "-m", "dvc", *args], cwd=cwd, env=env, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


@pytest.fixture(scope="session")
def dvc_project(tmp_path_factory) -> Path:
    """A scratch Git + DVC project (:func:`scratch_project`) after ``dvc repro features`` (render → segment →
    features, the stages the tiny data feeds), committed. Read-only: tests that change it work on a
    :func:`copy_of_project`."""

    def build(out: Path) -> None:
        work = scratch_project(out / "project")
        subprocess.run(["git", "init", "-q"], cwd=work, check=True)
        for key, value in (("user.name", "holigrasp CI"), ("user.email", "ci@holigrasp.invalid")):
            subprocess.run(["git", "config", key, value], cwd=work, check=True)
        dvc_command(work, "init", "-q")
        dvc_command(work, "repro", "features")
        subprocess.run(["git", "add", "-A"], cwd=work, check=True)
        subprocess.run(["git", "commit", "-q", "-m", "tiny run"], cwd=work, check=True)

    return shared_output(tmp_path_factory, "dvc_project", build) / "project"


def copy_of_project(project: Path, to: Path) -> Path:
    """A copy of ``project`` at ``to`` (its Git history, DVC cache and outputs; DVC's temporary state left behind)."""
    return Path(shutil.copytree(project, to, symlinks=True, ignore=lambda d, _: ["tmp"] if d.endswith(".dvc") else []))


def render_args(params_path: Path, out: Path) -> list[str | Path]:
    return [
        "--params", params_path, "--catalogue", DEFAULT_CATALOGUE,
        "--objects", out / "objects.parquet", "--captures", out / "captures.parquet",
        "--mcap-dir", out / "captures", "--metrics", out / "render.json", "--no-progress",
    ]  # fmt: skip


@pytest.fixture(scope="session")
def rendered(tmp_path_factory) -> Path:
    """The tiny simulated dataset, rendered once by the ``render`` stage command."""

    def build(out: Path) -> None:
        run_stage("render.py", *render_args(TEST_PARAMS, out))

    return shared_output(tmp_path_factory, "raw", build)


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
    def build(out: Path) -> None:
        run_stage("segment.py", *segment_args(TEST_PARAMS, rendered, out))

    return shared_output(tmp_path_factory, "interim", build)


@pytest.fixture(scope="session")
def featurised(rendered, segmented, tmp_path_factory) -> Path:
    def build(out: Path) -> None:
        run_stage("features.py", *features_args(TEST_PARAMS, rendered, segmented, out))

    return shared_output(tmp_path_factory, "features", build)


def demonstrate_args(params_path: Path, raw: Path, interim: Path, out: Path) -> list[str | Path]:
    return [
        "--params", params_path, "--captures", raw / "captures.parquet", "--objects", raw / "objects.parquet",
        "--clouds", interim / "clouds", "--quality", interim / "segment_quality.parquet",
        "--demos", out / "demos.parquet", "--metrics", out / "demonstrate.json", "--no-progress",
    ]  # fmt: skip


@pytest.fixture(scope="session")
def demonstrated(rendered, segmented, tmp_path_factory) -> Path:
    """The simulated demonstrations on the tiny dataset (``demonstrate`` stage)."""

    def build(out: Path) -> None:
        run_stage("demonstrate.py", *demonstrate_args(TEST_PARAMS, rendered, segmented, out))

    return shared_output(tmp_path_factory, "demos", build)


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

    def build(out: Path) -> None:
        run_stage(
            "grasp_features.py", *grasp_features_args(TEST_PARAMS, rendered, segmented, featurised, demonstrated, out)
        )

    return shared_output(tmp_path_factory, "grasp_features", build)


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

    def build(out: Path) -> None:
        transforms = random_task_transforms(grasp_featurised, out / "transforms.npz")
        run_stage("grasp_planning.py", *planning_args(TEST_PARAMS, rendered, segmented, featurised, demonstrated,
                                                      grasp_featurised, transforms, out))  # fmt: skip

    return shared_output(tmp_path_factory, "planning", build)


@pytest.fixture(scope="session")
def prototyped(rendered, segmented, demonstrated, grasp_planned, tmp_path_factory) -> Path:
    """The ``prototypes`` stage on the tiny dataset."""

    def build(out: Path) -> None:
        run_stage("prototypes.py", *prototypes_args(rendered, segmented, demonstrated, grasp_planned, out))

    return shared_output(tmp_path_factory, "prototypes", build)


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

    def build(out: Path) -> None:
        params = scene_profile(out / "params.yaml")
        run_stage("render.py", *render_args(params, out))
        run_stage("segment.py", *segment_args(params, out, out))

    return shared_output(tmp_path_factory, "transfer_scene", build)


def transfer_args(scene, prototypes, out, params=None):
    return ["--params", params or scene / "params.yaml", "--captures", scene / "captures.parquet",
            "--objects", scene / "objects.parquet", "--clouds", scene / "clouds",
            "--prototypes", prototypes / "prototypes.parquet", "--results", out / "results.parquet",
            "--frames", out / "frames.mcap", "--metrics", out / "transfer.json", "--no-progress"]  # fmt: skip


@pytest.fixture(scope="session")
def transferred(scene, prototyped, tmp_path_factory):
    """The ``transfer`` stage on the scene with the tiny profile's prototypes."""

    def build(out: Path) -> None:
        run_stage("transfer.py", *transfer_args(scene, prototyped, out))

    return shared_output(tmp_path_factory, "transferred", build)
