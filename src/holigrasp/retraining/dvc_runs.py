"""The DVC pipeline run stage by stage, and a record of every successful run as a DVC experiment.

DVC stays the one source of truth: a stage runs as ``dvc repro --single-item <stage>`` (DVC
decides whether it changed, runs it, updates ``dvc.lock`` and the cache), in the order of
``dvc dag``. One ``dvc status`` at the start says which stages are stale; a stage that is not,
and has no stage upstream that ran since, is known unchanged without a ``dvc`` call of its own
(:func:`needs_dvc`), so a run where nothing changed costs one ``dvc status``, not one ``dvc repro``
per stage. When a stage fails DVC has already removed its outputs, so they are checked out
again from the cache (``dvc checkout <stage>``: the outputs ``dvc.lock`` still records), and every
earlier artifact stays as it was.

The record of a run is ``dvc exp save --name <flow run>`` (an experiment DVC users list with
``dvc exp show``, compare with ``dvc exp diff`` / ``dvc metrics diff`` and restore with
``dvc exp apply``), and a line in ``retrain.history`` (JSON: flow run, experiment, its Git commit,
the stages that ran, when). :func:`write_changes` diffs the workspace's metrics with the last of them, for
the flow's summary and the report's "what changed" box alike.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path

import networkx as nx
import yaml

from holigrasp.io.atomic import atomic_path

BUSY = ("Unable to acquire lock", "is busy", "Resource temporarily unavailable")


class StageFailed(RuntimeError):
    """A DVC stage's command failed; the message names the stage and carries what it printed."""

    def __init__(self, stage: str, message: str):
        super().__init__(f"stage {stage!r} failed: {message}")
        self.stage = stage


class DvcBusy(OSError):
    """DVC could not take the repository's lock (another ``dvc`` is running): an I/O condition worth a retry."""


@dataclass(frozen=True)
class StageRun:
    """One stage through DVC: whether DVC ran it (False: unchanged, skipped) and how long it took (s)."""

    stage: str
    ran: bool
    seconds: float


def dvc(root: Path, *args: str) -> subprocess.CompletedProcess:
    """``dvc <args>`` in ``root`` with this interpreter's environment first on PATH (the stages' ``python``)."""
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
           "DVC_NO_ANALYTICS": "1"}  # fmt: skip
    return subprocess.run([sys.executable, "-m", "dvc", *args], cwd=root, env=env, capture_output=True, text=True)


def stage_graph(root: Path) -> nx.DiGraph:
    """The pipeline's stages, an edge from each stage to the stages that read its outputs."""
    from dvc.repo import Repo

    with Repo(str(root)) as repo:
        upstream_edges = repo.index.graph  # DVC's edges point from a stage to the stages it depends on
        graph = nx.DiGraph()
        graph.add_nodes_from(stage.name for stage in upstream_edges.nodes)
        graph.add_edges_from((b.name, a.name) for a, b in upstream_edges.edges)
    return graph


def stage_order(graph: nx.DiGraph, targets: list[str] | None = None) -> list[str]:
    """The stages to run for ``targets`` (all when None) and everything upstream of them, in ``dvc dag`` order."""
    if targets:
        unknown = sorted(set(targets) - set(graph))
        if unknown:
            raise ValueError(f"unknown stage(s) {', '.join(unknown)}; dvc.yaml has {', '.join(sorted(graph))}")
        wanted = set(targets).union(*(nx.ancestors(graph, t) for t in targets))
        graph = graph.subgraph(wanted)
    return list(nx.lexicographical_topological_sort(graph))


def stale_stages(root: Path) -> set[str]:
    """The stages ``dvc status`` reports as changed now (deps, params, command or outputs), by name."""
    result = dvc(root, "status", "--json")
    if result.returncode != 0:
        output = (result.stdout + result.stderr).strip()
        raise (DvcBusy if any(marker in output for marker in BUSY) else RuntimeError)(f"dvc status: {output}")
    return {name.rsplit(":", 1)[-1] for name in json.loads(result.stdout or "{}")}


def needs_dvc(stage: str, graph: nx.DiGraph, stale: set[str], ran: set[str]) -> bool:
    """Whether to hand ``stage`` to ``dvc repro``: it was stale at the start, or a stage upstream of it has run since
    (its outputs may have changed; DVC then decides). Otherwise it is unchanged and DVC would only say so."""
    return stage in stale or bool(nx.ancestors(graph, stage) & ran)


def _stage_message(stage: str, output: str) -> str:
    """The stage's own error lines (``<stage>: error: …``), else DVC's error lines, else the output's tail."""
    lines = [line.strip() for line in output.splitlines() if line.strip()]
    own = [line for line in lines if line.startswith(f"{stage}: error:")]
    if own:
        return " ".join(own)
    errors = [line for line in lines if line.startswith("ERROR")]
    return " ".join(errors) if errors else " ".join(lines[-5:])


def uncached_outputs(root: Path, stage: str) -> list[Path]:
    """The stage's outputs declared ``cache: false`` in ``dvc.yaml`` (its metrics): not in the cache, so a failed
    run's deletion of them cannot be undone by ``dvc checkout``."""
    spec = yaml.safe_load((root / "dvc.yaml").read_text(encoding="utf-8"))["stages"][stage]
    paths = []
    for kind in ("outs", "metrics", "plots"):
        for entry in spec.get(kind, []):
            if isinstance(entry, dict):
                paths += [root / path for path, options in entry.items() if (options or {}).get("cache") is False]
    return paths


def run_stage(root: Path, stage: str) -> StageRun:
    """``dvc repro --single-item <stage>``; on failure put its outputs back as they were and raise :class:`StageFailed`.

    DVC deletes a stage's outputs before running it: the cached ones come back with ``dvc checkout``
    (as ``dvc.lock`` records them), the ``cache: false`` ones (metrics) from a copy taken here first.
    Whether it ran: :func:`dvc_ran`.
    """
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="holigrasp-keep-") as keep:
        kept = {path: Path(keep) / str(i) for i, path in enumerate(uncached_outputs(root, stage)) if path.is_file()}
        for path, copy in kept.items():
            shutil.copy2(path, copy)
        result = dvc(root, "repro", "--single-item", stage)
        output = result.stdout + result.stderr
        if result.returncode != 0:
            if any(marker in output for marker in BUSY):
                raise DvcBusy(f"dvc repro {stage}: {_stage_message(stage, output)}")
            restored = dvc(root, "checkout", "--force", stage)
            for path, copy in kept.items():
                shutil.copy2(copy, path)
            problem = "" if restored.returncode == 0 else f" (restoring its outputs failed: {restored.stderr.strip()})"
            raise StageFailed(stage, _stage_message(stage, output) + problem)
    return StageRun(stage, dvc_ran(stage, output), round(time.perf_counter() - started, 2))


def dvc_ran(stage: str, output: str) -> bool:
    """From ``dvc repro``'s output: whether the stage's outputs may have changed (all but "didn't change, skipping";
    a run-cache restore, "is cached - skipping run, checking out outputs", counts as a run)."""
    return f"Stage '{stage}' didn't change" not in output


def read_history(path: Path) -> list[dict]:
    """The recorded successful runs, oldest first (empty before the first)."""
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else []


def metrics_diff(root: Path, commit: str) -> list[list[object]]:
    """``dvc metrics diff <commit>``: [file, metric, old, new, change] of every metric that changed since ``commit``."""
    result = dvc(root, "metrics", "diff", commit, "--json")
    if result.returncode != 0:
        raise RuntimeError(f"dvc metrics diff {commit}: {result.stderr.strip()}")
    diff = json.loads(result.stdout or "{}")
    return [[file, metric, values.get("old"), values.get("new"), values.get("diff")]
            for file, metrics in sorted(diff.items()) for metric, values in sorted(metrics.items())]  # fmt: skip


def write_changes(root: Path, history_path: Path) -> dict:
    """What changed since the last recorded run, written beside the history as ``changes.json`` (the report reads it).

    ``{"since": flow run or None, "since_finished": time or None, "rows": [[file, metric, old, new, change], …]}``.
    """
    history = read_history(history_path)
    last = history[-1] if history else None
    changes = {"since": last["flow_run"] if last else None, "since_finished": last["finished"] if last else None,
               "rows": metrics_diff(root, last["commit"]) if last else []}  # fmt: skip
    with atomic_path(history_path.with_name("changes.json")) as tmp:
        tmp.write_text(json.dumps(changes, indent=2) + "\n", encoding="utf-8")
    return changes


def experiment_name(flow_run: str) -> str:
    """A DVC experiment name from a flow run's name and id (letters, digits, ``-`` and ``_``)."""
    return "retrain-" + re.sub(r"[^A-Za-z0-9_-]+", "-", flow_run).strip("-")


def record_run(root: Path, history_path: Path, flow_run: str, runs: list[StageRun]) -> dict:
    """Save the workspace as experiment ``retrain-<flow run>``; append to the history.

    The experiment holds ``dvc.lock``, params, metrics and ``data/external`` with the files the intake
    added (``--include-untracked``), so ``dvc exp apply`` restores a run's inputs as well as its
    outputs (these go into Git: a lab with large recordings would ``dvc add`` its recordings folder).
    """
    name = experiment_name(flow_run)
    result = dvc(root, "exp", "save", "--name", name, "--include-untracked", "data/external")
    if result.returncode != 0:
        raise RuntimeError(f"dvc exp save --name {name}: {(result.stdout + result.stderr).strip()}")
    refs = subprocess.run(["git", "for-each-ref", "--format=%(objectname) %(refname)", "refs/exps"], cwd=root,
                          capture_output=True, text=True, check=True).stdout.split("\n")  # fmt: skip
    matches = [line.split()[0] for line in refs if line.endswith(f"/{name}")]
    if len(matches) != 1:
        raise RuntimeError(
            f"dvc exp save --name {name}: expected one experiment ref of that name, found {len(matches)}"
        )
    commit = matches[0]
    entry = {"flow_run": flow_run, "experiment": name, "commit": commit,
             "finished": datetime.now(UTC).isoformat(timespec="seconds"),
             "ran": [r.stage for r in runs if r.ran], "stages": [asdict(r) for r in runs]}  # fmt: skip
    history = [*read_history(history_path), entry]
    with atomic_path(history_path) as tmp:
        tmp.write_text(json.dumps(history, indent=2) + "\n", encoding="utf-8")
    return entry
