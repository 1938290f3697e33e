"""Parquet tables with explicit schemas and reproducible bytes.

Tables are written with pyarrow directly (no pandas index metadata), one row group, no
statistics that depend on the writer's clock, and user metadata stored as JSON under the key
``holigrasp``, so two runs from the same inputs give byte-identical files.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from holigrasp.io.atomic import atomic_path

METADATA_KEY = b"holigrasp"


def write_table(
    path: str | Path, rows: list[dict[str, Any]] | dict[str, Any], schema: pa.Schema, metadata: dict | None = None
) -> None:
    """Write ``rows`` (a list of row dicts, or a dict of columns) with ``schema`` to ``path`` atomically.

    ``metadata`` (JSON-serialisable) goes in the schema under the key ``holigrasp``.
    """
    if isinstance(rows, dict):
        table = pa.table({f.name: pa.array(rows[f.name], type=f.type) for f in schema}, schema=schema)
    else:
        table = pa.Table.from_pylist(rows, schema=schema)
    if metadata is not None:
        table = table.replace_schema_metadata({METADATA_KEY: json.dumps(metadata, sort_keys=True).encode()})
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd", row_group_size=max(table.num_rows, 1))


def read_metadata(path: str | Path) -> dict:
    """The ``holigrasp`` JSON metadata of a table written by :func:`write_table`."""
    meta = pq.read_schema(path).metadata or {}
    return json.loads(meta.get(METADATA_KEY, b"{}"))
