"""Render report blocks as GitHub-flavoured Markdown.

Figures are linked relatively (``figures/<name>.png``): ``report.md`` renders on a git
host as long as the PNGs stay beside it. A figure outside the report folder is copied
into ``figures/`` first.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Sequence
from pathlib import Path

from fem_tether.report.blocks import Block, Figure, Paragraph, Section, Table


def _cell(text: str) -> str:
    """A table cell: one line, pipes escaped."""
    return " ".join(str(text).split()).replace("|", r"\|") or " "


def _slug(title: str) -> str:
    """The anchor a git host gives a heading (lowercase, spaces to dashes)."""
    keep = [c for c in title.lower() if c.isalnum() or c in " -_"]
    return "".join(keep).strip().replace(" ", "-")


_MARKERS = {"[[PASS]] ": "> ", "[[FAIL]] ": "> ", "[[ERROR]] ": "> **ERROR** "}


def _paragraph(text: str) -> str:
    """Plain text; a status marker (``[[PASS]] `` ...) becomes a block quote."""
    for marker, prefix in _MARKERS.items():
        if text.startswith(marker):
            return prefix + text[len(marker) :]
    return text


def _figure_link(figure: Figure, out_dir: Path) -> str:
    path = Path(figure.path)
    try:
        rel = path.resolve().relative_to(out_dir.resolve())
    except ValueError:
        target = out_dir / "figures" / path.name
        target.parent.mkdir(parents=True, exist_ok=True)
        if path.resolve() != target.resolve():
            shutil.copyfile(path, target)
        rel = target.relative_to(out_dir)
    return rel.as_posix() if os.sep == "/" else str(rel).replace(os.sep, "/")


def _table(table: Table) -> list[str]:
    lines = []
    if table.caption:
        lines += [f"*{table.caption}*", ""]
    lines.append("| " + " | ".join(_cell(h) for h in table.header) + " |")
    lines.append("|" + "|".join("---" for _ in table.header) + "|")
    for row in table.rows:
        lines.append("| " + " | ".join(_cell(c) for c in row) + " |")
    lines.append("")
    return lines


def _block(block: Block, level: int, out_dir: Path) -> list[str]:
    if isinstance(block, Paragraph):
        return [_paragraph(block.text), ""]
    if isinstance(block, Table):
        return _table(block)
    if isinstance(block, Figure):
        if not Path(block.path).is_file():
            return [f"*(figure missing: {Path(block.path).name})* {block.caption}", ""]
        link = _figure_link(block, out_dir)
        return [f"![{_cell(block.caption)}]({link})", "", f"*{block.caption}*", ""]
    if isinstance(block, Section):
        return _section(block, level, out_dir)
    raise TypeError(f"unknown report block {type(block).__name__}")


def _section(section: Section, level: int, out_dir: Path) -> list[str]:
    lines = ["#" * min(level, 6) + " " + section.title, ""]
    for block in section.blocks:
        lines += _block(block, level + 1, out_dir)
    return lines


def render_markdown(title: str, sections: Sequence[Section], out_dir: Path) -> str:
    """The whole report as one Markdown document.

    Parameters
    ----------
    title : str
        Document title (level-1 heading).
    sections : sequence of Section
        Top-level sections, rendered as level-2 headings, nested ones deeper.
    out_dir : Path
        The folder ``report.md`` is written to; figure links are relative to it.
    """
    lines = [f"# {title}", "", "Contents:", ""]
    for i, section in enumerate(sections, 1):
        lines.append(f"{i}. [{section.title}](#{_slug(section.title)})")
    lines.append("")
    for section in sections:
        lines += _section(section, 2, out_dir)
    while lines and lines[-1] == "":
        lines.pop()
    return "\n".join(lines) + "\n"
