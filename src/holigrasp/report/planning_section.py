"""Report section: task grasps planned for held-out objects and executed in simulation (figs 0.39–0.41)."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from holigrasp.grasping.demos import grasps_of
from holigrasp.grasping.tasks import TASKS, task_column
from holigrasp.io.capture_index import read_capture
from holigrasp.perception.clouds import read_cloud
from holigrasp.report.document import Report
from holigrasp.report.tasks_section import EDGES, project

PLANNER_TITLES = {"ours": "ours (kNN filter + eq. 51)", "ours_odds": "kNN filter + log odds (extension)",
                  "no_filter": "eq. 51 without the filter",
                  "antipodal": "antipodal score", "random": "random synthesized grasp"}  # fmt: skip


def read_mcap(path: Path) -> dict[str, object]:
    """Topic → its (last) decoded ROS 2 message."""
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return {channel.topic: msg for _, channel, _, msg in reader.iter_decoded_messages()}


def planned_figure(rows: pd.DataFrame, mcap_dir: Path, captures_path: Path, clouds: Path) -> plt.Figure | None:
    """Per task, one held-out capture: the compatible grasps (dots, their TCPs) and our top-ranked boxes."""
    captures = pd.read_parquet(captures_path).set_index("capture_id", drop=False)
    ours = rows[(rows.planner == "ours") & (rows.grasp >= 0)]
    panels = []
    for task in TASKS:
        frame = ours[ours.task == task]
        if not frame.empty:
            panels.append((task, frame.capture_id.min()))
    if not panels:
        return None
    cols = min(len(panels), 4)
    nrows = int(np.ceil(len(panels) / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(4.6 * cols, 4.0 * nrows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (task, capture_id) in zip(axes.ravel(), panels, strict=False):
        capture = captures.loc[capture_id]
        rgb = read_capture(captures_path, capture).rgb
        cloud, camera = read_cloud(clouds, capture_id)
        ax.imshow(rgb)
        messages = read_mcap(mcap_dir / f"{capture_id}.mcap")
        poses = messages.get(f"/grasps/{task_column(task).removeprefix('task_')}")
        if poses is not None and poses.poses:
            tcp = np.array([[p.position.x, p.position.y, p.position.z] for p in poses.poses])
            uv = project(tcp, camera, capture)
            ax.plot(uv[:, 0], uv[:, 1], ".", color="red", ms=3)
        top = ours[(ours.task == task) & (ours.capture_id == capture_id)].sort_values("rank")
        for (_, row), box in zip(top.iterrows(), grasps_of(top).corners(), strict=True):
            uv = project(box, camera, capture)
            colour = (
                "lime"
                if row.lifted and row.task_correct
                else ("yellow" if row.lifted or row.task_correct else "magenta")
            )
            for i, j in EDGES:
                ax.plot(uv[[i, j], 0], uv[[i, j], 1], color=colour, lw=1.2)
        lo, hi = cloud["pixels"].min(0) - 50, cloud["pixels"].max(0) + 50
        ax.set_xlim(max(lo[0], 0), min(hi[0], rgb.shape[1]))
        ax.set_ylim(min(hi[1], rgb.shape[0]), max(lo[1], 0))
        ax.set_title(f"{task}: {capture_id}", fontsize=9)
    fig.tight_layout()
    return fig


def lift_figure(path: Path) -> plt.Figure | None:
    messages = read_mcap(path)
    shown = [(topic, msg) for topic, msg in sorted(messages.items())]
    if not shown:
        return None
    fig, axes = plt.subplots(1, len(shown), figsize=(5 * len(shown), 3.8), squeeze=False)
    for ax, (topic, msg) in zip(axes[0], shown, strict=True):
        image = np.frombuffer(msg.data, dtype=np.uint8).reshape(msg.height, msg.width, 3)
        ax.imshow(image)
        ax.axis("off")
        ax.set_title(f"{topic.removeprefix('/lift/')}: {msg.header.frame_id}", fontsize=9)
    fig.tight_layout()
    return fig


def add_planning_section(report: Report, planned_path: Path, metrics_path: Path, mcap_dir: Path, frames_path: Path,
                         captures_path: Path, clouds: Path) -> None:  # fmt: skip
    rows = pd.read_parquet(planned_path)
    metrics = json.loads(metrics_path.read_text())
    planners = metrics["planners"]
    report.heading("Planning task grasps for new objects, executed in simulation")
    report.text(
        "For the objects a task's held-out-instance split never showed the tasks stage (no grasp on them was "
        "demonstrated), M grasps are synthesized on the partial cloud by plane slicing (§5.g.3) and kept only if the "
        "open Panda hand can reach them without touching the table or the cloud, with a clearance of "
        f"{1000 * metrics['reach_margin_m']:g} mm (the cloud misses the object's back); each is described by the same "
        "grasp features, projected by the task's L_t, kept if the demonstrations' kNN calls it compatible and ranked "
        "by eq. 51 (a Gaussian KDE over its 3 nearest compatible demonstrations, Scott bandwidths). Where the filter "
        f"keeps no grasp (our choice; the thesis does not say) every grasp is ranked by eq. 51: "
        f"{planners['ours']['overall']['fallbacks']} of {planners['ours']['overall']['queries']} queries. The top-ranked grasps "
        "are executed in pybullet with a parallel gripper of the Panda hand's geometry (VGN's lift test: approach "
        "from 10 cm back, close with 20 N per finger, lift 10 cm, hold 1 s; Pouring also turns 90° about the closing "
        "axis); the task rules of the demonstrator say whether each suits the task. Baselines choose from the same "
        f"synthesized grasps. {planners['ours']['overall']['queries']} object-task queries on {metrics['captures']} "
        f"captures of {metrics['objects']} held-out objects, of which {metrics['queries']} got a plan (on the others "
        "synthesis found no grasp; they count as failures below); median "
        f"{metrics['timing']['ms_per_query_median']} ms per planned query (synthesis, features, filter and ranking; "
        "simulation not counted)."
    )
    table = []
    for planner, title in PLANNER_TITLES.items():
        if planner in planners:
            o = planners[planner]["overall"]
            table.append([title, o["queries"], f"{o['task_precision_at_1']:.2f}", f"{o['lift_success_at_1']:.2f}",
                          f"{o['both_at_1']:.2f}"])  # fmt: skip
    report.table(["Planner", "queries", "task precision@1", "lift success@1", "both@1"], table,
                 "both@1: the share of top-1 grasps that suit the task and hold the object. The thesis's goal (§5.i) "
                 "was 80–90 %.")  # fmt: skip
    per_task = []
    for task in TASKS:
        cells = [planners[p]["per_task"].get(task, {}).get("both_at_1") for p in PLANNER_TITLES if p in planners]
        if any(c is not None for c in cells):
            per_task.append([task, *["–" if c is None else f"{c:.2f}" for c in cells]])
    report.table(["Task", *[p for p in PLANNER_TITLES if p in planners]], per_task, "both@1 per task and planner.")
    outcomes = planners["ours"]["outcomes"]
    report.table(["Outcome of our top-1 grasp", "queries"], [[k, v] for k, v in sorted(outcomes.items())])
    fig = planned_figure(rows, mcap_dir, captures_path, clouds)
    if fig is not None:
        report.figure(fig, "planned_grasps", "Compatible synthesized grasps (red dots: their TCPs) and our top-ranked "
                      "boxes (green: held and suits the task; yellow: one of the two; magenta: neither).")  # fmt: skip
    fig = lift_figure(frames_path)
    if fig is not None:
        report.figure(fig, "lift_frames", "The end of a held and of a failed lift test of our top-1 grasps, from the "
                      "capture's camera.")  # fmt: skip
