"""The segmented clouds on disk: one Parquet file per capture under ``clouds/capture_id=<id>/``.

Together the files form one Hive-partitioned dataset (``pyarrow.dataset`` reads it whole);
each holds the object's points in the support frame with colour, normal and pixel, in the
image's row-major pixel order, so the row index is the point index used by ``point_words``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from holigrasp.io.tables import read_metadata, write_table
from holigrasp.perception.segmentation import SegmentedObject

POINTS = pa.schema(
    [
        ("x", pa.float32()),
        ("y", pa.float32()),
        ("z", pa.float32()),
        ("r", pa.uint8()),
        ("g", pa.uint8()),
        ("b", pa.uint8()),
        ("nx", pa.float32()),
        ("ny", pa.float32()),
        ("nz", pa.float32()),
        ("u", pa.int32()),
        ("v", pa.int32()),
    ]  # fmt: skip
)


def cloud_path(root: Path, capture_id: str) -> Path:
    return Path(root) / f"capture_id={capture_id}" / "points.parquet"


def write_cloud(root: Path, capture_id: str, obj: SegmentedObject) -> None:
    """Write one capture's cloud; the camera pose in the support frame goes in the metadata."""
    columns = {
        "x": obj.points[:, 0], "y": obj.points[:, 1], "z": obj.points[:, 2],
        "r": obj.colours[:, 0], "g": obj.colours[:, 1], "b": obj.colours[:, 2],
        "nx": obj.normals[:, 0], "ny": obj.normals[:, 1], "nz": obj.normals[:, 2],
        "u": obj.pixels[:, 0], "v": obj.pixels[:, 1],
    }  # fmt: skip
    meta = {"camera_in_support": obj.camera_in_support.round(9).tolist(), "frame": "support, z up, metres"}
    path = cloud_path(root, capture_id)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_table(path, columns, POINTS, meta)


def read_cloud(root: Path, capture_id: str) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Arrays ``points (N,3), colours (N,3), normals (N,3), pixels (N,2)`` and the camera pose (4,4)."""
    path = cloud_path(root, capture_id)
    table = pq.read_table(path)
    col = {name: table.column(name).to_numpy() for name in table.column_names}
    arrays = {
        "points": np.stack([col["x"], col["y"], col["z"]], 1).astype(np.float64),
        "colours": np.stack([col["r"], col["g"], col["b"]], 1),
        "normals": np.stack([col["nx"], col["ny"], col["nz"]], 1).astype(np.float64),
        "pixels": np.stack([col["u"], col["v"]], 1).astype(np.int64),
    }
    return arrays, np.array(read_metadata(path)["camera_in_support"])
