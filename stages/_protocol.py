"""The evaluation protocol run by a stage: the jobs in worker processes, their rows and transforms collected.

Shared by the ``affordances`` and ``tasks`` stages (the protocol itself is
:mod:`holigrasp.evaluation.protocol`).
"""

from __future__ import annotations

from functools import partial

import numpy as np

from _common import StageError
from holigrasp.evaluation.protocol import SplitJob, evaluate_split
from holigrasp.parallel import parallel_map

OPTIONAL = (
    "nonzero_share",
    "c",
    "lam_per_pair",
    "pca_dim",
    "cv_f1",
    "cv_fits",
    "cv_unconverged",
    "n_iter",
    "converged",
)  # result columns only some methods fill


def guarded_split(job: SplitJob, kind: str) -> tuple[list[dict], np.ndarray]:
    """:func:`evaluate_split`, its ValueError turned into a StageError naming the label and split."""
    try:
        return evaluate_split(job)
    except ValueError as exc:
        raise StageError(f"{kind} {job.label!r}, {job.mode} split {job.index}: {exc}") from exc


def run_protocol(jobs: list[SplitJob], workers: int, label_column: str, progress: bool):
    """Result rows of every job (the label under ``label_column``) and the learned L by ``label/mode/split``."""
    outcomes = parallel_map(
        partial(guarded_split, kind=label_column), jobs, workers, f"{label_column} splits", progress
    )
    rows = [{**dict.fromkeys(OPTIONAL), label_column: row.pop("label"), **row}
            for split_rows, _ in outcomes for row in split_rows]  # fmt: skip
    transforms = {
        f"{job.label}/{job.mode}/{job.index:02d}": comp for job, (_, comp) in zip(jobs, outcomes, strict=True)
    }
    return rows, transforms
