"""The simulated dataset: every (instance, view) of the catalogue rendered to an MCAP file."""

from __future__ import annotations

from pathlib import Path

from holigrasp.catalogue.catalogue import Catalogue, Instance, sample_instances
from holigrasp.io.capture_index import capture_row, object_row
from holigrasp.io.mcap_capture import write_capture
from holigrasp.parallel import parallel_map
from holigrasp.schema.render import RenderParams
from holigrasp.sim.capture import simulate_capture


def _render_one(job: tuple[Instance, int, Catalogue, RenderParams, str, str]) -> dict:
    instance, view, catalogue, params, out_dir, prefix = job
    capture = simulate_capture(instance, view, catalogue, params)
    name = f"{capture.spec.capture_id}.mcap"
    write_capture(Path(out_dir) / name, capture.frame, params.depth_encoding)
    return capture_row(
        capture.spec.capture_id, instance.object_id, instance.category, capture.frame,
        mcap_path=f"{prefix}/{name}", depth_encoding=params.depth_encoding, source="sim",
        scene=capture.scene_columns(),
    )  # fmt: skip


def render_dataset(
    catalogue: Catalogue, params: RenderParams, mcap_dir: Path, mcap_prefix: str, progress: bool = True
) -> tuple[list[dict], list[dict]]:
    """Render every capture into ``mcap_dir``; return the object and capture rows.

    ``mcap_prefix`` is the directory the capture table records the files under (relative to it).

    Captures are rendered in ``params.workers`` processes. Rows come back in
    (category, instance, view) order whatever the number of workers, and each
    capture depends only on its own seed, so the output does not depend on parallelism.
    """
    instances = sample_instances(catalogue, params.seed, params.categories, params.instance_scale)
    objects = [object_row(i.object_id, i.category, i.affordances, i) for i in instances]
    jobs = [
        (i, v, catalogue, params, str(mcap_dir), mcap_prefix)
        for i in instances
        for v in range(params.views_per_instance)
    ]
    captures = parallel_map(_render_one, jobs, params.workers, "render", progress)
    return objects, captures
