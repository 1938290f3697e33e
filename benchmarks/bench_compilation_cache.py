"""uci_clustering's jobs on two workers with and without the shared JAX compilation cache.

The stage's first four Wine jobs in its run order (the first two splits of the labelled and the
unlabelled experiment, in turn; Wine was the largest dataset of the stage when this was first measured)
on two spawned worker processes taking one job at a time, as the
stage runs them: once inside :func:`holigrasp.gplvm.compilation_cache.shared_compilation_cache`
(the stage) and once without it (the peer: each worker compiles every problem shape itself, as the
stage did before). Every run starts cold, with new processes and a new cache directory, so no
warm-up run is needed; the two take turns, 3 runs each in all, shared among the rounds of run.py, and the ratio is
taken run by run. Both
must return the same rows.
"""

from __future__ import annotations

import sys
from contextlib import nullcontext
from pathlib import Path

from holigrasp.gplvm.compilation_cache import shared_compilation_cache
from holigrasp.parallel import parallel_map
from holigrasp.params import load_params

from timing import conditions, interleaved, per_round, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
RUNS = 3  # timed runs of each contender in all, shared among the rounds of run.py (timing.per_round)
sys.path.insert(0, str(ROOT / "stages"))

from uci_clustering import clustering_jobs, evaluate_job, run_order  # noqa: E402

JOBS = 4
PEER, OURS = "each worker compiles alone (peer)", "shared compilation cache (the stage)"


def run() -> dict:
    params = load_params(ROOT / "params.yaml").uci_clustering
    _, jobs = clustering_jobs(params)
    chosen = [jobs[i] for i in run_order(jobs) if jobs[i][0] == "wine"][:JOBS]
    rows: dict[str, list] = {}

    def contender(name: str, shared: bool):
        def call() -> None:
            with shared_compilation_cache() if shared else nullcontext():
                rows[name] = parallel_map(evaluate_job, chosen, 2, name, progress=False, chunksize=1)

        return call

    times = interleaved({PEER: contender(PEER, False), OURS: contender(OURS, True)}, repeats=per_round(RUNS), warmup=0)
    if rows[PEER] != rows[OURS]:
        raise AssertionError("the shared cache changed the clustering rows")
    return {
        "title": f"uci_clustering with a shared JAX compilation cache ({JOBS} Wine jobs, 2 workers)",
        "columns": ["what", f"seconds, median (min–max) of {per_round(RUNS)} cold runs", "peer / ours, run by run"],
        "rows": [[PEER, spread(times[PEER]), ""], [OURS, spread(times[OURS]), ratio(times[PEER], times[OURS])]],
        "notes": f"Identical rows from both. Each worker pins itself to one BLAS thread. {conditions()}.",
    }
