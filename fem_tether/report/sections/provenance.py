"""Provenance: what produced these numbers (versions, git SHA, case hashes, date, machine)."""

from __future__ import annotations

import datetime as _dt
import os
import platform
from collections.abc import Sequence

from fem_tether.report.blocks import Paragraph, Section, Table


def environment() -> dict[str, str]:
    """Versions, git SHA, date and machine of this report run."""
    from fem_tether.results import provenance

    info = {k: v for k, v in provenance(None).items() if k != "case_sha256"}
    info["date"] = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    info["platform"] = platform.platform()
    info["processor"] = platform.processor() or platform.machine()
    info["cpus"] = str(os.cpu_count() or "?")
    return info


def build(runs: Sequence, timings: Sequence[tuple[str, float]] = ()) -> Section:
    """The provenance section.

    Parameters
    ----------
    runs : sequence of CaseRun
        The report's case runs.
    timings : sequence of (str, float [s])
        Wall time of each part of the report built so far.
    """
    env = environment()
    labels = {"version": "fem-tether version", "git": "git SHA (-dirty: uncommitted edits)"}
    rows = tuple((labels.get(k, k), v or "(not available)") for k, v in env.items())
    case_rows = []
    for run in runs:
        sha = getattr(getattr(run.result, "case", None), "sha256", None) if run.result else None
        if sha is None:
            import hashlib

            try:
                sha = hashlib.sha256(run.path.read_bytes()).hexdigest()
            except OSError:
                sha = "(unreadable)"
        case_rows.append((f"`{run.name}`", f"`{run.path.name}`", f"`{sha}`"))
    return Section(
        "Provenance",
        (
            Paragraph(
                "Everything needed to reproduce this report: the package and library "
                "versions, the source revision, the SHA-256 of every case file, the date "
                "and the machine. Regenerate with `fem-tether report --out DIR`."
            ),
            Table(("item", "value"), rows, caption="Environment"),
            Table(("case", "file", "sha256"), tuple(case_rows), caption="Case files"),
            Table(
                ("part", "wall time"),
                tuple((label, f"{t:.2f} s") for label, t in timings),
                caption="Where the time went (this run)",
            ),
        ),
    )
