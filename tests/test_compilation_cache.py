"""holigrasp.gplvm.compilation_cache: spawned workers share one JAX compilation cache, removed after the block."""

from __future__ import annotations

import math
import os

import pytest

from holigrasp.gplvm.compilation_cache import shared_compilation_cache
from holigrasp.parallel import parallel_map


def compile_and_report(n: int) -> tuple[float, bool]:
    """In a worker: a jitted sum over an n-vector, and whether its executable came from the persistent cache."""
    import jax
    import jax.numpy as jnp

    loaded = []
    jax.monitoring.register_event_duration_secs_listener(
        lambda event, duration, **_: loaded.append(event) if event.endswith("cache_retrieval_time_sec") else None
    )
    value = float(jax.jit(lambda x: jnp.sum(jnp.sin(x) ** 2))(jnp.arange(n, dtype=jnp.float32)))
    return value, bool(loaded)


@pytest.mark.slow
def test_a_second_pool_loads_what_the_first_compiled_and_the_cache_goes_with_the_block():
    environment = dict(os.environ)
    with shared_compilation_cache() as directory:
        first = parallel_map(compile_and_report, [9], 2, "compile", progress=False)
        assert os.listdir(directory), "the workers wrote no compilation to the shared cache"
        second = parallel_map(compile_and_report, [9, 9], 2, "load", progress=False, chunksize=1)
    expected = sum(math.sin(i) ** 2 for i in range(9))
    assert [v for v, _ in first + second] == pytest.approx([expected] * 3, rel=1e-6)
    assert not first[0][1], "the cache held a compilation before the first worker made one"
    assert all(hit for _, hit in second), "a fresh worker compiled again what the first pool had compiled"
    assert not os.path.exists(directory)
    assert dict(os.environ) == environment
