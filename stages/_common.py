"""Helpers shared by the stage commands: logging setup and a uniform error exit."""

from __future__ import annotations

import json
import logging
import sys
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace

from holigrasp.errors import InputError
from holigrasp.io.atomic import atomic_path
from holigrasp.parallel import configure
from holigrasp.schema.base import Section, load_sections
from holigrasp.schema.parallel import ParallelParams


class StageError(InputError, RuntimeError):
    """A stage cannot produce its outputs from these inputs (the message says why)."""


def run_stage(name: str, main: Callable[[], None]) -> None:
    """Run a stage's ``main``; an input error prints ``<stage>: error: ...`` and exits 2."""
    logging.basicConfig(level=logging.INFO, format=f"{name}: %(message)s")
    try:
        main()
    except InputError as exc:  # the input or the parameters are wrong
        print(f"{name}: error: {exc}", file=sys.stderr)
        sys.exit(2)


def stage_params(path: Path, **sections: type[Section]) -> SimpleNamespace:
    """The stage's own sections of ``params.yaml`` validated (``stage_params(p, render=RenderParams).render``).

    The ``parallel`` section is read too and made the executor of the stage's fan-outs; no other
    section is looked at, so a stage depends on its own schema modules only.
    """
    params = load_sections(path, parallel=ParallelParams, **sections)
    configure(params.parallel)
    return params


def write_json(path: Path, data: dict) -> None:
    """Write a metrics / summary JSON file atomically, keys sorted (reproducible bytes)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
