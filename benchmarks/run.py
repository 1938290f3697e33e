"""Run every benchmark and write BENCHMARKS.md (machine, command, one table per benchmark).

Usage: ``python benchmarks/run.py --out BENCHMARKS.md`` (``make bench``).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import bench_features  # noqa: E402
import bench_gplvm  # noqa: E402
import bench_grasping  # noqa: E402
import bench_metric  # noqa: E402
import bench_prototypes  # noqa: E402
import bench_retrain  # noqa: E402
import bench_transfer  # noqa: E402
import bench_uci  # noqa: E402
import stage_times  # noqa: E402

import bench_render  # noqa: E402

BENCHMARKS = [
    bench_render,
    bench_features,
    bench_metric,
    bench_uci,
    bench_gplvm,
    bench_grasping,
    bench_prototypes,
    bench_transfer,
    bench_retrain,
    stage_times,
]


def _fmt(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("BENCHMARKS.md"))
    args = parser.parse_args()
    lines = [
        "# Benchmarks",
        "",
        f"Written by `make bench` (`python benchmarks/run.py --out {args.out}`). Machine: {platform.machine()}, "
        f"{os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()}. "
        "Each benchmark runs the peer it is compared with in the same run, on the same data.",
        "",
    ]
    for bench in BENCHMARKS:
        result = bench.run()
        print(result["title"], file=sys.stderr)
        lines += [f"## {result['title']}", "", (bench.__doc__ or "").strip(), ""]
        lines.append("| " + " | ".join(result["columns"]) + " |")
        lines.append("|" + "|".join("---" for _ in result["columns"]) + "|")
        lines += ["| " + " | ".join(_fmt(v) for v in row) + " |" for row in result["rows"]]
        lines += ["", result["notes"], ""]
    args.out.write_text("\n".join(lines), encoding="utf-8")


if __name__ == "__main__":
    main()
