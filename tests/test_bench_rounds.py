"""benchmarks/run.py --rounds and timing.interleaved's pooling: timed benchmarks repeat, each round in a fresh process,
their timings pool."""

from __future__ import annotations

import importlib
import json
import os
import sys
import types
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from run import _plain, counted, results, section  # noqa: E402

import timing  # noqa: E402

pytestmark = pytest.mark.unit


@pytest.fixture(autouse=True)
def fresh_pools():
    timing._pools.clear()
    timing._place[:] = [None, 0]
    timing._rounds[:] = [1, 0]
    yield
    timing._pools.clear()
    timing._place[:] = [None, 0]
    timing._rounds[:] = [1, 0]


def test_outside_a_round_interleaved_returns_this_calls_timings_only():
    first = timing.interleaved({"a": lambda: None, "b": lambda: None}, repeats=2, warmup=0)
    second = timing.interleaved({"a": lambda: None, "b": lambda: None}, repeats=2, warmup=0)
    assert [len(first["a"]), len(second["a"]), len(second["b"])] == [2, 2, 2]


TIMED = """
import os, time
import timing

def run():
    time.sleep(0.01)
    times = timing.interleaved({"ours": lambda: None, "peer": lambda: None}, repeats=6, warmup=0)
    return {"title": "T", "columns": ["what", "s, median (min–max) of 6"],
            "rows": [[len(times["ours"]), os.getpid()]], "notes": ""}
"""
UNTIMED = """
from pathlib import Path

def run():
    runs = Path(__file__).with_suffix(".runs")
    runs.write_text(runs.read_text() + "x" if runs.exists() else "x")
    return {"title": "U", "columns": ["quality, median (min–max) of 2"], "rows": [[1]], "notes": ""}
"""
SLOW = """
import os
import timing

def run():
    times = timing.interleaved({"ours": lambda: None, "peer": lambda: None}, repeats=3, warmup=0)
    return {"title": "S", "columns": ["s, median (min–max) of 3"], "rows": [[timing.per_round(3), len(times["ours"]), timing.round_index()]], "notes": ""}
"""


def benchmark(folder: Path, name: str, source: str) -> types.ModuleType:
    """A benchmark module written to ``folder`` and imported, as run.py's round processes import it by name."""
    (folder / f"{name}.py").write_text(source, encoding="utf-8")
    sys.path.insert(0, str(folder))
    try:
        return importlib.import_module(name)
    finally:
        sys.path.remove(str(folder))


def test_timed_benchmarks_run_every_round_pooled_in_fresh_processes_and_untimed_ones_once(tmp_path):
    timed, untimed = benchmark(tmp_path, "bench_timed", TIMED), benchmark(tmp_path, "bench_untimed", UNTIMED)
    (t_result, t_rounds, t_seconds), (u_result, u_rounds, u_seconds) = results([timed, untimed], rounds=3)
    assert (tmp_path / "bench_untimed.runs").read_text() == "x" and (t_rounds, u_rounds) == (3, 1)
    assert t_seconds >= 0.03 and u_seconds >= 0  # the wall times sum the rounds' (3 × a 10 ms sleep)
    pooled, pid = t_result["rows"][0]
    assert pooled == 6  # the last round saw 3 rounds × 2 timings: the 6 wanted in all, shared among the rounds
    assert pid != os.getpid()  # the rounds ran in a process of their own
    assert "| what | s, median (min–max) of 3 × 2 |" in section(timed, t_result, t_rounds)
    assert "| quality, median (min–max) of 2 |" in section(untimed, u_result, u_rounds)
    assert "This benchmark took 1.5 min of this run (3 round(s))." in section(timed, t_result, 3, seconds=90.0)


def test_a_benchmark_result_json_cannot_hold_is_named():
    assert _plain(np.float64(0.5)) == 0.5 and type(_plain(np.int64(2))) is int
    with pytest.raises(TypeError, match="holds object"):
        _plain(object())


def test_the_count_is_rewritten_only_where_a_median_of_n_is_named():
    assert counted("ms, median (min–max) of 15", 5) == "ms, median (min–max) of 5 × 3"
    assert counted("ms, median (min–max) of 5", 3) == "ms, median (min–max) of 3 × 2"  # per round: ⌈5 / 3⌉
    assert counted("peer / ours, run by run", 3) == "peer / ours, run by run"


def test_a_slow_benchmark_shares_its_runs_among_the_rounds(tmp_path):
    slow = benchmark(tmp_path, "bench_slow", SLOW)
    ((result, rounds, _),) = results([slow], rounds=3)
    assert result["rows"] == [
        [1, 3, 2]
    ]  # one run per round, pooled: three in all, as in a single round; the last is round 2
    assert "| s, median (min–max) of 3 × 1 |" in section(slow, result, rounds)
    timing.begin_round("bench_slow", 3)
    assert timing.per_round(3) == 1 and timing.per_round(5) == 2
    timing.begin_round("bench_alone")
    assert timing.per_round(3) == 3  # a run of one round takes them all
    timing._place[:] = [None, 0]
    timing._rounds[:] = [3, 2]
    assert timing.per_round(3) == 3  # and so does a call outside any round


def test_round_index_says_which_round_runs_and_zero_outside_one():
    assert timing.round_index() == 0
    timing.begin_round("bench_walks_cases", 5, 3)
    assert timing.round_index() == 3
    timing._place[:] = [None, 0]  # the round is over
    assert timing.round_index() == 0


def test_pools_survive_the_hand_over_between_round_processes():
    timing.begin_round("bench_hand_over")
    timing.pooled({"ours": [1.0], "peer": [2.0]})
    rows = json.loads(json.dumps(timing.pools()))  # as run.py's state file carries them
    timing._pools.clear()
    timing.restore(rows)
    timing.begin_round("bench_hand_over")
    assert timing.pooled({"ours": [3.0], "peer": [4.0]}) == {"ours": [1.0, 3.0], "peer": [2.0, 4.0]}


def test_a_benchmarks_own_timings_pool_over_rounds_as_interleaveds_do():
    assert timing.pooled({"ours": [1.0]}) == {"ours": [1.0]}  # outside a round: as they are
    for round_ in range(3):
        timing.begin_round("bench_own_loop")
        first = timing.pooled({"ours": [float(round_)], "peer": [10.0 + round_]})
        second = timing.pooled({"ours": [100.0 + round_]})  # the benchmark's second call: a pool of its own
    assert first == {"ours": [0.0, 1.0, 2.0], "peer": [10.0, 11.0, 12.0]} and second == {"ours": [100.0, 101.0, 102.0]}
    assert timing.calls_made() == 2


@pytest.mark.parametrize(
    ("flags", "vector"),
    [("fpu sse2 avx2 avx512f", "AVX-512"), ("fpu sse2 avx2", "AVX2 without AVX-512"), ("fpu", "no AVX2")],
)
def test_every_table_names_its_machine_type(tmp_path, flags, vector):
    """The two AMD EPYC machine types differ only in /proc/cpuinfo's flags; the conditions line tells them apart."""
    info = tmp_path / "cpuinfo"
    block = f"processor\t: {{}}\nvendor_id\t: AuthenticAMD\ncpu family\t: 25\nmodel\t\t: 1\nmodel name\t: AMD EPYC\nflags\t\t: {flags}\n"
    info.write_text(block.format(0) + "\n" + block.format(1).replace("AMD EPYC", "other"), encoding="utf-8")
    assert timing.cpu(info).startswith(f"CPU: AMD EPYC (family 25, model 1), {vector}")
    assert timing.cpu(tmp_path / "absent") == "CPU: not known (no /proc/cpuinfo)"


def test_the_retrain_benchmark_refuses_a_stale_pipeline_without_rerunning_it(tmp_path):
    """bench_retrain times a no-op dvc repro: on a project whose stage is out of date it stops with dvc status's
    words before running anything, so the stage's output is still the old one."""
    import bench_retrain

    from conftest import dvc_command

    dvc_command(tmp_path, "init", "--no-scm", "-q")
    (tmp_path / "x").write_text("a\n", encoding="utf-8")
    dvc_command(tmp_path, "stage", "add", "-q", "-n", "copy", "-d", "x", "-o", "y", "cp x y")
    dvc_command(tmp_path, "repro", "-q")
    bench_retrain.require_up_to_date(tmp_path)  # in step: nothing to say
    (tmp_path / "x").write_text("b\n", encoding="utf-8")
    with pytest.raises(SystemExit, match=r"(?s)not up to date.*make repro.*copy:.*changed deps"):
        bench_retrain.require_up_to_date(tmp_path)
    assert (tmp_path / "y").read_text(encoding="utf-8") == "a\n"
