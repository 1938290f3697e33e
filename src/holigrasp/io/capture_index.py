"""Rows of the raw-data tables, shared by simulated rendering and recording ingest."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from holigrasp.affordances import AFFORDANCES, column_name
from holigrasp.catalogue.catalogue import Instance
from holigrasp.io.mcap_capture import CANONICAL_TOPICS, RGBDFrame, Topics
from holigrasp.io.recordings import read_frames
from holigrasp.io.schemas import CAPTURES


def object_row(object_id: str, category: str, affordances: frozenset[str], instance: Instance | None = None) -> dict:
    """A row of ``objects.parquet``; geometry columns are null for objects known only by label."""
    row: dict = {"object_id": object_id, "category": category, "instance": None, "template": "", "shape_json": "{}",
                 "parts": [], "size_x_m": None, "size_y_m": None, "size_z_m": None, "volume_m3": None}  # fmt: skip
    if instance is not None:
        meshes = instance.meshes()
        lo = np.min([m.bounds[0] for m in meshes.values()], axis=0)
        hi = np.max([m.bounds[1] for m in meshes.values()], axis=0)
        row.update(
            instance=instance.index,
            template=instance.template,
            shape_json=instance.shape_json(),
            parts=[
                {
                    "part_id": p.part_id,
                    "name": p.name,
                    "material": p.material,
                    "r": p.colour[0],
                    "g": p.colour[1],
                    "b": p.colour[2],
                }
                for p in instance.parts
            ],  # fmt: skip
            size_x_m=float(hi[0] - lo[0]),
            size_y_m=float(hi[1] - lo[1]),
            size_z_m=float(hi[2] - lo[2]),
            volume_m3=float(sum(abs(m.volume) for m in meshes.values())),
        )
    row.update({column_name(a): a in affordances for a in AFFORDANCES})
    return row


def capture_row(
    capture_id: str,
    object_id: str,
    category: str,
    frame: RGBDFrame,
    mcap_path: str,
    depth_encoding: str,
    source: str,
    recording: str = "",
    scene: dict | None = None,
) -> dict:
    """A row of ``captures.parquet`` for a frame stored at ``mcap_path`` in the canonical topics."""
    intr = frame.intrinsics
    row: dict = dict.fromkeys(CAPTURES.names)  # scene columns stay null unless given
    if frame.camera_pose is not None:
        quat = Rotation.from_matrix(frame.camera_pose[:3, :3]).as_quat()
        row.update({f"camera_{k}": float(v) for k, v in zip(("x", "y", "z"), frame.camera_pose[:3, 3], strict=True)})
        row.update({f"camera_q{k}": float(v) for k, v in zip("xyzw", quat, strict=True)})
    row.update(scene or {})
    mask_pixels = None if frame.mask is None else int(frame.mask.sum())
    depth_fraction = None if not mask_pixels else float((frame.depth[frame.mask] > 0).mean())
    row.update(
        capture_id=capture_id,
        object_id=object_id,
        category=category,
        source=source,
        recording=recording,
        stamp_ns=int(frame.stamp_ns),
        width=intr.width,
        height=intr.height,
        fx=intr.fx,
        fy=intr.fy,
        cx=intr.cx,
        cy=intr.cy,
        depth_encoding=depth_encoding,
        mcap_path=mcap_path,
        color_topic=CANONICAL_TOPICS.color,
        depth_topic=CANONICAL_TOPICS.depth,
        camera_info_topic=CANONICAL_TOPICS.camera_info,
        pose_topic=CANONICAL_TOPICS.pose if frame.camera_pose is not None else "",
        mask_topic=CANONICAL_TOPICS.mask if frame.mask is not None else "",
        part_ids_topic=CANONICAL_TOPICS.part_ids if frame.part_ids is not None else "",
        mask_pixels=mask_pixels,
        object_depth_fraction=depth_fraction,
    )
    return row


def read_capture(captures_path: str | Path, row: Mapping) -> RGBDFrame:
    """The frame of one ``captures.parquet`` row (a mapping or a pandas row), with its own topics."""
    topics = Topics(row["color_topic"], row["depth_topic"], row["camera_info_topic"], row["pose_topic"],
                    row["mask_topic"], row["part_ids_topic"])  # fmt: skip
    return read_frames(Path(captures_path).parent / row["mcap_path"], topics)[0]
