"""DVC stage ``similarity``: what grounds each learned label (thesis §4.f.3–4.f.5, figs 0.25–0.28, Table 0.10).

From the per-split transforms of the ``affordances`` stage (one split mode, ``similarity.mode``):

* feature importance: column magnitudes of L averaged over the splits and normalised; per
  feature group its share and the KL divergence of its within-group weights to uniform;
* the KL map: per label, a Gaussian over its magnitude vectors (shrunk covariance), the closed-form
  KL divergence of every ordered pair, and each label's nearest neighbours (smallest KL(a ‖ b));
* neighbour tables by four divergence variants (:mod:`holigrasp.similarity.neighbours`: the thesis's
  KL, KL on per-split normalised vectors, its symmetrised form, a pooled covariance), each with its
  hubness, thesis overlap and split-bootstrap stability; the default table is the variant the rule
  there picks, the others (the thesis-literal ``kl`` among them) are in ``--variants``;
* painted parts (eq. 44): point scores for a few positive captures per label.

Labels come from the NPZ keys ``<label>/<mode>/<split>``; ``--kind`` says what they are and where
their positives are: ``affordance`` (column ``aff_<name>`` of ``objects.parquet``, a capture is
positive when its object is) or ``task`` (column ``task_<name>`` of ``demos.parquet``, a capture
is positive when a grasp on it is). A feature group is painted with the point words of the same
name; a grasp vector's local group ``o_<name>`` with those of ``<name>``.
"""

from __future__ import annotations

import argparse
import logging
from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from _common import StageError, run_stage, stage_params, write_json
from holigrasp.affordances import AFFORDANCES, THESIS_TABLE_0_10, column_name
from holigrasp.features.stack import read_feature_groups
from holigrasp.grasping.tasks import TASKS, THESIS_TABLE_0_12, task_column
from holigrasp.io.tables import write_table
from holigrasp.schema.similarity import SimilarityParams
from holigrasp.seeding import rng_for
from holigrasp.similarity.gaussian import fit_gaussian, nearest_neighbours
from holigrasp.similarity.importance import column_magnitudes, group_importance, mean_importance
from holigrasp.similarity.neighbours import VARIANTS, all_divergences, choose_default, hubness, stability
from holigrasp.similarity.painting import point_scores, point_weights

log = logging.getLogger(__name__)


def affordance_positives(label_table: pd.DataFrame, features: pd.DataFrame, label: str) -> np.ndarray:
    objects = label_table.set_index("object_id")
    return features[objects.loc[features.object_id, column_name(label)].to_numpy()].capture_id.to_numpy()


def task_positives(label_table: pd.DataFrame, features: pd.DataFrame, label: str) -> np.ndarray:
    return np.unique(label_table[label_table[task_column(label)].fillna(False).astype(bool)].capture_id)


# kind -> (label names, captures positive for a label, the thesis's neighbour table and its metrics key)
KINDS = {
    "affordance": (AFFORDANCES, affordance_positives, THESIS_TABLE_0_10, "table_0_10"),
    "task": (TASKS, task_positives, THESIS_TABLE_0_12, "table_0_12"),
}

KL = pa.schema([("source", pa.string()), ("target", pa.string()), ("kl", pa.float64())])
IMPORTANCE = pa.schema([("label", pa.string()), ("group", pa.string()), ("share", pa.float64()),
                        ("kl_uniform", pa.float64()), ("columns", pa.int32())])  # fmt: skip
WEIGHTS = pa.schema([("label", pa.string()), ("column", pa.string()), ("group", pa.string()),
                     ("weight", pa.float64())])  # fmt: skip
PAINTED = pa.schema([("label", pa.string()), ("capture_id", pa.string()), ("point", pa.int32()),
                     ("score", pa.float64())])  # fmt: skip


BOOTSTRAP_RESAMPLES = 20  # split bootstraps per variant for the neighbours' stability


def neighbour_schema(n: int, variant: bool = False) -> pa.Schema:
    """label, neighbour_i, kl_i (the divergence of the table's variant), stability_i; and variant if asked."""
    fields = [("variant", pa.string())] if variant else []
    fields += [("label", pa.string())]
    for i in range(1, n + 1):
        fields += [(f"neighbour_{i}", pa.string()), (f"kl_{i}", pa.float64())]
    fields += [(f"stability_{i}", pa.float64()) for i in range(1, n + 1)]
    return pa.schema(fields)


def read_transforms(path: Path, mode: str) -> tuple[dict[str, list[np.ndarray]], list[str]]:
    """Per label, its transforms of split mode ``mode`` in split order; and the feature columns."""
    with np.load(path, allow_pickle=False) as npz:
        columns = npz["columns"].tolist()
        by_label = defaultdict(list)
        for key in sorted(k for k in npz.files if k != "columns"):
            label, key_mode, _ = key.split("/")
            if key_mode == mode:
                by_label[label].append(npz[key])
    if not by_label:
        raise StageError(f"{path}: no transforms of split mode {mode!r}")
    return dict(by_label), columns


def table_overlap(neighbours: dict[str, list[tuple[str, float]]], thesis: dict[str, tuple[str, ...]]) -> dict:
    """Per label, how many of our n nearest are among the thesis's n; and the chance expectation n²/(A−1)."""
    common = [a for a in neighbours if a in thesis]
    per_label = {a: len({b for b, _ in neighbours[a]} & set(thesis[a])) for a in common}
    n = len(next(iter(neighbours.values())))
    return {
        "per_label": per_label,
        "mean_overlap": round(float(np.mean(list(per_label.values()))), 4) if per_label else None,
        "chance_overlap": round(n * n / (len(neighbours) - 1), 4),
        "neighbours": n,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"), help="parameters file (section similarity)")
    parser.add_argument("--kind", choices=sorted(KINDS), default="affordance", help="what the labels are")
    parser.add_argument("--transforms", type=Path, required=True, help="learned L per label/mode/split (NPZ)")
    parser.add_argument(
        "--features",
        type=Path,
        required=True,
        help="the features the transforms were learned on (group map): objects.parquet or grasps.parquet",
    )
    parser.add_argument(
        "--labels",
        type=Path,
        required=True,
        help="where the labels are: data/raw/objects.parquet (affordance) or data/raw/demos.parquet (task)",
    )
    parser.add_argument("--point-words", type=Path, required=True, help="data/features/point_words.parquet")
    parser.add_argument("--kl", type=Path, required=True, help="output: ordered pairs and KL (Parquet)")
    parser.add_argument(
        "--neighbours", type=Path, required=True, help="output: nearest labels, default variant (Parquet)"
    )
    parser.add_argument("--variants", type=Path, required=True,
                        help="output: nearest labels by every divergence variant, the thesis's among them (Parquet)")  # fmt: skip
    parser.add_argument("--importance", type=Path, required=True, help="output: per-group share and KL (Parquet)")
    parser.add_argument("--weights", type=Path, required=True, help="output: per-column importance (Parquet)")
    parser.add_argument("--painted", type=Path, required=True, help="output: eq. 44 point scores (Parquet)")
    parser.add_argument("--metrics", type=Path, required=True, help="output: metrics JSON")
    args = parser.parse_args()

    params = stage_params(args.params, similarity=SimilarityParams).similarity
    names, positives_of, thesis, thesis_key = KINDS[args.kind]
    transforms, columns = read_transforms(args.transforms, params.mode)
    groups = read_feature_groups(args.features)
    if [c for cols in groups.values() for c in cols] != columns:
        raise StageError(f"{args.transforms}: its feature columns are not those of {args.features}")
    index = {c: i for i, c in enumerate(columns)}
    group_idx = {g: [index[c] for c in cols] for g, cols in groups.items()}
    group_of = {c: g for g, cols in groups.items() for c in cols}
    labels = [name for name in names if name in transforms]

    importance, gaussians, samples, importance_rows, weight_rows = {}, {}, {}, [], []
    for label in labels:
        magnitudes = samples[label] = column_magnitudes(transforms[label])
        try:
            gaussians[label] = fit_gaussian(magnitudes, params.covariance)
        except ValueError as exc:
            raise StageError(f"{args.kind} {label!r}: {exc}") from exc
        importance[label] = mean_importance(magnitudes)
        importance_rows += [{"label": label, **row} for row in group_importance(importance[label], group_idx)]
        weight_rows += [{"label": label, "column": c, "group": group_of[c], "weight": float(w)}
                        for c, w in zip(columns, importance[label], strict=True)]  # fmt: skip
    if len(labels) < params.neighbours + 1:
        raise StageError(f"{params.neighbours} neighbours asked for, but only {len(labels) - 1} other labels exist")
    divergence = all_divergences(samples, params.covariance)
    tables = {v: nearest_neighbours(divergence[v], params.neighbours) for v in VARIANTS}
    stable = stability(samples, params.covariance, tables, BOOTSTRAP_RESAMPLES,
                       rng_for(params.seed, "bootstrap", args.kind))  # fmt: skip
    summaries = {}
    for variant in VARIANTS:
        overlap, hubs = table_overlap(tables[variant], thesis), hubness(tables[variant])
        summaries[variant] = {"max_k_occurrence": hubs["max_k_occurrence"], "skewness": hubs["skewness"],
                              "k_occurrence": hubs["k_occurrence"], "mean_overlap": overlap["mean_overlap"],
                              "chance_overlap": overlap["chance_overlap"],
                              "mean_stability": round(float(np.mean([v for r in stable[variant].values() for v in r])), 4)}  # fmt: skip
    default = choose_default(summaries)
    neighbours = tables[default]

    words = pd.read_parquet(args.point_words)
    word_columns = [c for c in words.columns if c not in ("capture_id", "point")]
    word_of = {g: g.removeprefix("o_") for g in groups if g.removeprefix("o_") in word_columns}
    features = pd.read_parquet(args.features, columns=["capture_id", "object_id"]).drop_duplicates("capture_id")
    label_table = pd.read_parquet(args.labels)
    words_by_capture = {cid: frame.sort_values("point") for cid, frame in words.groupby("capture_id", sort=False)}
    painted_rows = []
    for label in labels:
        positive = np.array([c for c in positives_of(label_table, features, label) if c in words_by_capture])
        rng = rng_for(params.seed, "similarity", label)
        picks = sorted(rng.choice(positive, size=min(params.painted_per_affordance, len(positive)), replace=False))
        weights = point_weights(importance[label], {g: group_idx[g] for g in word_of})
        for capture_id in picks:
            frame = words_by_capture[capture_id]
            scores = point_scores({g: frame[w].to_numpy() for g, w in word_of.items()}, weights)
            painted_rows += [{"label": label, "capture_id": capture_id, "point": int(p), "score": float(s)}
                             for p, s in zip(frame.point.to_numpy(), scores, strict=True)]  # fmt: skip

    n = params.neighbours

    def rows_of(variant: str) -> list[dict]:
        rows = []
        for label in labels:
            row = {"variant": variant, "label": label}
            for i, ((other, value), kept) in enumerate(
                zip(tables[variant][label], stable[variant][label], strict=True), 1
            ):
                row |= {f"neighbour_{i}": other, f"kl_{i}": value, f"stability_{i}": kept}
            rows.append(row)
        return rows

    meta = {"kind": args.kind, "mode": params.mode, "covariance": params.covariance, "variant": default}
    write_table(args.kl, [{"source": a, "target": b, "kl": v} for (a, b), v in divergence["kl"].items()], KL, meta)
    write_table(args.neighbours, [{k: v for k, v in r.items() if k != "variant"} for r in rows_of(default)],
                neighbour_schema(n), meta)  # fmt: skip
    write_table(args.variants, [r for v in VARIANTS for r in rows_of(v)], neighbour_schema(n, variant=True), meta)
    write_table(args.importance, importance_rows, IMPORTANCE, meta)
    write_table(args.weights, weight_rows, WEIGHTS, meta)
    write_table(args.painted, painted_rows, PAINTED, meta)
    shrinkage = [g.shrinkage for g in gaussians.values()]
    write_json(args.metrics, {
        "labels": len(labels),
        "covariance": params.covariance,
        "mode": params.mode,
        thesis_key: table_overlap(neighbours, thesis),
        "default_variant": default,
        "hubness": {"max_k_occurrence": summaries[default]["max_k_occurrence"],
                    "skewness": summaries[default]["skewness"]},
        "mean_stability": summaries[default]["mean_stability"],
        "variants": summaries,
        "bootstrap_resamples": BOOTSTRAP_RESAMPLES,
        "mean_shrinkage": round(float(np.mean(shrinkage)), 6),
        "covariance_trace": {a: round(float(np.trace(g.covariance)), 6) for a, g in gaussians.items()},
        "painted_captures": len({(r["label"], r["capture_id"]) for r in painted_rows}),
    })  # fmt: skip
    log.info("%d %ss: KL map, %d nearest neighbours, %d painted captures", len(labels), args.kind, n,
             len({(r["label"], r["capture_id"]) for r in painted_rows}))  # fmt: skip


if __name__ == "__main__":
    run_stage("similarity", main)
