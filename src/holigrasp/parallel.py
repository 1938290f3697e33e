"""Deterministic parallel map over independent items (captures, splits, lift tests), with a progress bar.

Results come back in input order whatever runs them; every item draws its randomness from its
own seed (:mod:`holigrasp.seeding`), so outputs depend neither on the number of workers nor on
the executor. Two executors:

* local processes (the default), started with ``spawn``, not ``fork``: open3d and the BLAS run
  thread pools that a forked child inherits in an undefined state (the project's earlier JAX code
  deadlocked so);
* a Dask distributed cluster (``parallel.scheduler`` in ``params.yaml``, set for a stage by
  :func:`configure`): ``local`` starts a ``LocalCluster`` of ``workers`` single-threaded worker
  processes for the call, an address (``tcp://host:8786``) uses a running scheduler, whose workers
  must have holigrasp installed and see the same data paths (a shared file system). Functions are
  shipped by cloudpickle, so those defined in a stage script travel by value.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from typing import TypeVar

from threadpoolctl import threadpool_limits
from tqdm import tqdm

from holigrasp.schema.parallel import ParallelParams

T = TypeVar("T")
R = TypeVar("R")

_scheduler: str | None = None  # set by configure(): None (local processes), "local" or a Dask address


# Read by OpenBLAS, MKL and the OpenMP runtime when they load, which in a fresh worker is after the initializer.
_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _single_threaded_worker() -> None:
    """One BLAS / OpenMP / XLA thread per worker process: the workers already fill the cores.

    Both halves are needed: ``threadpool_limits`` reaches only the libraries already loaded (a Dask
    worker has numpy), while a spawned process loads numpy after this runs, so its BLAS and OpenMP
    read the environment (without it each of two workers ran two OpenBLAS threads on two cores).
    """
    for variable in _THREAD_VARIABLES:
        os.environ[variable] = "1"
    os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
    threadpool_limits(1)


def configure(settings: ParallelParams) -> None:
    """Make ``settings.scheduler`` the executor of the :func:`parallel_map` calls that follow (one per stage)."""
    global _scheduler
    _scheduler = settings.scheduler


def _dask_map(fn: Callable[[T], R], jobs: list[T], workers: int, scheduler: str, bar: tqdm) -> list[R]:
    """``fn`` over ``jobs`` on a Dask cluster (a ``LocalCluster`` of ``workers`` when ``scheduler`` is ``local``).

    The caller's environment is restored afterwards: a ``LocalCluster`` leaves ``OMP_NUM_THREADS``,
    ``OPENBLAS_NUM_THREADS`` and ``MKL_NUM_THREADS`` = 1 in it (Dask's ``distributed.nanny.pre-spawn-environ``),
    so every process started later ran one BLAS thread. Seen in the tests: a stage command run after the
    Dask test ran single-threaded, and the prototypes stage's latent points differed from a two-thread run's
    in the last bits (2e-15 in the kernel PCA, 2e-9 after the CGPLVM's fit).
    """
    from distributed import Client, LocalCluster, as_completed

    environment = dict(os.environ)
    cluster = None
    if scheduler == "local":
        cluster = LocalCluster(n_workers=max(workers, 1), threads_per_worker=1, processes=True,
                               dashboard_address=None)  # fmt: skip
    try:
        with Client(cluster if cluster is not None else scheduler) as client:
            client.run(_single_threaded_worker)
            futures = client.map(fn, jobs, pure=False)
            for _ in as_completed(futures):
                bar.update()
            return client.gather(futures)
    finally:
        if cluster is not None:
            cluster.close()
        os.environ.clear()
        os.environ.update(environment)


def parallel_map(fn: Callable[[T], R], jobs: Iterable[T], workers: int, desc: str, progress: bool = True,
                 scheduler: str | None = None, chunksize: int = 2) -> list[R]:  # fmt: skip
    """``[fn(job) for job in jobs]`` in ``workers`` processes (in this process when ``workers`` is 1), or on the
    Dask cluster ``scheduler`` names (default: the one :func:`configure` set).

    ``chunksize``: jobs a local worker takes at a time (2 halves the round trips of short jobs; 1 lets
    the next free worker take the very next job, for jobs of seconds whose order matters)."""
    jobs = list(jobs)
    scheduler = scheduler or _scheduler
    bar = tqdm(total=len(jobs), desc=desc, unit="item", disable=not progress)
    if scheduler and jobs:
        results = _dask_map(fn, jobs, workers, scheduler, bar)
    elif workers <= 1:
        results = []
        for job in jobs:
            results.append(fn(job))
            bar.update()
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, initializer=_single_threaded_worker, mp_context=context) as pool:
            results = []
            for result in pool.map(fn, jobs, chunksize=chunksize):
                results.append(result)
                bar.update()
    bar.close()
    return results
