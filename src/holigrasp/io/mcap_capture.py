"""RGBD captures in MCAP files with ROS 2 message schemas.

Writing: one file per capture with colour (``rgb8``), depth (``16UC1`` millimetres or
``32FC1`` metres, registered to colour), ``CameraInfo``, the camera pose and the ground-truth
object mask and part ids, each on its own topic (:data:`CANONICAL_TOPICS`). Log and publish
times are the frame's log time (a recording's, when ingested) or else its stamp and the library string is fixed, so the bytes depend only on the
capture.

Reading, of these files and of recordings made elsewhere, is :mod:`holigrasp.io.recordings`;
this module holds what both share: the frame, the topic names and the error.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer

from holigrasp.camera import Intrinsics
from holigrasp.errors import InputError
from holigrasp.io import ros2
from holigrasp.io.atomic import atomic_path
from holigrasp.io.distortion import Distortion

LIBRARY = "holigrasp-capture/1"
OPTICAL_FRAME = "camera_color_optical_frame"
WORLD_FRAME = "world"


@dataclass(frozen=True)
class Topics:
    """Topic names of one recording; empty string = not present."""

    color: str = "/camera/color/image_raw"
    depth: str = "/camera/depth/image_raw"
    camera_info: str = "/camera/color/camera_info"
    pose: str = "/camera/pose"
    mask: str = "/ground_truth/mask"
    part_ids: str = "/ground_truth/part_ids"


CANONICAL_TOPICS = Topics()


@dataclass(frozen=True)
class RGBDFrame:
    """One registered RGBD frame.

    rgb : (H, W, 3) uint8. depth : (H, W) float32 metres, 0 = no measurement.
    camera_pose : (4, 4) optical frame → world, or None. mask : (H, W) bool or None.
    part_ids : (H, W) uint8 or None (0 = not the object).
    log_time_ns : when the recording logged the colour image (None: the stamp is the log time).
    distortion : the lens distortion removed from the recorded images (None: they had none).
    """

    rgb: np.ndarray
    depth: np.ndarray
    intrinsics: Intrinsics
    stamp_ns: int
    camera_pose: np.ndarray | None = None
    mask: np.ndarray | None = None
    part_ids: np.ndarray | None = None
    log_time_ns: int | None = None
    distortion: Distortion | None = None


class McapInputError(InputError, ValueError):
    """An MCAP recording cannot be used; the message names the file and, where known, the topic."""

    def __init__(self, path: str | Path, topic: str | None, problem: str) -> None:
        where = f"{path}" + (f" [topic {topic}]" if topic else "")
        super().__init__(f"{where}: {problem}")
        self.path, self.topic, self.problem = str(path), topic, problem


# --------------------------------------------------------------------------- writing


def _quaternion_xyzw(rotation: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(rotation).as_quat()


def write_capture(path: str | Path, frame: RGBDFrame, depth_encoding: str = "16UC1") -> None:
    """Write one frame (with pose, mask and part ids if present) to ``path`` atomically.

    ``32FC1`` writes no-measurement pixels as NaN (REP 118); ``16UC1`` as 0, its only choice.
    """
    if depth_encoding == "16UC1":
        depth = np.clip(np.rint(frame.depth * 1000.0), 0, 65535).astype("<u2")
    elif depth_encoding == "32FC1":
        depth = np.where(frame.depth > 0, frame.depth, np.nan).astype("<f4")
    else:
        raise ValueError(f"depth_encoding {depth_encoding!r} is not one of 16UC1, 32FC1")
    t = int(frame.stamp_ns)
    intr = frame.intrinsics
    messages = [
        (CANONICAL_TOPICS.camera_info, "sensor_msgs/msg/CameraInfo",
         ros2.camera_info_message(intr.K, intr.width, intr.height, t, OPTICAL_FRAME)),
        (CANONICAL_TOPICS.color, "sensor_msgs/msg/Image", ros2.image_message(frame.rgb, "rgb8", t, OPTICAL_FRAME)),
        (CANONICAL_TOPICS.depth, "sensor_msgs/msg/Image", ros2.image_message(depth, depth_encoding, t, OPTICAL_FRAME)),
    ]  # fmt: skip
    if frame.camera_pose is not None:
        pose = frame.camera_pose
        messages.append((CANONICAL_TOPICS.pose, "geometry_msgs/msg/PoseStamped",
                         ros2.pose_message(pose[:3, 3], _quaternion_xyzw(pose[:3, :3]), t, WORLD_FRAME)))  # fmt: skip
    if frame.mask is not None:
        mask = np.where(frame.mask, 255, 0).astype(np.uint8)
        messages.append(
            (CANONICAL_TOPICS.mask, "sensor_msgs/msg/Image", ros2.image_message(mask, "mono8", t, OPTICAL_FRAME))
        )
    if frame.part_ids is not None:
        messages.append((CANONICAL_TOPICS.part_ids, "sensor_msgs/msg/Image",
                         ros2.image_message(frame.part_ids, "mono8", t, OPTICAL_FRAME)))  # fmt: skip
    write_messages(path, messages, t if frame.log_time_ns is None else int(frame.log_time_ns))


def write_messages(path: str | Path, messages: list[tuple[str, str, dict]], stamp_ns: int) -> None:
    """Write ``(topic, schema name, message)`` triples, all at log time ``stamp_ns``, to an MCAP atomically."""
    with atomic_path(path) as tmp, open(tmp, "wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library=LIBRARY)
        schema_ids: dict[str, int] = {}
        channels: dict[str, int] = {}
        for sequence, (topic, schema_name, message) in enumerate(messages):
            if schema_name not in schema_ids:
                schema_ids[schema_name] = writer.register_schema(
                    name=schema_name, encoding="ros2msg", data=ros2.SCHEMAS[schema_name].encode()
                )
            if topic not in channels:
                channels[topic] = writer.register_channel(topic=topic, message_encoding="cdr",
                                                          schema_id=schema_ids[schema_name])  # fmt: skip
            writer.add_message(
                channel_id=channels[topic],
                log_time=stamp_ns,
                publish_time=stamp_ns,
                sequence=sequence,
                data=ros2.encoder(schema_name)(message),
            )
        writer.finish()
