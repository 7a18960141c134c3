"""Render report blocks as ONE self-contained HTML file.

Figures are embedded as ``data:image/png;base64`` URIs, the style sheet is inline,
and there are no scripts, fonts or external references: the file reads offline and
can be mailed or archived on its own.
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from pathlib import Path

from fem_tether.report.blocks import Block, Figure, Paragraph, Section, Table

_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
       max-width: 1180px; margin: 1.5em auto; padding: 0 1em; color: #1d1d1d;
       line-height: 1.45; font-size: 15px; }
h1 { font-size: 1.7em; border-bottom: 2px solid #444; padding-bottom: .2em; }
h2 { font-size: 1.35em; border-bottom: 1px solid #bbb; padding-bottom: .15em;
     margin-top: 1.8em; }
h3 { font-size: 1.12em; margin-top: 1.4em; }
h4, h5, h6 { font-size: 1em; }
code { font-family: Menlo, Consolas, "DejaVu Sans Mono", monospace; font-size: .9em;
       background: #f2f2f2; padding: 0 .2em; border-radius: 3px; }
table { border-collapse: collapse; margin: .6em 0 1.2em 0; font-size: .86em; }
caption { caption-side: top; text-align: left; font-style: italic; padding: .2em 0; }
th, td { border: 1px solid #ccc; padding: .2em .5em; text-align: left;
         vertical-align: top; }
th { background: #eee; }
tr:nth-child(even) td { background: #fafafa; }
td:first-child { white-space: nowrap; }
td code { overflow-wrap: anywhere; }
div.table { max-width: 100%; overflow-x: auto; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.pass { background: #d9f2d9 !important; color: #145214; font-weight: bold; }
td.fail { background: #f8d0d0 !important; color: #8b0000; font-weight: bold; }
td.warn { background: #fff1c9 !important; color: #6b4d00; }
td.info { color: #555; }
details > summary { cursor: pointer; }
details > summary > h3, details > summary > h4 { display: inline; }
span.hint { color: #666; font-size: .85em; margin-left: .6em; }
figure { margin: 1em 0 1.5em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #333; font-style: italic; }
nav.toc { background: #f6f6f6; border: 1px solid #ddd; padding: .4em 1em;
          display: inline-block; }
nav.toc ol { margin: .2em 0; padding-left: 1.4em; }
p.error, div.error { background: #f8d0d0; border-left: 4px solid #8b0000; padding: .4em .8em; }
p.banner-pass { background: #d9f2d9; border-left: 6px solid #145214; padding: .5em .8em;
                font-size: 1.1em; }
p.banner-fail { background: #f8d0d0; border-left: 6px solid #8b0000; padding: .5em .8em;
                font-size: 1.1em; }
"""

_CODE = re.compile(r"`([^`]+)`")
_BOLD = re.compile(r"\*\*(?=\S)(.+?)(?<=\S)\*\*")
_EM = re.compile(r"(?<![\w*])\*(?=[^\s*])(.+?)(?<=[^\s*])\*(?![\w*])")
_NUMERIC = re.compile(r"^[-+]?(\d[\d.,]*|\.\d+)([eE][-+]?\d+)?( ?[%a-zA-Z/²³·]*)?$")


def inline(text: str) -> str:
    """Escape ``text`` and turn inline Markdown (`code`, *em*, **bold**) into HTML."""
    parts = []
    last = 0
    for m in _CODE.finditer(text):
        parts.append(_inline_plain(text[last : m.start()]))
        parts.append(f"<code>{html.escape(m.group(1))}</code>")
        last = m.end()
    parts.append(_inline_plain(text[last:]))
    return "".join(parts)


def _inline_plain(text: str) -> str:
    out = html.escape(text, quote=False)
    out = _BOLD.sub(r"<strong>\1</strong>", out)
    out = _EM.sub(r"<em>\1</em>", out)
    return out


def _anchor(title: str, used: set[str]) -> str:
    base = re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-") or "section"
    anchor, i = base, 2
    while anchor in used:
        anchor, i = f"{base}-{i}", i + 1
    used.add(anchor)
    return anchor


def _cell_class(text: str) -> str:
    t = text.strip()
    if t.startswith("PASS"):
        return ' class="pass"'
    if t.startswith("FAIL") or t.startswith("ERROR"):
        return ' class="fail"'
    if t.startswith(("outside", "inconsistent")):
        return ' class="warn"'
    if t.startswith(("within", "consistent")):
        return ' class="info"'
    if _NUMERIC.match(t):
        return ' class="num"'
    return ""


def _table(table: Table) -> str:
    rows = ['<div class="table"><table>']
    if table.caption:
        rows.append(f"<caption>{inline(table.caption)}</caption>")
    rows.append(
        "<thead><tr>" + "".join(f"<th>{inline(h)}</th>" for h in table.header) + "</tr></thead>"
    )
    rows.append("<tbody>")
    for row in table.rows:
        cells = "".join(f"<td{_cell_class(str(c))}>{inline(str(c))}</td>" for c in row)
        rows.append(f"<tr>{cells}</tr>")
    rows.append("</tbody></table></div>")
    return "\n".join(rows)


def _figure(figure: Figure) -> str:
    path = Path(figure.path)
    if not path.is_file():
        return (
            f'<p class="error">figure missing: {html.escape(path.name)} '
            f"({inline(figure.caption)})</p>"
        )
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    alt = html.escape(figure.caption, quote=True)
    return (
        f'<figure><img src="data:image/png;base64,{data}" alt="{alt}">'
        f"<figcaption>{inline(figure.caption)}</figcaption></figure>"
    )


def _paragraph(paragraph: Paragraph) -> str:
    text = paragraph.text
    for marker, cls in (
        ("[[PASS]] ", "banner-pass"),
        ("[[FAIL]] ", "banner-fail"),
        ("[[ERROR]] ", "error"),
    ):
        if text.startswith(marker):
            return f'<p class="{cls}">{inline(text[len(marker) :])}</p>'
    return f"<p>{inline(text)}</p>"


def _block(block: Block, level: int, used: set[str]) -> str:
    if isinstance(block, Paragraph):
        return _paragraph(block)
    if isinstance(block, Table):
        return _table(block)
    if isinstance(block, Figure):
        return _figure(block)
    if isinstance(block, Section):
        return _section(block, level, used, _anchor(block.title, used))
    raise TypeError(f"unknown report block {type(block).__name__}")


def _section(section: Section, level: int, used: set[str], anchor: str) -> str:
    h = min(level, 6)
    heading = f"<h{h}>{inline(section.title)}</h{h}>"
    inner = [_block(b, level + 1, used) for b in section.blocks]
    if getattr(section, "collapsed", False):
        parts = [
            f'<section id="{anchor}"><details>',
            f'<summary>{heading}<span class="hint">(click to open)</span></summary>',
            *inner,
            "</details></section>",
        ]
    else:
        parts = [f'<section id="{anchor}">', heading, *inner, "</section>"]
    return "\n".join(parts)


def render_html(title: str, sections: Sequence[Section]) -> str:
    """The whole report as one HTML5 document (figures embedded)."""
    used: set[str] = set()
    anchors = [_anchor(s.title, used) for s in sections]
    toc = "".join(
        f'<li><a href="#{a}">{inline(s.title)}</a></li>'
        for a, s in zip(anchors, sections, strict=True)
    )
    body = "\n".join(_section(s, 2, used, a) for a, s in zip(anchors, sections, strict=True))
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
        f"<h1>{inline(title)}</h1>\n"
        f'<nav class="toc"><strong>Contents</strong><ol>{toc}</ol></nav>\n'
        f"{body}\n</body>\n</html>\n"
    )
