"""Appendix: one subsection per case (what it is, its frequencies, its figures)."""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path

from fem_tether.report import format as fmt
from fem_tether.report.blocks import Figure, Paragraph, Section, Table

_PLANES = ("in_plane", "out_of_plane")
_SHOWN_MODES = 6


def _frequency_table(results: dict) -> Table | None:
    modal = results.get("modal")
    if not isinstance(modal, dict):
        return None
    columns = []
    for plane in _PLANES:
        for method, data in (modal.get(plane) or {}).items():
            if isinstance(data, dict) and data.get("omega"):
                columns.append((f"{plane.replace('_', '-')} {method}", data["omega"]))
    if not columns:
        return None
    n = min(_SHOWN_MODES, max(len(c[1]) for c in columns))
    rows = tuple(
        (str(i + 1), *(fmt.number(c[1][i]) if i < len(c[1]) else "-" for c in columns))
        for i in range(n)
    )
    return Table(
        ("mode", *(c[0] for c in columns)),
        rows,
        caption="Natural frequencies ω [rad/s] (rotating frame for rotating and "
        "orbiting tethers; 0 = rigid-body mode)",
    )


def _figure_caption(case_name: str, path: Path) -> str:
    return f"Case `{case_name}`: {path.stem.replace('_', ' ').replace('-', ' ')}"


def build(runs: Sequence, figure_dir: Path) -> Section:
    """Per-case subsections; ``runs`` are the report's ``CaseRun`` records."""
    subsections = []
    for run in runs:
        blocks = []
        case = getattr(run.result, "case", None)
        if case is not None:
            text = case.description or "(no description)"
            blocks.append(
                Paragraph(
                    f"{text}. Tension model `{case.tension.model}` "
                    f"(`{case.tension.boundary}` ends); analyses: "
                    f"{', '.join(f'`{a}`' for a in case.analyses)}; file "
                    f"`{run.path.name}`; exit code {run.exit_code}."
                )
            )
        if run.error:
            blocks.append(Paragraph("[[ERROR]] " + run.error.splitlines()[0]))
        if run.result is not None:
            table = _frequency_table(run.result.results)
            if table is not None:
                blocks.append(table)
            timing = run.result.results.get("timing") or {}
            if timing:
                blocks.append(
                    Paragraph(
                        "Solve time: "
                        + ", ".join(f"{k} {fmt.seconds(float(v))}" for k, v in timing.items())
                        + "."
                    )
                )
            for path in run.result.figures:
                path = Path(path)
                if path.suffix.lower() == ".png" and path.is_file():
                    # copied as <case>--<file>.png: unique names beside report.md
                    target = figure_dir / f"{run.name}--{path.name}"
                    shutil.copyfile(path, target)
                    blocks.append(Figure(target, _figure_caption(run.name, path)))
        subsections.append(Section(f"Case {run.name}", tuple(blocks), collapsed=True))
    return Section(
        "Appendix: cases",
        (
            Paragraph(
                "Each case's own output: frequencies and the figures the pipeline wrote "
                "(`cases/<name>/` holds its results.json)."
            ),
            *subsections,
        ),
    )
