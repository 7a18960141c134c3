"""Errata of the paper, merged from ``validation/errata/*.toml``.

Each file holds one erratum as top-level keys, or several as an array of tables
(``[[erratum]]``); the keys are

    equation  = "(15)"                 # where in the paper
    printed   = "b_n = ..."            # what the transcript prints
    corrected = "b_n = ..."            # what we derived and use
    evidence  = "..."                  # how we know (derivation, independent computation)
    test      = "tests/test_x.py::..." # optional: the test that proves it
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from fem_tether.report.blocks import Paragraph, Section, Table

FIELDS = ("equation", "printed", "corrected", "evidence")


def _errata_dir() -> Path:
    from fem_tether.resources import validation_dir

    return validation_dir() / "errata"


def _entries(data: dict) -> list[dict]:
    if all(k in data for k in FIELDS):
        return [data]
    out = []
    for value in data.values():
        if isinstance(value, list) and all(isinstance(v, dict) for v in value):
            out += [v for v in value if all(k in v for k in FIELDS)]
    return out


def load_errata(directory: Path | None = None) -> tuple[list[dict], list[str]]:
    """All errata (each with ``"file"``) and the problems met reading them."""
    directory = _errata_dir() if directory is None else Path(directory)
    errata, problems = [], []
    for path in sorted(directory.glob("*.toml")) if directory.is_dir() else []:
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except (OSError, tomllib.TOMLDecodeError) as exc:
            problems.append(f"`{path.name}`: unreadable: {exc}")
            continue
        found = _entries(data)
        if not found:
            problems.append(f"`{path.name}`: no erratum with the keys {', '.join(FIELDS)}")
        errata += [dict(e, file=path.name) for e in found]
    return errata, problems


def build(directory: Path | None = None) -> Section:
    """The errata section (equation, printed, corrected, evidence)."""
    errata, problems = load_errata(directory)
    blocks = [
        Paragraph(
            "The paper is available to us as a transcript with typos. No printed formula is "
            "used on trust: each one below was derived again and checked against an independent "
            "computation (FEM, exact solution or quadrature); where it differs, the corrected "
            "form is what the code uses."
        )
    ]
    blocks += [Paragraph("[[ERROR]] " + p) for p in problems]
    if errata:
        rows = tuple(
            (
                str(e["equation"]),
                f"`{e['printed']}`",
                f"`{e['corrected']}`",
                str(e["evidence"]) + (f" (test: `{e['test']}`)" if e.get("test") else ""),
                str(e["file"]),
            )
            for e in errata
        )
        files = len({e["file"] for e in errata})
        blocks.append(
            Table(
                ("equation", "printed", "corrected", "evidence", "source"),
                rows,
                caption=f"{len(errata)} errata, from {files} file(s)",
            )
        )
    else:
        blocks.append(Paragraph("No errata recorded yet (`validation/errata/` is empty)."))
    return Section("Errata of the paper", tuple(blocks))
