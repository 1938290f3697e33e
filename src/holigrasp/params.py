"""All of ``params.yaml``: one section per stage (:mod:`holigrasp.schema`), validated on load.

Tools that see the whole file (the retrain flow, the report, tests, benchmarks) load it here;
a stage loads only its own sections with :func:`holigrasp.schema.base.load_sections`, and DVC
tracks just those sections and their schema modules, so a change elsewhere never reruns it.
"""

from __future__ import annotations

from pathlib import Path

from holigrasp.schema.base import ParamsError, Section, read_yaml, validate
from holigrasp.schema.demonstrate import DemonstrateParams
from holigrasp.schema.features import FeatureParams
from holigrasp.schema.grasp_features import GraspFeatureParams
from holigrasp.schema.grasp_planning import GraspPlanningParams
from holigrasp.schema.parallel import ParallelParams
from holigrasp.schema.protocol import AffordanceParams, TaskParams
from holigrasp.schema.prototypes import PrototypeParams
from holigrasp.schema.render import RenderParams
from holigrasp.schema.report import ReportParams
from holigrasp.schema.retrain import RetrainParams
from holigrasp.schema.segment import SegmentParams
from holigrasp.schema.similarity import SimilarityParams
from holigrasp.schema.transfer import TransferParams
from holigrasp.schema.uci_clustering import ClusteringParams
from holigrasp.schema.uci_metric import UciParams

__all__ = ["Params", "ParamsError", "load_params", "parse_params"]


class Params(Section):
    """All of ``params.yaml``."""

    render: RenderParams
    segment: SegmentParams
    features: FeatureParams
    affordances: AffordanceParams
    demonstrate: DemonstrateParams
    grasp_features: GraspFeatureParams
    tasks: TaskParams
    grasp_planning: GraspPlanningParams
    prototypes: PrototypeParams
    transfer: TransferParams
    uci: UciParams
    similarity: SimilarityParams
    uci_clustering: ClusteringParams
    report: ReportParams
    parallel: ParallelParams = ParallelParams()
    retrain: RetrainParams | None = None


def parse_params(raw: object, source: str = "params.yaml") -> Params:
    """Validate an already-loaded mapping."""
    if not isinstance(raw, dict):
        raise ParamsError(f"{source}: expected a mapping of stage sections, got {type(raw).__name__}")
    return validate(Params, raw, source)


def load_params(path: str | Path = "params.yaml") -> Params:
    """Load ``params.yaml`` with the safe YAML loader and validate it."""
    return parse_params(read_yaml(path), str(Path(path)))
