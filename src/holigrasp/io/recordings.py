"""Reading RGBD recordings in MCAP with ROS 2 messages: the captures we write and recordings made elsewhere.

A recording (:class:`Recording`) is

* one ``.mcap`` file (ours, or a rosbag2 bag's MCAP storage file),
* one file-compressed ``.mcap.zstd`` (rosbag2's ``compression_mode: file``), or
* a rosbag2 bag directory: ``metadata.yaml`` and the ``relative_file_paths`` it lists, read in
  order as one recording (a split bag); with ``compression_mode: message`` every message is
  zstd-compressed on its own.

Reading makes two passes over the files so that memory holds a few frames, not the recording:

1. the index — topic, log time and header stamp of every message of the wanted topics, the stamp
   read from the first bytes of the CDR data without decoding the image;
2. the frames — each colour image is paired with a depth image (below); the messages a frame needs
   are decoded as they stream past, the frame is handed out as soon as it is complete, and a
   message is dropped once no later frame needs it.

A recording of at most :data:`READ_ONCE_BYTES` on disk is read once instead: the first pass keeps
the wanted messages' bytes, and the second takes them from memory. A capture of ours is one frame
of about 2 MB, and its second reading (decompressing the chunk and checking its CRC again) was
about a third of the time :func:`read_frames` took.

Pairing: colour and depth by header stamp, nearest within ``max_sync_ns``, when the stamps are
distinct on both topics; when they repeat (all zero, as a driver without a clock writes them) by
log time, if those are distinct; otherwise, or when a colour image is equally near two depth
images, the recording is refused as ambiguous. Frames come in time order. CameraInfo, pose, mask
and part ids are the latest message at or before the colour image, on the same clock where their
own times are distinct and on log time otherwise (else the earliest).

Checks, each a :class:`McapInputError` naming the file and the topic: a truncated or corrupt file
(the chunk CRCs are verified), a missing or empty topic, an unknown encoding, sizes that disagree,
a CameraInfo without a camera matrix, depth whose values contradict its encoding's unit (REP 118:
``16UC1`` millimetres, ``32FC1`` metres; a frame's median valid depth must lie within
:data:`PLAUSIBLE_DEPTH_M`), and lens distortion other than Brown–Conrady. Brown–Conrady distortion
(``plumb_bob``, ``rational_polynomial``) is removed (:mod:`holigrasp.io.distortion`) and the frame
keeps the model and coefficients it had. A valid MCAP without a summary section (optional in the
specification) is read by a linear scan.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
import zstandard
from mcap.reader import NonSeekingReader, SeekingReader
from mcap_ros2.decoder import DecoderFactory

from holigrasp.camera import Intrinsics
from holigrasp.io import ros2
from holigrasp.io.distortion import Distortion, remap, source_pixels
from holigrasp.io.mcap_capture import CANONICAL_TOPICS, McapInputError, RGBDFrame, Topics

PLAUSIBLE_DEPTH_M = (0.05, 20.0)  # a frame's median valid depth, metres: any RGBD sensor's working range
COLOUR_ENCODINGS = ("rgb8", "bgr8", "rgba8", "bgra8")
DEPTH_ENCODINGS = ("16UC1", "mono16", "32FC1")
BAG_METADATA = "metadata.yaml"
READ_ONCE_BYTES = 32 * 2**20  # a recording this small on disk is read once (module docstring)


@dataclass(frozen=True)
class Recording:
    """One recording: its name (the labels file's key) and the MCAP files it is made of, in order."""

    name: str
    files: tuple[Path, ...]
    file_compressed: bool = False  # every file is one zstd stream (.mcap.zstd)
    message_compressed: bool = False  # every message's data is zstd-compressed (rosbag2 message mode)

    @property
    def path(self) -> Path:
        """What errors name: the file, or the bag directory."""
        return self.files[0] if len(self.files) == 1 and self.name == self.files[0].name else self.files[0].parent


def bag_recording(directory: Path) -> Recording:
    """The rosbag2 bag in ``directory`` (its ``metadata.yaml``); raise if it cannot be read here."""
    meta_path = directory / BAG_METADATA
    try:
        info = (yaml.safe_load(meta_path.read_text(encoding="utf-8")) or {})["rosbag2_bagfile_information"]
        storage = str(info.get("storage_identifier", ""))
        names = [str(n) for n in info["relative_file_paths"]]
    except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise McapInputError(meta_path, None, f"not a rosbag2 metadata file ({type(exc).__name__}: {exc})") from None
    if storage != "mcap":
        raise McapInputError(meta_path, None, f"storage {storage!r} is not read; convert the bag to MCAP "
                                              "(ros2 bag convert, storage_id: mcap)")  # fmt: skip
    mode = str(info.get("compression_mode", "") or "").lower()
    compression = str(info.get("compression_format", "") or "").lower()
    if mode not in ("", "none") and compression != "zstd":
        raise McapInputError(meta_path, None, f"compression {compression!r} is not read (zstd is)")
    files = tuple(directory / n for n in names)
    missing = [f.name for f in files if not f.is_file()]
    if not files or missing:
        raise McapInputError(meta_path, None, f"the bag's files are missing: {missing or 'none listed'}")
    return Recording(directory.name, files, file_compressed=mode == "file", message_compressed=mode == "message")


def recording_of(path: str | Path) -> Recording:
    """A recording from a path: a bag directory, a ``.mcap.zstd`` or a ``.mcap`` file."""
    path = Path(path)
    if path.is_dir():
        return bag_recording(path)
    if not path.is_file():
        raise McapInputError(path, None, "no such file")
    return Recording(path.name, (path,), file_compressed=path.name.endswith(".zstd"))


def find_recordings(directory: Path) -> tuple[list[Recording], dict[str, str]]:
    """The recordings in ``directory`` and, by name, what is skipped there and why.

    ``*.mcap``, ``*.mcap.zstd`` and bag directories are recordings; a directory without
    ``metadata.yaml`` and any other ``*.zstd`` or ``*.db3`` file are named as skipped.
    """
    recordings, skipped = [], {}
    for entry in sorted(directory.iterdir()):
        if entry.name.startswith("."):
            continue
        if entry.is_dir():
            if (entry / BAG_METADATA).is_file():
                recordings.append(bag_recording(entry))
            else:
                skipped[entry.name] = f"a directory without {BAG_METADATA} (not a rosbag2 bag)"
        elif entry.name.endswith((".mcap", ".mcap.zstd")):
            recordings.append(recording_of(entry))
        elif entry.suffix in (".zstd", ".zst", ".db3", ".bag", ".lz4"):
            skipped[entry.name] = f"not an MCAP recording ({entry.suffix} is not read)"
    return recordings, skipped


# --------------------------------------------------------------------------- raw messages


@contextmanager
def _reader(path: Path, file_compressed: bool) -> Iterator[tuple[NonSeekingReader, set[str] | None]]:
    """A front-to-back reader that verifies chunk CRCs, and the file's topics if its summary lists them.

    Front to back, in file order, whatever the file has: mcap's indexed reader, asked for file
    order, reads every chunk before it yields a message, and its fallback for a file without chunk
    indexes skips the CRC checks; a linear scan holds one chunk at a time.
    """
    with open(path, "rb") as raw:
        if file_compressed:
            with zstandard.ZstdDecompressor().stream_reader(raw) as stream:
                yield NonSeekingReader(stream, validate_crcs=True), None
            return
        summary = SeekingReader(raw).get_summary()  # optional in the format: None without one
        raw.seek(0)
        yield (
            NonSeekingReader(raw, validate_crcs=True),
            (None if summary is None else {c.topic for c in summary.channels.values()}),
        )


def _messages(recording: Recording, wanted: list[str]) -> Iterator[tuple[int, str, object, bytes, int]]:
    """``(ordinal, topic, schema, CDR data, log time)`` of the wanted topics' messages in file order, every pass.

    Raises :class:`McapInputError` for a file that cannot be read to its end, naming the file.
    """
    ordinal = 0
    unpack = zstandard.ZstdDecompressor().decompress if recording.message_compressed else None
    for path in recording.files:
        try:
            with _reader(path, recording.file_compressed) as (reader, present):
                for topic in wanted if present is not None and len(recording.files) == 1 else ():
                    if topic not in present:
                        raise McapInputError(path, topic, f"topic not in the recording (it has {sorted(present)})")
                # file order: log-time order would make the linear scan sort the whole file in memory
                for schema, channel, message in reader.iter_messages(topics=wanted, log_time_order=False):
                    data = unpack(message.data) if unpack else message.data
                    yield ordinal, channel.topic, schema, data, int(message.log_time)
                    ordinal += 1
        except McapInputError:
            raise
        except Exception as exc:  # McapError, CRCValidationError, zstd, struct: all mean a bad file
            raise McapInputError(path, None, f"truncated or corrupt MCAP file ({type(exc).__name__}: {exc})") from exc


def _header_stamp(data: bytes) -> int:
    """The ``std_msgs/Header`` stamp (ns) that starts Image, CameraInfo and PoseStamped, from the CDR bytes."""
    if len(data) < 12:
        raise ValueError("message shorter than a CDR header")
    sec, nanosec = struct.unpack_from("<iI" if data[1] & 1 else ">iI", data, 4)  # encapsulation 0x0001 = little-endian
    return sec * 1_000_000_000 + nanosec


# --------------------------------------------------------------------------- pairing


@dataclass
class _Series:
    """One topic's messages in the index: ordinals, log times and header stamps (ns)."""

    ordinals: list[int] = field(default_factory=list)
    log: list[int] = field(default_factory=list)
    stamp: list[int] = field(default_factory=list)


@dataclass(frozen=True)
class _Plan:
    """The messages (by ordinal) one frame is made of, and its times."""

    colour: int
    depth: int
    info: int
    extras: tuple[tuple[str, int], ...]  # (pose | mask | part_ids, ordinal)
    stamp_ns: int
    log_time_ns: int

    def ordinals(self) -> list[int]:
        return [self.colour, self.depth, self.info] + [o for _, o in self.extras]


def _distinct(values: list[int]) -> bool:
    return len(set(values)) == len(values)


class _Latest:
    """The latest message of one topic at or before a time, by binary search (ties: the later message).

    On the pairing clock if the topic's times are distinct there, else on log time: a CameraInfo
    stamped 0 on every message is matched by when it was logged, not always the last one (which
    would hold every frame back until the end of the file).
    """

    def __init__(self, series: _Series, clock: str):
        self.clock = clock if _distinct(getattr(series, clock)) else "log"
        times = np.asarray(getattr(series, self.clock), dtype=np.int64)
        self.order = np.argsort(times, kind="stable")
        self.sorted = times[self.order]
        self.ordinals = series.ordinals

    def at(self, stamp: int, log_time: int) -> int:
        """The ordinal of the last message at or before the frame's time, else of the topic's earliest."""
        i = int(np.searchsorted(self.sorted, stamp if self.clock == "stamp" else log_time, side="right")) - 1
        return self.ordinals[int(self.order[max(i, 0)])]


def plan_frames(index: dict[str, _Series], topics: Topics, max_sync_ns: int, frame_stride: int,
                path: Path) -> tuple[list[_Plan], str]:  # fmt: skip
    """The frames of a recording from its index, and the clock they were paired on (module docstring)."""
    colour, depth = index[topics.color], index[topics.depth]
    if _distinct(colour.stamp) and _distinct(depth.stamp):
        clock, times = "header stamp", "stamp"
    elif _distinct(colour.log) and _distinct(depth.log):
        clock, times = "log time", "log"
    else:
        raise McapInputError(path, topics.color, "cannot pair colour with depth: header stamps and log times both "
                                                 "repeat within a topic, so which image goes with which is ambiguous")  # fmt: skip
    depth_t = np.array(getattr(depth, times), dtype=np.int64)
    order = np.argsort(depth_t, kind="stable")
    sorted_t = depth_t[order]
    others = {name: _Latest(index[t], times) for name, t in (("pose", topics.pose), ("mask", topics.mask),
                                                             ("part_ids", topics.part_ids)) if t}  # fmt: skip
    info = _Latest(index[topics.camera_info], times)
    plans, pairs = [], 0
    colour_t = getattr(colour, times)
    for k in sorted(range(len(colour_t)), key=colour_t.__getitem__):  # frames in time order, whatever the log order
        t = colour_t[k]
        at = int(np.searchsorted(sorted_t, t))
        near = [i for i in (at - 1, at) if 0 <= i < len(sorted_t)]
        gaps = [abs(int(sorted_t[i]) - t) for i in near]
        best = near[int(np.argmin(gaps))]
        gap = min(gaps)
        if gap > max_sync_ns:
            continue
        if len(near) == 2 and gaps[0] == gaps[1] and sorted_t[near[0]] != sorted_t[near[1]]:
            raise McapInputError(path, topics.depth, f"ambiguous pairing: the colour image at {t} ns ({clock}) is "
                                                     f"{gap} ns from two depth images")  # fmt: skip
        pairs += 1
        if (pairs - 1) % frame_stride:
            continue
        j = int(order[best])
        when = (colour.stamp[k], colour.log[k])
        plans.append(_Plan(colour.ordinals[k], depth.ordinals[j], info.at(*when),
                           tuple((name, latest.at(*when)) for name, latest in others.items()),
                           colour.stamp[k] if clock == "header stamp" else colour.log[k], colour.log[k]))  # fmt: skip
    if not plans:
        raise McapInputError(path, topics.depth, f"no colour image has a depth image within {max_sync_ns} ns")
    return plans, clock


# --------------------------------------------------------------------------- decoding one frame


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
    """(H, W, 3) uint8 RGB from rgb8, bgr8, rgba8 or bgra8 (alpha dropped)."""
    pixels = _image_array(path, topic, msg, COLOUR_ENCODINGS)
    rgb = pixels[..., 2::-1] if msg.encoding.startswith("bgr") else pixels[..., :3]
    return np.ascontiguousarray(rgb)


def _depth_metres(path: Path, topic: str, msg: object) -> np.ndarray:
    """(H, W) float32 metres, 0 = no measurement; the unit checked against the encoding (REP 118)."""
    raw = _image_array(path, topic, msg, DEPTH_ENCODINGS)
    if msg.encoding == "32FC1":
        depth = np.where(np.isfinite(raw) & (raw > 0), raw, 0.0).astype(np.float32)
    else:
        depth = (raw.astype(np.float32) / 1000.0).astype(np.float32)
    valid = depth[depth > 0]
    if valid.size:
        median, (low, high) = float(np.median(valid)), PLAUSIBLE_DEPTH_M
        if not low <= median <= high:
            unit = "metres" if msg.encoding == "32FC1" else "millimetres"
            hint = "millimetres stored as float metres?" if median > high else "metres stored as integer millimetres?"
            raise McapInputError(path, topic, f"{msg.encoding} depth holds {unit} (REP 118), but this frame's median "
                                              f"valid depth reads as {median:.4g} m, outside {low}-{high} m: {hint}")  # fmt: skip
    return depth


def _camera(path: Path, topic: str, msg: object) -> tuple[Intrinsics, Distortion]:
    k = np.asarray(msg.k, dtype=float)
    if k.shape != (9,) or k[0] <= 0 or k[4] <= 0:
        raise McapInputError(path, topic, f"CameraInfo has no valid camera matrix k = {k.tolist()}")
    distortion = Distortion(str(msg.distortion_model), tuple(float(c) for c in msg.d))
    if not distortion.supported:
        raise McapInputError(path, topic, f"distortion model {distortion.model!r} with coefficients "
                                          f"{list(distortion.coefficients)} cannot be removed here (plumb_bob and "
                                          "rational_polynomial can); undistort the images before ingest")  # fmt: skip
    return Intrinsics(int(msg.width), int(msg.height), float(k[0]), float(k[4]), float(k[2]), float(k[5])), distortion


def _pose(msg: object) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    o, q = msg.pose.position, msg.pose.orientation
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
    pose[:3, 3] = [o.x, o.y, o.z]
    return pose


def _frame(path: Path, topics: Topics, plan: _Plan, decoded: dict[int, object]) -> RGBDFrame:
    """One frame from its decoded messages: checked, converted, undistorted."""
    rgb = _colour(path, topics.color, decoded[plan.colour])
    depth = _depth_metres(path, topics.depth, decoded[plan.depth])
    if rgb.shape[:2] != depth.shape:
        raise McapInputError(path, topics.depth,
                             f"depth is {depth.shape[1]}x{depth.shape[0]} but colour is {rgb.shape[1]}x{rgb.shape[0]}")  # fmt: skip
    intr, distortion = _camera(path, topics.camera_info, decoded[plan.info])
    if (intr.height, intr.width) != depth.shape:
        raise McapInputError(path, topics.camera_info, f"CameraInfo is {intr.width}x{intr.height} but the images "
                                                       f"are {depth.shape[1]}x{depth.shape[0]}")  # fmt: skip
    extras: dict[str, np.ndarray] = {}
    pose = None
    for name, ordinal in plan.extras:
        topic = getattr(topics, name)
        if name == "pose":
            pose = _pose(decoded[ordinal])
            continue
        image = _image_array(path, topic, decoded[ordinal], ("mono8",))
        if image.shape != depth.shape:
            raise McapInputError(path, topic, f"image is {image.shape[1]}x{image.shape[0]}, "
                                              f"depth is {depth.shape[1]}x{depth.shape[0]}")  # fmt: skip
        extras[name] = image
    if not distortion.is_identity:
        u, v = source_pixels(intr, distortion)
        rgb, depth = remap(rgb, u, v, nearest=False), remap(depth, u, v, nearest=True)
        extras = {name: remap(image, u, v, nearest=True) for name, image in extras.items()}
    mask = extras["mask"] > 0 if "mask" in extras else None
    return RGBDFrame(rgb, depth, intr, plan.stamp_ns, pose, mask, extras.get("part_ids"),
                     log_time_ns=plan.log_time_ns, distortion=None if distortion.is_identity else distortion)  # fmt: skip


# --------------------------------------------------------------------------- the reader


def _wanted(topics: Topics) -> list[str]:
    """The topics to read, each once: colour, depth and camera info, and the optional ones that are named."""
    return list(dict.fromkeys(t for t in (topics.color, topics.depth, topics.camera_info, topics.pose, topics.mask,
                                          topics.part_ids) if t))  # fmt: skip


def index_recording(recording: Recording, topics: Topics,
                    messages: list[tuple[int, str, object, bytes, int]] | None = None) -> dict[str, _Series]:  # fmt: skip
    """Pass 1: every wanted topic's ordinals, log times and header stamps; missing or empty topics raise.

    ``messages``: the recording's wanted messages already read (:func:`iter_frames` on a small recording);
    by default the files are read."""
    wanted = _wanted(topics)
    index = {t: _Series() for t in wanted}
    for ordinal, topic, _, data, log_time in _messages(recording, wanted) if messages is None else messages:
        try:
            stamp = _header_stamp(data)
        except (ValueError, struct.error) as exc:
            raise McapInputError(
                recording.path, topic, f"message {ordinal} is not a stamped ROS 2 message: {exc}"
            ) from None
        series = index[topic]
        series.ordinals.append(ordinal)
        series.log.append(log_time)
        series.stamp.append(stamp)
    for topic, series in index.items():
        if not series.ordinals:
            raise McapInputError(recording.path, topic, "topic has no messages (or is not in the recording)")
    return index


def iter_frames(recording: Recording | str | Path, topics: Topics = CANONICAL_TOPICS, max_sync_ns: int = 0,
                frame_stride: int = 1) -> Iterator[RGBDFrame]:  # fmt: skip
    """Every synchronised RGBD frame of a recording, one at a time (module docstring: pairing, checks).

    Every ``frame_stride``-th pair is kept. Optional topics (pose, mask, part ids) that are empty
    strings are skipped; a named one must exist.
    """
    if not isinstance(recording, Recording):
        recording = recording_of(recording)
    path = recording.path
    wanted = _wanted(topics)
    size = sum(f.stat().st_size for f in recording.files if f.is_file())  # a missing file: the read names it
    kept = list(_messages(recording, wanted)) if size <= READ_ONCE_BYTES else None
    plans, _ = plan_frames(index_recording(recording, topics, kept), topics, max_sync_ns, frame_stride, path)
    last_use: dict[int, int] = {}
    for i, plan in enumerate(plans):
        for ordinal in plan.ordinals():
            last_use[ordinal] = i
    decoders: dict[tuple[str, bytes], object] = {}
    decoded: dict[int, object] = {}
    done = 0
    for ordinal, topic, schema, data, _ in _messages(recording, wanted) if kept is None else kept:
        if ordinal not in last_use:
            continue
        key = (schema.name, schema.data)
        if key not in decoders:
            decoders[key] = DecoderFactory().decoder_for("cdr", schema)
        try:
            decoded[ordinal] = decoders[key](data)
        except Exception as exc:  # a CDR payload that does not match its schema
            raise McapInputError(path, topic, f"message cannot be decoded as {schema.name} "
                                              f"({type(exc).__name__}: {exc})") from None  # fmt: skip
        while done < len(plans) and all(o in decoded for o in plans[done].ordinals()):
            yield _frame(path, topics, plans[done], decoded)
            for o in plans[done].ordinals():
                if last_use[o] == done:
                    decoded.pop(o, None)
            done += 1
    if done < len(plans):
        raise McapInputError(path, None, "the recording changed while it was read (a message of the index is gone)")


def read_frames(recording: Recording | str | Path, topics: Topics = CANONICAL_TOPICS, max_sync_ns: int = 0,
                frame_stride: int = 1) -> list[RGBDFrame]:  # fmt: skip
    """:func:`iter_frames` as a list (a capture of ours is one frame)."""
    return list(iter_frames(recording, topics, max_sync_ns, frame_stride))
