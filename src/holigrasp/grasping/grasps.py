"""Parallel-gripper grasps as one vectorised table, and the points their boxes capture.

A grasp is a pose and a box (thesis §4.b.1, fig. 0.22: "we compute features for a grasp over
the point cloud captured by the grasp"). The gripper frame, in the support frame (z up,
metres), follows the Franka Panda hand and VGN:

* z = ``approach``: the direction the hand moves in to grasp (from the palm to the fingertips);
* y = ``closing``: the direction the fingers move in, orthogonal to the approach;
* x = y × z, completing a right-handed frame.

The *box* is the volume between the fingers: ``width`` along the closing direction (the
opening), ``depth`` along the approach (how far the fingers reach over the object) and
``height`` along x (the finger breadth), centred on ``centre``. The palm is at
``centre − depth/2 · approach``, the fingertips at ``centre + depth/2 · approach``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

UNIT_TOL = 1e-3  # |‖v‖ − 1| and |approach · closing| above this are not a valid frame


@dataclass(frozen=True)
class Grasps:
    """G grasps: centres (G, 3) m, approach and closing unit vectors (G, 3), box sizes (G, 3) m.

    ``box`` columns are (width, depth, height): along closing, along approach, along x.
    """

    centre: np.ndarray
    approach: np.ndarray
    closing: np.ndarray
    box: np.ndarray

    def __post_init__(self) -> None:
        for name in ("centre", "approach", "closing", "box"):
            value = getattr(self, name)
            if value.ndim != 2 or value.shape[1] != 3 or len(value) != len(self.centre):
                raise ValueError(f"grasps.{name} must have shape (G, 3) with G = {len(self.centre)}; got {value.shape}")

    def __len__(self) -> int:
        return len(self.centre)

    @classmethod
    def stack(cls, parts: list[Grasps]) -> Grasps:
        """One table of all grasps in ``parts``, in order."""
        if not parts:
            return cls(*(np.zeros((0, 3)) for _ in range(4)))
        return cls(*(np.concatenate([getattr(p, f) for p in parts]) for f in ("centre", "approach", "closing", "box")))

    def take(self, index) -> Grasps:
        """The grasps at ``index`` (an integer array or a boolean mask)."""
        return Grasps(self.centre[index], self.approach[index], self.closing[index], self.box[index])

    def rotations(self) -> np.ndarray:
        """(G, 3, 3) rotations gripper → support frame: columns x = y × z, y = closing, z = approach."""
        x = np.cross(self.closing, self.approach)
        return np.stack([x, self.closing, self.approach], axis=2)

    def local(self, points: np.ndarray) -> np.ndarray:
        """(G, N, 3) coordinates of (N, 3) support-frame points in every grasp's frame (x, y, z)."""
        return np.matmul(points[None] - self.centre[:, None], self.rotations())

    def palm(self) -> np.ndarray:
        """(G, 3) palm positions: the centre backed off by half the box depth."""
        return self.centre - 0.5 * self.box[:, 1:2] * self.approach

    def corners(self) -> np.ndarray:
        """(G, 8, 3) box corners in the support frame."""
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
        half = 0.5 * self.box[:, [2, 0, 1]]  # (height, width, depth) along (x, y, z)
        local = signs[None] * half[:, None]
        return self.centre[:, None] + np.einsum("gck,gjk->gcj", local, self.rotations())


def invalid_frames(approach: np.ndarray, closing: np.ndarray, tol: float = UNIT_TOL) -> list[tuple[int, str]]:
    """(row, reason) of every grasp whose approach or closing is not unit, or which are not orthogonal."""
    problems = []
    for name, vectors in (("approach", approach), ("closing", closing)):
        norm = np.linalg.norm(vectors, axis=1)
        for row in np.nonzero(~np.isfinite(norm) | (np.abs(norm - 1.0) > tol))[0]:
            problems.append((int(row), f"{name} vector has norm {norm[row]:.4g}, not 1"))
    dot = np.abs((approach * closing).sum(1))
    for row in np.nonzero(dot > tol)[0]:
        problems.append((int(row), f"approach and closing are not orthogonal (|a·c| = {dot[row]:.3g})"))
    return sorted(problems, key=lambda problem: problem[0])  # per row: norms first, then orthogonality


def box_masks(points: np.ndarray, grasps: Grasps, chunk: int = 256) -> Iterator[np.ndarray]:
    """For each grasp in order, the (N,) bool mask of the points inside its box.

    Many grasps on one cloud go through a KD-tree: only the points within half a box diagonal of
    a centre are tested. A few are tested directly, ``chunk`` grasps at a time.
    """
    half = 0.5 * grasps.box[:, [2, 0, 1]]  # along x, y, z
    if len(grasps) > 16:
        rotations = grasps.rotations()
        nearby = cKDTree(points).query_ball_point(grasps.centre, np.linalg.norm(half, axis=1) * (1 + 1e-9))
        for g, candidates in enumerate(nearby):
            index = np.asarray(candidates, dtype=np.int64)
            local = (points[index] - grasps.centre[g]) @ rotations[g]
            mask = np.zeros(len(points), dtype=bool)
            mask[index[(np.abs(local) <= half[g]).all(axis=1)]] = True
            yield mask
        return
    for start in range(0, len(grasps), chunk):
        part = grasps.take(slice(start, start + chunk))
        inside = (np.abs(part.local(points)) <= half[start : start + chunk, None]).all(axis=2)
        yield from inside


def orthonormal_closing(approach: np.ndarray, preferred: np.ndarray) -> np.ndarray:
    """(G, 3) unit vectors orthogonal to ``approach``, nearest ``preferred`` (another axis if parallel)."""
    closing = preferred - (preferred * approach).sum(1, keepdims=True) * approach
    norm = np.linalg.norm(closing, axis=1)
    degenerate = norm < 1e-6
    if degenerate.any():
        spare = np.where(np.abs(approach[degenerate, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        fix = spare - (spare * approach[degenerate]).sum(1, keepdims=True) * approach[degenerate]
        closing[degenerate] = fix
        norm[degenerate] = np.linalg.norm(fix, axis=1)
    return closing / norm[:, None]
