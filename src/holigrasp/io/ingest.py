"""Ingest RGBD recordings made elsewhere (a real Kinect, RealSense, a rosbag2 in MCAP).

Every ``*.mcap`` file of ``render.mcap.directory`` is read with the configured topics
(:func:`holigrasp.io.mcap_capture.read_frames`); each synchronised frame becomes one capture,
re-written in the canonical topics and encodings so later stages read simulated and real
captures alike. A labels YAML names the object in each recording::

    kitchen_mug.mcap: {category: mug, object_id: my_blue_mug}
    cereal_take2.mcap: {category: cereal_box}          # object_id defaults to the file stem

The object's affordance labels come from its catalogue category. Everything is read and
validated before anything is written, so a bad recording fails the stage with a message
naming the file and topic, and leaves the outputs of the previous run untouched.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from holigrasp.catalogue.catalogue import Catalogue
from holigrasp.errors import InputError
from holigrasp.io.capture_index import capture_row, object_row
from holigrasp.io.mcap_capture import McapInputError, RGBDFrame, Topics, read_frames, write_capture
from holigrasp.schema.render import McapSourceParams


class IngestError(InputError, ValueError):
    """The recordings directory or its labels cannot be used."""


def load_labels(path: Path, catalogue: Catalogue) -> dict[str, dict[str, str]]:
    """Recording file name → {category, object_id}, validated against the catalogue."""
    if not path.is_file():
        raise IngestError(f"{path}: labels file not found (render.mcap.labels)")
    raw = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    if not isinstance(raw, dict):
        raise IngestError(f"{path}: expected a mapping of recording file name to {{category: ...}}")
    labels = {}
    for name, entry in raw.items():
        if not isinstance(entry, dict) or "category" not in entry:
            raise IngestError(f"{path}: entry {name!r} must be a mapping with a 'category'")
        if entry["category"] not in catalogue.categories:
            raise IngestError(f"{path}: entry {name!r} names unknown category {entry['category']!r}")
        extra = set(entry) - {"category", "object_id"}
        if extra:
            raise IngestError(f"{path}: entry {name!r} has unknown keys {sorted(extra)}")
        labels[str(name)] = {
            "category": str(entry["category"]),
            "object_id": str(entry.get("object_id", Path(name).stem)),
        }
    return labels


def read_recordings(
    params: McapSourceParams, catalogue: Catalogue
) -> list[tuple[Path, dict[str, str], list[RGBDFrame]]]:
    """Read and validate every recording; nothing is written."""
    directory = Path(params.directory)
    files = sorted(directory.glob("*.mcap"))
    if not files:
        raise IngestError(f"{directory}: no *.mcap recordings found (render.mcap.directory)")
    labels = load_labels(Path(params.labels), catalogue)
    topics = Topics(
        color=params.color_topic,
        depth=params.depth_topic,
        camera_info=params.camera_info_topic,
        pose=params.pose_topic,
        mask=params.mask_topic,
        part_ids="",
    )
    out = []
    for path in files:
        if path.name not in labels:
            raise McapInputError(path, None, f"recording has no entry in the labels file {params.labels}")
        out.append((path, labels[path.name], read_frames(path, topics, params.max_sync_ns, params.frame_stride)))
    return out


def ingest_recordings(
    params: McapSourceParams, catalogue: Catalogue, mcap_dir: Path, mcap_prefix: str, depth_encoding: str
) -> tuple[list[dict], list[dict]]:
    """Convert all recordings into canonical captures in ``mcap_dir``; return object and capture rows.

    ``mcap_prefix`` is the directory the capture table records the files under (relative to it).
    """
    recordings = read_recordings(params, catalogue)
    objects: dict[str, dict] = {}
    captures = []
    for path, label, frames in recordings:
        category, object_id = label["category"], label["object_id"]
        affordances = frozenset(catalogue.categories[category].affordances)
        objects.setdefault(object_id, object_row(object_id, category, affordances))
        for k, frame in enumerate(frames):
            capture_id = f"{path.stem}_f{k:04d}"
            name = f"{capture_id}.mcap"
            write_capture(mcap_dir / name, frame, depth_encoding)
            captures.append(
                capture_row(
                    capture_id,
                    object_id,
                    category,
                    frame,
                    f"{mcap_prefix}/{name}",
                    depth_encoding,
                    source="mcap",
                    recording=path.name,
                )  # fmt: skip
            )
    return list(objects.values()), captures
