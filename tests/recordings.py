"""Writing MCAP recordings the way other tools do, for ingest tests (any topics, encodings)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from mcap.writer import Writer

from holigrasp.camera import Intrinsics
from holigrasp.io import ros2


def write_recording(
    path: Path,
    frames: list[tuple[int, np.ndarray | None, np.ndarray | None]],
    intrinsics: Intrinsics | None,
    color_encoding: str = "rgb8",
    depth_encoding: str = "16UC1",
    color_topic: str = "/camera/color/image_raw",
    depth_topic: str = "/camera/depth/image_raw",
    info_topic: str = "/camera/color/camera_info",
) -> None:
    """Write (stamp_ns, colour, depth-in-metres) frames; None leaves that message out.

    Colour is given as RGB and stored in ``color_encoding`` (``bgr8`` swaps channels); depth
    is stored as millimetres for ``16UC1`` and metres for ``32FC1``; an unknown encoding
    is written as raw bytes of the RGB array so readers must reject it.
    """
    with open(path, "wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="test-recorder")
        ids = {}
        for name in ("sensor_msgs/msg/Image", "sensor_msgs/msg/CameraInfo"):
            ids[name] = writer.register_schema(name=name, encoding="ros2msg", data=ros2.SCHEMAS[name].encode())
        channels = {
            t: writer.register_channel(topic=t, message_encoding="cdr", schema_id=ids[s])
            for t, s in (
                (color_topic, "sensor_msgs/msg/Image"),
                (depth_topic, "sensor_msgs/msg/Image"),
                (info_topic, "sensor_msgs/msg/CameraInfo"),
            )  # fmt: skip
        }
        encode_image = ros2.encoder("sensor_msgs/msg/Image")
        for stamp, rgb, depth in frames:
            if intrinsics is not None:
                info = ros2.camera_info_message(intrinsics.K, intrinsics.width, intrinsics.height, stamp, "cam")
                writer.add_message(channels[info_topic], stamp, ros2.encoder("sensor_msgs/msg/CameraInfo")(info), stamp)
            if rgb is not None:
                if color_encoding in ("rgb8", "bgr8"):
                    data = rgb[..., ::-1] if color_encoding == "bgr8" else rgb
                    msg = ros2.image_message(data, color_encoding, stamp, "cam")
                else:
                    msg = ros2.image_message(rgb, "rgb8", stamp, "cam") | {"encoding": color_encoding}
                writer.add_message(channels[color_topic], stamp, encode_image(msg), stamp)
            if depth is not None:
                stored = (
                    np.rint(depth * 1000).astype(np.uint16) if depth_encoding == "16UC1" else depth.astype(np.float32)
                )
                msg = ros2.image_message(stored, depth_encoding, stamp, "cam")
                writer.add_message(channels[depth_topic], stamp, encode_image(msg), stamp)
        writer.finish()


def synthetic_frame(width: int = 32, height: int = 24, seed: int = 0) -> tuple[np.ndarray, np.ndarray, Intrinsics]:
    """A random colour image, a depth ramp in metres (mm-exact) and matching intrinsics."""
    rng = np.random.default_rng(seed)
    rgb = rng.integers(0, 256, (height, width, 3), dtype=np.uint8)
    depth = (np.round(np.linspace(0.5, 1.5, width * height).reshape(height, width) * 1000) / 1000).astype(np.float32)
    depth[0, :3] = 0.0  # a few missing measurements
    return rgb, depth, Intrinsics(width, height, 30.0, 30.0, width / 2 - 0.5, height / 2 - 1.0)


def recording(path: Path, truncate: bool = False) -> Path:
    """A two-frame recording of :func:`synthetic_frame` in the canonical topics, or its first half (truncated)."""
    rgb, depth, intrinsics = synthetic_frame()
    write_recording(path, [(0, rgb, depth), (10_000_000_000, rgb, depth)], intrinsics)
    if truncate:
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    return path
