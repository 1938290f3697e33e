"""Writing MCAP recordings the way other tools do, for ingest tests (any topics, encodings)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, IndexType, Writer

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
    log_times: list[int] | None = None,
    distortion: tuple[str, list[float]] = ("plumb_bob", [0.0] * 5),
    compression: CompressionType = CompressionType.ZSTD,
    summary: bool = True,
    depth_scale: float | None = None,
    chunk_index: bool = True,
    info_stamp: int | None = None,
) -> None:
    """Write (stamp_ns, colour, depth-in-metres) frames; None leaves that message out.

    Colour is given as RGB and stored in ``color_encoding`` (``bgr8``/``bgra8`` swap channels, the
    ``a`` encodings add an opaque alpha); depth is stored as millimetres for ``16UC1`` and metres
    for ``32FC1``, or multiplied by ``depth_scale`` if given (a wrong unit); an unknown encoding is
    written as raw bytes of the RGB array so readers must reject it. ``log_times`` replace the
    header stamps as log times; ``summary=False`` writes a valid file without a summary section,
    ``chunk_index=False`` one whose summary has no chunk indexes; ``info_stamp`` stamps every
    CameraInfo alike (a driver that leaves it 0).
    """
    plain = {} if summary else {"index_types": IndexType.NONE, "repeat_channels": False, "repeat_schemas": False,
                                "use_statistics": False, "use_summary_offsets": False}  # fmt: skip
    if not chunk_index:
        plain["index_types"] = IndexType.NONE
    with open(path, "wb") as stream:
        writer = Writer(stream, compression=compression, **plain)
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
        for k, (stamp, rgb, depth) in enumerate(frames):
            log_time = stamp if log_times is None else log_times[k]
            if intrinsics is not None:
                info = ros2.camera_info_message(intrinsics.K, intrinsics.width, intrinsics.height,
                                                stamp if info_stamp is None else info_stamp, "cam",
                                                distortion[0], distortion[1])  # fmt: skip
                writer.add_message(channels[info_topic], log_time, ros2.encoder("sensor_msgs/msg/CameraInfo")(info),
                                   log_time)  # fmt: skip
            if rgb is not None:
                if color_encoding in ("rgb8", "bgr8", "rgba8", "bgra8"):
                    data = rgb[..., ::-1] if color_encoding.startswith("bgr") else rgb
                    if color_encoding.endswith("a8"):
                        data = np.concatenate([data, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], axis=2)
                    msg = ros2.image_message(data, color_encoding, stamp, "cam")
                else:
                    msg = ros2.image_message(rgb, "rgb8", stamp, "cam") | {"encoding": color_encoding}
                writer.add_message(channels[color_topic], log_time, encode_image(msg), log_time)
            if depth is not None:
                scale = depth_scale or (1000.0 if depth_encoding == "16UC1" else 1.0)
                stored = np.rint(depth * scale).astype(np.uint16) if depth_encoding == "16UC1" else \
                    (depth * scale).astype(np.float32)  # fmt: skip
                msg = ros2.image_message(stored, depth_encoding, stamp, "cam")
                writer.add_message(channels[depth_topic], log_time, encode_image(msg), log_time)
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


def write_bag(directory: Path, frames: list[tuple[int, np.ndarray, np.ndarray]], intrinsics: Intrinsics,
              topics: tuple[str, str, str], color_encoding: str = "rgb8", compression: str = "") -> Path:  # fmt: skip
    """A rosbag2 bag directory written by rosbags (an independent writer and CDR serialiser), MCAP storage.

    ``topics`` are (colour, depth, camera info); depth in ``16UC1`` millimetres; ``compression``
    ``file`` or ``message`` is rosbag2's zstd compression of that mode (``file``: ``*.mcap.zstd``).
    """
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin
    from rosbags.rosbag2 import Writer as BagWriter
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    types = store.types
    image, info = types["sensor_msgs/msg/Image"], types["sensor_msgs/msg/CameraInfo"]

    def header(stamp: int):
        return types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](
            sec=stamp // 1_000_000_000, nanosec=stamp % 1_000_000_000), frame_id="camera_color_optical_frame")  # fmt: skip

    writer = BagWriter(directory, version=8, storage_plugin=StoragePlugin.MCAP)
    if compression:
        writer.set_compression(CompressionMode[compression.upper()], CompressionFormat.ZSTD)
    writer.open()
    colour_c, depth_c, info_c = (writer.add_connection(t, m.__msgtype__, typestore=store)
                                 for t, m in zip(topics, (image, image, info), strict=True))  # fmt: skip
    roi = types["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
    for stamp, rgb, depth in frames:
        camera = info(header=header(stamp), height=intrinsics.height, width=intrinsics.width,
                      distortion_model="plumb_bob", d=np.zeros(5), k=intrinsics.K.ravel(), r=np.eye(3).ravel(),
                      p=np.hstack([intrinsics.K, np.zeros((3, 1))]).ravel(), binning_x=0, binning_y=0, roi=roi)  # fmt: skip
        writer.write(info_c, stamp, store.serialize_cdr(camera, info.__msgtype__))
        pixels = rgb[..., ::-1] if color_encoding.startswith("bgr") else rgb
        if color_encoding.endswith("a8"):
            pixels = np.concatenate([pixels, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], axis=2)
        channels = pixels.shape[2]
        colour = image(header=header(stamp), height=rgb.shape[0], width=rgb.shape[1], encoding=color_encoding,
                       is_bigendian=0, step=rgb.shape[1] * channels, data=np.ascontiguousarray(pixels).ravel())  # fmt: skip
        writer.write(colour_c, stamp, store.serialize_cdr(colour, image.__msgtype__))
        millimetres = np.rint(depth * 1000).astype("<u2")
        dmsg = image(header=header(stamp), height=depth.shape[0], width=depth.shape[1], encoding="16UC1",
                     is_bigendian=0, step=depth.shape[1] * 2, data=millimetres.view(np.uint8).ravel())  # fmt: skip
        writer.write(depth_c, stamp, store.serialize_cdr(dmsg, image.__msgtype__))
    writer.close()
    return directory
