"""Scheduled retraining: the Dask path against local processes, and the Prefect flow around a no-op ``dvc repro``.

On the default pipeline's outputs (run ``make repro`` first). (1) The ``affordances`` stage command
on the default features, cut to the random split mode and 4 splits per affordance (92 fits, the
full protocol is 1150) for time, with 2 local worker processes against a 2-worker Dask
``LocalCluster`` (``parallel.scheduler: local``, the cluster started inside the timed run, as a
stage starts it); both write byte-identical results (checked). (2) The ``retrain`` flow on the
project when nothing changed (empty inbox; a dry run that saves no experiment) against a plain
no-op ``dvc repro``, with a temporary Prefect server already running (Prefect's test harness, its
start-up not counted): the difference is the flow's scheduling overhead (target under 15 s). The stage
runs take a minute each, so each executor runs 5 times in all, shared among the rounds of run.py; the flow
and dvc repro take seconds and run 15 times in all.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

from timing import conditions, interleaved, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
RUNS = 5  # timed stage runs of each executor in all, shared among the rounds of run.py (timing.per_round)
FLOW_RUNS = 15  # timed runs of the flow and of dvc repro in all (seconds each)
DATA = ROOT / "data"


def _affordance_run(params: Path, out: Path) -> None:
    cmd = [sys.executable, str(ROOT / "stages" / "affordances.py"), "--params", str(params),
           "--features", str(DATA / "features" / "objects.parquet"), "--objects", str(DATA / "raw" / "objects.parquet"),
           "--results", str(out / "results.parquet"), "--transforms", str(out / "transforms.npz"),
           "--metrics", str(out / "affordances.json"), "--no-progress"]  # fmt: skip
    subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, env={**os.environ, "PYTHONHASHSEED": "0"})


def _dvc(*args: str, root: Path = ROOT) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    return subprocess.run([sys.executable, "-m", "dvc", *args], cwd=root, capture_output=True, text=True, env=env)


def require_up_to_date(root: Path = ROOT) -> None:
    """Refuse to start unless ``dvc status`` finds nothing to rerun: the timed ``dvc repro`` must be a no-op, and
    finding out by running it would rerun stages and rewrite outputs and dvc.lock before the benchmark failed."""
    if _dvc("status", "--quiet", root=root).returncode != 0:
        status = _dvc("status", root=root)
        raise SystemExit(f"{root}: the pipeline is not up to date, so dvc repro would not be a no-op (run `make repro` "
                         f"first); dvc status says:\n{status.stdout}{status.stderr}")  # fmt: skip


def _dvc_noop() -> None:
    result = _dvc("repro")
    if result.returncode != 0 or "Running stage" in result.stdout:
        raise SystemExit(f"dvc repro is not a no-op here (run `make repro` first):\n{result.stdout}{result.stderr}")


def run() -> dict:
    if not (DATA / "features" / "objects.parquet").exists():
        raise SystemExit("data/features/objects.parquet is missing: run `make repro` before `make bench`")
    inbox = ROOT / yaml.safe_load((ROOT / "params.yaml").read_text(encoding="utf-8"))["retrain"]["inbox"]
    if inbox.is_dir() and any(p.is_file() for p in inbox.iterdir()):
        raise SystemExit(f"{inbox} holds files: the benchmark's dry run of the flow would take them in")
    require_up_to_date()  # the flow's dry run must find nothing to rerun
    scratch = Path(tempfile.mkdtemp(prefix="holigrasp-bench-retrain-"))
    raw = yaml.safe_load((ROOT / "params.yaml").read_text(encoding="utf-8"))
    raw["affordances"].update(modes=["random"], splits=4, workers=2)
    paths = {}
    for name, scheduler in (("local", None), ("dask", "local")):
        raw["parallel"] = {"scheduler": scheduler}
        paths[name] = scratch / f"params_{name}.yaml"
        paths[name].write_text(yaml.safe_dump(raw, sort_keys=False), encoding="utf-8")
        (scratch / name).mkdir()
    stage_times = interleaved({name: (lambda n=name: _affordance_run(paths[n], scratch / n)) for name in paths},
                              repeats=RUNS, warmup=0)  # fmt: skip
    same = len({hashlib.sha256((scratch / n / "results.parquet").read_bytes()).hexdigest() for n in paths}) == 1

    os.environ.setdefault("PREFECT_HOME", str(scratch / "prefect"))
    os.environ["PREFECT_SERVER_ANALYTICS_ENABLED"] = "false"
    from prefect.testing.utilities import prefect_test_harness

    sys.path.insert(0, str(ROOT))
    from pipelines.retrain import retrain

    with prefect_test_harness(server_startup_timeout=120):
        flow_times = interleaved({"dvc": _dvc_noop, "flow": lambda: retrain(root=str(ROOT), save_experiment=False)},
                                 repeats=FLOW_RUNS, warmup=1)  # fmt: skip
    overhead = [f - d for f, d in zip(flow_times["flow"], flow_times["dvc"], strict=True)]
    rows = [
        ["affordances stage (92 fits), 2 local processes (peer)", "s", spread(stage_times["local"]), ""],
        ["affordances stage (92 fits), 2-worker Dask LocalCluster", "s", spread(stage_times["dask"]),
         ratio(stage_times["dask"], stage_times["local"])],
        ["no-op dvc repro (peer)", "s", spread(flow_times["dvc"]), ""],
        ["retrain flow, nothing changed (dry run)", "s", spread(flow_times["flow"]),
         ratio(flow_times["flow"], flow_times["dvc"])],
        ["scheduling overhead: flow − dvc repro, run by run", "s", spread(overhead), ""],
    ]  # fmt: skip
    return {
        "title": "Retraining: Dask LocalCluster against local processes; the Prefect flow around a no-op dvc repro",
        "columns": ["what", "unit", "median (min–max) of the interleaved runs", "ours / peer, run by run"],
        "rows": rows,
        "notes": (f"{len(stage_times['local'])} stage runs of each executor, {len(flow_times['flow'])} runs of the "
                  f"flow and of dvc repro. Results of the two executors byte-identical: {same}. Target for the "
                  "overhead: under 15 s. "
                  f"{conditions()} (the stage's workers pin their own threads)."),
    }  # fmt: skip
