"""Pipeline stage times: recorded by ``make repro`` as it runs, reported by ``make bench``.

``dvc repro`` prints ``Running stage '<name>':`` when a stage starts and ``Updating lock file``
when it has finished, unless the lock entry it would write is already there (a stage rerun with the
outputs its lock records): then the stage ends where the next one starts, or at DVC's closing
lines. ``make repro`` pipes its output through ``python benchmarks/stage_times.py record`` (which
echoes every line at once), and a stage's wall time is between its start and its end. A stage that
fails (an ``ERROR`` line) and stages DVC skips keep their last measured time. Beside each time goes
the share of the machine's CPU time the hypervisor gave to other guests while the stage ran ("steal",
from ``/proc/stat``): on a shared virtual machine a stage's minutes grow with it, so a slower stage
with a high steal share is the host's doing, not the code's. The record (JSON: stage → minutes, CPU
minutes, steal share, speed probe and when measured) is machine-local, ``.dvc/tmp/stage_times.json``; ``make bench``
turns it into a table of BENCHMARKS.md, so a slower stage shows up as a number in that file's diff.

The speed probe: this machine's speed drifts by half within an hour with no steal showing (affordances
did byte-identical work in 5.9 CPU minutes in one run and 9.1 in the next), so once the run's output
ends the record times a fixed single-core workload (a pure-Python loop of 10⁷ additions in a
function, the fastest of three) and stores it beside every stage of the run. It is taken after the
run, not during it, so it tells the machine's hour rather than each stage's: two runs' minutes
compare only at like probes.

The budgets (:data:`BUDGETS`): issue 18 gives the whole pipeline 30 minutes on 2 cores and the stages
before the grasping ones 15; each stage has its share, a little above its time on the AVX-512
machine's fast hours (2026-12-21 15:09, probe 0.32 s), and the shares add up to the two totals. The
table marks a stage over its budget, so a regression is named; a new stage needs a budget (the tests
fail without one), which it takes from another stage's share only after that stage got faster.
"""

from __future__ import annotations

import argparse
import json
import os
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

# minutes per stage on 2 cores (module docstring); the first eight are the stages before the grasping ones
PRE_GRASPING = {"render": 0.8, "segment": 0.8, "features": 2.5, "affordances": 3.3, "similarity": 0.4,
                "uci_metric": 2.8, "uci_clustering": 3.8, "report": 0.6}  # fmt: skip
GRASPING = {"demonstrate": 0.8, "grasp_features": 0.4, "tasks": 7.0, "grasp_planning": 2.4, "prototypes": 2.2,
            "transfer": 1.8, "task_similarity": 0.3, "summary": 0.1}  # fmt: skip
BUDGETS = {**PRE_GRASPING, **GRASPING}


def cpu_counters() -> tuple[float, float, float]:
    """(stolen, all, busy) CPU seconds since boot, summed over the CPUs, from ``/proc/stat``; zeros where there is none.

    busy is user + nice + system + irq + softirq: the work done, which unlike the wall time does not grow
    when the hypervisor steals time."""
    try:
        fields = Path("/proc/stat").read_text(encoding="ascii").split("\n", 1)[0].split()[1:9]
    except OSError:
        return 0.0, 0.0, 0.0
    user, nice, system, idle, iowait, irq, softirq, steal = ([int(v) for v in fields] + [0] * 8)[:8]
    tick = os.sysconf("SC_CLK_TCK")
    busy = user + nice + system + irq + softirq
    return steal / tick, (busy + idle + iowait + steal) / tick, busy / tick


def speed_probe(repeats: int = 3) -> float:
    """Seconds of a pure-Python loop of 10⁷ additions, the fastest of ``repeats``: the machine's single-core speed now."""
    best = float("inf")
    for _ in range(repeats):
        started, total = time.perf_counter(), 0
        for i in range(10**7):
            total += i
        best = min(best, time.perf_counter() - started)
    return best


def stage_minutes(lines: Iterable[str], clock: Callable[[], float] = time.monotonic,
                  echo: Callable[[str], None] | None = None,
                  counters: Callable[[], tuple[float, float, float]] = cpu_counters) -> dict[str, dict]:  # fmt: skip
    """``{stage: {"minutes", "cpu_minutes", "steal"}}`` of every stage that ran to its end in ``lines`` (a ``dvc
    repro`` output, read as it comes), each line echoed first. ``cpu_minutes``: the CPU time the machine spent
    working during the stage (all CPUs); ``steal``: the share of CPU time stolen. Both None when unknown."""
    out, current, since, at = {}, None, 0.0, (0.0, 0.0, 0.0)

    def finish(stage: str, now: float, cpu: tuple[float, float, float]) -> None:
        (steal, total, busy), known = cpu, cpu[1] > at[1]
        out[stage] = {"minutes": (now - since) / 60.0,
                      "cpu_minutes": round((busy - at[2]) / 60.0, 2) if known else None,
                      "steal": round((steal - at[0]) / (total - at[1]), 3) if known else None}  # fmt: skip

    for line in lines:
        if echo is not None:
            echo(line)
        started = STARTED.match(line)
        if started:
            now, cpu = clock(), counters()
            if current is not None:  # the previous stage's lock entry was already up to date
                finish(current, now, cpu)
            current, since, at = started.group(1), now, cpu
        elif current is not None and FINISHED.match(line):
            finish(current, clock(), counters())
            current = None
        elif FAILED.match(line):
            current = None
    return out


def merged(record: dict, stages: dict[str, dict], when: str, probe: float | None = None) -> dict:
    """The record with the stages that ran replaced by their new times (steal shares, the run's speed probe)."""
    return {**record, **{stage: {"minutes": round(t["minutes"], 2), "cpu_minutes": t.get("cpu_minutes"),
                                 "steal": t.get("steal"), "probe_s": None if probe is None else round(probe, 2),
                                 "measured": when} for stage, t in stages.items()}}  # fmt: skip


def record(path: Path) -> None:
    """Echo stdin to stdout and add the stages' times, with the speed probe taken after them, to the record at ``path``."""

    def echo(line: str) -> None:
        sys.stdout.write(line)
        sys.stdout.flush()

    stages = stage_minutes(sys.stdin, echo=echo)
    if stages:
        old = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
        path.parent.mkdir(parents=True, exist_ok=True)
        when = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
        text = json.dumps(merged(old, stages, when, speed_probe()), indent=1, sort_keys=True)
        path.write_text(text + "\n", encoding="utf-8")


def run(path: Path = RECORD) -> dict:
    """The BENCHMARKS.md table of the recorded stage times (benchmarks/run.py)."""
    times = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
    order = list(yaml.safe_load((ROOT / "dvc.yaml").read_text(encoding="utf-8"))["stages"])
    rows = [[stage, times[stage]["minutes"], _budget(stage, times[stage]["minutes"]), times[stage].get("cpu_minutes"),
             _percent(times[stage].get("steal")), times[stage].get("probe_s"), times[stage]["measured"]]
            for stage in sorted(times, key=lambda s: (order.index(s) if s in order else len(order), s))]  # fmt: skip
    total = sum(t["minutes"] for t in times.values())
    before = sum(t["minutes"] for stage, t in times.items() if stage in PRE_GRASPING)
    shown = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
    notes = (f"Sum {total:.1f} minutes over {len(rows)} stages against the budget of {sum(BUDGETS.values()):.0f} on "
             f"2 cores; {before:.1f} of them in the stages before the grasping ones, against "
             f"{sum(PRE_GRASPING.values()):.0f}. Budget: each stage's share (benchmarks/stage_times.py), marked "
             f"'over' when the stage took longer. Wall times from "
             f"`make repro` on this machine ({shown}); a stage DVC skipped keeps its last time. Steal: the share "
             f"of CPU time the hypervisor gave other guests during the stage; CPU minutes: the work done on all cores "
             f"during it, which steal does not inflate; probe: the seconds of a pure-Python loop of 10⁷ additions right "
             f"after the stage's run, larger on a slower hour of this machine (blank: not recorded)."
             if rows else f"No `make repro` recorded on this machine yet ({shown}): run it, then `make bench`.")  # fmt: skip
    return {"title": "Pipeline stage times (the last `make repro` of each stage)",
            "columns": ["stage", "minutes", "budget", "CPU minutes", "CPU steal", "probe (s)", "measured"], "rows": rows,
            "notes": notes}  # fmt: skip


def _budget(stage: str, minutes: float) -> str:
    """The stage's budget, with ``over`` when ``minutes`` exceed it; blank for a stage without one."""
    if stage not in BUDGETS:
        return ""
    return f"{BUDGETS[stage]:g}" + (" over" if minutes > BUDGETS[stage] else "")


def _percent(share: float | None) -> str:
    return "" if share is None else f"{100 * share:.0f} %"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("command", choices=["record", "show"], help="record: echo stdin and time its stages")
    parser.add_argument("--record", type=Path, default=RECORD, help="the JSON record (default: %(default)s)")
    args = parser.parse_args()
    if args.command == "record":
        record(args.record)
    else:
        table = run(args.record)
        print("".join(f"{s:<20} {m:>6.1f}  {b:>8}  {'' if c is None else f'{c:.1f}':>6}  {st:>5}  "
                      f"{'' if p is None else p:>5}  {w}\n"
                      for s, m, b, c, st, p, w in table["rows"]) + table["notes"])  # fmt: skip


if __name__ == "__main__":
    main()
