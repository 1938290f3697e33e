"""RGBD captures in MCAP files with ROS 2 message schemas.

Writing: one file per capture with colour (``rgb8``), depth (``16UC1`` millimetres or
``32FC1`` metres, registered to colour), ``CameraInfo``, the camera pose and the ground-truth
object mask and part ids, each on its own topic (:data:`CANONICAL_TOPICS`). Log and publish
times are simulation times and the library string is fixed, so the bytes depend only on the
capture.

Reading: :func:`read_frames` reads files written here or recorded elsewhere, with configurable
topics, colour in ``rgb8``/``bgr8``, depth in ``16UC1``/``mono16``/``32FC1``, pairs colour and
depth by header stamp and validates everything; any problem raises :class:`McapInputError`
naming the file and the topic.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from mcap_ros2.decoder import DecoderFactory

from holigrasp.camera import Intrinsics
from holigrasp.errors import InputError
from holigrasp.io import ros2
from holigrasp.io.atomic import atomic_path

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
    """

    rgb: np.ndarray
    depth: np.ndarray
    intrinsics: Intrinsics
    stamp_ns: int
    camera_pose: np.ndarray | None = None
    mask: np.ndarray | None = None
    part_ids: np.ndarray | None = None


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
    """Write one frame (with pose, mask and part ids if present) to ``path`` atomically."""
    if depth_encoding == "16UC1":
        depth = np.clip(np.rint(frame.depth * 1000.0), 0, 65535).astype("<u2")
    elif depth_encoding == "32FC1":
        depth = frame.depth.astype("<f4")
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
    write_messages(path, messages, t)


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


# --------------------------------------------------------------------------- reading


def _stamp(msg: object) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def _image_array(path: Path, topic: str, msg: object, allowed: tuple[str, ...]) -> np.ndarray:
    encoding = str(msg.encoding)
    if encoding not in allowed:
        raise McapInputError(path, topic, f"unsupported image encoding {encoding!r}; expected one of {list(allowed)}")
    nbytes, dtype, channels = ros2.ENCODINGS[encoding]
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    data = bytes(msg.data)
    if height == 0 or width == 0:
        raise McapInputError(path, topic, f"empty image ({width}x{height})")
    if step < width * nbytes or len(data) != height * step:
        raise McapInputError(
            path, topic, f"image data of {len(data)} bytes does not fit {width}x{height} {encoding} with step {step}"
        )
    rows = np.frombuffer(data, dtype=np.uint8).reshape(height, step)[:, : width * nbytes]
    array = np.ascontiguousarray(rows).view(dtype.newbyteorder(">") if msg.is_bigendian else dtype)
    array = array.astype(dtype.newbyteorder("="))
    return array.reshape(height, width, channels) if channels > 1 else array.reshape(height, width)


def _colour(path: Path, topic: str, msg: object) -> np.ndarray:
    rgb = _image_array(path, topic, msg, ("rgb8", "bgr8"))
    return rgb[..., ::-1].copy() if msg.encoding == "bgr8" else rgb


def _depth_metres(path: Path, topic: str, msg: object) -> np.ndarray:
    depth = _image_array(path, topic, msg, ("16UC1", "mono16", "32FC1"))
    if msg.encoding == "32FC1":
        return np.where(np.isfinite(depth) & (depth > 0), depth, 0.0).astype(np.float32)
    return (depth.astype(np.float32) / 1000.0).astype(np.float32)


def _intrinsics(path: Path, topic: str, msg: object) -> Intrinsics:
    k = np.asarray(msg.k, dtype=float)
    if k.shape != (9,) or k[0] <= 0 or k[4] <= 0:
        raise McapInputError(path, topic, f"CameraInfo has no valid camera matrix k = {k.tolist()}")
    return Intrinsics(int(msg.width), int(msg.height), float(k[0]), float(k[4]), float(k[2]), float(k[5]))


def _pose(msg: object) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    o, q = msg.pose.position, msg.pose.orientation
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
    pose[:3, 3] = [o.x, o.y, o.z]
    return pose


def _read_messages(path: Path, wanted: list[str]) -> dict[str, list[object]]:
    """All decoded messages of the ``wanted`` topics, by topic, in file order."""
    if not path.is_file():
        raise McapInputError(path, None, "no such file")
    by_topic: dict[str, list[object]] = {t: [] for t in wanted}
    try:
        with open(path, "rb") as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            summary = reader.get_summary()
            if summary is None:
                raise McapInputError(path, None, "truncated or corrupt MCAP file: it has no summary section")
            present = {c.topic for c in summary.channels.values()}
            for topic in wanted:
                if topic not in present:
                    raise McapInputError(path, topic, f"topic not in the recording (it has {sorted(present)})")
            for _, channel, _, decoded in reader.iter_decoded_messages(topics=wanted, log_time_order=True):
                by_topic[channel.topic].append(decoded)
    except McapInputError:
        raise
    except Exception as exc:  # McapError, zstd/lz4 errors, struct errors, CDR errors: all mean a bad file
        raise McapInputError(path, None, f"truncated or corrupt MCAP file ({type(exc).__name__}: {exc})") from exc
    for topic, messages in by_topic.items():
        if not messages:
            raise McapInputError(path, topic, "topic has no messages")
    return by_topic


def read_frames(
    path: str | Path, topics: Topics = CANONICAL_TOPICS, max_sync_ns: int = 0, frame_stride: int = 1
) -> list[RGBDFrame]:
    """Every synchronised RGBD frame of an MCAP recording.

    Each colour image is paired with the depth image nearest in header stamp (at most
    ``max_sync_ns`` apart) and with the latest CameraInfo not after it (else the first one).
    Every ``frame_stride``-th pair is kept. Optional topics (pose, mask, part ids) that are
    empty strings are skipped; a named one must exist.

    Raises
    ------
    McapInputError
        Missing file, truncated or corrupt file, missing topic, unknown encoding, colour and
        depth of different sizes, no CameraInfo or one that does not match the images, or no
        colour/depth pair within ``max_sync_ns``.
    """
    path = Path(path)
    required = [topics.color, topics.depth, topics.camera_info]
    optional = [t for t in (topics.pose, topics.mask, topics.part_ids) if t]
    messages = _read_messages(path, required + optional)
    depth_stamps = np.array([_stamp(m) for m in messages[topics.depth]])
    info_stamps = np.array([_stamp(m) for m in messages[topics.camera_info]])

    def latest(stamps: np.ndarray, t: int) -> int:
        before = np.nonzero(stamps <= t)[0]
        return int(before[-1]) if len(before) else 0

    frames = []
    pairs = 0
    for colour_msg in messages[topics.color]:
        t = _stamp(colour_msg)
        j = int(np.argmin(np.abs(depth_stamps - t)))
        if abs(int(depth_stamps[j]) - t) > max_sync_ns:
            continue
        pairs += 1
        if (pairs - 1) % frame_stride:
            continue
        rgb = _colour(path, topics.color, colour_msg)
        depth = _depth_metres(path, topics.depth, messages[topics.depth][j])
        if rgb.shape[:2] != depth.shape:
            raise McapInputError(
                path,
                topics.depth,
                f"depth is {depth.shape[1]}x{depth.shape[0]} but colour is {rgb.shape[1]}x{rgb.shape[0]}",
            )
        intr = _intrinsics(path, topics.camera_info, messages[topics.camera_info][latest(info_stamps, t)])
        if (intr.height, intr.width) != depth.shape:
            raise McapInputError(
                path,
                topics.camera_info,
                f"CameraInfo is {intr.width}x{intr.height} but the images are {depth.shape[1]}x{depth.shape[0]}",
            )
        extras: dict[str, np.ndarray] = {}
        for key, topic in (("mask", topics.mask), ("part_ids", topics.part_ids)):
            if topic:
                image = _image_array(
                    path, topic, messages[topic][latest(np.array([_stamp(m) for m in messages[topic]]), t)], ("mono8",)
                )
                if image.shape != depth.shape:
                    raise McapInputError(
                        path,
                        topic,
                        f"image is {image.shape[1]}x{image.shape[0]}, depth is {depth.shape[1]}x{depth.shape[0]}",
                    )
                extras[key] = image > 0 if key == "mask" else image
        pose = None
        if topics.pose:
            pose_msgs = messages[topics.pose]
            pose = _pose(pose_msgs[latest(np.array([_stamp(m) for m in pose_msgs]), t)])
        frames.append(RGBDFrame(rgb, depth, intr, t, pose, extras.get("mask"), extras.get("part_ids")))
    if not frames:
        raise McapInputError(path, topics.depth, f"no colour image has a depth image within {max_sync_ns} ns")
    return frames
