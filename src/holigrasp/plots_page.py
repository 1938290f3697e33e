"""``dvc plots show`` / ``dvc plots diff`` as a page that opens without internet (``make plots``).

DVC's page loads Vega, Vega-Lite and Vega-Embed from a CDN, so on a machine without internet
(a lab robot, this project's CI) its data plots stay blank. This writes an HTML template with
those libraries inlined (the bundle the ``vl-convert-python`` package ships) and runs DVC with it:

    python -m holigrasp.plots_page show              # dvc_plots/index.html, the workspace
    python -m holigrasp.plots_page diff HEAD~1       # two revisions side by side

Everything after the command is passed to ``dvc plots``; ``-o`` defaults to ``dvc_plots``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

TEMPLATE_HEAD = '<!DOCTYPE html>\n<html>\n<head>\n<meta charset="utf-8">\n<title>holigrasp: DVC plots</title>\n'
TEMPLATE_TAIL = "<style>table { border-spacing: 15px; }</style>\n</head>\n<body>\n{plot_divs}\n</body>\n</html>\n"


def offline_template() -> str:
    """An HTML template for ``dvc plots --html-template`` with Vega, Vega-Lite and Vega-Embed inlined."""
    import vl_convert

    bundle = vl_convert.javascript_bundle()  # assigns window.vegaEmbed, window.vega, window.vegaLite
    return f"{TEMPLATE_HEAD}<script>\n{bundle}\n</script>\n{TEMPLATE_TAIL}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     epilog="Other arguments are passed to dvc plots (e.g. -o, --json, targets).")  # fmt: skip
    parser.add_argument("command", choices=["show", "diff"], help="dvc plots show or dvc plots diff")
    parser.add_argument("--template", type=Path, default=Path(".dvc/tmp/plots_template.html"),
                        help="where the offline template is written (default: %(default)s)")  # fmt: skip
    args, rest = parser.parse_known_args(argv)
    args.template.parent.mkdir(parents=True, exist_ok=True)
    args.template.write_text(offline_template(), encoding="utf-8")
    out = [] if "-o" in rest or "--out" in rest else ["-o", "dvc_plots"]
    command = [sys.executable, "-m", "dvc", "plots", args.command, "--html-template", str(args.template), *out, *rest]
    return subprocess.run(command, check=False).returncode


if __name__ == "__main__":
    sys.exit(main())
