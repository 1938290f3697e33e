"""benchmarks/run.py --rounds and timing.interleaved's pooling: timed benchmarks repeat, their timings pool."""

from __future__ import annotations

import sys
import time
import types
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from run import counted, results, section  # noqa: E402

import timing  # noqa: E402

pytestmark = pytest.mark.unit


@pytest.fixture(autouse=True)
def fresh_pools():
    timing._pools.clear()
    timing._place[:] = [None, 0]
    yield
    timing._pools.clear()
    timing._place[:] = [None, 0]


def test_outside_a_round_interleaved_returns_this_calls_timings_only():
    first = timing.interleaved({"a": lambda: None, "b": lambda: None}, repeats=2, warmup=0)
    second = timing.interleaved({"a": lambda: None, "b": lambda: None}, repeats=2, warmup=0)
    assert [len(first["a"]), len(second["a"]), len(second["b"])] == [2, 2, 2]


def test_timed_benchmarks_run_every_round_pooled_and_untimed_ones_once():
    runs = {"timed": 0, "untimed": 0}

    def timed_run():
        runs["timed"] += 1
        time.sleep(0.01)
        times = timing.interleaved({"ours": lambda: None, "peer": lambda: None}, repeats=2, warmup=0)
        return {"title": "T", "columns": ["what", "s, median (min–max) of 2"], "rows": [[len(times["ours"])]],
                "notes": ""}  # fmt: skip

    def untimed_run():
        runs["untimed"] += 1
        return {"title": "U", "columns": ["quality, median (min–max) of 2"], "rows": [[1]], "notes": ""}

    timed = types.SimpleNamespace(__name__="bench_timed", __doc__="Timed.", run=timed_run)
    untimed = types.SimpleNamespace(__name__="bench_untimed", __doc__="Untimed.", run=untimed_run)
    (t_result, t_rounds, t_seconds), (u_result, u_rounds, u_seconds) = results([timed, untimed], rounds=3)
    assert runs == {"timed": 3, "untimed": 1} and (t_rounds, u_rounds) == (3, 1)
    assert t_seconds >= 0.03 and u_seconds >= 0  # the wall times sum the rounds' (3 × a 10 ms sleep)
    assert t_result["rows"] == [[6]]  # the last round saw 3 rounds × 2 timings
    assert "| what | s, median (min–max) of 3 × 2 |" in section(timed, t_result, t_rounds)
    assert "| quality, median (min–max) of 2 |" in section(untimed, u_result, u_rounds)
    assert "This benchmark took 1.5 min of this run (3 round(s))." in section(timed, t_result, 3, seconds=90.0)


def test_the_count_is_rewritten_only_where_a_median_of_n_is_named():
    assert counted("ms, median (min–max) of 5", 3) == "ms, median (min–max) of 3 × 5"
    assert counted("peer / ours, run by run", 3) == "peer / ours, run by run"


def test_a_slow_benchmark_shares_its_runs_among_the_rounds():
    seen = []

    def run():
        repeats = timing.per_round(3)
        times = timing.interleaved({"ours": lambda: None, "peer": lambda: None}, repeats=repeats, warmup=0)
        seen.append((repeats, len(times["ours"])))
        return {"title": "S", "columns": [f"s, median (min–max) of {repeats}"], "rows": [], "notes": ""}

    slow = types.SimpleNamespace(__name__="bench_slow", __doc__="Slow.", run=run)
    ((result, rounds, _),) = results([slow], rounds=3)
    assert seen == [(1, 1), (1, 2), (1, 3)]  # one run per round, pooled: three in all, as in a single round
    assert "| s, median (min–max) of 3 × 1 |" in section(slow, result, rounds)
    assert timing.per_round(3) == 1 and timing.per_round(5) == 2
    timing.begin_round("bench_alone")
    assert timing.per_round(3) == 3  # a run of one round takes them all


def test_a_benchmarks_own_timings_pool_over_rounds_as_interleaveds_do():
    assert timing.pooled({"ours": [1.0]}) == {"ours": [1.0]}  # outside a round: as they are
    for round_ in range(3):
        timing.begin_round("bench_own_loop")
        first = timing.pooled({"ours": [float(round_)], "peer": [10.0 + round_]})
        second = timing.pooled({"ours": [100.0 + round_]})  # the benchmark's second call: a pool of its own
    assert first == {"ours": [0.0, 1.0, 2.0], "peer": [10.0, 11.0, 12.0]} and second == {"ours": [100.0, 101.0, 102.0]}
    assert timing.calls_made() == 2
