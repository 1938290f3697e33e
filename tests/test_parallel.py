"""holigrasp.parallel: the same results, in the same order, from local processes and from a Dask LocalCluster."""

from __future__ import annotations

import hashlib
import os

import numpy as np
import pytest
import yaml

from holigrasp.parallel import parallel_map
from holigrasp.params import parse_params
from holigrasp.schema.base import ParamsError

from conftest import TEST_PARAMS, run_stage, segment_args


def seeded_draw(seed: int) -> list[float]:
    return np.random.default_rng(seed).normal(size=3).tolist()


@pytest.mark.unit
def worker_threads(_: int) -> list[tuple[str, int]]:
    """The BLAS / OpenMP pools a worker has once numpy, scipy and scikit-learn are loaded, with their threads."""
    import scipy.linalg  # noqa: F401
    import sklearn  # noqa: F401
    from threadpoolctl import threadpool_info

    return sorted((pool["internal_api"], pool["num_threads"]) for pool in threadpool_info())


def test_spawned_workers_run_one_thread_per_pool():
    """Two workers on two cores: each pool must have one thread, also those loaded after the worker started."""
    per_worker = parallel_map(worker_threads, range(4), 2, "threads", progress=False)
    assert all(pools and all(n == 1 for _, n in pools) for pools in per_worker), per_worker


def test_dask_local_cluster_gives_the_local_results_in_order():
    jobs = list(range(12))[::-1]
    expected = [seeded_draw(j) for j in jobs]
    assert parallel_map(seeded_draw, jobs, 2, "local", progress=False) == expected
    assert parallel_map(seeded_draw, jobs, 2, "one at a time", progress=False, chunksize=1) == expected
    environment = dict(os.environ)
    assert parallel_map(seeded_draw, jobs, 2, "dask", progress=False, scheduler="local") == expected
    assert dict(os.environ) == environment  # a LocalCluster sets OPENBLAS_NUM_THREADS=1 etc. in its caller's


@pytest.mark.unit
def test_scheduler_must_be_local_or_an_address():
    raw = yaml.safe_load(TEST_PARAMS.read_text())
    raw["parallel"] = {"scheduler": "my-cluster"}
    with pytest.raises(ParamsError, match="parallel.scheduler"):
        parse_params(raw)
    raw["parallel"] = {"scheduler": "tcp://10.0.0.5:8786"}
    assert parse_params(raw).parallel.scheduler == "tcp://10.0.0.5:8786"


@pytest.mark.integration
@pytest.mark.slow
def test_segment_stage_on_a_two_worker_local_cluster_writes_the_same_bytes(rendered, segmented, tmp_path):
    raw = yaml.safe_load(TEST_PARAMS.read_text())
    raw["parallel"] = {"scheduler": "local"}
    raw["segment"]["workers"] = 2
    params = tmp_path / "params.yaml"
    params.write_text(yaml.safe_dump(raw, sort_keys=False))
    run_stage("segment.py", *segment_args(params, rendered, tmp_path))

    def digest(folder):
        return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
                for p in sorted(folder.rglob("*.parquet"))}  # fmt: skip

    on_dask, local = digest(tmp_path), digest(segmented)
    assert len(on_dask) >= 5 and on_dask == local
