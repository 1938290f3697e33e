"""ROS 2 message definitions (``ros2msg`` text, as rosbag2 stores them) and CDR encoders.

The definitions are those of ROS 2 Humble / Jazzy for ``sensor_msgs/msg/Image``,
``sensor_msgs/msg/CameraInfo``, ``sensor_msgs/msg/PointCloud2``, ``geometry_msgs/msg/PoseStamped``
and ``geometry_msgs/msg/PoseArray``, each followed by its
dependencies in the concatenated format MCAP's ``ros2msg`` schema encoding expects, so that
ROS 2 tools, Foxglove and ``mcap_ros2``'s decoder read our files.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np
from mcap_ros2._dynamic import serialize_dynamic

_SEP = "=" * 80
_HEADER = """\
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
"""
_TIME = """\
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
"""


_POSE = """\
MSG: geometry_msgs/Pose
geometry_msgs/Point position
geometry_msgs/Quaternion orientation
"""
_POINT = """\
MSG: geometry_msgs/Point
float64 x
float64 y
float64 z
"""
_QUATERNION = """\
MSG: geometry_msgs/Quaternion
float64 x
float64 y
float64 z
float64 w
"""


def _join(main: str, *deps: str) -> str:
    return main + "".join(f"{_SEP}\n{d}" for d in deps)


SCHEMAS: dict[str, str] = {
    "sensor_msgs/msg/Image": _join(
        """\
std_msgs/Header header
uint32 height
uint32 width
string encoding
uint8 is_bigendian
uint32 step
uint8[] data
""",
        _HEADER,
        _TIME,
    ),
    "sensor_msgs/msg/CameraInfo": _join(
        """\
std_msgs/Header header
uint32 height
uint32 width
string distortion_model
float64[] d
float64[9] k
float64[9] r
float64[12] p
uint32 binning_x
uint32 binning_y
sensor_msgs/RegionOfInterest roi
""",
        _HEADER,
        _TIME,
        """\
MSG: sensor_msgs/RegionOfInterest
uint32 x_offset
uint32 y_offset
uint32 height
uint32 width
bool do_rectify
""",
    ),
    "geometry_msgs/msg/PoseStamped": _join(
        """\
std_msgs/Header header
geometry_msgs/Pose pose
""",
        _HEADER,
        _TIME,
        _POSE,
        _POINT,
        _QUATERNION,
    ),
    "geometry_msgs/msg/PoseArray": _join(
        """\
std_msgs/Header header
geometry_msgs/Pose[] poses
""",
        _HEADER,
        _TIME,
        _POSE,
        _POINT,
        _QUATERNION,
    ),
    "sensor_msgs/msg/PointCloud2": _join(
        """\
std_msgs/Header header
uint32 height
uint32 width
sensor_msgs/PointField[] fields
bool is_bigendian
uint32 point_step
uint32 row_step
uint8[] data
bool is_dense
""",
        _HEADER,
        _TIME,
        """\
MSG: sensor_msgs/PointField
uint8 INT8=1
uint8 UINT8=2
uint8 INT16=3
uint8 UINT16=4
uint8 INT32=5
uint8 UINT32=6
uint8 FLOAT32=7
uint8 FLOAT64=8
string name
uint32 offset
uint8 datatype
uint32 count
""",
    ),
}

# Bytes per pixel and numpy dtype of the image encodings we read and write.
ENCODINGS: dict[str, tuple[int, np.dtype, int]] = {
    "rgb8": (3, np.dtype(np.uint8), 3),
    "bgr8": (3, np.dtype(np.uint8), 3),
    "rgba8": (4, np.dtype(np.uint8), 4),
    "bgra8": (4, np.dtype(np.uint8), 4),
    "mono8": (1, np.dtype(np.uint8), 1),
    "16UC1": (2, np.dtype("<u2"), 1),
    "mono16": (2, np.dtype("<u2"), 1),
    "32FC1": (4, np.dtype("<f4"), 1),
}


@cache
def encoder(schema_name: str) -> Callable[[Any], bytes]:
    """CDR encoder for one of :data:`SCHEMAS`."""
    return serialize_dynamic(schema_name, SCHEMAS[schema_name])[schema_name]


def header(stamp_ns: int, frame_id: str) -> dict:
    return {"stamp": {"sec": stamp_ns // 1_000_000_000, "nanosec": stamp_ns % 1_000_000_000}, "frame_id": frame_id}


def image_message(array: np.ndarray, encoding: str, stamp_ns: int, frame_id: str) -> dict:
    """A ``sensor_msgs/msg/Image`` dict for an (H, W) or (H, W, C) array, little-endian."""
    nbytes, dtype, _ = ENCODINGS[encoding]
    data = np.ascontiguousarray(array, dtype=dtype)
    height, width = data.shape[:2]
    return {
        "header": header(stamp_ns, frame_id),
        "height": height,
        "width": width,
        "encoding": encoding,
        "is_bigendian": 0,
        "step": width * nbytes,
        "data": data.tobytes(),
    }


def camera_info_message(K: np.ndarray, width: int, height: int, stamp_ns: int, frame_id: str,
                        distortion_model: str = "plumb_bob", d: list[float] | None = None) -> dict:  # fmt: skip
    """A ``sensor_msgs/msg/CameraInfo``; by default an undistorted pinhole camera (``d`` all zero)."""
    P = np.zeros((3, 4))
    P[:, :3] = K
    return {
        "header": header(stamp_ns, frame_id),
        "height": height,
        "width": width,
        "distortion_model": distortion_model,
        "d": [0.0] * 5 if d is None else [float(c) for c in d],
        "k": K.ravel().tolist(),
        "r": np.eye(3).ravel().tolist(),
        "p": P.ravel().tolist(),
        "binning_x": 0,
        "binning_y": 0,
        "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
    }


def _pose(position: np.ndarray, quaternion_xyzw: np.ndarray) -> dict:
    x, y, z = (float(v) for v in position)
    qx, qy, qz, qw = (float(v) for v in quaternion_xyzw)
    return {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}}


def pose_message(position: np.ndarray, quaternion_xyzw: np.ndarray, stamp_ns: int, frame_id: str) -> dict:
    """A ``geometry_msgs/msg/PoseStamped``."""
    return {"header": header(stamp_ns, frame_id), "pose": _pose(position, quaternion_xyzw)}


def pose_array_message(positions: np.ndarray, quaternions_xyzw: np.ndarray, stamp_ns: int, frame_id: str) -> dict:
    """A ``geometry_msgs/msg/PoseArray`` of (P, 3) positions and (P, 4) xyzw quaternions."""
    poses = [_pose(p, q) for p, q in zip(positions, quaternions_xyzw, strict=True)]
    return {"header": header(stamp_ns, frame_id), "poses": poses}


POINT_FIELD_FLOAT32, POINT_FIELD_UINT32 = 7, 6


def point_cloud_message(points: np.ndarray, colours: np.ndarray, stamp_ns: int, frame_id: str) -> dict:
    """A ``sensor_msgs/msg/PointCloud2`` of (N, 3) points (float32 x, y, z) and (N, 3) uint8 colours.

    The colour is packed as RViz and Foxglove expect, one float32-sized ``rgb`` field holding
    0x00RRGGBB.
    """
    n = len(points)
    record = np.zeros(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<u4")])
    record["x"], record["y"], record["z"] = (points[:, i].astype("<f4") for i in range(3))
    c = np.asarray(colours, dtype=np.uint32)
    record["rgb"] = (c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]
    fields = [{"name": name, "offset": 4 * i, "datatype": POINT_FIELD_FLOAT32, "count": 1}
              for i, name in enumerate("xyz")]  # fmt: skip
    fields.append({"name": "rgb", "offset": 12, "datatype": POINT_FIELD_UINT32, "count": 1})
    return {"header": header(stamp_ns, frame_id), "height": 1, "width": n, "fields": fields, "is_bigendian": False,
            "point_step": 16, "row_step": 16 * n, "data": record.tobytes(), "is_dense": True}  # fmt: skip
