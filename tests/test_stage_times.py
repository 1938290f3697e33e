"""benchmarks/stage_times.py: stage wall times from a dvc repro output, on a fake clock."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from stage_times import BUDGETS, PRE_GRASPING, merged, run, stage_minutes  # noqa: E402

pytestmark = pytest.mark.unit
OUTPUT = ["Running stage 'render':\n", "> python stages/render.py\n", "Updating lock file 'dvc.lock'\n",
          "Stage 'segment' didn't change, skipping\n", "Running stage 'features':\n", "Updating lock file 'dvc.lock'\n",
          "Running stage 'affordances':\n", "ERROR: failed to reproduce 'affordances'\n"]  # fmt: skip


def test_a_stage_lasts_from_its_start_to_its_lock_update_and_a_failed_one_is_not_timed():
    ticks = iter([0.0, 90.0, 100.0, 160.0, 170.0])  # render 0-90 s, features 100-160 s, affordances from 170 s
    echoed = []
    # (stolen, all, busy) CPU seconds at each start and end: render 30 of 180 s stolen, 120 s of work
    cpu = iter([(0, 0, 0), (30, 180, 120), (30, 180, 120), (30, 300, 240), (40, 400, 300)])
    stages = stage_minutes(OUTPUT, clock=lambda: next(ticks), echo=echoed.append, counters=lambda: next(cpu))
    assert stages == {"render": {"minutes": 1.5, "cpu_minutes": 2.0, "steal": 0.167},
                      "features": {"minutes": 1.0, "cpu_minutes": 2.0, "steal": 0.0}}  # fmt: skip
    assert echoed == OUTPUT  # every line passed through, skipped and failed stages included


def test_a_stage_whose_lock_entry_is_unchanged_ends_where_the_next_starts_or_at_dvcs_last_lines():
    output = ["Running stage 'uci_metric':\n", "uci_metric: 4 datasets\n", "Running stage 'similarity':\n",
              "Updating lock file 'dvc.lock'\n", "Running stage 'summary':\n", "\n",
              "Use `dvc push` to send your updates to remote storage.\n"]  # fmt: skip
    ticks = iter([0.0, 120.0, 150.0, 160.0, 166.0])
    stages = stage_minutes(output, clock=lambda: next(ticks), counters=lambda: (0.0, 0.0, 0.0))
    assert {s: t["minutes"] for s, t in stages.items()} == {"uci_metric": 2.0, "similarity": 0.5, "summary": 0.1}
    assert {(t["steal"], t["cpu_minutes"]) for t in stages.values()} == {(None, None)}  # unknown, not zero


def test_skipped_stages_keep_their_last_time_and_the_table_sums_them(tmp_path):
    old = {"segment": {"minutes": 2.7, "measured": "then"}, "render": {"minutes": 9.0, "measured": "then"}}
    record = tmp_path / "times.json"
    new = {"render": {"minutes": 0.6, "cpu_minutes": 1.1, "steal": 0.25}}
    record.write_text(json.dumps(merged(old, new, "now", probe=0.8372)))
    table = run(record)
    assert table["rows"] == [
        ["render", 0.6, "0.8", 1.1, "25 %", 0.84, "now"],
        ["segment", 2.7, "0.8 over", None, "", None, "then"],
    ]  # dvc.yaml's order; segment's 2.7 minutes are over its 0.8
    assert table["notes"].startswith(
        "Sum 3.3 minutes over 2 stages against the budget of 30 on 2 cores; 3.3 of them in "
        "the stages before the grasping ones, against 15."
    )


def test_every_stage_has_a_budget_and_the_budgets_add_up_to_issue_18s():
    import yaml

    stages = yaml.safe_load((Path(__file__).resolve().parents[1] / "dvc.yaml").read_text())["stages"]
    assert set(BUDGETS) == set(stages)
    assert sum(BUDGETS.values()) == pytest.approx(30.0)
    assert sum(PRE_GRASPING.values()) == pytest.approx(15.0)


def test_record_echoes_the_output_and_writes_the_record(tmp_path):
    record = tmp_path / "times.json"
    script = Path(__file__).resolve().parents[1] / "benchmarks" / "stage_times.py"
    done = subprocess.run([sys.executable, script, "record", "--record", record], input="".join(OUTPUT),
                          capture_output=True, text=True, check=True)  # fmt: skip
    assert done.stdout == "".join(OUTPUT)
    written = json.loads(record.read_text())
    assert set(written) == {"render", "features"}
    assert written["render"]["probe_s"] == written["features"]["probe_s"] > 0  # one probe, after the run


def test_only_replaces_the_benchmarks_own_section_found_by_its_docstring():
    import types

    from run import spliced

    bench = types.SimpleNamespace(__doc__="Holistic transfer: f_t pruning.\n\nmore")
    text = "# Benchmarks\n\nhead\n\n## A (1 capture)\n\nOther thing.\n\n## Transfer (6 captures)\n\n" \
           "Holistic transfer: f_t pruning.\n\n| x |\n\nold\n\n## C\n\nLast.\n"  # fmt: skip
    out = spliced(text, bench, ["## Transfer (8 captures)", "", "Holistic transfer: f_t pruning.", "", "new", ""])
    assert "old" not in out and out.count("## Transfer") == 1
    assert out.index("## A (1 capture)") < out.index("new") < out.index("## C")
    assert out.startswith("# Benchmarks\n\nhead\n") and out.endswith("## C\n\nLast.\n")
    other = types.SimpleNamespace(__doc__="Something new.")
    assert spliced(text, other, ["## New", "", "Something new.", ""]).endswith("## New\n\nSomething new.\n")
