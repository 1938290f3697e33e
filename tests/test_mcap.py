"""MCAP captures: ROS 2 round trip, reproducible bytes, and every kind of bad recording."""

from __future__ import annotations

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from holigrasp.io.mcap_capture import (
    CANONICAL_TOPICS,
    LIBRARY,
    McapInputError,
    RGBDFrame,
    Topics,
    write_capture,
)
from holigrasp.io.recordings import read_frames

from recordings import synthetic_frame, write_recording

pytestmark = pytest.mark.unit
PLAIN = Topics(pose="", mask="", part_ids="")  # what a camera driver records


def full_frame(seed: int = 0) -> RGBDFrame:
    rgb, depth, intr = synthetic_frame(seed=seed)
    pose = np.eye(4)
    pose[:3, 3] = [0.4, -0.2, 0.5]
    part_ids = (np.arange(depth.size).reshape(depth.shape) % 3).astype(np.uint8)
    return RGBDFrame(rgb, depth, intr, 1_500_000_000, pose, part_ids > 0, part_ids)


def decode_with_mcap_ros2(path):
    """Decode every message with the mcap_ros2 decoder, independently of our reader."""
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        header = reader.get_header()
        messages = {ch.topic: (schema.name, msg) for schema, ch, _, msg in reader.iter_decoded_messages()}
    return header, messages


@pytest.mark.parametrize("encoding", ["16UC1", "32FC1"])
def test_round_trip_through_the_ros2_decoder(tmp_path, encoding):
    frame = full_frame()
    path = tmp_path / "c.mcap"
    write_capture(path, frame, encoding)
    header, messages = decode_with_mcap_ros2(path)
    assert header.profile == "ros2" and header.library == LIBRARY
    schema, colour = messages[CANONICAL_TOPICS.color]
    assert schema == "sensor_msgs/msg/Image" and colour.encoding == "rgb8"
    np.testing.assert_array_equal(np.frombuffer(colour.data, np.uint8).reshape(frame.rgb.shape), frame.rgb)
    _, depth = messages[CANONICAL_TOPICS.depth]
    assert depth.encoding == encoding
    raw = np.frombuffer(depth.data, "<u2" if encoding == "16UC1" else "<f4").reshape(frame.depth.shape)
    if encoding == "16UC1":
        np.testing.assert_allclose(raw / 1000.0, frame.depth, atol=1e-6)
    else:  # REP 118: metres, and no measurement is NaN (not 0)
        np.testing.assert_array_equal(np.isnan(raw), frame.depth == 0)
        np.testing.assert_allclose(raw[frame.depth > 0], frame.depth[frame.depth > 0], atol=1e-6)
    _, info = messages[CANONICAL_TOPICS.camera_info]
    np.testing.assert_allclose(np.reshape(info.k, (3, 3)), frame.intrinsics.K)
    _, pose = messages[CANONICAL_TOPICS.pose]
    assert (pose.pose.position.x, pose.pose.position.y, pose.pose.position.z) == (0.4, -0.2, 0.5)
    assert pose.pose.orientation.w == pytest.approx(1.0)
    # and our own reader gives the same arrays back
    back = read_frames(path)[0]
    np.testing.assert_array_equal(back.rgb, frame.rgb)
    np.testing.assert_allclose(back.depth, frame.depth, atol=1e-6)
    np.testing.assert_array_equal(back.part_ids, frame.part_ids)
    np.testing.assert_array_equal(back.mask, frame.mask)
    np.testing.assert_allclose(back.camera_pose, frame.camera_pose, atol=1e-12)
    assert back.intrinsics == frame.intrinsics and back.stamp_ns == frame.stamp_ns


def test_bytes_are_reproducible(tmp_path):
    write_capture(tmp_path / "a.mcap", full_frame(), "16UC1")
    write_capture(tmp_path / "b.mcap", full_frame(), "16UC1")
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()


def test_foreign_bgr8_and_32fc1_recording(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(10, rgb, depth)], intr, color_encoding="bgr8", depth_encoding="32FC1")
    frame = read_frames(path, PLAIN)[0]
    np.testing.assert_array_equal(frame.rgb, rgb)  # channels swapped back
    np.testing.assert_allclose(frame.depth, depth, atol=1e-7)
    assert frame.mask is None and frame.camera_pose is None


def test_custom_topics_sync_and_stride(tmp_path):
    rgb, depth, intr = synthetic_frame()
    ms = 1_000_000
    frames = [(0, rgb, None), (2 * ms, None, depth), (100 * ms, rgb, None), (160 * ms, None, depth),
              (200 * ms, rgb, None), (203 * ms, None, depth), (300 * ms, rgb, None), (301 * ms, None, depth)]  # fmt: skip
    path = tmp_path / "rec.mcap"
    write_recording(
        path, frames, intr, color_topic="/kinect/rgb", depth_topic="/kinect/depth", info_topic="/kinect/info"
    )
    topics = Topics(
        color="/kinect/rgb", depth="/kinect/depth", camera_info="/kinect/info", pose="", mask="", part_ids=""
    )
    synced = read_frames(path, topics, max_sync_ns=20 * ms)
    assert [f.stamp_ns for f in synced] == [0, 200 * ms, 300 * ms]  # the 60 ms gap is not a pair
    assert [f.stamp_ns for f in read_frames(path, topics, max_sync_ns=20 * ms, frame_stride=2)] == [0, 300 * ms]


def expect_error(path, topics=PLAIN, **kw) -> McapInputError:
    with pytest.raises(McapInputError) as info:
        read_frames(path, topics, **kw)
    assert str(path) in str(info.value)
    return info.value


def test_truncated_file(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth)], intr)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    assert "truncated or corrupt" in str(expect_error(path))


def test_corrupt_file(tmp_path):
    path = tmp_path / "rec.mcap"
    path.write_bytes(b"this is not an mcap file at all" * 10)
    assert "truncated or corrupt" in str(expect_error(path))


def test_corrupt_chunk(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth)], intr)
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 64] = bytes(64)
    path.write_bytes(bytes(data))
    assert "truncated or corrupt" in str(expect_error(path))


def test_missing_topic(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth)], intr, depth_topic="/other/depth")
    error = expect_error(path)
    assert error.topic == PLAIN.depth and "not in the recording" in str(error)


def test_missing_camera_info(tmp_path):
    rgb, depth, _ = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth)], None)
    error = expect_error(path)
    assert error.topic == PLAIN.camera_info and "no messages" in str(error)


def test_unknown_encoding(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth)], intr, color_encoding="yuv422")
    error = expect_error(path)
    assert error.topic == PLAIN.color and "unsupported image encoding 'yuv422'" in str(error)


def test_colour_and_depth_size_mismatch(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    write_recording(path, [(0, rgb, depth[:, :-4])], intr)
    error = expect_error(path)
    assert "depth is 28x24 but colour is 32x24" in str(error)


def test_camera_info_size_mismatch(tmp_path):
    rgb, depth, intr = synthetic_frame()
    path = tmp_path / "rec.mcap"
    wrong = type(intr)(64, 48, intr.fx, intr.fy, intr.cx, intr.cy)
    write_recording(path, [(0, rgb, depth)], wrong)
    error = expect_error(path)
    assert error.topic == PLAIN.camera_info and "64x48" in str(error)


def test_missing_file(tmp_path):
    assert "no such file" in str(expect_error(tmp_path / "absent.mcap"))
