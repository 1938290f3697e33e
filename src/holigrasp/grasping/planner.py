"""Task-constrained grasp planning: synthesis, the task transform, a kNN filter and KDE ranking (fig. 0.33).

For an observed object and a task (thesis §5.g): synthesize M grasps on the cloud
(:mod:`holigrasp.grasping.synthesis`); describe each by the grasp features of the ``tasks`` stage
(:func:`holigrasp.features.grasp.grasp_vectors`, the same code); standardise and project them by
the task's learned L_t (d = 3); keep those the kNN classifier of the demonstrations (k = 3, in the
projected space) calls compatible; rank the kept ones by eq. 51,

    p(x* | X_t) = 1/k Σ_{x ∈ X_k} N(x*; x, Σ),                                     (eq. 51)

a Gaussian KDE over the k nearest *compatible* demonstrations X_k of x* in the projected space,
with a diagonal Σ. The bandwidth is Scott's rule per projected dimension over the compatible
demonstrations: σ_j = std_j · n^(−1/(d + 4)). The thesis leaves Σ open; this is our choice.

*When the filter keeps nothing.* A robot asked for a grasp still needs one: the plan then ranks
every synthesized grasp by eq. 51 and says so (``Plan.fallback``); the stage counts these queries.

*Clearance.* Synthesis already drops grasps the open hand cannot reach untouched; :func:`candidates`
also drops those that pass within ``reach_margin_m`` of the (mirror-completed) cloud or the table,
the margin the ``transfer`` stage found to cut collisions on approach where the cloud misses the
object's back. If no grasp has that clearance, the synthesized ones are kept.

Only the feature groups that the task's L_t weighs at all are computed (a zero column of L_t
cannot move the projection): this is the speed-up §5.g.2 claims from the transform's sparsity.

Beside eq. 51 (which only asks how close a grasp is to compatible demonstrations) the planner
offers a ranking by the log odds of compatibility: the same Gaussian KDE over each class's
``POSTERIOR_K`` nearest demonstrations, and the classes' shares as priors. A grasp among
compatible demonstrations that incompatible ones crowd as closely then ranks lower.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree
from scipy.special import logsumexp

from holigrasp.evaluation.protocol import settings_from, split_jobs
from holigrasp.features.grasp import grasp_vectors
from holigrasp.features.material import MaterialClassifier
from holigrasp.features.stack import Cloud, feature_groups, stack_features
from holigrasp.grasping.feasibility import completed, reachable
from holigrasp.grasping.grasps import Grasps, box_masks
from holigrasp.grasping.synthesis import SynthesisError, SynthesisSettings, synthesize
from holigrasp.grasping.tasks import TASKS, task_problem, true_labels
from holigrasp.schema.features import FeatureParams

POSTERIOR_K = 10  # neighbours of each class in the posterior ranking


class PlanningError(ValueError):
    """A query that cannot be answered: no model for the task, or a cloud the synthesis cannot use."""


@dataclass(frozen=True)
class TaskModel:
    """What planning needs of one task's learned model (one split of the ``tasks`` stage).

    groups: ordered group → columns of the grasp vector; mean, scale (D,): the standardisation
    of the training part; components (d, D): L_t; train_z (N, d): the projected training
    demonstrations; train_y (N,): their labels; k: the kNN's and eq. 51's k; bandwidth (d,): σ.
    """

    task: str
    groups: dict[str, list[str]]
    mean: np.ndarray
    scale: np.ndarray
    components: np.ndarray
    train_z: np.ndarray
    train_y: np.ndarray
    k: int
    bandwidth: np.ndarray

    @classmethod
    def from_training(cls, task: str, groups: dict[str, list[str]], X: np.ndarray, y: np.ndarray,
                      components: np.ndarray, k: int) -> TaskModel:  # fmt: skip
        """The model of a transform learned on (X, y): standardisation, projections, Scott bandwidths."""
        mean, scale = X.mean(0), X.std(0)
        scale = np.where(scale > 0, scale, 1.0)  # as StandardScaler: a constant column is left unscaled
        train_z = ((X - mean) / scale) @ components.T
        positive = train_z[y == 1]
        if len(positive) < k:
            raise PlanningError(f"task {task}: {len(positive)} compatible demonstrations, eq. 51 needs k = {k}")
        d = components.shape[0]
        bandwidth = positive.std(0) * len(positive) ** (-1.0 / (d + 4))
        return cls(task, groups, mean, scale, components, train_z, np.asarray(y, dtype=int), k,
                   np.where(bandwidth > 0, bandwidth, 1e-6))  # fmt: skip

    @property
    def columns(self) -> list[str]:
        return [c for cols in self.groups.values() for c in cols]

    def needed_groups(self) -> set[str]:
        """The groups with at least one non-zero column of L_t."""
        magnitude = np.linalg.norm(self.components, axis=0)
        out, start = set(), 0
        for group, cols in self.groups.items():
            if magnitude[start : start + len(cols)].any():
                out.add(group)
            start += len(cols)
        return out

    def project(self, vectors: np.ndarray) -> np.ndarray:
        """(M, d) projections of (M, D) grasp vectors."""
        return ((vectors - self.mean) / self.scale) @ self.components.T

    def compatible(self, z: np.ndarray) -> np.ndarray:
        """(M,) the kNN classifier's verdict (majority of the k nearest demonstrations; ties: compatible)."""
        _, index = cKDTree(self.train_z).query(z, k=self.k)
        index = index.reshape(len(z), self.k)
        return self.train_y[index].mean(1) >= 0.5

    def log_density(self, z: np.ndarray, label: int = 1, k: int | None = None) -> np.ndarray:
        """(M,) log p(z | X_t) of eq. 51 over each query's k nearest demonstrations of ``label`` (1: compatible)."""
        k = self.k if k is None else k
        demos = self.train_z[self.train_y == label]
        _, index = cKDTree(demos).query(z, k=k)
        near = demos[index.reshape(len(z), k)]  # (M, k, d)
        diff = (z[:, None, :] - near) / self.bandwidth
        log_kernel = (
            -0.5 * (diff**2).sum(2) - np.log(self.bandwidth).sum() - 0.5 * len(self.bandwidth) * np.log(2 * np.pi)
        )
        return logsumexp(log_kernel, axis=1) - np.log(k)

    def log_odds(self, z: np.ndarray) -> np.ndarray:
        """(M,) log P(compatible | z) − log P(incompatible | z) from the same KDE over ``POSTERIOR_K`` neighbours
        of each class, with the classes' shares of the demonstrations as priors (an extension of eq. 51)."""
        positives = int((self.train_y == 1).sum())
        k = min(POSTERIOR_K, positives, len(self.train_y) - positives)
        prior = np.log(positives) - np.log(len(self.train_y) - positives)
        return self.log_density(z, 1, k) - self.log_density(z, 0, k) + prior

    def save(self, path: Path) -> None:
        np.savez(path, task=self.task, groups=np.array([[g, ",".join(c)] for g, c in self.groups.items()]),
                 mean=self.mean, scale=self.scale, components=self.components, train_z=self.train_z,
                 train_y=self.train_y, k=self.k, bandwidth=self.bandwidth)  # fmt: skip

    @classmethod
    def load(cls, path: Path) -> TaskModel:
        with np.load(path, allow_pickle=False) as npz:
            groups = {str(g): str(c).split(",") for g, c in npz["groups"]}
            return cls(str(npz["task"]), groups, npz["mean"], npz["scale"], npz["components"], npz["train_z"],
                       npz["train_y"], int(npz["k"]), npz["bandwidth"])  # fmt: skip


@dataclass(frozen=True)
class Observation:
    """What the planner sees of one object: its cloud (support frame), the image, the per-point words,
    the object's feature vector by group, and where the camera was (support frame)."""

    cloud: Cloud
    rgb: np.ndarray
    words: dict[str, np.ndarray]
    object_features: dict[str, np.ndarray]
    camera: np.ndarray


def observe_cloud(cloud: Cloud, rgb: np.ndarray, camera: np.ndarray, params: FeatureParams, models_dir: Path,
                  rng: np.random.Generator) -> Observation:  # fmt: skip
    """An :class:`Observation` of a new segmented cloud, its object features computed as the ``features`` stage does.

    ``models_dir`` holds the ``features`` stage's ``codebooks.npz`` and ``material.npz``; ``rng``
    seeds the RANSAC primitive fits. With this a robot plans on a cloud the pipeline never saw.
    """
    with np.load(Path(models_dir) / "codebooks.npz", allow_pickle=False) as npz:
        codebooks = {name: npz[name] for name in npz.files}
    material = MaterialClassifier.load(Path(models_dir) / "material.npz")
    groups, words = stack_features(cloud, rgb, params, codebooks, material, rng)
    return Observation(cloud, rgb, words, {g: groups[g] for g in feature_groups(params)}, np.asarray(camera, float))


@dataclass(frozen=True)
class Plan:
    """The synthesized grasps of one query, the kNN verdict, eq. 51's log density and the rankings.

    ``order`` lists the compatible grasps by decreasing density (ties: the earlier grasp);
    ``unfiltered`` lists every grasp so (the no-filter baseline); ``by_odds`` the compatible ones
    by decreasing log odds (:meth:`TaskModel.log_odds`). ``fallback``: the filter kept no grasp, and
    ``order`` and ``by_odds`` then rank every grasp.
    """

    grasps: Grasps
    compatible: np.ndarray
    log_density: np.ndarray
    order: np.ndarray
    unfiltered: np.ndarray
    log_odds: np.ndarray
    by_odds: np.ndarray
    fallback: bool


def candidates(observation: Observation, synthesis: SynthesisSettings, reach_margin_m: float,
               rng: np.random.Generator) -> Grasps:  # fmt: skip
    """Synthesized grasps on the observed cloud, kept where the hand clears it by ``reach_margin_m`` (module docstring).

    Raises
    ------
    SynthesisError
        If the cloud is too small for the synthesis, or no synthesized grasp fits the gripper.
    """
    grasps = synthesize(observation.cloud.points, observation.camera, synthesis, rng)
    if reach_margin_m <= 0:
        return grasps
    whole = completed(observation.cloud.points, observation.camera)
    clear = reachable(whole, grasps, synthesis.pregrasp_m, margin_m=reach_margin_m)
    return grasps.take(clear) if clear.any() else grasps


def describe(observation: Observation, grasps: Grasps, masks: list[np.ndarray], groups: dict[str, list[str]],
             needed: set[str], params: FeatureParams, hog_codebook: np.ndarray,
             rngs: list[np.random.Generator]) -> np.ndarray:  # fmt: skip
    """(M, D) grasp vectors in ``groups`` order; groups outside ``needed`` are left at zero."""
    vectors = grasp_vectors(observation.cloud, observation.words, observation.rgb, observation.object_features,
                            grasps, masks, params, hog_codebook, rngs, needed=needed)  # fmt: skip
    return np.stack([np.concatenate([v.get(g, np.zeros(len(cols))) for g, cols in groups.items()]) for v in vectors])


def rank(model: TaskModel, grasps: Grasps, vectors: np.ndarray) -> Plan:
    """Filter and rank described grasps for ``model.task`` (the last two steps of the module docstring)."""
    z = model.project(vectors)
    compatible = model.compatible(z)
    density = model.log_density(z)
    odds = model.log_odds(z)
    ranked = np.lexsort((np.arange(len(grasps)), -density))
    by_odds = np.lexsort((np.arange(len(grasps)), -odds))
    fallback = not compatible.any()
    if fallback:
        return Plan(grasps, compatible, density, ranked, ranked, odds, by_odds, True)
    return Plan(grasps, compatible, density, ranked[compatible[ranked]], ranked, odds, by_odds[compatible[by_odds]],
                False)  # fmt: skip


def plan_grasps(observation: Observation, model: TaskModel, params: FeatureParams, hog_codebook: np.ndarray,
                synthesis: SynthesisSettings, rng: np.random.Generator, reach_margin_m: float = 0.0) -> Plan:  # fmt: skip
    """Plan grasps for ``model.task`` on one observed object (module docstring); ``reach_margin_m`` as :func:`candidates`.

    Raises
    ------
    PlanningError
        If the cloud is too small for the synthesis, or no synthesized grasp fits the gripper.
    """
    try:
        grasps = candidates(observation, synthesis, reach_margin_m, rng)
    except SynthesisError as exc:
        raise PlanningError(f"task {model.task}: {exc}") from exc
    rngs = [np.random.default_rng(s) for s in rng.integers(0, 2**63, len(grasps))]
    masks = list(box_masks(observation.cloud.points, grasps))
    vectors = describe(observation, grasps, masks, model.groups, model.needed_groups(), params, hog_codebook, rngs)
    return rank(model, grasps, vectors)


def held_out_models(features, demos, groups: dict[str, list[str]], transforms: Path, tasks_params, split: int,
                    tasks: list[str] | None = None):  # fmt: skip
    """Per task, the model of the ``tasks`` stage's held-out-instance split ``split``, rebuilt from its outputs.

    ``features`` are the rows of ``grasps.parquet``, ``demos`` those of ``demos.parquet`` indexed by
    ``grasp_id``, ``transforms`` the stage's NPZ, ``tasks_params`` its params section. The split is
    drawn again exactly as the stage drew it (:func:`holigrasp.evaluation.protocol.split_jobs`).
    Returns (task → :class:`TaskModel`, task → the held-out objects with a compatible demonstration
    by the rules, annotation slips undone, task → the training part's grasp vectors).

    Raises
    ------
    PlanningError
        For an unknown task, a missing transform, or a training part with fewer than k compatible grasps.
    """
    wanted = list(TASKS) if tasks is None else list(tasks)
    unknown = sorted(set(wanted) - set(TASKS))
    if unknown:
        raise PlanningError(f"unknown tasks {unknown}; known: {list(TASKS)}")
    columns = [c for cols in groups.values() for c in cols]
    models, held_out, training = {}, {}, {}
    with np.load(transforms, allow_pickle=False) as npz:
        for task in [t for t in TASKS if t in wanted]:
            key = f"{task}/instance/{split:02d}"
            if key not in npz.files:
                raise PlanningError(f"{transforms}: no transform {key} (the tasks stage's modes must include instance "
                                    f"and its splits exceed {split})")  # fmt: skip
            X, y, objects, _, labelled = task_problem(features, demos, task, columns)
            job = split_jobs("tasks", task, X, y, {"instance": objects}, tasks_params.splits_by_mode(["instance"]),
                             tasks_params.test_size, tasks_params.seed, settings_from(tasks_params), ("rlmca",),
                             target_groups=objects)[split]  # fmt: skip
            try:
                models[task] = TaskModel.from_training(task, groups, X[job.train], y[job.train], npz[key],
                                                       tasks_params.k)  # fmt: skip
            except PlanningError as exc:
                raise PlanningError(f"{key}: {exc}") from exc
            truth = true_labels(demos.loc[features.grasp_id[labelled]], task)
            held_out[task] = sorted(set(objects[job.test]) & set(objects[truth]))
            training[task] = X[job.train]
    return models, held_out, training
