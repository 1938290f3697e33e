"""Report section: holistic transfer — Table 0.44 beside the thesis, the full matrix, fig. 0.45, the ablations."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from holigrasp.grasping.axis_demonstrator import AXIS_RULES
from holigrasp.grasping.transfer import TRANSFER_TASKS
from holigrasp.report.document import Report
from holigrasp.report.planning_section import read_mcap

THESIS_TABLE = {  # Table 0.44: (kind, value, held-out value) per object and task, in %
    "potato_box": {"store": ("Dem.", 21, None), "pour": ("Per.", 84, 80), "shake": ("Per.", 44, 51)},
    "cuboid_shaker": {"store": ("Dem.", 28, None), "pour": ("Dem.", 69, None), "shake": ("Dem.", 45, None)},
    "salt_shaker": {"store": ("Per.", 58, 29), "pour": ("Per.", 50, 66), "shake": ("Dem.", 46, None)},
    "cleaning_spray": {"store": ("Per.", 31, 20), "pour": ("Dem.", 64, None), "shake": ("Per.", 50, 44)},
}
ABLATION_TITLES = {"both": "both constraints (eq. 56)", "task_only": "task constraint only",
                   "gripper_only": "gripper constraint only"}  # fmt: skip


def _percent(value) -> str:
    return "–" if value is None else f"{100 * value:.0f}%"


def _cell(entry: dict) -> str:
    if entry["kind"] == "Dem.":
        return f"Dem. {_percent(entry['value'])}"
    return f"Per. {_percent(entry['value'])} ({_percent(entry.get('held_out'))})"


def _thesis_cell(kind: str, value: int, held: int | None) -> str:
    return f"{kind} {value}%" + ("" if held is None else f" ({held}%)")


def matrix_figure(results: pd.DataFrame) -> plt.Figure | None:
    """Categories × tasks: the error of the combined planner's inferred position (colour) and the positions."""
    both = results[(results.experiment == "matrix") & (results.ablation == "both")].dropna(subset=["error_points"])
    if both.empty:
        return None
    cells = both.groupby(["category", "task"]).agg(error=("error_points", "mean"), inferred=("relative_position", "mean"),
                                                   held=("held_out", "first"))  # fmt: skip
    categories = sorted(cells.index.get_level_values(0).unique())
    error = np.full((len(categories), len(TRANSFER_TASKS)), np.nan)
    fig, ax = plt.subplots(figsize=(6.2, 0.34 * len(categories) + 1.4))
    for (category, task), row in cells.iterrows():
        r, c = categories.index(category), TRANSFER_TASKS.index(task)
        error[r, c] = row.error
        ax.text(c, r, f"{100 * row.inferred:.0f} ({100 * row.held:.0f})", ha="center", va="center", fontsize=7)
    image = ax.imshow(error, cmap="Reds", vmin=0, vmax=max(20.0, float(np.nanmax(error))), aspect="auto")
    ax.set_xticks(range(len(TRANSFER_TASKS)), TRANSFER_TASKS)
    ax.set_yticks(range(len(categories)), categories, fontsize=8)
    fig.colorbar(image, ax=ax, label="|inferred − held out|, points of the main axis")
    fig.tight_layout()
    return fig


def frames_figure(path: Path, categories: list[str]) -> plt.Figure | None:
    """Fig. 0.45: per thesis object (rows) and task (columns) the executed grasp at the end of its motion."""
    messages = read_mcap(path)
    if not messages:
        return None
    fig, axes = plt.subplots(len(categories), len(TRANSFER_TASKS), figsize=(3.2 * len(TRANSFER_TASKS),
                                                                             2.6 * len(categories)), squeeze=False)  # fmt: skip
    for r, category in enumerate(categories):
        for c, task in enumerate(TRANSFER_TASKS):
            ax = axes[r, c]
            ax.set_xticks([])
            ax.set_yticks([])
            msg = messages.get(f"/transfer/{category}/{task}")
            if msg is None:
                ax.axis("off")
                continue
            image = np.frombuffer(msg.data, dtype=np.uint8).reshape(msg.height, msg.width, 3)
            h, w = image.shape[:2]  # the capture's camera looks at the object: its middle
            ax.imshow(image[int(0.12 * h) : int(0.8 * h), int(0.2 * w) : int(0.8 * w)])
            kind, _, reason = msg.header.frame_id.partition(": ")
            colour = "green" if kind == "demonstrated" else "red"
            for spine in ax.spines.values():
                spine.set_edgecolor(colour)
                spine.set_linewidth(3)
            ax.set_title(f"{category}, {task}: {reason}", fontsize=8, color=colour)
    fig.tight_layout()
    return fig


def add_transfer_section(report: Report, results_path: Path, metrics_path: Path, frames_path: Path) -> None:
    results = pd.read_parquet(results_path)
    metrics = json.loads(metrics_path.read_text())
    settings = metrics["settings"]
    report.heading("Holistic transfer: task constraints × gripper prototypes")
    report.text(
        "Thesis §5.j–5.m. Three tasks tied to the main axis — store, pour, shake — on standing objects. The simulated "
        "person teleoperates the gripper to a relative position on the cloud's main axis chosen by the rules below "
        "(which depend on the object's height and shape family); the task constraint f_t is the mixture of eq. 52 over "
        "the demonstrations of a task on the other objects (σ = 0.10 / 1.96, weights ∝ l_i / l_g,i, eq. 53). The "
        "gripper constraint is the SE(3) cross-correlation (eq. 54–55) of a prototype's surface density (its box cloud "
        f"from the prototypes stage; isotropic Gaussian on position, σ = {1000 * settings['sigma_m']:g} mm, and two "
        f"antipodal von Mises–Fisher kernels on the normal, κ = {settings['kappa']:g}) with the object's, estimated "
        "by Monte Carlo with samples from the object's density "
        f"(eq. 58, {settings['samples']} samples). Candidate poses are {settings['candidates']} grasp frames "
        "synthesized on the cloud; a (pose, prototype) pair counts only if the open hand reaches it with that "
        f"prototype's box, its swept volume grown by {1000 * settings['reach_margin_m']:.0f} mm on every side (a "
        "clearance from the cloud, which even completed by its mirror image misses part of the hidden side, and from "
        f"the table), and poses where f_t is below {100 * settings['prune']:g} % of its largest value are pruned "
        "before f_g is evaluated. The chosen grasp is executed in pybullet with the task's motion (pour: "
        "100° about the closing axis, held 1 s; shake: ±3 cm at 3 Hz for 2 s; store: set down and released, standing "
        "within 10° of upright). Choices the thesis leaves open: the main axis of an object on the table is sought "
        "among the support normal and the in-plane principal axes (a partial view tilts the free principal axis by up "
        "to 30°); objects with a handle or spout are not main-axis objects."
    )
    report.table(["Task", "Shape family", "Relative position u on the main axis (H: the object's height)"],
                 [[task, family, rule] for (task, family), rule in AXIS_RULES.items()],
                 "The simulated person's rules, u clipped to [0.1, 0.9], then N(0, 0.02) of scatter; their constants "
                 "are fitted to all twelve values of Table 0.44 at the catalogue's heights of its four objects.")  # fmt: skip
    table = metrics["thesis_table"]
    rows = []
    for category, ours in table.items():
        thesis = THESIS_TABLE.get(category, {})
        rows.append([category, *[v for t in TRANSFER_TASKS
                                 for v in (_cell(ours[t]), _thesis_cell(*thesis[t]) if t in thesis else "–")]])  # fmt: skip
    report.table(["Object", *[f"{t}{side}" for t in TRANSFER_TASKS for side in ("", " (thesis)")]], rows,
                 "Table 0.44, ours beside the thesis: Dem. a demonstrated cell (the mean over the captures), Per. an inferred "
                 "one (the combined planner's executed grasp) with the held-out demonstrations in parentheses. MAE over "
                 f"the six Per. cells: {metrics['mae_thesis_cells']} points (thesis {metrics['thesis_mae_points']}).")  # fmt: skip
    ablation_rows = []
    for ablation, title in ABLATION_TITLES.items():
        a = metrics["ablations"][ablation]
        ablation_rows.append([title, a["mae_thesis_cells"], a["mae_all"], a["p90_all"], a["matrix"]["lift_success"],
                              a["matrix"]["task_success"], a["thesis"]["task_success"]])  # fmt: skip
    report.table(["Planner", "MAE, thesis cells", "MAE, all cells", "P90, all cells", "lift success", "task success",
                  "task success, thesis cells"], ablation_rows,
                 f"Leave-one-cell-out over {len(metrics['categories'])} main-axis categories × 3 tasks "
                 f"({metrics['cells']} cells with demonstrations; errors in points of the main axis; success over "
                 f"{metrics['ablations']['both']['matrix']['executions']} executions each). Task only: the candidate at "
                 "the most likely position, its own synthesized box; gripper only: the best prototype fit anywhere. "
                 f"Demonstrations executed: lift {metrics['demonstrations']['lift_success']:.2f}, task "
                 f"{metrics['demonstrations']['task_success']:.2f} ({metrics['not_demonstrated']} given up).")  # fmt: skip
    timing = metrics["timing"]
    report.text(
        f"Time per inferred grasp (f_t and f_g on the kept poses, {len(results[results.kind == 'inferred'].capture_id.unique())} "
        f"captures, median): {timing['ms_per_inferred_grasp']} ms; the f_g matrix of every feasible pose that the "
        f"ablations share (another code path, timed once per capture, so not a measure of the pruning): "
        f"{timing['ms_without_pruning']} ms. Pruning keeps {metrics['pruning_keeps']} of the feasible (pose, prototype) "
        "pairs; its speed-up, the same search with and without it on the same samples, interleaved, is in "
        "BENCHMARKS.md (`make bench`)."
    )
    fig = matrix_figure(results)
    if fig is not None:
        report.figure(fig, "transfer_matrix", "The full matrix, each cell inferred from the other categories' "
                      "demonstrations of its task: inferred (held-out) relative position in % of the main axis; colour: "
                      "the error.")  # fmt: skip
    fig = frames_figure(frames_path, list(table))
    if fig is not None:
        report.figure(fig, "transfer_frames", "Fig. 0.45: green, demonstrated grasps; red, inferred ones (the combined "
                      "planner), each at the end of its task's motion, seen from the capture's camera.")  # fmt: skip
