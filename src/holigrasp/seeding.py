"""Per-item random generators derived from one base seed.

Every random draw in holigrasp comes from ``rng_for(seed, stage, item, ...)``: the generator
depends only on the base seed and the names, never on the order in which items are processed
or on which other items are in the run, so a capture sampled alone equals the same capture
sampled within the full dataset.
"""

from __future__ import annotations

import hashlib

import numpy as np


def rng_for(seed: int, *names: str) -> np.random.Generator:
    """A generator for ``(seed, *names)``, stable across runs, platforms and Python versions."""
    digest = hashlib.sha256("/".join(names).encode("utf-8")).digest()
    words = [int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4)]
    return np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=words))
