"""Helpers shared by the stage commands: logging setup and a uniform error exit."""

from __future__ import annotations

import json
import logging
import sys
from collections.abc import Callable
from pathlib import Path

# Errors that mean "the input or the parameters are wrong": reported in one line, exit 2.
from holigrasp.catalogue.catalogue import CatalogueError
from holigrasp.io.atomic import atomic_path
from holigrasp.io.ingest import IngestError
from holigrasp.io.mcap_capture import McapInputError
from holigrasp.parallel import configure
from holigrasp.params import Params, ParamsError, load_params


class StageError(RuntimeError):
    """A stage cannot produce its outputs from these inputs (the message says why)."""


INPUT_ERRORS = (ParamsError, CatalogueError, McapInputError, IngestError, StageError)


def run_stage(name: str, main: Callable[[], None]) -> None:
    """Run a stage's ``main``; an input error prints ``<stage>: error: ...`` and exits 2."""
    logging.basicConfig(level=logging.INFO, format=f"{name}: %(message)s")
    try:
        main()
    except INPUT_ERRORS as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        sys.exit(2)


def stage_params(path: Path) -> Params:
    """``params.yaml`` validated, with its ``parallel`` section made the executor of the stage's fan-outs."""
    params = load_params(path)
    configure(params.parallel)
    return params


def write_json(path: Path, data: dict) -> None:
    """Write a metrics / summary JSON file atomically, keys sorted (reproducible bytes)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
