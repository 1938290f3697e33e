"""The ``report`` section."""

from __future__ import annotations

from pydantic import Field

from holigrasp.schema.base import Section


class ReportParams(Section):
    """The ``report`` stage."""

    contact_sheet_captures: int = Field(ge=1, le=64)
    painted_captures: int = Field(ge=1, le=32)
    seed: int = Field(ge=0)
    workers: int = Field(ge=1)
