"""Pipeline stage times: recorded by ``make repro`` as it runs, reported by ``make bench``.

``dvc repro`` prints ``Running stage '<name>':`` when a stage starts and ``Updating lock file``
when it has finished, unless the lock entry it would write is already there (a stage rerun with the
outputs its lock records): then the stage ends where the next one starts, or at DVC's closing
lines. ``make repro`` pipes its output through ``python benchmarks/stage_times.py record`` (which
echoes every line at once), and a stage's wall time is between its start and its end. A stage that
fails (an ``ERROR`` line) and stages DVC skips keep their last measured time. The record (JSON: stage → minutes and when measured) is
machine-local, ``.dvc/tmp/stage_times.json``; ``make bench`` turns it into a table of BENCHMARKS.md,
so a slower stage shows up as a number in that file's diff.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from collections.abc import Callable, Iterable
from datetime import UTC, datetime
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
RECORD = ROOT / ".dvc" / "tmp" / "stage_times.json"
STARTED = re.compile(r"^Running stage '([^']+)':")
FINISHED = re.compile(r"^(Updating lock file|Use `dvc push`|To track the changes with git)")
FAILED = re.compile(r"^ERROR")


def stage_minutes(lines: Iterable[str], clock: Callable[[], float] = time.monotonic,
                  echo: Callable[[str], None] | None = None) -> dict[str, float]:  # fmt: skip
    """Minutes of every stage that ran to its end in ``lines`` (a ``dvc repro`` output, read as it comes), each
    line echoed first."""
    minutes, current, since = {}, None, 0.0
    for line in lines:
        if echo is not None:
            echo(line)
        started = STARTED.match(line)
        if started:
            now = clock()
            if current is not None:  # the previous stage's lock entry was already up to date
                minutes[current] = (now - since) / 60.0
            current, since = started.group(1), now
        elif current is not None and FINISHED.match(line):
            minutes[current], current = (clock() - since) / 60.0, None
        elif FAILED.match(line):
            current = None
    return minutes


def merged(record: dict, minutes: dict[str, float], when: str) -> dict:
    """The record with the stages that ran replaced by their new times."""
    return {**record, **{stage: {"minutes": round(m, 2), "measured": when} for stage, m in minutes.items()}}


def record(path: Path) -> None:
    """Echo stdin to stdout and add the stages' times to the record at ``path``."""

    def echo(line: str) -> None:
        sys.stdout.write(line)
        sys.stdout.flush()

    minutes = stage_minutes(sys.stdin, echo=echo)
    if minutes:
        old = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
        path.parent.mkdir(parents=True, exist_ok=True)
        when = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
        path.write_text(json.dumps(merged(old, minutes, when), indent=1, sort_keys=True) + "\n", encoding="utf-8")


def run(path: Path = RECORD) -> dict:
    """The BENCHMARKS.md table of the recorded stage times (benchmarks/run.py)."""
    times = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
    order = list(yaml.safe_load((ROOT / "dvc.yaml").read_text(encoding="utf-8"))["stages"])
    rows = [[stage, times[stage]["minutes"], times[stage]["measured"]]
            for stage in sorted(times, key=lambda s: (order.index(s) if s in order else len(order), s))]  # fmt: skip
    total = sum(t["minutes"] for t in times.values())
    shown = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
    notes = (f"Sum {total:.1f} minutes over {len(rows)} stages (the budget is 30 on 2 cores). Wall times from "
             f"`make repro` on this machine ({shown}); a stage DVC skipped keeps its last time."
             if rows else f"No `make repro` recorded on this machine yet ({shown}): run it, then `make bench`.")  # fmt: skip
    return {"title": "Pipeline stage times (the last `make repro` of each stage)",
            "columns": ["stage", "minutes", "measured"], "rows": rows, "notes": notes}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("command", choices=["record", "show"], help="record: echo stdin and time its stages")
    parser.add_argument("--record", type=Path, default=RECORD, help="the JSON record (default: %(default)s)")
    args = parser.parse_args()
    if args.command == "record":
        record(args.record)
    else:
        table = run(args.record)
        print("".join(f"{s:<20} {m:>6.1f}  {w}\n" for s, m, w in table["rows"]) + table["notes"])


if __name__ == "__main__":
    main()
