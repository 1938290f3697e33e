"""DVC stage ``report``: ``reports/index.html`` and ``reports/report.md`` from the artifacts.

Each pipeline stage contributes a section; figures go to ``reports/figures/`` beside the
documents.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from _common import run_stage, stage_params
from holigrasp.affordances import THESIS_TABLE_0_10
from holigrasp.grasping.tasks import THESIS_TABLE_0_12
from holigrasp.report.affordance_section import add_affordance_section
from holigrasp.report.changes_box import add_changes_box
from holigrasp.report.clustering_section import add_clustering_section
from holigrasp.report.dataset_section import add_dataset_section
from holigrasp.report.document import assemble
from holigrasp.report.perception_section import add_features_section, add_segmentation_section
from holigrasp.report.planning_section import add_planning_section
from holigrasp.report.prototypes_section import add_prototypes_section
from holigrasp.report.similarity_section import add_similarity_section
from holigrasp.report.tasks_section import add_demonstrations_section, add_tasks_section
from holigrasp.report.transfer_section import add_transfer_section
from holigrasp.report.uci_section import add_uci_section
from holigrasp.schema.demonstrate import DemonstrateParams
from holigrasp.schema.report import ReportParams


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--params", type=Path, default=Path("params.yaml"),
                        help="parameters file (sections report and demonstrate, for its rules)")  # fmt: skip
    parser.add_argument("--objects", type=Path, required=True, help="data/raw/objects.parquet")
    parser.add_argument("--captures", type=Path, required=True, help="data/raw/captures.parquet")
    parser.add_argument("--quality", type=Path, required=True, help="data/interim/segment_quality.parquet")
    parser.add_argument("--clouds", type=Path, required=True, help="data/interim/clouds")
    parser.add_argument("--features", type=Path, required=True, help="data/features/objects.parquet")
    parser.add_argument("--point-words", type=Path, required=True, help="data/features/point_words.parquet")
    parser.add_argument("--features-metrics", type=Path, required=True, help="data/metrics/features.json")
    parser.add_argument("--affordance-results", type=Path, required=True, help="data/affordances/results.parquet")
    parser.add_argument("--uci-results", type=Path, required=True, help="data/uci/results.parquet")
    parser.add_argument(
        "--similarity", type=Path, required=True, help="data/similarity (the similarity stage's tables)"
    )
    parser.add_argument("--similarity-metrics", type=Path, required=True, help="data/metrics/similarity.json")
    parser.add_argument("--demos", type=Path, required=True, help="data/raw/demos.parquet")
    parser.add_argument("--demonstrate-metrics", type=Path, required=True, help="data/metrics/demonstrate.json")
    parser.add_argument("--task-results", type=Path, required=True, help="data/tasks/results.parquet")
    parser.add_argument("--task-similarity-metrics", type=Path, required=True, help="data/metrics/task_similarity.json")
    parser.add_argument("--planned", type=Path, required=True, help="data/grasps/planned.parquet")
    parser.add_argument("--planned-mcap", type=Path, required=True, help="data/grasps/planned (MCAP per capture)")
    parser.add_argument("--lift-frames", type=Path, required=True, help="data/grasps/lift_frames.mcap")
    parser.add_argument("--planning-metrics", type=Path, required=True, help="data/metrics/grasp_planning.json")
    parser.add_argument("--prototypes", type=Path, required=True, help="data/prototypes/prototypes.parquet")
    parser.add_argument("--prototype-latent", type=Path, required=True, help="data/prototypes/latent.parquet")
    parser.add_argument("--prototypes-metrics", type=Path, required=True, help="data/metrics/prototypes.json")
    parser.add_argument("--transfer-results", type=Path, required=True, help="data/transfer/results.parquet")
    parser.add_argument("--transfer-frames", type=Path, required=True, help="data/transfer/frames.mcap")
    parser.add_argument("--transfer-metrics", type=Path, required=True, help="data/metrics/transfer.json")
    parser.add_argument("--clustering-results", type=Path, required=True, help="data/uci_clustering/results.parquet")
    parser.add_argument("--clustering-latent", type=Path, required=True, help="data/uci_clustering/latent.parquet")
    parser.add_argument("--changes", type=Path, default=None,
                        help="optional: the retrain flow's metrics diff (data/retrain/changes.json), shown first")  # fmt: skip
    parser.add_argument("--html", type=Path, required=True, help="output: report HTML")
    parser.add_argument("--markdown", type=Path, required=True, help="output: report Markdown")
    parser.add_argument("--figures", type=Path, required=True, help="output: figures directory (beside the HTML)")
    args = parser.parse_args()
    if args.figures.parent.resolve() != args.html.parent.resolve():
        parser.error("--figures must be a directory beside --html (the report links figures relatively)")

    all_params = stage_params(args.params, report=ReportParams, demonstrate=DemonstrateParams)
    params = all_params.report
    sections = [
        (add_changes_box, (args.changes,)),
        (add_dataset_section, (args.objects, args.captures, params.contact_sheet_captures, params.seed)),
        (add_segmentation_section, (args.quality,)),
        (add_features_section, (args.features, args.point_words, args.features_metrics, args.clouds, args.captures,
                                params.painted_captures, params.seed)),
        (add_affordance_section, (args.affordance_results,)),
        (add_similarity_section, ("affordance", args.similarity, args.similarity_metrics, THESIS_TABLE_0_10,
                                  args.clouds, args.captures)),
        (add_demonstrations_section, (args.demos, args.demonstrate_metrics, all_params.demonstrate.rules,
                                      args.captures, args.clouds)),
        (add_tasks_section, (args.task_results,)),
        (add_similarity_section, ("task", args.similarity, args.task_similarity_metrics, THESIS_TABLE_0_12,
                                  args.clouds, args.captures)),
        (add_planning_section, (args.planned, args.planning_metrics, args.planned_mcap, args.lift_frames,
                                args.captures, args.clouds)),
        (add_prototypes_section, (args.prototypes, args.prototype_latent, args.prototypes_metrics)),
        (add_transfer_section, (args.transfer_results, args.transfer_metrics, args.transfer_frames)),
        (add_uci_section, (args.uci_results,)),
        (add_clustering_section, (args.clustering_results, args.clustering_latent)),
    ]  # fmt: skip
    report = assemble("holigrasp report", args.figures, sections, params.workers)
    report.write(args.html, args.markdown)


if __name__ == "__main__":
    run_stage("report", main)
