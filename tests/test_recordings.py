"""Recordings made elsewhere: faults that must stop ingest, and the forms real drivers write that must be read.

Each recording is written here, by the mcap writer (:mod:`recordings`) or by rosbags (an
independent rosbag2 writer and CDR serialiser), and each test asserts the message or the exact
decoded content.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
import zstandard
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap_ros2.decoder import DecoderFactory

from holigrasp.camera import Intrinsics
from holigrasp.io import recordings as recordings_module
from holigrasp.io.distortion import Distortion
from holigrasp.io.ingest import PRESETS, IngestError, ingest_recordings, topics_for
from holigrasp.io.mcap_capture import McapInputError, Topics, write_capture
from holigrasp.io.recordings import (
    find_recordings,
    index_recording,
    iter_frames,
    plan_frames,
    read_frames,
    recording_of,
)
from holigrasp.schema.render import McapSourceParams

from recordings import synthetic_frame, write_bag, write_recording

pytestmark = pytest.mark.unit
PLAIN = Topics(pose="", mask="", part_ids="")
MS = 1_000_000


def distinct_frames(n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` frames that differ (colour seed, depth offset by 1 cm each) so a wrong pairing shows."""
    out = []
    for k in range(n):
        rgb, depth, _ = synthetic_frame(seed=k)
        out.append((rgb, np.where(depth > 0, depth + 0.01 * k, 0).astype(np.float32)))
    return out


def error_of(path, topics=PLAIN, **kw) -> McapInputError:
    with pytest.raises(McapInputError) as info:
        read_frames(path, topics, **kw)
    return info.value


# --------------------------------------------------------------------------- faults


@pytest.mark.parametrize("layout", [{}, {"chunk_index": False}, {"summary": False}],
                         ids=["indexed", "summary without chunk indexes", "no summary"])  # fmt: skip
def test_a_flipped_byte_inside_a_chunk_fails_its_crc(tmp_path, layout):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth)], intr, compression=CompressionType.NONE, **layout)
    data = bytearray(path.read_bytes())
    at = data.find(rgb.tobytes()[:48]) + 100  # inside the colour image's pixels
    data[at] ^= 0xFF
    path.write_bytes(bytes(data))
    with open(path, "rb") as stream:  # without the CRC check the damage decodes silently, as pixels
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        colour = next(m for _, c, _, m in reader.iter_decoded_messages() if c.topic == PLAIN.color)
    assert not np.array_equal(np.frombuffer(colour.data, np.uint8).reshape(rgb.shape), rgb)
    error = error_of(path)
    assert str(path) in str(error) and "CRCValidationError" in str(error)


def test_repeated_header_stamps_pair_by_log_time(tmp_path):
    _, _, intr = synthetic_frame()
    frames = distinct_frames(3)
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth) for rgb, depth in frames], intr, log_times=[0, 33 * MS, 66 * MS])
    read = read_frames(path, PLAIN, max_sync_ns=5 * MS)
    assert [f.stamp_ns for f in read] == [0, 33 * MS, 66 * MS]
    for frame, (rgb, depth) in zip(read, frames, strict=True):
        np.testing.assert_array_equal(frame.rgb, rgb)
        np.testing.assert_allclose(frame.depth, depth, atol=5e-4)


def test_distinct_header_stamps_win_over_log_order(tmp_path):
    """Log times in the reverse order of the stamps (a late-arriving colour image) pair by stamp."""
    _, _, intr = synthetic_frame()
    frames = distinct_frames(2)
    path = tmp_path / "rec.mcap"
    write_recording(path, [(k * 100 * MS, rgb, depth) for k, (rgb, depth) in enumerate(frames)], intr,
                    log_times=[500 * MS, 400 * MS])  # fmt: skip
    read = read_frames(path, PLAIN, max_sync_ns=5 * MS)
    assert [f.stamp_ns for f in read] == [0, 100 * MS]
    np.testing.assert_array_equal(read[1].rgb, frames[1][0])
    assert [f.log_time_ns for f in read] == [500 * MS, 400 * MS]


def test_a_camera_info_stamped_zero_is_matched_by_log_time(tmp_path):
    """Every CameraInfo stamped 0 while the images have real stamps: each frame gets the one logged with it."""
    _, _, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    frames = distinct_frames(3)
    write_recording(path, [(k * 100 * MS, rgb, depth) for k, (rgb, depth) in enumerate(frames)], intr, info_stamp=0)
    read = read_frames(path, PLAIN, max_sync_ns=5 * MS)
    assert [f.stamp_ns for f in read] == [0, 100 * MS, 200 * MS]
    index = index_recording(recording_of(path), PLAIN)
    plans, clock = plan_frames(index, PLAIN, 5 * MS, 1, path)
    infos = index[PLAIN.camera_info].ordinals
    assert clock == "header stamp" and [p.info for p in plans] == infos  # not the last CameraInfo for every frame


def test_stamps_and_log_times_both_repeating_are_refused(tmp_path):
    _, _, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth) for rgb, depth in distinct_frames(2)], intr, log_times=[7, 7])
    error = error_of(path, max_sync_ns=5 * MS)
    assert error.topic == PLAIN.color and "ambiguous" in str(error)


def test_a_colour_image_equally_near_two_depth_images_is_refused(tmp_path):
    (rgb, d0), (_, d1) = distinct_frames(2)
    _, _, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, None, d0), (10 * MS, rgb, None), (20 * MS, None, d1)], intr)
    error = error_of(path, max_sync_ns=20 * MS)
    assert error.topic == PLAIN.depth and "ambiguous pairing" in str(error) and "10000000 ns" in str(error)


@pytest.mark.parametrize(("encoding", "scale", "hint"), [("16UC1", 1.0, "metres stored as integer millimetres"),
                                                         ("32FC1", 1000.0, "millimetres stored as float metres")])  # fmt: skip
def test_depth_contradicting_its_encodings_unit_is_refused(tmp_path, encoding, scale, hint):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth)], intr, depth_encoding=encoding, depth_scale=scale)
    error = error_of(path)
    assert error.topic == PLAIN.depth and hint in str(error) and encoding in str(error)


def test_an_unsupported_distortion_model_is_refused(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth)], intr, distortion=("equidistant", [0.1, 0.01, 0.0, 0.0]))
    error = error_of(path)
    assert error.topic == PLAIN.camera_info and "'equidistant'" in str(error) and "0.1" in str(error)


# --------------------------------------------------------------------------- distortion


def ideal_from_distorted(xd: np.ndarray, yd: np.ndarray, d: list[float]) -> tuple[np.ndarray, np.ndarray]:
    """Invert plumb_bob by fixed-point iteration (as OpenCV's undistortPoints), written out here on its own."""
    k1, k2, p1, p2, k3 = d
    x, y = xd.copy(), yd.copy()
    for _ in range(200):
        r2 = x * x + y * y
        radial = 1 + k1 * r2 + k2 * r2**2 + k3 * r2**3
        dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x)
        dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
        x, y = (xd - dx) / radial, (yd - dy) / radial
    return x, y


def test_brown_conrady_distortion_is_removed(tmp_path):
    """A scene whose ideal image is analytic, recorded through a distorting lens, comes back undistorted."""
    intr = Intrinsics(96, 72, 70.0, 70.0, 47.5, 35.5)
    coefficients = [-0.25, 0.08, 0.002, -0.001, 0.0]
    scene_rgb = lambda x, y: np.stack([128 + 90 * np.sin(3 * x), 128 + 90 * np.cos(4 * y), 60 + 0 * x], -1)  # noqa: E731
    scene_depth = lambda x, y: 0.8 + 0.2 * x  # noqa: E731  a tilted plane, metres
    v, u = np.mgrid[0 : intr.height, 0 : intr.width].astype(float)
    x, y = ideal_from_distorted((u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, coefficients)
    recorded_rgb = np.rint(scene_rgb(x, y)).astype(np.uint8)
    recorded_depth = np.round(scene_depth(x, y), 3).astype(np.float32)
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, recorded_rgb, recorded_depth)], intr, distortion=("plumb_bob", coefficients))
    frame = read_frames(path, PLAIN)[0]
    assert frame.distortion == Distortion("plumb_bob", tuple(coefficients)) and frame.intrinsics == intr
    xi, yi = (u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy
    inner = (slice(6, -6), slice(6, -6))  # the border maps outside the recorded image
    np.testing.assert_allclose(frame.rgb[inner], scene_rgb(xi, yi)[inner], atol=3.0)
    np.testing.assert_allclose(frame.depth[inner], scene_depth(xi, yi)[inner], atol=0.004)  # half a pixel's slope
    assert np.abs(recorded_rgb[inner].astype(float) - scene_rgb(xi, yi)[inner]).max() > 15  # the lens mattered


# --------------------------------------------------------------------------- accepted forms


def test_a_valid_mcap_without_a_summary_is_read(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth), (50 * MS, rgb, depth)], intr, summary=False)
    with open(path, "rb") as stream:
        assert make_reader(stream).get_summary() is None
    frames = read_frames(path, PLAIN)
    assert [f.stamp_ns for f in frames] == [0, 50 * MS]
    np.testing.assert_array_equal(frames[1].rgb, rgb)


@pytest.mark.parametrize("encoding", ["rgba8", "bgra8", "bgr8"])
def test_colour_with_alpha_or_swapped_channels(tmp_path, encoding):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth)], intr, color_encoding=encoding)
    np.testing.assert_array_equal(read_frames(path, PLAIN)[0].rgb, rgb)


def test_32fc1_holes_are_nan_and_come_back_as_no_measurement(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, np.where(depth > 0, depth, np.nan))], intr, depth_encoding="32FC1")
    np.testing.assert_array_equal(read_frames(path, PLAIN)[0].depth == 0, depth == 0)


def rosbag_frames(n: int, offset_ms: int = 0) -> list[tuple[int, np.ndarray, np.ndarray]]:
    return [((offset_ms + 100 * k) * MS, rgb, depth) for k, (rgb, depth) in enumerate(distinct_frames(n))]


@pytest.mark.parametrize("preset", ["realsense", "azure_kinect"])
def test_a_rosbag2_bag_directory_in_a_drivers_topics(tmp_path, preset):
    _, _, intr = synthetic_frame()
    topics = PRESETS[preset]
    frames = rosbag_frames(3)
    encoding = "bgra8" if preset == "azure_kinect" else "rgb8"
    bag = write_bag(tmp_path / "take1", frames, intr, (topics.color, topics.depth, topics.camera_info), encoding)
    read = read_frames(recording_of(bag), topics)
    assert [f.stamp_ns for f in read] == [s for s, _, _ in frames]
    for frame, (_, rgb, depth) in zip(read, frames, strict=True):
        np.testing.assert_array_equal(frame.rgb, rgb)
        np.testing.assert_allclose(frame.depth, depth, atol=5e-4)


def test_a_split_bag_is_one_recording_and_compressed_bags_are_read(tmp_path):
    _, _, intr = synthetic_frame()
    topics = PRESETS["realsense"]
    names = (topics.color, topics.depth, topics.camera_info)
    first, second = write_bag(tmp_path / "a", rosbag_frames(2), intr, names), \
        write_bag(tmp_path / "b", rosbag_frames(2, offset_ms=200), intr, names)  # fmt: skip
    split = tmp_path / "split"
    split.mkdir()
    shutil.copy(first / "a.mcap", split / "split_0.mcap")
    shutil.copy(second / "b.mcap", split / "split_1.mcap")
    meta = yaml.safe_load((first / "metadata.yaml").read_text())
    meta["rosbag2_bagfile_information"]["relative_file_paths"] = ["split_0.mcap", "split_1.mcap"]
    (split / "metadata.yaml").write_text(yaml.safe_dump(meta))
    assert [f.stamp_ns for f in read_frames(recording_of(split), topics)] == [0, 100 * MS, 200 * MS, 300 * MS]
    packed = write_bag(tmp_path / "packed", rosbag_frames(2), intr, names, compression="file")
    assert [p.name for p in packed.iterdir() if p.suffix == ".zstd"] == ["packed.mcap.zstd"]
    per_message = write_bag(tmp_path / "per_message", rosbag_frames(2), intr, names, compression="message")
    for bag in (packed, per_message):
        frames = read_frames(recording_of(bag), topics)
        np.testing.assert_array_equal(frames[1].rgb, distinct_frames(2)[1][0])


def test_the_recordings_directory_names_what_it_skips(tmp_path):
    rgb, depth, intr = synthetic_frame()
    write_recording(tmp_path / "loose.mcap", [(0, rgb, depth)], intr)
    plain = (tmp_path / "loose.mcap").read_bytes()
    (tmp_path / "packed.mcap.zstd").write_bytes(zstandard.ZstdCompressor().compress(plain))
    topics = PRESETS["generic"]
    write_bag(tmp_path / "bag", rosbag_frames(1), intr, (topics.color, topics.depth, topics.camera_info))
    (tmp_path / "photos").mkdir()
    (tmp_path / "old.db3").write_bytes(b"sqlite")
    (tmp_path / "labels.yaml").write_text("{}")
    recordings, skipped = find_recordings(tmp_path)
    assert [r.name for r in recordings] == ["bag", "loose.mcap", "packed.mcap.zstd"]
    assert set(skipped) == {"photos", "old.db3"} and "metadata.yaml" in skipped["photos"]
    np.testing.assert_array_equal(read_frames(recordings[2], PLAIN)[0].rgb, rgb)


def test_our_captures_open_in_rosbags(tmp_path):
    from rosbags.highlevel import AnyReader

    rgb, depth, intr = synthetic_frame()
    from holigrasp.io.mcap_capture import RGBDFrame

    path = tmp_path / "capture.mcap"
    write_capture(path, RGBDFrame(rgb, depth, intr, 5 * MS), "16UC1")
    with AnyReader([path]) as reader:
        images = {c.topic: reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()}
    colour = images["/camera/color/image_raw"]
    np.testing.assert_array_equal(np.asarray(colour.data).reshape(rgb.shape), rgb)
    millimetres = np.asarray(images["/camera/depth/image_raw"].data).view("<u2").reshape(depth.shape)
    np.testing.assert_array_equal(millimetres, np.rint(depth * 1000))


# --------------------------------------------------------------------------- ingest


def source_params(directory: Path, labels: dict, **kw) -> McapSourceParams:
    (directory / "labels.yaml").write_text(yaml.safe_dump(labels))
    return McapSourceParams(directory=str(directory), labels=str(directory / "labels.yaml"), max_sync_ns=20 * MS,
                            frame_stride=1, **kw)  # fmt: skip


def test_ingest_uses_each_recordings_preset_and_reports_stray_labels(tmp_path, catalogue):
    recordings_dir = tmp_path / "rec"
    recordings_dir.mkdir()
    _, _, intr = synthetic_frame()
    rs, k4a = PRESETS["realsense"], PRESETS["azure_kinect"]
    write_bag(recordings_dir / "mug_rs", rosbag_frames(2), intr, (rs.color, rs.depth, rs.camera_info))
    write_bag(recordings_dir / "bowl_k4a", rosbag_frames(1), intr, (k4a.color, k4a.depth, k4a.camera_info), "bgra8")
    params = source_params(recordings_dir, {"mug_rs": {"category": "mug", "preset": "realsense"},
                                            "bowl_k4a": {"category": "bowl", "preset": "azure_kinect"},
                                            "gone.mcap": {"category": "mug"}})  # fmt: skip
    out = tmp_path / "captures"
    out.mkdir()
    objects, captures, report = ingest_recordings(params, catalogue, out, "captures", "16UC1")
    assert [c["capture_id"] for c in captures] == ["bowl_k4a_f0000", "mug_rs_f0000", "mug_rs_f0001"]
    assert {o["object_id"] for o in objects} == {"mug_rs", "bowl_k4a"}
    assert report.frames == {"bowl_k4a": 1, "mug_rs": 2} and report.unmatched_labels == ["gone.mcap"]
    written = read_frames(out / "mug_rs_f0001.mcap", PLAIN)[0]  # the canonical capture, with the recording's log time
    np.testing.assert_array_equal(written.rgb, distinct_frames(2)[1][0])
    assert written.log_time_ns == 100 * MS


def test_ingest_without_a_label_preset_uses_the_params_topics(tmp_path, catalogue):
    recordings_dir = tmp_path / "rec"
    recordings_dir.mkdir()
    rgb, depth, intr = synthetic_frame()
    write_recording(recordings_dir / "m.mcap", [(0, rgb, depth)], intr, color_topic="/my/rgb",
                    log_times=[1_700_000_000 * 10**9])  # a real clock, while the driver stamped 0  # fmt: skip
    params = source_params(recordings_dir, {"m.mcap": {"category": "mug"}}, color_topic="/my/rgb")
    assert topics_for(params).color == "/my/rgb" and topics_for(params).depth == PRESETS["generic"].depth
    _, captures, _ = ingest_recordings(params, catalogue, tmp_path, "x", "16UC1")
    assert len(captures) == 1
    written = read_frames(tmp_path / "m_f0000.mcap", PLAIN)[0]  # the recording's log time kept beside the stamp
    assert captures[0]["stamp_ns"] == written.stamp_ns == 0 and written.log_time_ns == 1_700_000_000 * 10**9
    with pytest.raises(IngestError, match="unknown preset 'kinect2'"):
        ingest_recordings(source_params(recordings_dir, {"m.mcap": {"category": "mug", "preset": "kinect2"}}),
                          catalogue, tmp_path, "x", "16UC1")  # fmt: skip


def test_eight_brown_conrady_coefficients_at_most():
    assert Distortion("rational_polynomial", (0.1,) * 8).supported
    assert not Distortion("rational_polynomial", (0.1,) * 8 + (0.01, 0.0, 0.0, 0.0)).supported  # thin prism
    assert Distortion("equidistant", (0.0,) * 4).supported  # nothing to remove


def streaming_peak(tmp_path: Path, n: int, form: str) -> int:
    """Peak traced bytes while streaming an ``n``-frame 320 x 240 recording in ``form``."""
    import tracemalloc

    rng = np.random.default_rng(n)
    intr = Intrinsics(320, 240, 250.0, 250.0, 160.0, 120.0)
    depth = np.full((240, 320), 0.9, np.float32)
    frames = [(k * 33 * MS, rng.integers(0, 256, (240, 320, 3), dtype=np.uint8), depth) for k in range(n)]
    path = tmp_path / f"long{n}.mcap"
    write_recording(path, frames, intr, compression=CompressionType.NONE, summary=form != "no summary")
    if form == "zstd file":
        packed = path.with_name(path.name + ".zstd")
        packed.write_bytes(zstandard.ZstdCompressor().compress(path.read_bytes()))
        path.unlink()
        path = packed
    tracemalloc.start()
    count = sum(1 for _ in iter_frames(path, PLAIN, max_sync_ns=MS))
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert count == n
    return peak


@pytest.mark.parametrize("form", ["indexed", "no summary", "zstd file"])
def test_memory_holds_a_few_frames_not_the_recording(tmp_path, form, monkeypatch):
    """Four times the frames, the same peak: what streaming holds does not grow with the recording (both
    recordings read as the large ones are, in two passes)."""
    monkeypatch.setattr(recordings_module, "READ_ONCE_BYTES", 0)
    short, long = streaming_peak(tmp_path, 15, form), streaming_peak(tmp_path, 60, form)
    decoded = 60 * 320 * 240 * (3 + 2)  # the long recording's pixels: colour and 16-bit depth
    assert long < 1.2 * short and long < 0.25 * decoded, f"{form}: peak {short / 1e6:.1f} then {long / 1e6:.1f} MB"


@pytest.mark.parametrize("form", ["indexed", "zstd file"])
def test_a_small_recording_is_read_once_and_gives_the_frames_two_passes_give(tmp_path, form, monkeypatch):
    streaming_peak(tmp_path, 6, form)  # writes long6.mcap (or .mcap.zstd), about 2 MB
    path = next(tmp_path.glob("long6.mcap*"))
    opened = []
    reader = recordings_module._reader

    def counting_reader(*args):
        opened.append(args[0])
        return reader(*args)

    monkeypatch.setattr(recordings_module, "_reader", counting_reader)
    once = read_frames(path, PLAIN, max_sync_ns=MS)
    assert len(opened) == 1 and path.stat().st_size <= recordings_module.READ_ONCE_BYTES
    monkeypatch.setattr(recordings_module, "READ_ONCE_BYTES", path.stat().st_size - 1)
    twice = read_frames(path, PLAIN, max_sync_ns=MS)
    assert len(opened) == 3 and len(once) == len(twice) == 6
    for a, b in zip(once, twice, strict=True):
        assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.depth, b.depth)
        assert (a.stamp_ns, a.log_time_ns, a.intrinsics) == (b.stamp_ns, b.log_time_ns, b.intrinsics)


def test_recordings_whose_captures_would_share_ids_are_refused(tmp_path, catalogue):
    rgb, depth, intr = synthetic_frame()
    directory = tmp_path / "rec"
    directory.mkdir()
    write_recording(directory / "mug.mcap", [(0, rgb, depth)], intr)
    (directory / "mug.mcap.zstd").write_bytes(
        zstandard.ZstdCompressor().compress((directory / "mug.mcap").read_bytes())
    )
    params = source_params(directory, {"mug.mcap": {"category": "mug"}, "mug.mcap.zstd": {"category": "mug"}})
    with pytest.raises(IngestError, match="'mug.mcap' and 'mug.mcap.zstd' would both give captures mug_f0000"):
        ingest_recordings(params, catalogue, tmp_path, "x", "16UC1")
