"""Timing a contender against its peer on a shared, noisy machine: repeated, interleaved, threads pinned.

Each contender runs ``repeats`` times (in all the rounds together) after ``warmup`` untimed runs, in turn
with the others (A B A B …), so a slow spell of the machine hits every contender alike; the ratio of two
contenders is taken run by run (the i-th A over the i-th B) and summarised by its median and
min–max. A ratio whose min–max straddles 1 is a tie, not a win.

A contender of a few milliseconds is timed as timeit's ``autorange`` does: each timing is the
mean of as many calls as fill ``min_seconds`` (their number taken from the last warm-up call), since
one call that short measures the scheduler as much as the code. Without a warm-up (a cold run is
the point) every timing is one call.

Rounds (``run.py --rounds R``): the machine's speed drifts over minutes, and not alike for the two
members of a pair, so the ratios of two runs a few minutes apart differed by 3–7 % while each run's
pairs, all within a minute, spanned far less (two consecutive runs agreed on 4 of 10 ratios).
``run.py`` therefore runs the timed benchmarks R times in turn, each round in a fresh process, and each
:func:`interleaved` call returns its timings pooled with the same call's in the earlier rounds
(:func:`begin_round` numbers the calls of a benchmark's run; :func:`pools` and :func:`restore` hand the
pools from one round's process to the next), so a contender's timings, and the ratios taken pair by
pair, span the whole run and R processes. ``repeats`` counts a contender's timed runs in all, and the
rounds share them (:func:`per_round`: ⌈repeats / R⌉ each, at least one), so more rounds spread the same
samples over more of the run instead of multiplying its minutes. With three rounds in one process two
consecutive runs agreed on 9 of 10 ratios, and of the benchmarks whose runs take minutes, those run in
one round only agreed with the next full run on 3 of their 8 ratios while those pooled over rounds agreed
on 19 of 20; two full runs back to back on 23 of 29, every median within 3.8 % of the other's, the misses
on ranges of three to nine samples, which two identically distributed runs of three samples pass with
probability 0.40 and of nine with 0.94 (README).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

_pools: dict[tuple, dict[str, list[float]]] = {}  # (benchmark, call number, contenders) -> timings of every round
_place: list = [None, 0]  # the benchmark now running and how many interleaved() calls it has made in this round
_rounds = [1, 0]  # how many rounds the run under way has (run.py) and which of them is running, from 0


def begin_round(benchmark: str, rounds: int = 1, index: int = 0) -> None:
    """Start a run of ``benchmark`` (run.py), round ``index`` of ``rounds``: its interleaved() calls are numbered from 0
    again, so the n-th call of every round adds to the same pool."""
    _place[:] = [benchmark, 0]
    _rounds[:] = [rounds, index]


def round_index() -> int:
    """Which round of run.py is running, from 0 (0 outside a round): a benchmark that walks a list of cases (bench_uci's
    splits) goes on where the last round stopped."""
    return 0 if _place[0] is None else _rounds[1]


def pools() -> list[list]:
    """Every pool so far as JSON rows ``[benchmark, call number, contenders, timings]``: what a round hands to the
    next round's process (run.py runs each round in a fresh one)."""
    return [[benchmark, call, list(names), times] for (benchmark, call, names), times in _pools.items()]


def restore(rows: list[list]) -> None:
    """The pools of the earlier rounds back from :func:`pools`'s rows, in the process of the next round."""
    _pools.clear()
    _pools.update({(benchmark, call, tuple(names)): times for benchmark, call, names, times in rows})


def per_round(total: int) -> int:
    """How many of the ``total`` timed runs a benchmark wants in all to take in each round (at least one): the rounds
    share them, so its runs span the whole run without multiplying its minutes. Outside a round, all of them."""
    return max(1, math.ceil(total / (1 if _place[0] is None else _rounds[0])))


def calls_made() -> int:
    """How many interleaved() calls the benchmark begun last has made in this round (0: it times nothing)."""
    return _place[1]


def interleaved(
    contenders: dict[str, Callable[[], object]], repeats: int = 5, warmup: int = 1, min_seconds: float = 0.2
) -> dict[str, list[float]]:
    """Seconds per call of each contender, the contenders taking turns; BLAS / OpenMP pinned to one thread.

    ``repeats``: timed runs of each contender in all, shared among the rounds of run.py (:func:`per_round`). Within
    a benchmark begun by :func:`begin_round`, the timings of this call's earlier rounds come first (module
    docstring), in the order they were taken."""
    with threadpool_limits(1):
        calls = dict.fromkeys(contenders, 1)
        for _ in range(warmup):
            for name, fn in contenders.items():
                start = time.perf_counter()
                fn()
                calls[name] = max(1, math.ceil(min_seconds / max(time.perf_counter() - start, 1e-9)))
        times: dict[str, list[float]] = {name: [] for name in contenders}
        for _ in range(per_round(repeats)):
            for name, fn in contenders.items():
                start = time.perf_counter()
                for _ in range(calls[name]):
                    fn()
                times[name].append((time.perf_counter() - start) / calls[name])
    return pooled(times)


def pooled(times: dict[str, list[float]]) -> dict[str, list[float]]:
    """``times`` (seconds per contender) after the same call's timings in the earlier rounds, as :func:`interleaved`
    returns its own; for a benchmark that times its contenders in its own loop (bench_render: three contenders
    per scene). Outside a round begun by :func:`begin_round`, ``times`` as they are."""
    if _place[0] is None:
        return times
    key = (_place[0], _place[1], tuple(times))
    _place[1] += 1
    pool = _pools.setdefault(key, {name: [] for name in times})
    for name in times:
        pool[name] += times[name]
    return {name: list(values) for name, values in pool.items()}


def spread(values: list[float], scale: float = 1.0) -> str:
    """``median (min–max)`` of ``values`` × ``scale``, three significant figures."""
    v = np.asarray(values) * scale
    return f"{np.median(v):.3g} ({v.min():.3g}–{v.max():.3g})"


def ratio(slower: list[float], faster: list[float]) -> str:
    """The run-by-run ratio ``slower / faster``: median (min–max), and ``tie`` when the range holds 1."""
    r = np.asarray(slower) / np.asarray(faster)
    verdict = " tie" if r.min() <= 1.0 <= r.max() else ""
    return f"{np.median(r):.3g} ({r.min():.3g}–{r.max():.3g}){verdict}"


def cpu(cpuinfo: Path = Path("/proc/cpuinfo")) -> str:
    """The processor a timing ran on: model name, family and model, AVX-512 or AVX2, and the kernels OpenBLAS chose.

    Sessions get machine types that ``platform`` cannot tell apart (two AMD EPYCs, with and without AVX-512) and whose
    numerical code runs at different speeds, so every table names its machine type."""
    try:
        first = cpuinfo.read_text(encoding="utf-8").split("\n\n")[0]
    except OSError:
        return "CPU: not known (no /proc/cpuinfo)"
    fields = dict(line.split(":", 1) for line in first.splitlines() if ":" in line)
    fields = {key.strip(): value.strip() for key, value in fields.items()}
    flags = set(fields.get("flags", "").split())
    vector = "AVX-512" if "avx512f" in flags else "AVX2 without AVX-512" if "avx2" in flags else "no AVX2"
    kernels = sorted({p["architecture"] for p in threadpool_info() if p["internal_api"] == "openblas"})
    return (f"CPU: {fields.get('model name', 'unknown')} (family {fields.get('cpu family', '?')}, model "
            f"{fields.get('model', '?')}), {vector}" + (f", OpenBLAS kernels {', '.join(kernels)}" if kernels else ""))  # fmt: skip


def conditions() -> str:
    """The machine, thread settings and library versions a timing was taken under, for the notes of a table."""
    pools = ", ".join(f"{p['internal_api']} {p['version']}" for p in threadpool_info())
    return (f"Conditions: {cpu()}; one thread per process (threadpoolctl; "
            f"NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'unset')}); "
            f"thread pools: {pools or 'none'}")  # fmt: skip
