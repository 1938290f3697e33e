"""Ingest RGBD recordings made elsewhere (RealSense, Azure Kinect, Orbbec, any rosbag2 in MCAP).

Every recording of ``render.mcap.directory`` — a ``*.mcap`` file, a ``*.mcap.zstd`` or a rosbag2
bag directory (:mod:`holigrasp.io.recordings`) — is read with its driver's topics; each
synchronised frame becomes one capture, re-written in the canonical topics and encodings (lens
distortion removed, the recording's log times kept) so that later stages read simulated and real
captures alike. A labels YAML names the object in each recording, and optionally its driver::

    kitchen_mug.mcap: {category: mug, object_id: my_blue_mug}
    cereal_take2: {category: cereal_box, preset: realsense}   # a bag directory; object_id = the name

The object's affordance labels come from its catalogue category. Frames stream from the
recordings to the capture files one at a time (memory holds a few frames); the stage writes into
temporary outputs that replace the previous ones only once every recording has been read, so a bad
recording fails the stage with a message naming the file and topic, and leaves the previous
outputs as they were. What is skipped in the directory (with the reason) and labels that match no
recording are logged and counted in the stage's metrics.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from holigrasp.catalogue.catalogue import Catalogue
from holigrasp.errors import InputError
from holigrasp.io.capture_index import capture_row, object_row
from holigrasp.io.mcap_capture import McapInputError, RGBDFrame, Topics, write_capture
from holigrasp.io.recordings import Recording, find_recordings, iter_frames
from holigrasp.schema.render import McapSourceParams

log = logging.getLogger(__name__)

# The colour image, the depth image registered to it and the colour CameraInfo of each driver's default launch.
PRESETS: dict[str, Topics] = {
    # any driver publishing under /camera/ (our own captures; Orbbec's and many others' defaults)
    "generic": Topics("/camera/color/image_raw", "/camera/depth/image_raw", "/camera/color/camera_info", "", "", ""),
    # realsense-ros 4.x, rs_launch.py with align_depth.enable:=true (namespace and name both "camera")
    "realsense": Topics(
        "/camera/camera/color/image_raw",
        "/camera/camera/aligned_depth_to_color/image_raw",
        "/camera/camera/color/camera_info",
        "",
        "",
        "",
    ),  # fmt: skip
    # Azure_Kinect_ROS_Driver (and Orbbec Femto through its K4A wrapper): bgra8 colour, depth in colour geometry
    "azure_kinect": Topics("/rgb/image_raw", "/depth_to_rgb/image_raw", "/rgb/camera_info", "", "", ""),
    # OrbbecSDK_ROS2 with depth_registration:=true: depth is registered to colour on the depth topic
    "orbbec": Topics("/camera/color/image_raw", "/camera/depth/image_raw", "/camera/color/camera_info", "", "", ""),
}
LABEL_KEYS = {"category", "object_id", "preset"}


class IngestError(InputError, ValueError):
    """The recordings directory or its labels cannot be used."""


def load_labels(path: Path, catalogue: Catalogue) -> dict[str, dict[str, str]]:
    """Recording name → {category, object_id[, preset]}, validated against the catalogue and the presets."""
    if not path.is_file():
        raise IngestError(f"{path}: labels file not found (render.mcap.labels)")
    raw = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    if not isinstance(raw, dict):
        raise IngestError(f"{path}: expected a mapping of recording name to {{category: ...}}")
    labels = {}
    for name, entry in raw.items():
        if not isinstance(entry, dict) or "category" not in entry:
            raise IngestError(f"{path}: entry {name!r} must be a mapping with a 'category'")
        if entry["category"] not in catalogue.categories:
            raise IngestError(f"{path}: entry {name!r} names unknown category {entry['category']!r}")
        extra = set(entry) - LABEL_KEYS
        if extra:
            raise IngestError(
                f"{path}: entry {name!r} has unknown keys {sorted(extra)} (allowed: {sorted(LABEL_KEYS)})"
            )
        if entry.get("preset") not in (None, "", *PRESETS):  # "" or none: the params' topics
            raise IngestError(f"{path}: entry {name!r} names unknown preset {entry['preset']!r} "
                              f"(one of {sorted(PRESETS)})")  # fmt: skip
        stem = recording_stem(str(name))
        labels[str(name)] = {"category": str(entry["category"]), "object_id": str(entry.get("object_id", stem))}
        if entry.get("preset"):
            labels[str(name)]["preset"] = str(entry["preset"])
    return labels


def recording_stem(name: str) -> str:
    """What a recording's capture ids start with: its name without ``.mcap`` / ``.mcap.zstd``."""
    return name.removesuffix(".zstd").removesuffix(".mcap")


def topics_for(params: McapSourceParams, preset: str = "") -> Topics:
    """The topics of a recording: a label's own preset as it is, else ``params.preset`` with the set topics over it."""
    if preset:
        base = PRESETS[preset]
        return Topics(base.color, base.depth, base.camera_info, params.pose_topic, params.mask_topic, "")
    base = PRESETS[params.preset]
    return Topics(params.color_topic or base.color, params.depth_topic or base.depth,
                  params.camera_info_topic or base.camera_info, params.pose_topic, params.mask_topic, "")  # fmt: skip


@dataclass
class IngestReport:
    """What an ingest read: frames per recording, what it skipped and why, labels without a recording."""

    frames: dict[str, int] = field(default_factory=dict)
    undistorted: dict[str, int] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    unmatched_labels: list[str] = field(default_factory=list)

    def metrics(self) -> dict:
        return {"recordings": len(self.frames), "frames": dict(self.frames), "undistorted_frames": sum(
            self.undistorted.values()), "skipped": dict(self.skipped), "unmatched_labels": list(self.unmatched_labels)}  # fmt: skip


def each_frame(params: McapSourceParams, catalogue: Catalogue,
               take: Callable[[Recording, dict[str, str], int, RGBDFrame], None]) -> IngestReport:  # fmt: skip
    """Read every frame of every recording and hand it to ``take(recording, label, k, frame)``; what was read."""
    directory = Path(params.directory)
    if not directory.is_dir():
        raise IngestError(f"{directory}: recordings directory not found (render.mcap.directory)")
    recordings, skipped = find_recordings(directory)
    if not recordings:
        raise IngestError(f"{directory}: no recordings (*.mcap, *.mcap.zstd or rosbag2 bag directories) found "
                          "(render.mcap.directory)")  # fmt: skip
    stems: dict[str, str] = {}
    for recording in recordings:  # the capture ids are <stem>_f<k>
        stem = recording_stem(recording.name)
        if stem in stems:
            raise IngestError(f"{directory}: recordings {stems[stem]!r} and {recording.name!r} would both give "
                              f"captures {stem}_f0000, ...; rename one")  # fmt: skip
        stems[stem] = recording.name
    labels = load_labels(Path(params.labels), catalogue)
    for recording in recordings:
        if recording.name not in labels:
            raise McapInputError(recording.path, None, f"recording has no entry in the labels file {params.labels}")
    report = IngestReport(skipped=skipped, unmatched_labels=sorted(set(labels) - {r.name for r in recordings}))
    for name, reason in skipped.items():
        log.warning("%s: skipped: %s", directory / name, reason)
    if report.unmatched_labels:
        log.warning("%s: labels without a recording in %s: %s", params.labels, directory, report.unmatched_labels)
    for recording in recordings:
        label = labels[recording.name]
        topics = topics_for(params, label.get("preset", ""))
        count = undistorted = 0
        for frame in iter_frames(recording, topics, params.max_sync_ns, params.frame_stride):
            take(recording, label, count, frame)
            count += 1
            undistorted += frame.distortion is not None
        report.frames[recording.name] = count
        report.undistorted[recording.name] = undistorted
    return report


def check_recordings(params: McapSourceParams, catalogue: Catalogue) -> IngestReport:
    """Read and check every frame of every recording, writing nothing (the retrain flow's intake)."""
    return each_frame(params, catalogue, lambda *_: None)


def ingest_recordings(
    params: McapSourceParams, catalogue: Catalogue, mcap_dir: Path, mcap_prefix: str, depth_encoding: str
) -> tuple[list[dict], list[dict], IngestReport]:
    """Convert all recordings into canonical captures in ``mcap_dir``; object rows, capture rows, the report.

    ``mcap_prefix`` is the directory the capture table records the files under (relative to it).
    """
    objects: dict[str, dict] = {}
    captures: list[dict] = []

    def take(recording: Recording, label: dict[str, str], k: int, frame: RGBDFrame) -> None:
        category, object_id = label["category"], label["object_id"]
        affordances = frozenset(catalogue.categories[category].affordances)
        objects.setdefault(object_id, object_row(object_id, category, affordances))
        capture_id = f"{recording_stem(recording.name)}_f{k:04d}"
        write_capture(mcap_dir / f"{capture_id}.mcap", frame, depth_encoding)
        captures.append(capture_row(capture_id, object_id, category, frame, f"{mcap_prefix}/{capture_id}.mcap",
                                    depth_encoding, source="mcap", recording=recording.name))  # fmt: skip

    report = each_frame(params, catalogue, take)
    return list(objects.values()), captures, report
