"""Arrow schemas of the tables the stages write (raw data, affordance and UCI results).

Simulated captures and ingested recordings share one capture schema; scene columns that a
recording does not know (pose kind, light, surface, object pose) are null there.
"""

from __future__ import annotations

import pyarrow as pa

from holigrasp.affordances import AFFORDANCES, column_name

PART = pa.struct(
    [
        ("part_id", pa.int32()),
        ("name", pa.string()),
        ("material", pa.string()),
        ("r", pa.uint8()),
        ("g", pa.uint8()),
        ("b", pa.uint8()),
    ]
)

OBJECTS = pa.schema(
    [
        ("object_id", pa.string()),
        ("category", pa.string()),
        ("instance", pa.int32()),
        ("template", pa.string()),
        ("shape_json", pa.string()),
        ("parts", pa.list_(PART)),
        ("size_x_m", pa.float64()),
        ("size_y_m", pa.float64()),
        ("size_z_m", pa.float64()),
        ("volume_m3", pa.float64()),
        *[(column_name(a), pa.bool_()) for a in AFFORDANCES],
    ]
)

_F = pa.float64()
CAPTURES = pa.schema(
    [
        ("capture_id", pa.string()),
        ("object_id", pa.string()),
        ("category", pa.string()),
        ("source", pa.string()),  # "sim" or "mcap"
        ("recording", pa.string()),  # the ingested file ("" for simulated captures)
        ("view", pa.int32()),
        ("pose_kind", pa.string()),
        ("yaw_deg", _F),
        ("surface", pa.string()),
        ("camera_distance_m", _F),
        ("camera_elevation_deg", _F),
        ("camera_azimuth_deg", _F),
        ("light_elevation_deg", _F),
        ("light_azimuth_deg", _F),
        ("light_ambient", _F),
        ("light_diffuse", _F),
        ("light_specular", _F),
        ("light_shadow", pa.bool_()),
        *[(f"camera_{k}", _F) for k in ("x", "y", "z", "qx", "qy", "qz", "qw")],
        *[(f"object_{k}", _F) for k in ("x", "y", "z", "qx", "qy", "qz", "qw")],
        ("stamp_ns", pa.int64()),
        ("width", pa.int32()),
        ("height", pa.int32()),
        ("fx", _F),
        ("fy", _F),
        ("cx", _F),
        ("cy", _F),
        ("depth_encoding", pa.string()),
        ("mcap_path", pa.string()),  # relative to the directory of captures.parquet
        ("color_topic", pa.string()),
        ("depth_topic", pa.string()),
        ("camera_info_topic", pa.string()),
        ("pose_topic", pa.string()),
        ("mask_topic", pa.string()),
        ("part_ids_topic", pa.string()),
        ("mask_pixels", pa.int64()),  # ground-truth object pixels (null without a mask)
        ("object_depth_fraction", _F),  # share of those with a depth measurement
    ]
)

METADATA = {
    "affordance_columns": {column_name(a): a for a in AFFORDANCES},
    "units": {"length": "m", "angle": "deg", "time": "ns"},
}


def protocol_results_schema(label_column: str) -> pa.Schema:
    """One row per label (``affordance`` or ``task``), split mode, split and method of the evaluation protocol."""
    return pa.schema(
        [
            (label_column, pa.string()),
            ("mode", pa.string()),
            ("split", pa.int32()),
            ("method", pa.string()),
            ("f1", pa.float64()),
            ("accuracy", pa.float64()),
            ("positives", pa.int32()),
            ("negatives", pa.int32()),
            ("nonzero_share", pa.float64()),
            ("c", pa.float64()),
            ("lam_per_pair", pa.float64()),  # λ per weighted target pair (evaluation.protocol.pair_scale)
            ("pca_dim", pa.int32()),
            ("cv_f1", pa.float64()),
            ("cv_fits", pa.int32()),  # RLMCA cross-validation fits of the split
            ("cv_unconverged", pa.int32()),  # of those, stopped at max_iter_cv
            ("n_iter", pa.int32()),  # the final RLMCA fit's iterations
            ("converged", pa.bool_()),  # whether it met the tolerance before max_iter
        ]  # fmt: skip
    )


AFFORDANCE_RESULTS = protocol_results_schema("affordance")  # data/affordances/results.parquet
TASK_RESULTS = protocol_results_schema("task")  # data/tasks/results.parquet

UCI_RESULTS = pa.schema(
    [
        ("dataset", pa.string()),
        ("split", pa.int32()),
        ("check", pa.string()),  # "methods" (Tables 0.3-0.4) or "balancing" (Table 0.1)
        ("method", pa.string()),  # lmca, lmca_od, rlmca, lmnn, diag_lmnn; balanced / unbalanced
        ("kept_class", pa.string()),  # the one-vs-rest class (balancing rows)
        ("accuracy", pa.float64()),
        ("f1", pa.float64()),  # F1 of the kept class (balancing rows)
        ("dimension", pa.int32()),
        ("zero_columns", pa.int32()),
        ("n_iter", pa.int32()),  # the final fit's iterations
        ("converged", pa.bool_()),  # whether it met the tolerance before its iteration cap
        ("cv_fits", pa.int32()),  # cross-validation fits (0 for LMNN, which has nothing to tune)
        ("cv_unconverged", pa.int32()),  # of those, stopped at max_iter_cv
    ]  # fmt: skip
)
