"""The ``retrain`` flow: new recordings in, the DVC pipeline rerun, results published, the run recorded.

1. intake — settled files of ``retrain.inbox`` checked by the project's ingest code; good ones into
   ``data/external/`` (so DVC sees a changed dependency), bad ones into ``retrain.quarantine`` with
   the reason (:func:`holigrasp.retraining.inbox.intake`);
2. rerun — one task per DVC stage in ``dvc dag`` order, each ``dvc repro --single-item <stage>``, so
   ``dvc.lock`` and the cache stay right and unchanged stages are skipped (a stage neither stale in
   the run's first ``dvc status`` nor downstream of one that ran is known unchanged: its task
   records that without calling DVC); a task retries only on
   an I/O failure (DVC's lock held by another ``dvc``, :class:`~holigrasp.retraining.dvc_runs.DvcBusy`);
   a failed stage's downstream stages do not run (independent branches still do), its outputs are
   restored from the cache, and the flow run fails with the stage's message;
3. publish — the metric changes since the last recorded run in ``changes.json`` beside
   ``retrain.history`` (written before the ``report`` stage, whose "what changed" box shows them);
   a markdown artifact (``retrain-summary``: ``dvc metrics diff`` against the last
   successful run, the intake, the stages, the KL neighbour tables, the report's path) and a table
   artifact of the headline metrics (``retrain-headline``);
4. record — ``dvc exp save`` as ``retrain-<flow run name>`` and a line in ``retrain.history``.

Run once: ``python pipelines/retrain.py`` (a temporary local Prefect server starts if no
``PREFECT_API_URL`` is set); on a schedule: ``make serve`` (``pipelines/serve.py``).
"""

from __future__ import annotations

import argparse
from dataclasses import asdict
from pathlib import Path

import networkx as nx
from prefect import flow, get_run_logger, task
from prefect.artifacts import create_markdown_artifact, create_table_artifact
from prefect.runtime import flow_run

from holigrasp.catalogue.catalogue import load_catalogue
from holigrasp.retraining.dvc_runs import (
    DvcBusy,
    StageRun,
    needs_dvc,
    record_run,
    run_stage,
    stage_graph,
    stage_order,
    stale_stages,
    write_changes,
)
from holigrasp.retraining.inbox import IntakeSettings, intake
from holigrasp.retraining.publish import headline, summary_markdown

ROOT = Path(__file__).resolve().parents[1]


def _io_failure(task, task_run, state) -> bool:
    """Retry only when DVC could not take its lock (another ``dvc`` running), never on a stage's own error."""
    return isinstance(state.result(raise_on_failure=False), DvcBusy | ConnectionError | TimeoutError)


@task(name="intake")
def take_inbox(root: str) -> dict:
    settings = IntakeSettings.load(Path(root) / "params.yaml")
    report = intake(Path(root), settings, load_catalogue())
    get_run_logger().info("intake: %s", report.as_dict())
    return report.as_dict()


@task(name="dvc-stage", task_run_name="dvc repro {stage}", retries=2, retry_delay_seconds=5,
      retry_condition_fn=_io_failure)  # fmt: skip
def dvc_stage(root: str, stage: str, unchanged: bool = False) -> dict:
    """The stage through DVC, or, when the run's ``dvc status`` already showed it unchanged, without a call."""
    run = StageRun(stage, False, 0.0) if unchanged else run_stage(Path(root), stage)
    get_run_logger().info("%s: %s in %.1f s", stage, "ran" if run.ran else "unchanged, skipped", run.seconds)
    return asdict(run)


@task(name="dvc-status", retries=2, retry_delay_seconds=5, retry_condition_fn=_io_failure)
def stale(root: str) -> list[str]:
    return sorted(stale_stages(Path(root)))


@task(name="metrics-diff")
def diff_metrics(root: str) -> dict:
    settings = IntakeSettings.load(Path(root) / "params.yaml")
    return write_changes(Path(root), Path(root) / settings.retrain.history)


@task(name="publish")
def publish(root: str, changes: dict, intake_report: dict, runs: list[dict]) -> None:
    base = Path(root)
    ran = [r["stage"] for r in runs if r["ran"]]
    skipped = [r["stage"] for r in runs if not r["ran"]]
    create_markdown_artifact(summary_markdown(base, changes, intake_report, ran, skipped), key="retrain-summary",
                             description="Metric changes, intake, stages, KL neighbours, report")  # fmt: skip
    rows = headline(base / "data" / "metrics")
    if rows:
        create_table_artifact(rows, key="retrain-headline", description="Headline metrics of this run")


@task(name="record")
def record(root: str, name: str, runs: list[dict]) -> dict:
    settings = IntakeSettings.load(Path(root) / "params.yaml")
    return record_run(Path(root), Path(root) / settings.retrain.history, name, [StageRun(**r) for r in runs])


@flow(name="retrain")
def retrain(root: str = str(ROOT), targets: list[str] | None = None, save_experiment: bool = True) -> dict:
    """Intake, every stage of ``targets`` (default: the whole pipeline) through DVC, publish, and record the run
    (``save_experiment`` false: a dry run that saves no experiment, e.g. the scheduling-overhead benchmark)."""
    logger = get_run_logger()
    intake_report = take_inbox(root)
    graph = stage_graph(Path(root))
    stale_now = set(stale(root))
    runs: list[dict] = []
    failed: dict[str, str] = {}
    blocked: dict[str, str] = {}
    changes = None
    order = stage_order(graph, targets)
    for stage in order:
        stopped = sorted(u for u in nx.ancestors(graph, stage) if u in failed or u in blocked)
        if stopped:
            blocked[stage] = stopped[0]
            logger.warning("%s: not run, upstream stage %s did not complete", stage, stopped[0])
            continue
        unchanged = not needs_dvc(stage, graph, stale_now, {r["stage"] for r in runs if r["ran"]})
        if stage == "report" and not unchanged:  # the report's "what changed" box shows the diff this run publishes
            changes = diff_metrics(root)
        state = dvc_stage(root, stage, unchanged, return_state=True)
        if state.is_completed():
            runs.append(state.result())
        else:
            failed[stage] = str(state.result(raise_on_failure=False))
    if failed:
        skipped = f"; not run: {', '.join(sorted(blocked))}" if blocked else ""
        raise RuntimeError("; ".join(failed.values()) + skipped)
    left = sorted(set(stale(root)) & set(order))
    if left:
        raise RuntimeError(f"after the run dvc status still calls {', '.join(left)} changed")
    publish(root, changes or diff_metrics(root), intake_report, runs)
    name = f"{flow_run.name or 'manual'}-{(flow_run.id or 'local')[:8]}"
    entry = record(root, name, runs) if save_experiment else None
    return {"intake": intake_report, "stages": runs, "record": entry}


def main() -> None:
    parser = argparse.ArgumentParser(description="One run of the retrain flow: intake, DVC stages, publish, record.")
    parser.add_argument("stages", nargs="*", help="DVC stages to bring up to date, with what they need (default: all)")
    parser.add_argument("--root", type=Path, default=ROOT, help="the project (default: this checkout)")
    parser.add_argument("--dry-run", action="store_true", help="do not save the run as a DVC experiment")
    args = parser.parse_args()
    known = stage_order(stage_graph(args.root))
    unknown = [s for s in args.stages if s not in known]
    if unknown:
        parser.error(f"unknown stage(s) {', '.join(unknown)}; dvc.yaml has {', '.join(known)}")
    retrain(root=str(args.root), targets=args.stages or None, save_experiment=not args.dry_run)


if __name__ == "__main__":
    main()
