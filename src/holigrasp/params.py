"""``params.yaml``: one section per stage, validated on load.

Every key has a type and, where it matters, an allowed range. An unknown key, a value of the
wrong type or one out of range raises :class:`ParamsError` naming the file, the dotted key,
the value and what is allowed, e.g.::

    params.yaml: render.sensor.axial_noise_a = -0.1: must be >= 0

Stages read only their own section (``load_params(path).render``) and DVC tracks that
section, so a change elsewhere never re-runs them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

NonNeg = Annotated[float, Field(ge=0.0)]
Prob = Annotated[float, Field(ge=0.0, le=1.0)]


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class Range(_Section):
    """A closed interval ``[low, high]`` something is sampled from uniformly."""

    low: float
    high: float

    @model_validator(mode="after")
    def _ordered(self) -> Range:
        if self.low > self.high:
            raise ValueError(f"low ({self.low}) must not exceed high ({self.high})")
        return self


class CameraParams(_Section):
    """Pinhole camera registered to depth, Kinect v1-like by default (fx = fy = 525 px at 640×480)."""

    width: int = Field(ge=16, le=4096)
    height: int = Field(ge=16, le=4096)
    focal_px: float = Field(gt=0.0)
    near_m: float = Field(gt=0.0)
    far_m: float = Field(gt=0.0)
    distance_m: Range
    elevation_deg: Range
    target_jitter_m: NonNeg

    @model_validator(mode="after")
    def _clip(self) -> CameraParams:
        if self.near_m >= self.far_m:
            raise ValueError(f"near_m ({self.near_m}) must be below far_m ({self.far_m})")
        if self.distance_m.low <= self.near_m or self.distance_m.high >= self.far_m:
            raise ValueError("distance_m must lie strictly between near_m and far_m")
        if not (0.0 < self.elevation_deg.low and self.elevation_deg.high < 90.0):
            raise ValueError("elevation_deg must lie strictly between 0 and 90")
        return self


class LightingParams(_Section):
    """TinyRenderer light, sampled per capture."""

    elevation_deg: Range
    ambient: Range
    diffuse: Range
    specular: Range
    shadow_probability: Prob


class MaterialDropout(_Section):
    """Probability that a pixel of each material returns no depth (structured light fails)."""

    glass: Prob
    carton: Prob
    porcelain: Prob
    metal: Prob
    plastic: Prob
    wood: Prob


class SensorParams(_Section):
    """Kinect-like depth and colour noise (see :mod:`holigrasp.sim.sensor`)."""

    enabled: bool
    axial_noise_a: NonNeg  # sigma_z = a + b (z - z0)^2, metres
    axial_noise_b: NonNeg
    axial_noise_z0: NonNeg
    baseline_m: float = Field(gt=0.0)
    disparity_step_px: NonNeg  # 0 disables quantisation
    min_range_m: NonNeg
    max_range_m: float = Field(gt=0.0)
    material_dropout: MaterialDropout
    dropout_blob_px: NonNeg
    edge_threshold_m: float = Field(gt=0.0)
    edge_dropout: Prob
    flying_pixel: Prob
    rgb_noise_sigma: NonNeg


class McapSourceParams(_Section):
    """Recordings made elsewhere: where they are and which topics hold what."""

    directory: str
    labels: str  # YAML: recording file name -> catalogue category (and optional object id)
    color_topic: str
    depth_topic: str
    camera_info_topic: str
    mask_topic: str  # "" when the recordings carry no ground-truth mask
    pose_topic: str  # geometry_msgs/PoseStamped of the camera in the support frame, or ""
    max_sync_ns: int = Field(ge=0)
    frame_stride: int = Field(ge=1)


class RenderParams(_Section):
    """The ``render`` stage: simulated captures (``source: sim``) or ingest (``source: mcap``)."""

    seed: int = Field(ge=0)
    source: Literal["sim", "mcap"]
    workers: int = Field(ge=1, le=64)
    categories: list[str] | None
    instance_scale: float = Field(gt=0.0, le=10.0)
    views_per_instance: int = Field(ge=1, le=100)
    depth_encoding: Literal["16UC1", "32FC1"]
    physics_rate_hz: int = Field(ge=10, le=10000)
    settle_steps: int = Field(ge=0, le=10000)
    camera: CameraParams
    lighting: LightingParams
    sensor: SensorParams
    mcap: McapSourceParams


class SegmentParams(_Section):
    """The ``segment`` stage: support plane, object cluster, normals (:mod:`holigrasp.perception`)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    strict: bool  # true: a capture that cannot be segmented fails the stage
    plane_distance_m: float = Field(gt=0.0, le=0.1)
    plane_iterations: int = Field(ge=10, le=100000)
    min_plane_fraction: Prob
    min_height_m: NonNeg
    max_height_m: float = Field(gt=0.0)
    dbscan_eps_m: float = Field(gt=0.0, le=0.5)
    dbscan_min_points: int = Field(ge=1)
    min_object_points: int = Field(ge=10)
    normal_radius_m: float = Field(gt=0.0, le=0.2)
    normal_max_nn: int = Field(ge=3, le=1000)

    @model_validator(mode="after")
    def _heights(self) -> SegmentParams:
        if self.min_height_m >= self.max_height_m:
            raise ValueError(f"min_height_m ({self.min_height_m}) must be below max_height_m ({self.max_height_m})")
        return self


class MaterialParams(_Section):
    """Material classifier: dense SIFT → PCA → GMM Fisher vectors → one-vs-rest linear SVMs."""

    patches_per_material: int = Field(ge=4, le=10000)
    patch_px: int = Field(ge=32, le=512)
    sift_step_px: int = Field(ge=2, le=64)
    sift_size_px: float = Field(gt=0.0, le=64.0)
    pca_components: int = Field(ge=2, le=128)
    gmm_components: int = Field(ge=1, le=512)
    svm_c: float = Field(gt=0.0)


class FeatureParams(_Section):
    """The ``features`` stage: the stacked object features of thesis §4.b / §4.e.1."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    ransac_iterations: int = Field(ge=10, le=100000)
    ransac_distance_m: float = Field(gt=0.0, le=0.1)
    ransac_max_points: int = Field(ge=50)
    histogram_bins: int = Field(ge=2, le=256)
    gradient_sigma_px: float = Field(gt=0.0, le=10.0)
    gradient_max: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=3, max_length=3)
    felzenszwalb_scale: float = Field(gt=0.0)
    felzenszwalb_sigma: NonNeg
    felzenszwalb_min_size: int = Field(ge=1)
    fpfh_radii_m: list[Annotated[float, Field(gt=0.0, le=0.5)]] = Field(min_length=1)
    fpfh_max_nn: int = Field(ge=5, le=10000)
    fpfh_words: int = Field(ge=2, le=1000)
    hog_cell_px: int = Field(ge=4, le=64)
    hog_words: int = Field(ge=2, le=1000)
    codebook_samples: int = Field(ge=100)
    material: MaterialParams


class ProtocolParams(_Section):
    """The evaluation protocol of thesis §4.f.2 / §5.h.2 (:mod:`holigrasp.evaluation.protocol`)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    modes: list[Literal["random", "instance", "category"]] = Field(min_length=1)
    splits: int = Field(ge=1, le=1000)
    held_out_splits: int | None = Field(default=None, ge=1, le=1000)  # instance / category modes; None: splits
    test_size: float = Field(gt=0.0, lt=1.0)
    cv_folds: int = Field(ge=2, le=20)
    k: int = Field(ge=1, le=50)
    n_components: int = Field(ge=1)
    c_grid: list[Annotated[float, Field(ge=0.0)]] = Field(min_length=1)
    lam_grid: list[Annotated[float, Field(ge=0.0)]] = Field(min_length=1)
    max_iter: int = Field(ge=1)
    max_iter_cv: int = Field(ge=1)
    tol: float = Field(gt=0.0)
    pca_grid: list[Annotated[int, Field(ge=0, le=20)]] = Field(min_length=1)
    svm_c: float = Field(gt=0.0)

    def splits_by_mode(self, modes=None) -> dict[str, int]:
        """Mode (default: ``modes``) → splits: ``splits`` at random, ``held_out_splits`` (default ``splits``) otherwise."""
        held_out = self.splits if self.held_out_splits is None else self.held_out_splits
        return {mode: self.splits if mode == "random" else held_out for mode in (modes or self.modes)}


class AffordanceParams(ProtocolParams):
    """The ``affordances`` stage: RLMCA per affordance against kNN and linear SVM (thesis §4.f.2)."""

    modes: list[Literal["random", "instance"]] = Field(min_length=1)


class TaskParams(ProtocolParams):
    """The ``tasks`` stage: RLMCA per task on the grasp features against kNN, linear SVM and random (§5.h.2)."""


class TaskRuleParams(_Section):
    """Thresholds of the task rules (:mod:`holigrasp.grasping.rules`): shares of the box's points, positions 0-1."""

    min_box_points: int = Field(ge=1)
    part_share: Prob  # handle / top grasps: this share of the box on that part
    body_share: Prob  # body grasps (Squeeze, Pouring)
    enclosure: Prob  # Squeeze: share of the body between the finger planes inside the opening
    squeeze_middle: list[Prob] = Field(min_length=2, max_length=2)  # Squeeze: range on the body's main axis
    tool_far: Prob  # Tool: position on the handle from the head's end
    handover_free: Prob  # HandOver: share of the object's points left outside the box
    handover_end: Annotated[float, Field(ge=0.0, le=0.5)]  # HandOver: within this of either end of the main axis
    pour_top_cos: Annotated[float, Field(ge=-1.0, le=1.0)]  # Pouring: approach at most this towards the object's top
    pour_clear: Prob  # Pouring: the top share of the object's height the box must leave clear
    pickup_arm_m: float = Field(gt=0.0)  # PickUp: horizontal lever of the centre of mass about the closing axis
    pickup_top_share: Prob  # PickUp, HandOver: at most this share of the box on a removable top

    @model_validator(mode="after")
    def _middle(self) -> TaskRuleParams:
        if self.squeeze_middle[0] >= self.squeeze_middle[1]:
            raise ValueError(f"squeeze_middle {self.squeeze_middle} must be an increasing pair")
        return self


class DemonstrateParams(_Section):
    """The ``demonstrate`` stage: simulated task grasps (:mod:`holigrasp.grasping.demonstrator`) or a file of them."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    source: Literal["sim", "file"]
    file: str  # source: file -- Parquet or CSV of demonstrated grasps (data/external/README.md)
    strict: bool  # source: file -- true: an invalid row fails the stage; false: it is skipped with its reason
    counts: Literal["full", "thesis"]  # thesis: per task, the (positives, negatives) of thesis Table 0.11
    grasps_per_task: int = Field(ge=1, le=50)
    proposed_per_capture: int = Field(ge=0, le=50)  # robot-proposed (synthesized) grasps annotated per capture
    attempts: int = Field(ge=1, le=1000)
    surface_samples: int = Field(ge=100)
    depth_m: Range
    height_m: Range
    width_margin_m: NonNeg
    max_width_m: float = Field(gt=0.0)
    table_clearance_m: NonNeg
    pregrasp_m: float = Field(gt=0.0)  # placements the gripper cannot reach from this far back are given up
    max_approach_z: Annotated[float, Field(ge=-1.0, le=1.0)]
    position_noise_m: NonNeg
    approach_noise_deg: NonNeg
    mislabel_rate: Prob
    rules: TaskRuleParams


class GraspFeatureParams(_Section):
    """The ``grasp_features`` stage: the §5.g.1 grasp vector (families from ``features``, RANSAC cheaper on a box)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    ransac_iterations: int = Field(ge=10, le=100000)  # per primitive, on the box's points
    ransac_max_points: int = Field(ge=50)  # the box's points are subsampled (seeded) to this many


class SynthesisParams(_Section):
    """Plane-slicing grasp synthesis (:mod:`holigrasp.grasping.synthesis`), metres."""

    grasps: int = Field(ge=1, le=100000)
    slice_m: float = Field(gt=0.0)
    width_margin_m: NonNeg
    max_width_m: float = Field(gt=0.0)
    depth_m: Range
    height_m: Range
    max_approach_z: Annotated[float, Field(ge=-1.0, le=1.0)]
    min_box_points: int = Field(ge=1)
    max_rounds: int = Field(ge=1, le=100)
    slice_points: int = Field(ge=10)
    table_clearance_m: NonNeg


class SimParams(_Section):
    """Grasp execution in pybullet (:mod:`holigrasp.sim.lift`, :mod:`holigrasp.sim.gripper`): SI units, degrees."""

    rate_hz: int = Field(ge=60, le=10000)
    solver_iterations: int = Field(ge=1, le=10000)
    settle_s: NonNeg
    pregrasp_m: float = Field(gt=0.0)
    lift_m: float = Field(gt=0.0)
    hold_s: NonNeg
    success_rise_m: float = Field(gt=0.0)
    min_width_m: NonNeg
    pour_deg: float
    shake_m: NonNeg
    shake_hz: float = Field(gt=0.0)
    shake_s: NonNeg
    store_tilt_deg: NonNeg
    hold_drift_m: float = Field(gt=0.0)
    object_mass_kg: float = Field(gt=0.0)
    table_friction: NonNeg
    pieces: int = Field(ge=1, le=64)
    grip_force_n: float = Field(gt=0.0)
    finger_friction: NonNeg
    hand_mass_kg: float = Field(gt=0.0)
    finger_mass_kg: float = Field(gt=0.0)
    speed_m_s: float = Field(gt=0.0)
    constraint_force_n: float = Field(gt=0.0)

    @model_validator(mode="after")
    def _rise(self) -> SimParams:
        if self.success_rise_m > self.lift_m:
            raise ValueError(f"success_rise_m ({self.success_rise_m}) cannot exceed lift_m ({self.lift_m})")
        return self


class GraspPlanningParams(_Section):
    """The ``grasp_planning`` stage: plan for held-out objects, execute in simulation (thesis §5.g, §5.h.5)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    tasks: list[str] | None  # the tasks planned for; null = all seven
    split: int = Field(ge=0)  # the tasks stage's held-out-instance split whose test objects are planned for
    captures_per_object: int = Field(ge=1, le=100)
    top: int = Field(ge=1, le=50)  # ranked grasps of ours executed per query
    mcap_top: int = Field(ge=1, le=1000)  # ranked grasps per task written to the MCAP beside each capture
    synthesis: SynthesisParams
    sim: SimParams


class CgplvmRouteParams(_Section):
    """CGPLVM on the projected Gram matrix (thesis §5.c.3)."""

    dims: int = Field(ge=2, le=200)
    inducing_per_cluster: int = Field(ge=1, le=20)
    beta: float = Field(gt=0.0)
    n_restarts: int = Field(ge=1, le=20)
    max_iter: int = Field(ge=1)


class PrototypeParams(_Section):
    """The ``prototypes`` stage: prototypical grasps by eq. 45–46 with kPCA + normalized cuts and with CGPLVM (§5.a–5.d)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    test_size: float = Field(gt=0.0, lt=1.0)  # share of objects held out for the generalisation test
    demo_sample: int = Field(ge=0)  # demonstrations lift-tested for the training set
    max_grasps: int = Field(ge=10)
    box_points: int = Field(ge=8)
    sigma_m: float = Field(gt=0.0)
    grid_spacing_m: float = Field(gt=0.0)
    rotations: int = Field(ge=1, le=72)
    translations_m: list[float] = Field(min_length=1)
    power: float = Field(gt=0.0)
    sigma_k: float = Field(gt=0.0)
    clusters: list[Annotated[int, Field(ge=2, le=50)]] = Field(min_length=1)
    kpca_components: int = Field(ge=2, le=100)
    cgplvm: CgplvmRouteParams
    candidates: int = Field(ge=1)  # synthesized poses the prototypes are fitted at on a held-out object

    @model_validator(mode="after")
    def _grid(self) -> PrototypeParams:
        if self.grid_spacing_m > self.sigma_m:
            raise ValueError(f"grid_spacing_m ({self.grid_spacing_m}) must not exceed sigma_m ({self.sigma_m})")
        return self


class TransferParams(_Section):
    """The ``transfer`` stage: task constraints on the main axis x gripper prototypes (thesis §5.j-5.m, Table 0.44)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    thesis_cells: dict[str, list[Literal["store", "pour", "shake"]]] = Field(min_length=1)  # category -> Dem. tasks
    templates: list[str] = Field(min_length=1)  # catalogue templates whose upright objects have a main axis
    min_axis_ratio: float = Field(ge=1.0)  # first principal spread at least this times the second
    upright_deg: float = Field(gt=0.0, le=90.0)  # main axis within this of vertical
    captures_per_category: int = Field(ge=1, le=20)
    position_noise: float = Field(ge=0.0, le=0.5)  # the person's scatter in relative position
    teleop_position_noise_m: float = Field(ge=0.0, le=0.05)  # teleoperated placement: centre jitter per axis
    teleop_approach_noise_deg: float = Field(ge=0.0, le=45.0)  # ... and approach jitter
    prototype_method: Literal["detry", "cgplvm"]
    prototype_clusters: int = Field(ge=2, le=50)
    sigma_m: float = Field(gt=0.0)  # surface densities: position kernel width
    kappa: float = Field(gt=0.0)  # ... and the vMF concentration on the normal
    samples: int = Field(ge=10)  # M of eq. 58
    candidates: int = Field(ge=1)  # synthesized poses
    prune: float = Field(ge=0.0, lt=1.0)  # f_t below this share of its largest value: pose discarded
    image_width: int = Field(ge=64, le=1280)  # fig. 0.45's renders


class UciParams(_Section):
    """The ``uci_metric`` stage: the metric-learning checks on UCI data (thesis Tables 0.1, 0.3, 0.4)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    datasets: list[Literal["iris", "wine", "vowel", "balance"]] = Field(min_length=1)
    splits: int = Field(ge=1, le=1000)
    test_size: float = Field(gt=0.0, lt=1.0)
    cv_folds: int = Field(ge=2, le=20)
    k: int = Field(ge=1, le=50)
    c_grid: list[Annotated[float, Field(ge=0.0)]] = Field(min_length=1)
    dim_fractions: list[Annotated[float, Field(gt=0.0, le=1.0)]] = Field(min_length=1)
    lam_per_pair_grid: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=1)
    mu: float = Field(gt=0.0, lt=1.0)
    max_iter: int = Field(ge=1)
    max_iter_cv: int = Field(ge=1)
    tol: float = Field(gt=0.0)
    zero_tol: float = Field(gt=0.0, lt=1.0)


class ClusteringParams(_Section):
    """The ``uci_clustering`` stage: CGPLVM against GP-LVM and scikit-learn clustering (thesis §3.l, Tables 0.7-0.8)."""

    seed: int = Field(ge=0)
    workers: int = Field(ge=1, le=64)
    datasets: list[Literal["iris", "wine", "vowel", "balance"]] = Field(min_length=1)
    splits: int = Field(ge=1, le=1000)
    cv_folds: int = Field(ge=2, le=20)
    standardise_grid: list[bool] = Field(min_length=1)
    pca_grid: list[Annotated[int, Field(ge=0, le=20)]] = Field(min_length=1)
    latent_grid: list[Annotated[int, Field(ge=2, le=20)]] = Field(min_length=1)
    inducing_per_cluster: list[Annotated[int, Field(ge=1, le=20)]] = Field(min_length=1)
    beta_grid: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=1)
    ap_damping: list[Annotated[float, Field(ge=0.5, lt=1.0)]] = Field(min_length=1)
    birch_threshold: list[Annotated[float, Field(gt=0.0)]] = Field(min_length=1)
    meanshift_quantile: list[Annotated[float, Field(gt=0.0, le=1.0)]] = Field(min_length=1)
    n_restarts: int = Field(ge=1, le=50)
    max_iter: int = Field(ge=1)


class SimilarityParams(_Section):
    """The ``similarity`` stage: feature importance, the KL map of affordances, painted parts (thesis §4.f.3–4.f.5)."""

    mode: Literal["random", "instance"]
    covariance: Literal["ledoit_wolf", "oas"]
    neighbours: int = Field(ge=1, le=10)
    painted_per_affordance: int = Field(ge=1, le=10)
    seed: int = Field(ge=0)


class ReportParams(_Section):
    """The ``report`` stage."""

    contact_sheet_captures: int = Field(ge=1, le=64)
    painted_captures: int = Field(ge=1, le=32)
    seed: int = Field(ge=0)


class ParallelParams(_Section):
    """Where the fan-outs of :func:`holigrasp.parallel.parallel_map` run (not a dependency of any stage).

    scheduler: ``None`` for local processes (each stage's ``workers``), ``"local"`` for a Dask
    ``LocalCluster`` of ``workers`` single-threaded processes, or a Dask scheduler address
    (``tcp://host:8786``). The outputs are the same whichever runs them.
    """

    scheduler: str | None = Field(default=None, pattern=r"^(local|(tcp|tls|ws|wss|inproc|ucx)://\S+)$")


class RetrainParams(_Section):
    """The Prefect ``retrain`` flow (``pipelines/retrain.py``): the inbox it takes new data from, its schedule.

    inbox: folder new recordings (``*.mcap``, named in an inbox ``labels.yaml``) and demonstration
    files (``*.parquet`` / ``*.csv``) are dropped into; quarantine: where rejected ones go, each with
    a ``<name>.reason.txt``; settle_s: a file is taken only when unchanged for this long (a copy in
    progress is left for the next run); history: the record of successful runs (JSON); cron: the
    deployment's schedule (default nightly at 02:00); timezone: the schedule's.
    """

    inbox: str = Field(min_length=1)
    quarantine: str = Field(min_length=1)
    settle_s: float = Field(ge=0.0, le=3600.0)
    history: str = Field(min_length=1)
    cron: str = Field(pattern=r"^\S+( \S+){4}$")
    timezone: str = Field(min_length=1)


class Params(_Section):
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


class ParamsError(ValueError):
    """``params.yaml`` is invalid; the message names the file, key, value and allowed range."""


def _describe(error: dict, raw: dict) -> str:
    key = ".".join(str(p) for p in error["loc"])
    value = raw
    for part in error["loc"]:
        if isinstance(value, dict):
            value = value.get(part, "<missing>")
        elif isinstance(value, list) and isinstance(part, int) and part < len(value):
            value = value[part]
        else:
            value = "<missing>"
    kind = error["type"]
    ctx = error.get("ctx", {})
    if kind == "extra_forbidden":
        return f"{key}: unknown key"
    if kind == "missing":
        return f"{key}: missing"
    bounds = {"greater_than_equal": ">=", "greater_than": ">", "less_than_equal": "<=", "less_than": "<"}
    if kind in bounds:
        limit = next(iter(ctx.values()))
        return f"{key} = {value!r}: must be {bounds[kind]} {limit}"
    return f"{key} = {value!r}: {error['msg']}"


def parse_params(raw: object, source: str = "params.yaml") -> Params:
    """Validate an already-loaded mapping."""
    if not isinstance(raw, dict):
        raise ParamsError(f"{source}: expected a mapping of stage sections, got {type(raw).__name__}")
    try:
        return Params.model_validate(raw)
    except ValidationError as exc:
        lines = [_describe(e, raw) for e in exc.errors()]
        raise ParamsError(f"{source}: " + "; ".join(lines)) from None


def load_params(path: str | Path = "params.yaml") -> Params:
    """Load ``params.yaml`` with the safe YAML loader and validate it."""
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ParamsError(f"{path}: cannot read: {exc}") from exc
    return parse_params(raw, str(path))
