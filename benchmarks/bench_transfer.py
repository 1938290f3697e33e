"""Holistic transfer: an inferred grasp (eq. 56–58) with the f_t pruning of §5.k.3 against the same search without it.

On the default pipeline's outputs (run ``make repro`` first): the first standing capture of each
thesis object, the ``transfer`` stage's candidate frames, prototypes, feasibility check and
Monte-Carlo samples, and per capture the task constraint of one of its inferred cells (from the
other objects' demonstrations). Ours evaluates f_g only where f_t is at least ``transfer.prune``
times its largest value; the peer evaluates f_g at every feasible (pose, prototype) pair (prune 0)
on the same samples. Both maximise the same product, so where the best pose survives the pruning
they choose the same grasp (counted in the notes).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from holigrasp.grasping.feasibility import completed, reachable_per_box
from holigrasp.grasping.synthesis import settings_from, synthesize
from holigrasp.grasping.transfer import SUPPORT_UP, SurfaceDensity, TaskConstraint, choose, grasp_frames, main_axis
from holigrasp.params import load_params
from holigrasp.perception.clouds import read_cloud

from timing import conditions, interleaved, ratio, spread

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"


def run() -> dict:
    results_path = DATA / "transfer" / "results.parquet"
    if not results_path.exists():
        raise SystemExit(f"{results_path} is missing: run `make repro` before `make bench`")
    params = load_params(ROOT / "params.yaml")
    tp, gp = params.transfer, params.grasp_planning
    results = pd.read_parquet(results_path)
    table = pd.read_parquet(DATA / "prototypes" / "prototypes.parquet")
    chosen = table[(table.method == tp.prototype_method) & (table.clusters == tp.prototype_clusters)]
    boxes = [np.array([r.width_m, r.depth_m, r.height_m]) for r in chosen.sort_values("prototype").itertuples()]
    densities = [SurfaceDensity(np.array(r.box_points.tolist()), np.array(r.box_normals.tolist()), tp.sigma_m,
                                tp.kappa) for r in chosen.sort_values("prototype").itertuples()]  # fmt: skip
    demos = results[results.kind == "demonstrated"].dropna(subset=["relative_position"])
    thesis = results[(results.experiment == "thesis") & (results.ablation == "both")]
    cases = []
    for capture_id, rows in thesis.groupby("capture_id", sort=True):
        category, task = rows.category.iloc[0], rows.task.iloc[0]
        source = demos[(demos.task == task) & (demos.category != category)]
        arrays, camera = read_cloud(DATA / "interim" / "clouds", capture_id)
        rng = np.random.default_rng(0)
        candidates = synthesize(arrays["points"], camera[:3, 3], replace(settings_from(gp), grasps=tp.candidates), rng)
        axis, lo, hi = main_axis(arrays["points"], tp.min_axis_ratio, SUPPORT_UP)
        constraint = TaskConstraint.from_demonstrations(source.relative_position, source.axis_length_m, source.extent_m)
        values = constraint((candidates.centre @ axis - lo) / (hi - lo))
        whole = completed(arrays["points"], camera[:3, 3])
        feasible = reachable_per_box(whole, candidates, np.asarray(boxes), gp.sim.pregrasp_m, tp.reach_margin_m)
        samples = SurfaceDensity(arrays["points"], arrays["normals"], tp.sigma_m, tp.kappa).sample(tp.samples, rng)
        cases.append((values, grasp_frames(candidates), samples, feasible))

    def search(prune):
        return lambda: [choose(v, densities, f, s, prune, ok) for v, f, s, ok in cases]

    same = sum(a.candidate == b.candidate and a.prototype == b.prototype
               for a, b in zip(search(tp.prune)(), search(0.0)(), strict=True))  # fmt: skip
    times = interleaved({"pruned": search(tp.prune), "full": search(0.0)}, repeats=15)
    kept = np.mean([(ok & (v >= tp.prune * v.max())[None]).sum() / max(ok.sum(), 1) for v, _, _, ok in cases])
    n = len(cases)
    rows = [
        [f"inferred grasp, ours: f_g only where f_t ≥ {tp.prune:g} × max (keeps {kept:.0%} of the feasible pairs)",
         "ms per grasp", spread(times["pruned"], 1000 / n), ""],
        ["inferred grasp, peer: f_g at every feasible (pose, prototype) pair", "ms per grasp",
         spread(times["full"], 1000 / n), ratio(times["full"], times["pruned"])],
    ]  # fmt: skip
    return {
        "title": f"Holistic transfer: f_t pruning ({n} captures, {tp.candidates} candidate frames, "
                 f"{len(densities)} prototypes, M = {tp.samples})",
        "columns": ["what", "unit", "median (min–max) of 15 interleaved runs", "peer / ours, run by run"],
        "rows": rows,
        "notes": f"The same grasp chosen with and without pruning on {same} of {n} captures. {conditions()}.",
    }  # fmt: skip
