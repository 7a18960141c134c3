"""The validation report: ``build_report`` runs cases and writes HTML, Markdown and JSON.

Topic sections live in ``fem_tether.report.sections``; the format-neutral blocks they
return are in ``fem_tether.report.blocks``.
"""

from __future__ import annotations

from fem_tether.report.build import ReportOutcome, build_report

__all__ = ["ReportOutcome", "build_report"]
