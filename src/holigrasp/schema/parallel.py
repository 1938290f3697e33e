"""The ``parallel`` section: where fan-outs run (no stage output depends on it)."""

from __future__ import annotations

from pydantic import Field

from holigrasp.schema.base import Section


class ParallelParams(Section):
    """Where the fan-outs of :func:`holigrasp.parallel.parallel_map` run (not a dependency of any stage).

    scheduler: ``None`` for local processes (each stage's ``workers``), ``"local"`` for a Dask
    ``LocalCluster`` of ``workers`` single-threaded processes, or a Dask scheduler address
    (``tcp://host:8786``). The outputs are the same whichever runs them.
    """

    scheduler: str | None = Field(default=None, pattern=r"^(local|(tcp|tls|ws|wss|inproc|ucx)://\S+)$")
