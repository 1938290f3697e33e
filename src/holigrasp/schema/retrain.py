"""The ``retrain`` section: the Prefect flow's inbox and schedule."""

from __future__ import annotations

from pydantic import Field

from holigrasp.schema.base import Section


class RetrainParams(Section):
    """The Prefect ``retrain`` flow (``pipelines/retrain.py``): the inbox it takes new data from, its schedule.

    inbox: folder new recordings (``*.mcap``, named in an inbox ``labels.yaml``) and demonstration
    files (``*.parquet`` / ``*.csv``) are dropped into; quarantine: where rejected ones go, each with
    a ``<name>.reason.txt``; settle_s: a file is taken only when unchanged for this long (a copy in
    progress is left for the next run); history: the record of successful runs (JSON); cron: the
    deployment's schedule (default nightly at 02:00); timezone: the schedule's.
    """

    inbox: str = Field(min_length=1)
    quarantine: str = Field(min_length=1)
    settle_s: float = Field(ge=0.0, le=3600.0)
    history: str = Field(min_length=1)
    cron: str = Field(pattern=r"^\S+( \S+){4}$")
    timezone: str = Field(min_length=1)
