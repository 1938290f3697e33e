"""DVC stage ``render``: the raw dataset, simulated (``source: sim``) or ingested (``source: mcap``).

Writes ``objects.parquet``, ``captures.parquet``, one MCAP file per capture and a metrics
JSON. All outputs are built under temporary names and swapped in as one unit at the end
(:func:`holigrasp.io.outputs.replaced_together`), so a failure at any point, the swap included,
leaves the previous outputs complete and consistent.
"""

from __future__ import annotations

import argparse
import logging
import os
from pathlib import Path

import numpy as np

from _common import run_stage, stage_params, write_json
from holigrasp.affordances import AFFORDANCES, column_name
from holigrasp.catalogue.catalogue import load_catalogue
from holigrasp.io import schemas
from holigrasp.io.ingest import ingest_recordings
from holigrasp.io.outputs import replaced_together
from holigrasp.io.tables import write_table
from holigrasp.schema.render import RenderParams
from holigrasp.sim.dataset import render_dataset

log = logging.getLogger(__name__)


def summary(objects: list[dict], captures: list[dict], source: str) -> dict:
    """Headline figures for ``dvc metrics show``."""
    by_object = {o["object_id"]: o for o in objects}
    positives = {a: sum(bool(by_object[c["object_id"]][column_name(a)]) for c in captures) for a in AFFORDANCES}
    fractions = [c["object_depth_fraction"] for c in captures if c["object_depth_fraction"] is not None]
    return {
        "source": source,
        "captures": len(captures),
        "objects": len(objects),
        "categories": len({o["category"] for o in objects}),
        "positives": positives,
        "mean_object_depth_fraction": round(float(np.mean(fractions)), 6) if fractions else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"), help="parameters file (section render)")
    parser.add_argument("--catalogue", type=Path, required=True, help="object catalogue YAML")
    parser.add_argument("--objects", type=Path, required=True, help="output: objects.parquet")
    parser.add_argument("--captures", type=Path, required=True, help="output: captures.parquet")
    parser.add_argument("--mcap-dir", type=Path, required=True, help="output: directory of capture MCAP files")
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args()

    params = stage_params(args.params, render=RenderParams).render
    catalogue = load_catalogue(args.catalogue)
    prefix = os.path.relpath(args.mcap_dir, args.captures.parent)
    files = [args.objects, args.captures, args.metrics]
    with replaced_together("render", files, [args.mcap_dir]) as tmp:
        if params.source == "sim":
            objects, captures = render_dataset(catalogue, params, tmp[args.mcap_dir], prefix,
                                               progress=not args.no_progress)  # fmt: skip
            metrics = summary(objects, captures, params.source)
        else:
            objects, captures, report = ingest_recordings(params.mcap, catalogue, tmp[args.mcap_dir], prefix,
                                                          params.depth_encoding)  # fmt: skip
            metrics = summary(objects, captures, params.source) | {"ingest": report.metrics()}
        write_table(tmp[args.objects], objects, schemas.OBJECTS, schemas.METADATA)
        write_table(tmp[args.captures], captures, schemas.CAPTURES, schemas.METADATA)
        write_json(tmp[args.metrics], metrics)
    log.info("%d captures of %d objects -> %s", len(captures), len(objects), args.captures)


if __name__ == "__main__":
    run_stage("render", main)
