"""A small report builder that writes the same content as HTML and as Markdown.

Sections add headings, paragraphs, tables, boxes and matplotlib figures; :meth:`Report.write`
renders both documents, each opening with a table of contents that links every level-2 and
level-3 heading (GitHub-style anchors, so the Markdown links work on GitHub and GitLab too). Figures are saved as PNG without a software/date stamp, so an
unchanged input gives unchanged files. :func:`assemble` draws independent sections in worker processes
and joins their blocks in document order.
"""

from __future__ import annotations

import html
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from holigrasp.io.atomic import atomic_path  # noqa: E402
from holigrasp.parallel import parallel_map  # noqa: E402

CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
th { background: #f3f3f3; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; }
figcaption, caption { color: #555; font-size: 0.9em; caption-side: bottom; text-align: left; }
nav.toc { background: #f8f8f8; border: 1px solid #ddd; padding: 0.5em 1.5em; }
nav.toc ul { margin: 0.2em 0; } nav.toc li { margin: 0.1em 0; }
aside.box { border-left: 4px solid #4a7ebb; background: #f2f6fb; padding: 0.5em 1em; margin: 1em 0; }
"""


@dataclass
class Report:
    """Accumulates blocks; ``figures_dir`` receives the PNGs, linked as ``figures/<name>.png``."""

    title: str
    figures_dir: Path
    blocks: list[tuple[str, object]] = field(default_factory=list)

    def heading(self, text: str, level: int = 2) -> None:
        self.blocks.append(("heading", (level, text)))

    def text(self, paragraph: str) -> None:
        """A paragraph of plain text (``**bold**`` and `` `code` `` are kept in Markdown only)."""
        self.blocks.append(("text", paragraph))

    def table(self, columns: list[str], rows: list[list[object]], caption: str = "") -> None:
        self.blocks.append(("table", (columns, [[_cell(v) for v in row] for row in rows], caption)))

    def box(
        self, title: str, paragraph: str, columns: list[str] | None = None, rows: list[list[object]] | None = None
    ) -> None:
        """A highlighted box: a title, a paragraph and optionally a table (e.g. what changed since the last run)."""
        cells = [[_cell(v) for v in row] for row in rows or []]
        self.blocks.append(("box", (title, paragraph, columns or [], cells)))

    def contents(self) -> list[tuple[int, str, str]]:
        """(level, text, anchor) of every level-2 and level-3 heading, anchors made unique as GitHub does."""
        seen: dict[str, int] = {}
        out = []
        for kind, body in self.blocks:
            if kind == "heading" and body[0] in (2, 3):
                base = _slug(body[1])
                anchor = base if base not in seen else f"{base}-{seen[base]}"
                seen[base] = seen.get(base, 0) + 1
                out.append((body[0], body[1], anchor))
        return out

    def figure(self, fig: Figure, name: str, caption: str) -> None:
        """Save ``fig`` as ``<figures_dir>/<name>.png`` and add it with a caption."""
        self.figures_dir.mkdir(parents=True, exist_ok=True)
        path = self.figures_dir / f"{name}.png"
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format="png", dpi=100, bbox_inches="tight", metadata={"Software": None})
        plt.close(fig)
        self.blocks.append(("figure", (f"{self.figures_dir.name}/{name}.png", caption)))

    def markdown(self) -> str:
        out = [f"# {self.title}", "", "**Contents**", ""]
        out += [f"{'  ' * (level - 2)}- [{text}](#{anchor})" for level, text, anchor in self.contents()] + [""]
        for kind, body in self.blocks:
            if kind == "heading":
                level, text = body
                out += ["#" * level + " " + text, ""]
            elif kind == "text":
                out += [body, ""]
            elif kind == "table":
                columns, rows, caption = body
                out += _markdown_table(columns, rows)
                out += ["", f"*{caption}*" if caption else "", ""]
            elif kind == "box":
                title, paragraph, columns, rows = body
                out += [f"> **{title}** {paragraph}", ""]
                out += (_markdown_table(columns, rows) + [""]) if columns else []
            elif kind == "figure":
                src, caption = body
                out += [f"![{caption}]({src})", "", f"*{caption}*", ""]
        return "\n".join(out).rstrip() + "\n"

    def html(self) -> str:
        esc = html.escape
        out = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{esc(self.title)}</title>",
               f"<style>{CSS}</style></head><body>", f"<h1>{esc(self.title)}</h1>"]  # fmt: skip
        contents = self.contents()
        out.append("<nav class='toc'><b>Contents</b><ul>")
        nested = False  # inside a level-2 item's list of level-3 items
        for i, (level, text, anchor) in enumerate(contents):
            link = f"<a href='#{anchor}'>{esc(text)}</a>"
            if level == 2:
                if i:
                    out.append("</ul></li>" if nested else "</li>")
                nested = False
                out.append(f"<li>{link}")
            else:
                if not nested:
                    out.append("<ul>")
                    nested = True
                out.append(f"<li>{link}</li>")
        if contents:
            out.append("</ul></li>" if nested else "</li>")
        out.append("</ul></nav>")
        anchors = iter(anchor for _, _, anchor in contents)
        for kind, body in self.blocks:
            if kind == "heading":
                level, text = body
                anchor = f" id='{next(anchors)}'" if level in (2, 3) else ""
                out.append(f"<h{level}{anchor}>{esc(text)}</h{level}>")
            elif kind == "text":
                out.append(f"<p>{esc(body.replace('**', '').replace('`', ''))}</p>")
            elif kind == "table":
                columns, rows, caption = body
                out.append("<table>")
                if caption:
                    out.append(f"<caption>{esc(caption)}</caption>")
                out.append("<tr>" + "".join(f"<th>{esc(c)}</th>" for c in columns) + "</tr>")
                out += ["<tr>" + "".join(f"<td>{_bold(esc(v))}</td>" for v in row) + "</tr>" for row in rows]
                out.append("</table>")
            elif kind == "box":
                title, paragraph, columns, rows = body
                out.append(f"<aside class='box'><b>{esc(title)}</b> {esc(paragraph.replace('`', ''))}")
                if columns:
                    out.append("<table><tr>" + "".join(f"<th>{esc(c)}</th>" for c in columns) + "</tr>")
                    out += ["<tr>" + "".join(f"<td>{esc(v)}</td>" for v in row) + "</tr>" for row in rows]
                    out.append("</table>")
                out.append("</aside>")
            elif kind == "figure":
                src, caption = body
                out.append(
                    f"<figure><img src='{esc(src)}' alt='{esc(caption)}'><figcaption>{esc(caption)}</figcaption></figure>"
                )
        out.append("</body></html>")
        return "\n".join(out) + "\n"

    def write(self, html_path: Path, markdown_path: Path) -> None:
        for path, content in ((html_path, self.html()), (markdown_path, self.markdown())):
            with atomic_path(path) as tmp:
                tmp.write_text(content, encoding="utf-8")


Section = tuple[Callable[..., None], tuple]  # (add_section(report, *args), args)


def section_blocks(job: tuple[str, Path, Section]) -> list[tuple[str, object]]:
    """The blocks one section adds to an empty report titled ``job[0]`` with figures in ``job[1]``."""
    title, figures_dir, (add_section, args) = job
    report = Report(title, figures_dir)
    add_section(report, *args)
    return report.blocks


def assemble(title: str, figures_dir: Path, sections: list[Section], workers: int) -> Report:
    """The report of ``sections`` in document order, each drawn into its own empty report in ``workers`` processes.

    Sections only append blocks and save their own figures (distinct names), so joining the blocks in order
    gives the documents and figures of adding the sections one after another to one report; matplotlib's
    layout and rasterising of the figures, most of the stage's time, then runs on every core. The next
    free worker takes the next section (``chunksize=1``)."""
    jobs = [(title, figures_dir, section) for section in sections]
    blocks = parallel_map(section_blocks, jobs, workers, "report sections", progress=False, chunksize=1)
    return Report(title, figures_dir, [block for section in blocks for block in section])


def _slug(text: str) -> str:
    """GitHub's heading anchor: lower case, punctuation dropped (letters, digits, ``-``, ``_`` kept), spaces → ``-``."""
    return re.sub(r"[^\w\- ]", "", text.lower()).replace(" ", "-")


def _markdown_table(columns: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(columns) + " |", "|" + "|".join("---" for _ in columns) + "|",
            *["| " + " | ".join(row) + " |" for row in rows]]  # fmt: skip


def _bold(text: str) -> str:
    """Markdown ``**x**`` → HTML ``<b>x</b>`` (tables mark their best values so)."""
    return re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", text)


def _cell(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value)
