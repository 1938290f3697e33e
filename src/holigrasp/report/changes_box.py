"""The report's opening box: what changed since the last recorded retraining run.

Fed by the same metrics diff the ``retrain`` flow publishes (``changes.json`` beside
``retrain.history``, written by :func:`holigrasp.retraining.dvc_runs.write_changes` just before
the flow runs the ``report`` stage). Without a recorded run the box says how to get one.
"""

from __future__ import annotations

import json
from pathlib import Path

from holigrasp.report.document import Report
from holigrasp.retraining.publish import CHANGE_COLUMNS

SHOWN = 25  # changed metrics listed; the rest are counted


def add_changes_box(report: Report, path: Path | None) -> None:
    title = "What changed since the last run."
    if path is None or not path.is_file():
        report.box(title, "No retraining run is recorded yet: the retrain flow (pipelines/retrain.py, make serve) "
                          "records every run and compares the next one with it.")  # fmt: skip
        return
    changes = json.loads(path.read_text(encoding="utf-8"))
    rows = changes["rows"]
    if changes["since"] is None:
        report.box(title, "No earlier retraining run is recorded: nothing to compare with yet.")
    elif not rows:
        report.box(title, f"No metric changed since retraining run {changes['since']} ({changes['since_finished']}).")
    else:
        more = f"; the first {SHOWN} are listed" if len(rows) > SHOWN else ""
        report.box(title, f"{len(rows)} metrics changed since retraining run {changes['since']} "
                          f"({changes['since_finished']}; dvc metrics diff){more}.", CHANGE_COLUMNS, rows[:SHOWN])  # fmt: skip
