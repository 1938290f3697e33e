"""Do two runs of ``make bench`` agree? Every run-by-run ratio of one BENCHMARKS.md against the other's.

A ratio cell reads ``median (min–max)`` (timing.ratio). Two runs agree on a ratio when each run's
median lies within the other run's min–max (issue 18's test of repeatable benchmarks); a ratio
that moved outside is printed with both ranges, so a regression, or a range too narrow for the
machine's drift, shows up as a row. Ratio columns are those whose header says "run by run";
rows are matched by section heading, row label (the first cell, numbered when it repeats) and
column.

    python benchmarks/compare_runs.py OLD.md NEW.md      # exit status 1 when a ratio disagrees
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
from pathlib import Path

RANGE = re.compile(r"^\s*([0-9.]+(?:e[+-]?\d+)?) \(([0-9.]+(?:e[+-]?\d+)?)–([0-9.]+(?:e[+-]?\d+)?)\)")


def ratios(text: str) -> dict[tuple[str, str, str], tuple[float, float, float]]:
    """(section, row, column) → (median, min, max) of every run-by-run ratio cell of a BENCHMARKS.md text."""
    found: dict[tuple[str, str, str], tuple[float, float, float]] = {}
    section, header = "", None
    seen: dict[str, int] = {}
    for line in text.splitlines():
        if line.startswith("## "):
            section, header, seen = line[3:].strip(), None, {}
            continue
        if not line.startswith("|") or set(line) <= set("|-"):
            if not line.startswith("|"):
                header = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if header is None:
            header = cells
            continue
        seen[cells[0]] = seen.get(cells[0], 0) + 1
        label = cells[0] if seen[cells[0]] == 1 else f"{cells[0]} #{seen[cells[0]]}"
        for name, cell in zip(header, cells, strict=False):
            match = RANGE.match(cell)
            if "run by run" in name and match:
                found[(section, label, name)] = tuple(float(g) for g in match.groups())
    return found


def agreement(old: dict, new: dict) -> list[tuple[tuple[str, str, str], tuple, tuple, bool]]:
    """Per ratio both runs have: (key, old, new, each median within the other's range)."""
    rows = []
    for key in old.keys() & new.keys():
        (m0, lo0, hi0), (m1, lo1, hi1) = old[key], new[key]
        rows.append((key, old[key], new[key], lo0 <= m1 <= hi0 and lo1 <= m0 <= hi1))
    return sorted(rows)


def median_moves(rows) -> str:
    """How far the ratios' medians moved between the runs (|later / earlier − 1|), in words: the largest and the median
    move. Beside the strict test it says how much: a ratio timed to ±1 % can miss by 1.5 %."""
    moves = [abs(b[0] / a[0] - 1.0) * 100.0 for _, a, b, _ in rows]
    return (f"The medians moved by {max(moves):.2g} % at most, and by {statistics.median(moves):.2g} % or less for "
            "half of them.")  # fmt: skip


AGREEMENT = "Repeatability: this run's ratios against the previous run's"


def with_agreement(text: str, previous: str | None, rerun: list[str]) -> str:
    """``text`` with its repeatability section: the ratios of the ``rerun`` sections against ``previous``.

    When the sections rerun hold no run-by-run ratio (a table of quality figures), ``text`` keeps the
    section it already has: the comparison of the last run that had ratios to compare still stands.
    """
    head, *sections = text.split("\n## ")
    sections = [s for s in sections if not s.startswith(AGREEMENT)]
    bare = "\n## ".join([head, *sections]).rstrip("\n") + "\n"
    if previous is None:
        return bare
    titles = {s.split("\n", 1)[0] for s in sections if any(m in s for m in rerun)}
    old, new = ({k: v for k, v in ratios(t).items() if k[0] in titles} for t in (previous, bare))
    rows = agreement(old, new)
    if not rows:
        return text
    text = bare
    lines = ["", f"## {AGREEMENT}", "",
             "Each run-by-run ratio of the benchmarks run this time against the same ratio in BENCHMARKS.md as it "
             "was before this run (benchmarks/compare_runs.py): the two runs agree on a ratio when each median "
             "lies within the other run's min–max.", "",
             f"{sum(ok for *_, ok in rows)} of {len(rows)} ratios agree. {median_moves(rows)}", ""]  # fmt: skip
    disagree = [r for r in rows if not r[3]]
    if disagree:
        lines += ["| benchmark | row | column | previous | this run |", "|---|---|---|---|---|"]
        lines += [f"| {sec} | {label} | {col} | {a[0]:.3g} ({a[1]:.3g}–{a[2]:.3g}) | {b[0]:.3g} ({b[1]:.3g}–{b[2]:.3g}) |"
                  for (sec, label, col), a, b, _ in disagree]  # fmt: skip
    return text + "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path, help="an earlier BENCHMARKS.md")
    parser.add_argument("new", type=Path, help="a later BENCHMARKS.md")
    args = parser.parse_args()
    old, new = (ratios(p.read_text(encoding="utf-8")) for p in (args.old, args.new))
    rows = agreement(old, new)
    if not rows:
        parser.error(f"{args.old} and {args.new} share no run-by-run ratio")
    print("| benchmark | row | earlier | later | each within the other's range |")
    print("|---|---|---|---|---|")
    for (section, label, _), a, b, ok in rows:
        print(f"| {section} | {label} | {a[0]:.3g} ({a[1]:.3g}–{a[2]:.3g}) | {b[0]:.3g} ({b[1]:.3g}–{b[2]:.3g}) | "
              f"{'yes' if ok else '**no**'} |")  # fmt: skip
    agree = sum(ok for *_, ok in rows)
    print(f"\n{agree} of {len(rows)} ratios agree; {len(old.keys() ^ new.keys())} are in one run only. "
          f"{median_moves(rows)}")  # fmt: skip
    sys.exit(0 if agree == len(rows) else 1)


if __name__ == "__main__":
    main()
