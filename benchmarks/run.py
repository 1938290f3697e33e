"""Run every benchmark and write BENCHMARKS.md (machine, command, one table per benchmark).

Usage: ``python benchmarks/run.py --out BENCHMARKS.md --rounds 3`` (``make bench``); ``--only bench_transfer
stage_times`` runs just those and replaces their sections of the existing file (found by their docstring's first
line). ``--rounds R`` runs every benchmark that times contenders through ``timing.interleaved`` R times in
turn, each round in a fresh process, and writes the last round's tables, whose timings are those of all R rounds
(timing.py); a benchmark that
times nothing there runs once. A benchmark whose runs take minutes shares them among the rounds
(``timing.per_round``), so that three rounds do not triple its time.
The file ends with the repeatability section: each run-by-run ratio of the benchmarks just run against
the same ratio in the file as it was before (compare_runs.py), so that two consecutive runs say whether
they agree.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from compare_runs import with_agreement  # noqa: E402

import timing  # noqa: E402

# The benchmark modules in the order they run, imported by name where they run (a round's process imports only its own).
BENCHMARKS = [
    "bench_render",
    "bench_ingest",
    "bench_segment",
    "bench_features",
    "bench_metric",
    "bench_protocol",
    "bench_cv_cap",
    "bench_uci",
    "bench_gplvm",
    "bench_gplvm_gap",
    "bench_grasping",
    "bench_prototypes",
    "bench_transfer",
    "bench_retrain",
    "stage_times",
]


def _fmt(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)


def counted(column: str, rounds: int) -> str:
    """A column name's "median (min–max) of N" (N timings in all) made "of R × ⌈N / R⌉" for timings shared among
    ``rounds`` rounds (timing.per_round), so the header counts the timings the cells pooled."""
    return re.sub(r"median \(min–max\) of (\d+)",
                  lambda m: f"median (min–max) of {rounds} × {-(-int(m[1]) // rounds)}", column)  # fmt: skip


def results(benches: list, rounds: int = 1) -> list[tuple[dict, int, float]]:
    """(result, rounds it ran, its wall time in s summed over them) of each benchmark: all of them in turn,
    ``rounds`` times over, each round in a fresh Python process (:func:`run_round`), a benchmark that timed nothing
    through ``timing.interleaved`` in the first round only once; the last round's result is kept, its timings pooled
    over the rounds (timing.py), so each benchmark's timings span the whole run and as many processes as rounds."""
    state = {"benches": [b.__name__ for b in benches], "path": sorted({str(Path(b.__file__).parent) for b in benches}),
             "rounds": rounds, "round": 0, "pools": [], "seconds": [0.0] * len(benches),
             "timed": list(range(len(benches))), "out": {}}  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="holigrasp-bench-") as tmp:
        file = Path(tmp) / "state.json"
        for round_ in range(rounds):
            state["round"] = round_
            file.write_text(json.dumps(state), encoding="utf-8")
            subprocess.run([sys.executable, __file__, "--round-state", str(file)], check=True)
            state = json.loads(file.read_text(encoding="utf-8"))
    return [(*state["out"][str(i)], state["seconds"][i]) for i in range(len(benches))]


def _plain(value: object) -> object:
    """A NumPy scalar in a benchmark's result as the Python number JSON can hold."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"a benchmark result holds {type(value).__name__}, which JSON cannot: {value!r}")


def run_round(file: Path) -> None:
    """One round of :func:`results`, in this process: the benchmarks named in the JSON ``file`` run with the earlier
    rounds' pools restored; their results, wall times and pools go back into ``file`` for the next round.

    A fresh process per round, not one for the whole run, as pyperf spreads its values over worker processes (20
    by default, 3 values each): a process's own state (its address-space layout, randomised on Linux, where its
    compiled code and arrays land, its environment) can favour one contender for as long as the process lives
    (pyperf issue #136), so the pairs of one process would agree among themselves more closely than two runs do;
    each round's process draws that state anew, and the pooled min–max spans it.
    """
    state = json.loads(file.read_text(encoding="utf-8"))
    sys.path[:0] = state["path"]
    timing.restore(state["pools"])
    round_ = state["round"]
    for i, name in enumerate(state["benches"]):
        if round_ and i not in state["timed"]:
            continue
        bench = importlib.import_module(name)
        timing.begin_round(name, state["rounds"], round_)
        start = time.perf_counter()
        result = bench.run()
        state["seconds"][i] += time.perf_counter() - start
        print(f"{result['title']} (round {round_ + 1}, {state['seconds'][i]:.0f} s so far)", file=sys.stderr)
        if not timing.calls_made():
            state["timed"].remove(i)
        state["out"][str(i)] = [result, round_ + 1]
    state["pools"] = timing.pools()
    file.write_text(json.dumps(state, default=_plain), encoding="utf-8")


def section(bench, result: dict, rounds: int = 1, seconds: float | None = None) -> list[str]:
    """A benchmark's result as its BENCHMARKS.md section (heading, docstring, table, notes); ``rounds``: how many
    rounds its timings pool; ``seconds``: the benchmark's own wall time over them, said after the notes."""
    columns = [counted(c, rounds) for c in result["columns"]] if rounds > 1 else result["columns"]
    lines = [f"## {result['title']}", "", (bench.__doc__ or "").strip(), ""]
    lines.append("| " + " | ".join(columns) + " |")
    lines.append("|" + "|".join("---" for _ in columns) + "|")
    lines += ["| " + " | ".join(_fmt(v) for v in row) + " |" for row in result["rows"]]
    lines += ["", result["notes"], ""]
    if seconds is not None:
        lines += [f"This benchmark took {seconds / 60:.1f} min of this run ({rounds} round(s)).", ""]
    return lines


def marker(bench) -> str:
    """The line that finds ``bench``'s section in BENCHMARKS.md: its docstring's first line."""
    return (bench.__doc__ or "").strip().splitlines()[0]


def spliced(text: str, bench, lines: list[str]) -> str:
    """``text`` (a BENCHMARKS.md) with ``bench``'s section replaced by ``lines``, or appended if it has none."""
    head, *sections = text.split("\n## ")
    new = "\n".join(lines).removeprefix("## ").rstrip("\n") + "\n"
    for i, part in enumerate(sections):
        if marker(bench) in part:
            sections[i] = new
            break
    else:
        sections.append(new)
    return "\n## ".join([head, *sections])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("BENCHMARKS.md"))
    parser.add_argument("--only", nargs="+", choices=BENCHMARKS, metavar="BENCH",
                        help="run only these benchmark modules and replace their sections of --out")  # fmt: skip
    parser.add_argument("--rounds", type=int, default=1,
                        help="rounds of every timed benchmark, their timings pooled (default: %(default)s)")  # fmt: skip
    parser.add_argument("--round-state", type=Path, help=argparse.SUPPRESS)  # one round, in its own process
    args = parser.parse_args()
    if args.round_state:
        run_round(args.round_state)
        return
    if args.rounds < 1:
        parser.error(f"--rounds must be at least 1, not {args.rounds}")
    previous = args.out.read_text(encoding="utf-8") if args.out.is_file() else None
    if args.only:
        if not args.out.is_file():
            parser.error(f"--only replaces sections of an existing {args.out}; run without --only first")
        text = args.out.read_text(encoding="utf-8")
        chosen = [importlib.import_module(name) for name in BENCHMARKS if name in args.only]
        for bench, (result, rounds, seconds) in zip(chosen, results(chosen, args.rounds), strict=True):
            text = spliced(text, bench, section(bench, result, rounds, seconds))
        args.out.write_text(with_agreement(text, previous, [marker(b) for b in chosen]), encoding="utf-8")
        return
    start = time.perf_counter()
    body: list[str] = []
    benches = [importlib.import_module(name) for name in BENCHMARKS]
    for bench, (result, rounds, seconds) in zip(benches, results(benches, args.rounds), strict=True):
        body += section(bench, result, rounds, seconds)
    lines = [
        "# Benchmarks",
        "",
        f"Written by `make bench` (`python benchmarks/run.py --out {args.out} --rounds {args.rounds}`). Machine: {platform.machine()}, "
        f"{os.cpu_count()} cores, {timing.cpu()}, Python {platform.python_version()}, {platform.system()}. "
        "Each benchmark runs the peer it is compared with in the same run, on the same data. "
        f"Timed benchmarks ran in {args.rounds} round(s), their timings pooled (benchmarks/timing.py). "
        f"The whole run took {(time.perf_counter() - start) / 60:.0f} min.",
        "",
        *body,
    ]
    text = "\n".join(lines)
    args.out.write_text(with_agreement(text, previous, [marker(b) for b in benches]), encoding="utf-8")


if __name__ == "__main__":
    main()
