"""The ``report`` stage on the tiny pipeline outputs: every figure it links exists, and drawing its sections in
two processes writes the same files as one."""

from __future__ import annotations

import hashlib
import json
import re

import numpy as np
import pytest
import yaml

from holigrasp.affordances import AFFORDANCES
from holigrasp.evaluation.uci_protocol import BALANCING, METHODS
from holigrasp.features.stack import read_feature_groups
from holigrasp.gplvm import protocol as clustering
from holigrasp.grasping.tasks import TASKS
from holigrasp.io.schemas import AFFORDANCE_RESULTS as RESULTS
from holigrasp.io.schemas import TASK_RESULTS, UCI_RESULTS
from holigrasp.io.tables import write_table
from holigrasp.report.uci_section import accuracy_table

from conftest import TEST_PARAMS, run_stage

pytestmark = pytest.mark.integration


def affordance_results(path):
    """A results table of the ``affordances`` stage's schema with made-up scores."""
    rng = np.random.default_rng(0)
    rows = [{**dict.fromkeys(RESULTS.names), "affordance": a, "mode": mode, "split": 0, "method": m,
             "f1": float(rng.uniform()), "accuracy": float(rng.uniform()), "positives": 10, "negatives": 20,
             "nonzero_share": 0.3 if m == "rlmca" else None}
            for a in AFFORDANCES for mode in ("random", "instance") for m in ("knn", "rlmca", "svm")]  # fmt: skip
    write_table(path, rows, RESULTS)
    return path


def uci_results(path):
    """A results table of the ``uci_metric`` stage's schema: accuracy 0.9 + 0.01 * method index, two splits."""
    rows = []
    for dataset in ("iris", "balance"):
        for split in range(2):
            for i, m in enumerate(METHODS):
                rows.append({**dict.fromkeys(UCI_RESULTS.names), "dataset": dataset, "split": split, "check": "methods",
                             "method": m, "accuracy": 0.9 + 0.01 * i + 0.02 * split, "dimension": 4, "zero_columns": i})  # fmt: skip
            for v in BALANCING:
                rows.append({**dict.fromkeys(UCI_RESULTS.names), "dataset": dataset, "split": split, "check": "balancing",
                             "method": v, "kept_class": "1", "f1": 0.5, "accuracy": 0.8, "dimension": 2, "zero_columns": 0})  # fmt: skip
    write_table(path, rows, UCI_RESULTS)
    return path


def task_results(path):
    """A results table of the ``tasks`` stage's schema with made-up scores."""
    rng = np.random.default_rng(3)
    rows = [{**dict.fromkeys(TASK_RESULTS.names), "task": t, "mode": mode, "split": 0, "method": m,
             "f1": float(rng.uniform()), "accuracy": float(rng.uniform()), "positives": 5, "negatives": 9,
             "nonzero_share": 0.3 if m == "rlmca" else None}
            for t in TASKS for mode in ("random", "instance", "category")
            for m in ("knn", "rlmca", "svm", "random")]  # fmt: skip
    write_table(path, rows, TASK_RESULTS)
    return path


def similarity_outputs(kind, labels, features, point_words, out):
    """Run the ``similarity`` stage on random transforms over the tiny profile's real feature columns."""
    columns = [c for cols in read_feature_groups(features).values() for c in cols]
    rng = np.random.default_rng(1)
    names = AFFORDANCES if kind == "affordance" else TASKS
    transforms = {f"{a}/random/{s:02d}": rng.normal(size=(3, len(columns))) for a in names for s in range(4)}
    np.savez(out / f"{kind}_transforms.npz", columns=np.array(columns), **transforms)
    metrics = "similarity.json" if kind == "affordance" else "task_similarity.json"
    run_stage(
        "similarity.py", "--params", TEST_PARAMS, "--kind", kind, "--transforms", out / f"{kind}_transforms.npz",
        "--features", features, "--labels", labels, "--point-words", point_words, "--kl", out / f"{kind}_kl.parquet",
        "--neighbours", out / f"{kind}_neighbours.parquet",
        "--variants", out / f"{kind}_neighbour_variants.parquet", "--importance", out / f"{kind}_importance.parquet",
        "--weights", out / f"{kind}_weights.parquet", "--painted", out / f"{kind}_painted.parquet",
        "--metrics", out / metrics,
    )  # fmt: skip
    return out


def clustering_outputs(out):
    """A ``uci_clustering`` results table (made-up AMIs) and latent points of its schema."""
    rows = [{"experiment": e, "latent": lat, "dataset": "iris", "split": s, "method": m, "ami": 0.5 + 0.01 * i,
             "ami_train": 0.6, "chi_train": 100.0, "setting": "{}"}
            for e in clustering.EXPERIMENTS for lat in clustering.LATENT for s in range(2)
            for i, m in enumerate(clustering.METHODS)]  # fmt: skip
    write_table(out / "clustering.parquet", rows, clustering.RESULTS)
    rng = np.random.default_rng(2)
    latent = [{"dataset": "iris", "kind": kind, "index": i, "z1": float(rng.normal()), "z2": float(rng.normal()),
               "cluster": i % 3, "label": str(i % 3) if kind == "point" else None}
              for kind, n in (("point", 30), ("inducing", 6)) for i in range(n)]  # fmt: skip
    write_table(out / "latent.parquet", latent, clustering.LATENT_POINTS)
    return out / "clustering.parquet", out / "latent.parquet"


def test_uci_accuracy_table_is_the_mean_and_std_over_splits(tmp_path):
    import pandas as pd

    columns, rows = accuracy_table(pd.read_parquet(uci_results(tmp_path / "uci.parquet")))
    assert columns[:3] == ["Method", "iris ours", "iris thesis"]
    assert rows[0][:3] == ["LMCA", "91.0 ± 1.0", "96.0 ± 2.5"]  # splits 0.90 and 0.92
    assert rows[-1][1] == "**95.0 ± 1.0**"  # Diag-LMNN has the best made-up mean


def test_the_clustering_gap_names_each_missed_target_from_the_results():
    import pandas as pd

    from holigrasp.report.clustering_section import gap_text

    def results(iris_cgplvm):
        cells = {("iris", "cgplvm"): iris_cgplvm, ("iris", "gplvm"): 0.68, ("wine", "cgplvm"): 0.82,
                 ("wine", "gplvm"): 0.79, ("wine", "mbkm"): 0.9}  # fmt: skip
        return pd.DataFrame([{"experiment": e, "latent": "d2", "dataset": d, "method": m, "split": s,
                              "ami": v + (0.01 * s if m == "cgplvm" else 0.0)}
                             for (d, m), v in cells.items() for s in range(2)
                             for e in ("labelled_30_70", "unlabelled_70_30")])  # fmt: skip

    text = gap_text(results(0.655))  # thesis Table 0.7, d = 2: CGPLVM 0.77 Iris, 0.83 Wine; splits 0.655, 0.665
    assert ("iris 0.660 against the thesis's 0.77; iris not above GP-LVM (0.660 against 0.680; CGPLVM − GP-LVM split "
            "by split -0.020 ± 0.005).") in text  # fmt: skip
    assert "wine" not in text.split(". Why")[0]  # 0.82 is within 0.02 of 0.83 and above 0.79
    assert "within 0.02 of the thesis and above GP-LVM on every dataset" in gap_text(results(0.76))


def test_the_margin_sentence_is_the_split_by_split_difference_with_its_standard_error():
    import pandas as pd

    from holigrasp.report.affordance_section import margin_sentence

    # two labels, four splits: per split RLMCA − kNN averages to 0.04, 0.02, 0.06, 0.04 (mean 0.04, s.e. √(8e-4/3)/2);
    # RLMCA − SVM alternates ±0.01 around 0: a tie
    knn_gap = {0: 0.04, 1: 0.02, 2: 0.06, 3: 0.04}
    rows = []
    for split, gap in knn_gap.items():
        for label, offset in (("a", 0.01), ("b", -0.01)):
            rlmca = 0.5 + offset
            rows += [{"task": label, "split": split, "method": "rlmca", "f1": rlmca},
                     {"task": label, "split": split, "method": "knn", "f1": rlmca - gap + offset},
                     {"task": label, "split": split, "method": "svm", "f1": rlmca + (0.01 if split % 2 else -0.01)}]  # fmt: skip
    text = margin_sentence(pd.DataFrame(rows), "task")
    se = np.sqrt(np.var([0.04, 0.02, 0.06, 0.04], ddof=1) / 4)
    assert f"RLMCA − kNN +0.040 ± {se:.3f} (RLMCA ahead)" in text
    assert "RLMCA − SVM +0.000 ± 0.006 (a tie)" in text  # ±0.01 alternating: s.e. 0.01·√(4/3)/2
    assert "over 4 splits" in text


def test_the_choice_sentence_counts_each_chosen_value_over_the_final_fits():
    import pandas as pd

    from holigrasp.report.affordance_section import choice_sentence

    rows = [
        {"method": "rlmca", "c": c, "lam_per_pair": lam} for c, lam in ((0.5, 0.03), (2.0, 0.3), (0.5, 0.3), (2.0, 0.3))
    ]
    rows.append({"method": "knn", "c": None, "lam_per_pair": None})  # baselines choose no c or λ
    text = choice_sentence(pd.DataFrame(rows), "affordances")
    assert "over its 4 final fits" in text and "`affordances.lam_per_pair_grid`" in text
    assert "c 0.5 in 50%, 2 in 50%; λ per weighted target pair 0.03 in 25%, 0.3 in 75%." in text


def test_the_latent_caption_counts_the_clusters_found_against_the_classes():
    import pandas as pd

    from holigrasp.report.clustering_section import clusters_found

    def latent(dataset, clusters, labels):
        rows = [
            {"dataset": dataset, "kind": "point", "cluster": c, "label": t}
            for c, t in zip(clusters, labels, strict=True)
        ]
        return rows + [{"dataset": dataset, "kind": "inducing", "cluster": c, "label": None} for c in range(3)]

    frame = pd.DataFrame(latent("wine", [0, 1, 2, 2], "abcc") + latent("iris", [0, 1, 1, 1], "abcc"))
    text = clusters_found(frame)
    assert text.startswith("Clusters found of those asked for: wine 3 of 3, iris 2 of 3. On iris an inducing point")
    assert clusters_found(frame[frame.dataset == "wine"]) == "Clusters found of those asked for: wine 3 of 3."


def test_the_clustering_text_names_the_datasets_with_fewer_splits():
    import pandas as pd

    from holigrasp.report.clustering_section import split_counts

    def results(counts):
        return pd.DataFrame([{"dataset": d, "split": s} for d, n in counts.items() for s in range(n) for _ in range(3)])

    assert split_counts(results({"iris": 10, "wine": 10})) == "10 random stratified splits per dataset and experiment"
    assert split_counts(results({"iris": 10, "wine": 10, "vowel": 5, "balance": 5})) == (
        "10 random stratified splits per dataset and experiment (5 for vowel and balance: dataset_splits in "
        "params.yaml)"
    )


def test_the_latent_figure_lists_numbered_classes_by_value():
    from holigrasp.report.clustering_section import class_order

    assert class_order(["10", "2", "0", "1", "2"]) == ["0", "1", "2", "10"]
    assert class_order(["versicolor", "setosa", "3"]) == ["3", "setosa", "versicolor"]


def two_worker_profile(path):
    """The tiny profile with the report's sections drawn in two processes."""
    raw = yaml.safe_load(TEST_PARAMS.read_text())
    raw["report"]["workers"] = 2
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def digest(folder):
    """Relative path → SHA-256 of every file under ``folder``."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}  # fmt: skip


def test_report_links_every_figure(rendered, segmented, featurised, demonstrated, grasp_featurised, grasp_planned,
                                   prototyped, transferred, tmp_path):  # fmt: skip
    reports, two_workers = tmp_path / "reports", tmp_path / "two_workers"
    results = affordance_results(tmp_path / "results.parquet")
    uci = uci_results(tmp_path / "uci.parquet")
    similarity = similarity_outputs("affordance", rendered / "objects.parquet", featurised / "objects.parquet",
                                    featurised / "point_words.parquet", tmp_path)  # fmt: skip
    similarity_outputs("task", demonstrated / "demos.parquet", grasp_featurised / "grasps.parquet",
                       featurised / "point_words.parquet", tmp_path)  # fmt: skip
    tasks = task_results(tmp_path / "tasks.parquet")
    clustering_results, clustering_latent = clustering_outputs(tmp_path)
    changes = tmp_path / "changes.json"
    changes.write_text(json.dumps({"since": "gentle-otter", "since_finished": "2026-12-13T02:00:00+00:00",
                                   "rows": [["data/metrics/affordances.json", "rlmca.f1", 0.81, 0.83, 0.02]]}))  # fmt: skip
    arguments = [
        "--objects", rendered / "objects.parquet",
        "--captures", rendered / "captures.parquet", "--quality", segmented / "segment_quality.parquet",
        "--clouds", segmented / "clouds", "--features", featurised / "objects.parquet",
        "--point-words", featurised / "point_words.parquet", "--features-metrics", featurised / "features.json",
        "--affordance-results", results, "--uci-results", uci, "--similarity", similarity, "--similarity-metrics", similarity / "similarity.json",
        "--demos", demonstrated / "demos.parquet", "--demonstrate-metrics", demonstrated / "demonstrate.json",
        "--task-results", tasks, "--task-similarity-metrics", similarity / "task_similarity.json",
        "--planned", grasp_planned / "planned.parquet", "--planned-mcap", grasp_planned / "planned",
        "--lift-frames", grasp_planned / "lift_frames.mcap", "--planning-metrics", grasp_planned / "grasp_planning.json",
        "--prototypes", prototyped / "prototypes.parquet", "--prototype-latent", prototyped / "latent.parquet",
        "--prototypes-metrics", prototyped / "prototypes.json",
        "--transfer-results", transferred / "results.parquet", "--transfer-frames", transferred / "frames.mcap",
        "--transfer-metrics", transferred / "transfer.json",
        "--clustering-results", clustering_results, "--clustering-latent", clustering_latent, "--changes", changes,
    ]  # fmt: skip
    for folder, params in ((reports, TEST_PARAMS), (two_workers, two_worker_profile(tmp_path / "params.yaml"))):
        run_stage("report.py", "--params", params, *arguments, "--html", folder / "index.html",
                  "--markdown", folder / "report.md", "--figures", folder / "figures")  # fmt: skip
    assert digest(two_workers) == digest(reports)  # sections drawn in two processes: the same files
    html = (reports / "index.html").read_text()
    links, anchors = re.findall(r"href='#([^']+)'", html), re.findall(r" id='([^']+)'", html)
    assert len(links) > 20 and links == anchors  # every contents entry lands on its heading, in order
    assert "<aside class='box'><b>What changed since the last run.</b> 1 metrics changed since retraining run" in html
    assert "<td>rlmca.f1</td><td>0.81</td><td>0.83</td>" in html
    sources = re.findall(r"<img src='([^']+)'", html)
    expected = {
        "contact_sheet",
        "affordance_counts",
        "segmentation_iou",
        "point_words",
        "uci_accuracy",
        "affordance_importance_0",
        "affordance_painted_0",
        "affordance_kl",
        "cgplvm_latent",
        "demonstrations",
        "task_importance_0",
        "task_kl",
        "planned_grasps",
        "prototypes_2",
        "transfer_matrix",
        "transfer_frames",
    }
    assert expected <= {s.removeprefix("figures/").removesuffix(".png") for s in sources}
    assert all((reports / s).is_file() for s in sources)
    markdown = (reports / "report.md").read_text()
    assert "- [Segmentation](#segmentation)" in markdown and "  - [Table 0.9, random 70/30 splits" in markdown
    assert all(f"| {a} |" in markdown for a in AFFORDANCES)
    assert "| fpfh_3cm |" in markdown and "## Segmentation" in markdown
    assert "### Table 0.9, random 70/30 splits" in markdown and "### Table 0.9, 70/30 splits holding out" in markdown
    assert "| Containing (10,20) |" in markdown and "**" in markdown and "<b>" in html
    assert "### Table 0.3: accuracy (%) ± std" in markdown and "| RLMCA |" in markdown
    assert "thesis Table 0.10" in markdown and "| Tool |" in markdown
    assert "### Table 0.7: labelled, 30/70" in markdown and "| CGPLVM |" in markdown
    assert "## Demonstrated task grasps" in markdown and "| HandleGrasp |" in markdown
    assert "### Table 0.11, 70/30 splits holding out whole object categories" in markdown
    assert "| HandleGrasp (5,9) |" in markdown and "thesis Table 0.12" in markdown
    assert "## Planning task grasps for new objects" in markdown and "| ours (kNN filter + eq. 51) |" in markdown
    assert "## Holistic transfer" in markdown and "| salt_shaker | Per. " in markdown


def test_report_refuses_figures_away_from_the_html(rendered, tmp_path):
    result = run_stage(
        "report.py", "--objects", "x", "--captures", "x", "--quality", "x", "--clouds", "x", "--features", "x",
        "--point-words", "x", "--features-metrics", "x", "--affordance-results", "x", "--uci-results", "x", "--similarity", "x",
        "--similarity-metrics", "x", "--demos", "x", "--demonstrate-metrics", "x", "--task-results", "x",
        "--task-similarity-metrics", "x", "--planned", "x", "--planned-mcap", "x", "--lift-frames", "x",
        "--planning-metrics", "x", "--prototypes", "x", "--prototype-latent", "x", "--prototypes-metrics", "x",
        "--transfer-results", "x", "--transfer-frames", "x", "--transfer-metrics", "x",
        "--clustering-results", "x", "--clustering-latent", "x", "--html", tmp_path / "a" / "index.html",
        "--markdown", tmp_path / "a" / "report.md", "--figures", tmp_path / "b" / "figures", check=False,
    )  # fmt: skip
    assert result.returncode == 2 and "--figures must be a directory beside --html" in result.stderr
