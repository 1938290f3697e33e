"""One JAX compilation cache for the worker processes of a call, so that each problem shape compiles once.

JAX compiles CGPLVM's Newton step (``transform``) once per problem shape (output dimension,
inducing points, latent dimension) and keeps the result in the process. The ``uci_clustering``
stage's two worker processes meet the same shapes, so each would compile all of them. While the
bound was JAX code too (compiled per number of training rows as well) that was 54 s of tracing,
lowering and XLA compilation per process on the default parameters (``jax.monitoring``'s
durations), a fifth of the stage's CPU time; the bound is numba code now
(:mod:`holigrasp.gplvm.bound`), so less is left to share. JAX's persistent cache
(``jax_compilation_cache_dir``) lets a process load what another compiled; the trace and lowering
still run.
The cache lives in a fresh temporary directory for the duration of the ``with`` block and is
removed after it, so every run starts cold (the stage's time is a cold run's) and nothing
outlives the stage. A loaded
executable is the one the other process compiled: the results are bit for bit those without the
cache (checked on a split of each dataset and experiment).

Spawned workers read the environment when they import JAX, which is after this sets it; the
calling process is left as it was (its configuration was read at its own import).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager

# JAX's own defaults skip compilations under 1 s and small entries; ours take 0.1-0.5 s each
_SETTINGS = {"JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS": "0", "JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES": "0"}


@contextmanager
def shared_compilation_cache() -> Iterator[str]:
    """Within the block, processes started from this one share a JAX compilation cache (the directory yielded)."""
    saved = {name: os.environ.get(name) for name in (*_SETTINGS, "JAX_COMPILATION_CACHE_DIR")}
    with tempfile.TemporaryDirectory(prefix="holigrasp-jax-cache-") as directory:
        os.environ.update({**_SETTINGS, "JAX_COMPILATION_CACHE_DIR": directory})
        try:
            yield directory
        finally:
            for name, value in saved.items():
                if value is None:
                    os.environ.pop(name, None)
                else:
                    os.environ[name] = value
