"""``data/raw/demos.parquet``: demonstrated grasps, one row each, and the checks a recorded file must pass.

Columns (support frame of the capture's segmented cloud, metres):

==================================  ==============================================================
grasp_id                            unique id (``<capture_id>_g<nn>`` for simulated demonstrations)
capture_id, object_id, category     the capture the grasp was placed on, and its object
source, intent                      ``sim`` or ``file``; the task the grasp was placed for (``random``
                                    for a casual grasp, empty when unknown)
centre_{x,y,z}                      the box centre
approach_{x,y,z}, closing_{x,y,z}   unit vectors: the hand's approach, the fingers' closing direction
width_m, depth_m, height_m          the box: along closing, along approach, across the fingers
box_points                          observed cloud points inside the box
task_<name>                         compatible with the task (null: not part of that task's problem)
flipped                             the tasks whose label an annotation slip flipped (simulated only)
==================================  ==============================================================

A recorded file (Parquet or CSV) gives at least ``capture_id``, the pose, the box and every
``task_<name>`` column (true/false, 1/0, or empty for "not labelled").
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from holigrasp.grasping.grasps import Grasps, box_masks, invalid_frames
from holigrasp.grasping.tasks import TASKS, task_column

VECTORS = ("centre", "approach", "closing")
BOX = ("width_m", "depth_m", "height_m")
POSE_COLUMNS = [f"{v}_{k}" for v in VECTORS for k in "xyz"] + list(BOX)
TASK_COLUMNS = [task_column(t) for t in TASKS]
REQUIRED = ["capture_id", *POSE_COLUMNS, *TASK_COLUMNS]

DEMOS = pa.schema(
    [
        ("grasp_id", pa.string()),
        ("capture_id", pa.string()),
        ("object_id", pa.string()),
        ("category", pa.string()),
        ("source", pa.string()),
        ("intent", pa.string()),
        *[(c, pa.float64()) for c in POSE_COLUMNS],
        ("box_points", pa.int32()),
        *[(c, pa.bool_()) for c in TASK_COLUMNS],
        ("flipped", pa.string()),
    ]
)


class DemoInputError(ValueError):
    """A recorded demonstrations file cannot be used; the message names the file, row and column."""


def grasps_of(frame: pd.DataFrame) -> Grasps:
    """The :class:`Grasps` of the rows of a demonstrations table, in row order."""
    arrays = [frame[[f"{v}_{k}" for k in "xyz"]].to_numpy(dtype=np.float64) for v in VECTORS]
    return Grasps(*arrays, frame[list(BOX)].to_numpy(dtype=np.float64))


def pose_columns(grasps: Grasps) -> dict[str, np.ndarray]:
    """Column name → (G,) values of the pose and box columns."""
    out = {f"{v}_{k}": getattr(grasps, v)[:, i] for v in VECTORS for i, k in enumerate("xyz")}
    out.update({name: grasps.box[:, i] for i, name in enumerate(BOX)})
    return out


def read_recorded(path: Path) -> pd.DataFrame:
    """A recorded demonstrations file (``.parquet`` or ``.csv``) with its required columns checked."""
    path = Path(path)
    if not path.is_file():
        raise DemoInputError(f"{path}: no such file (demonstrate.file)")
    try:
        frame = pd.read_csv(path) if path.suffix.lower() == ".csv" else pd.read_parquet(path)
    except Exception as exc:  # pandas / pyarrow raise many types for an unreadable file
        raise DemoInputError(f"{path}: cannot read: {exc}") from exc
    missing = [c for c in REQUIRED if c not in frame.columns]
    if missing:
        raise DemoInputError(f"{path}: missing column(s) {', '.join(missing)}; a recorded file needs {REQUIRED}")
    return frame.reset_index(drop=True)


def _task_value(value) -> bool | None:
    """True / False / None (not labelled) from a cell of a task column; ValueError for anything else."""
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer, float, np.floating)) and float(value) in (0.0, 1.0):
        return bool(value)
    if isinstance(value, str) and value.strip().lower() in ("true", "false", "1", "0", ""):
        text = value.strip().lower()
        return None if text == "" else text in ("true", "1")
    raise ValueError(f"{value!r} is not true/false/1/0/empty")


def validate_recorded(frame: pd.DataFrame, clouds: dict[str, np.ndarray]) -> tuple[pd.DataFrame, list[tuple[int, str]]]:
    """The usable rows of a recorded file and ``(row, reason)`` of each unusable one.

    ``clouds`` maps every segmented capture id to its (N, 3) points. A row is unusable when
    its capture is unknown or was not segmented, a pose or box value is missing or not finite,
    the approach or closing vector is not unit or they are not orthogonal, a box side is not
    positive, a task cell is not a boolean, or no point of the capture lies inside the box.
    Rows are numbered from 0 as in the file (CSV: the line after the header).
    """
    problems: dict[int, str] = {}
    for row, capture in enumerate(frame["capture_id"]):
        if capture not in clouds:
            problems[row] = f"unknown or unsegmented capture {capture!r}"
    values = frame[POSE_COLUMNS].apply(pd.to_numeric, errors="coerce").to_numpy(dtype=np.float64)
    for row in np.nonzero(~np.isfinite(values).all(1))[0]:
        bad = [c for c, v in zip(POSE_COLUMNS, values[row], strict=True) if not np.isfinite(v)]
        problems.setdefault(int(row), f"missing or non-numeric {', '.join(bad)}")
    finite = np.isfinite(values).all(1)
    approach, closing, box = values[:, 3:6], values[:, 6:9], values[:, 9:12]
    rows = np.nonzero(finite)[0]
    for k, reason in invalid_frames(approach[rows], closing[rows]):
        problems.setdefault(int(rows[k]), reason)
    for row in np.nonzero(finite & (box <= 0).any(1))[0]:
        problems.setdefault(int(row), f"box sides {box[row].tolist()} must all be positive")
    labels = {}
    for column in TASK_COLUMNS:
        cells = []
        for row, value in enumerate(frame[column].tolist()):
            try:
                cells.append(_task_value(value))
            except ValueError as exc:
                problems.setdefault(row, f"{column}: {exc}")
                cells.append(None)
        labels[column] = cells
    for capture, rows in frame.groupby("capture_id", sort=False).groups.items():
        ok = [int(r) for r in rows if int(r) not in problems]
        if not ok:
            continue
        grasps = Grasps(values[ok, 0:3], approach[ok], closing[ok], box[ok])
        for row, inside in zip(ok, box_masks(clouds[capture], grasps), strict=True):
            if not inside.any():
                problems[row] = f"no point of capture {capture!r} lies inside the box"
    good = frame.drop(index=list(problems)).copy()
    for column, cells in labels.items():
        good[column] = pd.array([cells[r] for r in good.index], dtype="boolean")
    good[POSE_COLUMNS] = values[good.index]
    return good, sorted(problems.items())
