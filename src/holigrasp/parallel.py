"""Deterministic parallel map over independent items (captures), with a progress bar.

Results come back in input order whatever the number of workers; every item draws its
randomness from its own seed (:mod:`holigrasp.seeding`), so outputs do not depend on it.
Workers are started with ``spawn``, not ``fork``: JAX (the GP-LVM) and open3d run thread
pools that a forked child inherits in an undefined state (JAX warns that this deadlocks, and
it does).
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from typing import TypeVar

from threadpoolctl import threadpool_limits
from tqdm import tqdm

T = TypeVar("T")
R = TypeVar("R")


def _single_threaded_worker() -> None:
    """One BLAS / OpenMP / XLA thread per worker process: the workers already fill the cores."""
    os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
    threadpool_limits(1)


def parallel_map(fn: Callable[[T], R], jobs: Iterable[T], workers: int, desc: str, progress: bool = True) -> list[R]:
    """``[fn(job) for job in jobs]`` in ``workers`` processes (in this process when ``workers`` is 1)."""
    jobs = list(jobs)
    bar = tqdm(total=len(jobs), desc=desc, unit="item", disable=not progress)
    if workers <= 1:
        results = []
        for job in jobs:
            results.append(fn(job))
            bar.update()
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, initializer=_single_threaded_worker, mp_context=context) as pool:
            results = []
            for result in pool.map(fn, jobs, chunksize=2):
                results.append(result)
                bar.update()
    bar.close()
    return results
